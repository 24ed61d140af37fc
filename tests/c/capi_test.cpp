// C++17 test of the towsteer C API (include/towsteer.h + libtowsteer.so only), with an RAII
// handle. Usage: capi_test_cpp EXPECTED_S (the file of capi_test.c).
//
// Reference values: docs/model.md section 8 (M = 12, 64 Gauss points): C1 [0/-45/45]s flutter
// 31.149 m/s, C2 [-45/45/45]s flutter 39.470 m/s. Tolerance 0.05 %.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "towsteer.h"

namespace {

int failures = 0;

void check(bool ok, const char *what, int line) {
  if (!ok) {
    std::fprintf(stderr, "capi_test.cpp:%d: CHECK failed: %s (last error: %s)\n", line, what,
                 ts_last_error_message());
    ++failures;
  }
}
#define CHECK(cond) check((cond), #cond, __LINE__)

void check_err(int rc, int code, const char *needle, int line) {
  const std::string msg = ts_last_error_message();
  if (rc != code || msg.find(needle) == std::string::npos) {
    std::fprintf(stderr, "capi_test.cpp:%d: got %d (expected %d), message \"%s\" lacks \"%s\"\n",
                 line, rc, code, msg.c_str(), needle);
    ++failures;
  }
}
#define CHECK_ERR(call, code, needle) check_err((call), (code), (needle), __LINE__)

struct Free {
  void operator()(TsModel *m) const { ts_model_free(m); }
};
using Model = std::unique_ptr<TsModel, Free>;

bool close_rel(double a, double b, double rel) { return std::fabs(a - b) <= rel * std::fabs(b); }

double output(const Model &m, const char *name) {
  double v = NAN;
  CHECK(ts_model_get_output(m.get(), name, &v) == TS_OK);
  return v;
}

TsStability evaluate(const Model &m) {
  TsStability s{};
  CHECK(ts_model_evaluate(m.get(), &s) == TS_OK);
  return s;
}

void flutter(const Model &m) {
  CHECK(close_rel(evaluate(m).flutter_speed, 31.149, 5e-4));
  const std::vector<double> c2{-45.0, 45.0, 45.0};
  CHECK(ts_model_set_layup(m.get(), c2.data(), c2.size()) == TS_OK);
  const TsStability s = evaluate(m);
  std::printf("C++: C2 flutter %.4f m/s\n", s.flutter_speed);
  CHECK(close_rel(s.flutter_speed, 39.470, 5e-4));
  CHECK(std::isinf(s.divergence_speed));
  const std::vector<double> c1{0.0, -45.0, 45.0};
  CHECK(ts_model_set_layup(m.get(), c1.data(), c1.size()) == TS_OK);
}

void state_matrix(const Model &m, const char *path) {
  std::ifstream f(path);
  std::size_t dim = 0;
  double v = 0.0;
  CHECK(static_cast<bool>(f >> dim >> v));
  CHECK(dim == ts_model_state_dim(m.get()));
  std::vector<double> s(dim * dim);
  CHECK(ts_model_state_matrix(m.get(), v, s.data(), s.size()) == TS_OK);
  std::size_t bad = 0;
  for (double &x : s) {
    double want = NAN;
    f >> want;
    bad += x != want;
  }
  CHECK(bad == 0);
  for (std::size_t i = 0; i < dim / 2; ++i)
    for (std::size_t j = 0; j < dim; ++j) bad += s[i * dim + j] != (j == dim / 2 + i ? 1.0 : 0.0);
  CHECK(bad == 0);
}

// Free response from a 1 mm tip deflection: the envelope of the tip deflection between t = 1 s
// and t = 3 s decays (25 m/s) or grows (35 m/s) at the rate of the slowest root of all.
void free_response(const Model &m) {
  for (double speed : {25.0, 35.0}) {
    CHECK(ts_model_set_parameter(m.get(), "airspeed", speed) == TS_OK);
    // The slowest root of the discretised model: at 25 m/s a 29.7 kHz Ritz mode, not the
    // converged flutter mode of max_growth_rate.
    const double sigma = evaluate(m).all_roots_max_growth_rate;
    CHECK(ts_model_reset_tip_deflection(m.get(), 1e-3) == TS_OK);
    const double dt = 1e-4;
    std::vector<double> w;
    for (int k = 0; k < 30000; ++k) {
      CHECK(ts_model_step(m.get(), dt) == TS_OK);
      w.push_back(std::fabs(output(m, "tip_deflection")));
    }
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int np = 0;
    for (std::size_t k = 10000; k + 1 < w.size(); ++k) {
      if (w[k] > w[k - 1] && w[k] >= w[k + 1]) {
        const double t = (k + 1) * dt, y = std::log(w[k]);
        sx += t, sy += y, sxx += t * t, sxy += t * y, ++np;
      }
    }
    const double rate = (np * sxy - sx * sy) / (np * sxx - sx * sx);
    std::printf("C++: V = %.0f m/s: root %.4f 1/s, envelope %.4f 1/s\n", speed, sigma, rate);
    CHECK(np > 20 && std::fabs(rate - sigma) <= 0.03 * std::fabs(sigma));
  }
  CHECK(ts_model_set_parameter(m.get(), "airspeed", 0.0) == TS_OK);
}

void errors(const Model &m) {
  double out = 0.0, buf[4] = {};
  TsStability s{};
  CHECK_ERR(ts_model_set_parameter(nullptr, "span", 1.0), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_get_parameter(m.get(), nullptr, &out), TS_ERR_NULL_POINTER, "name");
  CHECK_ERR(ts_model_evaluate(m.get(), nullptr), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_step(nullptr, 1e-3), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_set_layup(m.get(), nullptr, 3), TS_ERR_NULL_POINTER, "half_stack_deg");
  CHECK_ERR(ts_model_get_output(m.get(), "time", nullptr), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_set_parameter(m.get(), "wingspan", 1.0), TS_ERR_UNKNOWN_NAME, "wingspan");
  CHECK_ERR(ts_model_get_output(m.get(), "lift", &out), TS_ERR_UNKNOWN_NAME, "lift");
  CHECK_ERR(ts_model_matrix(m.get(), -1, buf, 4), TS_ERR_UNKNOWN_NAME, "unknown matrix");
  CHECK_ERR(ts_model_set_parameter(m.get(), "chord", NAN), TS_ERR_INVALID_VALUE, "chord");
  CHECK_ERR(ts_model_set_parameter(m.get(), "G12", -INFINITY), TS_ERR_INVALID_VALUE, "G12");
  CHECK_ERR(ts_model_set_parameter(m.get(), "terms", 0.0), TS_ERR_INVALID_VALUE, "terms");
  CHECK_ERR(ts_model_step(m.get(), INFINITY), TS_ERR_INVALID_VALUE, "dt");
  CHECK_ERR(ts_model_state_matrix(m.get(), 1.0, buf, 4), TS_ERR_BUFFER_TOO_SMALL, "2304");
  CHECK_ERR(ts_model_matrix(m.get(), TS_MATRIX_A, buf, 4), TS_ERR_BUFFER_TOO_SMALL, "576");
  CHECK(ts_model_set_parameter(m.get(), "airspeed", 100.0) == TS_OK);
  CHECK_ERR(ts_model_step(m.get(), 1e4), TS_ERR_NUMERICAL, "not finite");
  CHECK(ts_model_set_parameter(m.get(), "airspeed", 0.0) == TS_OK);
  double chord = 0.0;
  CHECK(ts_model_get_parameter(m.get(), "chord", &chord) == TS_OK && chord == 0.0762);
  CHECK(ts_model_evaluate(m.get(), &s) == TS_OK && close_rel(s.flutter_speed, 31.149, 5e-4));
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s EXPECTED_STATE_MATRIX\n", argv[0]);
    return 2;
  }
  CHECK(std::string(ts_version()) == std::to_string(TOWSTEER_VERSION_MAJOR) + "." +
                                         std::to_string(TOWSTEER_VERSION_MINOR) + "." +
                                         std::to_string(TOWSTEER_VERSION_PATCH));
  Model m(ts_model_new());
  CHECK(m != nullptr);
  if (!m) return 1;
  flutter(m);
  state_matrix(m, argv[1]);
  free_response(m);
  errors(m);
  if (failures != 0) {
    std::fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  std::printf("all C++ checks passed\n");
  return 0;
}
