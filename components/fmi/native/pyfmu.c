/*
 * FMI 2.0 co-simulation binary that runs a Python slave (components.fmi.slave.BlockSlave).
 *
 * Why our own binary instead of PythonFMU's: PythonFMU 0.7 turns every Python
 * exception into fmi2Fatal and, in the same move, releases the Python
 * instance, so the next call on that instance (fmi2FreeInstance included)
 * dereferences freed objects and crashes the host.  A bad parameter must be
 * an fmi2Error with a message, and the host must live on.  Here every Python
 * exception is logged (with its traceback) through the host's logger and
 * returned as fmi2Error; the instance stays valid and can be freed.
 *
 * The Python side keeps PythonFMU's method names (get_real, do_step, ...), so
 * the FMU's modelDescription and resources are still produced by PythonFMU's
 * builder; only the binary is replaced.
 *
 * Written against CPython's limited API (stable ABI, abi3) of 3.8: one build
 * runs in every CPython from 3.8 on, whatever headers compiled it, so no
 * macro that reads an object's layout (PyList_SET_ITEM, PySequence_Fast_*,
 * PyUnicode_AsUTF8) and no PyConfig.  The pre-initialisation calls that the
 * limited API still carries but later versions deprecate (Py_SetPythonHome,
 * the Py_*Flag globals) are looked up at run time, so that a Python without
 * them is refused with a message instead of failing to load this library.
 */
#include "pyfmu.h"
#include "uri.h"

#define ENTER(c) Component *c = (Component *)(comp); if (!LIVE(c)) return fmi2Error; \
    PyGILState_STATE gil__ = PyGILState_Ensure(); fmi2Status st__ = fmi2OK; \
    if (catch_up(c) != 0) FAIL("setting the slave's clock")
#define LEAVE() flush_log(c); PyGILState_Release(gil__); return st__;
#define FAIL(where) { st__ = py_error(c, where); PyGILState_Release(gil__); return st__; }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Component *c = (Component *)calloc(1, sizeof(Component));
    if (c == NULL) return NULL;
    c->live = PYFMU_LIVE;
    if (functions != NULL) c->cb = *functions;
    c->name = strdup(instanceName ? instanceName : "instance");
    c->logging = loggingOn ? 1 : 0;
    c->visible = visible;
    if (fmuType != fmi2CoSimulation) {
        log_msg(c, fmi2Error, "logStatusError", "this FMU supports co-simulation only");
        free(c->name); free(c);
        return NULL;
    }
    if (fmuResourceLocation == NULL) {
        log_msg(c, fmi2Error, "logStatusError", "no resource location given");
        free(c->name); free(c);
        return NULL;
    }
    const char *why = NULL;
    c->resources = uri_to_path(fmuResourceLocation, &why);
    if (c->resources == NULL) {
        char msg[1024];
        snprintf(msg, sizeof msg, "fmi2Instantiate: the resource location \"%.700s\" is not a valid file URI: %s",
                 fmuResourceLocation, why ? why : "?");
        log_msg(c, fmi2Error, "logStatusError", msg);
        free(c->name); free(c);
        return NULL;
    }
    if (!ensure_python(c)) {
        free(c->resources); free(c->name); free(c);
        return NULL;
    }
    PyGILState_STATE gil = PyGILState_Ensure();
    int ok = 0;
    char modname[256] = {0};
    char path[4096];
    snprintf(path, sizeof path, "%s/slavemodule.txt", c->resources);
    FILE *f = fopen(path, "r");
    if (f != NULL) {
        if (fgets(modname, sizeof modname, f) != NULL) {
            modname[strcspn(modname, "\r\n ")] = 0;
        }
        fclose(f);
    }
    if (modname[0] == 0) {
        log_msg(c, fmi2Error, "logStatusError", "resources/slavemodule.txt is missing or empty");
    } else if (guid_matches(c, modname, fmuGUID)) {
        c->cls = load_class(c->resources, modname); /* class named as its module */
        if (c->cls != NULL) c->slave = new_slave(c);
        if (c->slave == NULL) py_error(c, "fmi2Instantiate");
        else {
            bind_slave(c);
            flush_log(c);
            ok = 1;
        }
    }
    if (!ok) {
        Py_CLEAR(c->cls);
        PyGILState_Release(gil);
        free(c->resources); free(c->name); free(c);
        return NULL;
    }
    PyGILState_Release(gil);
    return (fmi2Component)c;
}

