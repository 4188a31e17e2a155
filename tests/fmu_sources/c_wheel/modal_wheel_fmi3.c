/* The modal wheel of modal_wheel.c as an FMI 3.0 Model-Exchange FMU, written in C against the FMI 3.0
 * headers shipped with FMPy: a foreign FMU with its own names and units (kN, kN.m, mm/s, mm).
 * Value references: 0..3 inputs Fx Fy Fz Mz; 4..8 outputs vx vy vz wz uz; 9 fault (Int32),
 * 10 fault_time (Float64); 11.. the 2n states, then their 2n derivatives.
 * fault: 0 none, 1 fmi3GetFloat64 returns fmi3Error after t > fault_time, 2 fmi3GetContinuousState-
 * Derivatives returns fmi3Discard after fault_time, 3 NaN outputs after fault_time. */
#include "fmi3Functions.h"
#include "modal_wheel_core.h"

#define VR_STATES 11

typedef struct {
    Modes modes;
    int n;
    double x[2 * MAXN];
    double u[NIN];
    double time, fault_time;
    int fault;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    char name[128];
} Wheel;

static void log_msg(Wheel *m, fmi3Status s, const char *msg) {
    if (m->logger) m->logger(m->env, s, "logAll", msg);
}

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logger) {
    Wheel *m = calloc(1, sizeof(Wheel));
    m->env = env;
    m->logger = logger;
    m->fault_time = 0.005;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "wheel");
    if (read_modes(&m->modes, resources)) { log_msg(m, fmi3Error, "cannot read resources/modes.txt"); free(m); return NULL; }
    m->n = m->modes.n;
    if (getenv("MODAL_WHEEL_FAIL_INSTANTIATE")) { free(m); return NULL; }
    return m;
}
fmi3Instance fmi3InstantiateCoSimulation(fmi3String a, fmi3String b, fmi3String c, fmi3Boolean d, fmi3Boolean e,
                                         fmi3Boolean f, fmi3Boolean g, const fmi3ValueReference h[], size_t i,
                                         fmi3InstanceEnvironment j, fmi3LogMessageCallback k,
                                         fmi3IntermediateUpdateCallback l) { return NULL; }
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String a, fmi3String b, fmi3String c, fmi3Boolean d,
                                               fmi3Boolean e, fmi3InstanceEnvironment f, fmi3LogMessageCallback g,
                                               fmi3ClockUpdateCallback h, fmi3LockPreemptionCallback i,
                                               fmi3UnlockPreemptionCallback j) { return NULL; }
void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, fmi3Float64 tol, fmi3Float64 t0,
                                       fmi3Boolean sd, fmi3Float64 t1) { ((Wheel *)c)->time = t0; return fmi3OK; }
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { Wheel *m = c; memset(m->x, 0, sizeof m->x); return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    Wheel *m = c;
    int n = m->n;
    double dx[2 * MAXN];
    int have_dx = 0;
    if (m->fault == 1 && m->time > m->fault_time) { log_msg(m, fmi3Error, "deliberate Error"); return fmi3Error; }
    for (size_t i = 0; i < nvr; i++) {
        unsigned r = vr[i];
        if (r < 4) v[i] = m->u[r];
        else if (r < 9) v[i] = (m->fault == 3 && m->time > m->fault_time) ? NAN : modal_output(&m->modes, m->x, r - 4);
        else if (r == 10) v[i] = m->fault_time;
        else if (r >= VR_STATES && r < VR_STATES + 2 * n) v[i] = m->x[r - VR_STATES];
        else if (r >= VR_STATES + 2 * n && r < VR_STATES + 4 * n) {
            if (!have_dx) { modal_derivatives(&m->modes, m->x, m->u, dx); have_dx = 1; }
            v[i] = dx[r - VR_STATES - 2 * n];
        } else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[],
                          size_t nv) {
    Wheel *m = c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] < 4) m->u[vr[i]] = v[i];
        else if (vr[i] == 10) m->fault_time = v[i];
        else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 v[], size_t nv) {
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != 9) return fmi3Error; v[i] = ((Wheel *)c)->fault; }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 v[], size_t nv) {
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != 9) return fmi3Error; ((Wheel *)c)->fault = v[i]; }
    return fmi3OK;
}

/* no variables of the other types: any reference is an error */
#define NO_GET(T, N) fmi3Status fmi3Get##N(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T v[], \
                                           size_t nv) { return nvr ? fmi3Error : fmi3OK; }
