/* rdm fastcall: a numpy-facing callable for any generated kernel
 * void f(const double *in1, ..., double *out1, ...).
 *
 * The cffi extension is the portable way to reach the kernels; this small CPython type is the fast
 * way: one vectorcall, inputs read in place when they are aligned native-endian float64 C-contiguous
 * vectors of the right size (other ints and floats are converted once; anything else is refused),
 * outputs allocated as new arrays or taken from `out=`. Inputs may be passed by keyword.
 *
 * Batches: an input given as an (N, size) stack makes the call a batch of N rows, looped here in C with the
 * GIL released; the other inputs are then either stacks of the same N rows or single vectors used by every
 * row, and each output is (N, ...) (out=: exactly that shape). `workers=` splits the rows over that many
 * POSIX threads (None: 1). Every row is one call of the kernel on that row's inputs, so a batch equals the
 * per-row calls bit for bit, whatever `workers`. Outputs given by out= must not share memory with the inputs
 * or with each other (one call or a batch).
 */
#define PY_SSIZE_T_CLEAN
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <Python.h>
#include <structmember.h>
#include <numpy/arrayobject.h>
#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define MAX_ARGS 8           /* inputs plus outputs: the arities kernel_call dispatches (k2..k8) */
#define MAX_NDIM 3          /* output arrays of up to three dimensions (link_frames' R[n+1][3][3]) */

typedef void (*kfn)(void);   /* a kernel's address; function pointers convert to each other in ISO C */

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    kfn fn;                  /* the C function, cast to its arity at the call */
    int n_in, n_out;
    npy_intp in_size[MAX_ARGS];
    int out_nd[MAX_ARGS];
    npy_intp out_dims[MAX_ARGS][MAX_NDIM];
    npy_intp out_size[MAX_ARGS];
    PyObject *defaults;      /* tuple: default array or None per input */
    PyObject *name;          /* __name__: "inverse_dynamics" */
    PyObject *qualname;      /* __qualname__, named in errors: "robot.inverse_dynamics" */
    PyObject *arg_names;     /* tuple of interned str, inputs then outputs */
    PyObject *out_name;      /* interned "out" */
    PyObject *workers_name;  /* interned "workers" */
    PyObject *error;         /* rdm.errors.RdmInputError */
    PyObject *doc;           /* __doc__ */
    PyObject *text_signature; /* __text_signature__: "(q, qd, qdd, wrench=None, *, out=None)" */
} Kernel;

typedef void (*k2)(double *, double *);
typedef void (*k3)(double *, double *, double *);
typedef void (*k4)(double *, double *, double *, double *);
typedef void (*k5)(double *, double *, double *, double *, double *);
typedef void (*k6)(double *, double *, double *, double *, double *, double *);
typedef void (*k7)(double *, double *, double *, double *, double *, double *, double *);
typedef void (*k8)(double *, double *, double *, double *, double *, double *, double *, double *);

/* One call of the kernel `fn` of `arity` arguments (2..MAX_ARGS, checked by kernel_new). */
static inline void call_kernel(kfn fn, int arity, double *const *p)
{
    switch (arity) {
    case 2: ((k2)fn)(p[0], p[1]); break;
    case 3: ((k3)fn)(p[0], p[1], p[2]); break;
    case 4: ((k4)fn)(p[0], p[1], p[2], p[3]); break;
    case 5: ((k5)fn)(p[0], p[1], p[2], p[3], p[4]); break;
    case 6: ((k6)fn)(p[0], p[1], p[2], p[3], p[4], p[5]); break;
    case 7: ((k7)fn)(p[0], p[1], p[2], p[3], p[4], p[5], p[6]); break;
    default: ((k8)fn)(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]); break;
    }
}

/* Rows [first, end) of a batch: argument i of row r at base[i] + r * step[i] (step 0: an input broadcast
 * over the rows). */
