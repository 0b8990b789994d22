"""Reference signals q_d(t) for the actuated joints, as piecewise polynomials per step.

A reference is evaluated at the time since the current step began, so the same signal is fed
at every step (Tzafestas §4.1 (ii)); a table per step index allows a distinct starting step
(Fig. 8). Before the first knot and after the last, the signal holds its end value with zero
rates (§4.1 (iii): the references are held constant just before touchdown).

The compiled evaluator :func:`reference_eval` reads the packed array of
:meth:`StepReference.packed`; the Python objects validate and document.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validation as check
from .._jit import njit

__all__ = ["PiecewisePolynomial", "StepReference", "LandingFeedback", "hold"]


@dataclass(frozen=True)
class PiecewisePolynomial:
    """q_d(t) = sum_k c[i, j, k] (t - knots[i])^k on [knots[i], knots[i+1]).

    Parameters
    ----------
    knots : array, shape (m + 1,)
        Strictly increasing times (s) since the step began.
    coefficients : array, shape (m, n_joints, degree + 1)
        Ascending powers of the local time.
    """

    knots: np.ndarray
    coefficients: np.ndarray

    def __post_init__(self):
        k = np.ascontiguousarray(self.knots, dtype=float)
        c = np.ascontiguousarray(self.coefficients, dtype=float)
        if k.ndim != 1 or k.size < 2:
            raise ValueError(f"reference knots must be a 1-D array of >= 2 times, got shape {k.shape}")
        if not np.isfinite(k).all() or np.any(np.diff(k) <= 0):
            raise ValueError(f"reference knots must be finite and strictly increasing, got {k.tolist()}")
        if c.ndim != 3 or c.shape[0] != k.size - 1:
            raise ValueError(
                f"reference coefficients must have shape ({k.size - 1}, n_joints, degree + 1), got {c.shape}"
            )
        if not np.isfinite(c).all():
            raise ValueError("reference coefficients must be finite")
        object.__setattr__(self, "knots", k)
        object.__setattr__(self, "coefficients", c)

    @property
    def n_joints(self) -> int:
        """Number of reference signals (one per actuated joint or output)."""
        return self.coefficients.shape[1]

    @property
    def degree(self) -> int:
        """Polynomial degree of the pieces."""
        return self.coefficients.shape[2] - 1

    @property
    def duration(self) -> float:
        """Time of the last knot (s): the reference is held constant after it."""
        return float(self.knots[-1])

    @classmethod
    def hermite(cls, knots, values, rates, accelerations=None) -> PiecewisePolynomial:
        """Quintic (or cubic without accelerations) Hermite interpolation through knot data.

        ``values``, ``rates``, ``accelerations``: arrays of shape (m + 1, n_joints).
        """
        t = np.asarray(knots, dtype=float)
        q = np.atleast_2d(np.asarray(values, dtype=float))
        v = np.atleast_2d(np.asarray(rates, dtype=float))
        a = None if accelerations is None else np.atleast_2d(np.asarray(accelerations, dtype=float))
        if q.shape[0] != t.size or v.shape != q.shape or (a is not None and a.shape != q.shape):
            raise ValueError(
                f"hermite: values, rates (and accelerations) need shape ({t.size}, n_joints), got "
                f"{q.shape}, {v.shape}" + ("" if a is None else f", {a.shape}")
            )
        m, nj = t.size - 1, q.shape[1]
        deg = 3 if a is None else 5
        # Every piece's conditions (rows: the value, rate (and acceleration) at its start, then at its
        # end) solved in one stacked call, each piece's matrix entries made by the scalar operations of
        # the per-piece loop this replaced, and each system solved by the same LAPACK call (numpy's
        # stacked solve loops over them): the same coefficients, bit for bit, with one call's overhead
        # instead of m (D107 (refusespeed): a third of a candidate step's build).
        A = np.zeros((m, deg + 1, deg + 1))
        A[:, 0, 0] = A[:, 1, 1] = 1.0
        if a is None:
            for i in range(m):
                h = t[i + 1] - t[i]
                A[i, 2] = (1, h, h**2, h**3)
                A[i, 3] = (0, 1, 2 * h, 3 * h**2)
            rhs = np.stack([q[:-1], v[:-1], q[1:], v[1:]], axis=1)
        else:
            A[:, 2, 2] = 2.0
            for i in range(m):
                h = t[i + 1] - t[i]
                A[i, 3] = (1, h, h**2, h**3, h**4, h**5)
                A[i, 4] = (0, 1, 2 * h, 3 * h**2, 4 * h**3, 5 * h**4)
                A[i, 5] = (0, 0, 2, 6 * h, 12 * h**2, 20 * h**3)
            rhs = np.stack([q[:-1], v[:-1], a[:-1], q[1:], v[1:], a[1:]], axis=1)
        C = np.linalg.solve(A, rhs).transpose(0, 2, 1) if m else np.zeros((0, nj, deg + 1))
        return cls(t, C)

    def __call__(self, t):
        """(q_d, dq_d, ddq_d) at time ``t`` since the step began."""
        out = np.empty((3, self.n_joints))
        reference_eval(StepReference((self,)).packed(), float(t), 0, out[0], out[1], out[2])
        return out[0], out[1], out[2]


def hold(values) -> PiecewisePolynomial:
    """A constant reference (a posture to hold)."""
    q = np.atleast_1d(np.asarray(values, dtype=float))
    c = np.zeros((1, q.size, 1))
    c[0, :, 0] = q
    return PiecewisePolynomial(np.array([0.0, 1.0]), c)


@dataclass(frozen=True)
class LandingFeedback:
    """Landing-point feedback on a uniform staircase: each step's table chosen by where the foot stands.

    Tzafestas et al. (1996, §4.3) climb stairs "provided [the biped] has the means to measure
    the height difference h each time"; here the step also measures where on its tread the new
    stance foot stands, u (m from the tread's back edge, its riser; the foothold's distance), and
    the steps from ``first`` on use the grid tables (``n_grid`` of them, designed for the
    offsets ``u_lo + i du``), blended linearly at u: a step designed for offset u puts the next
    foot back at the design's u* (:mod:`bipedlab.gaits.landing`).

    Attributes
    ----------
    first : int
        Index of the first grid table (the tables before it serve their step index as usual).
    n_grid : int
        Grid tables, ``tables[first : first + n_grid]``.
    u_lo, du : float
        Offset (m) of the first grid table and the grid's spacing.
    edge, tread : float
        x of a tread's back edge (m) and the tread (m): u = (x - edge) mod tread.
    u_nominal : float
        The offset a reference evaluated without a foot position (NaN) is read at.
    """

    first: int
    n_grid: int
    u_lo: float
    du: float
    edge: float
    tread: float
    u_nominal: float

    def __post_init__(self):
        if int(self.first) != self.first or self.first < 0:
            raise ValueError(f"landing feedback's first table must be an index >= 0, got {self.first!r}")
        if int(self.n_grid) != self.n_grid or self.n_grid < 2:
            raise ValueError(f"landing feedback's n_grid must be an integer >= 2, got {self.n_grid!r}")
        for name in ("u_lo", "edge", "u_nominal"):
            check.finite(f"landing feedback's {name}", getattr(self, name))
        check.positive("landing feedback's du", self.du)
        check.positive("landing feedback's tread", self.tread)

    def packed(self) -> np.ndarray:
        return np.array([self.first, self.n_grid, self.u_lo, self.du, self.edge, self.tread, self.u_nominal],
                        dtype=float)  # fmt: skip

    def offsets(self) -> np.ndarray:
        """The grid tables' offsets u (m)."""
        return self.u_lo + self.du * np.arange(self.n_grid)


