/* A host of the FMI 3.0 interface of libtowsteer.so, compiled against the standard's own
 * headers (tests/c/fmi3/, from modelica/fmi-standard v3.0.2) by cdylib/tests/it/fmi3_host.rs
 * and run under valgrind:
 *
 *     fmi3_host RESOURCE_DIR/ TOKEN N
 *
 * RESOURCE_DIR holds the resources of an FMU exported for FMI 3.0 Co-Simulation and Model
 * Exchange with N = 4M continuous states. The host
 *   - instantiates Co-Simulation, sets several variables in one fmi3SetFloat64 (an array of
 *     value references and values), reads the array outputs state_matrix (N x N) and
 *     input_matrix (N x 1), steps, saves the FMU state, steps on, restores it and checks that
 *     the same steps give the same values bit for bit, through serialisation too, makes illegal
 *     calls (each must return fmi3Error and log an error), terminates and frees;
 *   - instantiates Model Exchange, sets the continuous-state array, and checks that its
 *     derivatives are state_matrix * x + input_matrix * gust as read from the arrays, and that
 *     the directional derivative of der(q_dot) along a seed on q_dot is a column of the matrix.
 * It prints "fmi3 host: ok" and exits 0 when every check passes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

/* Value references (towsteer-fmi, fmi/src/variables.rs). */
enum {
    VR_T0 = 0,
    VR_W0 = 3,
    VR_AIRSPEED = 4,
    VR_GUST = 5,
    VR_TIP_DEFLECTION = 6,
    VR_ROOT_BENDING_MOMENT = 23,
    VR_STATE_MATRIX = 26,
    VR_INPUT_MATRIX = 27,
    VR_QDOT = 33,
    VR_DER_QDOT = 35
};

static int failures = 0;
static int errors_logged = 0;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env;
    if (status == fmi3Error) {
        errors_logged++;
        if (strcmp(category, "logStatusError") != 0) {
            printf("error logged in category %s\n", category);
            failures++;
        }
    }
    (void)message;
}

#define CHECK(cond)                                                                              \
    do {                                                                                         \
        if (!(cond)) {                                                                           \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);                      \
            failures++;                                                                          \
        }                                                                                        \
    } while (0)

#define OK(call) CHECK((call) == fmi3OK)

/* The call must return fmi3Error and log an error. */
#define ILLEGAL(call)                                                                            \
    do {                                                                                         \
        int before = errors_logged;                                                              \
        CHECK((call) == fmi3Error);                                                              \
        CHECK(errors_logged > before);                                                           \
    } while (0)

static double step_and_read(fmi3Instance c, double *t, int steps) {
    fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
    fmi3Float64 last = 0.0;
    const fmi3ValueReference tip = VR_TIP_DEFLECTION;
    fmi3Float64 w = NAN;
    for (int k = 0; k < steps; k++) {
        OK(fmi3DoStep(c, *t, 1e-3, fmi3True, &event, &terminate, &early, &last));
        CHECK(!event && !terminate && !early);
        *t += 1e-3;
    }
    CHECK(fabs(last - *t) < 1e-12);
    OK(fmi3GetFloat64(c, &tip, 1, &w, 1));
    return w;
}

