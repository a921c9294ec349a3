/*
 * The doStep loop of the performance script (benchmarks/performance.py), in C: the importer with
 * the least overhead (a call and a status test per doStep), so that valgrind's callgrind counts
 * the FMU's instructions and not an importer's, and a clock times what fmi2DoStep itself costs.
 * It dlopens FMI 2.0 Co-Simulation libraries, instantiates each, sets Integer parameters,
 * initializes at t = 0 and calls fmi2DoStep with step H.
 *
 *   step_loop LIBRARY GUID STEPS H [VR=VALUE ...]
 *       STEPS doSteps, untimed. The script runs it twice under callgrind, with STEPS and with 0
 *       steps: the difference is the instructions of STEPS doSteps alone (instantiation,
 *       initialization and the dynamic loader cancel).
 *   step_loop -r ROUNDS H LIBRARY GUID STEPS [VR=VALUE ...] [-- LIBRARY GUID STEPS [VR=VALUE ...]]...
 *       All the FMUs instantiated side by side; a warm-up of STEPS / 3 doSteps each, then ROUNDS
 *       rounds in which each FMU in turn takes its STEPS doSteps (CLOCK_MONOTONIC around the
 *       whole run); prints one line per round: each FMU's nanoseconds per doStep, in order.
 *
 * Exit status 0 when every call returned fmi2OK, 2 on bad arguments or a missing library or
 * symbol, 3 when a call failed.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
            exit(3);                                                    \
        }                                                               \
    } while (0)

/* One instantiated, initialized FMU and its clock. */
typedef struct {
    fmi2Component c;
    fmi2Status (*do_step)(fmi2Component, double, double, int);
    fmi2Status (*terminate)(fmi2Component);
    void (*free_instance)(fmi2Component);
    long steps;
    long taken; /* doSteps so far: the next one starts at taken * h */
} Fmu;

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

/* Opens argv[0] (LIBRARY GUID STEPS [VR=VALUE ...], `count` arguments) and initializes it. */
static Fmu open_fmu(char **argv, int count) {
    if (count < 3) {
        fprintf(stderr, "step_loop: LIBRARY GUID STEPS expected\n");
        exit(2);
    }
    void *lib = dlopen(argv[0], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "step_loop: %s\n", dlerror());
        exit(2);
    }
    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int,
                                 int) = symbol(lib, "fmi2Instantiate");
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double) = symbol(lib, "fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = symbol(lib, "fmi2EnterInitializationMode");
    fmi2Status (*exit_)(fmi2Component) = symbol(lib, "fmi2ExitInitializationMode");
    fmi2Status (*set_integer)(fmi2Component, const fmi2ValueReference *, size_t, const int *) =
        symbol(lib, "fmi2SetInteger");
    Fmu f = {NULL, symbol(lib, "fmi2DoStep"), symbol(lib, "fmi2Terminate"), symbol(lib, "fmi2FreeInstance"),
             atol(argv[2]), 0};
    f.c = instantiate("bench", 1 /* fmi2CoSimulation */, argv[1], "", &callbacks, 0, 0);
    if (!f.c) {
        fprintf(stderr, "step_loop: fmi2Instantiate failed\n");
        exit(3);
    }
    for (int k = 3; k < count; k++) {
        unsigned vr;
        int value;
        if (sscanf(argv[k], "%u=%d", &vr, &value) != 2) {
            fprintf(stderr, "step_loop: %s is not VR=VALUE\n", argv[k]);
            exit(2);
        }
        CHECK("fmi2SetInteger", set_integer(f.c, &vr, 1, &value));
    }
    CHECK("fmi2SetupExperiment", setup(f.c, 0, 0.0, 0.0, 0, 0.0));
    CHECK("fmi2EnterInitializationMode", enter(f.c));
    CHECK("fmi2ExitInitializationMode", exit_(f.c));
    return f;
}

static void run(Fmu *f, long steps, double h) {
    for (long k = 0; k < steps; k++, f->taken++) CHECK("fmi2DoStep", f->do_step(f->c, (double)f->taken * h, h, 1));
}

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static void close_fmu(Fmu *f) {
    CHECK("fmi2Terminate", f->terminate(f->c));
    f->free_instance(f->c);
}

int main(int argc, char **argv) {
    if (argc >= 2 && strcmp(argv[1], "-r") == 0) {
        if (argc < 7) {
            fprintf(stderr, "usage: step_loop -r ROUNDS H LIBRARY GUID STEPS [VR=VALUE ...] [-- ...]\n");
            return 2;
        }
        long rounds = atol(argv[2]);
        double h = atof(argv[3]);
        Fmu fmus[64];
        int count = 0;
        for (int k = 4; k < argc;) {
            int end = k;
            while (end < argc && strcmp(argv[end], "--") != 0) end++;
            if (count == 64) {
                fprintf(stderr, "step_loop: at most 64 FMUs\n");
                return 2;
            }
            fmus[count++] = open_fmu(argv + k, end - k);
            k = end + 1;
        }
        for (int i = 0; i < count; i++) run(&fmus[i], fmus[i].steps / 3, h);
        for (long r = 0; r < rounds; r++) {
            for (int i = 0; i < count; i++) {
                double t0 = now_ns();
                run(&fmus[i], fmus[i].steps, h);
                printf("%s%.1f", i ? " " : "", (now_ns() - t0) / (double)(fmus[i].steps ? fmus[i].steps : 1));
            }
            printf("\n");
        }
        for (int i = 0; i < count; i++) close_fmu(&fmus[i]);
        return 0;
    }
    if (argc < 5) {
        fprintf(stderr, "usage: step_loop LIBRARY GUID STEPS H [VR=VALUE ...]\n");
        return 2;
    }
    /* LIBRARY GUID STEPS [VR=VALUE ...] without H (argv[4]). */
    char *args[argc];
    int count = 0;
    for (int k = 1; k < argc; k++)
        if (k != 4) args[count++] = argv[k];
    double h = atof(argv[4]);
    Fmu f = open_fmu(args, count);
    run(&f, f.steps, h);
    close_fmu(&f);
    return 0;
}