@dataclass(frozen=True)
class StepReference:
    """One table per step index; the last table serves every later step.

    ``StepReference((start, steady))`` feeds ``start`` at step 0 and ``steady`` afterwards.
    With ``landing`` (:class:`LandingFeedback`) the steps from ``landing.first`` on blend the
    grid tables at the stance foot's measured place on its tread (:func:`reference_eval_at`).
    """

    tables: tuple
    landing: LandingFeedback | None = None

    def __post_init__(self):
        tables = tuple(self.tables)
        if not tables or not all(isinstance(t, PiecewisePolynomial) for t in tables):
            raise ValueError("StepReference needs one or more PiecewisePolynomial tables")
        if len({t.n_joints for t in tables}) != 1:
            raise ValueError("every table of a StepReference must have the same number of joints")
        lf = self.landing
        if lf is not None:
            if not isinstance(lf, LandingFeedback):
                raise ValueError(f"landing must be a LandingFeedback, got {type(lf).__name__}")
            if lf.first + lf.n_grid != len(tables):
                raise ValueError(f"landing feedback's grid (tables {lf.first} to {lf.first + lf.n_grid - 1}) "
                                 f"must end at the last of the {len(tables)} tables")  # fmt: skip
        object.__setattr__(self, "tables", tables)

    @property
    def n_joints(self) -> int:
        """Number of reference signals (one per actuated joint or output)."""
        return self.tables[0].n_joints

    def packed(self) -> np.ndarray:
        """[n_tables, n_joints, degree, max_pieces, then per table: n_pieces, knots, coefficients].

        With landing feedback, n_tables is negated and :meth:`LandingFeedback.packed` follows the tables.
        """
        nj = self.n_joints
        deg = max(t.degree for t in self.tables)
        mp = max(t.knots.size - 1 for t in self.tables)
        stride = 1 + (mp + 1) + mp * nj * (deg + 1)
        extra = 0 if self.landing is None else 7
        out = np.zeros(4 + stride * len(self.tables) + extra)
        out[:4] = (len(self.tables), nj, deg, mp)
        for k, t in enumerate(self.tables):
            base = 4 + k * stride
            m = t.knots.size - 1
            out[base] = m
            out[base + 1 : base + 2 + m] = t.knots
            out[base + 2 + m : base + 2 + mp] = t.knots[-1]
            c = np.zeros((mp, nj, deg + 1))
            c[:m, :, : t.degree + 1] = t.coefficients
            out[base + 2 + mp : base + stride] = c.ravel()
        if self.landing is not None:
            out[0] = -len(self.tables)
            out[-extra:] = self.landing.packed()
        return out


