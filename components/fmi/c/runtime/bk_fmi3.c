/*
 * The FMI 3.0 co-simulation layer of a native block FMU: the FMI 2.0 layer (bk_fmi2.c) inside,
 * call for call, so both builds run the same code on the same memory and say the same words
 * (the FMI 2.0 call names in a message become the FMI 3.0 ones).  Included after the block's
 * generated C, which is compiled with FMI2_FUNCTION_PREFIX bk2_ (runtime/bk_support.h), so the
 * FMI 2.0 functions are this file's helpers, not the binary's interface.
 *
 * Mapping: fmi3EnterInitializationMode = fmi2SetupExperiment + fmi2EnterInitializationMode;
 * Float64 = Real, Int32 = Integer, Boolean, String, the FMU state; fmi3DoStep = fmi2DoStep, no
 * event mode.  FMI 3.0's independent variable `time` has the value reference BK_N_VARS and reads
 * the FMU's clock.  Every other FMI 3.0 function returns fmi3Error with a message naming it.
 *
 * Early return (a block with event outputs, ports.Var.event: the mesh's contact side, the
 * clutch's stage; mightReturnEarlyFromDoStep="true"): when the host allows it, doStep looks for
 * the first time within the step at which an event output differs from its value at the step's
 * start, evaluating the block's own kernel at the inputs carried to t + s as doStep carries them
 * (phi + w s), and steps only to there (bisection to EVENT_TOL of the step), returning early.  A
 * change that goes and comes back within one step is not seen: a master takes steps shorter than
 * the shortest contact.
 */
#include "bk_fmi3_common.h" /* fmi3Functions.h, the names in messages, the list of calls */

#define BK3_LIVE 0x6b626633u
#define BK_TIME_VR ((fmi3ValueReference)BK_N_VARS)

typedef struct {
    unsigned live;                 /* BK3_LIVE while the instance exists */
    fmi2Component inner;           /* the FMI 2.0 instance (a bk_instance) */
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int early;                     /* the host allows early return (earlyReturnAllowed) */
} bk3_instance;

#define EVENT_TOL 1e-9             /* of the step: where a located event lies */

#define INSTANCE3() bk3_instance *w = (bk3_instance *)(instance); \
    if (w == NULL || w->live != BK3_LIVE) return fmi3Error;

static void bk3_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                       fmi2String message, ...)
{
    bk3_instance *w = (bk3_instance *)env;
    char text[BK_TEXT], said[BK_TEXT];
    va_list ap;
    (void)name;
    if (w == NULL || w->log == NULL) return;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    bk3_translate(text, said, sizeof said);
    w->log(w->env, (fmi3Status)status, category, said);
}

static fmi3Status bk3_say(bk3_instance *w, fmi3Status status, const char *call, const char *msg)
{
    char text[BK_TEXT];
    if (w->log != NULL) {
        snprintf(text, sizeof text, "%s '%s': %s: %s", BK_BLOCK, ((bk_instance *)w->inner)->name, call, msg);
        w->log(w->env, status, status == fmi3Error ? "logStatusError" : "logStatusWarning", text);
    }
    return status;
}

static fmi3Status bk3_unsupported(fmi3Instance instance, const char *what)
{
    INSTANCE3()
    return bk3_say(w, fmi3Error, what, "not supported by this FMU (FMI 3.0 co-simulation without event mode)");
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate; /* no intermediate update: providesIntermediateUpdate="false" */
    bk3_instance *w = (bk3_instance *)calloc(1, sizeof(bk3_instance));
    fmi2CallbackFunctions cb;
    if (w == NULL) return NULL;
    w->env = instanceEnvironment;
    w->log = logMessage;
    w->live = BK3_LIVE;
    memset(&cb, 0, sizeof cb);
    cb.logger = bk3_logger;
    cb.componentEnvironment = w;
    if (eventModeUsed) { /* hasEventMode="false": a host may not ask for it */
        if (logMessage != NULL)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError", BK_BLOCK ": fmi3InstantiateCoSimulation: "
                       "eventModeUsed = true, but this FMU has no event mode (hasEventMode=\"false\")");
        free(w);
        return NULL;
    }
    w->early = earlyReturnAllowed && BK_N_EVENTS > 0;
    w->inner = fmi2Instantiate(instanceName, fmi2CoSimulation, instantiationToken, resourcePath, &cb,
                               visible ? fmi2True : fmi2False, loggingOn ? fmi2True : fmi2False);
    if (w->inner == NULL) { free(w); return NULL; }
    return (fmi3Instance)w;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage != NULL)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   BK_BLOCK ": this FMU supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    return fmi3InstantiateModelExchange(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                        instanceEnvironment, logMessage);
}

