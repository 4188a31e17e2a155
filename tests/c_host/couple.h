/* "host couple SPEC": several FMI 3.0 ME FMUs coupled in C with a fixed-step RK4, in the order of the
project's master (cosim/master/integrators.py run_rk4 and system.py): per evaluation at time t every
FMU gets SetTime and its states; the FMUs with states (outputs on the states only) give their outputs;
then each FMU without states (direct feedthrough: the contact) gets its inputs and gives its outputs;
then the FMUs with states get their inputs and give their derivatives. An input is the sum over the
links into it of gain x the source output, plus a rectangular pulse (start <= t < end) where given.
Included by host.c.

SPEC, one item a line (whitespace separated):
  fmu NAME DIR MODEL_IDENTIFIER TOKEN N_STATES
  param NAME f|b|i VR VALUE            (Float64, Boolean, Int32; set before initialisation)
  link FROM_NAME FROM_VR TO_NAME TO_VR GAIN
  pulse NAME VR VALUE START END
  record NAME VR                       (printed at every sample)
  run STEP N_STEPS EVERY               (sample after the first evaluation of every EVERY-th step)
Output: one line per sample, "t v1 v2 ..." (%.17g), then "done". */

enum { MAX_FMUS = 8, MAX_IO = 64, MAX_LINKS = 128, MAX_PARAMS = 128, MAX_STATES = 4096 };

typedef struct {
    char name[64], dir[2048], ident[128], token[256];
    size_t nx, offset;
    void *lib;
    fmi3Instance inst;
    fmi3InstantiateModelExchangeTYPE *Instantiate;
    fmi3FreeInstanceTYPE *Free;
    fmi3EnterInitializationModeTYPE *EnterInit;
    fmi3ExitInitializationModeTYPE *ExitInit;
    fmi3UpdateDiscreteStatesTYPE *Update;
    fmi3EnterContinuousTimeModeTYPE *EnterCT;
    fmi3GetContinuousStatesTYPE *GetX;
    fmi3SetContinuousStatesTYPE *SetX;
    fmi3GetContinuousStateDerivativesTYPE *GetDx;
    fmi3SetTimeTYPE *SetTime;
    fmi3SetFloat64TYPE *SetF;
    fmi3GetFloat64TYPE *GetF;
    fmi3SetBooleanTYPE *SetB;
    fmi3SetInt32TYPE *SetI;
    fmi3TerminateTYPE *Terminate;
    size_t nin, nout;
    fmi3ValueReference in_vr[MAX_IO], out_vr[MAX_IO];
    double in[MAX_IO], out[MAX_IO];
} Fmu;

typedef struct { int from, to; size_t from_k, to_k; double gain; } Link;
typedef struct { int fmu; size_t k; double value, start, end; } Pulse;
typedef struct { int fmu; char kind; fmi3ValueReference vr; double value; } Param;

static Fmu fmus_[MAX_FMUS];
static int nfmu;
static Link links[MAX_LINKS];
static int nlink;
static Pulse pulses[MAX_LINKS];
static int npulse;
static Param params[MAX_PARAMS];
static int nparam;
static struct { int fmu; size_t k; } records[MAX_IO];
static int nrecord;

static int fmu_index(const char *name)
{
    for (int i = 0; i < nfmu; i++)
        if (strcmp(fmus_[i].name, name) == 0)
            return i;
    FAIL("spec: unknown FMU %s", name);
}

static size_t slot(fmi3ValueReference *vrs, size_t *n, fmi3ValueReference vr)
{
    for (size_t i = 0; i < *n; i++)
        if (vrs[i] == vr)
            return i;
    if (*n == MAX_IO)
        FAIL("spec: too many variables");
    vrs[*n] = vr;
    return (*n)++;
}

#define CRES(f, field, fn) do { f->field = (__typeof__(f->field))dlsym(f->lib, "fmi3" fn); \
    if (!f->field) FAIL("%s lacks fmi3" fn, f->name); } while (0)

