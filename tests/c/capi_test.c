/*
 * C99 test of the towsteer C API (include/towsteer.h + libtowsteer.so only).
 *
 * Usage: capi_test EXPECTED_S
 *   EXPECTED_S: text file "dim speed" then dim*dim entries of the Rust core's state matrix
 *   S(V) (row-major, %.17g), written by cdylib/tests/c_programs.rs.
 *
 * Reference values: docs/model.md section 8 (two independent implementations, M = 12,
 * 64 Gauss points): C1 [0/-45/45]s flutter 31.149 m/s, divergence 75.63 m/s;
 * C2 [-45/45/45]s flutter 39.470 m/s, no divergence below 150 m/s. Tolerance 0.05 %.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "towsteer.h"

static int failures = 0;

#define CHECK(cond)                                                                   \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n", __FILE__, __LINE__, \
              #cond, ts_last_error_message());                                        \
      failures++;                                                                     \
    }                                                                                 \
  } while (0)

/* The call fails with `code` and the last error message contains `needle`. */
#define CHECK_ERR(call, code, needle)                                                  \
  do {                                                                                 \
    int rc_ = (call);                                                                  \
    const char *msg_ = ts_last_error_message();                                        \
    if (rc_ != (code) || strstr(msg_, (needle)) == NULL) {                             \
      fprintf(stderr, "%s:%d: %s returned %d (expected %d), message \"%s\" lacks \"%s\"\n", \
              __FILE__, __LINE__, #call, rc_, (int)(code), msg_, (needle));           \
      failures++;                                                                      \
    }                                                                                  \
  } while (0)

static int close_rel(double a, double b, double rel) { return fabs(a - b) <= rel * fabs(b); }

static double param(const TsModel *m, const char *name) {
  double v = NAN;
  CHECK(ts_model_get_parameter(m, name, &v) == TS_OK);
  return v;
}

static double output(const TsModel *m, const char *name) {
  double v = NAN;
  CHECK(ts_model_get_output(m, name, &v) == TS_OK);
  return v;
}

static void test_version(void) {
  char expected[64];
  snprintf(expected, sizeof expected, "%d.%d.%d", TOWSTEER_VERSION_MAJOR, TOWSTEER_VERSION_MINOR,
           TOWSTEER_VERSION_PATCH);
  CHECK(strcmp(ts_version(), expected) == 0);
}

static void test_flutter(TsModel *m) {
  TsStability s;
  CHECK(ts_model_evaluate(m, &s) == TS_OK);
  printf("C1: flutter %.4f m/s at %.3f Hz, divergence %.3f m/s\n", s.flutter_speed,
         s.flutter_frequency_hz, s.divergence_speed);
  CHECK(close_rel(s.flutter_speed, 31.149, 5e-4));
  CHECK(close_rel(s.divergence_speed, 75.63, 5e-4));
  CHECK(s.instability_speed == s.flutter_speed);
  CHECK(s.n_natural_frequencies == TS_MAX_MODES);
  CHECK(close_rel(s.natural_frequencies_hz[0], 9.997, 5e-4));
  /* At V = 0 the roots are +-i omega: the frequencies are the natural ones, damping 0. */
  CHECK(close_rel(s.frequencies_hz[0], s.natural_frequencies_hz[0], 1e-9));
  CHECK(fabs(s.min_damping_ratio) < 1e-9);

  const double c2[3] = {-45.0, 45.0, 45.0};
  CHECK(ts_model_set_layup(m, c2, 3) == TS_OK);
  CHECK(ts_model_evaluate(m, &s) == TS_OK);
  printf("C2: flutter %.4f m/s at %.3f Hz\n", s.flutter_speed, s.flutter_frequency_hz);
  CHECK(close_rel(s.flutter_speed, 39.470, 5e-4));
  CHECK(isinf(s.divergence_speed) && s.divergence_speed > 0);
  double layup[3];
  size_t n = 0;
  CHECK(ts_model_get_layup(m, layup, 3, &n) == TS_OK && n == 3 && layup[0] == -45.0);
  const double c1[3] = {0.0, -45.0, 45.0};
  CHECK(ts_model_set_layup(m, c1, 3) == TS_OK);

  /* Straight fibres: no steering; the C1 optimum turns its 0-degree ply at R = s / |T1 - T0|. */
  CHECK(isinf(s.min_steering_radius));
  CHECK(ts_model_set_parameter(m, "T0_deg", -13.84) == TS_OK);
  CHECK(ts_model_set_parameter(m, "T1_deg", 62.83) == TS_OK);
  CHECK(ts_model_evaluate(m, &s) == TS_OK);
  CHECK(close_rel(s.min_steering_radius, 0.3048 / (76.67 * 3.14159265358979323846 / 180.0), 1e-12));
  double radius = 0.0;
  CHECK(ts_model_get_output(m, "min_steering_radius", &radius) == TS_OK);
  CHECK(radius == s.min_steering_radius);
  CHECK(ts_model_set_parameter(m, "T0_deg", 0.0) == TS_OK);
  CHECK(ts_model_set_parameter(m, "T1_deg", 0.0) == TS_OK);

  /* C1's flutter mode is converged in M: no flag, an empty warning (issue 17). */
  CHECK(isnan(output(m, "unconverged_modes_unstable_below")));
  char warning[512];
  size_t needed = 0;
  CHECK(ts_model_warning(m, warning, sizeof warning, &needed) == TS_OK);
  CHECK(needed == 1 && warning[0] == '\0');
  CHECK_ERR(ts_model_warning(m, warning, 0, &needed), TS_ERR_BUFFER_TOO_SMALL, "needs 1");

  /* The margin at 35 m/s (above flutter) is negative. */
  CHECK(ts_model_set_parameter(m, "airspeed", 35.0) == TS_OK);
  CHECK(ts_model_evaluate(m, &s) == TS_OK);
  CHECK(s.min_damping_ratio < 0.0 && s.max_growth_rate > 0.0 && s.airspeed == 35.0);
  CHECK(ts_model_set_parameter(m, "airspeed", 0.0) == TS_OK);
}

static void test_state_matrix(TsModel *m, const char *expected_path) {
  const size_t dim = ts_model_state_dim(m), n = dim / 2;
  CHECK(dim == 48);
  double *s = malloc(dim * dim * sizeof *s);
  double *a = malloc(n * n * sizeof *a), *c = malloc(n * n * sizeof *c);
  double *e = malloc(n * n * sizeof *e);
  if (!s || !a || !c || !e) abort();

  FILE *f = fopen(expected_path, "r");
  CHECK(f != NULL);
  size_t fdim = 0;
  double v = 0.0;
  if (f && fscanf(f, "%zu %lf", &fdim, &v) == 2 && fdim == dim) {
    CHECK(ts_model_state_matrix(m, v, s, dim * dim) == TS_OK);
    size_t bad = 0;
    for (size_t i = 0; i < dim * dim; i++) {
      double x;
      if (fscanf(f, "%lf", &x) != 1 || x != s[i]) bad++;
    }
    CHECK(bad == 0);
  } else {
    CHECK(!"cannot read the expected state matrix");
  }
  if (f) fclose(f);

  /* Structure of Eq. 20: upper half [0 I], lower-left block A^-1 (rho V^2 C + E) = -S21. */
  const double speed = 20.0, rho = param(m, "air_density");
  CHECK(ts_model_state_matrix(m, speed, s, dim * dim) == TS_OK);
  size_t bad = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < dim; j++) bad += s[i * dim + j] != (j == n + i ? 1.0 : 0.0);
  CHECK(bad == 0);
  CHECK(ts_model_matrix(m, TS_MATRIX_A, a, n * n) == TS_OK);
  CHECK(ts_model_matrix(m, TS_MATRIX_C, c, n * n) == TS_OK);
  CHECK(ts_model_matrix(m, TS_MATRIX_E, e, n * n) == TS_OK);
  double worst = 0.0, scale = 0.0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) {
      double lhs = 0.0, rhs = -(rho * speed * speed * c[i * n + j] + e[i * n + j]);
      for (size_t k = 0; k < n; k++) lhs += a[i * n + k] * s[(n + k) * dim + j];
      worst = fmax(worst, fabs(lhs - rhs));
      scale = fmax(scale, fabs(rhs));
    }
  CHECK(worst <= 1e-8 * scale);
  free(s);
  free(a);
  free(c);
  free(e);
}

