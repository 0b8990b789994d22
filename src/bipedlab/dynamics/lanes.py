"""Several robots of one structure advanced together, one per SIMD lane (issue 8's batched path).

A sweep integrates many plants that differ only in their parameters. The scalar integrator is
bound by the instruction stream of one robot (stage-interleaving several robots' scalar code
gains nothing: measured in ``benchmarks/lanes.py``); with the robot index innermost the same
arithmetic runs in vector registers, :data:`LANES` robots per instruction. This module is the
plant half of that path: the state derivative (Tzafestas eq. (6)-(10), the generated code of
:mod:`bipedlab.dynamics.lanes_codegen`) and fixed-step RK4 substeps with the torques held,
the same scheme as the simulator's (stage trigonometry by angle addition; the accepted
state's sine and cosine by angle addition from the previous substep's as well, re-anchored
on the vectorisable :func:`sincos` at each call's start and after :data:`MAX_CHAIN` chained
substeps, where the scalar loop re-anchors on libm). The torque terms (E tau, and -g mu of
the gravity row) are formed once per call, since the torques are held. :func:`rk4_record`
also records every substep for the closed loop around it, ``bipedlab.sim._lanes_loop``
(``simulate_batch(..., lanes=True)`` and the sweeps), which replays the scalar loop's
monitors on the record.

Data layout: one float64 buffer per group of :data:`LANES` robots, row-major ``(rows, LANES)``
with the rows of :func:`~bipedlab.dynamics.lanes_codegen.layout` (parameters, state, sin,
cos, tau, derivative, ok flag, force rows). One array for every load and store is what lets
LLVM vectorise without run-time alias checks.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from . import _lanes_generated as gen
from .kernels import SHIFT_MAX
from .lanes_codegen import LANES, SIZES, ZERO_PAIRS, layout, tree_zeros_hold, used_parameters

__all__ = ["LANES", "LaneGroup", "pack"]

_VEC = dict(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})


class LaneGroup:
    """Up to :data:`LANES` robots of one size, packed for the lane kernels.

    Parameters
    ----------
    packed : sequence of ndarray
        The packed coefficient arrays (``model.engine.packed(stance)``) of 1 to
        :data:`LANES` robots with the same numbers of links and inputs. Unused lanes repeat
        the last robot (their results are discarded).

    Raises
    ------
    ValueError
        For no robot, more than :data:`LANES`, mixed sizes, or a size that has no generated
        kernel.
    """

    def __init__(self, packed):
        packed = [np.asarray(P, dtype=float) for P in packed]
        if not 1 <= len(packed) <= LANES:
            raise ValueError(f"packed: 1 to {LANES} robots per lane group, got {len(packed)}")
        sizes = {(int(P[0]), int(P[3])) for P in packed}
        if len(sizes) != 1:
            raise ValueError(f"packed: every robot must have the same (links, inputs), got {sorted(sizes)}")
        (self.n, self.k) = sizes.pop()
        if (self.n, self.k) not in SIZES:
            raise ValueError(f"packed: no lane kernel for {self.n} links and {self.k} inputs; "
                             f"generated sizes: {SIZES}")  # fmt: skip
        for r, P in enumerate(packed):
            if not tree_zeros_hold(P):
                raise ValueError(
                    f"packed[{r}]: the lane kernels assume the biped's identically zero mass-matrix "
                    f"entries M_ij, (i, j) in {ZERO_PAIRS[self.n]} (torso and swing leg); this "
                    "array has nonzero ones: not a layout of bipedlab.dynamics.layout.build"
                )
        self.count = len(packed)
        self.layout = layout(self.n, self.k)
        self.buffer = np.zeros((self.layout["rows"], LANES))
        rows = used_parameters(self.n, self.k)
        for r in range(LANES):
            self.buffer[: len(rows), r] = packed[min(r, self.count - 1)][rows]

    def _set(self, name, values, width):
        v = np.asarray(values, dtype=float)
        if v.shape != (self.count, width):
            raise ValueError(f"{name}: expected shape ({self.count}, {width}), got {v.shape}")
        if not np.isfinite(v).all():
            raise ValueError(f"{name}: every entry must be finite")
        o = self.layout[name]
        self.buffer[o : o + width, : self.count] = v.T
        self.buffer[o : o + width, self.count :] = v[-1][:, None]

    def derivative(self, x, tau):
        """(dx, ok) for states ``x`` (count, 2n) and torques ``tau`` (count, k)."""
        self._set("x", x, 2 * self.n)
        self._set("tau", tau, self.k)
        o = self.layout
        th = self.buffer[o["x"] : o["x"] + self.n]
        self.buffer[o["s"] : o["s"] + self.n] = np.sin(th)
        self.buffer[o["c"] : o["c"] + self.n] = np.cos(th)
        _derivative(self.buffer.reshape(-1), self.n, self.k)
        dx = self.buffer[o["dx"] : o["dx"] + 2 * self.n, : self.count].T.copy()
        return dx, self.buffer[o["ok"], : self.count] == 1.0

    def rk4(self, x, tau, h, steps):
        """Advance every robot ``steps`` RK4 substeps of ``h`` with ``tau`` held.

        Returns
        -------
        (x, ok) : ndarray (count, 2n), ndarray of bool (count,)
            The final states, and False for a robot whose mass matrix stopped being positive
            definite at some stage (its state is then not meaningful).
        """
        if not (isinstance(h, float | int) and math.isfinite(h) and h > 0):
            raise ValueError(f"h must be a positive number, got {h!r}")
        if not isinstance(steps, int | np.integer) or steps < 0:
            raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
        self._set("x", x, 2 * self.n)
        self._set("tau", tau, self.k)
        o = self.layout
        X = self.buffer[o["x"] : o["x"] + 2 * self.n].reshape(-1).copy()
        okf = np.ones(LANES)
        _rk4(self.buffer.reshape(-1), X, float(h), int(steps), self.n, self.k, okf,
             np.empty(record_workspace(self.n)))  # fmt: skip
        return X.reshape(2 * self.n, LANES)[:, : self.count].T.copy(), okf[: self.count] == 1.0


def pack(packed) -> LaneGroup:
    """:class:`LaneGroup` of the given packed arrays."""
    return LaneGroup(packed)


# Cody-Waite split of pi/2 (33 + 33 bits + the rest): q * _PIO2_HI and q * _PIO2_MID are exact
# for |q| < 2^20, so the reduced argument is accurate to an ulp for |x| < SINCOS_MAX.
_PIO2_HI = 1.5707963267341256
_PIO2_MID = 6.077100506303966e-11
_PIO2_LO = 2.0222662487959506e-21
#: Largest |x| the vectorised sine and cosine take; beyond it (or for NaN) libm is called.
SINCOS_MAX = 1.0e5
# Taylor coefficients (-1)^k / (2k+1)! (sine, k = 1..8) and (-1)^k / (2k)! (cosine, k = 2..9):
# on |r| <= pi/4 the first omitted terms are below 1e-19, far under an ulp.
_SIN = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(1, 9))
_COS = tuple((-1) ** k / math.factorial(2 * k) for k in range(2, 10))
_S1, _S2, _S3, _S4, _S5, _S6, _S7, _S8 = _SIN
_C2, _C3, _C4, _C5, _C6, _C7, _C8, _C9 = _COS


@njit(inline="always", **_VEC)
def sincos(x):
    """(sin x, cos x) without branches, so that a loop of them vectorises (libm's does not).

    x = q pi/2 + r with |r| <= pi/4 (Cody-Waite), Taylor polynomials in r, the quadrant chosen
    by selects. Within an ulp or two of libm for |x| <= SINCOS_MAX (tested); the caller
    redoes larger or non-finite arguments with libm.
    """
    q = math.floor(x * (2.0 / math.pi) + 0.5)
    r = ((x - q * _PIO2_HI) - q * _PIO2_MID) - q * _PIO2_LO
    z = r * r
    ps = ((((((_S8 * z + _S7) * z + _S6) * z + _S5) * z + _S4) * z + _S3) * z + _S2) * z + _S1
    sn = r + r * z * ps
    pc = (((((((_C9 * z + _C8) * z + _C7) * z + _C6) * z + _C5) * z + _C4) * z + _C3) * z + _C2)
    hz = 0.5 * z
    w = 1.0 - hz
    cs = w + (((1.0 - w) - hz) + z * z * pc)
    quad = q - 4.0 * math.floor(0.25 * q)  # 0, 1, 2, 3
    s = sn if quad == 0.0 else (cs if quad == 1.0 else (-sn if quad == 2.0 else -cs))
    c = cs if quad == 0.0 else (-sn if quad == 1.0 else (-cs if quad == 2.0 else sn))
    return s, c


# The shift series' coefficients as constants to multiply by. kernels._shifted divides by
# 9! and 8!: without fast-math LLVM keeps a true division, and in vector code vdivpd (about 8
# cycles per 4 lanes on this CPU) made the divider the bottleneck of the stage shifts (two
# divisions per angle and stage: 60 vdivpd per substep of 8 robots against the derivatives'
# 40). Multiplying by the rounded reciprocals changes a term below 5e-18 by an ulp of itself.
_R3, _R5, _R7, _R9 = 1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0, 1.0 / 362880.0
_R4, _R6, _R8 = 1.0 / 24.0, 1.0 / 720.0, 1.0 / 40320.0


@njit(inline="always", **_VEC)
def _shifted(si, ci, d):
    """(sin, cos) of theta + d from si, ci of theta for |d| <= SHIFT_MAX: kernels._shifted's
    series (sin d to d^9, the versine to d^8), multiplying where it divides."""
    d2 = d * d
    sn = d * (1.0 - d2 * (_R3 - d2 * (_R5 - d2 * (_R7 - d2 * _R9))))
    vs = d2 * (0.5 - d2 * (_R4 - d2 * (_R6 - d2 * _R8)))
    return si + (ci * sn - si * vs), ci - (si * sn + ci * vs)


@njit(inline="always", **_VEC)
def _sincos_rows(x, s, c, count):
    """s, c = sin, cos of x[:count] (:func:`sincos`, libm beyond SINCOS_MAX)."""
    for j in range(count):
        s[j], c[j] = sincos(x[j])
    for j in range(count):
        if not abs(x[j]) <= SINCOS_MAX:
            s[j] = math.sin(x[j])
            c[j] = math.cos(x[j])


@njit(**_VEC)
def sincos_into(x, s, c):
    """s, c = sin x, cos x elementwise with :func:`sincos` (libm beyond SINCOS_MAX)."""
    _sincos_rows(x, s, c, x.shape[0])


@njit(**_VEC)
def _forces(B, n, k):
    """B's force rows (E tau, -g mu) for its parameters and torques: once per held torque."""
    if n == 5 and k == 4:
        gen.forces_5_4(B)
    else:
        gen.forces_3_3(B)


@njit(**_VEC)
def _derivative_held(B, n, k):
    """The derivative at B's state, its force rows already written (:func:`_forces`)."""
    if n == 5 and k == 4:
        gen.derivative_5_4(B)
    else:
        gen.derivative_3_3(B)


@njit(**_VEC)
def _derivative(B, n, k):
    """The derivative at B's state and torques."""
    _forces(B, n, k)
    _derivative_held(B, n, k)


@njit(inline="always", **_VEC)
def _stage_trig(B, S0, C0, Kd, a, ox, os_, oc, n):
    """sin, cos of x + a k from those of x (kernels._shift_trig), written into B's rows.

    The series branch runs for every lane (vectorised); the rare lane whose step exceeds
    ``SHIFT_MAX`` is then redone with libm on the stage state, as the scalar kernel does.
    """
    L = LANES
    big = 0  # an integer count: a float max() reduction would keep the loop scalar
    for j in range(n * L):
        d = a * Kd[j]
        B[os_ * L + j], B[oc * L + j] = _shifted(S0[j], C0[j], d)
        big += 0 if abs(d) <= SHIFT_MAX else 1
    if big:  # rare (a fast link) or NaN: libm where the series does not hold
        for j in range(n * L):
            d = a * Kd[j]
            if not abs(d) <= SHIFT_MAX:
                t = B[ox * L + j]
                B[os_ * L + j] = math.sin(t)
                B[oc * L + j] = math.cos(t)


@njit(inline="always", **_VEC)
def _stage(B, X, Kout, okf, c, ox, odx, ook, n, k):
    """Kout = derivative at B's state; B's state = X + c Kout for the next stage; ok tracked."""
    L = LANES
    m = 2 * n
    _derivative_held(B, n, k)
    for r in range(L):
        okf[r] = min(okf[r], B[ook * L + r])
    for j in range(m * L):
        v = B[odx * L + j]
        Kout[j] = v
        B[ox * L + j] = X[j] + c * v


@njit(inline="always", **_VEC)
def _rows(n, k):
    """Rows of the state, sin, cos, derivative and ok flag: lanes_codegen.layout as constants.

    Computed here from the constant sizes (not read from an array) so that LLVM sees constant
    offsets and can prove the loops' loads and stores independent, which vectorisation needs.
    The last is the number of rows.
    """
    ox = 1 + 3 * n + n * (n + 1) // 2 + n * k
    os_ = ox + 2 * n
    oc = os_ + n
    odx = oc + n + k
    return ox, os_, oc, odx, odx + 2 * n, odx + 4 * n + 1


@njit(inline="always", **_VEC)
def _substep(B, X, S0, C0, k1, k2, k3, k4, okf, h, n, k):
    """One classical RK4 substep of every lane, X in place (sim._core._rk4's scheme).

    S0, C0 hold the sines and cosines of X's angles, B's force rows those of its torques
    (:func:`_forces`); k1's second half is left holding the stage-1 accelerations (what the
    simulator's contact monitor reads).
    """
    L = LANES
    m = 2 * n
    ox, os_, oc, odx, ook, _ = _rows(n, k)
    a = 0.5 * h
    for j in range(m * L):
        B[ox * L + j] = X[j]
    for j in range(n * L):
        B[os_ * L + j] = S0[j]
        B[oc * L + j] = C0[j]
    _stage(B, X, k1, okf, a, ox, odx, ook, n, k)
    _stage_trig(B, S0, C0, k1, a, ox, os_, oc, n)
    _stage(B, X, k2, okf, a, ox, odx, ook, n, k)
    _stage_trig(B, S0, C0, k2, a, ox, os_, oc, n)
    _stage(B, X, k3, okf, h, ox, odx, ook, n, k)
    _stage_trig(B, S0, C0, k3, h, ox, os_, oc, n)
    _derivative_held(B, n, k)
    for r in range(L):
        okf[r] = min(okf[r], B[ook * L + r])
    for j in range(m * L):
        k4[j] = B[odx * L + j]
        X[j] = X[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


#: Accepted states whose sines and cosines are chained by angle addition (:func:`_accept_trig`)
#: before :func:`sincos` re-anchors them; the chain also restarts at every call. Each chained
#: substep adds about an ulp (tested); the lane loop's calls are 4 substeps, one chain each.
MAX_CHAIN = 4


@njit(inline="always", **_VEC)
def _accept_trig(X, Xo, S0, C0, count):
    """S0, C0 = sin, cos of X[:count] from those of Xo[:count] (the substep's start) by angle
    addition with d = X - Xo, as the scalar loop does (``sim._core``, ``MAX_CHAIN``): the
    series for every lane (vectorised), then libm for a lane with |d| > SHIFT_MAX or NaN."""
    big = 0  # an integer count: a float max() reduction would keep the loop scalar
    for j in range(count):
        d = X[j] - Xo[j]
        S0[j], C0[j] = _shifted(S0[j], C0[j], d)
        big += 0 if abs(d) <= SHIFT_MAX else 1
    if big:
        for j in range(count):
            d = X[j] - Xo[j]
            if not abs(d) <= SHIFT_MAX:
                S0[j] = math.sin(X[j])
                C0[j] = math.cos(X[j])


@njit(inline="always", **_VEC)
def _trig_of(X, Xo, S0, C0, chained, count):
    """S0, C0 for X, the accepted state: chained from Xo's while ``chained`` < MAX_CHAIN, else
    (and at chained = -1, a call's start) :func:`sincos`. Returns the new chain length."""
    if 0 <= chained < MAX_CHAIN:
        _accept_trig(X, Xo, S0, C0, count)
        return chained + 1
    _sincos_rows(X, S0, C0, count)
    return 0


@njit(inline="always", **_VEC)
def _keep_angles(X, Xo, count):
    for j in range(count):
        Xo[j] = X[j]


@njit(**_VEC)
def _substep_block(B, X, Wk, okf, h, n, k):
    """:func:`_substep` on the workspace Wk (:func:`_split`), compiled once per size and called
    from both :func:`_rk4` and :func:`rk4_record` (docs/decisions.md D68): inlined, each
    typed, lowered and optimised the same body again. Wk is split here, so that its rows are
    still one array to LLVM; the flags are stated (``_VEC``), as its callers'.
    """
    k1, k2, k3, k4, S0, C0, _, _ = _split(Wk, n)
    _substep(B, X, S0, C0, k1, k2, k3, k4, okf, h, n, k)


@njit(inline="always", **_VEC)
def _rk4_sized(B, X, h, steps, okf, Wk, n, k):
    _, _, _, _, S0, C0, _, Xo = _split(Wk, n)
    _forces(B, n, k)
    chained = -1
    for _ in range(steps):
        chained = _trig_of(X, Xo, S0, C0, chained, n * LANES)
        _keep_angles(X, Xo, n * LANES)
        _substep_block(B, X, Wk, okf, h, n, k)


@njit(**_VEC)
def record_workspace(n):
    """Floats of the substeps' workspace (:func:`_split`; ``Wk`` of :func:`rk4_record`)."""
    return (11 * n + 1) * LANES


@njit(**_VEC)
def record_buffers(n, steps):
    """Fresh (Rx, Ra, Rs, Rc, Rok, Wk) for :func:`rk4_record` of ``steps`` substeps of n-link
    robots: the record's rows (see there) and the substeps' workspace, flat float64."""
    L = LANES
    return (
        np.empty((steps + 1) * 2 * n * L),
        np.empty(steps * n * L),
        np.empty((steps + 1) * n * L),
        np.empty((steps + 1) * n * L),
        np.empty(steps * L),
        np.empty(record_workspace(n)),
    )


@njit(inline="always", **_VEC)
def _split(Wk, n):
    """The stage vectors k1..k4, the sines and cosines, the ok flags and the substep start's
    angles, as slices of one workspace at constant offsets: LLVM can prove them disjoint (one
    array, see D15)."""
    L = LANES
    m = 2 * n
    e = 4 * m * L + 2 * n * L
    return (
        Wk[: m * L],
        Wk[m * L : 2 * m * L],
        Wk[2 * m * L : 3 * m * L],
        Wk[3 * m * L : 4 * m * L],
        Wk[4 * m * L : 4 * m * L + n * L],
        Wk[4 * m * L + n * L : e],
        Wk[e : e + L],
        Wk[e + L : e + L + n * L],
    )


@njit(inline="always", **_VEC)
def _record_sized(B, X, h, steps, Rx, Ra, Rs, Rc, Rok, Wk, n, k):
    L = LANES
    m = 2 * n
    k1, _, _, _, S0, C0, okf, Xo = _split(Wk, n)
    _forces(B, n, k)
    chained = -1
    for st in range(steps + 1):
        chained = _trig_of(X, Xo, S0, C0, chained, n * L)
        _keep_angles(X, Xo, n * L)
        for j in range(m * L):
            Rx[st * m * L + j] = X[j]
        for j in range(n * L):
            Rs[st * n * L + j] = S0[j]
            Rc[st * n * L + j] = C0[j]
        if st == steps:
            break
        for r in range(L):
            okf[r] = 1.0
        _substep_block(B, X, Wk, okf, h, n, k)
        for j in range(n * L):
            Ra[st * n * L + j] = k1[n * L + j]
        for r in range(L):
            Rok[st * L + r] = okf[r]


@njit(_nrt=False, **_VEC)
def rk4_record(B, X, h, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk):
    """``steps`` RK4 substeps of every lane (the scheme of :func:`_rk4`), X in place, with a
    record of each substep for the closed loop's monitors (``bipedlab.sim._lanes_loop``).

    For st = 0..steps, ``Rx[st]`` (2n rows of LANES, flat) gets the state at the start of
    substep st (st = steps: the final state) and ``Rs[st]``, ``Rc[st]`` (n rows) the sines and
    cosines of its angles (:func:`sincos` at st = 0, then chained by angle addition, re-anchored
    after :data:`MAX_CHAIN` chained substeps: within (MAX_CHAIN + 2) 2^-53 of libm, and
    MAX_CHAIN + 2 ulps where the value exceeds 1/4, tested); for
    st < steps, ``Ra[st]`` (n rows) the stage-1 accelerations of
    substep st and ``Rok[st]`` (LANES) 1.0 where every stage of substep st had a positive
    definite mass matrix, else 0.0. (n, k) is one of the generated sizes; ``Wk``
    (:func:`record_workspace` floats) is scratch: nothing is allocated.
    """
    if n == 5 and k == 4:
        _record_sized(B, X, h, steps, Rx, Ra, Rs, Rc, Rok, Wk, 5, 4)
    else:
        _record_sized(B, X, h, steps, Rx, Ra, Rs, Rc, Rok, Wk, 3, 3)


@njit(_nrt=False, **_VEC)
def _rk4(B, X, h, steps, n, k, okf, Wk):
    """``steps`` classical RK4 substeps of every lane (sim._core._rk4's scheme), X in place;
    okf (LANES, ones on entry) ends 0.0 where a mass matrix was not positive definite.

    Constant sizes for the generated models, so that every loop has a constant trip count
    and every row a constant offset. The workspace ``Wk`` (:func:`record_workspace` floats) is
    the caller's: allocated here (NRT), the same substeps ran ~45 % slower (measured).
    """
    if n == 5 and k == 4:
        _rk4_sized(B, X, h, steps, okf, Wk, 5, 4)
    else:
        _rk4_sized(B, X, h, steps, okf, Wk, 3, 3)


@njit(inline="always", **_VEC)
def _forward_rows(P, rows, theta, dtheta, tau, out, n, k):
    """theta_ddot of N states of one model, :data:`LANES` states per derivative call.

    The states are gathered from their rows straight into the lane buffer (transposing the
    arrays first costs more than the gather: measured).
    """
    L = LANES
    ox, os_, oc, odx, ook, nrows = _rows(n, k)
    B = np.empty(nrows * L)
    for q in range(rows.shape[0]):  # the parameters, the same in every lane
        v = P[rows[q]]
        for r in range(L):
            B[q * L + r] = v
    N = theta.shape[0]
    th = np.empty(n * L)
    for start in range(0, N, L):
        for r in range(L):
            j = min(start + r, N - 1)  # the tail repeats the last state
            for i in range(n):
                th[i * L + r] = theta[j, i]
                B[(ox + n + i) * L + r] = dtheta[j, i]
            for i in range(k):
                B[(oc + n + i) * L + r] = tau[j, i]
        for i in range(n * L):
            B[ox * L + i] = th[i]
        sincos_into(th, B[os_ * L : (os_ + n) * L], B[oc * L : (oc + n) * L])
        _derivative(B, n, k)
        for r in range(min(L, N - start)):
            good = B[ook * L + r] == 1.0
            for i in range(n):
                out[start + r, i] = B[(odx + n + i) * L + r] if good else np.nan


@njit(**_VEC)
def _forward_many(P, rows, theta, dtheta, tau, out):
    n = int(P[0])
    k = int(P[3])
    if n == 5 and k == 4:
        _forward_rows(P, rows, theta, dtheta, tau, out, 5, 4)
    else:
        _forward_rows(P, rows, theta, dtheta, tau, out, 3, 3)


def forward_dynamics_many(P, theta, dtheta, tau):
    """theta_ddot of one model at N states (rows), in lanes; NaN rows where D is singular.

    The lane counterpart of ``kernels.forward_dynamics_batch`` (the same equations, Tzafestas
    eq. (6)-(10), to rounding), for the generated sizes.

    Parameters
    ----------
    P : ndarray
        The model's packed coefficients (``engine.packed(stance)``).
    theta, dtheta : ndarray, shape (N, n)
    tau : ndarray, shape (N, k)
    """
    P = np.asarray(P, dtype=float)
    n, k = int(P[0]), int(P[3])
    if (n, k) not in SIZES:
        raise ValueError(f"P: no lane kernel for {n} links and {k} inputs; generated sizes: {SIZES}")
    if not tree_zeros_hold(P):
        raise ValueError(
            f"P: the lane kernels assume the biped's identically zero mass-matrix entries M_ij, "
            f"(i, j) in {ZERO_PAIRS[n]}; this array has nonzero ones"
        )
    theta, dtheta, tau = (np.ascontiguousarray(a, dtype=float) for a in (theta, dtheta, tau))
    for name, a, w in (("theta", theta, n), ("dtheta", dtheta, n), ("tau", tau, k)):
        if a.ndim != 2 or a.shape[1] != w or a.shape[0] != theta.shape[0]:
            raise ValueError(f"{name}: expected shape ({theta.shape[0]}, {w}), got {a.shape}")
    out = np.empty((theta.shape[0], n))
    if theta.shape[0]:
        _forward_many(P, np.array(used_parameters(n, k), dtype=np.int64), theta, dtheta, tau, out)
    return out