static void open_fmu(Fmu *f)
{
    char path[4300], resources[4300];
    snprintf(path, sizeof path, "%s/binaries/x86_64-linux/%s.so", f->dir, f->ident);
    f->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f->lib)
        FAIL("dlopen failed: %s", dlerror());
    CRES(f, Instantiate, "InstantiateModelExchange"); CRES(f, Free, "FreeInstance");
    CRES(f, EnterInit, "EnterInitializationMode"); CRES(f, ExitInit, "ExitInitializationMode");
    CRES(f, Update, "UpdateDiscreteStates"); CRES(f, EnterCT, "EnterContinuousTimeMode");
    CRES(f, GetX, "GetContinuousStates"); CRES(f, SetX, "SetContinuousStates");
    CRES(f, GetDx, "GetContinuousStateDerivatives"); CRES(f, SetTime, "SetTime");
    CRES(f, SetF, "SetFloat64"); CRES(f, GetF, "GetFloat64"); CRES(f, SetB, "SetBoolean");
    CRES(f, SetI, "SetInt32"); CRES(f, Terminate, "Terminate");
    snprintf(resources, sizeof resources, "%s/resources/", f->dir);
    f->inst = f->Instantiate(f->name, f->token, resources, fmi3False, fmi3False, f->name, logger);
    if (!f->inst)
        FAIL("%s: fmi3InstantiateModelExchange returned NULL", f->name);
}

