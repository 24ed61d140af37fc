/* Fuzz harness for the FMI 2.0 co-simulation exports of libtowsteer.so, built with
 * AddressSanitizer and UndefinedBehaviorSanitizer by cdylib/tests/it/fuzz.rs.
 *
 *     fuzz_fmi SEED CALLS GUID RESOURCE_URI N_VARIABLES
 *
 * Makes CALLS random calls of the fmi2 functions on up to two instances (and NULL) in whatever
 * state they are in: instantiation with good and bad arguments, experiment set-up with edge-case
 * times and tolerances, get/set of every type with valid, invalid and repeated value references
 * and edge-case values, steps with good and bad communication points, FMU-state get/set/free,
 * serialisation into short and exact buffers, and de-serialisation of valid, truncated and
 * mutated (bit-flipped) snapshots. The harness keeps to the host's side of the standard (it
 * never uses a freed instance or another instance's FMU state) and checks the FMU's side:
 * every status is an fmi2Status, no call reports a panic ("internal error (panic)" in the log),
 * no sanitizer report, no crash; a restored state reads back finite values. The line printed
 * last names the seed and the call. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

/* FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

fmi2Component fmi2Instantiate(fmi2String, fmi2Type, fmi2String, fmi2String,
                              const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
void fmi2FreeInstance(fmi2Component);
fmi2Status fmi2SetDebugLogging(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
fmi2Status fmi2SetupExperiment(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                               fmi2Real);
fmi2Status fmi2EnterInitializationMode(fmi2Component);
fmi2Status fmi2ExitInitializationMode(fmi2Component);
fmi2Status fmi2Terminate(fmi2Component);
fmi2Status fmi2Reset(fmi2Component);
fmi2Status fmi2GetReal(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
fmi2Status fmi2SetReal(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
fmi2Status fmi2GetInteger(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
fmi2Status fmi2SetInteger(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
fmi2Status fmi2GetBoolean(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
fmi2Status fmi2SetBoolean(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Boolean[]);
fmi2Status fmi2GetString(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
fmi2Status fmi2SetString(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
fmi2Status fmi2GetFMUstate(fmi2Component, fmi2FMUstate *);
fmi2Status fmi2SetFMUstate(fmi2Component, fmi2FMUstate);
fmi2Status fmi2FreeFMUstate(fmi2Component, fmi2FMUstate *);
fmi2Status fmi2SerializedFMUstateSize(fmi2Component, fmi2FMUstate, size_t *);
fmi2Status fmi2SerializeFMUstate(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
fmi2Status fmi2DeSerializeFMUstate(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
fmi2Status fmi2GetDirectionalDerivative(fmi2Component, const fmi2ValueReference[], size_t,
                                        const fmi2ValueReference[], size_t, const fmi2Real[],
                                        fmi2Real[]);
fmi2Status fmi2SetRealInputDerivatives(fmi2Component, const fmi2ValueReference[], size_t,
                                       const fmi2Integer[], const fmi2Real[]);
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component, const fmi2ValueReference[], size_t,
                                        const fmi2Integer[], fmi2Real[]);
fmi2Status fmi2DoStep(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
fmi2Status fmi2CancelStep(fmi2Component);
fmi2Status fmi2GetStatus(fmi2Component, fmi2StatusKind, fmi2Status *);
fmi2Status fmi2GetRealStatus(fmi2Component, fmi2StatusKind, fmi2Real *);
fmi2Status fmi2GetIntegerStatus(fmi2Component, fmi2StatusKind, fmi2Integer *);
fmi2Status fmi2GetBooleanStatus(fmi2Component, fmi2StatusKind, fmi2Boolean *);
fmi2Status fmi2GetStringStatus(fmi2Component, fmi2StatusKind, fmi2String *);

static unsigned long long seed;
static long call_index;
static const char *call_name = "";

static void fail(const char *what) {
    fprintf(stderr, "fuzz_fmi: seed %llu, call %ld (%s): %s\n", seed, call_index, call_name, what);
    exit(1);
}

static long log_lines;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    (void)name;
    char text[4096];
    va_list args;
    va_start(args, message);
    if (message == NULL) fail("logger called with a NULL message");
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    if ((int)status < fmi2OK || (int)status > fmi2Pending) fail("logged status outside fmi2Status");
    if (category == NULL) fail("logger called with a NULL category");
    if (strstr(text, "panic") != NULL) {
        fprintf(stderr, "log: %s\n", text);
        fail("a panic reached the FMI boundary");
    }
    log_lines++;
    if (getenv("FUZZ_TRACE") != NULL) printf("%ld %s: %s\n", call_index, call_name, text);
}

static fmi2Status last_status;

static fmi2Status check(fmi2Status s) {
    if ((int)s < fmi2OK || (int)s > fmi2Pending) fail("status outside fmi2Status");
    last_status = s;
    return s;
}

static double edge_value(void) {
    static const double edges[] = {
        0.0, -0.0, 1.0, -1.0, 1e-300, 4.9e-324, 1e-9, 1e-3, 0.01, 0.5, 20.0, 25.0, 150.0,
        400.0, 1e6, 1e12, 1e154, 1e300, -1e300, 90.0, -90.0, 1e308, 0.3048, 1.225, 12.0,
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

#define MAX_STATES 4
#define MAX_VR 64

struct Slot {
    fmi2Component c;
    fmi2FMUstate states[MAX_STATES];
    double time; /* the time the harness believes the instance is at */
};

