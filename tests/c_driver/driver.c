/*
 * A small FMI 2.0 Co-Simulation importer in C, run under valgrind by tests/valgrind.rs
 * (docs/misuse.md): it dlopens an FMU's library, instantiates it with a C logger (vsnprintf),
 * runs a scenario, gets/serializes/deserializes/sets an FMU state, makes calls that must be
 * refused (wrong state, bad value, unknown value reference, NULL arrays, ...), frees the states
 * and the instance and dlcloses the library (a no-op: the libraries are linked with
 * -z nodelete).
 *
 *   driver LIBRARY GUID MODEL NAME=VR...
 *
 * MODEL is UavFormation (kinematic, the paper's loss of UAV 3 at 300 s, steps of 1 s to 310 s) or
 * MovingTarget (a circle, steps of 1 s to 60 s); UavFormation runs with an internal step_size of 0.05 s
 * to keep valgrind's run short. NAME=VR pairs give the value references of the
 * variables the scenario uses (read by the test from modelDescription.xml). Exit status 0 when
 * every check passed; a failed check prints "driver: FAILED: ..." and exits with 3.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The subset of fmi2TypesPlatform.h and fmi2FunctionTypes.h (FMI 2.0) used here. */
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
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef const char *(*GetVersion)(void);
typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                     fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*NoArguments)(fmi2Component);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *);
typedef fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference *, size_t, fmi2String *);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
typedef fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
typedef fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
typedef fmi2Status (*GetDirectionalDerivative)(fmi2Component, const fmi2ValueReference *, size_t,
                                               const fmi2ValueReference *, size_t, const fmi2Real *, fmi2Real *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*SetTime)(fmi2Component, fmi2Real);
typedef fmi2Status (*GetRealStatus)(fmi2Component, fmi2StatusKind, fmi2Real *);

static struct {
    GetVersion fmi2GetVersion;
    Instantiate fmi2Instantiate;
    FreeInstance fmi2FreeInstance;
    SetupExperiment fmi2SetupExperiment;
    NoArguments fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset;
    GetReal fmi2GetReal;
    GetInteger fmi2GetInteger;
    GetString fmi2GetString;
    SetReal fmi2SetReal;
    SetInteger fmi2SetInteger;
    GetFMUstate fmi2GetFMUstate;
    SetFMUstate fmi2SetFMUstate;
    GetFMUstate fmi2FreeFMUstate;
    SerializedFMUstateSize fmi2SerializedFMUstateSize;
    SerializeFMUstate fmi2SerializeFMUstate;
    DeSerializeFMUstate fmi2DeSerializeFMUstate;
    GetDirectionalDerivative fmi2GetDirectionalDerivative;
    DoStep fmi2DoStep;
    SetTime fmi2SetTime;
    GetRealStatus fmi2GetRealStatus;
} fmi;

/* What the logger saw. */
typedef struct {
    int messages;
    int errors;
    char last[1024];
} Log;

static void logger(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    Log *log = environment;
    char text[1024];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    log->messages++;
    if (status == fmi2Error || status == fmi2Fatal) log->errors++;
    snprintf(log->last, sizeof log->last, "%s", text);
    printf("  [%s %s %d] %s\n", instance ? instance : "?", category ? category : "?", (int)status, text);
}

static void fail(const char *format, ...) {
    va_list args;
    va_start(args, format);
    printf("driver: FAILED: ");
    vprintf(format, args);
    printf("\n");
    va_end(args);
    fflush(stdout);
    exit(3);
}

static Log log_;
static int refusals;

/* A call that must return fmi2Error and log an error message. */
static void refused(const char *what, fmi2Status status, int errors_before) {
    if (status != fmi2Error) fail("%s: expected fmi2Error, got %d", what, (int)status);
    if (log_.errors <= errors_before) fail("%s: refused without an error message", what);
    refusals++;
    printf("driver: refused as expected: %s\n", what);
}
#define REFUSED(what, call)                 \
    do {                                    \
        int errors_ = log_.errors;          \
        refused(what, (call), errors_);     \
    } while (0)
