/* A modal wheel as an FMI 2.0 Model-Exchange FMU, written in C against the FMI 2.0 headers shipped
 * with FMPy: a foreign FMU for the tests (its own variable names and units: kN, kN.m, mm/s, mm).
 * The modes are read from resources/modes.txt: n, then per mode f[Hz] zeta mass phi1..phi6.
 * States: modal velocities then modal displacements (mass-normalised modeshapes).
 * Parameter fault (Integer): 0 none, 1 fmi2GetReal returns fmi2Error after t > fault_time,
 * 2 fmi2GetDerivatives returns fmi2Discard after t > fault_time, 3 NaN outputs after fault_time,
 * 4 fmi2Instantiate fails. */
#include "fmi2Functions.h"
#include "modal_wheel_core.h"

/* value references: 0..3 inputs Fx Fy Fz Mz [kN, kN.m]; 4..8 outputs vx vy vz wz [mm/s, rad/s], uz [mm];
 * 9 fault (Integer), 10 fault_time (Real); 11.. states (2n), then derivatives (2n) */
#define VR_STATES 11

typedef struct {
    Modes modes;
    int n;
    double x[2 * MAXN];
    double u[NIN];
    double time, fault_time;
    int fault;
    fmi2CallbackFunctions cb;
    char name[128];
} Wheel;

static void log_msg(Wheel *m, fmi2Status s, const char *msg) {
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, s, "logAll", msg);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean l, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Wheel *m = calloc(1, sizeof(Wheel));
    if (cb) m->cb = *cb;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "wheel");
    if (read_modes(&m->modes, resources)) { log_msg(m, fmi2Error, "cannot read resources/modes.txt"); free(m); return NULL; }
    m->n = m->modes.n;
    if (getenv("MODAL_WHEEL_FAIL_INSTANTIATE")) { free(m); return NULL; }
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean t, fmi2Real tol, fmi2Real t0, fmi2Boolean s, fmi2Real t1) {
    ((Wheel *)c)->time = t0; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { Wheel *m = c; memset(m->x, 0, sizeof m->x); return fmi2OK; }

static double output(Wheel *m, int k) { return modal_output(&m->modes, m->x, k); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Wheel *m = c;
    if (m->fault == 1 && m->time > m->fault_time) { log_msg(m, fmi2Error, "deliberate Error"); return fmi2Error; }
    for (size_t i = 0; i < nvr; i++) {
        unsigned r = vr[i];
        if (r < 4) value[i] = m->u[r];
        else if (r < 9) value[i] = (m->fault == 3 && m->time > m->fault_time) ? NAN : output(m, r - 4);
        else if (r == 10) value[i] = m->fault_time;
        else if (r >= VR_STATES && r < VR_STATES + 2 * m->n) value[i] = m->x[r - VR_STATES];
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != 9) return fmi2Error; value[i] = ((Wheel *)c)->fault; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) { return nvr ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) { return nvr ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Wheel *m = c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] < 4) m->u[vr[i]] = value[i];
        else if (vr[i] == 10) m->fault_time = value[i];
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != 9) return fmi2Error; ((Wheel *)c)->fault = value[i]; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) { return nvr ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) { return nvr ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    return fmi2Error;
}
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) {
    e->newDiscreteStatesNeeded = fmi2False; e->terminateSimulation = fmi2False;
    e->nominalsOfContinuousStatesChanged = fmi2False; e->valuesOfContinuousStatesChanged = fmi2False;
    e->nextEventTimeDefined = fmi2False; e->nextEventTime = 0.0;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean b, fmi2Boolean *ev, fmi2Boolean *term) {
    *ev = fmi2False; *term = fmi2False; return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Wheel *)c)->time = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    Wheel *m = c;
    if ((int)nx != 2 * m->n) return fmi2Error;
    memcpy(m->x, x, nx * sizeof(double));
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    Wheel *m = c;
    int n = m->n;
    if ((int)nx != 2 * n) return fmi2Error;
    if (m->fault == 2 && m->time > m->fault_time) { log_msg(m, fmi2Discard, "deliberate Discard"); return fmi2Discard; }
    modal_derivatives(&m->modes, m->x, m->u, dx);
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t ni) { return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    Wheel *m = c;
    if ((int)nx != 2 * m->n) return fmi2Error;
    memcpy(x, m->x, nx * sizeof(double));
    return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    for (size_t i = 0; i < nx; i++) x[i] = 1.0; return fmi2OK;
}