void fmi2FreeInstance(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (!LIVE(c)) return; /* freed twice, or not an instance: nothing to touch */
    *(volatile unsigned *)&c->live = 0; /* volatile: a store before free() is otherwise dropped as dead */
    PyGILState_STATE gil = PyGILState_Ensure();
    Py_CLEAR(c->queue); Py_CLEAR(c->m_get_real); Py_CLEAR(c->m_set_real); Py_CLEAR(c->m_get_integer);
    Py_CLEAR(c->m_do_step); Py_CLEAR(c->m_fill);
    unbind_shared(c);
    Py_CLEAR(c->slave);
    Py_CLEAR(c->cls);
    PyGILState_Release(gil);
    free(c->resources);
    free(c->name);
    free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t n, const fmi2String cats[])
{
    (void)n; (void)cats;
    Component *c = (Component *)comp;
    if (!LIVE(c)) return fmi2Error;
    c->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

static fmi2Status call0(fmi2Component comp, const char *method, const char *where)
{
    ENTER(c)
    PyObject *r = PyObject_CallMethod(c->slave, method, NULL);
    if (r == NULL) FAIL(where)
    Py_DECREF(r);
    LEAVE()
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    ENTER(c)
    PyObject *tol = toleranceDefined ? PyFloat_FromDouble(tolerance) : (Py_INCREF(Py_None), Py_None);
    PyObject *stop = stopTimeDefined ? PyFloat_FromDouble(stopTime) : (Py_INCREF(Py_None), Py_None);
    PyObject *r = PyObject_CallMethod(c->slave, "setup_experiment", "dOO", startTime, stop, tol);
    Py_DECREF(tol);
    Py_DECREF(stop);
    if (r == NULL) FAIL("fmi2SetupExperiment")
    Py_DECREF(r);
    LEAVE()
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return call0(c, "enter_initialization_mode", "fmi2EnterInitializationMode"); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return call0(c, "exit_initialization_mode", "fmi2ExitInitializationMode"); }
fmi2Status fmi2Terminate(fmi2Component c) { return call0(c, "terminate", "fmi2Terminate"); }

fmi2Status fmi2Reset(fmi2Component comp)
{
    ENTER(c)
    PyObject *fresh = new_slave(c);
    if (fresh == NULL) FAIL("fmi2Reset")
    SETREF(c->slave, fresh);
    bind_slave(c); /* the cached methods and queue belonged to the old slave */
    LEAVE()
}

static PyObject *vr_list(const fmi2ValueReference vr[], size_t nvr)
{
    PyObject *l = PyList_New((Py_ssize_t)nvr);
    if (l == NULL) return NULL;
    for (size_t i = 0; i < nvr; i++) {
        PyObject *v = PyLong_FromUnsignedLong(vr[i]);
        if (v == NULL || PyList_SetItem(l, (Py_ssize_t)i, v) != 0) { Py_DECREF(l); return NULL; } /* steals v */
    }
    return l;
}

/* slave.method(*args), through the bound method cached at instantiation when there is one */
static PyObject *call_slave(Component *c, PyObject *cached, const char *method, PyObject *a, PyObject *b)
{
    if (cached != NULL) return PyObject_CallFunctionObjArgs(cached, a, b, NULL);
    PyObject *m = PyObject_GetAttrString(c->slave, method);
    if (m == NULL) return NULL;
    PyObject *r = PyObject_CallFunctionObjArgs(m, a, b, NULL);
    Py_DECREF(m);
    return r;
}

/* get_<kind>(vrs) -> list (any sequence is copied into one); convert each item with conv. */
#define GETTER(FN, METHOD, CACHED, CTYPE, CONV) GETTER_NAMED(FN, #FN, METHOD, CACHED, CTYPE, CONV)
#define GETTER_NAMED(FN, WHERE, METHOD, CACHED, CTYPE, CONV)                                 \
    fmi2Status FN(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, CTYPE value[]) \
    {                                                                                        \
        ENTER(c)                                                                             \
        PyObject *vrs = vr_list(vr, nvr);                                                   \
        PyObject *r = vrs ? call_slave(c, CACHED, METHOD, vrs, NULL) : NULL;                 \
        Py_XDECREF(vrs);                                                                     \
        if (r == NULL) FAIL(WHERE)                                                             \
        PyObject *seq = PyList_Check(r) ? (Py_INCREF(r), r) : PySequence_List(r);            \
        Py_DECREF(r);                                                                        \
        if (seq == NULL) FAIL(WHERE)                                                           \
        if ((size_t)PyList_Size(seq) != nvr) {                                               \
            Py_DECREF(seq);                                                                  \
            PyErr_SetString(PyExc_ValueError, "getter returned the wrong number of values"); \
            FAIL(WHERE)                                                                        \
        }                                                                                    \
        for (size_t i = 0; i < nvr; i++) {                                                   \
            PyObject *item = PyList_GetItem(seq, (Py_ssize_t)i); /* borrowed */              \
            CONV;                                                                            \
        }                                                                                    \
        Py_DECREF(seq);                                                                      \
        if (PyErr_Occurred()) FAIL(WHERE)                                                      \
        LEAVE()                                                                              \
    }

static GETTER_NAMED(slave_get_real, "fmi2GetReal", "get_real", c->m_get_real, fmi2Real, value[i] = PyFloat_AsDouble(item))
GETTER(fmi2GetInteger, "get_integer", c->m_get_integer, fmi2Integer, value[i] = (fmi2Integer)PyLong_AsLong(item))
GETTER(fmi2GetBoolean, "get_boolean", NULL, fmi2Boolean, value[i] = PyObject_IsTrue(item) ? fmi2True : fmi2False)

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    ENTER(c)
    PyObject *vrs = vr_list(vr, nvr);
    PyObject *r = vrs ? PyObject_CallMethod(c->slave, "get_string", "O", vrs) : NULL;
    Py_XDECREF(vrs);
    if (r == NULL) FAIL("fmi2GetString")
    SETREF(kept_strings, PyList_New(0));
    for (size_t i = 0; i < nvr; i++) {
        PyObject *item = PySequence_GetItem(r, (Py_ssize_t)i);
        PyObject *b = item ? PyUnicode_AsUTF8String(item) : NULL;
        Py_XDECREF(item);
        if (b == NULL) { Py_DECREF(r); FAIL("fmi2GetString") }
        PyList_Append(kept_strings, b);
        value[i] = PyBytes_AsString(b);
        Py_DECREF(b);
    }
    Py_DECREF(r);
    LEAVE()
}

