/* A C importer of FMI 3.0 Model Exchange FMUs, for tests/test_c_host.py. It does not link Python.

usage: host FMU_DIR MODEL_IDENTIFIER TOKEN N_STATES N_EVENT_INDICATORS IN_VRS OUT_VRS IN_VALUES
       host couple SPEC_FILE
  FMU_DIR: the unpacked FMU; IN_VRS, OUT_VRS: comma-separated value references (may be "-" for none);
  IN_VALUES: comma-separated input values.

It loads binaries/x86_64-linux/<id>.so with dlopen and, checking every status and the counts the
model description gives:
  instance a: instantiate; GetNumberOfContinuousStates (instantiated, and in every later mode:
    initialisation, event, continuous-time, terminated, after Reset); initialise; UpdateDiscreteStates;
    EnterContinuousTimeMode; the state and event-indicator counts; GetNominalsOfContinuousStates
    (positive, finite); SetTime, SetContinuousStates, SetFloat64 (inputs), GetFloat64 (outputs),
    GetContinuousStateDerivatives (finite); CompletedIntegratorStep;
  instance b of the same FMU alongside: the same calls give the same numbers;
  a: Terminate, Reset, a second initialisation: the same numbers; free both; instantiate once more,
    initialise, free; dlclose; exit 0.
It prints "outputs v..." and "derivatives v..." (%.17g) of instance a, for comparison with FMPy.
Any failure: a message on stderr and exit 1. Messages the FMU logs go to stderr.

"couple" (couple.h) runs several FMUs as one loop with a fixed-step RK4, as the project's master does. */

#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"

#define FAIL(...) do { fprintf(stderr, "host: " __VA_ARGS__); fprintf(stderr, "\n"); exit(1); } while (0)
#define OK(call) do { fmi3Status s_ = (call); if (s_ != fmi3OK) FAIL("%s returned status %d", #call, (int)s_); } while (0)

static struct {
    fmi3GetVersionTYPE *GetVersion;
    fmi3InstantiateModelExchangeTYPE *InstantiateModelExchange;
    fmi3FreeInstanceTYPE *FreeInstance;
    fmi3EnterInitializationModeTYPE *EnterInitializationMode;
    fmi3ExitInitializationModeTYPE *ExitInitializationMode;
    fmi3UpdateDiscreteStatesTYPE *UpdateDiscreteStates;
    fmi3EnterContinuousTimeModeTYPE *EnterContinuousTimeMode;
    fmi3GetNumberOfContinuousStatesTYPE *GetNumberOfContinuousStates;
    fmi3GetNumberOfEventIndicatorsTYPE *GetNumberOfEventIndicators;
    fmi3GetNominalsOfContinuousStatesTYPE *GetNominalsOfContinuousStates;
    fmi3GetContinuousStatesTYPE *GetContinuousStates;
    fmi3SetContinuousStatesTYPE *SetContinuousStates;
    fmi3GetContinuousStateDerivativesTYPE *GetContinuousStateDerivatives;
    fmi3SetTimeTYPE *SetTime;
    fmi3SetFloat64TYPE *SetFloat64;
    fmi3GetFloat64TYPE *GetFloat64;
    fmi3CompletedIntegratorStepTYPE *CompletedIntegratorStep;
    fmi3TerminateTYPE *Terminate;
    fmi3ResetTYPE *Reset;
} fmi;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    fprintf(stderr, "[%s status %d %s] %s\n", (const char *)env, (int)status, category ? category : "",
            message ? message : "");
}

static size_t parse_list(const char *text, double *out, size_t cap)
{
    size_t n = 0;
    if (strcmp(text, "-") == 0)
        return 0;
    char *copy = strdup(text), *save = NULL;
    for (char *tok = strtok_r(copy, ",", &save); tok && n < cap; tok = strtok_r(NULL, ",", &save))
        out[n++] = strtod(tok, NULL);
    free(copy);
    return n;
}

enum { CAP = 4096 };
static const char *dir, *ident, *token;
static size_t nx, nz, nin, nout;
static fmi3ValueReference in_vr[CAP], out_vr[CAP];
static double in_val[CAP];