/* The host's usual start: set-up, initialization, and back to the step mode. */
static void initialise(struct Slot *s) {
    call_name = "initialise";
    check(fmi2SetupExperiment(s->c, 0, 0.0, 0.0, 0, 0.0));
    check(fmi2EnterInitializationMode(s->c));
    check(fmi2ExitInitializationMode(s->c));
    s->time = 0.0;
}

static void free_states(struct Slot *s) {
    for (int k = 0; k < MAX_STATES; k++)
        if (s->states[k] != NULL) check(fmi2FreeFMUstate(s->c, &s->states[k]));
}

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: fuzz_fmi SEED CALLS GUID RESOURCE_URI N_VARIABLES\n");
        return 2;
    }
    seed = strtoull(argv[1], NULL, 10);
    long calls = strtol(argv[2], NULL, 10);
    const char *guid = argv[3];
    const char *resources = argv[4];
    unsigned n_vars = (unsigned)strtoul(argv[5], NULL, 10);
    rng_state = seed;
    fmi2CallbackFunctions functions = {logger, calloc, free, NULL, NULL};
    struct Slot slots[2];
    memset(slots, 0, sizeof slots);
    static fmi2Byte blob[1 << 16];
    static fmi2Byte mutated[1 << 16];
    size_t blob_len = 0;
    long steps = 0, ok_steps = 0, instances = 0;
    for (call_index = 0; call_index < calls; call_index++) {
        struct Slot *s = &slots[below(2)];
        if (s->c == NULL) {
            call_name = "fmi2Instantiate";
            int bad = below(6) == 0;
            const char *name = bad && below(2) ? (below(2) ? NULL : "") : "fuzz";
            int type = bad && below(2) ? (int)below(4) : fmi2CoSimulation;
            const char *g = bad && below(2) ? (below(2) ? NULL : "{00000000-bad}") : guid;
            const char *r = bad && below(3) == 0 ? (below(2) ? NULL : "file:///nonexistent") : resources;
            const fmi2CallbackFunctions *f = bad && below(4) == 0 ? NULL : &functions;
            s->c = fmi2Instantiate(name, (fmi2Type)type, g, r, f, 0, (fmi2Boolean)below(2));
            s->time = 0.0;
            instances += s->c != NULL;
            if (s->c != NULL && below(4)) initialise(s);
            continue;
        }
        fmi2Component c = below(20) == 0 ? NULL : s->c;
        fmi2ValueReference vr[MAX_VR];
        double values[MAX_VR];
        size_t nvr = below(5) == 0 ? below(MAX_VR) : 1 + below(3);
        for (size_t i = 0; i < nvr; i++) {
            vr[i] = below(10) == 0 ? (fmi2ValueReference)next_u64() : (fmi2ValueReference)below(n_vars + 2);
            values[i] = below(3) ? uniform(0.0, 40.0) : edge_value();
        }
        last_status = fmi2OK;
        switch (below(17)) {
        case 16:
            /* After errors, start over as a host would. */
            call_name = "fmi2Reset";
            if (check(fmi2Reset(s->c)) == fmi2OK) initialise(s);
            break;
        case 0:
            if (below(8)) break; /* free rarely, to reach deep states */
            call_name = "fmi2FreeInstance";
            free_states(s);
            fmi2FreeInstance(s->c);
            memset(s, 0, sizeof *s);
            break;
        case 1: {
            call_name = "fmi2SetupExperiment";
            double start = below(3) ? 0.0 : edge_value();
            double stop = below(2) ? uniform(0.0, 10.0) : edge_value();
            check(fmi2SetupExperiment(c, (fmi2Boolean)below(2), below(2) ? 1e-6 : edge_value(),
                                      start, (fmi2Boolean)below(2), stop));
            if (c != NULL && isfinite(start)) s->time = start;
            break;
        }
        case 2:
            call_name = "fmi2EnterInitializationMode";
            check(fmi2EnterInitializationMode(c));
            break;
        case 3:
            call_name = "fmi2ExitInitializationMode";
            check(fmi2ExitInitializationMode(c));
            break;
        case 4:
            call_name = below(2) ? "fmi2Terminate" : "fmi2Reset";
            check(call_name[4] == 'T' ? fmi2Terminate(c) : fmi2Reset(c));
            if (call_name[4] == 'R') s->time = 0.0;
            break;
        case 5:
            call_name = "fmi2SetReal";
            check(fmi2SetReal(c, below(30) ? vr : NULL, nvr, below(30) ? values : NULL));
            break;
        case 6:
        case 7: {
            call_name = "fmi2GetReal";
            double out[MAX_VR];
            fmi2Status st = check(fmi2GetReal(c, below(30) ? vr : NULL, nvr, below(30) ? out : NULL));
            (void)st;
            break;
        }
        case 8: {
            call_name = "fmi2Get/SetInteger/Boolean/String";
            int ints[MAX_VR];
            fmi2String strs[MAX_VR];
            for (size_t i = 0; i < nvr; i++) {
                ints[i] = (int)next_u64();
                strs[i] = "x";
            }
            switch (below(6)) {
            case 0: check(fmi2GetInteger(c, vr, nvr, ints)); break;
            case 1: check(fmi2SetInteger(c, vr, nvr, ints)); break;
            case 2: check(fmi2GetBoolean(c, vr, nvr, ints)); break;
            case 3: check(fmi2SetBoolean(c, vr, nvr, ints)); break;
            case 4: check(fmi2GetString(c, vr, nvr, strs)); break;
            default: check(fmi2SetString(c, vr, nvr, strs)); break;
            }
            break;
        }
        case 9:
        case 10: {
            call_name = "fmi2DoStep";
            double h = below(3) ? uniform(1e-4, 0.05) : edge_value();
            double t = below(4) ? s->time : edge_value();
            int k = 1 + (int)below(10);
            for (int i = 0; i < k; i++) {
                fmi2Status st = check(fmi2DoStep(c, t, h, 0));
                steps++;
                if (st != fmi2OK) break;
                ok_steps++;
                t += h;
                s->time = t;
            }
            break;
        }
        case 11: {
            call_name = "fmi2GetFMUstate";
            int k = (int)below(MAX_STATES);
            /* Passing an existing state updates it (FMI 2.0, 2.1.8). */
            if (c != NULL) check(fmi2GetFMUstate(c, &s->states[k]));
            else check(fmi2GetFMUstate(NULL, &s->states[k]));
            break;
        }
        case 12: {
            call_name = "fmi2SetFMUstate";
            fmi2FMUstate st = s->states[below(MAX_STATES)];
            if (check(fmi2SetFMUstate(c, st)) == fmi2OK && c != NULL) {
                double out[MAX_VR];
                fmi2ValueReference all[MAX_VR];
                size_t n = n_vars < MAX_VR ? n_vars : MAX_VR;
                for (size_t i = 0; i < n; i++) all[i] = (fmi2ValueReference)i;
                if (check(fmi2GetReal(c, all, n, out)) == fmi2OK)
                    for (size_t i = 0; i < n; i++)
                        if (isnan(out[i])) fail("a restored state reads back NaN");
            }
            break;
        }
        case 13: {
            call_name = "fmi2FreeFMUstate";
            int k = (int)below(MAX_STATES);
            if (s->states[k] != NULL || below(2)) check(fmi2FreeFMUstate(s->c, &s->states[k]));
            break;
        }
        case 14: {
            call_name = "fmi2SerializeFMUstate";
            fmi2FMUstate st = s->states[below(MAX_STATES)];
            size_t size = 0;
            if (check(fmi2SerializedFMUstateSize(c, st, &size)) == fmi2OK && st != NULL) {
                if (size == 0 || size > sizeof blob) fail("implausible serialised size");
                size_t give = below(4) ? size : below(size + 1);
                if (check(fmi2SerializeFMUstate(c, st, blob, give)) == fmi2OK) {
                    if (give < size) fail("OK into a buffer shorter than the serialised size");
                    blob_len = size;
                }
            }
            break;
        }
        default: {
            call_name = "fmi2DeSerializeFMUstate";
            if (blob_len == 0) break;
            memcpy(mutated, blob, blob_len);
            size_t len = blob_len;
            switch (below(4)) {
            case 0: break; /* intact */
            case 1: len = below(blob_len + 1); break;
            case 2: mutated[below(blob_len)] ^= (fmi2Byte)(1u << below(8)); break;
            default:
                for (int i = 0; i < 1 + (int)below(8); i++)
                    mutated[below(blob_len)] = (fmi2Byte)next_u64();
                break;
            }
            int k = (int)below(MAX_STATES);
            check(fmi2DeSerializeFMUstate(c, mutated, len, &s->states[k]));
            break;
        }
        }
        if (last_status >= fmi2Error && s->c != NULL && below(3)) {
            /* A host recovers from an error by resetting (FMI 2.0, 2.1.5). */
            call_name = "fmi2Reset after an error";
            if (check(fmi2Reset(s->c)) == fmi2OK && below(4)) initialise(s);
        }
        if (below(50) == 0 && s->c != NULL) {
            call_name = "fmi2Get*Status";
            fmi2Status st;
            fmi2Real r;
            fmi2Integer i;
            fmi2Boolean b;
            fmi2String str;
            fmi2StatusKind kind = (fmi2StatusKind)below(5);
            check(fmi2GetStatus(s->c, kind, &st));
            check(fmi2GetRealStatus(s->c, kind, &r));
            check(fmi2GetIntegerStatus(s->c, kind, &i));
            check(fmi2GetBooleanStatus(s->c, kind, &b));
            check(fmi2GetStringStatus(s->c, kind, &str));
            check(fmi2CancelStep(s->c));
            check(fmi2SetDebugLogging(s->c, (fmi2Boolean)below(2), 0, NULL));
        }
    }
    for (int k = 0; k < 2; k++) {
        if (slots[k].c != NULL) {
            free_states(&slots[k]);
            fmi2FreeInstance(slots[k].c);
        }
    }
    printf("fuzz_fmi: seed %llu: %ld calls, %ld instances, %ld steps (%ld OK), %ld log lines, "
           "no violation\n",
           seed, calls, instances, steps, ok_steps, log_lines);
    return 0;
}