#define SETTER(FN, METHOD, CACHED, CTYPE, MAKE) SETTER_NAMED(FN, #FN, METHOD, CACHED, CTYPE, MAKE)
#define SETTER_NAMED(FN, WHERE, METHOD, CACHED, CTYPE, MAKE)                                       \
    fmi2Status FN(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const CTYPE value[]) \
    {                                                                                              \
        ENTER(c)                                                                                   \
        PyObject *vrs = vr_list(vr, nvr);                                                         \
        PyObject *vals = PyList_New((Py_ssize_t)nvr);                                              \
        if (vrs == NULL || vals == NULL) { Py_XDECREF(vrs); Py_XDECREF(vals); FAIL(WHERE) }          \
        for (size_t i = 0; i < nvr; i++) {                                                         \
            PyObject *v__ = MAKE;                                                                  \
            if (v__ == NULL || PyList_SetItem(vals, (Py_ssize_t)i, v__) != 0) {                     \
                Py_DECREF(vrs); Py_DECREF(vals); FAIL(WHERE)                                         \
            }                                                                                      \
        }                                                                                          \
        PyObject *r = call_slave(c, CACHED, METHOD, vrs, vals);                                   \
        Py_DECREF(vrs);                                                                            \
        Py_DECREF(vals);                                                                           \
        if (r == NULL) FAIL(WHERE)                                                                   \
        Py_DECREF(r);                                                                              \
        LEAVE()                                                                                    \
    }

