/*
 * The FMI 2.0 co-simulation layer of a native block FMU, included at the end of the block's
 * generated C file (components/fmi/c/block.py), which defines before it:
 *
 *   BK_BLOCK, BK_GUID                the block's name and the modelDescription's guid
 *   bk_params, bk_model              the parameters by name; prepared constants P, memory S, y and z
 *   BK_VARS[BK_N_VARS]               every variable in value-reference order (vr = index)
 *   BK_N_INPUTS, BK_N_OUTPUTS, BK_N_FLANGES, BK_FLANGES, BK_EAGER
 *   bk_defaults, bk_check, bk_prepare, bk_start, bk_evaluate, bk_update, bk_explain
 *
 * It is the Python FMU's wrapper (components/fmi/slave.py and runtime.BoundBlock) call for call:
 * the same state machine, the same clock, the same moments of evaluation (the first evaluation
 * runs the kernel's start(), doStep commits at the outputs of the step's start, a node evaluates
 * eagerly after doStep), the same messages through the host's logger, fmi2Error sticky until
 * fmi2Reset.  Only the language differs: tests/fmi/test_native.py holds the two builds to the same
 * bits and the same words.
 */
typedef struct {
    fmi2CallbackFunctions cb;
    unsigned live;        /* BK_LIVE while the instance exists (after cb: a freed block keeps it zeroed) */
    char *name;
    int logging;
    int state;
    char first_error[1024];
    bk_params p;
    int built;            /* m is prepared from p (Python: self._block is not None) */
    bk_model m;
    int started;          /* the kernel's start() has run (BoundBlock._started) */
    int key_valid;        /* y, z are those of (key_t, key_u) (BoundBlock._key) */
    double key_t, key_u[BK_N_INPUTS + 1];
    double t;
    double u[BK_N_INPUTS + 1];
    double y[BK_N_OUTPUTS + 1];
    int y_valid;          /* y holds the outputs at (t, u) (the slave's Y_ALL flag) */
    bk_ctx ctx;           /* the arrays prepare made, and what a raise said */
    char *owned[BK_N_VARS]; /* the String parameters' texts the host set */
} bk_instance;

#define BK_NAME BK_BLOCK
#define BK_ON_FAIL(c) ((c)->y_valid = 0)
#define BK_HAS_STATE
#define BK_IDENTIFIER BK_BLOCK
#include "bk_fmi2_common.h"

/* "{'phi_a': 0.0, 'w_a': 1.5}": the inputs as the Python wrapper writes them */
static void bk_inputs_text(bk_instance *c, bk_text *t)
{
    int first = 1;
    bk_printf(t, "{");
    for (int i = 0; i < BK_N_VARS; i++) {
        if (BK_VARS[i].kind != BK_INPUT) continue;
        bk_printf(t, "%s'%s': ", first ? "" : ", ", BK_VARS[i].name);
        bk_repr(t, c->u[BK_VARS[i].index]);
        first = 0;
    }
    bk_printf(t, "}");
}

/* -- the block bound to its parameters (components/runtime.py) ----------------------------- */
static int bk_build(bk_instance *c, bk_text *why)
{
    int bad;
    bk_free_all(&c->ctx); /* the last preparation's arrays: nothing points into them once m is rebuilt */
    c->built = 0;
    c->ctx.raised = 0;
    bk_cur = &c->ctx;
    bad = bk_check(&c->p, why);
    if (!bad) {
        bk_prepare(&c->m, &c->p);
        if (c->ctx.raised) { /* a ValueError of prepare (a geometry out of its range): its words */
            bk_printf(why, "%s", c->ctx.error.s);
            bad = 1;
        }
    }
    bk_cur = NULL;
    if (bad) return 1;
    c->built = 1;
    c->started = 0;
    c->key_valid = 0;
    return 0;
}

static void bk_outputs_at(bk_instance *c, double t, const double *u)
{
    if (c->key_valid && c->key_t == t) { /* == for every input, as Python compares its key tuple */
        int same = 1;
        for (int i = 0; i < BK_N_INPUTS; i++) same &= c->key_u[i] == u[i];
        if (same) return;
    }
    if (!c->started) {
        bk_start(&c->m, t, u);
        c->started = 1;
    }
    bk_evaluate(&c->m, t, u, c->y);
    c->key_t = t;
    memcpy(c->key_u, u, sizeof(double) * BK_N_INPUTS);
    c->key_valid = 1;
}