#define MUST(call)                                                                          \
    do {                                                                                    \
        fmi2Status s_ = (call);                                                             \
        if (s_ != fmi2OK && s_ != fmi2Warning) fail("%s returned %d: %s", #call, (int)s_, log_.last); \
    } while (0)

static int argc_;
static char **argv_;

/* The value reference NAME=VR of the command line. */
static fmi2ValueReference vr(const char *name) {
    size_t n = strlen(name);
    for (int k = 4; k < argc_; k++) {
        if (strncmp(argv_[k], name, n) == 0 && argv_[k][n] == '=') return (fmi2ValueReference)strtoul(argv_[k] + n + 1, NULL, 10);
    }
    fail("no value reference for %s on the command line", name);
    return 0;
}

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (!f) fail("dlsym %s: %s", name, dlerror());
    return f;
}
#define LOAD(name)                             \
    do {                                       \
        void *p_ = symbol(library, #name);     \
        memcpy(&fmi.name, &p_, sizeof p_);     \
    } while (0)

static double real(fmi2Component c, const char *name) {
    fmi2ValueReference r = vr(name);
    double x = NAN;
    MUST(fmi.fmi2GetReal(c, &r, 1, &x));
    return x;
}

static int integer(fmi2Component c, const char *name) {
    fmi2ValueReference r = vr(name);
    int x = -1;
    MUST(fmi.fmi2GetInteger(c, &r, 1, &x));
    return x;
}

static void set_integer(fmi2Component c, const char *name, int x) {
    fmi2ValueReference r = vr(name);
    MUST(fmi.fmi2SetInteger(c, &r, 1, &x));
}

static double step_to(fmi2Component c, double t, double end, double h) {
    while (t < end - 1e-9) {
        MUST(fmi.fmi2DoStep(c, t, h, 1));
        t += h;
    }
    return t;
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s LIBRARY GUID MODEL NAME=VR...\n", argv[0]);
        return 2;
    }
    argc_ = argc;
    argv_ = argv;
    const char *model = argv[3];
    int uav = strcmp(model, "UavFormation") == 0;
    if (!uav && strcmp(model, "MovingTarget") != 0) fail("unknown model %s", model);

    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) fail("dlopen %s: %s", argv[1], dlerror());
    LOAD(fmi2GetVersion);
    LOAD(fmi2Instantiate);
    LOAD(fmi2FreeInstance);
    LOAD(fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode);
    LOAD(fmi2Terminate);
    LOAD(fmi2Reset);
    LOAD(fmi2GetReal);
    LOAD(fmi2GetInteger);
    LOAD(fmi2GetString);
    LOAD(fmi2SetReal);
    LOAD(fmi2SetInteger);
    LOAD(fmi2GetFMUstate);
    LOAD(fmi2SetFMUstate);
    LOAD(fmi2FreeFMUstate);
    LOAD(fmi2SerializedFMUstateSize);
    LOAD(fmi2SerializeFMUstate);
    LOAD(fmi2DeSerializeFMUstate);
    LOAD(fmi2GetDirectionalDerivative);
    LOAD(fmi2DoStep);
    LOAD(fmi2SetTime);
    LOAD(fmi2GetRealStatus);
    if (strcmp(fmi.fmi2GetVersion(), "2.0") != 0) fail("fmi2GetVersion: %s", fmi.fmi2GetVersion());

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &log_};
    if (fmi.fmi2Instantiate("driver", fmi2CoSimulation, "{not-the-guid}", NULL, &callbacks, 0, 0) != NULL)
        fail("fmi2Instantiate with a wrong GUID returned an instance");
    fmi2Component c = fmi.fmi2Instantiate("driver", fmi2CoSimulation, argv[2], "file:///nonexistent/", &callbacks, 0, 0);
    if (!c) fail("fmi2Instantiate: %s", log_.last);

    const fmi2ValueReference unknown = 999999;
    double x = 0.0;
    int i = 0;
    REFUSED("fmi2DoStep in state Instantiated", fmi.fmi2DoStep(c, 0.0, 1.0, 1));
    REFUSED("fmi2ExitInitializationMode in state Instantiated", fmi.fmi2ExitInitializationMode(c));
    REFUSED("fmi2SetReal of an unknown value reference", fmi.fmi2SetReal(c, &unknown, 1, &x));
    REFUSED("fmi2SetReal with NULL arrays", fmi.fmi2SetReal(c, NULL, 2, NULL));
    const char *output = uav ? "uav[1].airspeed" : "north";
    fmi2ValueReference out = vr(output);
    if (uav) {
        set_integer(c, "uav_model", 1); /* kinematic */
        set_integer(c, "lost_uav", 3);
        fmi2ValueReference r = vr("loss_time");
        double loss = 300.0;
        MUST(fmi.fmi2SetReal(c, &r, 1, &loss));
        /* The internal RK4 step of 0.05 s instead of 0.01 s: five times less work under valgrind. */
        r = vr("step_size");
        double internal = 0.05;
        MUST(fmi.fmi2SetReal(c, &r, 1, &internal));
        r = vr("tau_p");
        x = 1.5;
        REFUSED("fmi2SetReal tau_p = 1.5 (bad value)", fmi.fmi2SetReal(c, &r, 1, &x));
        r = vr("lost_uav");
        i = 99;
        REFUSED("fmi2SetInteger lost_uav = 99 (bad value)", fmi.fmi2SetInteger(c, &r, 1, &i));
    } else {
        set_integer(c, "motion", 2); /* circle */
        fmi2ValueReference r = vr("radius");
        x = -1.0;
        REFUSED("fmi2SetReal radius = -1 (bad value)", fmi.fmi2SetReal(c, &r, 1, &x));
        x = NAN;
        REFUSED("fmi2SetReal radius = NaN (bad value)", fmi.fmi2SetReal(c, &r, 1, &x));
    }
    /* UavFormation without a stop time (a huge step meets the work bound, max_internal_steps),
       MovingTarget with one (its closed form would take any step). */
    MUST(fmi.fmi2SetupExperiment(c, 0, 0.0, 0.0, !uav, 100.0));
    MUST(fmi.fmi2EnterInitializationMode(c));
    REFUSED("fmi2EnterInitializationMode in state InitializationMode", fmi.fmi2EnterInitializationMode(c));
    MUST(fmi.fmi2ExitInitializationMode(c));

    REFUSED("fmi2SetReal of an output", fmi.fmi2SetReal(c, &out, 1, &x));
    REFUSED("fmi2GetReal of an unknown value reference", fmi.fmi2GetReal(c, &unknown, 1, &x));
    REFUSED("fmi2GetReal with NULL arrays", fmi.fmi2GetReal(c, NULL, 3, NULL));
    fmi2String text = NULL;
    REFUSED("fmi2GetString (no String variables)", fmi.fmi2GetString(c, &out, 1, &text));
    REFUSED("fmi2DoStep of 1e300 s", fmi.fmi2DoStep(c, 0.0, 1e300, 1));
    REFUSED("fmi2DoStep of -1 s", fmi.fmi2DoStep(c, 0.0, -1.0, 1));
    REFUSED("fmi2DoStep not contiguous", fmi.fmi2DoStep(c, 5.0, 1.0, 1));
    REFUSED("fmi2SetTime (Model Exchange)", fmi.fmi2SetTime(c, 1.0));
    REFUSED("fmi2GetDirectionalDerivative (capability off)",
            fmi.fmi2GetDirectionalDerivative(c, &out, 1, &out, 1, &x, &x));
    fmi2FMUstate garbage_state = NULL;
    REFUSED("fmi2DeSerializeFMUstate of garbage",
            fmi.fmi2DeSerializeFMUstate(c, "not a state", strlen("not a state"), &garbage_state));
    REFUSED("fmi2SetFMUstate of a made-up state", fmi.fmi2SetFMUstate(c, (fmi2FMUstate)0x1234));
    if (uav) {
        fmi2ValueReference r = vr("lost_uav");
        i = 2;
        REFUSED("fmi2SetInteger of a fixed parameter after initialization", fmi.fmi2SetInteger(c, &r, 1, &i));
    }
    /* A made-up instance handle: refused, nothing to log it to. */
    if (fmi.fmi2DoStep((fmi2Component)0xdeadbeef, 0.0, 1.0, 1) != fmi2Error) fail("a made-up instance was not refused");
    fmi.fmi2FreeInstance(NULL);

    /* The scenario, with an FMU state saved on the way. */
    double saved_at = uav ? 200.0 : 30.0, end = uav ? 310.0 : 60.0;
    double t = step_to(c, 0.0, saved_at, 1.0);
    fmi2FMUstate state = NULL, restored = NULL;
    MUST(fmi.fmi2GetFMUstate(c, &state));
    size_t size = 0;
    MUST(fmi.fmi2SerializedFMUstateSize(c, state, &size));
    fmi2Byte *bytes = malloc(size);
    if (!bytes) fail("malloc %zu", size);
    REFUSED("fmi2SerializeFMUstate into a buffer too small", fmi.fmi2SerializeFMUstate(c, state, bytes, size - 1));
    MUST(fmi.fmi2SerializeFMUstate(c, state, bytes, size));
    if (uav) {
        t = step_to(c, t, 299.0, 1.0);
        if (integer(c, "alive_count") != 4) fail("alive_count before the loss: %d", integer(c, "alive_count"));
    }
    t = step_to(c, t, end, 1.0);
    if (uav && integer(c, "alive_count") != 3) fail("alive_count after the loss: %d", integer(c, "alive_count"));
    double first = real(c, output);
    if (!isfinite(first)) fail("%s = %g", output, first);

    MUST(fmi.fmi2DeSerializeFMUstate(c, bytes, size, &restored));
    MUST(fmi.fmi2SetFMUstate(c, restored));
    double back = NAN;
    MUST(fmi.fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &back));
    if (back != saved_at) fail("restored time %g, expected %g", back, saved_at);
    step_to(c, saved_at, end, 1.0);
    double second = real(c, output);
    if (memcmp(&first, &second, sizeof first) != 0) fail("%s after the restored run: %.17g vs %.17g", output, second, first);

    fmi2FMUstate stale = state;
    MUST(fmi.fmi2FreeFMUstate(c, &state));
    MUST(fmi.fmi2FreeFMUstate(c, &restored));
    if (state || restored) fail("fmi2FreeFMUstate did not clear the handles");
    REFUSED("fmi2SetFMUstate of a freed state", fmi.fmi2SetFMUstate(c, stale));
    free(bytes);

    MUST(fmi.fmi2Terminate(c));
    REFUSED("fmi2DoStep in state Terminated", fmi.fmi2DoStep(c, end, 1.0, 1));
    MUST(fmi.fmi2Reset(c));
    fmi.fmi2FreeInstance(c);
    fmi.fmi2FreeInstance(c); /* double free: a no-op */
    if (fmi.fmi2DoStep(c, 0.0, 1.0, 1) != fmi2Error) fail("a freed instance was not refused");
    if (dlclose(library) != 0) fail("dlclose: %s", dlerror());

    printf("driver: %s OK: %s = %.17g at %g s (bit-identical after the restored run), %d refused calls, "
           "%d error messages, %d messages\n",
           model, output, first, end, refusals, log_.errors, log_.messages);
    return 0;
}