typedef struct {
    kfn fn;
    int arity;
    double *base[MAX_ARGS];
    npy_intp step[MAX_ARGS];
    npy_intp first, end;
} Rows;

static void run_rows(const Rows *job)
{
    double *p[MAX_ARGS];
    npy_intp r;
    int i;
    for (r = job->first; r < job->end; r++) {
        for (i = 0; i < job->arity; i++)
            p[i] = job->base[i] + r * job->step[i];
        call_kernel(job->fn, job->arity, p);
    }
}

static void *rows_thread(void *job)
{
    run_rows((const Rows *)job);
    return NULL;
}

/* The rows of `job` split into min(workers, rows) contiguous chunks of equal size (+-1), chunk 0 run by the
 * calling thread and each other one by a POSIX thread (by the calling thread too if it cannot be started),
 * all with the GIL released. Every row is the same call whatever the split: the results do not depend on
 * `workers`. Returns 0, or -1 with MemoryError set (nothing run). */
static int run_batch(const Rows *job, Py_ssize_t workers)
{
    npy_intp n = job->end - job->first, t;
    Rows *chunk;
    pthread_t *thread;
    char *started;
    if (workers > n)
        workers = n;
    if (workers <= 1) {
        Py_BEGIN_ALLOW_THREADS
        run_rows(job);
        Py_END_ALLOW_THREADS
        return 0;
    }
    chunk = PyMem_New(Rows, workers);
    thread = PyMem_New(pthread_t, workers);
    started = PyMem_New(char, workers);
    if (!chunk || !thread || !started) {
        PyMem_Free(chunk);
        PyMem_Free(thread);
        PyMem_Free(started);
        PyErr_NoMemory();
        return -1;
    }
    for (t = 0; t < workers; t++) {
        chunk[t] = *job;
        chunk[t].first = job->first + t * (n / workers) + (t < n % workers ? t : n % workers);
        chunk[t].end = chunk[t].first + n / workers + (t < n % workers);
    }
    Py_BEGIN_ALLOW_THREADS
    for (t = 1; t < workers; t++)
        started[t] = pthread_create(&thread[t], NULL, rows_thread, &chunk[t]) == 0;
    run_rows(&chunk[0]);
    for (t = 1; t < workers; t++) {
        if (started[t])
            pthread_join(thread[t], NULL);
        else
            run_rows(&chunk[t]);
    }
    Py_END_ALLOW_THREADS
    PyMem_Free(chunk);
    PyMem_Free(thread);
    PyMem_Free(started);
    return 0;
}

/* The one-line RdmInputError naming the argument `name`: field "robot.function(name)" or
 * "robot.function(out=name)" as `fmt` says. */
static void field_error(Kernel *k, const char *fmt, PyObject *name, const char *problem)
{
    PyObject *field = PyUnicode_FromFormat(fmt, k->qualname, name);
    PyObject *err = field ? PyObject_CallFunction(k->error, "Os", field, problem) : NULL;
    if (err) {
        PyErr_SetObject(k->error, err);
        Py_DECREF(err);
    }
    Py_XDECREF(field);
}

/* The same for argument i (inputs, then outputs). */
static void argument_error(Kernel *k, const char *fmt, int i, const char *problem)
{
    field_error(k, fmt, PyTuple_GET_ITEM(k->arg_names, i), problem);
}

