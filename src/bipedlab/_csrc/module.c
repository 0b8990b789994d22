/* The extension's Python face (bipedlab._ccore_lib): the Engine's one-state and batched calls
 * (dynamics/engine.py), as METH_FASTCALL functions that read numpy arrays through the buffer
 * protocol (Python.h only: no numpy C API, so nothing to keep in step with numpy's ABI), check
 * what the Engine's fast path must (types, shapes, finiteness, the stance) and call the same
 * bl_* kernels as the ctypes interface does (kernels.h). The loop's functions (bl_drive ...)
 * are called through ctypes (bipedlab._ccore): once per run, where a few microseconds of
 * argument conversion do not count; here they would be most of an Engine call (D42).
 *
 * Every function returns an int code: 0 done; 1 an argument is not what the fast path takes
 * (not a C-contiguous native float64 buffer of the shape, a non-finite input, a stance other
 * than the int 0 or 1): the Engine then validates in Python, which names the field and the
 * value, and calls again with the validated arrays; 2 the mass matrix (or the impact map) is
 * singular. Python errors are never raised here, but for a wrong argument count. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <string.h>

#include "kernels.h"

/* Stack arrays of a run-time length: C99 VLAs, or _alloca where the compiler has none (MSVC),
 * as kernels.c. */
#if defined(_MSC_VER)
#include <malloc.h>
#define STACK(name, count) double *name = (double *)_alloca(sizeof(double) * (size_t)(count))
#else
#define STACK(name, count) double name[count]
#endif

/* The kernels through their exported entry points, read from volatile pointers so that the
 * link-time optimiser never inlines them here: inlined into another caller, a kernel may be
 * contracted into FMAs differently (-ffp-contract=fast) and differ in the last bit from the
 * same call through ctypes (the regressor did), and the Engine's values must not depend on
 * the path that computed them. A call through a pointer costs a nanosecond. */
static void (*volatile trig_into)(const double *, int, double *, double *) = bl_trig_into;
static void (*volatile mass_matrix_into)(const double *, const double *, const double *, double *,
                                         int) = bl_mass_matrix_into;
static void (*volatile bias_into)(const double *, const double *, const double *, const double *,
                                  double *) = bl_bias_into;
static void (*volatile gravity_into)(const double *, const double *, double *) = bl_gravity_into;
static void (*volatile coriolis_into)(const double *, const double *, const double *, const double *, double *,
                                      int) = bl_coriolis_into;
static int (*volatile forward_dynamics_into)(const double *, const double *, const double *, const double *,
                                             double *, double *, double *, double *,
                                             int) = bl_forward_dynamics_into;
static int (*volatile forward_dynamics_generalized_into)(const double *, const double *, const double *,
                                                         const double *, double *, double *, double *,
                                                         double *, int) = bl_forward_dynamics_generalized_into;
static void (*volatile flight_mass_matrix_into)(const double *, const double *, const double *, double *,
                                                int) = bl_flight_mass_matrix_into;
static void (*volatile flight_bias_into)(const double *, const double *, const double *, const double *,
                                         double *) = bl_flight_bias_into;
static int (*volatile impact_map)(const double *, const double *, const double *, double *, double *,
                                  double *) = bl_impact;
static void (*volatile ground_reaction_into)(const double *, const double *, const double *, const double *,
                                             const double *, double *) = bl_ground_reaction_into;
static void (*volatile regressor_into)(const double *, const int64_t *, int, int, const double *,
                                       const double *, const double *, const double *, double *,
                                       int) = bl_regressor_into;
static void (*volatile fd_batch)(const double *, const double *, int, int, const double *, int, const double *,
                                 int, double *, int) = bl_forward_dynamics_batch;
static void (*volatile mm_batch)(const double *, const double *, int, int, double *) = bl_mass_matrix_batch;
static void (*volatile b_batch)(const double *, const double *, int, int, const double *, int, double *,
                                int) = bl_bias_batch;
static void (*volatile imp_batch)(const double *, const double *, int, int, const double *, int, double *, int,
                                  double *, int, double *, int) = bl_impact_batch;

