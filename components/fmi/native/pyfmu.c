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
#define Py_LIMITED_API 0x03080000
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <dlfcn.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "uri.h"

/* Py_XSETREF is not in the limited API */
#define SETREF(op, value) do { PyObject *old__ = (PyObject *)(op); (op) = (value); Py_XDECREF(old__); } while (0)

/* A str as a malloc'd UTF-8 C string (PyUnicode_AsUTF8 is limited API only from 3.10); NULL with
   the error cleared if it is not a str. GIL held. */
static char *utf8_dup(PyObject *s)
{
    if (s == NULL || !PyUnicode_Check(s)) return NULL;
    PyObject *b = PyUnicode_AsUTF8String(s);
    char *out = b ? strdup(PyBytes_AsString(b)) : NULL;
    Py_XDECREF(b);
    if (out == NULL) PyErr_Clear();
    return out;
}

/* The memory the slave shares with this binary (components/fmi/slave.py, SHARED_HEAD): flag bytes,
   then the Real inputs and the outputs as doubles.  The slave keeps them up to date; in the
   stepping state fmi2SetReal of inputs and fmi2GetReal of outputs already evaluated are answered
   here from that memory, without the GIL or a Python call.  Everything else goes to the slave. */
enum { F_STEPPING = 0, F_Y_ALL = 1, F_Y_STATE = 2 };          /* flag bytes */
enum { VR_OTHER = 0, VR_INPUT = 1, VR_STATE_OUTPUT = 2, VR_OUTPUT = 3 }; /* kinds of value reference */
#define MAX_SHARED_VR 65536 /* our FMUs number their variables from 0; a larger one disables this */

typedef struct {
    PyObject *cls;      /* the slave class */
    PyObject *slave;    /* the slave instance */
    /* looked up once at instantiation: the per-step calls then make no attribute look-ups */
    PyObject *queue, *m_get_real, *m_set_real, *m_get_integer, *m_do_step, *m_fill;
    PyObject *shared;        /* the slave's bytearray (a reference held, so the pointers stay valid) */
    unsigned char *flags;    /* into shared; NULL: no shared memory, every call goes to the slave */
    char *u, *y;             /* the inputs and outputs in shared */
    size_t n_vr;             /* vr_kind and vr_index cover value references 0..n_vr-1 */
    unsigned char *vr_kind;
    int *vr_index;
    /* a doStep the binary may do itself (slave._pyfmu_shared): the flanges' (phi, w) input
       indices to carry, and the slave's clock not yet told (pending: set slave._t first) */
    int defer_step, n_flanges;
    int *flanges;
    int pending;
    double pending_t;
    fmi2CallbackFunctions cb;
    char *name;
    char *resources;
    int logging;
    fmi2Boolean visible;
} Component;

static void log_msg(Component *c, fmi2Status status, const char *category, const char *msg)
{
    if (c == NULL || c->cb.logger == NULL) return;
    if (status == fmi2OK && !c->logging) return;
    c->cb.logger(c->cb.componentEnvironment, c->name, status, category, "%s", msg);
}

/* Deliver the messages the slave queued with self.log(...). GIL held. */
static void flush_log(Component *c)
{
    if (c->slave == NULL) return;
    if (c->queue != NULL && PyList_Check(c->queue) && PyList_Size(c->queue) == 0) return; /* nothing pending */
    PyObject *queue = PyObject_GetAttrString(c->slave, "log_queue");
    if (queue == NULL || !PyList_Check(queue)) { PyErr_Clear(); Py_XDECREF(queue); return; }
    Py_ssize_t n = PyList_Size(queue);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *m = PyList_GetItem(queue, i); /* borrowed */
        PyObject *st = PyObject_GetAttrString(m, "status");
        PyObject *cat = PyObject_GetAttrString(m, "category");
        PyObject *txt = PyObject_GetAttrString(m, "msg");
        long status = st ? PyLong_AsLong(st) : (long)fmi2Error;
        char *cats = utf8_dup(cat), *msgs = utf8_dup(txt);
        PyErr_Clear();
        log_msg(c, (fmi2Status)status, cats ? cats : "logAll", msgs ? msgs : "(unreadable log message)");
        free(cats); free(msgs);
        Py_XDECREF(st); Py_XDECREF(cat); Py_XDECREF(txt);
    }
    PyList_SetSlice(queue, 0, n, NULL);
    Py_DECREF(queue);
    PyErr_Clear();
}

