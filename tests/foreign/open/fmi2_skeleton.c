/* The FMI 2.0 co-simulation interface around a small model, the way code generators of other
 * tools ship a fixed runtime beside the generated model (the Reference FMUs' fmi2Functions.c
 * does the same).  Included at the end of a model's C file, after its generated variable table
 * (vars.h: VARS, N_REAL, N_INT, N_STRING, the start values) and its three functions:
 *
 *   static const char *model_check(Model *m);      why the parameters are invalid, or NULL
 *   static void model_outputs(Model *m);           outputs from the inputs and the state at m->time
 *   static void model_step(Model *m, double h);    advance the state from m->time over h
 *
 * Integer and Boolean variables share the int store (fmi2Integer and fmi2Boolean are both int).
 * Every call checks its mode and its value references; an error is logged with the reason.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MODE_INSTANTIATED = 1, MODE_INIT = 2, MODE_STEP = 4, MODE_TERMINATED = 8, MODE_ERROR = 16 };
#define ANY_MODE (MODE_INSTANTIATED | MODE_INIT | MODE_STEP | MODE_TERMINATED | MODE_ERROR)

static void say(Model *m, fmi2Status status, const char *fmt, ...) {
    char text[512];
    va_list args;
    if (m == NULL || m->logger == NULL) return;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    m->logger(m->env, m->name, status, status >= fmi2Error ? "logStatusError" : "logAll", "%s", text);
}

static int wrong_mode(Model *m, const char *function, int allowed) {
    if (m == NULL) return 1;
    if (m->mode & allowed) return 0;
    say(m, fmi2Error, "%s: not allowed in mode %d", function, m->mode);
    return 1;
}

static const Var *find(Model *m, fmi2ValueReference vr, char kind, const char *function) {
    for (size_t k = 0; k < sizeof VARS / sizeof VARS[0]; k++)
        if (VARS[k].vr == vr && (VARS[k].kind == kind || (kind == 'I' && VARS[k].kind == 'E')))
            return &VARS[k];
    say(m, fmi2Error, "%s: unknown value reference %u", function, (unsigned)vr);
    return NULL;
}

/* what may be set now: parameters before the end of initialization, inputs always */
static int settable(Model *m, const Var *v, const char *function) {
    if (v->causality == 'i') return 1;
    if (v->causality == 'p' && (m->mode & (MODE_INSTANTIATED | MODE_INIT))) return 1;
    say(m, fmi2Error, "%s: %s cannot be set %s", function, v->name,
        v->causality == 'p' ? "after initialization" : "(it is an output)");
    return 0;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)n; (void)cat;
    if (c == NULL) return fmi2Error;
    ((Model *)c)->logging = on;
    return fmi2OK;
}