/* Least-squares slope of log(peak |w|) against time over the peaks of |w| in [t1, t2]. */
static double envelope_rate(TsModel *m, double dt, double t1, double t2, int *peaks) {
  double prev2 = 0.0, prev1 = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int np = 0;
  const long steps = (long)(t2 / dt + 0.5);
  for (long k = 0; k < steps; k++) {
    CHECK(ts_model_step(m, dt) == TS_OK);
    double w = fabs(output(m, "tip_deflection"));
    double t = output(m, "time") - dt;
    if (k >= 2 && t >= t1 && prev1 > prev2 && prev1 >= w) {
      sx += t;
      sy += log(prev1);
      sxx += t * t;
      sxy += t * log(prev1);
      np++;
    }
    prev2 = prev1;
    prev1 = w;
  }
  *peaks = np;
  return (np * sxy - sx * sy) / (np * sxx - sx * sx);
}

static void test_free_response(TsModel *m) {
  const double dt = 1e-4;
  const double speeds[2] = {25.0, 35.0};
  for (int i = 0; i < 2; i++) {
    TsStability s;
    CHECK(ts_model_set_parameter(m, "airspeed", speeds[i]) == TS_OK);
    CHECK(ts_model_evaluate(m, &s) == TS_OK);
    CHECK(ts_model_reset_tip_deflection(m, 1e-3) == TS_OK);
    CHECK(close_rel(output(m, "tip_deflection"), 1e-3, 1e-12));
    CHECK(output(m, "time") == 0.0);
    int peaks = 0;
    const double rate = envelope_rate(m, dt, 1.0, 3.0, &peaks);
    printf("V = %.0f m/s: least-damped converged root %.4f 1/s at %.3f Hz (below %.0f Hz); "
           "of all roots %.4f 1/s; envelope %.4f 1/s (%d peaks)\n",
           speeds[i], s.max_growth_rate, s.dominant_frequency_hz, s.converged_below_hz,
           s.all_roots_max_growth_rate, rate, peaks);
    CHECK(peaks > 20);
    CHECK(s.all_roots_max_growth_rate >= s.max_growth_rate);
    CHECK(s.all_roots_min_damping_ratio <= s.min_damping_ratio);
    CHECK(s.dominant_frequency_hz <= s.converged_below_hz);
    /* The tail of a simulated response follows the slowest root of the discretised model (at
       25 m/s a 29.7 kHz Ritz mode; the converged flutter mode at 39.5 Hz decays faster). */
    CHECK(fabs(rate - s.all_roots_max_growth_rate) <= 0.03 * fabs(s.all_roots_max_growth_rate));
    CHECK(close_rel(output(m, "time"), 3.0, 1e-9));
    if (speeds[i] > 31.149) {
      CHECK(fabs(output(m, "tip_deflection")) > 1e-3);
    }
  }
  /* A steady upward gust from rest at 25 m/s bends the tip up (w is positive down). */
  CHECK(ts_model_set_parameter(m, "airspeed", 25.0) == TS_OK);
  CHECK(ts_model_set_parameter(m, "gust_velocity", 1.0) == TS_OK);
  CHECK(ts_model_reset(m) == TS_OK);
  for (int k = 0; k < 20000; k++) CHECK(ts_model_step(m, dt) == TS_OK);
  CHECK(output(m, "tip_deflection") < 0.0);
  /* Its lift is carried to the root: shear up, bending moment tip up, their ratio (the lift's
     centre) inside the span, and a nose-up torque (the lift acts ahead of the mid-chord). */
  const double shear = output(m, "root_shear"), moment = output(m, "root_bending_moment");
  CHECK(shear > 0.0 && moment > 0.0 && moment / shear < 0.3048);
  CHECK(output(m, "root_torque") > 0.0);
  CHECK(ts_model_set_parameter(m, "gust_velocity", 0.0) == TS_OK);
  /* The physical state's first half is q; the tip deflection is sum q_k0 f_k(1). */
  double x[48];
  CHECK(ts_model_get_state(m, x, 48) == TS_OK);
  CHECK(ts_model_reset(m) == TS_OK);
  CHECK(output(m, "tip_deflection") == 0.0);
  CHECK(ts_model_set_parameter(m, "airspeed", 0.0) == TS_OK);
}

