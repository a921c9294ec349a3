/*
 * The doStep loop of the performance script (benchmarks/performance.py), in C: the importer with
 * the least overhead, so that valgrind's callgrind counts the FMU's instructions and not an
 * importer's. It dlopens an FMI 2.0 Co-Simulation library, instantiates it, sets Integer
 * parameters, initializes at t = 0 and calls fmi2DoStep STEPS times with step H.
 *
 *   step_loop LIBRARY GUID STEPS H [VR=VALUE ...]
 *
 * The script runs it twice under callgrind, with STEPS and with 0 steps: the difference is the
 * instructions of STEPS doSteps alone (instantiation, initialization and the dynamic loader
 * cancel). Exit status 0 when every call returned fmi2OK.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef void (*fmi2CallbackLogger)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *instance, fmi2Status status, const char *category, const char *message,
                   ...) {
    (void)env;
    fprintf(stderr, "[%s %s %d] %s\n", instance, category, status, message);
}

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "step_loop: %s is missing\n", name);
        exit(2);
    }
    return f;
}

#define CHECK(what, call)                                               \
    do {                                                                \
        fmi2Status s_ = (call);                                         \
        if (s_ != 0) {                                                  \
            fprintf(stderr, "step_loop: %s returned %d\n", what, s_);   \
            return 3;                                                   \
        }                                                               \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 5) {
        fprintf(stderr, "usage: step_loop LIBRARY GUID STEPS H [VR=VALUE ...]\n");
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "step_loop: %s\n", dlerror());
        return 2;
    }
    long steps = atol(argv[3]);
    double h = atof(argv[4]);
    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int,
                                 int) = symbol(lib, "fmi2Instantiate");
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double) = symbol(lib, "fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = symbol(lib, "fmi2EnterInitializationMode");
    fmi2Status (*exit_)(fmi2Component) = symbol(lib, "fmi2ExitInitializationMode");
    fmi2Status (*set_integer)(fmi2Component, const fmi2ValueReference *, size_t, const int *) =
        symbol(lib, "fmi2SetInteger");
    fmi2Status (*do_step)(fmi2Component, double, double, int) = symbol(lib, "fmi2DoStep");
    fmi2Status (*terminate)(fmi2Component) = symbol(lib, "fmi2Terminate");
    void (*free_instance)(fmi2Component) = symbol(lib, "fmi2FreeInstance");
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("bench", 1 /* fmi2CoSimulation */, argv[2], "", &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "step_loop: fmi2Instantiate failed\n");
        return 3;
    }
    for (int k = 5; k < argc; k++) {
        unsigned vr;
        int value;
        if (sscanf(argv[k], "%u=%d", &vr, &value) != 2) {
            fprintf(stderr, "step_loop: %s is not VR=VALUE\n", argv[k]);
            return 2;
        }
        CHECK("fmi2SetInteger", set_integer(c, &vr, 1, &value));
    }
    CHECK("fmi2SetupExperiment", setup(c, 0, 0.0, 0.0, 0, 0.0));
    CHECK("fmi2EnterInitializationMode", enter(c));
    CHECK("fmi2ExitInitializationMode", exit_(c));
    for (long k = 0; k < steps; k++) CHECK("fmi2DoStep", do_step(c, (double)k * h, h, 1));
    CHECK("fmi2Terminate", terminate(c));
    free_instance(c);
    return 0;
}