void fmi3FreeInstance(fmi3Instance instance)
{
    bk3_instance *w = (bk3_instance *)instance;
    if (w == NULL || w->live != BK3_LIVE) return; /* freed twice, or not ours */
    *(volatile unsigned *)&w->live = 0;
    fmi2FreeInstance(w->inner);
    free(w);
}

/* the event outputs of the kernel at t + s, the inputs carried there as doStep carries them */
static void bk3_events_at(bk_instance *c, double s, double *ev)
{
    double u[BK_N_INPUTS + 1];
    memcpy(u, c->u, sizeof u);
    for (int k = 0; k < BK_N_FLANGES; k++) u[BK_FLANGES[k][0]] += u[BK_FLANGES[k][1]] * s;
    bk_outputs_at(c, c->t + s, u);
    for (int e = 0; e < BK_N_EVENTS; e++) ev[e] = c->y[BK_EVENTS[e]];
}

static int bk3_same(const double *a, const double *b)
{
    for (int e = 0; e < BK_N_EVENTS; e++)
        if (a[e] != b[e]) return 0;
    return 1;
}

/* the step to take: h, or the first s in (0, h) at which an event output changes (located to
   EVENT_TOL h, on the far side of the change, so the next step starts after the event) */
static double bk3_step_to_event(bk_instance *c, double h)
{
    double ev0[BK_N_EVENTS + 1], ev[BK_N_EVENTS + 1], lo = 0.0, hi = h;
    double y[BK_N_OUTPUTS + 1], key_t;
    bk_model m;
    if (!c->built || c->state != BK_STEPPING) return h;
    bk_outputs_at(c, c->t, c->u); /* the step's own first evaluation (and the kernel's start) */
    for (int e = 0; e < BK_N_EVENTS; e++) ev0[e] = c->y[BK_EVENTS[e]];
    /* kept, so that the probes cost no second evaluation at (t, u): doStep finds it in place */
    m = c->m;
    key_t = c->key_t;
    memcpy(y, c->y, sizeof y);
    bk3_events_at(c, h, ev);
    if (!bk3_same(ev0, ev)) {
        while (hi - lo > EVENT_TOL * h) {
            double mid = 0.5 * (lo + hi);
            bk3_events_at(c, mid, ev);
            if (bk3_same(ev0, ev)) lo = mid; else hi = mid;
        }
    }
    c->m = m;
    c->key_t = key_t;
    memcpy(c->key_u, c->u, sizeof c->key_u);
    memcpy(c->y, y, sizeof y);
    c->key_valid = 1;
    return hi;
}

/* -- FMU state: the FMI 2.0 layer's, the same buffer ------------------------------------------ */
#define BK3_INSTANCE_T bk3_instance
#define BK3_SAY bk3_say
#define BK3_TIME_VR(w) BK_TIME_VR
#define BK3_CLOCK(w, tp) (*(tp) = ((bk_instance *)(w)->inner)->t, fmi3OK)
#define BK3_PROBE(w, h) bk3_step_to_event((bk_instance *)(w)->inner, (h))
#include "bk_fmi3_layer.h" /* the calls both FMI 3.0 builds map one to one onto their FMI 2.0 layer */

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState s, size_t *size)
{ INSTANCE3() return (fmi3Status)fmi2SerializedFMUstateSize(w->inner, s, size); }
fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState s, fmi3Byte serializedState[], size_t size)
{ INSTANCE3() return (fmi3Status)fmi2SerializeFMUstate(w->inner, s, (fmi2Byte *)serializedState, size); }
fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *s)
{ INSTANCE3() return (fmi3Status)fmi2DeSerializeFMUstate(w->inner, (const fmi2Byte *)serializedState, size, s); }

/* -- what this FMU does not do: fmi3Error naming the function (bk_fmi3_common.h) ------------------- */
BK3_UNSUPPORTED(BK3_STUB)