static void test_errors(TsModel *m) {
  double out = 0.0, buf[4] = {0};
  size_t n = 0;
  TsStability s;
  const double layup[3] = {0.0, -45.0, 45.0};

  /* NULL pointers. */
  ts_model_free(NULL);
  CHECK(ts_model_state_dim(NULL) == 0);
  CHECK_ERR(ts_model_set_parameter(NULL, "span", 1.0), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_set_parameter(m, NULL, 1.0), TS_ERR_NULL_POINTER, "name");
  CHECK_ERR(ts_model_get_parameter(NULL, "span", &out), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_get_parameter(m, NULL, &out), TS_ERR_NULL_POINTER, "name");
  CHECK_ERR(ts_model_get_parameter(m, "span", NULL), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_set_layup(NULL, layup, 3), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_set_layup(m, NULL, 3), TS_ERR_NULL_POINTER, "half_stack_deg");
  CHECK_ERR(ts_model_get_layup(NULL, buf, 4, &n), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_get_layup(m, NULL, 4, &n), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_get_layup(m, buf, 4, NULL), TS_ERR_NULL_POINTER, "n_plies");
  CHECK_ERR(ts_model_state_matrix(NULL, 10.0, buf, 4), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_state_matrix(m, 10.0, NULL, 4), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_matrix(NULL, TS_MATRIX_A, buf, 4), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_matrix(m, TS_MATRIX_B, NULL, 4), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_evaluate(NULL, &s), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_evaluate(m, NULL), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_reset(NULL), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_reset_tip_deflection(NULL, 1e-3), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_step(NULL, 1e-3), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_get_output(NULL, "time", &out), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_get_output(m, NULL, &out), TS_ERR_NULL_POINTER, "name");
  CHECK_ERR(ts_model_get_output(m, "time", NULL), TS_ERR_NULL_POINTER, "out");
  CHECK_ERR(ts_model_get_state(NULL, buf, 4), TS_ERR_NULL_POINTER, "model");
  CHECK_ERR(ts_model_get_state(m, NULL, 48), TS_ERR_NULL_POINTER, "out");

  /* Unknown names. */
  CHECK_ERR(ts_model_set_parameter(m, "wingspan", 1.0), TS_ERR_UNKNOWN_NAME, "\"wingspan\"");
  CHECK_ERR(ts_model_get_parameter(m, "wingspan", &out), TS_ERR_UNKNOWN_NAME, "\"wingspan\"");
  CHECK_ERR(ts_model_get_output(m, "root_moment", &out), TS_ERR_UNKNOWN_NAME, "\"root_moment\"");
  CHECK_ERR(ts_model_matrix(m, 7, buf, 4), TS_ERR_UNKNOWN_NAME, "unknown matrix 7");
  CHECK_ERR(ts_model_set_parameter(m, "\xff\xfe", 1.0), TS_ERR_UNKNOWN_NAME, "UTF-8");

  /* NaN, infinite, out-of-range values: each leaves the model as it was. */
  const double before_span = param(m, "span");
  CHECK_ERR(ts_model_set_parameter(m, "span", NAN), TS_ERR_INVALID_VALUE, "span");
  CHECK_ERR(ts_model_set_parameter(m, "span", -1.0), TS_ERR_INVALID_VALUE, "span must be positive");
  CHECK_ERR(ts_model_set_parameter(m, "E1", INFINITY), TS_ERR_INVALID_VALUE, "E1");
  CHECK_ERR(ts_model_set_parameter(m, "nu12", 4.0), TS_ERR_INVALID_VALUE, "nu12");
  CHECK_ERR(ts_model_set_parameter(m, "terms", 21.0), TS_ERR_INVALID_VALUE, "terms must lie in [1, 20]");
  CHECK_ERR(ts_model_set_parameter(m, "terms", 2.5), TS_ERR_INVALID_VALUE, "terms must be a whole number");
  CHECK_ERR(ts_model_set_parameter(m, "gauss_points", 5.0), TS_ERR_INVALID_VALUE, "gauss_points");
  CHECK_ERR(ts_model_set_parameter(m, "damping_required", 0.9), TS_ERR_INVALID_VALUE, "damping_required");
  CHECK_ERR(ts_model_set_parameter(m, "airspeed", -1.0), TS_ERR_INVALID_VALUE, "airspeed");
  CHECK_ERR(ts_model_set_parameter(m, "airspeed", NAN), TS_ERR_INVALID_VALUE, "airspeed");
  CHECK_ERR(ts_model_set_parameter(m, "gust_velocity", INFINITY), TS_ERR_INVALID_VALUE, "gust_velocity");
  CHECK_ERR(ts_model_set_parameter(m, "T1_deg", 720.0), TS_ERR_INVALID_VALUE, "t1 must lie in");
  CHECK_ERR(ts_model_set_parameter(m, "v_max", 0.0), TS_ERR_INVALID_VALUE, "v_max");
  const double bad_layup[2] = {0.0, NAN};
  CHECK_ERR(ts_model_set_layup(m, bad_layup, 2), TS_ERR_INVALID_VALUE, "layup");
  CHECK_ERR(ts_model_set_layup(m, layup, 0), TS_ERR_INVALID_VALUE, "n_plies");
  CHECK_ERR(ts_model_state_matrix(m, NAN, buf, 4), TS_ERR_INVALID_VALUE, "airspeed");
  CHECK_ERR(ts_model_state_matrix(m, -5.0, buf, 4), TS_ERR_INVALID_VALUE, "airspeed");
  CHECK_ERR(ts_model_reset_tip_deflection(m, NAN), TS_ERR_INVALID_VALUE, "tip_deflection");
  CHECK_ERR(ts_model_step(m, 0.0), TS_ERR_INVALID_VALUE, "dt");
  CHECK_ERR(ts_model_step(m, -1e-3), TS_ERR_INVALID_VALUE, "dt");
  CHECK_ERR(ts_model_step(m, NAN), TS_ERR_INVALID_VALUE, "dt");
  CHECK(param(m, "span") == before_span);
  CHECK(param(m, "terms") == 12.0 && param(m, "airspeed") == 0.0);
  CHECK(param(m, "T1_deg") == 0.0 && ts_model_state_dim(m) == 48);

  /* Short buffers. */
  CHECK_ERR(ts_model_state_matrix(m, 10.0, buf, 4), TS_ERR_BUFFER_TOO_SMALL, "2304");
  CHECK_ERR(ts_model_matrix(m, TS_MATRIX_E, buf, 4), TS_ERR_BUFFER_TOO_SMALL, "576");
  CHECK_ERR(ts_model_get_state(m, buf, 4), TS_ERR_BUFFER_TOO_SMALL, "48");
  n = 0;
  CHECK_ERR(ts_model_get_layup(m, buf, 2, &n), TS_ERR_BUFFER_TOO_SMALL, "3");
  CHECK(n == 3);

  /* A response that overflows: far above flutter over a long step. */
  CHECK(ts_model_set_parameter(m, "airspeed", 100.0) == TS_OK);
  CHECK(ts_model_reset_tip_deflection(m, 1e-3) == TS_OK);
  CHECK_ERR(ts_model_step(m, 1e4), TS_ERR_NUMERICAL, "not finite");
  CHECK(output(m, "time") == 0.0 && close_rel(output(m, "tip_deflection"), 1e-3, 1e-12));
  CHECK(ts_model_set_parameter(m, "airspeed", 0.0) == TS_OK);

  /* Changing terms changes the state dimension and resets the state. */
  CHECK(ts_model_set_parameter(m, "terms", 6.0) == TS_OK);
  CHECK(ts_model_state_dim(m) == 24 && output(m, "tip_deflection") == 0.0);
  CHECK(ts_model_set_parameter(m, "terms", 12.0) == TS_OK);

  /* The aerodynamic model (issue 15): 0 quasi-steady (default), 1 unsteady with the lag states
     (4n = 96 states), which has no gust input and no flutter margins yet. */
  CHECK_ERR(ts_model_set_parameter(m, "aero_model", 2.0), TS_ERR_INVALID_VALUE,
            "aero_model must be 0 (quasi-steady) or 1 (unsteady), got 2");
  CHECK(param(m, "aero_model") == 0.0 && ts_model_state_dim(m) == 48);
  CHECK(ts_model_set_parameter(m, "aero_model", 1.0) == TS_OK);
  CHECK(param(m, "aero_model") == 1.0 && ts_model_state_dim(m) == 96);
  CHECK(ts_model_set_parameter(m, "gust_velocity", 1.0) == TS_OK);
  CHECK_ERR(ts_model_step(m, 1e-3), TS_ERR_INVALID_VALUE, "a gust input for the unsteady model is not provided yet");
  CHECK(ts_model_set_parameter(m, "gust_velocity", 0.0) == TS_OK);
  CHECK(ts_model_reset_tip_deflection(m, 1e-3) == TS_OK && ts_model_step(m, 1e-3) == TS_OK);
  CHECK(isnan(output(m, "hump_margin")));
  CHECK_ERR(ts_model_matrix(m, TS_MATRIX_B, buf, 4), TS_ERR_INVALID_VALUE, "quasi-steady");
  CHECK(ts_model_set_parameter(m, "aero_model", 0.0) == TS_OK);
  CHECK(ts_model_state_dim(m) == 48 && output(m, "tip_deflection") == 0.0);

  /* Other settings keep the physical state. */
  CHECK(ts_model_reset_tip_deflection(m, 2e-3) == TS_OK);
  CHECK(ts_model_set_parameter(m, "T0_deg", 10.0) == TS_OK);
  CHECK(close_rel(output(m, "tip_deflection"), 2e-3, 1e-9));
  CHECK(ts_model_set_parameter(m, "T0_deg", 0.0) == TS_OK);
  CHECK(ts_model_evaluate(m, &s) == TS_OK && close_rel(s.flutter_speed, 31.149, 5e-4));
}

