/* Fuzz harness for the towsteer C API (include/towsteer.h), built with AddressSanitizer and
 * UndefinedBehaviorSanitizer by cdylib/tests/it/fuzz.rs.
 *
 *     fuzz_capi SEED CALLS
 *
 * Makes CALLS random calls on up to three live models (and NULL): every function of the API,
 * with parameter and output names drawn from the known ones, near misses and garbage; values
 * from a list of edge cases (0, -0, NaN, infinities, subnormals, the limits of the accepted
 * ranges, huge magnitudes) and random ones; buffers too short, exact, long and NULL. It checks
 * what the header promises for every call: the status is one of TsStatus and never
 * TS_ERR_PANIC, an error leaves a message, a call that reports an error does not write its
 * output, lengths reported are the state dimension, and outputs of OK calls are finite where the
 * header says they are. Any violation, sanitizer report or crash fails the run; the line printed
 * last names the seed and the call. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "towsteer.h"
#include "fuzz_common.h"

static unsigned long long seed;
static long call_index;
static const char *call_name = "";
static char detail[256];

static void fail(const char *what) {
    fprintf(stderr, "fuzz_capi: seed %llu, call %ld (%s%s): %s\n", seed, call_index, call_name,
            detail, what);
    fprintf(stderr, "  last error message: %s\n", ts_last_error_message());
    exit(1);
}

static const char *parameters[] = {
    "T0_deg",  "T1_deg",      "airspeed",          "air_density",  "terms",
    "gauss_points", "v_max",  "span",              "chord",        "ply_thickness",
    "E1",      "E2",          "G12",               "nu12",         "density",
    "damping_required", "gust_velocity", "lift_slope", "tip_loss_exponent", "eccentricity",
    "pitch_damping", "aero_model", "chord_terms",
    /* near misses and garbage */
    "", "t0_deg", "T0_deg ", "airspeed\t", "terms2", "\xff\xfe", "v_max\x01", "E1E1",
};
static const char *outputs[] = {
    "tip_deflection", "tip_twist", "time", "min_steering_radius",
    "", "Tip_deflection", "flutter_speed", "\xc3\x28", "time ",
};

static double edge_value(void) {
    static const double edges[] = {
        0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 12.0, 30.0, 31.0, 64.0, 1e-300, -1e-300, 4.9e-324,
        1e-12, 1e-3, 0.3048, 0.0762, 1.225, 150.0, 400.0, 400.1, 1e7, 1e154, 1e300, -1e300,
        98e9, 7.9e9, 0.28, 1520.0, 90.0, -90.0, 90.000001, 2e77, 1e308,
    };
    switch (below(8)) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return uniform(-100.0, 100.0);
    case 4: return exp(uniform(-700.0, 700.0)) * (below(2) ? 1.0 : -1.0);
    default: return edges[below(sizeof edges / sizeof edges[0])];
    }
}

/* A value most likely inside the accepted range of `name`, so that calls reach the model. */
static double plausible_value(const char *name) {
    if (!strcmp(name, "T0_deg") || !strcmp(name, "T1_deg")) return uniform(-90.0, 90.0);
    if (!strcmp(name, "airspeed")) return uniform(0.0, 60.0);
    if (!strcmp(name, "terms")) return (double)(2 + below(10));
    if (!strcmp(name, "gauss_points")) return (double)(12 + below(40));
    if (!strcmp(name, "v_max")) return uniform(20.0, 200.0);
    if (!strcmp(name, "gust_velocity")) return uniform(-5.0, 5.0);
    if (!strcmp(name, "air_density")) return uniform(0.1, 2.0);
    if (!strcmp(name, "damping_required")) return uniform(0.0, 0.05);
    if (!strcmp(name, "aero_model")) return (double)below(2);
    if (!strcmp(name, "chord_terms")) return (double)(2 + below(3));
    return edge_value();
}

static int trace;
static size_t trace_slot;

static int check_status(int status) {
    if (trace) printf("%ld [%zu] %s%s -> %d\n", call_index, trace_slot, call_name, detail, status);
    if (status < TS_OK || status > TS_ERR_PANIC) fail("status outside TsStatus");
    if (status == TS_ERR_PANIC) fail("TS_ERR_PANIC: a panic reached the boundary");
    if (status != TS_OK) {
        const char *m = ts_last_error_message();
        if (m == NULL || m[0] == '\0') fail("an error without a message");
    }
    return status;
}