static void bk_step(bk_instance *c, double t, double h, const double *u)
{
    bk_outputs_at(c, t, u);
    bk_update(&c->m, t, h, u);
    c->key_valid = 0;
}

/* the slave's _output: evaluate (building the block first if a parameter changed), refuse what is
   not finite with the reason the kernel gives */
static fmi2Status bk_fill(bk_instance *c, const char *call)
{
    bk_text t, why;
    t.n = why.n = 0; t.s[0] = why.s[0] = 0; /* not {0}: that clears 8 kB on every read */
    if (c->y_valid) return fmi2OK;
    if (c->state == BK_INSTANTIATED) return bk_fail(c, call, "outputs are known from fmi2EnterInitializationMode on");
    if (!c->built && bk_build(c, &why)) {
        bk_printf(&t, "outputs at t = %.9g s with inputs ", c->t);
        bk_inputs_text(c, &t);
        bk_printf(&t, ": %s", why.s);
        return bk_fail(c, call, t.s);
    }
    bk_outputs_at(c, c->t, c->u);
    for (int j = 0; j < BK_N_OUTPUTS; j++) {
        if (isfinite(c->y[j])) continue;
        for (int i = 0; i < BK_N_VARS; i++)
            if (BK_VARS[i].kind == BK_OUTPUT && BK_VARS[i].index == j) bk_printf(&t, "output %s = ", BK_VARS[i].name);
        bk_float_str(&t, c->y[j]);
        bk_printf(&t, " at t = %.9g s ", c->t);
        if (bk_explain(&c->m, c->t, c->u, &why)) {
            bk_printf(&t, "(%s)", why.s);
        } else {
            bk_printf(&t, "(inputs ");
            bk_inputs_text(c, &t);
            bk_printf(&t, ")");
        }
        return bk_fail(c, call, t.s);
    }
    c->y_valid = 1;
    return fmi2OK;
}

/* the FMI 2.0 rules for setting a variable in the current state, and finite Real inputs only */
static int bk_may_set(bk_instance *c, const char *call, const bk_var *v, double value, int is_int)
{
    bk_text t;
    t.n = 0; t.s[0] = 0;
    if (v->kind == BK_OUTPUT) {
        bk_printf(&t, "%s is an output; outputs cannot be set (value ", v->name);
        is_int ? bk_printf(&t, "%lld", (long long)value) : bk_repr(&t, value);
        bk_printf(&t, " refused)");
        bk_fail(c, call, t.s);
        return 0;
    }
    if (c->state == BK_STEPPING && v->kind == BK_PARAMETER) {
        bk_printf(&t, "parameter %s is fixed (variability 'fixed'): it cannot change after initialization; value ",
                  v->name);
        is_int ? bk_printf(&t, "%lld", (long long)value) : bk_repr(&t, value);
        bk_printf(&t, " refused (set it before fmi2ExitInitializationMode)");
        bk_fail(c, call, t.s);
        return 0;
    }
    if (v->kind == BK_INPUT && v->type == BK_REAL && !isfinite(value)) {
        bk_printf(&t, "input %s = ", v->name);
        bk_repr(&t, value);
        bk_printf(&t, " is not finite; allowed: a finite number (%s)", v->unit);
        bk_fail(c, call, t.s);
        return 0;
    }
    return 1;
}