def as_reference(ref, n_joints: int) -> StepReference:
    """Accept a PiecewisePolynomial, a StepReference or a posture; check the joint count."""
    if isinstance(ref, PiecewisePolynomial):
        ref = StepReference((ref,))
    elif not isinstance(ref, StepReference):
        ref = StepReference((hold(check.vector("reference", ref, n_joints)),))
    if ref.n_joints != n_joints:
        raise ValueError(f"reference has {ref.n_joints} joints, the controller drives {n_joints}")
    return ref


@njit(cache=True, nogil=True, _nrt=False, inline="always")
def _piece(rp, base, mp, t):
    """(piece i, local time tau, held) of the table at ``base`` at time t (bisection)."""
    m = int(rp[base])
    kn = base + 1  # knots at rp[kn : kn + m + 1]
    # Outside [knots[0], knots[m]] the end values are held with zero rates; on the closed
    # interval the polynomial's own derivatives apply (so a step starts with its rates).
    hold_end = t > rp[kn + m]
    hold_start = t < rp[kn]
    if hold_end:
        i = m - 1
        tau = rp[kn + m] - rp[kn + m - 1]
    elif hold_start:
        i = 0
        tau = 0.0
    else:
        lo = 0
        hi = m - 1
        while lo < hi:  # largest i with knots[i] <= t
            mid = (lo + hi + 1) // 2
            if rp[kn + mid] <= t:
                lo = mid
            else:
                hi = mid - 1
        i = lo
        tau = t - rp[kn + i]
    return i, tau, hold_end or hold_start