/* Log the pending Python exception with its traceback and clear it. GIL held. */
static fmi2Status py_error(Component *c, const char *where)
{
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyErr_NormalizeException(&type, &value, &tb);
    if (value != NULL && PyObject_HasAttrString(value, "_pyfmu_logged")) {
        /* the slave refused the call with a message that names block, variable and value, already
           queued: a traceback would only bury it */
        flush_log(c);
        Py_XDECREF(type); Py_XDECREF(value); Py_XDECREF(tb);
        return fmi2Error;
    }
    char *text = NULL;
    PyObject *tbmod = PyImport_ImportModule("traceback");
    if (tbmod != NULL && type != NULL) {
        PyObject *lines = PyObject_CallMethod(tbmod, "format_exception", "OOO", type,
                                              value ? value : Py_None, tb ? tb : Py_None);
        if (lines != NULL) {
            PyObject *sep = PyUnicode_FromString("");
            PyObject *joined = sep ? PyUnicode_Join(sep, lines) : NULL;
            text = utf8_dup(joined);
            Py_XDECREF(joined);
            Py_XDECREF(sep);
            Py_DECREF(lines);
        }
    }
    PyErr_Clear();
    Py_XDECREF(tbmod);
    flush_log(c);
    size_t len = strlen(where) + (text ? strlen(text) : 32) + 64;
    char *msg = (char *)malloc(len);
    if (msg != NULL) {
        snprintf(msg, len, "%s failed: %s", where, text ? text : "unknown Python error");
        log_msg(c, fmi2Error, "logStatusError", msg);
        free(msg);
    }
    free(text);
    Py_XDECREF(type); Py_XDECREF(value); Py_XDECREF(tb);
    return fmi2Error;
}

/* Called by the FMU's loader (loader.c) once it has put a libpython into a host that had none:
 * start one interpreter for the FMUs of this process, isolated from the host's environment
 * (PATH, PYTHONHOME, PYTHONPATH, the user's site-packages), whose home is the prefix the loader
 * found beside that library.  The loader has checked that this Python has the calls used here
 * and a standard library at home/lib/python3.X, because Py_InitializeEx aborts the process
 * when it fails (PyConfig, which returns an error instead, is not in the limited API).
 * 0 on success, else -1 with the reason in err. */
__attribute__((visibility("default"))) int pyfmu_start_python(const char *home, char *err, size_t errlen)
{
    if (Py_IsInitialized()) return 0;
    typedef void set_home_t(const wchar_t *);
    set_home_t *set_home = (set_home_t *)dlsym(RTLD_DEFAULT, "Py_SetPythonHome");
    static const char *const flags[] = {"Py_IsolatedFlag", "Py_IgnoreEnvironmentFlag", "Py_NoUserSiteDirectory"};
    int *flag[3];
    for (int i = 0; i < 3; i++) {
        flag[i] = (int *)dlsym(RTLD_DEFAULT, flags[i]);
        if (flag[i] == NULL) {
            snprintf(err, errlen, "this Python lacks %s", flags[i]);
            return -1;
        }
    }
    if (set_home == NULL) {
        snprintf(err, errlen, "this Python lacks Py_SetPythonHome");
        return -1;
    }
    static wchar_t *whome = NULL; /* Python keeps the pointer for the life of the interpreter */
    whome = Py_DecodeLocale(home, NULL);
    if (whome == NULL) {
        snprintf(err, errlen, "cannot decode the home %s", home);
        return -1;
    }
    set_home(whome);
    for (int i = 0; i < 3; i++) *flag[i] = 1;
    /* Py_InitializeEx sets LC_CTYPE from the environment; the locale is the host's to keep */
    const char *ctype = setlocale(LC_CTYPE, NULL);
    char *saved = ctype ? strdup(ctype) : NULL;
    Py_InitializeEx(0); /* 0: no signal handlers, the host owns the signals */
    if (saved != NULL) { setlocale(LC_CTYPE, saved); free(saved); }
    if (!Py_IsInitialized()) {
        snprintf(err, errlen, "Py_InitializeEx did not start the interpreter (home %s)", home);
        return -1;
    }
    PyEval_SaveThread(); /* release the GIL; every call takes it with PyGILState_Ensure */
    return 0;
}

