/*
 * What the parts of pyfmu_impl.so share (pyfmu.c: the FMI functions; pyfmu_python.c: the
 * interpreter, the log and the slave's class; pyfmu_shared.c: the memory the slave shares with
 * the binary).  Nothing declared here is exported from the library.
 */
#ifndef PYFMU_H
#define PYFMU_H

#define Py_LIMITED_API 0x03080000
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <dlfcn.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HIDDEN __attribute__((visibility("hidden")))

#ifdef PYFMU_FMI3
/* pyfmu3_impl.so (pyfmu3.c): the fmi2 functions are the FMI 3.0 layer's inside, declared hidden
   here (no fmi2Functions.h, whose declarations export them), so the library exports fmi3 alone */
#include "fmi2FunctionTypes.h"
#define fmi2Version "2.0"
#define PYFMU_FMI2_CALLS(X)                                                                                  \
    X(fmi2GetTypesPlatform) X(fmi2GetVersion) X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetDebugLogging)  \
    X(fmi2SetupExperiment) X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate)    \
    X(fmi2Reset) X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal)          \
    X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate)               \
    X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate)    \
    X(fmi2GetDirectionalDerivative) X(fmi2SetRealInputDerivatives) X(fmi2GetRealOutputDerivatives)           \
    X(fmi2DoStep) X(fmi2CancelStep) X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus)            \
    X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)
#define PYFMU_HIDE(name) extern HIDDEN name##TYPE name;
PYFMU_FMI2_CALLS(PYFMU_HIDE)
#else
#include "fmi2Functions.h"
#endif

/* Py_XSETREF is not in the limited API */
#define SETREF(op, value) do { PyObject *old__ = (PyObject *)(op); (op) = (value); Py_XDECREF(old__); } while (0)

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
    unsigned live;           /* PYFMU_LIVE while the instance exists: a host's second free or call after
                                free is refused (last: free() reuses a small block's first bytes) */
} Component;

#define PYFMU_LIVE 0x7066756du
#define LIVE(c) ((c) != NULL && (c)->live == PYFMU_LIVE)

extern HIDDEN PyObject *kept_strings; /* keeps the bytes behind returned fmi2String alive */
extern HIDDEN PyObject *t_name;       /* "_t", the slave's clock (catch_up) */

HIDDEN char *utf8_dup(PyObject *s);
HIDDEN void log_msg(Component *c, fmi2Status status, const char *category, const char *msg);
HIDDEN void flush_log(Component *c);
HIDDEN fmi2Status py_error(Component *c, const char *where);
HIDDEN int ensure_python(Component *c);
HIDDEN PyObject *load_class(const char *resources, const char *modname);
HIDDEN int guid_matches(Component *c, const char *modname, const char *given);
HIDDEN PyObject *new_slave(Component *c);
HIDDEN void unbind_shared(Component *c);
HIDDEN int catch_up(Component *c);
HIDDEN void bind_shared(Component *c);
HIDDEN void bind_slave(Component *c);

#endif