static void co_simulation(const char *resources, const char *token, size_t n) {
    fmi3Instance c = fmi3InstantiateCoSimulation("host-cs", token, resources, fmi3False, fmi3True,
                                                 fmi3False, fmi3False, NULL, 0, NULL, logger, NULL);
    CHECK(c != NULL);
    if (!c) return;
    CHECK(strcmp(fmi3GetVersion(), fmi3Version) == 0);
    /* Several variables in one call. */
    const fmi3ValueReference vrs[] = {VR_T0, VR_W0, VR_AIRSPEED};
    const fmi3Float64 values[] = {-13.84, 2e-3, 30.0};
    OK(fmi3SetFloat64(c, vrs, 3, values, 3));
    OK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    OK(fmi3ExitInitializationMode(c));
    fmi3Float64 back[3];
    OK(fmi3GetFloat64(c, vrs, 3, back, 3));
    CHECK(back[0] == -13.84 && back[1] == 2e-3 && back[2] == 30.0);
    /* The arrays: one call, concatenated. */
    double *arrays = malloc((n * n + n) * sizeof(double));
    const fmi3ValueReference matrices[] = {VR_STATE_MATRIX, VR_INPUT_MATRIX};
    OK(fmi3GetFloat64(c, matrices, 2, arrays, n * n + n));
    /* S(V) = [0, I; ...]: the upper right block is the identity. */
    size_t half = n / 2;
    CHECK(arrays[0 * n + half] == 1.0 && arrays[1 * n + half] == 0.0);
    CHECK(arrays[n * n + 0] == 0.0 && arrays[n * n + n - 1] != 0.0);
    free(arrays);
    ILLEGAL(fmi3GetFloat64(c, matrices, 2, back, 3));
    OK(fmi3Reset(c));
    OK(fmi3SetFloat64(c, vrs, 3, values, 3));
    OK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    OK(fmi3ExitInitializationMode(c));
    double t = 0.0;
    double w = step_and_read(c, &t, 100);
    CHECK(isfinite(w) && w != 2e-3);
    /* Save, go on, restore, repeat: the same values bit for bit; through bytes too. */
    fmi3FMUState state = NULL;
    OK(fmi3GetFMUState(c, &state));
    size_t size = 0;
    OK(fmi3SerializedFMUStateSize(c, state, &size));
    fmi3Byte *bytes = malloc(size);
    OK(fmi3SerializeFMUState(c, state, bytes, size));
    double t0 = t;
    double first = step_and_read(c, &t, 50);
    OK(fmi3SetFMUState(c, state));
    t = t0;
    CHECK(step_and_read(c, &t, 50) == first);
    fmi3FMUState restored = NULL;
    OK(fmi3DeserializeFMUState(c, bytes, size, &restored));
    OK(fmi3SetFMUState(c, restored));
    t = t0;
    CHECK(step_and_read(c, &t, 50) == first);
    bytes[size / 2] ^= 1;
    fmi3FMUState corrupt = NULL;
    ILLEGAL(fmi3DeserializeFMUState(c, bytes, size, &corrupt));
    CHECK(corrupt == NULL);
    free(bytes);
    OK(fmi3FreeFMUState(c, &state));
    OK(fmi3FreeFMUState(c, &restored));
    CHECK(state == NULL && restored == NULL);
    OK(fmi3Reset(c));
    OK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    OK(fmi3ExitInitializationMode(c));
    /* The root bending moment is an output. */
    const fmi3ValueReference moment = VR_ROOT_BENDING_MOMENT;
    fmi3Float64 m = NAN;
    OK(fmi3GetFloat64(c, &moment, 1, &m, 1));
    CHECK(isfinite(m) && m != 0.0);
    /* Illegal calls: fmi3Error and a logged error each. */
    fmi3Boolean b = fmi3False;
    fmi3Float64 last = 0.0;
    ILLEGAL(fmi3DoStep(c, 5.0, 1e-3, fmi3True, &b, &b, &b, &last));
    OK(fmi3Reset(c));
    ILLEGAL(fmi3EnterEventMode(c));
    OK(fmi3Reset(c));
    ILLEGAL(fmi3ExitInitializationMode(c));
    OK(fmi3Reset(c));
    fmi3Int32 i32 = 0;
    ILLEGAL(fmi3GetInt32(c, vrs, 1, &i32, 1));
    OK(fmi3Reset(c));
    OK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    OK(fmi3ExitInitializationMode(c));
    OK(fmi3Terminate(c));
    ILLEGAL(fmi3Terminate(c));
    fmi3FreeInstance(c);
    fmi3FreeInstance(NULL);
}