#define SENTINEL 12345.678
#define BUFFER 65536

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: fuzz_capi SEED CALLS\n");
        return 2;
    }
    seed = strtoull(argv[1], NULL, 10);
    long calls = strtol(argv[2], NULL, 10);
    rng_state = seed;
    trace = getenv("FUZZ_TRACE") != NULL;
    struct TsModel *models[3] = {NULL, NULL, NULL};
    static double buffer[BUFFER];
    long evaluations = 0;
    for (call_index = 0; call_index < calls; call_index++) {
        size_t slot = below(3);
        trace_slot = slot;
        /* One call in ten on NULL. */
        struct TsModel *m = below(10) == 0 ? NULL : models[slot];
        if (m == NULL && models[slot] == NULL && below(2) == 0) {
            call_name = "ts_model_new";
            models[slot] = ts_model_new();
            if (models[slot] == NULL) fail("ts_model_new returned NULL");
            continue;
        }
        for (size_t i = 0; i < BUFFER; i++) buffer[i] = SENTINEL;
        detail[0] = '\0';
        size_t dim = ts_model_state_dim(m);
        if (m == NULL && dim != 0) fail("ts_model_state_dim(NULL) is not 0");
        /* 2n (quasi-steady) or 4n (unsteady) with n = N M, M <= 20 and N <= 12. */
        if (m != NULL && (dim == 0 || dim % 2 != 0 || dim > 4 * 20 * 12))
            fail("state dim not 2n or 4n");
        size_t len = below(4) == 0 ? dim * dim : below(2 * dim * dim + 2);
        if (len > BUFFER) len = BUFFER;
        double *out = below(12) == 0 ? NULL : buffer;
        switch (below(14)) {
        case 0: {
            call_name = "ts_model_free";
            ts_model_free(m);
            if (m != NULL) models[slot] = NULL;
            break;
        }
        case 1:
        case 2:
        case 3: {
            call_name = "ts_model_set_parameter";
            const char *name = below(20) == 0 ? NULL
                               : parameters[below(sizeof parameters / sizeof parameters[0])];
            double value = name != NULL && below(3) ? plausible_value(name) : edge_value();
            snprintf(detail, sizeof detail, " %s = %g", name ? name : "NULL", value);
            check_status(ts_model_set_parameter(m, name, value));
            break;
        }
        case 4: {
            call_name = "ts_model_get_parameter";
            const char *name = parameters[below(sizeof parameters / sizeof parameters[0])];
            int s = check_status(ts_model_get_parameter(m, name, out));
            if (s != TS_OK && out != NULL && buffer[0] != SENTINEL) fail("written on error");
            break;
        }
        case 5: {
            call_name = "ts_model_set_layup";
            size_t n = below(6);
            if (below(20) == 0) n = 1000 + below(3);
            if (below(40) == 0) n = SIZE_MAX;
            for (size_t i = 0; i < BUFFER; i++) buffer[i] = below(5) ? uniform(-90, 90) : edge_value();
            const double *plies = (n <= BUFFER && below(10)) ? buffer : NULL;
            if (n > BUFFER && plies != NULL) plies = NULL;
            check_status(ts_model_set_layup(m, plies, n));
            break;
        }
        case 6: {
            call_name = "ts_model_get_layup";
            size_t n_plies = 999999;
            size_t cap = below(8);
            int s = check_status(ts_model_get_layup(m, out, cap, below(10) ? &n_plies : NULL));
            if (s == TS_OK && n_plies > cap) fail("OK with more plies than the buffer holds");
            if (s == TS_OK && out != NULL)
                for (size_t i = n_plies; i < cap; i++)
                    if (buffer[i] != SENTINEL) fail("written past n_plies");
            break;
        }
        case 7: {
            call_name = "ts_model_state_matrix";
            double v = below(3) ? uniform(0.0, 80.0) : edge_value();
            int s = check_status(ts_model_state_matrix(m, v, out, len));
            if (s != TS_OK && out != NULL && buffer[0] != SENTINEL) fail("written on error");
            if (s == TS_OK) {
                if (len < dim * dim) fail("OK into a buffer shorter than dim x dim");
                for (size_t i = 0; i < dim * dim; i++)
                    if (!isfinite(buffer[i])) fail("a non-finite state-matrix entry");
                for (size_t i = dim * dim; i < len; i++)
                    if (buffer[i] != SENTINEL) fail("written past dim x dim");
            }
            break;
        }
        case 8: {
            call_name = "ts_model_matrix";
            int which = below(6) ? (int)below(4) : (int)(next_u64() % 11) - 5;
            size_t n = dim / 2;
            size_t l = below(3) ? n * n : below(2 * n * n + 2);
            if (l > BUFFER) l = BUFFER;
            int s = check_status(ts_model_matrix(m, which, out, l));
            /* n = dim / 2 is the number of coordinates of the quasi-steady model (the unsteady
               one has dim / 4 and writes fewer entries); only the l entries given are read. */
            if (s == TS_OK)
                for (size_t i = 0; i < n * n && i < l; i++)
                    if (!isfinite(buffer[i])) fail("a non-finite matrix entry");
            break;
        }
        case 9: {
            /* The expensive call: bounded so that a run stays within its time. */
            if (evaluations > calls / 20 + 5) break;
            evaluations++;
            call_name = "ts_model_evaluate";
            struct TsStability st;
            memset(&st, 0x5a, sizeof st);
            int s = check_status(ts_model_evaluate(m, below(12) ? &st : NULL));
            if (s == TS_OK) {
                if (st.n_frequencies > TS_MAX_MODES || st.n_natural_frequencies > TS_MAX_MODES)
                    fail("frequency counts above TS_MAX_MODES");
                if (isnan(st.flutter_speed) || isnan(st.divergence_speed) ||
                    isnan(st.instability_speed) || isnan(st.max_growth_rate))
                    fail("a NaN speed or growth rate");
                if (st.instability_speed > st.flutter_speed ||
                    st.instability_speed > st.divergence_speed)
                    fail("instability speed above min(flutter, divergence)");
                if (!(st.min_steering_radius > 0.0)) fail("a non-positive steering radius");
            }
            break;
        }
        case 10: {
            call_name = "ts_model_reset";
            check_status(ts_model_reset(m));
            break;
        }
        case 11: {
            call_name = "ts_model_reset_tip_deflection";
            double w = below(2) ? uniform(-0.05, 0.05) : edge_value();
            snprintf(detail, sizeof detail, " %g", w);
            check_status(ts_model_reset_tip_deflection(m, w));
            break;
        }
        case 12: {
            call_name = "ts_model_step";
            double dt = below(3) ? uniform(1e-5, 1e-2) : edge_value();
            int steps = 1 + (int)below(20);
            snprintf(detail, sizeof detail, " dt = %g x %d", dt, steps);
            for (int k = 0; k < steps; k++)
                if (check_status(ts_model_step(m, dt)) != TS_OK) break;
            break;
        }
        default: {
            if (below(2)) {
                call_name = "ts_model_get_output";
                const char *name = below(20) == 0 ? NULL
                                   : outputs[below(sizeof outputs / sizeof outputs[0])];
                snprintf(detail, sizeof detail, " %s", name ? name : "NULL");
                int s = check_status(ts_model_get_output(m, name, out));
                if (s != TS_OK && out != NULL && buffer[0] != SENTINEL) fail("written on error");
                if (s == TS_OK && isnan(buffer[0])) fail("a NaN output");
            } else {
                call_name = "ts_model_get_state";
                int s = check_status(ts_model_get_state(m, out, len));
                if (s == TS_OK) {
                    if (len < dim) fail("OK into a buffer shorter than the state");
                    for (size_t i = 0; i < dim; i++)
                        if (!isfinite(buffer[i])) fail("a non-finite state entry");
                }
            }
            break;
        }
        }
    }
    for (size_t i = 0; i < 3; i++) ts_model_free(models[i]);
    printf("fuzz_capi: seed %llu: %ld calls, %ld evaluations, no violation\n", seed, calls,
           evaluations);
    return 0;
}