static void all_finite(const char *what, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            FAIL("%s[%zu] is not finite", what, i);
}

/* resources: the FMU's resources folder, or NULL (FMI 3.0 lets an importer give none) */
static fmi3Instance instantiate(const char *name, int with_resources)
{
    char resources[4096];
    snprintf(resources, sizeof resources, "%s/resources/", dir);
    fmi3Instance inst = fmi.InstantiateModelExchange(name, token, with_resources ? resources : NULL, fmi3False,
                                                     fmi3False, (void *)name, logger);
    if (!inst)
        FAIL("fmi3InstantiateModelExchange(%s) returned NULL", name);
    size_t n = 12345;
    OK(fmi.GetNumberOfContinuousStates(inst, &n));
    if (n != nx)
        FAIL("%s: %zu continuous states when instantiated, the model description has %zu", name, n, nx);
    return inst;
}

/* initialise, enter continuous-time mode, evaluate once: outputs and derivatives into out, der */
static void initialise_and_evaluate(fmi3Instance inst, const char *name, double *out, double *der)
{
    double x[CAP], nominal[CAP];
    size_t n = 12345;
    fmi3Boolean need_update = fmi3True, terminate = fmi3False, nominals_changed, values_changed, next_defined;
    fmi3Boolean enter_event = fmi3True;
    double next_time;
    OK(fmi.EnterInitializationMode(inst, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    OK(fmi.GetNumberOfContinuousStates(inst, &n));
    if (n != nx)
        FAIL("%s: %zu continuous states in initialization mode, expected %zu", name, n, nx);
    OK(fmi.ExitInitializationMode(inst));
    n = 12345;
    OK(fmi.GetNumberOfContinuousStates(inst, &n));
    if (n != nx)
        FAIL("%s: %zu continuous states in event mode, expected %zu", name, n, nx);
    OK(fmi.UpdateDiscreteStates(inst, &need_update, &terminate, &nominals_changed, &values_changed, &next_defined,
                                &next_time));
    if (terminate)
        FAIL("%s: UpdateDiscreteStates asks to terminate", name);
    OK(fmi.EnterContinuousTimeMode(inst));
    OK(fmi.GetNumberOfContinuousStates(inst, &n));
    if (n != nx)
        FAIL("%s: %zu continuous states in continuous-time mode, expected %zu", name, n, nx);
    n = 12345;
    OK(fmi.GetNumberOfEventIndicators(inst, &n));
    if (n != nz)
        FAIL("%s: %zu event indicators, the model description has %zu", name, n, nz);
    OK(fmi.GetNominalsOfContinuousStates(inst, nominal, nx));
    for (size_t i = 0; i < nx; i++)
        if (!(nominal[i] > 0.0) || !isfinite(nominal[i]))
            FAIL("%s: nominal of state %zu is %g (must be positive and finite)", name, i, nominal[i]);
    OK(fmi.GetContinuousStates(inst, x, nx));
    all_finite("states", x, nx);
    OK(fmi.SetTime(inst, 1e-3));
    OK(fmi.SetContinuousStates(inst, x, nx));
    if (nin)
        OK(fmi.SetFloat64(inst, in_vr, nin, in_val, nin));
    OK(fmi.GetFloat64(inst, out_vr, nout, out, nout));
    all_finite("outputs", out, nout);
    OK(fmi.GetContinuousStateDerivatives(inst, der, nx));
    all_finite("derivatives", der, nx);
    OK(fmi.CompletedIntegratorStep(inst, fmi3True, &enter_event, &terminate));
    if (terminate)
        FAIL("%s: CompletedIntegratorStep asks to terminate", name);
}

static void same(const char *what, const double *a, const double *b, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (a[i] != b[i])
            FAIL("%s[%zu]: %.17g here, %.17g on instance a", what, i, b[i], a[i]);
}

static void print(const char *what, const double *v, size_t n)
{
    printf("%s", what);
    for (size_t i = 0; i < n; i++)
        printf(" %.17g", v[i]);
    printf("\n");
}

#define RESOLVE(name) do { fmi.name = (fmi3##name##TYPE *)dlsym(lib, "fmi3" #name); \
    if (!fmi.name) FAIL("%s lacks fmi3" #name, path); } while (0)

#include "couple.h"

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "couple") == 0)
        return couple(argv[2]);
    if (argc != 9)
        FAIL("usage: host FMU_DIR MODEL_IDENTIFIER TOKEN N_STATES N_EVENT_INDICATORS IN_VRS OUT_VRS IN_VALUES\n"
             "       host couple SPEC_FILE");
    dir = argv[1], ident = argv[2], token = argv[3];
    nx = strtoul(argv[4], NULL, 10), nz = strtoul(argv[5], NULL, 10);
    static double tmp[CAP];
    nin = parse_list(argv[6], tmp, CAP);
    for (size_t i = 0; i < nin; i++)
        in_vr[i] = (fmi3ValueReference)tmp[i];
    nout = parse_list(argv[7], tmp, CAP);
    for (size_t i = 0; i < nout; i++)
        out_vr[i] = (fmi3ValueReference)tmp[i];
    if (parse_list(argv[8], in_val, CAP) != nin)
        FAIL("%zu input values for %zu inputs", parse_list(argv[8], in_val, CAP), nin);
    if (nx > CAP || nout > CAP)
        FAIL("too many states or outputs");

    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/x86_64-linux/%s.so", dir, ident);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib)
        FAIL("dlopen failed: %s", dlerror());
    RESOLVE(GetVersion); RESOLVE(InstantiateModelExchange); RESOLVE(FreeInstance);
    RESOLVE(EnterInitializationMode); RESOLVE(ExitInitializationMode); RESOLVE(UpdateDiscreteStates);
    RESOLVE(EnterContinuousTimeMode); RESOLVE(GetNumberOfContinuousStates); RESOLVE(GetNumberOfEventIndicators);
    RESOLVE(GetNominalsOfContinuousStates); RESOLVE(GetContinuousStates); RESOLVE(SetContinuousStates);
    RESOLVE(GetContinuousStateDerivatives); RESOLVE(SetTime); RESOLVE(SetFloat64); RESOLVE(GetFloat64);
    RESOLVE(CompletedIntegratorStep); RESOLVE(Terminate); RESOLVE(Reset);
    if (strcmp(fmi.GetVersion(), "3.0") != 0)
        FAIL("fmi3GetVersion returned %s", fmi.GetVersion());

    static double out_a[CAP], der_a[CAP], out_b[CAP], der_b[CAP];
    fmi3Instance a = instantiate("a", 1);
    initialise_and_evaluate(a, "a", out_a, der_a);
    print("outputs", out_a, nout);
    print("derivatives", der_a, nx);

    fmi3Instance b = instantiate("b", 1);               /* a second instance alongside the first */
    initialise_and_evaluate(b, "b", out_b, der_b);
    same("outputs of instance b", out_a, out_b, nout);
    same("derivatives of instance b", der_a, der_b, nx);

    OK(fmi.Terminate(a));
    size_t n = 12345;
    OK(fmi.GetNumberOfContinuousStates(a, &n));
    if (n != nx)
        FAIL("a: %zu continuous states when terminated, expected %zu", n, nx);
    OK(fmi.Reset(a));
    n = 12345;
    OK(fmi.GetNumberOfContinuousStates(a, &n));
    if (n != nx)
        FAIL("a: %zu continuous states after Reset, expected %zu", n, nx);
    initialise_and_evaluate(a, "a after Reset", out_b, der_b);
    same("outputs after Reset", out_a, out_b, nout);
    same("derivatives after Reset", der_a, der_b, nx);
    OK(fmi.Terminate(a));
    fmi.FreeInstance(a);
    OK(fmi.Terminate(b));
    fmi.FreeInstance(b);

    fmi3Instance c = instantiate("c", 0);            /* again after freeing; no resourcePath */
    initialise_and_evaluate(c, "c", out_b, der_b);
    same("outputs of a new instance", out_a, out_b, nout);
    same("derivatives of a new instance", der_a, der_b, nx);
    fmi.FreeInstance(c);
    fmi.FreeInstance(NULL);                          /* allowed: does nothing */

    if (dlclose(lib) != 0)
        FAIL("dlclose failed: %s", dlerror());
    printf("done\n");
    return 0;
}