/* The design gradients (docs/model.md section 13): d(flutter speed)/d(T0, T1) of the paper's
   C1 optimum against central differences of ts_model_evaluate over +-1e-3 degrees, to 1e-5 of
   the larger; straight fibres have no steering-radius gradient (NAN). */
static void test_gradients(TsModel *m) {
  double g[2 * TS_GRADIENT_OUTPUTS], v[TS_GRADIENT_OUTPUTS];
  CHECK(ts_model_set_parameter(m, "T0_deg", -13.84) == TS_OK);
  CHECK(ts_model_set_parameter(m, "T1_deg", 62.83) == TS_OK);
  CHECK(ts_model_gradients(m, 0.01, g, 2 * TS_GRADIENT_OUTPUTS, v, TS_GRADIENT_OUTPUTS) == TS_OK);
  CHECK(close_rel(v[TS_GRADIENT_FLUTTER_SPEED], 40.543, 5e-4));
  const double h = 1e-3;
  const char *names[2] = {"T0_deg", "T1_deg"};
  const double base[2] = {-13.84, 62.83};
  double fd[2];
  for (int j = 0; j < 2; ++j) {
    TsStability up, down;
    CHECK(ts_model_set_parameter(m, names[j], base[j] + h) == TS_OK);
    CHECK(ts_model_evaluate(m, &up) == TS_OK);
    CHECK(ts_model_set_parameter(m, names[j], base[j] - h) == TS_OK);
    CHECK(ts_model_evaluate(m, &down) == TS_OK);
    CHECK(ts_model_set_parameter(m, names[j], base[j]) == TS_OK);
    fd[j] = (up.flutter_speed - down.flutter_speed) / (2 * h);
  }
  const double scale = fmax(fabs(fd[0]), fabs(fd[1]));
  printf("C1 optimum: dV_f/dT0 = %.6f (differences %.6f), dV_f/dT1 = %.6f (%.6f) m/s per degree\n",
         g[0], fd[0], g[1], fd[1]);
  CHECK(fabs(g[0] - fd[0]) <= 1e-5 * scale && fabs(g[1] - fd[1]) <= 1e-5 * scale);
  CHECK_ERR(ts_model_gradients(m, 0.01, g, 3, NULL, 0), TS_ERR_BUFFER_TOO_SMALL, "12");
  CHECK_ERR(ts_model_gradients(m, 0.7, g, 12, NULL, 0), TS_ERR_INVALID_VALUE, "damping_ratio");
  CHECK(ts_model_set_parameter(m, "T0_deg", 0.0) == TS_OK);
  CHECK(ts_model_set_parameter(m, "T1_deg", 0.0) == TS_OK);
  CHECK(ts_model_gradients(m, 0.01, g, 12, v, 6) == TS_OK);
  CHECK(isinf(v[TS_GRADIENT_MIN_STEERING_RADIUS]) && isnan(g[2 * TS_GRADIENT_MIN_STEERING_RADIUS]));
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s EXPECTED_STATE_MATRIX\n", argv[0]);
    return 2;
  }
  test_version();
  TsModel *m = ts_model_new();
  CHECK(m != NULL);
  if (!m) return 1;
  test_flutter(m);
  test_state_matrix(m, argv[1]);
  test_free_response(m);
  test_errors(m);
  test_gradients(m);
  ts_model_free(m);
  if (failures) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  printf("all C checks passed\n");
  return 0;
}