static int usable(PyObject *o)
{
    PyArrayObject *a = (PyArrayObject *)o;
    return PyArray_CheckExact(o) && PyArray_TYPE(a) == NPY_DOUBLE && PyArray_ISNOTSWAPPED(a) &&
           PyArray_CHKFLAGS(a, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
}

static int fast_vector(PyObject *o, npy_intp size)
{
    return usable(o) && PyArray_NDIM((PyArrayObject *)o) == 1 && PyArray_DIM((PyArrayObject *)o, 0) == size;
}

/* An (N, size) stack usable in place. */
static int fast_stack(PyObject *o, npy_intp size)
{
    return usable(o) && PyArray_NDIM((PyArrayObject *)o) == 2 && PyArray_DIM((PyArrayObject *)o, 1) == size;
}

/* Input i as a new aligned native float64 C-contiguous array, one vector of the kernel's size or an (N, size)
 * stack of them, or NULL with the error set. Only integer and real floating-point numbers are accepted: None,
 * bools, complex numbers, strings, bytes and other objects are refused rather than cast. */
static PyArrayObject *input_array(Kernel *k, int i, PyObject *o)
{
    char msg[160];
    const char *plural = k->in_size[i] == 1 ? "" : "s";
    PyArrayObject *a = (PyArrayObject *)PyArray_FromAny(o, NULL, 0, 0, 0, NULL);
    char kind;
    if (!a) {
        if (!PyErr_ExceptionMatches(PyExc_ValueError) && !PyErr_ExceptionMatches(PyExc_TypeError))
            return NULL;
        PyErr_Clear();
        PyOS_snprintf(msg, sizeof msg, "expected %ld number%s, got a %.60s that numpy cannot turn into an array",
                      (long)k->in_size[i], plural, Py_TYPE(o)->tp_name);
        argument_error(k, "%U(%U)", i, msg);
        return NULL;
    }
    kind = PyArray_DESCR(a)->kind;
    if (kind != 'f' && kind != 'i' && kind != 'u') {
        if (o == Py_None)
            PyOS_snprintf(msg, sizeof msg, "expected %ld number%s, got None", (long)k->in_size[i], plural);
        else if (PyArray_NDIM(a) == 0)
            PyOS_snprintf(msg, sizeof msg, "expected %ld number%s (int or float), got %.60s",
                          (long)k->in_size[i], plural, Py_TYPE(o)->tp_name);
        else
            PyOS_snprintf(msg, sizeof msg, "expected %ld number%s (int or float), got elements of type %.60s",
                          (long)k->in_size[i], plural, PyArray_DESCR(a)->typeobj->tp_name);
        Py_DECREF(a);
        argument_error(k, "%U(%U)", i, msg);
        return NULL;
    }
    o = PyArray_FromArray(a, PyArray_DescrFromType(NPY_DOUBLE),
                          NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED | NPY_ARRAY_NOTSWAPPED | NPY_ARRAY_FORCECAST);
    Py_DECREF(a);
    a = (PyArrayObject *)o;
    if (a && !(PyArray_NDIM(a) <= 1 && PyArray_SIZE(a) == k->in_size[i]) &&
        !(PyArray_NDIM(a) == 2 && PyArray_DIM(a, 1) == k->in_size[i])) {
        PyObject *shape = PyObject_GetAttrString(o, "shape");
        PyObject *s = shape ? PyObject_Str(shape) : NULL;
        PyOS_snprintf(msg, sizeof msg, "expected shape (%ld,) or (N, %ld), got %.60s", (long)k->in_size[i],
                      (long)k->in_size[i], s ? PyUnicode_AsUTF8(s) : "?");
        Py_XDECREF(s);
        Py_XDECREF(shape);
        Py_DECREF(a);
        argument_error(k, "%U(%U)", i, msg);
        return NULL;
    }
    return a;
}

/* Input slot of keyword `key` (a str): 0..n_in-1, n_in for out=, n_in + 1 for workers=, -1 if unknown. The
 * names are interned, as the keywords of a call site are, so identity usually decides. */
static int keyword_slot(Kernel *k, PyObject *key)
{
    int i;
    for (i = 0; i < k->n_in; i++)
        if (key == PyTuple_GET_ITEM(k->arg_names, i))
            return i;
    if (key == k->out_name)
        return k->n_in;
    if (key == k->workers_name)
        return k->n_in + 1;
    for (i = 0; i < k->n_in; i++)
        if (PyUnicode_Compare(key, PyTuple_GET_ITEM(k->arg_names, i)) == 0)
            return i;
    if (PyUnicode_Compare(key, k->out_name) == 0)
        return k->n_in;
    return PyUnicode_Compare(key, k->workers_name) == 0 ? k->n_in + 1 : -1;
}

/* workers=: None -> 1, else an int >= 1 (any object with __index__ but a bool). -1 with the error set. */
static Py_ssize_t workers_of(Kernel *k, PyObject *o)
{
    char msg[160];
    Py_ssize_t w = -1;
    if (!o || o == Py_None)
        return 1;
    if (!PyBool_Check(o) && PyIndex_Check(o)) {
        w = PyNumber_AsSsize_t(o, NULL);
        if (w == -1 && PyErr_Occurred())
            return -1;
    }
    if (w < 1) {
        PyObject *r = PyObject_Repr(o);
        PyOS_snprintf(msg, sizeof msg, "expected None or an int >= 1 (threads), got %.60s",
                      r ? PyUnicode_AsUTF8(r) : "?");
        Py_XDECREF(r);
        field_error(k, "%U(%U)", k->workers_name, msg);
        return -1;
    }
    return w;
}

/* "(4, 3, 3)": a shape in msg. */
static void shape_text(char *msg, size_t size, npy_intp rows, int nd, const npy_intp *dims)
{
    size_t used = 0;
    int d;
    msg[0] = '\0';
    if (rows >= 0)
        used += (size_t)PyOS_snprintf(msg, size, "(%ld", (long)rows);
    for (d = 0; d < nd && used < size; d++)
        used += (size_t)PyOS_snprintf(msg + used, size - used, "%s%ld", used ? ", " : "(", (long)dims[d]);
    if (used < size)
        PyOS_snprintf(msg + used, size - used, nd == 1 && rows < 0 ? ",)" : ")");
}

static int overlap(const double *a, npy_intp na, const double *b, npy_intp nb)
{
    return na > 0 && nb > 0 && a < b + nb && b < a + na;
}

static PyObject *kernel_call(PyObject *self, PyObject *const *args, size_t nargsf, PyObject *kwnames)
{
    Kernel *k = (Kernel *)self;
    Py_ssize_t nargs = PyVectorcall_NARGS(nargsf), j, workers;
    PyObject *const *given = args;      /* the input objects: the positional ones, or `by_slot` with keywords */
    PyObject *by_slot[MAX_ARGS];
    PyObject *keep[MAX_ARGS] = {0};
    PyObject *outs[MAX_ARGS] = {0};
    double *ptr[MAX_ARGS];
    npy_intp rows[MAX_ARGS];            /* per input: -1 one vector, else the rows of an (N, size) stack */
    npy_intp extent[MAX_ARGS];          /* per argument: the doubles it spans */
    npy_intp n_rows = -1;               /* -1: one call; else the batch's rows */
    PyObject *out = NULL, *workers_arg = NULL, *result = NULL;
    int i, m, n_new = 0, lead = -1;

    if (nargs > k->n_in) {
        PyErr_Format(PyExc_TypeError, "%U() takes at most %d positional arguments (%zd given)", k->qualname,
                     k->n_in, nargs);
        return NULL;
    }
    if (kwnames) {
        for (i = 0; i < k->n_in; i++)
            by_slot[i] = i < nargs ? args[i] : NULL;
        for (j = 0; j < PyTuple_GET_SIZE(kwnames); j++) {
            PyObject *key = PyTuple_GET_ITEM(kwnames, j);
            int slot = keyword_slot(k, key);
            if (slot < 0) {
                PyErr_Format(PyExc_TypeError, "%U() got an unexpected keyword argument '%S'", k->qualname, key);
                return NULL;
            }
            if (slot == k->n_in) {
                out = args[nargs + j] == Py_None ? NULL : args[nargs + j];
            } else if (slot == k->n_in + 1) {
                workers_arg = args[nargs + j];
            } else if (by_slot[slot]) {
                PyErr_Format(PyExc_TypeError, "%U() got multiple values for argument '%U'", k->qualname,
                             PyTuple_GET_ITEM(k->arg_names, slot));
                return NULL;
            } else {
                by_slot[slot] = args[nargs + j];
            }
        }
        given = by_slot;
        nargs = k->n_in;
    }
    workers = workers_of(k, workers_arg);
    if (workers < 0)
        return NULL;
    for (i = 0; i < k->n_in; i++) {
        PyObject *o = i < nargs ? given[i] : NULL;
        if (!o || (o == Py_None && PyTuple_GET_ITEM(k->defaults, i) != Py_None)) {
            o = PyTuple_GET_ITEM(k->defaults, i);
            if (o == Py_None) {
                PyErr_Format(PyExc_TypeError, "%U() missing required argument '%U'", k->qualname,
                             PyTuple_GET_ITEM(k->arg_names, i));
                goto fail;
            }
        }
        if (fast_vector(o, k->in_size[i])) {
            rows[i] = -1;
        } else if (fast_stack(o, k->in_size[i])) {
            rows[i] = PyArray_DIM((PyArrayObject *)o, 0);
        } else {
            PyArrayObject *a = input_array(k, i, o);
            if (!a)
                goto fail;
            keep[i] = (PyObject *)a;
            o = (PyObject *)a;
            rows[i] = PyArray_NDIM(a) == 2 ? PyArray_DIM(a, 0) : -1;
        }
        if (rows[i] >= 0 && n_rows < 0) {
            n_rows = rows[i];
            lead = i;
        } else if (rows[i] >= 0 && rows[i] != n_rows) {
            char msg[160];
            PyOS_snprintf(msg, sizeof msg, "%ld rows, %s has %ld: stacked inputs need the same rows", (long)rows[i],
                          PyUnicode_AsUTF8(PyTuple_GET_ITEM(k->arg_names, lead)), (long)n_rows);
            argument_error(k, "%U(%U)", i, msg);
            goto fail;
        }
        ptr[i] = (double *)PyArray_DATA((PyArrayObject *)o);
        extent[i] = rows[i] >= 0 ? rows[i] * k->in_size[i] : k->in_size[i];
    }
    for (i = 0; i < k->n_out; i++) {
        PyObject *o;
        npy_intp stacked[MAX_NDIM + 1];
        const npy_intp *dims = k->out_dims[i];      /* the output's shape: one call's, or (N, ...) */
        int nd = k->out_nd[i];
        if (n_rows >= 0) {
            stacked[0] = n_rows;
            memcpy(stacked + 1, k->out_dims[i], (size_t)nd * sizeof *stacked);
            dims = stacked;
            nd++;
        }
        if (out) {
            PyArrayObject *a;
            o = k->n_out == 1 ? out : (PyTuple_Check(out) && PyTuple_GET_SIZE(out) == k->n_out
                                           ? PyTuple_GET_ITEM(out, i) : NULL);
            a = (PyArrayObject *)o;
            if (!o || !usable(o) || !PyArray_ISWRITEABLE(a) ||
                (n_rows < 0 ? PyArray_SIZE(a) != k->out_size[i]
                            : PyArray_NDIM(a) != nd || !PyArray_CompareLists(PyArray_DIMS(a), (npy_intp *)dims, nd))) {
                char msg[160], shape[64];
                if (n_rows < 0)
                    PyOS_snprintf(shape, sizeof shape, "%ld elements", (long)k->out_size[i]);
                else
                    shape_text(shape, sizeof shape, n_rows, k->out_nd[i], k->out_dims[i]);
                PyOS_snprintf(msg, sizeof msg, "expected a writeable, aligned, C-contiguous float64 array of %s%s in "
                              "native byte order", n_rows < 0 ? "" : "shape ", shape);
                argument_error(k, "%U(out=%U)", k->n_in + i, msg);
                goto fail;
            }
            extent[k->n_in + i] = n_rows >= 0 ? n_rows * k->out_size[i] : k->out_size[i];
            for (m = 0; m < k->n_in + i; m++) {
                if (overlap((double *)PyArray_DATA(a), extent[k->n_in + i], ptr[m], extent[m])) {
                    char msg[96];
                    PyOS_snprintf(msg, sizeof msg, "shares memory with %s%s: outputs must not overlap the inputs "
                                  "or each other", m < k->n_in ? "" : "out=",
                                  PyUnicode_AsUTF8(PyTuple_GET_ITEM(k->arg_names, m)));
                    argument_error(k, "%U(out=%U)", k->n_in + i, msg);
                    goto fail;
                }
            }
            Py_INCREF(o);
        } else {
            o = PyArray_SimpleNew(nd, (npy_intp *)dims, NPY_DOUBLE);
            if (!o)
                goto fail;
        }
        outs[i] = o;
        n_new++;
        ptr[k->n_in + i] = (double *)PyArray_DATA((PyArrayObject *)o);
    }
    if (n_rows < 0) {
        call_kernel(k->fn, k->n_in + k->n_out, ptr);
    } else {
        Rows job;
        job.fn = k->fn;
        job.arity = k->n_in + k->n_out;
        job.first = 0;
        job.end = n_rows;
        for (i = 0; i < job.arity; i++) {
            job.base[i] = ptr[i];
            job.step[i] = i < k->n_in ? (rows[i] >= 0 ? k->in_size[i] : 0) : k->out_size[i - k->n_in];
        }
        if (run_batch(&job, workers) < 0)
            goto fail;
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

/* Kernel(address, name, qualname, arg_names, in_sizes, out_shapes, defaults, error_class, doc, text_signature) */
static PyObject *kernel_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    unsigned long long addr;
    PyObject *name, *qualname, *names, *in_sizes, *out_shapes, *defaults, *error, *doc, *text_signature;
    Kernel *k;
    Py_ssize_t i;
    (void)kw;
    if (!PyArg_ParseTuple(args, "KUUO!O!O!O!OUU", &addr, &name, &qualname, &PyTuple_Type, &names, &PyTuple_Type,
                          &in_sizes, &PyTuple_Type, &out_shapes, &PyTuple_Type, &defaults, &error, &doc,
                          &text_signature))
        return NULL;
    if (PyTuple_GET_SIZE(in_sizes) < 1 || PyTuple_GET_SIZE(out_shapes) < 1 ||
        PyTuple_GET_SIZE(in_sizes) + PyTuple_GET_SIZE(out_shapes) > MAX_ARGS ||
        PyTuple_GET_SIZE(defaults) != PyTuple_GET_SIZE(in_sizes) ||
        PyTuple_GET_SIZE(names) != PyTuple_GET_SIZE(in_sizes) + PyTuple_GET_SIZE(out_shapes)) {
        PyErr_SetString(PyExc_ValueError, "bad kernel description");
        return NULL;
    }
    for (i = 0; i < PyTuple_GET_SIZE(out_shapes); i++)
        if (!PyTuple_Check(PyTuple_GET_ITEM(out_shapes, i)) || PyTuple_GET_SIZE(PyTuple_GET_ITEM(out_shapes, i)) < 1 ||
            PyTuple_GET_SIZE(PyTuple_GET_ITEM(out_shapes, i)) > MAX_NDIM) {
            PyErr_SetString(PyExc_ValueError, "bad kernel description: an output shape must be a tuple of 1 to 3 sizes");
            return NULL;
        }
    k = (Kernel *)type->tp_alloc(type, 0);
    if (!k)
        return NULL;
    k->vectorcall = kernel_call;
    k->fn = (kfn)(uintptr_t)addr;
    k->n_in = (int)PyTuple_GET_SIZE(in_sizes);
    k->n_out = (int)PyTuple_GET_SIZE(out_shapes);
    for (i = 0; i < k->n_in; i++)
        k->in_size[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(in_sizes, i));
    for (i = 0; i < k->n_out; i++) {
        PyObject *shape = PyTuple_GET_ITEM(out_shapes, i);
        Py_ssize_t d;
        k->out_nd[i] = (int)PyTuple_GET_SIZE(shape);
        k->out_size[i] = 1;
        for (d = 0; d < k->out_nd[i]; d++) {
            k->out_dims[i][d] = PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, d));
            k->out_size[i] *= k->out_dims[i][d];
        }
    }
    if (PyErr_Occurred()) {
        Py_DECREF(k);
        return NULL;
    }
    k->arg_names = PyTuple_New(PyTuple_GET_SIZE(names));
    k->out_name = PyUnicode_InternFromString("out");
    k->workers_name = PyUnicode_InternFromString("workers");
    if (!k->arg_names || !k->out_name || !k->workers_name) {
        Py_DECREF(k);
        return NULL;
    }
    for (i = 0; i < PyTuple_GET_SIZE(names); i++) {
        PyObject *nm = PyTuple_GET_ITEM(names, i);
        if (!PyUnicode_Check(nm)) {
            PyErr_SetString(PyExc_TypeError, "argument names must be str");
            Py_DECREF(k);
            return NULL;
        }
        Py_INCREF(nm);
        PyUnicode_InternInPlace(&nm);
        PyTuple_SET_ITEM(k->arg_names, i, nm);
    }
    Py_INCREF(name);
    Py_INCREF(qualname);
    Py_INCREF(defaults);
    Py_INCREF(error);
    Py_INCREF(doc);
    Py_INCREF(text_signature);
    k->name = name;
    k->qualname = qualname;
    k->defaults = defaults;
    k->error = error;
    k->doc = doc;
    k->text_signature = text_signature;
    return (PyObject *)k;
}