/* -- FMI functions ------------------------------------------------------------------------ */
static void bk_fresh(bk_instance *c)
{
    bk_free_strings(c);
    bk_free_all(&c->ctx);
    c->state = BK_INSTANTIATED;
    c->first_error[0] = 0;
    bk_defaults(&c->p);
    c->built = c->started = c->key_valid = c->y_valid = 0;
    c->t = 0.0;
    memset(c->u, 0, sizeof c->u);
    for (int i = 0; i < BK_N_VARS; i++)
        if (BK_VARS[i].kind == BK_INPUT) c->u[BK_VARS[i].index] = BK_VARS[i].start;
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    INSTANCE()
    const char *call = "fmi2SetupExperiment";
    bk_text t;
    t.n = 0; t.s[0] = 0;
    if (bk_require(c, call, 1 << BK_INSTANTIATED)) return fmi2Error;
    const char *names[3] = {"startTime", "stopTime", "tolerance"};
    double values[3] = {startTime, stopTime, tolerance};
    int given[3] = {1, stopTimeDefined != 0, toleranceDefined != 0};
    for (int i = 0; i < 3; i++) {
        if (given[i] && !isfinite(values[i])) {
            bk_printf(&t, "%s = ", names[i]);
            bk_repr(&t, values[i]);
            bk_printf(&t, " is not finite");
            return bk_fail(c, call, t.s);
        }
    }
    if (stopTimeDefined && stopTime < startTime) {
        bk_printf(&t, "stopTime = ");
        bk_repr(&t, stopTime);
        bk_printf(&t, " is before startTime = ");
        bk_repr(&t, startTime);
        return bk_fail(c, call, t.s);
    }
    c->t = startTime;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    INSTANCE()
    bk_text why;
    why.n = 0; why.s[0] = 0;
    char text[BK_TEXT];
    if (bk_require(c, "fmi2ExitInitializationMode", 1 << BK_INITIALIZATION)) return fmi2Error;
    if (bk_build(c, &why)) { /* a bad parameter: the message says which and why */
        c->state = BK_ERROR;
        snprintf(c->first_error, sizeof c->first_error, "fmi2ExitInitializationMode: %s", why.s);
        snprintf(text, sizeof text, "%s '%s': %s", BK_BLOCK, c->name, why.s);
        bk_log(c, fmi2Error, text);
        return fmi2Error;
    }
    c->y_valid = 0;
    c->state = BK_STEPPING;
    return fmi2OK;
}

