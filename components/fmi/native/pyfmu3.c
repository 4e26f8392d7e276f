/*
 * pyfmu3_impl.so's FMI 3.0 co-simulation layer: the Python FMU's FMI 2.0 functions (pyfmu.c,
 * compiled with PYFMU_FMI3: hidden) inside, call for call, as runtime/bk_fmi3.c wraps a native
 * block's FMI 2.0 layer, so both versions run the same code on the same slave
 * (components.fmi.slave.BlockSlave) and say the same words, the FMI 2.0 call names in a message
 * becoming FMI 3.0's (bk_fmi3_common.h).  Loaded by the FMU's binary, native/loader3.c.
 *
 * Mapping: fmi3InstantiateCoSimulation = fmi2Instantiate (the instantiation token is the FMI 2.0
 * guid, the resource path given to it as a file URI); fmi3EnterInitializationMode =
 * fmi2SetupExperiment + fmi2EnterInitializationMode; Float64 = Real, Int32 = Integer, Boolean,
 * String, the FMU state (the FMI 2.0 buffer); fmi3DoStep = fmi2DoStep, no event mode.  FMI 3.0's
 * independent variable `time` (the value reference after the block's variables) reads the
 * slave's clock.  Every other FMI 3.0 function returns fmi3Error with a message naming it.
 *
 * Early return (a block with event outputs: the mesh's contact side, the clutch's stage;
 * mightReturnEarlyFromDoStep="true"): when the host allows it, doStep asks the slave for the step
 * to take (BlockSlave._pyfmu_step_to_event: the block's own kernel at the inputs carried to the
 * step's end, bisected to the first change of an event output, as bk_fmi3.c does in C) and takes
 * that step, returning early with lastSuccessfulTime at the event.
 */
#include "pyfmu.h"
#include "uri.h"
#include "bk_fmi3_common.h"

#define PYFMU3_LIVE 0x70666d33u

typedef struct {
    unsigned live;                 /* PYFMU3_LIVE while the instance exists */
    Component *inner;              /* the FMI 2.0 instance (pyfmu.c) */
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int early;                     /* the host allows early return and the block has event outputs */
    fmi3ValueReference time_vr;    /* the value reference of `time` */
    char *block;                   /* the block's name, for messages */
} Instance3;

#define INSTANCE3() Instance3 *w = (Instance3 *)(instance); \
    if (w == NULL || w->live != PYFMU3_LIVE) return fmi3Error;

/* the FMI 2.0 layer's messages, with FMI 3.0's call names, to the FMI 3.0 log */
static void logger3(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                    fmi2String message, ...)
{
    Instance3 *w = (Instance3 *)env;
    va_list ap;
    (void)name;
    if (w == NULL || w->log == NULL) return;
    va_start(ap, message);
    int n = vsnprintf(NULL, 0, message, ap);
    va_end(ap);
    if (n < 0) return;
    char *text = (char *)malloc((size_t)n + 1), *said = (char *)malloc(3 * (size_t)n + 64); /* a name grows 2.6x at most */
    if (text != NULL && said != NULL) {
        va_start(ap, message);
        vsnprintf(text, (size_t)n + 1, message, ap);
        va_end(ap);
        bk3_translate(text, said, 3 * (size_t)n + 64);
        w->log(w->env, (fmi3Status)status, category ? category : "logAll", said);
    }
    free(text);
    free(said);
}

static fmi3Status say3(Instance3 *w, fmi3Status status, const char *call, const char *msg)
{
    if (w->log != NULL) {
        char text[1024];
        snprintf(text, sizeof text, "%s '%s': %s: %s", w->block ? w->block : "FMU", w->inner->name, call, msg);
        w->log(w->env, status, status == fmi3Error ? "logStatusError" : "logStatusWarning", text);
    }
    return status;
}

static fmi3Status bk3_unsupported(fmi3Instance instance, const char *what)
{
    INSTANCE3()
    return say3(w, fmi3Error, what, "not supported by this FMU (FMI 3.0 co-simulation without event mode)");
}

/* What the layer needs of the slave, once per instance: slave._pyfmu_fmi3() = (block, time's value
   reference, number of event outputs).  0, or -1 with the Python error logged. */
