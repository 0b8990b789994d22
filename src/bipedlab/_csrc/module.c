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

/* The buffers one call holds, released together. */
typedef struct {
    Py_buffer b[8];
    int count;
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

/* The data of `o` as a C-contiguous buffer of `ndim` dimensions, each equal to dims[i] (ANY:
 * any length), writable if asked; NULL (the error cleared) when it is not one. */
static void *view(views *vs, PyObject *o, int writable, int integer, int ndim, Py_ssize_t d0, Py_ssize_t d1,
                  Py_ssize_t d2) {
    if (vs->count >= 8) return NULL;
    Py_buffer *v = &vs->b[vs->count];
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(o, v, flags) != 0) {
        PyErr_Clear();
        return NULL;
    }
    vs->count++;
    Py_ssize_t want[3] = {d0, d1, d2};
    if (!item_ok(v, integer) || v->ndim != ndim) return NULL;
    for (int i = 0; i < ndim; i++)
        if (want[i] != ANY && v->shape[i] != want[i]) return NULL;
    return v->buf;
}

static Py_ssize_t rows(views *vs, int i) { return vs->b[i].shape[0]; }

static int all_finite(const double *x, Py_ssize_t count) {
    for (Py_ssize_t i = 0; i < count; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* P of the stance leg: Ps is the Engine's tuple of both packed arrays, stance the int 0 or 1
 * (a bool, a float or a numpy integer goes to the validated path). n and k from P's header. */
static const double *packed(views *vs, PyObject *Ps, PyObject *stance, int *n, int *k) {
    if (!PyTuple_CheckExact(Ps) || PyTuple_GET_SIZE(Ps) != 2 || !PyLong_CheckExact(stance)) return NULL;
    long st = PyLong_AsLong(stance);
    if (st != 0 && st != 1) {
        PyErr_Clear();
        return NULL;
    }
    const double *P = view(vs, PyTuple_GET_ITEM(Ps, st), 0, 0, 1, ANY, ANY, ANY);
    if (P == NULL || vs->b[vs->count - 1].shape[0] < BL_HEADER) return NULL;
    *n = (int)P[0];
    *k = (int)P[3];
    if (*n < 1 || *n > MAX_LINKS || *k < 0 || *k > *n) return NULL;
    return P;
}

static int nargs(Py_ssize_t got, Py_ssize_t want, const char *name) {
    if (got == want) return 1;
    PyErr_Format(PyExc_TypeError, "%s takes %zd arguments (%zd given)", name, want, got);
    return 0;
}

#define RO 0
#define RW 1
#define VEC(i, len) view(&vs, a[i], RO, 0, 1, (len), ANY, ANY)
#define OUT(i, d0, d1) view(&vs, a[i], RW, 0, ((d1) == 0 ? 1 : 2), (d0), ((d1) == 0 ? ANY : (d1)), ANY)
#define DONE(code)            \
    do {                      \
        release(&vs);         \
        return PyLong_FromLong(code); \
    } while (0)

/* ---- one state ------------------------------------------------------------------------- */

/* mass_matrix(Ps, stance, theta, D): D(theta) (Tzafestas eq. (7)). */
static PyObject *mass_matrix(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 4, "mass_matrix")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    double *D = th ? OUT(3, n, n) : NULL;
    if (D == NULL || !all_finite(th, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    mass_matrix_into(P, s, c, D, n);
    DONE(0);
}

/* bias(Ps, stance, theta, dtheta, out): h + G (Tzafestas eq. (6), (8), (9)). */
static PyObject *bias(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 5, "bias")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    const double *dth = th ? VEC(3, n) : NULL;
    double *out = dth ? OUT(4, n, 0) : NULL;
    if (out == NULL || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    bias_into(P, s, c, dth, out);
    DONE(0);
}

/* gravity(Ps, stance, theta, out): G (Tzafestas eq. (9)). */
static PyObject *gravity(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 4, "gravity")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    double *out = th ? OUT(3, n, 0) : NULL;
    if (out == NULL || !all_finite(th, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    gravity_into(P, s, out);
    DONE(0);
}

/* coriolis(Ps, stance, theta, dtheta, C): C with C dtheta = h. */
static PyObject *coriolis(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 5, "coriolis")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    const double *dth = th ? VEC(3, n) : NULL;
    double *C = dth ? OUT(4, n, n) : NULL;
    if (C == NULL || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    coriolis_into(P, s, c, dth, C, n);
    DONE(0);
}

/* forward_dynamics(Ps, stance, theta, dtheta, tau, out): theta_ddot (Tzafestas eq. (11));
 * 2 if D is singular. forward_dynamics_generalized: the same with generalized forces (n). */
static PyObject *fd(PyObject *const *a, Py_ssize_t na, int generalized) {
    if (!nargs(na, 6, generalized ? "forward_dynamics_generalized" : "forward_dynamics")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    int m = generalized ? n : k;
    const double *th = P ? VEC(2, n) : NULL;
    const double *dth = th ? VEC(3, n) : NULL;
    const double *f = dth ? VEC(4, m) : NULL;
    double *out = f ? OUT(5, n, 0) : NULL;
    if (out == NULL || !all_finite(th, n) || !all_finite(dth, n) || !all_finite(f, m)) DONE(1);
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

/* flight_mass_matrix(Ps, stance, theta, Da): D_a (Tzafestas eq. (15)). */
static PyObject *flight_mass_matrix(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 4, "flight_mass_matrix")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    double *Da = th ? OUT(3, n + 2, n + 2) : NULL;
    if (Da == NULL || !all_finite(th, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    flight_mass_matrix_into(P, s, c, Da, n + 2);
    DONE(0);
}

/* flight_bias(Ps, stance, theta, dtheta, out): h_a + G_a (Tzafestas eq. (14), (17)). */
static PyObject *flight_bias(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 5, "flight_bias")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    const double *dth = th ? VEC(3, n) : NULL;
    double *out = dth ? OUT(4, n + 2, 0) : NULL;
    if (out == NULL || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    flight_bias_into(P, s, c, dth, out);
    DONE(0);
}

/* impact(Ps, stance, theta, dtheta, dtheta_plus, impulse, base_velocity): the impact map
 * (Tzafestas eq. (18)-(20)); 2 if singular. */
static PyObject *impact(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 7, "impact")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    const double *dth = th ? VEC(3, n) : NULL;
    double *dtp = dth ? OUT(4, n, 0) : NULL;
    double *imp = dtp ? OUT(5, 2, 0) : NULL;
    double *vb = imp ? OUT(6, 2, 0) : NULL;
    if (vb == NULL || !all_finite(th, n) || !all_finite(dth, n)) DONE(1);
    DONE(impact_map(P, th, dth, dtp, imp, vb) ? 0 : 2);
}

/* ground_reaction(Ps, stance, theta, dtheta, ddtheta, out): the stance foot's reaction
 * (Chevallereau eq. (11)-(12)). */
static PyObject *ground_reaction(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 6, "ground_reaction")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const double *th = P ? VEC(2, n) : NULL;
    const double *dth = th ? VEC(3, n) : NULL;
    const double *ddth = dth ? VEC(4, n) : NULL;
    double *out = ddth ? OUT(5, 2, 0) : NULL;
    if (out == NULL || !all_finite(th, n) || !all_finite(dth, n) || !all_finite(ddth, n)) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    ground_reaction_into(P, s, c, dth, ddth, out);
    DONE(0);
}

/* regressor(Ps, stance, cols, theta, dtheta, ddtheta, Y): Y p = D ddtheta + h + G (Yang eq.
 * (2), (9)); cols the Engine's int64 (m, 3) columns, Y (n, m). */
static PyObject *regressor(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 7, "regressor")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    const int64_t *cols = P ? view(&vs, a[2], RO, 1, 2, ANY, 3, ANY) : NULL;
    Py_ssize_t m = cols ? rows(&vs, vs.count - 1) : 0;
    const double *th = cols ? VEC(3, n) : NULL;
    const double *dth = th ? VEC(4, n) : NULL;
    const double *ddth = dth ? VEC(5, n) : NULL;
    double *Y = ddth ? OUT(6, n, m) : NULL;
    if (Y == NULL || m < 1 || m > INT_MAX || !all_finite(th, n) || !all_finite(dth, n) || !all_finite(ddth, n)) DONE(1);
    for (Py_ssize_t j = 0; j < m; j++) /* the kernel indexes with them */
        if (cols[3 * j] < 0 || cols[3 * j] >= n || cols[3 * j + 1] < 0 || cols[3 * j + 1] >= n) DONE(1);
    STACK(s, n);
    STACK(c, n);
    trig_into(th, n, s, c);
    regressor_into(P, cols, 3, (int)m, s, c, dth, ddth, Y, (int)m);
    DONE(0);
}

/* ---- batches: the GIL released while they run ----------------------------------------- */

/* The rows of a batch's (N, cols) input i, all finite; -1 if it is not one. */
static Py_ssize_t batch_in(views *vs, PyObject *o, Py_ssize_t cols, const double **x) {
    *x = view(vs, o, RO, 0, 2, ANY, cols, ANY);
    if (*x == NULL) return -1;
    Py_ssize_t N = vs->b[vs->count - 1].shape[0];
    return (N <= INT_MAX && all_finite(*x, N * cols)) ? N : -1;
}

/* forward_dynamics_batch(Ps, stance, theta, dtheta, tau, out): rows of NaN where D is singular. */
static PyObject *forward_dynamics_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 6, "forward_dynamics_batch")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *th, *dth, *tau;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    Py_ssize_t N = P ? batch_in(&vs, a[2], n, &th) : -1;
    if (N < 0 || batch_in(&vs, a[3], n, &dth) != N || batch_in(&vs, a[4], k, &tau) != N) DONE(1);
    double *out = OUT(5, N, n);
    if (out == NULL) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    fd_batch(P, th, n, (int)N, dth, n, tau, k, out, n);
    Py_END_ALLOW_THREADS
    DONE(0);
}

/* mass_matrix_batch(Ps, stance, theta, out): out (N, n, n). */
static PyObject *mass_matrix_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 4, "mass_matrix_batch")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *th;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    Py_ssize_t N = P ? batch_in(&vs, a[2], n, &th) : -1;
    double *out = N >= 0 ? view(&vs, a[3], RW, 0, 3, N, n, n) : NULL;
    if (out == NULL) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    mm_batch(P, th, n, (int)N, out);
    Py_END_ALLOW_THREADS
    DONE(0);
}

