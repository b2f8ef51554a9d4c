/* rdm fastcall: a numpy-facing callable for any generated kernel
 * void f(const double *in1, ..., double *out1, ...).
 *
 * The cffi extension is the portable way to reach the kernels; this small CPython type is the fast
 * way: one vectorcall, inputs read in place when they are float64 C-contiguous vectors of the right
 * size (anything else is converted once), outputs allocated as new arrays or taken from `out=`.
 */
#define PY_SSIZE_T_CLEAN
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <Python.h>
#include <numpy/arrayobject.h>
#include <stddef.h>
#include <stdint.h>

#define MAX_ARGS 12

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    void *fn;
    int n_in, n_out, n_required;
    npy_intp in_size[MAX_ARGS];
    int out_nd[MAX_ARGS];
    npy_intp out_dims[MAX_ARGS][2];
    npy_intp out_size[MAX_ARGS];
    PyObject *defaults;      /* tuple: default array or None per input */
    PyObject *name;          /* "robot.function" */
    PyObject *arg_names;     /* tuple of str, inputs then outputs */
    PyObject *error;         /* rdm.errors.RdmInputError */
} Kernel;

typedef void (*k2)(double *, double *);
typedef void (*k3)(double *, double *, double *);
typedef void (*k4)(double *, double *, double *, double *);
typedef void (*k5)(double *, double *, double *, double *, double *);
typedef void (*k6)(double *, double *, double *, double *, double *, double *);
typedef void (*k7)(double *, double *, double *, double *, double *, double *, double *);
typedef void (*k8)(double *, double *, double *, double *, double *, double *, double *, double *);

static void input_error(Kernel *k, int i, const char *problem)
{
    PyObject *field = PyUnicode_FromFormat("%U(%U)", k->name, PyTuple_GET_ITEM(k->arg_names, i));
    PyObject *err = field ? PyObject_CallFunction(k->error, "Os", field, problem) : NULL;
    if (err) {
        PyErr_SetObject(k->error, err);
        Py_DECREF(err);
    }
    Py_XDECREF(field);
}

static int fast_vector(PyObject *o, npy_intp size)
{
    return PyArray_CheckExact(o) && PyArray_TYPE((PyArrayObject *)o) == NPY_DOUBLE &&
           PyArray_IS_C_CONTIGUOUS((PyArrayObject *)o) && PyArray_NDIM((PyArrayObject *)o) == 1 &&
           PyArray_DIM((PyArrayObject *)o, 0) == size;
}

static PyObject *kernel_call(PyObject *self, PyObject *const *args, size_t nargsf, PyObject *kwnames)
{
    Kernel *k = (Kernel *)self;
    Py_ssize_t nargs = PyVectorcall_NARGS(nargsf);
    PyObject *keep[MAX_ARGS] = {0};
    PyObject *outs[MAX_ARGS] = {0};
    double *ptr[MAX_ARGS];
    PyObject *out = NULL, *result = NULL;
    int i, n_new = 0;

    if (kwnames) {
        if (PyTuple_GET_SIZE(kwnames) != 1 || !PyUnicode_Check(PyTuple_GET_ITEM(kwnames, 0)) ||
            PyUnicode_CompareWithASCIIString(PyTuple_GET_ITEM(kwnames, 0), "out") != 0) {
            PyErr_Format(PyExc_TypeError, "%U() takes only the keyword argument out=", k->name);
            return NULL;
        }
        out = args[nargs];
    }
    if (nargs < k->n_required || nargs > k->n_in) {
        PyErr_Format(PyExc_TypeError, "%U() takes %d to %d positional arguments, got %zd", k->name,
                     k->n_required, k->n_in, nargs);
        return NULL;
    }
    for (i = 0; i < k->n_in; i++) {
        PyObject *o = i < nargs ? args[i] : Py_None;
        if (o == Py_None && PyTuple_GET_ITEM(k->defaults, i) != Py_None)
            o = PyTuple_GET_ITEM(k->defaults, i);
        if (!fast_vector(o, k->in_size[i])) {
            PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(o, NPY_DOUBLE, 0, 0,
                                                                 NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
            if (!a)
                goto fail;
            keep[i] = (PyObject *)a;
            if (PyArray_SIZE(a) != k->in_size[i] || PyArray_NDIM(a) > 1) {
                char msg[96];
                PyObject *shape = PyObject_GetAttrString((PyObject *)a, "shape");
                PyObject *s = shape ? PyObject_Str(shape) : NULL;
                PyOS_snprintf(msg, sizeof msg, "expected shape (%ld,), got %s", (long)k->in_size[i],
                              s ? PyUnicode_AsUTF8(s) : "?");
                Py_XDECREF(s);
                Py_XDECREF(shape);
                input_error(k, i, msg);
                goto fail;
            }
            o = (PyObject *)a;
        }
        ptr[i] = (double *)PyArray_DATA((PyArrayObject *)o);
    }
    for (i = 0; i < k->n_out; i++) {
        PyObject *o;
        if (out) {
            o = k->n_out == 1 ? out : (PyTuple_Check(out) && PyTuple_GET_SIZE(out) == k->n_out
                                           ? PyTuple_GET_ITEM(out, i) : NULL);
            if (!o || !PyArray_CheckExact(o) || PyArray_TYPE((PyArrayObject *)o) != NPY_DOUBLE ||
                !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)o) ||
                PyArray_SIZE((PyArrayObject *)o) != k->out_size[i] ||
                !PyArray_ISWRITEABLE((PyArrayObject *)o)) {
                char msg[96];
                PyOS_snprintf(msg, sizeof msg, "expected a writeable C-contiguous float64 array of %ld elements",
                              (long)k->out_size[i]);
                PyObject *field = PyUnicode_FromFormat("%U(out=%U)", k->name,
                                                       PyTuple_GET_ITEM(k->arg_names, k->n_in + i));
                PyObject *err = field ? PyObject_CallFunction(k->error, "Os", field, msg) : NULL;
                if (err) {
                    PyErr_SetObject(k->error, err);
                    Py_DECREF(err);
                }
                Py_XDECREF(field);
                goto fail;
            }
            Py_INCREF(o);
        } else {
            o = PyArray_SimpleNew(k->out_nd[i], k->out_dims[i], NPY_DOUBLE);
            if (!o)
                goto fail;
        }
        outs[i] = o;
        n_new++;
        ptr[k->n_in + i] = (double *)PyArray_DATA((PyArrayObject *)o);
    }
    switch (k->n_in + k->n_out) {
    case 2: ((k2)k->fn)(ptr[0], ptr[1]); break;
    case 3: ((k3)k->fn)(ptr[0], ptr[1], ptr[2]); break;
    case 4: ((k4)k->fn)(ptr[0], ptr[1], ptr[2], ptr[3]); break;
    case 5: ((k5)k->fn)(ptr[0], ptr[1], ptr[2], ptr[3], ptr[4]); break;
    case 6: ((k6)k->fn)(ptr[0], ptr[1], ptr[2], ptr[3], ptr[4], ptr[5]); break;
    case 7: ((k7)k->fn)(ptr[0], ptr[1], ptr[2], ptr[3], ptr[4], ptr[5], ptr[6]); break;
    case 8: ((k8)k->fn)(ptr[0], ptr[1], ptr[2], ptr[3], ptr[4], ptr[5], ptr[6], ptr[7]); break;
    default: PyErr_SetString(PyExc_RuntimeError, "unsupported kernel arity"); goto fail;
    }
    if (k->n_out == 1) {
        result = outs[0];
        outs[0] = NULL;
    } else {
        result = PyTuple_New(k->n_out);
        if (result)
            for (i = 0; i < k->n_out; i++) {
                PyTuple_SET_ITEM(result, i, outs[i]);
                outs[i] = NULL;
            }
    }
