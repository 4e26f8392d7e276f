/*
 * pyfmu_impl.so, the interpreter's side: starting CPython in a host that had none, the log, a
 * Python error as fmi2Error with its traceback, and the slave's class from the FMU's resources.
 */
#include "pyfmu.h"

/* A str as a malloc'd UTF-8 C string (PyUnicode_AsUTF8 is limited API only from 3.10); NULL with
   the error cleared if it is not a str. GIL held. */
HIDDEN char *utf8_dup(PyObject *s)
{
    if (s == NULL || !PyUnicode_Check(s)) return NULL;
    PyObject *b = PyUnicode_AsUTF8String(s);
    char *out = b ? strdup(PyBytes_AsString(b)) : NULL;
    Py_XDECREF(b);
    if (out == NULL) PyErr_Clear();
    return out;
}

HIDDEN void log_msg(Component *c, fmi2Status status, const char *category, const char *msg)
{
    if (c == NULL || c->cb.logger == NULL) return;
    if (status == fmi2OK && !c->logging) return;
    c->cb.logger(c->cb.componentEnvironment, c->name, status, category, "%s", msg);
}

/* Deliver the messages the slave queued with self.log(...). GIL held. */
HIDDEN void flush_log(Component *c)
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
HIDDEN fmi2Status py_error(Component *c, const char *where)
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

HIDDEN int ensure_python(Component *c)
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
HIDDEN PyObject *kept_strings = NULL; /* keeps the bytes behind returned fmi2String alive */
HIDDEN PyObject *t_name = NULL;       /* "_t", the slave's clock (catch_up) */

HIDDEN PyObject *load_class(const char *resources, const char *modname)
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
    /* the path as the file system's bytes (surrogateescape): a folder whose name is not UTF-8 */
    PyObject *where = PyUnicode_DecodeFSDefault(resources);
    if (where == NULL) return NULL;
    PyObject *cls = PyObject_CallFunction(loader_fn, "Os", where, modname);
    Py_DECREF(where);
    return cls;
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
HIDDEN int guid_matches(Component *c, const char *modname, const char *given)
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

HIDDEN PyObject *new_slave(Component *c)
{
    PyObject *kwargs = Py_BuildValue("{s:s,s:N,s:O}", "instance_name", c->name, "resources",
                                     PyUnicode_DecodeFSDefault(c->resources),
                                     "visible", c->visible ? Py_True : Py_False);
    if (kwargs == NULL) return NULL;
    PyObject *args = PyTuple_New(0);
    PyObject *slave = PyObject_Call(c->cls, args, kwargs);
    Py_DECREF(args);
    Py_DECREF(kwargs);
    return slave;
}

