/*
 * The floor of an fmi2DoStep call: an FMI 2.0 Co-Simulation library whose doStep only advances
 * its time. benchmarks/performance.py loads it with fmpy's FMU2Slave next to UavFormation, so the
 * importer's own cost per call (Python, ctypes, fmpy's status check) can be told apart from the
 * FMI layer's and the model's. Every fmi2 function is exported, as fmpy binds them all; the ones
 * the benchmark does not call refuse with fmi2Error.
 *
 *   cc -O2 -shared -fPIC -o binaries/linux64/Floor.so floor_fmu.c
 */
#include <stddef.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef int fmi2Status;
enum { fmi2OK = 0, fmi2Error = 3 };

typedef struct {
    double time;
} Floor;

const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }

fmi2Component fmi2Instantiate(const char *name, int type, const char *guid, const char *location,
                              const void *functions, int visible, int logging) {
    (void)name, (void)type, (void)guid, (void)location, (void)functions, (void)visible, (void)logging;
    return calloc(1, sizeof(Floor));
}
void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, int tolerance_defined, double tolerance, double start,
                               int stop_defined, double stop) {
    (void)tolerance_defined, (void)tolerance, (void)stop_defined, (void)stop;
    ((Floor *)c)->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { ((Floor *)c)->time = 0.0; return fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component c, double current, double h, int no_set_prior) {
    (void)no_set_prior;
    ((Floor *)c)->time = current + h;
    return fmi2OK;
}

/* Everything else: refused. */
#define REFUSED(name, ...) \
    fmi2Status name(__VA_ARGS__) { return fmi2Error; }
REFUSED(fmi2SetDebugLogging, fmi2Component c, int on, size_t n, const char *const categories[])
REFUSED(fmi2GetReal, fmi2Component c, const unsigned *vr, size_t n, double *value)
REFUSED(fmi2GetInteger, fmi2Component c, const unsigned *vr, size_t n, int *value)
REFUSED(fmi2GetBoolean, fmi2Component c, const unsigned *vr, size_t n, int *value)
REFUSED(fmi2GetString, fmi2Component c, const unsigned *vr, size_t n, const char **value)
REFUSED(fmi2SetReal, fmi2Component c, const unsigned *vr, size_t n, const double *value)
REFUSED(fmi2SetInteger, fmi2Component c, const unsigned *vr, size_t n, const int *value)
REFUSED(fmi2SetBoolean, fmi2Component c, const unsigned *vr, size_t n, const int *value)
REFUSED(fmi2SetString, fmi2Component c, const unsigned *vr, size_t n, const char *const *value)
REFUSED(fmi2GetFMUstate, fmi2Component c, void **state)
REFUSED(fmi2SetFMUstate, fmi2Component c, void *state)
REFUSED(fmi2FreeFMUstate, fmi2Component c, void **state)
REFUSED(fmi2SerializedFMUstateSize, fmi2Component c, void *state, size_t *size)
REFUSED(fmi2SerializeFMUstate, fmi2Component c, void *state, char *bytes, size_t size)
REFUSED(fmi2DeSerializeFMUstate, fmi2Component c, const char *bytes, size_t size, void **state)
REFUSED(fmi2GetDirectionalDerivative, fmi2Component c, const unsigned *u, size_t nu, const unsigned *z, size_t nz,
        const double *du, double *dz)
REFUSED(fmi2EnterEventMode, fmi2Component c)
REFUSED(fmi2NewDiscreteStates, fmi2Component c, void *info)
REFUSED(fmi2EnterContinuousTimeMode, fmi2Component c)
REFUSED(fmi2CompletedIntegratorStep, fmi2Component c, int no_set_prior, int *enter_event, int *terminate)
REFUSED(fmi2SetTime, fmi2Component c, double time)
REFUSED(fmi2SetContinuousStates, fmi2Component c, const double *x, size_t n)
REFUSED(fmi2GetDerivatives, fmi2Component c, double *dx, size_t n)
REFUSED(fmi2GetEventIndicators, fmi2Component c, double *z, size_t n)
REFUSED(fmi2GetContinuousStates, fmi2Component c, double *x, size_t n)
REFUSED(fmi2GetNominalsOfContinuousStates, fmi2Component c, double *x, size_t n)
REFUSED(fmi2SetRealInputDerivatives, fmi2Component c, const unsigned *vr, size_t n, const int *order,
        const double *value)
REFUSED(fmi2GetRealOutputDerivatives, fmi2Component c, const unsigned *vr, size_t n, const int *order, double *value)
REFUSED(fmi2CancelStep, fmi2Component c)
REFUSED(fmi2GetStatus, fmi2Component c, int kind, int *value)
REFUSED(fmi2GetRealStatus, fmi2Component c, int kind, double *value)
REFUSED(fmi2GetIntegerStatus, fmi2Component c, int kind, int *value)
REFUSED(fmi2GetBooleanStatus, fmi2Component c, int kind, int *value)
REFUSED(fmi2GetStringStatus, fmi2Component c, int kind, const char **value)