static void initialise(Fmu *f, int index, double *x)
{
    for (int i = 0; i < nparam; i++) {
        Param *p = &params[i];
        if (p->fmu != index)
            continue;
        if (p->kind == 'f') {
            OK(f->SetF(f->inst, &p->vr, 1, &p->value, 1));
        } else if (p->kind == 'b') {
            fmi3Boolean b = p->value != 0.0;
            OK(f->SetB(f->inst, &p->vr, 1, &b, 1));
        } else {
            fmi3Int32 v = (fmi3Int32)p->value;
            OK(f->SetI(f->inst, &p->vr, 1, &v, 1));
        }
    }
    fmi3Boolean need_update, terminate, nominals_changed, values_changed, next_defined;
    double next_time;
    OK(f->EnterInit(f->inst, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    OK(f->ExitInit(f->inst));
    OK(f->Update(f->inst, &need_update, &terminate, &nominals_changed, &values_changed, &next_defined, &next_time));
    OK(f->EnterCT(f->inst));
    if (f->nx)
        OK(f->GetX(f->inst, x + f->offset, f->nx));
}

static void gather(Fmu *f, int index, double t)
{
    for (size_t k = 0; k < f->nin; k++)
        f->in[k] = 0.0;
    for (int i = 0; i < nlink; i++)
        if (links[i].to == index)
            f->in[links[i].to_k] += links[i].gain * fmus_[links[i].from].out[links[i].from_k];
    for (int i = 0; i < npulse; i++)
        if (pulses[i].fmu == index && pulses[i].start <= t && t < pulses[i].end)
            f->in[pulses[i].k] += pulses[i].value;
    if (f->nin)
        OK(f->SetF(f->inst, f->in_vr, f->nin, f->in, f->nin));
}

static void rhs(double t, const double *x, double *dx)
{
    for (int i = 0; i < nfmu; i++) {
        Fmu *f = &fmus_[i];
        OK(f->SetTime(f->inst, t));
        if (f->nx)
            OK(f->SetX(f->inst, x + f->offset, f->nx));
    }
    for (int pass = 0; pass < 2; pass++)           /* structures' outputs first, then the feedthrough blocks */
        for (int i = 0; i < nfmu; i++) {
            Fmu *f = &fmus_[i];
            if ((pass == 0) != (f->nx > 0))
                continue;
            if (pass == 1)
                gather(f, i, t);
            if (f->nout)
                OK(f->GetF(f->inst, f->out_vr, f->nout, f->out, f->nout));
        }
    for (int i = 0; i < nfmu; i++) {
        Fmu *f = &fmus_[i];
        if (!f->nx)
            continue;
        gather(f, i, t);
        OK(f->GetDx(f->inst, dx + f->offset, f->nx));
    }
}

static int couple(const char *spec_path)
{
    FILE *spec = fopen(spec_path, "r");
    if (!spec)
        FAIL("cannot read %s", spec_path);
    char line[8192], a[64], b[64];
    double step = 0.0;
    long n_steps = 0, every = 1;
    size_t nx = 0;
    while (fgets(line, sizeof line, spec)) {
        char kind[16];
        if (sscanf(line, "%15s", kind) != 1)
            continue;
        if (strcmp(kind, "fmu") == 0) {
            if (nfmu == MAX_FMUS)
                FAIL("spec: too many FMUs");
            Fmu *f = &fmus_[nfmu];
            if (sscanf(line, "fmu %63s %2047s %127s %255s %zu", f->name, f->dir, f->ident, f->token, &f->nx) != 5)
                FAIL("spec: bad line %s", line);
            f->offset = nx;
            nx += f->nx;
            nfmu++;
        } else if (strcmp(kind, "param") == 0) {
            Param *p = &params[nparam++];
            char k;
            if (nparam > MAX_PARAMS || sscanf(line, "param %63s %c %u %lf", a, &k, &p->vr, &p->value) != 4)
                FAIL("spec: bad line %s", line);
            p->fmu = fmu_index(a), p->kind = k;
        } else if (strcmp(kind, "link") == 0) {
            Link *l = &links[nlink++];
            fmi3ValueReference from_vr, to_vr;
            if (nlink > MAX_LINKS || sscanf(line, "link %63s %u %63s %u %lf", a, &from_vr, b, &to_vr, &l->gain) != 5)
                FAIL("spec: bad line %s", line);
            l->from = fmu_index(a), l->to = fmu_index(b);
            l->from_k = slot(fmus_[l->from].out_vr, &fmus_[l->from].nout, from_vr);
            l->to_k = slot(fmus_[l->to].in_vr, &fmus_[l->to].nin, to_vr);
        } else if (strcmp(kind, "pulse") == 0) {
            Pulse *p = &pulses[npulse++];
            fmi3ValueReference vr;
            if (npulse > MAX_LINKS ||
                sscanf(line, "pulse %63s %u %lf %lf %lf", a, &vr, &p->value, &p->start, &p->end) != 5)
                FAIL("spec: bad line %s", line);
            p->fmu = fmu_index(a);
            p->k = slot(fmus_[p->fmu].in_vr, &fmus_[p->fmu].nin, vr);
        } else if (strcmp(kind, "record") == 0) {
            fmi3ValueReference vr;
            if (nrecord == MAX_IO || sscanf(line, "record %63s %u", a, &vr) != 2)
                FAIL("spec: bad line %s", line);
            records[nrecord].fmu = fmu_index(a);
            records[nrecord].k = slot(fmus_[records[nrecord].fmu].out_vr, &fmus_[records[nrecord].fmu].nout, vr);
            nrecord++;
        } else if (strcmp(kind, "run") == 0) {
            if (sscanf(line, "run %lf %ld %ld", &step, &n_steps, &every) != 3 || every < 1)
                FAIL("spec: bad line %s", line);
        } else {
            FAIL("spec: unknown item %s", kind);
        }
    }
    fclose(spec);
    if (nx > MAX_STATES || step <= 0.0)
        FAIL("spec: too many states or no run line");

    static double x[MAX_STATES], k1[MAX_STATES], k2[MAX_STATES], k3[MAX_STATES], k4[MAX_STATES], xs[MAX_STATES];
    for (int i = 0; i < nfmu; i++)
        open_fmu(&fmus_[i]);
    for (int i = 0; i < nfmu; i++)
        initialise(&fmus_[i], i, x);
    const double h = step, half = 0.5 * step, sixth = step / 6.0;
    for (long n = 0; n <= n_steps; n++) {              /* as run_rk4: t = n h, sample after k1 */
        double t = n * h;
        rhs(t, x, k1);
        if (n % every == 0) {
            printf("%.17g", t);
            for (int r = 0; r < nrecord; r++)
                printf(" %.17g", fmus_[records[r].fmu].out[records[r].k]);
            printf("\n");
        }
        if (n == n_steps)
            break;
        for (size_t i = 0; i < nx; i++)
            xs[i] = x[i] + half * k1[i];
        rhs(t + 0.5 * h, xs, k2);
        for (size_t i = 0; i < nx; i++)
            xs[i] = x[i] + half * k2[i];
        rhs(t + 0.5 * h, xs, k3);
        for (size_t i = 0; i < nx; i++)
            xs[i] = x[i] + h * k3[i];
        rhs(t + h, xs, k4);
        for (size_t i = 0; i < nx; i++)
            x[i] = x[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    for (int i = 0; i < nfmu; i++) {
        OK(fmus_[i].Terminate(fmus_[i].inst));
        fmus_[i].Free(fmus_[i].inst);
    }
    for (int i = 0; i < nfmu; i++)
        if (dlclose(fmus_[i].lib) != 0)
            FAIL("dlclose failed: %s", dlerror());
    printf("done\n");
    return 0;
}