static SETTER_NAMED(slave_set_real, "fmi2SetReal", "set_real", c->m_set_real, fmi2Real, PyFloat_FromDouble(value[i]))

/* fmi2GetReal and fmi2SetReal in the stepping state, answered from the shared memory when every
   value reference is an input or an output: no GIL, no Python call, except one to evaluate the
   outputs (slave._pyfmu_fill) when those asked for are not known at the current inputs.  Anything
   else (a parameter, an unknown reference, a value that is not finite, another state) goes to
   the slave, whose checks and messages are the FMI's. */
fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Component *c = (Component *)comp;
    if (!LIVE(c)) return fmi2Error;
    if (c->flags == NULL || !c->flags[F_STEPPING] || (nvr > 0 && vr == NULL) || value == NULL)
        return slave_get_real(comp, vr, nvr, value);
    int fill = 0;
    for (size_t i = 0; i < nvr; i++) {
        unsigned kind = vr[i] < c->n_vr ? c->vr_kind[vr[i]] : VR_OTHER;
        if (kind == VR_OTHER) return slave_get_real(comp, vr, nvr, value);
        if ((kind == VR_OUTPUT && !c->flags[F_Y_ALL]) || (kind == VR_STATE_OUTPUT && !c->flags[F_Y_STATE])) fill = 1;
    }
    if (fill) {
        PyGILState_STATE gil = PyGILState_Ensure();
        PyObject *r = catch_up(c) == 0 ? PyObject_CallObject(c->m_fill, NULL) : NULL;
        fmi2Status st = fmi2OK;
        if (r == NULL) st = py_error(c, "fmi2GetReal");
        else { Py_DECREF(r); flush_log(c); }
        PyGILState_Release(gil);
        if (st != fmi2OK) return st;
        if (!c->flags[F_Y_ALL]) return slave_get_real(comp, vr, nvr, value); /* not kept: ask the slave */
    }
    for (size_t i = 0; i < nvr; i++) {
        unsigned kind = c->vr_kind[vr[i]];
        memcpy(&value[i], (kind == VR_INPUT ? c->u : c->y) + 8 * (size_t)c->vr_index[vr[i]], sizeof(double));
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Component *c = (Component *)comp;
    if (!LIVE(c)) return fmi2Error;
    if (c->flags == NULL || !c->flags[F_STEPPING] || (nvr > 0 && (vr == NULL || value == NULL)))
        return slave_set_real(comp, vr, nvr, value);
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] >= c->n_vr || c->vr_kind[vr[i]] != VR_INPUT || !isfinite(value[i]))
            return slave_set_real(comp, vr, nvr, value);
    for (size_t i = 0; i < nvr; i++)
        memcpy(c->u + 8 * (size_t)c->vr_index[vr[i]], &value[i], sizeof(double));
    c->flags[F_Y_ALL] = 0; /* the outputs that depend on no input stay known */
    return fmi2OK;
}
SETTER(fmi2SetInteger, "set_integer", NULL, fmi2Integer, PyLong_FromLong(value[i]))
SETTER(fmi2SetBoolean, "set_boolean", NULL, fmi2Boolean, PyBool_FromLong(value[i]))
SETTER(fmi2SetString, "set_string", NULL, fmi2String, PyUnicode_FromString(value[i] ? value[i] : ""))

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    Component *c0 = (Component *)comp;
    /* a block without memory whose outputs are evaluated at these inputs: what do_step would do
       (its checks passed: a finite time, a finite step > 0) is the clock and phi += w h */
    if (LIVE(c0) && c0->flags != NULL && c0->defer_step && c0->flags[F_STEPPING] && c0->flags[F_Y_ALL]
        && h > 0.0 && isfinite(h) && isfinite(t)) {
        for (int k = 0; k < c0->n_flanges; k++) {
            double phi, w;
            char *at_phi = c0->u + 8 * (size_t)c0->flanges[2 * k], *at_w = c0->u + 8 * (size_t)c0->flanges[2 * k + 1];
            memcpy(&phi, at_phi, sizeof phi);
            memcpy(&w, at_w, sizeof w);
            phi += w * h; /* built with -ffp-contract=off: rounded as Python rounds it, no fused multiply-add */
            memcpy(at_phi, &phi, sizeof phi);
        }
        c0->flags[F_Y_ALL] = c0->flags[F_Y_STATE] = 0;
        c0->pending_t = t + h;
        c0->pending = 1;
        return fmi2OK;
    }
    ENTER(c)
    PyObject *pt = PyFloat_FromDouble(t), *ph = PyFloat_FromDouble(h);
    PyObject *r = (pt && ph) ? call_slave(c, c->m_do_step, "do_step", pt, ph) : NULL;
    Py_XDECREF(pt);
    Py_XDECREF(ph);
    if (r == NULL) FAIL("fmi2DoStep")
    int ok = PyObject_IsTrue(r);
    Py_DECREF(r);
    if (ok != 1) st__ = fmi2Error;
    LEAVE()
}