/* bias_batch(Ps, stance, theta, dtheta, out): out (N, n). */
static PyObject *bias_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 5, "bias_batch")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *th, *dth;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    Py_ssize_t N = P ? batch_in(&vs, a[2], n, &th) : -1;
    if (N < 0 || batch_in(&vs, a[3], n, &dth) != N) DONE(1);
    double *out = OUT(4, N, n);
    if (out == NULL) DONE(1);
    Py_BEGIN_ALLOW_THREADS
    b_batch(P, th, n, (int)N, dth, n, out, n);
    Py_END_ALLOW_THREADS
    DONE(0);
}

/* impact_batch(Ps, stance, theta, dtheta, dtheta_plus, impulse, base_velocity): rows of NaN
 * where the map is singular. */
static PyObject *impact_batch(PyObject *self, PyObject *const *a, Py_ssize_t na) {
    if (!nargs(na, 7, "impact_batch")) return NULL;
    views vs = {.count = 0};
    int n, k;
    const double *th, *dth;
    const double *P = packed(&vs, a[0], a[1], &n, &k);
    Py_ssize_t N = P ? batch_in(&vs, a[2], n, &th) : -1;
    if (N < 0 || batch_in(&vs, a[3], n, &dth) != N) DONE(1);
    double *dtp = OUT(4, N, n);
    double *imp = dtp ? OUT(5, N, 2) : NULL;
    double *vb = imp ? OUT(6, N, 2) : NULL;
    if (vb == NULL) DONE(1);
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