/* The largest link count taken (the stack arrays hold (n + 2)^2 floats): far above any planar
 * biped; a larger P is refused (code 1), and the Engine's validated path then runs it. */
#define MAX_LINKS 64
#define ANY (-1)

/* The buffers one call holds, released together. `bad` is set by the first view that is not
 * what the fast path takes: every later view is then NULL at once, so that a function reads its
 * arguments one after the other and tests `bad` once. */
typedef struct {
    Py_buffer b[8];
    int count;
    int bad;
} views;

static void release(views *vs) {
    for (int i = 0; i < vs->count; i++) PyBuffer_Release(&vs->b[i]);
    vs->count = 0;
}

/* Whether a buffer's items are native float64 (integer: int64). numpy writes "d" (and "l" or
 * "q" for int64, by platform); a byte-order prefix (non-native arrays) is refused. */
static int item_ok(const Py_buffer *v, int integer) {
    const char *f = v->format;
    if (v->itemsize != 8 || f == NULL || f[0] == '\0' || f[1] != '\0') return 0;
    return integer ? (f[0] == 'l' || f[0] == 'q') : f[0] == 'd';
}

static void *refuse(views *vs) {
    vs->bad = 1;
    return NULL;
}

/* The data of `o` as a C-contiguous buffer of `ndim` dimensions, each equal to dims[i] (ANY:
 * any length), writable if asked; NULL (the error cleared, vs->bad set) when it is not one, or
 * when an earlier view was not. */
static void *view(views *vs, PyObject *o, int writable, int integer, int ndim, Py_ssize_t d0, Py_ssize_t d1,
                  Py_ssize_t d2) {
    if (vs->bad || vs->count >= 8) return refuse(vs);
    Py_buffer *v = &vs->b[vs->count];
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(o, v, flags) != 0) {
        PyErr_Clear();
        return refuse(vs);
    }
    vs->count++;
    Py_ssize_t want[3] = {d0, d1, d2};
    if (!item_ok(v, integer) || v->ndim != ndim) return refuse(vs);
    for (int i = 0; i < ndim; i++)
        if (want[i] != ANY && v->shape[i] != want[i]) return refuse(vs);
    return v->buf;
}

/* The first dimension of the last view taken (0 after a refused one). */
static Py_ssize_t last_rows(const views *vs) { return vs->bad ? 0 : vs->b[vs->count - 1].shape[0]; }