static void model_exchange(const char *resources, const char *token, size_t n) {
    fmi3Instance c =
        fmi3InstantiateModelExchange("host-me", token, resources, fmi3False, fmi3False, NULL, logger);
    CHECK(c != NULL);
    if (!c) return;
    size_t count = 0;
    OK(fmi3GetNumberOfContinuousStates(c, &count));
    CHECK(count == n);
    const fmi3ValueReference inputs[] = {VR_AIRSPEED, VR_GUST};
    const fmi3Float64 values[] = {22.0, 0.4};
    OK(fmi3EnterInitializationMode(c, fmi3True, 1e-8, 0.0, fmi3False, 0.0));
    OK(fmi3SetFloat64(c, inputs, 2, values, 2));
    OK(fmi3ExitInitializationMode(c));
    fmi3Boolean flags[5];
    fmi3Float64 next = 0.0;
    OK(fmi3UpdateDiscreteStates(c, &flags[0], &flags[1], &flags[2], &flags[3], &flags[4], &next));
    CHECK(!flags[0] && !flags[1] && !flags[4]);
    OK(fmi3EnterContinuousTimeMode(c));
    double *x = malloc(n * sizeof(double));
    double *d = malloc(n * sizeof(double));
    double *s = malloc((n * n + n) * sizeof(double));
    OK(fmi3GetContinuousStates(c, x, n));
    for (size_t i = 0; i < n; i++) x[i] += 1e-4 * cos((double)i);
    OK(fmi3SetTime(c, 0.01));
    OK(fmi3SetContinuousStates(c, x, n));
    OK(fmi3GetContinuousStateDerivatives(c, d, n));
    const fmi3ValueReference matrices[] = {VR_STATE_MATRIX, VR_INPUT_MATRIX};
    OK(fmi3GetFloat64(c, matrices, 2, s, n * n + n));
    for (size_t i = 0; i < n; i++) {
        double want = s[n * n + i] * values[1], scale = 1e-300;
        for (size_t j = 0; j < n; j++) {
            want += s[i * n + j] * x[j];
            scale += fabs(s[i * n + j] * x[j]);
        }
        CHECK(fabs(d[i] - want) <= 1e-12 * scale);
    }
    /* d der(q_dot) / d q_dot along the unit seed on element 2: column half + 2, lower rows. */
    size_t half = n / 2;
    double *seed = calloc(half, sizeof(double));
    double *sens = malloc(half * sizeof(double));
    seed[2] = 1.0;
    const fmi3ValueReference unknown = VR_DER_QDOT, known = VR_QDOT;
    OK(fmi3GetDirectionalDerivative(c, &unknown, 1, &known, 1, seed, half, sens, half));
    for (size_t i = 0; i < half; i++) CHECK(sens[i] == s[(half + i) * n + half + 2]);
    ILLEGAL(fmi3SetContinuousStates(c, x, n - 1));
    OK(fmi3Reset(c));
    ILLEGAL(fmi3SetContinuousStates(c, x, n));
    free(x);
    free(d);
    free(s);
    free(seed);
    free(sens);
    fmi3FreeInstance(c);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        printf("usage: fmi3_host RESOURCE_DIR/ TOKEN N\n");
        return 2;
    }
    size_t n = (size_t)strtoul(argv[3], NULL, 10);
    co_simulation(argv[1], argv[2], n);
    model_exchange(argv[1], argv[2], n);
    /* A token of other resources is refused, with the reason logged. */
    int before = errors_logged;
    CHECK(fmi3InstantiateCoSimulation("x", "{0}", argv[1], fmi3False, fmi3False, fmi3False,
                                      fmi3False, NULL, 0, NULL, logger, NULL) == NULL);
    CHECK(errors_logged > before);
    if (failures) {
        printf("fmi3 host: %d checks failed\n", failures);
        return 1;
    }
    printf("fmi3 host: ok (%d errors logged as expected)\n", errors_logged);
    return 0;
}