#define NO_SET(T, N) fmi3Status fmi3Set##N(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T v[], \
                                           size_t nv) { return nvr ? fmi3Error : fmi3OK; }
#define NO_GET_SET(T, N) NO_GET(T, N) NO_SET(T, N)
NO_GET_SET(fmi3Float32, Float32)
NO_GET_SET(fmi3Int8, Int8)
NO_GET_SET(fmi3UInt8, UInt8)
NO_GET_SET(fmi3Int16, Int16)
NO_GET_SET(fmi3UInt16, UInt16)
NO_GET_SET(fmi3UInt32, UInt32)
NO_GET_SET(fmi3Int64, Int64)
NO_GET_SET(fmi3UInt64, UInt64)
NO_GET_SET(fmi3Boolean, Boolean)
NO_GET_SET(fmi3String, String)
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], fmi3Binary v[],
                         size_t nv) { return nvr ? fmi3Error : fmi3OK; }
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) { return nvr ? fmi3Error : fmi3OK; }
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock v[]) { return fmi3Error; }
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock v[]) {
    return fmi3Error;
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr, size_t *n) { return fmi3Error; }
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference d, size_t e[], fmi3ValueReference i[],
                                       size_t ei[], fmi3DependencyKind k[], size_t n) { return fmi3Error; }
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) { return fmi3Error; }
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { return fmi3Error; }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { return fmi3Error; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) { return fmi3Error; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) { return fmi3Error; }
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) { return fmi3Error; }
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[], size_t ns,
                                        fmi3Float64 d[], size_t nd) { return fmi3Error; }
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[], size_t ns,
                                    fmi3Float64 d[], size_t nd) { return fmi3Error; }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return fmi3Error; }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return fmi3Error; }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *update, fmi3Boolean *term, fmi3Boolean *nominals,
                                    fmi3Boolean *values, fmi3Boolean *next_defined, fmi3Float64 *next) {
    *update = fmi3False; *term = fmi3False; *nominals = fmi3False; *values = fmi3False;
    *next_defined = fmi3False; *next = 0.0;
    return fmi3OK;
}

/* Model Exchange */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_set, fmi3Boolean *event, fmi3Boolean *term) {
    *event = fmi3False; *term = fmi3False; return fmi3OK;
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { ((Wheel *)c)->time = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx) {
    Wheel *m = c;
    if ((int)nx != 2 * m->n) return fmi3Error;
    memcpy(m->x, x, nx * sizeof(double));
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t nx) {
    Wheel *m = c;
    if ((int)nx != 2 * m->n) return fmi3Error;
    if (m->fault == 2 && m->time > m->fault_time) { log_msg(m, fmi3Discard, "deliberate Discard"); return fmi3Discard; }
    modal_derivatives(&m->modes, m->x, m->u, dx);
    return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 e[], size_t n) { return fmi3OK; }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    Wheel *m = c;
    if ((int)nx != 2 * m->n) return fmi3Error;
    memcpy(x, m->x, nx * sizeof(double));
    return fmi3OK;
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    for (size_t i = 0; i < nx; i++) x[i] = 1.0;
    return fmi3OK;
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { *n = 0; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { *n = 2 * ((Wheel *)c)->n; return fmi3OK; }

/* clocks, Co-Simulation and Scheduled Execution: not provided (Model Exchange only) */
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 i[],
                                  fmi3IntervalQualifier q[]) { return fmi3Error; }
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 k[],
                                   fmi3UInt64 r[], fmi3IntervalQualifier q[]) { return fmi3Error; }
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[]) {
    return fmi3Error;
}
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 k[],
                                fmi3UInt64 r[]) { return fmi3Error; }
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 i[]) {
    return fmi3Error;
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 k[],
                                   const fmi3UInt64 r[]) { return fmi3Error; }
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[]) {
    return fmi3Error;
}
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 k[],
                                const fmi3UInt64 r[]) { return fmi3Error; }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3Error; }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[],
                                    fmi3Float64 v[], size_t nv) { return fmi3Error; }
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_set, fmi3Boolean *ev,
                      fmi3Boolean *term, fmi3Boolean *early, fmi3Float64 *last) { return fmi3Error; }
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock, fmi3Float64 t) { return fmi3Error; }