fail:
    for (i = 0; i < k->n_in; i++)
        Py_XDECREF(keep[i]);
    for (i = 0; i < n_new; i++)
        Py_XDECREF(outs[i]);
    return result;
}

/* Kernel(address, name, arg_names, in_sizes, out_shapes, defaults, error_class) */
static PyObject *kernel_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    unsigned long long addr;
    PyObject *name, *names, *in_sizes, *out_shapes, *defaults, *error;
    Kernel *k;
    Py_ssize_t i;
    (void)kw;
    if (!PyArg_ParseTuple(args, "KUO!O!O!O!O", &addr, &name, &PyTuple_Type, &names, &PyTuple_Type, &in_sizes,
                          &PyTuple_Type, &out_shapes, &PyTuple_Type, &defaults, &error))
        return NULL;
    if (PyTuple_GET_SIZE(in_sizes) + PyTuple_GET_SIZE(out_shapes) > 8 ||
        PyTuple_GET_SIZE(defaults) != PyTuple_GET_SIZE(in_sizes)) {
        PyErr_SetString(PyExc_ValueError, "bad kernel description");
        return NULL;
    }
    k = (Kernel *)type->tp_alloc(type, 0);
    if (!k)
        return NULL;
    k->vectorcall = kernel_call;
    k->fn = (void *)(uintptr_t)addr;
    k->n_in = (int)PyTuple_GET_SIZE(in_sizes);
    k->n_out = (int)PyTuple_GET_SIZE(out_shapes);
    k->n_required = k->n_in;
    for (i = 0; i < k->n_in; i++) {
        k->in_size[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(in_sizes, i));
        if (PyTuple_GET_ITEM(defaults, i) != Py_None && k->n_required == k->n_in)
            k->n_required = (int)i;
    }
    for (i = 0; i < k->n_out; i++) {
        PyObject *shape = PyTuple_GET_ITEM(out_shapes, i);
        Py_ssize_t d;
        k->out_nd[i] = (int)PyTuple_GET_SIZE(shape);
        k->out_size[i] = 1;
        for (d = 0; d < k->out_nd[i] && d < 2; d++) {
            k->out_dims[i][d] = PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, d));
            k->out_size[i] *= k->out_dims[i][d];
        }
    }
    if (PyErr_Occurred()) {
        Py_DECREF(k);
        return NULL;
    }
    Py_INCREF(name);
    Py_INCREF(names);
    Py_INCREF(defaults);
    Py_INCREF(error);
    k->name = name;
    k->arg_names = names;
    k->defaults = defaults;
    k->error = error;
    return (PyObject *)k;
}

static void kernel_dealloc(Kernel *k)
{
    Py_XDECREF(k->name);
    Py_XDECREF(k->arg_names);
    Py_XDECREF(k->defaults);
    Py_XDECREF(k->error);
    Py_TYPE(k)->tp_free((PyObject *)k);
}

static PyTypeObject KernelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "rdm_fastcall.Kernel",
    .tp_basicsize = sizeof(Kernel),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_vectorcall_offset = offsetof(Kernel, vectorcall),
    .tp_call = PyVectorcall_Call,
    .tp_new = kernel_new,
    .tp_dealloc = (destructor)kernel_dealloc,
    .tp_doc = "numpy-facing call of a generated rdm kernel",
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_rdm_fastcall", NULL, -1, NULL, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__rdm_fastcall(void)
{
    PyObject *m;
    import_array();
    if (PyType_Ready(&KernelType) < 0)
        return NULL;
    m = PyModule_Create(&module);
    if (!m)
        return NULL;
    Py_INCREF(&KernelType);
    PyModule_AddObject(m, "Kernel", (PyObject *)&KernelType);
    return m;
}