static void defaults(Model *m) {
    memcpy(m->r, REAL_START, sizeof m->r);
    memcpy(m->i, INT_START, sizeof m->i);
    for (int k = 0; k < N_STRING; k++) {
        free(m->s[k]);
        m->s[k] = strdup(STRING_START[k]);
    }
    m->time = 0.0;
    m->mode = MODE_INSTANTIATED;
    model_reset(m);
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *f, fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible;
    if (f == NULL || name == NULL) return NULL;
    if (type != fmi2CoSimulation || guid == NULL || strcmp(guid, MODEL_GUID) != 0) {
        if (f->logger) f->logger(f->componentEnvironment, name, fmi2Error, "logStatusError",
                                 "fmi2Instantiate: co-simulation with GUID %s only", MODEL_GUID);
        return NULL;
    }
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (m == NULL) return NULL;
    m->name = strdup(name);
    m->logger = f->logger;
    m->env = f->componentEnvironment;
    m->logging = logging;
    defaults(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Model *m = (Model *)c;
    if (m == NULL) return;
    for (int k = 0; k < N_STRING; k++) free(m->s[k]);
    free(m->name);
    free(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop) {
    Model *m = (Model *)c;
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    if (wrong_mode(m, "fmi2SetupExperiment", MODE_INSTANTIATED)) return fmi2Error;
    m->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (wrong_mode(m, "fmi2EnterInitializationMode", MODE_INSTANTIATED)) return fmi2Error;
    m->mode = MODE_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (wrong_mode(m, "fmi2ExitInitializationMode", MODE_INIT)) return fmi2Error;
    const char *why = model_check(m);
    if (why != NULL) {
        m->mode = MODE_ERROR;
        say(m, fmi2Error, "fmi2ExitInitializationMode: %s", why);
        return fmi2Error;
    }
    model_reset(m);
    m->mode = MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Model *m = (Model *)c;
    if (wrong_mode(m, "fmi2Terminate", MODE_STEP | MODE_ERROR)) return fmi2Error;
    m->mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    defaults((Model *)c);
    return fmi2OK;
}

#define GETTER(NAME, KIND, TYPE, STORE)                                                          \
    fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t n, TYPE value[]) {   \
        Model *m = (Model *)c;                                                                   \
        if (wrong_mode(m, #NAME, ANY_MODE)) return fmi2Error;                                    \
        if (m->mode & (MODE_INIT | MODE_STEP)) model_outputs(m);                                 \
        for (size_t k = 0; k < n; k++) {                                                         \
            const Var *v = find(m, vr[k], KIND, #NAME);                                          \
            if (v == NULL) return fmi2Error;                                                     \
            value[k] = (TYPE)m->STORE[v->slot];                                                  \
        }                                                                                        \
        return fmi2OK;                                                                           \
    }

#define SETTER(NAME, KIND, TYPE, STORE, CAST)                                                         \
    fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t n, const TYPE value[]) {  \
        Model *m = (Model *)c;                                                                        \
        if (wrong_mode(m, #NAME, MODE_INSTANTIATED | MODE_INIT | MODE_STEP)) return fmi2Error;        \
        for (size_t k = 0; k < n; k++) { /* check all first: a failing call changes nothing */       \
            const Var *v = find(m, vr[k], KIND, #NAME);                                               \
            if (v == NULL || !settable(m, v, #NAME)) return fmi2Error;                                \
        }                                                                                             \
        for (size_t k = 0; k < n; k++) m->STORE[find(m, vr[k], KIND, #NAME)->slot] = CAST(value[k]);  \
        return fmi2OK;                                                                                \
    }

#define AS_IS(x) (x)
#define AS_BOOL(x) ((x) ? fmi2True : fmi2False)
GETTER(fmi2GetReal, 'R', fmi2Real, r)
GETTER(fmi2GetInteger, 'I', fmi2Integer, i)
GETTER(fmi2GetBoolean, 'B', fmi2Boolean, i)
SETTER(fmi2SetReal, 'R', fmi2Real, r, AS_IS)
SETTER(fmi2SetInteger, 'I', fmi2Integer, i, AS_IS)
SETTER(fmi2SetBoolean, 'B', fmi2Boolean, i, AS_BOOL)

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    Model *m = (Model *)c;
    if (wrong_mode(m, "fmi2GetString", ANY_MODE)) return fmi2Error;
    for (size_t k = 0; k < n; k++) {
        const Var *v = find(m, vr[k], 'S', "fmi2GetString");
        if (v == NULL) return fmi2Error;
        value[k] = m->s[v->slot];
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    Model *m = (Model *)c;
    if (wrong_mode(m, "fmi2SetString", MODE_INSTANTIATED | MODE_INIT | MODE_STEP)) return fmi2Error;
    for (size_t k = 0; k < n; k++) {
        const Var *v = find(m, vr[k], 'S', "fmi2SetString");
        if (v == NULL || !settable(m, v, "fmi2SetString")) return fmi2Error;
        free(m->s[v->slot]);
        m->s[v->slot] = strdup(value[k] ? value[k] : "");
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Model *m = (Model *)c;
    (void)noSetPrior;
    if (wrong_mode(m, "fmi2DoStep", MODE_STEP)) return fmi2Error;
    if (h < 0.0) { say(m, fmi2Error, "fmi2DoStep: negative step %g", h); return fmi2Error; }
    m->time = t;
    model_outputs(m);
    model_step(m, h);
    m->time = t + h;
    return fmi2OK;
}

/* what this runtime does not offer (its modelDescription says so) */
#define UNSUPPORTED(NAME, ...)                                                   \
    fmi2Status NAME(__VA_ARGS__) {                                               \
        say((Model *)c, fmi2Error, "%s: not supported by this FMU", #NAME);      \
        return fmi2Error;                                                        \
    }
UNSUPPORTED(fmi2GetFMUstate, fmi2Component c, fmi2FMUstate *s)
UNSUPPORTED(fmi2SetFMUstate, fmi2Component c, fmi2FMUstate s)
UNSUPPORTED(fmi2FreeFMUstate, fmi2Component c, fmi2FMUstate *s)
UNSUPPORTED(fmi2SerializedFMUstateSize, fmi2Component c, fmi2FMUstate s, size_t *n)
UNSUPPORTED(fmi2SerializeFMUstate, fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n)
UNSUPPORTED(fmi2DeSerializeFMUstate, fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
UNSUPPORTED(fmi2GetDirectionalDerivative, fmi2Component c, const fmi2ValueReference u[], size_t nu,
            const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[])
UNSUPPORTED(fmi2SetRealInputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t n,
            const fmi2Integer o[], const fmi2Real v[])
UNSUPPORTED(fmi2GetRealOutputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t n,
            const fmi2Integer o[], fmi2Real v[])
UNSUPPORTED(fmi2CancelStep, fmi2Component c)
UNSUPPORTED(fmi2GetStatus, fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
UNSUPPORTED(fmi2GetIntegerStatus, fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
UNSUPPORTED(fmi2GetStringStatus, fmi2Component c, const fmi2StatusKind s, fmi2String *v)

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    Model *m = (Model *)c;
    if (m == NULL || s != fmi2LastSuccessfulTime || v == NULL) return fmi2Error;
    *v = m->time;
    return fmi2OK;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    Model *m = (Model *)c;
    if (m == NULL || s != fmi2Terminated || v == NULL) return fmi2Error;
    *v = fmi2False;
    return fmi2OK;
}