static double *bk_param_real(bk_instance *c, const bk_var *v) { return (double *)((char *)&c->p + v->index); }
static int64_t *bk_param_int(bk_instance *c, const bk_var *v) { return (int64_t *)((char *)&c->p + v->index); }

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    INSTANCE()
    if (c->state != BK_STEPPING && bk_require(c, "fmi2GetReal", ANY_BUT_ERROR)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const bk_var *v = bk_variable(c, "fmi2GetReal", vr[i], BK_REAL);
        if (v == NULL) return fmi2Error;
        if (v->kind == BK_OUTPUT) {
            if (bk_fill(c, "fmi2GetReal")) return fmi2Error;
            value[i] = c->y[v->index];
        } else if (v->kind == BK_INPUT) {
            value[i] = c->u[v->index];
        } else {
            value[i] = *bk_param_real(c, v);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    INSTANCE()
    if (c->state != BK_STEPPING && bk_require(c, "fmi2SetReal", SETTABLE)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const bk_var *v = vr[i] < (fmi2ValueReference)BK_N_VARS ? &BK_VARS[vr[i]] : NULL;
        if (v != NULL && v->kind == BK_INPUT && v->type == BK_REAL && isfinite(value[i])) {
            c->u[v->index] = value[i];
            continue;
        }
        v = bk_variable(c, "fmi2SetReal", vr[i], BK_REAL);
        if (v == NULL || !bk_may_set(c, "fmi2SetReal", v, value[i], 0)) return fmi2Error;
        *bk_param_real(c, v) = value[i];
        c->built = 0; /* rebuilt (and checked) at fmi2ExitInitializationMode */
    }
    c->y_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    INSTANCE()
    if (bk_require(c, "fmi2GetInteger", ANY_BUT_ERROR)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const bk_var *v = bk_variable(c, "fmi2GetInteger", vr[i], BK_INTEGER);
        if (v == NULL) return fmi2Error;
        if (v->kind == BK_OUTPUT) {
            if (bk_fill(c, "fmi2GetInteger")) return fmi2Error;
            value[i] = (fmi2Integer)c->y[v->index];
        } else {
            value[i] = (fmi2Integer)*bk_param_int(c, v);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    INSTANCE()
    if (bk_require(c, "fmi2SetInteger", SETTABLE)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const bk_var *v = bk_variable(c, "fmi2SetInteger", vr[i], BK_INTEGER);
        if (v == NULL || !bk_may_set(c, "fmi2SetInteger", v, (double)value[i], 1)) return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) *bk_param_int(c, &BK_VARS[vr[i]]) = value[i];
    c->built = 0;
    c->y_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    INSTANCE()
    (void)value;
    if (bk_require(c, "fmi2GetBoolean", ANY_BUT_ERROR)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++)
        if (bk_variable(c, "fmi2GetBoolean", vr[i], BK_BOOLEAN) == NULL) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    INSTANCE()
    (void)value;
    if (bk_require(c, "fmi2SetBoolean", SETTABLE)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++)
        if (bk_variable(c, "fmi2SetBoolean", vr[i], BK_BOOLEAN) == NULL) return fmi2Error;
    return fmi2OK;
}

static bk_str *bk_param_str(bk_instance *c, const bk_var *v) { return (bk_str *)((char *)&c->p + v->index); }

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    INSTANCE()
    if (bk_require(c, "fmi2GetString", ANY_BUT_ERROR)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const bk_var *v = bk_variable(c, "fmi2GetString", vr[i], BK_STRING);
        if (v == NULL) return fmi2Error;
        value[i] = bk_param_str(c, v)->s;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    INSTANCE()
    const char *call = "fmi2SetString";
    if (bk_require(c, call, SETTABLE)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const bk_var *v = bk_variable(c, call, vr[i], BK_STRING);
        if (v == NULL) return fmi2Error;
        if (c->state == BK_STEPPING) { /* the words of bk_may_set, with the text as Python's repr */
            bk_text t;
            bk_msg m = bk_cat_str_repr(bk_none(), value[i] ? value[i] : "");
            t.n = 0; t.s[0] = 0;
            bk_printf(&t, "parameter %s is fixed (variability 'fixed'): it cannot change after initialization; "
                      "value %s refused (set it before fmi2ExitInitializationMode)", v->name, m.s);
            return bk_fail(c, call, t.s);
        }
    }
    for (size_t i = 0; i < nvr; i++) {
        const char *text = value[i] ? value[i] : "";
        char *copy = (char *)malloc(strlen(text) + 1);
        if (copy == NULL) return bk_fail(c, call, "out of memory");
        strcpy(copy, text);
        free(c->owned[vr[i]]);
        c->owned[vr[i]] = copy;
        bk_param_str(c, &BK_VARS[vr[i]])->s = copy;
    }
    c->built = 0;
    c->y_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    INSTANCE()
    (void)noSetFMUStatePriorToCurrentPoint;
    bk_text m;
    m.n = 0; m.s[0] = 0;
    if (c->state != BK_STEPPING && bk_require(c, "fmi2DoStep", 1 << BK_STEPPING)) return fmi2Error;
    if (!(h > 0.0 && isfinite(h))) {
        bk_printf(&m, "communicationStepSize = ");
        bk_repr(&m, h);
        bk_printf(&m, " at t = ");
        bk_repr(&m, t);
        bk_printf(&m, " s; allowed: a finite number > 0 s");
        return bk_fail(c, "fmi2DoStep", m.s);
    }
    if (!isfinite(t)) {
        bk_printf(&m, "currentCommunicationPoint = ");
        bk_repr(&m, t);
        bk_printf(&m, " is not finite");
        return bk_fail(c, "fmi2DoStep", m.s);
    }
    /* at the FMU's own clock, where the outputs were just evaluated (components/fmi/slave.py do_step) */
    bk_step(c, c->t, h, c->u);
    c->t = t + h;
    /* the flange angles carried to the end of the step, phi += w h, for a master that reads first */
    for (int k = 0; k < BK_N_FLANGES; k++) c->u[BK_FLANGES[k][0]] += c->u[BK_FLANGES[k][1]] * h;
    c->y_valid = 0;
    if (BK_EAGER) {
        double total = 0.0;
        bk_outputs_at(c, c->t, c->u);
        for (int j = 0; j < BK_N_OUTPUTS; j++) total += c->y[j];
        c->y_valid = total - total == 0.0; /* kept if finite; else the next read says why */
    }
    return fmi2OK;
}


/* -- FMU state (FMI 2.0 section 2.1.8) --------------------------------------------------------
   A state is one buffer, the same in memory and serialized: a header (this FMU's guid, the size),
   the instance's clock, inputs, outputs, flags, parameters and model, then the texts of the String
   parameters.  Restoring takes the parameters, prepares them again (prepare is deterministic: the
   same P to the bit, its arrays in this instance's own arena) and puts back the memory S, the last
   evaluation (y, z and its key) and the clock: the run goes on as if it had never left.  So a
   serialized state also restores into a fresh instance of the same FMU. */
#define BK_STATE_MAGIC "bkstate1"
typedef struct {
    char magic[8];
    char guid[64];
    uint64_t size;
    int state, built, started, key_valid, y_valid;
    double t, key_t;
    double key_u[BK_N_INPUTS + 1], u[BK_N_INPUTS + 1], y[BK_N_OUTPUTS + 1];
    bk_params p; /* the String parameters' pointers mean nothing here: their texts follow */
    bk_model m;  /* S, y and z are read back; P is prepared again from p */
} bk_snapshot;

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *s)
{
    INSTANCE()
    if (s == NULL) return fmi2OK;
    /* A host that hands over the state itself instead of a pointer to it (fmusim 0.0.39 does) would
       have us free the state's first bytes as a pointer.  Those bytes are our magic, never a
       pointer (0x3165746174736b62 is not a canonical address), so the mistake is told apart from a
       call as the standard has it: the state is freed, and the host warned through its logger. */
    if (memcmp((const void *)s, BK_STATE_MAGIC, 8) == 0) {
        char text[BK_TEXT];
        free((void *)s);
        snprintf(text, sizeof text, "%s '%s': fmi2FreeFMUstate: given the FMU state itself, not a pointer to it "
                 "(the standard's call takes a pointer to the state); the state is freed", BK_NAME, c->name);
        bk_log(c, fmi2Warning, text);
        return fmi2OK; /* the call did what it is for; fmusim ends a restored run on anything else */
    }
    free(*s);
    *s = NULL;
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *s)
{
    INSTANCE()
    size_t size = sizeof(bk_snapshot);
    if (bk_require(c, "fmi2GetFMUstate", ANY_BUT_ERROR)) return fmi2Error;
    if (s == NULL) return bk_fail(c, "fmi2GetFMUstate", "no place for the state (FMUstate pointer NULL)");
    for (int i = 0; i < BK_N_VARS; i++)
        if (BK_VARS[i].type == BK_STRING) size += 4 + strlen(((bk_str *)((char *)&c->p + BK_VARS[i].index))->s);
    bk_snapshot *snap = (bk_snapshot *)calloc(1, size);
    if (snap == NULL) return bk_fail(c, "fmi2GetFMUstate", "out of memory");
    memcpy(snap->magic, BK_STATE_MAGIC, 8);
    snprintf(snap->guid, sizeof snap->guid, "%s", BK_GUID);
    snap->size = size;
    snap->state = c->state;
    snap->built = c->built;
    snap->started = c->started;
    snap->key_valid = c->key_valid;
    snap->y_valid = c->y_valid;
    snap->t = c->t;
    snap->key_t = c->key_t;
    memcpy(snap->key_u, c->key_u, sizeof snap->key_u);
    memcpy(snap->u, c->u, sizeof snap->u);
    memcpy(snap->y, c->y, sizeof snap->y);
    snap->p = c->p;
    snap->m = c->m;
    char *at = (char *)(snap + 1);
    for (int i = 0; i < BK_N_VARS; i++) {
        if (BK_VARS[i].type != BK_STRING) continue;
        const char *text = ((bk_str *)((char *)&c->p + BK_VARS[i].index))->s;
        uint32_t n = (uint32_t)strlen(text);
        memcpy(at, &n, 4);
        memcpy(at + 4, text, n);
        at += 4 + n;
    }
    free(*s);
    *s = (fmi2FMUstate)snap;
    return fmi2OK;
}

/* the state in buf is one of this FMU's (its guid, a size that adds up), or why not */
static const char *bk_state_problem(const void *buf, size_t n)
{
    const bk_snapshot *snap = (const bk_snapshot *)buf;
    size_t need = sizeof(bk_snapshot);
    if (buf == NULL || n < sizeof(bk_snapshot) || memcmp(snap->magic, BK_STATE_MAGIC, 8) != 0)
        return "not an FMU state of a native block (a corrupt buffer, or another tool's)";
    if (strncmp(snap->guid, BK_GUID, sizeof snap->guid) != 0)
        return "an FMU state of another FMU or build (its guid is not this FMU's)";
    const char *at = (const char *)(snap + 1);
    for (int i = 0; i < BK_N_VARS; i++) {
        uint32_t len;
        if (BK_VARS[i].type != BK_STRING) continue;
        if (need + 4 > n) return "a truncated FMU state";
        memcpy(&len, at, 4);
        need += 4 + len;
        at += 4 + len;
        if (need > n) return "a truncated FMU state";
    }
    if (need != snap->size || need != n) return "an FMU state whose size does not add up (a corrupt buffer)";
    return NULL;
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate s)
{
    INSTANCE()
    const bk_snapshot *snap = (const bk_snapshot *)s;
    const char *why;
    bk_text t;
    t.n = 0; t.s[0] = 0;
    if (bk_require(c, "fmi2SetFMUstate", ANY_BUT_ERROR)) return fmi2Error;
    why = bk_state_problem(s, s != NULL ? (size_t)snap->size : 0);
    if (why != NULL) return bk_fail(c, "fmi2SetFMUstate", why);
    /* the parameters, their texts copied into this instance */
    bk_params p = snap->p;
    const char *at = (const char *)(snap + 1);
    for (int i = 0; i < BK_N_VARS; i++) {
        uint32_t n;
        if (BK_VARS[i].type != BK_STRING) continue;
        memcpy(&n, at, 4);
        char *copy = (char *)malloc((size_t)n + 1);
        if (copy == NULL) return bk_fail(c, "fmi2SetFMUstate", "out of memory");
        memcpy(copy, at + 4, n);
        copy[n] = 0;
        free(c->owned[i]);
        c->owned[i] = copy;
        ((bk_str *)((char *)&p + BK_VARS[i].index))->s = copy;
        at += 4 + n;
    }
    c->p = p;
    c->built = 0;
    if (snap->built && bk_build(c, &t)) return bk_fail(c, "fmi2SetFMUstate", t.s);
    if (snap->built) { /* the prepared P is this instance's; the memory and the last evaluation are the state's */
        c->m.S = snap->m.S;
        c->m.y = snap->m.y;
        c->m.z = snap->m.z;
    }
    c->state = snap->state;
    c->started = snap->started;
    c->key_valid = snap->key_valid;
    c->y_valid = snap->y_valid;
    c->t = snap->t;
    c->key_t = snap->key_t;
    memcpy(c->key_u, snap->key_u, sizeof c->key_u);
    memcpy(c->u, snap->u, sizeof c->u);
    memcpy(c->y, snap->y, sizeof c->y);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate s, size_t *n)
{
    INSTANCE()
    const char *why = bk_state_problem(s, s != NULL ? (size_t)((const bk_snapshot *)s)->size : 0);
    if (why != NULL) return bk_fail(c, "fmi2SerializedFMUstateSize", why);
    *n = (size_t)((const bk_snapshot *)s)->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate s, fmi2Byte b[], size_t n)
{
    INSTANCE()
    const char *why = bk_state_problem(s, s != NULL ? (size_t)((const bk_snapshot *)s)->size : 0);
    if (why != NULL) return bk_fail(c, "fmi2SerializeFMUstate", why);
    if (n < (size_t)((const bk_snapshot *)s)->size)
        return bk_fail(c, "fmi2SerializeFMUstate", "the buffer is smaller than fmi2SerializedFMUstateSize said");
    memcpy(b, s, (size_t)((const bk_snapshot *)s)->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
{
    INSTANCE()
    const char *why = bk_state_problem(b, n);
    if (why != NULL) return bk_fail(c, "fmi2DeSerializeFMUstate", why);
    void *copy = malloc(n);
    if (copy == NULL) return bk_fail(c, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(copy, b, n);
    free(*s);
    *s = (fmi2FMUstate)copy;
    return fmi2OK;
}