static int all_finite(const double *x, Py_ssize_t count) {
    for (Py_ssize_t i = 0; i < count; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* P of the stance leg: Ps is the Engine's tuple of both packed arrays, stance the int 0 or 1
 * (a bool, a float or a numpy integer goes to the validated path). n and k from P's header. */
static const double *packed(views *vs, PyObject *Ps, PyObject *stance, int *n, int *k) {
    if (!PyTuple_CheckExact(Ps) || PyTuple_GET_SIZE(Ps) != 2 || !PyLong_CheckExact(stance)) return refuse(vs);
    long st = PyLong_AsLong(stance);
    if (st != 0 && st != 1) {
        PyErr_Clear();
        return refuse(vs);
    }
    const double *P = view(vs, PyTuple_GET_ITEM(Ps, st), 0, 0, 1, ANY, ANY, ANY);
    if (P == NULL || last_rows(vs) < BL_HEADER) return refuse(vs);
    *n = (int)P[0];
    *k = (int)P[3];
    if (*n < 1 || *n > MAX_LINKS || *k < 0 || *k > *n) return refuse(vs);
    return P;
}

static int nargs(Py_ssize_t got, Py_ssize_t want, const char *name) {
    if (got == want) return 1;
    PyErr_Format(PyExc_TypeError, "%s takes %zd arguments (%zd given)", name, want, got);
    return 0;
}

/* Every function's opening: the argument count, the views, P of the stance leg (arguments 0
 * and 1) with its n links and k inputs. */
#define OPEN(name, want)                                   \
    if (!nargs(na, (want), (name))) return NULL;           \
    views vs = {.count = 0, .bad = 0};                     \
    int n = 0, k = 0;                                      \
    const double *P = packed(&vs, a[0], a[1], &n, &k);     \
    (void)P;                                               \
    (void)k

#define RO 0
#define RW 1
/* Argument i as a float64 vector of len items; OUT a writable one (d1 == 0) or (d0, d1) matrix. */
#define VEC(i, len) view(&vs, a[i], RO, 0, 1, (len), ANY, ANY)
#define OUT(i, d0, d1) view(&vs, a[i], RW, 0, ((d1) == 0 ? 1 : 2), (d0), ((d1) == 0 ? ANY : (d1)), ANY)
/* sin and cos of the n angles th, on the stack as s and c. */
#define TRIG(th)   \
    STACK(s, n);   \
    STACK(c, n);   \
    trig_into((th), n, s, c)
#define DONE(code)                    \
    do {                              \
        release(&vs);                 \
        return PyLong_FromLong(code); \
    } while (0)

/* ---- one state ------------------------------------------------------------------------- */

/* mass_matrix(Ps, stance, theta, D): D(theta) (Tzafestas eq. (7)); flight_mass_matrix(Ps,
 * stance, theta, Da): D_a, (n + 2) square (Tzafestas eq. (15)). */
static PyObject *square(PyObject *const *a, Py_ssize_t na, int flight) {
    OPEN(flight ? "flight_mass_matrix" : "mass_matrix", 4);
    int m = n + (flight ? 2 : 0);
    const double *th = VEC(2, n);
    double *D = OUT(3, m, m);
    if (vs.bad || !all_finite(th, n)) DONE(1);
    TRIG(th);
    (flight ? flight_mass_matrix_into : mass_matrix_into)(P, s, c, D, m);
    DONE(0);
}

static PyObject *mass_matrix(PyObject *self, PyObject *const *a, Py_ssize_t na) { return square(a, na, 0); }

static PyObject *flight_mass_matrix(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    return square(a, na, 1);
}

/* bias(Ps, stance, theta, dtheta, out): h + G (Tzafestas eq. (6), (8), (9)); flight_bias:
 * h_a + G_a, n + 2 of them (Tzafestas eq. (14), (17)). */
static PyObject *bias_of(PyObject *const *a, Py_ssize_t na, int flight) {
    OPEN(flight ? "flight_bias" : "bias", 5);
    const double *th = VEC(2, n);
    const double *dth = VEC(3, n);
    double *out = OUT(4, n + (flight ? 2 : 0), 0);
    if (vs.bad || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    TRIG(th);
    (flight ? flight_bias_into : bias_into)(P, s, c, dth, out);
    DONE(0);
}

static PyObject *bias(PyObject *self, PyObject *const *a, Py_ssize_t na) { return bias_of(a, na, 0); }

static PyObject *flight_bias(PyObject *self, PyObject *const *a, Py_ssize_t na) { return bias_of(a, na, 1); }

/* gravity(Ps, stance, theta, out): G (Tzafestas eq. (9)). */
static PyObject *gravity(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("gravity", 4);
    const double *th = VEC(2, n);
    double *out = OUT(3, n, 0);
    if (vs.bad || !all_finite(th, n)) DONE(1);
    TRIG(th);
    gravity_into(P, s, out);
    DONE(0);
}

/* coriolis(Ps, stance, theta, dtheta, C): C with C dtheta = h. */
static PyObject *coriolis(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("coriolis", 5);
    const double *th = VEC(2, n);
    const double *dth = VEC(3, n);
    double *C = OUT(4, n, n);
    if (vs.bad || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    TRIG(th);
    coriolis_into(P, s, c, dth, C, n);
    DONE(0);
}

/* forward_dynamics(Ps, stance, theta, dtheta, tau, out): theta_ddot (Tzafestas eq. (11));
 * 2 if D is singular. forward_dynamics_generalized: the same with generalized forces (n). */
static PyObject *fd(PyObject *const *a, Py_ssize_t na, int generalized) {
    OPEN(generalized ? "forward_dynamics_generalized" : "forward_dynamics", 6);
    int m = generalized ? n : k;
    const double *th = VEC(2, n);
    const double *dth = VEC(3, n);
    const double *f = VEC(4, m);
    double *out = OUT(5, n, 0);
    if (vs.bad || !all_finite(th, n) || !all_finite(dth, n) || !all_finite(f, m)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    STACK(D, n * n);
    int ok = generalized ? forward_dynamics_generalized_into(P, th, dth, f, out, s, c, D, n)
                         : forward_dynamics_into(P, th, dth, f, out, s, c, D, n);
    DONE(ok ? 0 : 2);
}

static PyObject *forward_dynamics(PyObject *self, PyObject *const *a, Py_ssize_t na) { return fd(a, na, 0); }

static PyObject *forward_dynamics_generalized(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    return fd(a, na, 1);
}

/* impact(Ps, stance, theta, dtheta, dtheta_plus, impulse, base_velocity): the impact map
 * (Tzafestas eq. (18)-(20)); 2 if singular. */
static PyObject *impact(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("impact", 7);
    const double *th = VEC(2, n);
    const double *dth = VEC(3, n);
    double *dtp = OUT(4, n, 0);
    double *imp = OUT(5, 2, 0);
    double *vb = OUT(6, 2, 0);
    if (vs.bad || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    DONE(impact_map(P, th, dth, dtp, imp, vb) ? 0 : 2);
}

/* ground_reaction(Ps, stance, theta, dtheta, ddtheta, out): the stance foot's reaction
 * (Chevallereau eq. (11)-(12)). */
static PyObject *ground_reaction(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("ground_reaction", 6);
    const double *th = VEC(2, n);
    const double *dth = VEC(3, n);
    const double *ddth = VEC(4, n);
    double *out = OUT(5, 2, 0);
    if (vs.bad || !all_finite(th, n) || !all_finite(dth, n) || !all_finite(ddth, n)) DONE(1);
    TRIG(th);
    ground_reaction_into(P, s, c, dth, ddth, out);
    DONE(0);
}

/* regressor(Ps, stance, cols, theta, dtheta, ddtheta, Y): Y p = D ddtheta + h + G (Yang eq.
 * (2), (9)); cols the Engine's int64 (m, 3) columns, Y (n, m). */
static PyObject *regressor(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("regressor", 7);
    const int64_t *cols = view(&vs, a[2], RO, 1, 2, ANY, 3, ANY);
    Py_ssize_t m = last_rows(&vs);
    const double *th = VEC(3, n);
    const double *dth = VEC(4, n);
    const double *ddth = VEC(5, n);
    double *Y = OUT(6, n, m);
    if (vs.bad || m < 1 || m > INT_MAX || !all_finite(th, n) || !all_finite(dth, n) || !all_finite(ddth, n)) DONE(1);
    for (Py_ssize_t j = 0; j < m; j++) /* the kernel indexes with them */
        if (cols[3 * j] < 0 || cols[3 * j] >= n || cols[3 * j + 1] < 0 || cols[3 * j + 1] >= n) DONE(1);
    TRIG(th);
    regressor_into(P, cols, 3, (int)m, s, c, dth, ddth, Y, (int)m);
    DONE(0);
}

/* ---- batches: the GIL released while they run ----------------------------------------- */

/* The rows of a batch's (N, cols) input, all finite; -1 if it is not one. */
static Py_ssize_t batch_in(views *vs, PyObject *o, Py_ssize_t cols, const double **x) {
    *x = view(vs, o, RO, 0, 2, ANY, cols, ANY);
    if (*x == NULL) return -1;
    Py_ssize_t N = last_rows(vs);
    return (N <= INT_MAX && all_finite(*x, N * cols)) ? N : -1;
}

/* forward_dynamics_batch(Ps, stance, theta, dtheta, tau, out): rows of NaN where D is singular. */
static PyObject *forward_dynamics_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("forward_dynamics_batch", 6);
    const double *th, *dth, *tau;
    Py_ssize_t N = batch_in(&vs, a[2], n, &th);
    if (N < 0 || batch_in(&vs, a[3], n, &dth) != N || batch_in(&vs, a[4], k, &tau) != N) DONE(1);
    double *out = OUT(5, N, n);
    if (vs.bad) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    fd_batch(P, th, n, (int)N, dth, n, tau, k, out, n);
    Py_END_ALLOW_THREADS
    DONE(0);
}

/* mass_matrix_batch(Ps, stance, theta, out): out (N, n, n). */
static PyObject *mass_matrix_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("mass_matrix_batch", 4);
    const double *th;
    Py_ssize_t N = batch_in(&vs, a[2], n, &th);
    double *out = N >= 0 ? view(&vs, a[3], RW, 0, 3, N, n, n) : NULL;
    if (out == NULL) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    mm_batch(P, th, n, (int)N, out);
    Py_END_ALLOW_THREADS
    DONE(0);
}

/* bias_batch(Ps, stance, theta, dtheta, out): out (N, n). */
static PyObject *bias_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("bias_batch", 5);
    const double *th, *dth;
    Py_ssize_t N = batch_in(&vs, a[2], n, &th);
    if (N < 0 || batch_in(&vs, a[3], n, &dth) != N) DONE(1);
    double *out = OUT(4, N, n);
    if (vs.bad) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    b_batch(P, th, n, (int)N, dth, n, out, n);
    Py_END_ALLOW_THREADS
    DONE(0);
}

/* impact_batch(Ps, stance, theta, dtheta, dtheta_plus, impulse, base_velocity): rows of NaN
 * where the map is singular. */
static PyObject *impact_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    OPEN("impact_batch", 7);
    const double *th, *dth;
    Py_ssize_t N = batch_in(&vs, a[2], n, &th);
    if (N < 0 || batch_in(&vs, a[3], n, &dth) != N) DONE(1);
    double *dtp = OUT(4, N, n);
    double *imp = OUT(5, N, 2);
    double *vb = OUT(6, N, 2);
    if (vs.bad) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    imp_batch(P, th, n, (int)N, dth, n, dtp, n, imp, 2, vb, 2);
    Py_END_ALLOW_THREADS
    DONE(0);
}

#define FAST(name, doc) {#name, (PyCFunction)(void (*)(void))name, METH_FASTCALL, doc}

static PyMethodDef bl_methods[] = {
    FAST(mass_matrix, "mass_matrix(Ps, stance, theta, D) -> code"),
    FAST(bias, "bias(Ps, stance, theta, dtheta, out) -> code"),
    FAST(gravity, "gravity(Ps, stance, theta, out) -> code"),
    FAST(coriolis, "coriolis(Ps, stance, theta, dtheta, C) -> code"),
    FAST(forward_dynamics, "forward_dynamics(Ps, stance, theta, dtheta, tau, out) -> code"),
    FAST(forward_dynamics_generalized, "forward_dynamics_generalized(Ps, stance, theta, dtheta, force, out) -> code"),
    FAST(flight_mass_matrix, "flight_mass_matrix(Ps, stance, theta, Da) -> code"),
    FAST(flight_bias, "flight_bias(Ps, stance, theta, dtheta, out) -> code"),
    FAST(impact, "impact(Ps, stance, theta, dtheta, dtheta_plus, impulse, base_velocity) -> code"),
    FAST(ground_reaction, "ground_reaction(Ps, stance, theta, dtheta, ddtheta, out) -> code"),
    FAST(regressor, "regressor(Ps, stance, cols, theta, dtheta, ddtheta, Y) -> code"),
    FAST(forward_dynamics_batch, "forward_dynamics_batch(Ps, stance, theta, dtheta, tau, out) -> code"),
    FAST(mass_matrix_batch, "mass_matrix_batch(Ps, stance, theta, out) -> code"),
    FAST(bias_batch, "bias_batch(Ps, stance, theta, dtheta, out) -> code"),
    FAST(impact_batch, "impact_batch(Ps, stance, theta, dtheta, dtheta_plus, impulse, base_velocity) -> code"),
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef bl_module = {
    PyModuleDef_HEAD_INIT, "_ccore_lib",
    "bipedlab's compiled core: the Engine's calls (the buffer protocol; codes 0 done, 1 not the fast "
    "path's arguments, 2 singular); the loop's bl_* functions are loaded with ctypes by bipedlab._ccore.",
    -1, bl_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__ccore_lib(void) { return PyModule_Create(&bl_module); }