static int ensure_python(Component *c)
{
    if (Py_IsInitialized()) return 1;
    log_msg(c, fmi2Error, "logStatusError", "no Python interpreter is running in this process (the FMU's loader "
            "starts one; was pyfmu_impl.so loaded by something else?)");
    return 0;
}

/* The loader is Python, in the FMU's resources/pyfmu_loader.py (components/fmi/native/pyfmu_loader.py):
 * load(resources, name) imports the entry module resources/<name>.py and returns the slave class.
 * Read and compiled once per process: every FMU of one build carries the same file. */
static PyObject *compile_loader(const char *resources)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/pyfmu_loader.py", resources);
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        PyErr_Format(PyExc_FileNotFoundError, "the FMU's loader %s is missing (a damaged FMU?)", path);
        return NULL;
    }
    char *text = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n + 4096 + 1 > cap) {
            cap = 2 * cap + 8192;
            char *more = realloc(text, cap);
            if (more == NULL) { free(text); fclose(f); return PyErr_NoMemory(); }
            text = more;
        }
        size_t got = fread(text + n, 1, 4096, f);
        n += got;
        if (got < 4096) break;
    }
    fclose(f);
    text[n] = 0;
    PyObject *code = Py_CompileString(text, path, Py_file_input);
    free(text);
    return code;
}

static PyObject *loader_fn = NULL;
static PyObject *kept_strings = NULL; /* keeps the bytes behind returned fmi2String alive */
static PyObject *t_name = NULL;       /* "_t", the slave's clock (catch_up) */

static PyObject *load_class(const char *resources, const char *modname)
{
    if (loader_fn == NULL) {
        PyObject *code = compile_loader(resources);
        PyObject *globals = code ? PyDict_New() : NULL;
        if (globals != NULL) {
            PyObject *builtins = PyImport_ImportModule("builtins");
            if (builtins) { PyDict_SetItemString(globals, "__builtins__", builtins); Py_DECREF(builtins); }
            PyObject *r = PyEval_EvalCode(code, globals, globals);
            Py_XDECREF(r);
            if (r != NULL) { loader_fn = PyDict_GetItemString(globals, "load"); Py_XINCREF(loader_fn); }
        }
        Py_XDECREF(globals);
        Py_XDECREF(code);
        if (loader_fn == NULL) return NULL;
    }
    return PyObject_CallFunction(loader_fn, "ss", resources, modname);
}

/* Called by the loader before it unloads this library (its last instance freed): drop the Python
 * objects held in this library's statics. */
__attribute__((visibility("default"))) void pyfmu_release(void)
{
    if (!Py_IsInitialized()) return;
    PyGILState_STATE gil = PyGILState_Ensure();
    Py_CLEAR(loader_fn);
    Py_CLEAR(kept_strings);
    Py_CLEAR(t_name);
    PyGILState_Release(gil);
}

/* The GUID the build wrote beside the resources (resources/pyfmu_guid.txt, the modelDescription's);
 * 1 if it matches the host's or the file is absent (FMUs built before it existed). */
static int guid_matches(Component *c, const char *modname, const char *given)
{
    char path[4096], guid[128] = {0};
    snprintf(path, sizeof path, "%s/pyfmu_guid.txt", c->resources);
    FILE *f = fopen(path, "r");
    if (f == NULL) return 1;
    if (fgets(guid, sizeof guid, f) != NULL) guid[strcspn(guid, "\r\n ")] = 0;
    fclose(f);
    if (guid[0] == 0 || (given != NULL && strcmp(given, guid) == 0)) return 1;
    char msg[512];
    snprintf(msg, sizeof msg, "%s: fmi2Instantiate: fmuGUID = \"%.100s\" is not this FMU's GUID \"%s\" "
             "(the modelDescription.xml the host read belongs to another FMU or build)", modname,
             given ? given : "(null)", guid);
    log_msg(c, fmi2Error, "logStatusError", msg);
    return 0;
}