static void kernel_dealloc(Kernel *k)
{
    Py_XDECREF(k->name);
    Py_XDECREF(k->qualname);
    Py_XDECREF(k->arg_names);
    Py_XDECREF(k->out_name);
    Py_XDECREF(k->workers_name);
    Py_XDECREF(k->defaults);
    Py_XDECREF(k->error);
    Py_XDECREF(k->doc);
    Py_XDECREF(k->text_signature);
    Py_TYPE(k)->tp_free((PyObject *)k);
}

/* Like a staticmethod, a Kernel does not bind: this __get__ only makes inspect and pydoc treat it as a
 * routine, so help() shows its __text_signature__ and __doc__. */
static PyObject *kernel_get(PyObject *self, PyObject *obj, PyObject *type)
{
    (void)obj;
    (void)type;
    Py_INCREF(self);
    return self;
}

static PyMemberDef kernel_members[] = {
    {"__name__", T_OBJECT_EX, offsetof(Kernel, name), READONLY, NULL},
    {"__qualname__", T_OBJECT_EX, offsetof(Kernel, qualname), READONLY, NULL},
    {"__doc__", T_OBJECT_EX, offsetof(Kernel, doc), READONLY, NULL},
    {"__text_signature__", T_OBJECT_EX, offsetof(Kernel, text_signature), READONLY, NULL},
    {NULL, 0, 0, 0, NULL},
};

static PyTypeObject KernelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "rdm_fastcall.Kernel",
    .tp_basicsize = sizeof(Kernel),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_vectorcall_offset = offsetof(Kernel, vectorcall),
    .tp_call = PyVectorcall_Call,
    .tp_new = kernel_new,
    .tp_dealloc = (destructor)kernel_dealloc,
    .tp_descr_get = kernel_get,
    .tp_members = kernel_members,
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
