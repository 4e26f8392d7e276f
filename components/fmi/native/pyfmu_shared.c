/*
 * pyfmu_impl.so, the memory the slave shares with the binary: bound at instantiation, so that in
 * the stepping state fmi2SetReal of inputs and fmi2GetReal of evaluated outputs need no Python call.
 */
#include "pyfmu.h"

HIDDEN void unbind_shared(Component *c)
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
HIDDEN int catch_up(Component *c)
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
HIDDEN void bind_shared(Component *c)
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
HIDDEN void bind_slave(Component *c)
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