static int slave_info(Instance3 *w)
{
    Component *c = w->inner;
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *r = PyObject_CallMethod(c->slave, "_pyfmu_fmi3", NULL);
    int ok = 0;
    if (r != NULL && PyTuple_Check(r) && PyTuple_Size(r) == 3) {
        w->block = utf8_dup(PyTuple_GetItem(r, 0));
        unsigned long vr = PyLong_AsUnsignedLong(PyTuple_GetItem(r, 1));
        long events = PyLong_AsLong(PyTuple_GetItem(r, 2));
        if (!PyErr_Occurred() && w->block != NULL) {
            w->time_vr = (fmi3ValueReference)vr;
            w->early = w->early && events > 0;
            ok = 1;
        }
    } else if (r != NULL) {
        PyErr_SetString(PyExc_TypeError, "_pyfmu_fmi3() must return (block, time value reference, events)");
    }
    Py_XDECREF(r);
    if (!ok) py_error(c, "fmi3InstantiateCoSimulation");
    PyGILState_Release(gil);
    return ok ? 0 : -1;
}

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
    Instance3 *w = (Instance3 *)calloc(1, sizeof(Instance3));
    if (w == NULL) return NULL;
    w->env = instanceEnvironment;
    w->log = logMessage;
    w->early = earlyReturnAllowed ? 1 : 0;
    fmi2CallbackFunctions cb;
    memset(&cb, 0, sizeof cb);
    cb.logger = logger3;
    cb.componentEnvironment = w;
    char *uri = resourcePath != NULL ? path_to_uri(resourcePath) : NULL; /* the FMI 2.0 layer reads a URI */
    w->inner = (Component *)fmi2Instantiate(instanceName, fmi2CoSimulation, instantiationToken, uri, &cb,
                                            visible ? fmi2True : fmi2False, loggingOn ? fmi2True : fmi2False);
    free(uri);
    if (w->inner == NULL) { free(w); return NULL; }
    w->live = PYFMU3_LIVE;
    if (slave_info(w) != 0 ||
        (eventModeUsed && say3(w, fmi3Error, "fmi3InstantiateCoSimulation", "eventModeUsed = true, but this FMU has "
                               "no event mode (hasEventMode=\"false\")"))) {
        w->live = 0;
        fmi2FreeInstance(w->inner);
        free(w->block);
        free(w);
        return NULL;
    }
    return (fmi3Instance)w;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    Instance3 *w = (Instance3 *)instance;
    if (w == NULL || w->live != PYFMU3_LIVE) return; /* freed twice, or not ours */
    *(volatile unsigned *)&w->live = 0;
    fmi2FreeInstance(w->inner);
    free(w->block);
    free(w);
}


/* the slave's clock (time), after the doSteps the binary did itself */
static fmi3Status clock_of(Instance3 *w, double *t)
{
    Component *c = w->inner;
    if (c->pending) { *t = c->pending_t; return fmi3OK; }
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *r = PyObject_GetAttrString(c->slave, "_t");
    *t = r != NULL ? PyFloat_AsDouble(r) : 0.0;
    Py_XDECREF(r);
    fmi3Status st = PyErr_Occurred() ? (fmi3Status)py_error(c, "fmi3GetFloat64") : fmi3OK;
    PyGILState_Release(gil);
    return st;
}

/* the step to take: h, or where the slave finds the first change of an event output in (0, h)
   (BlockSlave._pyfmu_step_to_event; anything it cannot say leaves the whole step, whose doStep
   then reports what is wrong) */
static double step_to_event(Instance3 *w, double h)
{
    Component *c = w->inner;
    double s = h;
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *r = catch_up(c) == 0 ? PyObject_CallMethod(c->slave, "_pyfmu_step_to_event", "d", h) : NULL;
    if (r != NULL) s = PyFloat_AsDouble(r);
    Py_XDECREF(r);
    if (PyErr_Occurred() || !(s > 0.0 && s <= h)) s = h;
    PyErr_Clear();
    flush_log(c);
    PyGILState_Release(gil);
    return s;
}

/* -- FMU state: the FMI 2.0 layer's, the same buffer ------------------------------------------ */
#define BK3_INSTANCE_T Instance3
#define BK3_SAY say3
#define BK3_TIME_VR(w) ((w)->time_vr)
#define BK3_CLOCK(w, tp) clock_of((w), (tp))
#define BK3_PROBE(w, h) step_to_event((w), (h))
#include "bk_fmi3_layer.h" /* the calls both FMI 3.0 builds map one to one onto their FMI 2.0 layer */

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState s, size_t *size)
{
    INSTANCE3()
    if (size == NULL) return say3(w, fmi3Error, "fmi3SerializedFMUStateSize", "no place for the size");
    return (fmi3Status)fmi2SerializedFMUstateSize(w->inner, s, size);
}
fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState s, fmi3Byte serializedState[], size_t size)
{
    INSTANCE3()
    if (serializedState == NULL && size > 0) return say3(w, fmi3Error, "fmi3SerializeFMUState", "no buffer given");
    return (fmi3Status)fmi2SerializeFMUstate(w->inner, s, (fmi2Byte *)serializedState, size);
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *s)
{
    INSTANCE3()
    if (s == NULL) return say3(w, fmi3Error, "fmi3DeserializeFMUState", "no place for the state");
    return (fmi3Status)fmi2DeSerializeFMUstate(w->inner, (const fmi2Byte *)serializedState, size, s);
}

/* -- what this FMU does not do: fmi3Error naming the function (bk_fmi3_common.h) ------------------- */
BK3_UNSUPPORTED(BK3_STUB)