@njit(cache=True, nogil=True, _nrt=False, inline="always")
def _horner(rp, off, deg, tau):
    """Value and first two derivatives of sum_p rp[off + p] tau^p."""
    v = 0.0
    d1 = 0.0
    d2 = 0.0
    for p in range(deg, -1, -1):  # Horner for the value and both derivatives
        d2 = d2 * tau + 2.0 * d1
        d1 = d1 * tau + v
        v = v * tau + rp[off + p]
    return v, d1, d2


@njit(cache=True, nogil=True, _nrt=False)
def reference_eval(rp, t, step, q, dq, ddq):
    """q_d, dq_d, ddq_d of a packed StepReference at time t since the step began.

    Allocation-free (compiled without reference counting); the piece is found by bisection.
    A reference with landing feedback is evaluated at its nominal offset
    (:func:`reference_eval_at` with x = NaN).
    """
    reference_eval_at(rp, t, step, math.nan, q, dq, ddq)


@njit(cache=True, nogil=True, _nrt=False)
def reference_eval_at(rp, t, step, x, q, dq, ddq):
    """:func:`reference_eval` with the stance foot at x (m): the landing feedback's measurement.

    A plain reference (rp[0] > 0) ignores x. With landing feedback (rp[0] = -number of tables,
    :class:`LandingFeedback`), steps from ``first`` on blend the two grid tables whose offsets
    bracket u, the stance foot's place on its tread (x less the tread's back edge, modulo the
    tread), linearly; u outside the grid takes the end table, a NaN x the nominal offset.
    """
    n_tables = int(rp[0])
    feedback = n_tables < 0
    if feedback:
        n_tables = -n_tables
    nj = int(rp[1])
    deg = int(rp[2])
    mp = int(rp[3])
    stride = 1 + (mp + 1) + mp * nj * (deg + 1)
    k = step if step < n_tables else n_tables - 1
    k2 = k
    a = 0.0
    if feedback:
        fb = 4 + n_tables * stride  # [first, n_grid, u_lo, du, edge, tread, u_nominal]
        first = int(rp[fb])
        if step >= first:
            n_grid = int(rp[fb + 1])
            u = rp[fb + 6]
            if x == x:  # not NaN
                u = x - rp[fb + 4]
                u -= math.floor(u / rp[fb + 5]) * rp[fb + 5]
            s = (u - rp[fb + 2]) / rp[fb + 3]
            if s <= 0.0:
                k = first
                k2 = first
            elif s >= n_grid - 1:
                k = first + n_grid - 1
                k2 = k
            else:
                i = int(math.floor(s))
                a = s - i
                k = first + i
                k2 = k + 1
    base = 4 + k * stride
    i, tau, held = _piece(rp, base, mp, t)
    coef = base + 2 + mp
    if k2 == k:
        for j in range(nj):
            v, d1, d2 = _horner(rp, coef + (i * nj + j) * (deg + 1), deg, tau)
            q[j] = v
            dq[j] = 0.0 if held else d1
            ddq[j] = 0.0 if held else d2
        return
    base2 = 4 + k2 * stride
    i2, tau2, held2 = _piece(rp, base2, mp, t)
    coef2 = base2 + 2 + mp
    for j in range(nj):
        v, d1, d2 = _horner(rp, coef + (i * nj + j) * (deg + 1), deg, tau)
        w, e1, e2 = _horner(rp, coef2 + (i2 * nj + j) * (deg + 1), deg, tau2)
        if held:
            d1 = 0.0
            d2 = 0.0
        if held2:
            e1 = 0.0
            e2 = 0.0
        q[j] = (1.0 - a) * v + a * w
        dq[j] = (1.0 - a) * d1 + a * e1
        ddq[j] = (1.0 - a) * d2 + a * e2