static PyObject *new_slave(Component *c)
{
    PyObject *kwargs = Py_BuildValue("{s:s,s:s,s:O}", "instance_name", c->name, "resources", c->resources,
                                     "visible", c->visible ? Py_True : Py_False);
    if (kwargs == NULL) return NULL;
    PyObject *args = PyTuple_New(0);
    PyObject *slave = PyObject_Call(c->cls, args, kwargs);
    Py_DECREF(args);
    Py_DECREF(kwargs);
    return slave;
}

static void unbind_shared(Component *c)
{
    c->flags = NULL;
    c->u = c->y = NULL;
    Py_CLEAR(c->shared);
    free(c->vr_kind); c->vr_kind = NULL;
    free(c->vr_index); c->vr_index = NULL;
    free(c->flanges); c->flanges = NULL;
    c->n_vr = 0;
    c->defer_step = c->n_flanges = c->pending = 0;
}

/* Tell the slave the clock of the doSteps the binary did itself, before any call into it: 0, or
   -1 with the Python exception set (no memory for a float), the clock still pending.  GIL held. */
static int catch_up(Component *c)
{
    if (!c->pending) return 0;
    if (t_name == NULL) t_name = PyUnicode_InternFromString("_t");
    PyObject *t = t_name ? PyFloat_FromDouble(c->pending_t) : NULL;
    int ok = t != NULL && PyObject_SetAttr(c->slave, t_name, t) == 0;
    Py_XDECREF(t);
    if (ok) c->pending = 0;
    return ok ? 0 : -1;
}

/* The slave's shared memory and its table of Real value references, from slave._pyfmu_shared():
   (bytearray, offset of the inputs, offset of the outputs, {vr: (kind, index)}).  Anything
   unexpected leaves the instance without it (every call then goes to the slave).  GIL held. */