/* What this FMU does not support (canGetAndSetFMUstate="false", no derivatives). */
static fmi2Status unsupported(fmi2Component comp, const char *what)
{
    Component *c = (Component *)comp;
    if (LIVE(c)) {
        char msg[256];
        snprintf(msg, sizeof msg, "%s is not supported by this FMU", what);
        log_msg(c, fmi2Error, "logStatusError", msg);
    }
    return fmi2Error;
}

/* FMU state: the slave's own bytes (slave._pyfmu_get_state: a SHA-256, then its memory and clock in
   marshal's format) behind a header of ours, the same buffer in memory and serialized. */
#define PYFMU_STATE_MAGIC "pyfmust1"
typedef struct { char magic[8]; uint64_t size; } StateHeader; /* size: of the whole buffer */

static const char *state_problem(const void *buf, size_t n)
{
    const StateHeader *h = (const StateHeader *)buf;
    if (buf == NULL || n < sizeof(StateHeader) || memcmp(h->magic, PYFMU_STATE_MAGIC, 8) != 0)
        return "not an FMU state of this FMU (a corrupt buffer, or another tool's)";
    if (h->size != n) return "an FMU state whose size does not add up (a corrupt or truncated buffer)";
    return NULL;
}

static fmi2Status state_fail(fmi2Component comp, const char *where, const char *why)
{
    Component *c = (Component *)comp;
    char msg[512];
    snprintf(msg, sizeof msg, "%s: %s", where, why);
    log_msg(c, fmi2Error, "logStatusError", msg);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *s)
{
    ENTER(c)
    if (s == NULL) { PyGILState_Release(gil__); return state_fail(comp, "fmi2GetFMUstate", "no place for the state"); }
    PyObject *r = PyObject_CallMethod(c->slave, "_pyfmu_get_state", NULL);
    if (r == NULL) FAIL("fmi2GetFMUstate")
    char *data = NULL;
    Py_ssize_t n = 0;
    if (PyBytes_AsStringAndSize(r, &data, &n) != 0) { Py_DECREF(r); FAIL("fmi2GetFMUstate") }
    StateHeader *h = (StateHeader *)malloc(sizeof(StateHeader) + (size_t)n);
    if (h == NULL) { Py_DECREF(r); PyGILState_Release(gil__); return state_fail(comp, "fmi2GetFMUstate", "out of memory"); }
    memcpy(h->magic, PYFMU_STATE_MAGIC, 8);
    h->size = sizeof(StateHeader) + (uint64_t)n;
    memcpy(h + 1, data, (size_t)n);
    Py_DECREF(r);
    free(*s);
    *s = (fmi2FMUstate)h;
    LEAVE()
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate s)
{
    const char *why = state_problem(s, s != NULL ? (size_t)((const StateHeader *)s)->size : 0);
    if (!LIVE((Component *)comp)) return fmi2Error;
    if (why != NULL) return state_fail(comp, "fmi2SetFMUstate", why);
    ENTER(c)
    const StateHeader *h = (const StateHeader *)s;
    PyObject *b = PyBytes_FromStringAndSize((const char *)(h + 1), (Py_ssize_t)(h->size - sizeof(StateHeader)));
    PyObject *r = b ? PyObject_CallMethod(c->slave, "_pyfmu_set_state", "O", b) : NULL;
    Py_XDECREF(b);
    if (r == NULL) FAIL("fmi2SetFMUstate")
    Py_DECREF(r);
    LEAVE()
}

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *s)
{
    if (!LIVE((Component *)comp)) return fmi2Error;
    if (s == NULL) return fmi2OK;
    /* the state itself handed over instead of a pointer to it (fmusim 0.0.39): its first bytes are
       the magic, never a pointer (not a canonical address), so it is freed and the host warned through
       its logger (components/fmi/c/runtime/bk_fmi2.c does the same) */
    if (memcmp((const void *)s, PYFMU_STATE_MAGIC, 8) == 0) {
        free((void *)s);
        log_msg((Component *)comp, fmi2Warning, "logStatusWarning",
                "fmi2FreeFMUstate: given the FMU state itself, not a pointer to it (the standard's call takes a "
                "pointer to the state); the state is freed");
        return fmi2OK; /* the call did what it is for; fmusim ends a restored run on anything else */
    }
    free(*s);
    *s = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate s, size_t *n)
{
    const char *why = state_problem(s, s != NULL ? (size_t)((const StateHeader *)s)->size : 0);
    if (!LIVE((Component *)comp)) return fmi2Error;
    if (why != NULL) return state_fail(comp, "fmi2SerializedFMUstateSize", why);
    *n = (size_t)((const StateHeader *)s)->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate s, fmi2Byte b[], size_t n)
{
    const char *why = state_problem(s, s != NULL ? (size_t)((const StateHeader *)s)->size : 0);
    if (!LIVE((Component *)comp)) return fmi2Error;
    if (why != NULL) return state_fail(comp, "fmi2SerializeFMUstate", why);
    if (n < (size_t)((const StateHeader *)s)->size)
        return state_fail(comp, "fmi2SerializeFMUstate", "the buffer is smaller than fmi2SerializedFMUstateSize said");
    memcpy(b, s, (size_t)((const StateHeader *)s)->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
{
    const char *why = state_problem(b, n);
    if (!LIVE((Component *)comp)) return fmi2Error;
    if (why != NULL) return state_fail(comp, "fmi2DeSerializeFMUstate", why);
    void *copy = malloc(n);
    if (copy == NULL) return state_fail(comp, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(copy, b, n);
    free(*s);
    *s = (fmi2FMUstate)copy;
    return fmi2OK;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[])
{ (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return unsupported(c, "fmi2GetDirectionalDerivative"); }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[])
{ (void)vr; (void)n; (void)o; (void)v; return unsupported(c, "fmi2SetRealInputDerivatives"); }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[])
{ (void)vr; (void)n; (void)o; (void)v; return unsupported(c, "fmi2GetRealOutputDerivatives"); }
fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)s; (void)v; return unsupported(c, "fmi2GetStatus"); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { (void)s; (void)v; return unsupported(c, "fmi2GetRealStatus"); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)s; (void)v; return unsupported(c, "fmi2GetIntegerStatus"); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)s; (void)v; return unsupported(c, "fmi2GetBooleanStatus"); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)s; (void)v; return unsupported(c, "fmi2GetStringStatus"); }