static void bind_shared(Component *c)
{
    unbind_shared(c);
    PyObject *r = PyObject_CallMethod(c->slave, "_pyfmu_shared", NULL);
    PyObject *mem = NULL, *table = NULL;
    Py_ssize_t size = 0, pos = 0;
    long off_u = -1, off_y = -1;
    if (r == NULL || !PyTuple_Check(r) || PyTuple_Size(r) != 6) goto done;
    mem = PyTuple_GetItem(r, 0);
    off_u = PyLong_AsLong(PyTuple_GetItem(r, 1));
    off_y = PyLong_AsLong(PyTuple_GetItem(r, 2));
    table = PyTuple_GetItem(r, 3);
    if (PyErr_Occurred() || !PyByteArray_Check(mem) || !PyDict_Check(table)) goto done;
    size = PyByteArray_Size(mem);
    if (off_u < 3 || off_y < off_u || off_y > size) goto done;
    PyObject *key, *value;
    size_t n_vr = 0;
    while (PyDict_Next(table, &pos, &key, &value)) {
        unsigned long vr = PyLong_AsUnsignedLong(key);
        if (PyErr_Occurred() || vr >= MAX_SHARED_VR) goto done;
        if (vr + 1 > n_vr) n_vr = vr + 1;
    }
    c->vr_kind = (unsigned char *)calloc(n_vr ? n_vr : 1, 1);
    c->vr_index = (int *)calloc(n_vr ? n_vr : 1, sizeof(int));
    if (c->vr_kind == NULL || c->vr_index == NULL) goto done;
    pos = 0;
    while (PyDict_Next(table, &pos, &key, &value)) {
        unsigned long vr = PyLong_AsUnsignedLong(key);
        long kind = -1, index = -1;
        if (PyTuple_Check(value) && PyTuple_Size(value) == 2) {
            kind = PyLong_AsLong(PyTuple_GetItem(value, 0));
            index = PyLong_AsLong(PyTuple_GetItem(value, 1));
        }
        if (PyErr_Occurred() || kind < VR_INPUT || kind > VR_OUTPUT || index < 0) goto done;
        long end = (kind == VR_INPUT ? off_u : off_y) + 8 * (index + 1);
        if ((kind == VR_INPUT && end > off_y) || end > size) goto done; /* outside its part of the memory */
        c->vr_kind[vr] = (unsigned char)kind;
        c->vr_index[vr] = (int)index;
    }
    PyObject *fl = PyTuple_GetItem(r, 5);
    if (!PyTuple_Check(fl)) goto done;
    c->n_flanges = (int)PyTuple_Size(fl);
    c->flanges = (int *)calloc(2 * (size_t)c->n_flanges + 1, sizeof(int));
    if (c->flanges == NULL) goto done;
    for (int k = 0; k < c->n_flanges; k++) {
        PyObject *pair = PyTuple_GetItem(fl, k);
        for (int m = 0; m < 2; m++) {
            long i = (PyTuple_Check(pair) && PyTuple_Size(pair) == 2) ? PyLong_AsLong(PyTuple_GetItem(pair, m)) : -1;
            if (PyErr_Occurred() || i < 0 || off_u + 8 * (i + 1) > off_y) goto done;
            c->flanges[2 * k + m] = (int)i;
        }
    }
    c->defer_step = PyObject_IsTrue(PyTuple_GetItem(r, 4)) == 1;
    c->n_vr = n_vr;
    c->shared = mem;
    Py_INCREF(mem);
    char *base = PyByteArray_AsString(mem);
    c->u = base + off_u;
    c->y = base + off_y;
    c->flags = (unsigned char *)base;
done:
    if (c->flags == NULL) {
        free(c->vr_kind); c->vr_kind = NULL;
        free(c->vr_index); c->vr_index = NULL;
        free(c->flanges); c->flanges = NULL;
        c->n_vr = 0;
        c->defer_step = c->n_flanges = 0;
    }
    Py_XDECREF(r);
    PyErr_Clear();
}

/* Look up, once per slave, what every step calls: the bound methods and the log queue (the
   slave keeps that list and empties it in place; it never replaces it).  GIL held. */
static void bind_slave(Component *c)
{
    Py_CLEAR(c->queue); Py_CLEAR(c->m_get_real); Py_CLEAR(c->m_set_real); Py_CLEAR(c->m_get_integer);
    Py_CLEAR(c->m_do_step); Py_CLEAR(c->m_fill);
    c->queue = PyObject_GetAttrString(c->slave, "log_queue");
    c->m_get_real = PyObject_GetAttrString(c->slave, "get_real");
    c->m_set_real = PyObject_GetAttrString(c->slave, "set_real");
    c->m_get_integer = PyObject_GetAttrString(c->slave, "get_integer");
    c->m_do_step = PyObject_GetAttrString(c->slave, "do_step");
    c->m_fill = PyObject_GetAttrString(c->slave, "_pyfmu_fill");
    PyErr_Clear(); /* a missing one falls back to a look-up per call */
    if (c->m_fill != NULL) bind_shared(c);
    else unbind_shared(c);
}

#define ENTER(c) Component *c = (Component *)(comp); if (c == NULL) return fmi2Error; \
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
    if (c == NULL) return;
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
    if (c == NULL) return fmi2Error;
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
    if (c == NULL) return fmi2Error;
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
    if (c == NULL) return fmi2Error;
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
    if (c0 != NULL && c0->flags != NULL && c0->defer_step && c0->flags[F_STEPPING] && c0->flags[F_Y_ALL]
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
    if (c != NULL) {
        char msg[256];
        snprintf(msg, sizeof msg, "%s is not supported by this FMU", what);
        log_msg(c, fmi2Error, "logStatusError", msg);
    }
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return unsupported(c, "fmi2SerializedFMUstateSize"); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return unsupported(c, "fmi2SerializeFMUstate"); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; return unsupported(c, "fmi2DeSerializeFMUstate"); }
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
