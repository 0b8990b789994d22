"""The dynamics engine: validated Python entry points over the compiled kernels.

One :class:`Engine` serves one model. It derives the coefficient arrays of both stance
choices (physical leg 0 or 1 in support) once, checks every input at the boundary and calls
the kernels of :mod:`bipedlab.dynamics.kernels`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np

from .. import _ccore
from .. import _validation as check
from .._jit import njit
from . import kernels
from .layout import Layout, build

__all__ = ["Engine", "ImpactResult"]


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of the impact map at touchdown (Tzafestas eq. (18)-(20); Chevallereau (15)-(20)).

    Attributes
    ----------
    dtheta : ndarray, shape (n,)
        Post-impact link rates, same labelling as before the impact (legs not exchanged).
    impulse : ndarray, shape (2,)
        Ground impulse (x, y) on the impacting (swing) foot, N s.
    stance_foot_velocity : ndarray, shape (2,)
        Velocity of the old stance foot just after impact; it must lift off (y > 0).
    swing_foot_velocity : ndarray, shape (2,)
        Velocity of the impacting foot just before impact.
    """

    dtheta: np.ndarray
    impulse: np.ndarray
    stance_foot_velocity: np.ndarray
    swing_foot_velocity: np.ndarray

    def admissible(self, mu: float | None = 0.66) -> bool:
        """Chevallereau eq. (20): impulse upward and in the friction cone, trailing foot lifts off."""
        return bool(np.all(self.margins(mu) > 0.0))

    def margins(self, mu: float | None = 0.66) -> np.ndarray:
        """The three margins of Chevallereau eq. (20), positive when satisfied.

        ``[Ix + mu Iy, -Ix + mu Iy, vy_trailing]``; with ``mu=None`` (infinite friction) the
        first two become ``[Iy, Iy]``.
        """
        ix, iy = self.impulse
        if mu is None:
            cone = [iy, iy]
        else:
            cone = [ix + mu * iy, -ix + mu * iy]
        return np.array(cone + [self.stance_foot_velocity[1]])


class Engine:
    """Equations of one model, derived from its description (see :mod:`.layout`)."""

    def __init__(self, model):
        self.model = model
        self.n = model.n_links
        self.n_inputs = model.n_inputs
        self.layouts = (build(model, 0), build(model, 1))
        # The C kernels when the compiled core is built (bipedlab._ccore), else numba's.
        self.K = _ccore.kernels() or kernels
        # The C core's Engine calls (the extension's METH_FASTCALL functions: they check the
        # arrays and the stance themselves), or None under numba; each method below tries them
        # first and validates in Python only when they decline (code 1: the error names the
        # field) or the mass matrix is singular (code 2).
        self._c = _ccore.engine_calls()
        self._P = tuple(lay.packed for lay in self.layouts)
        n = self.n
        # Functions of the structure only (R, the frames), shared by the engines of a sweep's
        # perturbed plants as their layouts' structure is (layout.build).
        self._S, relabel = _structural(model, self.layouts[0])
        self._relabel_perm, self._relabel_sign, self._relabel_shift = (a.copy() for a in relabel)
        self._ws = (np.empty(n), np.empty(n), np.empty((n, n)))
        # numba's fast forward dynamics (the C core's is self._c.forward_dynamics).
        self._fd_checked = _checked_forward_dynamics(n, self.n_inputs) if self.K is kernels else _declined
        self._shape, self._shape_in = (self.n,), (self.n_inputs,)
        self._square, self._flight_square = (n, n), (n + 2, n + 2)
        self._ws_flat = np.empty(2 * n + n * n)

    # -- helpers -----------------------------------------------------------------------
    def layout(self, stance: int = 0) -> Layout:
        """The :class:`~bipedlab.dynamics.layout.Layout` (point and link rows, R, E) for stance leg
        ``stance``.
        """
        return self.layouts[check.stance(stance)]

    def packed(self, stance: int = 0) -> np.ndarray:
        """The flat coefficient array read by the kernels (for compiled callers)."""
        return self._P[check.stance(stance)]

    def _state(self, theta, dtheta=None):
        th = check.vector("theta", theta, self.n)
        if dtheta is None:
            return th
        return th, check.vector("dtheta", dtheta, self.n)

    @property
    def input_matrix(self) -> np.ndarray:
        """E with T_theta = E tau (Tzafestas et al. 1996, eq. (10)); shape (n, n_inputs)."""
        return self.layouts[0].E

    # -- single support ----------------------------------------------------------------
    def mass_matrix(self, theta, stance=0):
        """Inertia matrix D(theta) of single support (Tzafestas et al. 1996, eq. (5), (7))."""
        c = self._c
        if c is not None:
            D = np.empty(self._square)
            if not c.mass_matrix(self._P, stance, theta, D):
                return D
        th = self._state(theta)
        s, c = np.sin(th), np.cos(th)
        D = np.empty((self.n, self.n))
        self.K.mass_matrix_into(self.packed(stance), s, c, D)
        return D

    def bias(self, theta, dtheta, stance=0):
        """h(theta, dtheta) + G(theta) of single support (Tzafestas et al. 1996, eq. (6), (8), (9))."""
        c = self._c
        if c is not None:
            out = np.empty(self.n)
            if not c.bias(self._P, stance, theta, dtheta, out):
                return out
        th, dth = self._state(theta, dtheta)
        out = np.empty(self.n)
        self.K.bias_into(self.packed(stance), np.sin(th), np.cos(th), dth, out)
        return out

    def gravity(self, theta, stance=0):
        """G(theta), the gravity terms of single support (Tzafestas et al. 1996, eq. (9))."""
        c = self._c
        if c is not None:
            out = np.empty(self.n)
            if not c.gravity(self._P, stance, theta, out):
                return out
        th = self._state(theta)
        out = np.empty(self.n)
        self.K.gravity_into(self.packed(stance), np.sin(th), out)
        return out

    def coriolis(self, theta, dtheta, stance=0):
        """Coriolis matrix C(theta, dtheta) with C dtheta = h and D_dot - 2C skew-symmetric."""
        c = self._c
        if c is not None:
            C = np.empty(self._square)
            if not c.coriolis(self._P, stance, theta, dtheta, C):
                return C
        th, dth = self._state(theta, dtheta)
        C = np.empty((self.n, self.n))
        self.K.coriolis_into(self.packed(stance), np.sin(th), np.cos(th), dth, C)
        return C

    def mass_matrix_derivative(self, theta, dtheta, stance=0):
        """D_dot = sum_k dD/dtheta_k dtheta_k (exact, from the closed form)."""
        C = self.coriolis(theta, dtheta, stance)
        # D_dot = C + C^T for the Christoffel-built C (the identity behind skew D_dot - 2C).
        return C + C.T

    def generalized_force(self, tau):
        """E tau: the generalized forces on the absolute angles of joint torques ``tau``."""
        tau = check.vector("tau", tau, self.n_inputs)
        return self.input_matrix @ tau

    def forward_dynamics(self, theta, dtheta, tau, stance=0):
        """theta_ddot from D theta_ddot + h + G = E tau (Tzafestas et al. 1996, eq. (11))."""
        c = self._c
        if c is not None:
            out = np.empty(self.n)
            if not c.forward_dynamics(self._P, stance, theta, dtheta, tau, out):
                return out
        # numba's fast path for well-formed float64 arrays: shape checked here, finiteness inside the
        # compiled call (an isfinite() per argument would cost more than the dynamics).
        elif (
            type(theta) is np.ndarray
            and type(dtheta) is np.ndarray
            and type(tau) is np.ndarray
            and theta.dtype is _F64
            and dtheta.dtype is _F64
            and tau.dtype is _F64
            and theta.shape == self._shape
            and dtheta.shape == self._shape
            and tau.shape == self._shape_in
            and (stance == 0 or stance == 1)
        ):
            out = np.empty(self.n)
            if self._fd_checked(self._P[stance], theta, dtheta, tau, out, self._ws_flat) == 0:
                return out
        # The checked path: names the bad argument, or reports a singular mass matrix.
        th, dth = self._state(theta, dtheta)
        tau = check.vector("tau", tau, self.n_inputs)
        out = np.empty(self.n)
        s, c, D = self._ws
        if not self.K.forward_dynamics_into(self.packed(stance), th, dth, tau, out, s, c, D):
            raise ValueError(f"mass matrix is singular at theta = {th.tolist()}")
        return out

    def forward_dynamics_generalized(self, theta, dtheta, force, stance=0):
        """theta_ddot from D theta_ddot + h + G = ``force`` (generalized forces on theta)."""
        c = self._c
        if c is not None:
            out = np.empty(self.n)
            if not c.forward_dynamics_generalized(self._P, stance, theta, dtheta, force, out):
                return out
        th, dth = self._state(theta, dtheta)
        force = check.vector("force", force, self.n)
        out = np.empty(self.n)
        s, c, D = self._ws
        if not self.K.forward_dynamics_generalized_into(self.packed(stance), th, dth, force, out, s, c, D):
            raise ValueError(f"mass matrix is singular at theta = {th.tolist()}")
        return out

    def inverse_dynamics(self, theta, dtheta, ddtheta, stance=0):
        """Generalized forces T_theta = D theta_ddot + h + G (Tzafestas et al. 1996, eq. (5))."""
        th, dth = self._state(theta, dtheta)
        ddth = check.vector("ddtheta", ddtheta, self.n)
        return self.mass_matrix(th, stance) @ ddth + self.bias(th, dth, stance)

    # -- relative coordinates (Tzafestas eq. (12), Appendix 2) ----------------------------
    def to_relative(self, theta, dtheta=None):
        """q = R theta (ground joint first); with dtheta, also dq."""
        R = self.layouts[0].R
        if dtheta is None:
            return R @ self._state(theta)
        th, dth = self._state(theta, dtheta)
        return R @ th, R @ dth

    def from_relative(self, q, dq=None):
        """Absolute angles theta = S q (and rates) from joint coordinates q = R theta."""
        q = check.vector("q", q, self.n)
        if dq is None:
            return self._S @ q
        return self._S @ q, self._S @ check.vector("dq", dq, self.n)

    def relative_dynamics(self, theta, dtheta, stance=0):
        """(D_q, h_q, G_q) with D_q q_ddot + h_q + G_q = T_q (Tzafestas eq. (12a)-(12c)).

        theta = S q, so D_q = S^T D S, h_q = S^T h, G_q = S^T G and T_q = S^T E tau, which is
        (0, tau) when the ground joint is unactuated.
        """
        th, dth = self._state(theta, dtheta)
        S = self._S
        D = self.mass_matrix(th, stance)
        G = self.gravity(th, stance)
        h = self.bias(th, dth, stance) - G
        return S.T @ D @ S, S.T @ h, S.T @ G

    # -- kinematics --------------------------------------------------------------------
    def _units(self, th, stance):
        fr = self.layout(stance).frames
        return np.stack([fr[:, 0] * np.sin(th), fr[:, 1] * np.cos(th)], axis=1)

    def _unit_derivs(self, th, stance):
        fr = self.layout(stance).frames
        return np.stack([fr[:, 0] * np.cos(th), -fr[:, 1] * np.sin(th)], axis=1)

    @property
    def point_names(self) -> tuple:
        """Names of the kinematic points (joints, feet, links' centres of mass)."""
        return self.layouts[0].point_names

    def points(self, theta, stance=0) -> dict:
        """Every joint, both feet, every link COM and the total COM ("com"), relative to the
        stance foot (Tzafestas eq. (1), (3), (4))."""
        th = self._state(theta)
        lay = self.layout(stance)
        xy = lay.A @ self._units(th, stance)
        return {name: xy[i] for i, name in enumerate(lay.point_names)}

    def point_jacobian(self, name, theta, stance=0) -> np.ndarray:
        """2 x n Jacobian of a named point (Tzafestas eq. (2), (19))."""
        th = self._state(theta)
        lay = self.layout(stance)
        row = lay.row(_point(lay, name))
        return (self._unit_derivs(th, stance) * row[:, None]).T

    def point_velocity(self, name, theta, dtheta, stance=0) -> np.ndarray:
        """Velocity (x, y) of the named point: its Jacobian times dtheta."""
        th, dth = self._state(theta, dtheta)
        return self.point_jacobian(name, th, stance) @ dth

    def point_bias_acceleration(self, name, theta, dtheta, stance=0) -> np.ndarray:
        """J_dot dtheta of a named point (its acceleration when theta_ddot = 0)."""
        th, dth = self._state(theta, dtheta)
        lay = self.layout(stance)
        row = lay.row(_point(lay, name))
        return -(self._units(th, stance).T * row) @ (dth * dth)

    def swing_foot(self, theta, stance=0) -> np.ndarray:
        """Position (x, y) of the swing foot relative to the stance foot."""
        th = self._state(theta)
        return self.layout(stance).row("swing_foot") @ self._units(th, stance)

    def swing_foot_velocity(self, theta, dtheta, stance=0) -> np.ndarray:
        """Velocity (x, y) of the swing foot."""
        return self.point_velocity("swing_foot", theta, dtheta, stance)

    # -- energy and momentum -----------------------------------------------------------
    def kinetic_energy(self, theta, dtheta, stance=0) -> float:
        """Kinetic energy of single support, 1/2 dtheta^T D(theta) dtheta."""
        th, dth = self._state(theta, dtheta)
        return 0.5 * float(dth @ self.mass_matrix(th, stance) @ dth)

    def potential_energy(self, theta, stance=0) -> float:
        """g sum m_k y_k, heights relative to the stance foot (Tzafestas App. 1, U)."""
        th = self._state(theta)
        lay = self.layout(stance)
        return float(self.model.gravity * (lay.mu @ self._units(th, stance)[:, 1]))

    def total_energy(self, theta, dtheta, stance=0) -> float:
        """Kinetic plus potential energy of single support (conserved in passive swing)."""
        return self.kinetic_energy(theta, dtheta, stance) + self.potential_energy(theta, stance)

    def angular_momentum(self, theta, dtheta, about="stance_foot", base_velocity=(0.0, 0.0), stance=0):
        """Angular momentum about a point, counter-clockwise positive (kg m^2/s).

        Parameters
        ----------
        about : str or (x, y)
            A named point (``"stance_foot"``, ``"swing_foot"``, ``"com"``, ...) or coordinates
            relative to the stance foot.
        base_velocity : (vx, vy)
            Velocity of the stance foot (non-zero in flight or just after impact).

        Notes
        -----
        Chevallereau's sigma = N(q) dq (eq. (9)) is the clockwise momentum about the stance
        foot, ``-angular_momentum(...)`` in the engine's convention.
        """
        th, dth = self._state(theta, dtheta)
        lay = self.layout(stance)
        if isinstance(about, str):
            p = self.points(th, stance)[_point(lay, about)]
        else:
            p = check.vector("about", about, 2)
        vb = check.vector("base_velocity", base_velocity, 2)
        U = self._units(th, stance)
        dU = self._unit_derivs(th, stance) * dth[:, None]
        r = lay.A[lay.com_rows] @ U - p
        v = lay.A[lay.com_rows] @ dU + vb
        omega = -lay.frames[:, 0] * lay.frames[:, 1] * dth  # CCW rate of u = (sx sin, sy cos)
        return float(np.sum(lay.masses * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])) + lay.inertias @ omega)

    # -- flight and impact ---------------------------------------------------------------
    def flight_mass_matrix(self, theta, stance=0):
        """D_a in coordinates (theta, x_b, y_b), b the stance foot (Tzafestas eq. (15))."""
        c = self._c
        if c is not None:
            Da = np.empty(self._flight_square)
            if not c.flight_mass_matrix(self._P, stance, theta, Da):
                return Da
        th = self._state(theta)
        Da = np.empty((self.n + 2, self.n + 2))
        self.K.flight_mass_matrix_into(self.packed(stance), np.sin(th), np.cos(th), Da)
        return Da

    def flight_bias(self, theta, dtheta, stance=0):
        """h_a + G_a (Tzafestas eq. (14), (17))."""
        c = self._c
        if c is not None:
            out = np.empty(self.n + 2)
            if not c.flight_bias(self._P, stance, theta, dtheta, out):
                return out
        th, dth = self._state(theta, dtheta)
        out = np.empty(self.n + 2)
        self.K.flight_bias_into(self.packed(stance), np.sin(th), np.cos(th), dth, out)
        return out

    def flight_forward_dynamics(self, theta, dtheta, tau, stance=0):
        """(theta_ddot, foot acceleration) of the biped in the air (Tzafestas eq. (13), (16))."""
        th, dth = self._state(theta, dtheta)
        Ta = np.zeros(self.n + 2)
        Ta[: self.n] = self.generalized_force(tau)
        acc = np.linalg.solve(self.flight_mass_matrix(th, stance), Ta - self.flight_bias(th, dth, stance))
        return acc[: self.n], acc[self.n :]

    def impact(self, theta, dtheta, stance=0) -> ImpactResult:
        """The impact map at support exchange (Tzafestas et al. 1996, eq. (18)-(20)): post-impact
        rates, the impulse and the trailing foot's velocity, in the old labelling.
        """
        c = self._c
        if c is not None:
            dtp, imp, vb = np.empty(self.n), np.empty(2), np.empty(2)
            if not c.impact(self._P, stance, theta, dtheta, dtp, imp, vb):
                return ImpactResult(dtp, imp, vb, self.swing_foot_velocity(theta, dtheta, stance))
        th, dth = self._state(theta, dtheta)
        P = self.packed(stance)
        dtp, imp, vb, ok = self.K.impact(P, th, dth)
        if not ok:
            raise ValueError(f"impact map is singular at theta = {th.tolist()}")
        ve = self.swing_foot_velocity(th, dth, stance)
        return ImpactResult(dtp, imp, vb, ve)

    def relabel(self, theta, dtheta=None):
        """Exchange the legs' roles: the swing leg becomes the stance leg.

        New link i is old link n-1-i (the torso maps to itself). A leg link's unit vector
        reverses (its proximal joint changes end), so ``u_new(theta') = -u_old(theta)``,
        which fixes theta' = +-theta (+ pi) from the two frames. Applying it twice is the
        identity.
        """
        th = self._state(theta)
        new = self._relabel_sign * th[self._relabel_perm] + self._relabel_shift
        new = np.where(self._relabel_shift != 0.0, _wrap(new), new)
        if dtheta is None:
            return new
        dth = check.vector("dtheta", dtheta, self.n)
        return new, self._relabel_sign * dth[self._relabel_perm]

    # -- ground reaction (Chevallereau eq. (11)-(14)) ------------------------------------
    def ground_reaction(self, theta, dtheta, tau=None, ddtheta=None, stance=0) -> np.ndarray:
        """Stance-foot reaction force (x, y) in single support.

        Give either the joint torques ``tau`` (the accelerations follow from the dynamics)
        or the accelerations ``ddtheta``.
        """
        c = self._c
        if c is not None and (tau is None) != (ddtheta is None):
            # The accelerations from forward_dynamics validate theta, dtheta and tau in the
            # checked path's order (and raise where it would: a singular D).
            ddth = ddtheta if tau is None else self.forward_dynamics(theta, dtheta, tau, stance)
            out = np.empty(2)
            if not c.ground_reaction(self._P, stance, theta, dtheta, ddth, out):
                return out
        th, dth = self._state(theta, dtheta)
        if (tau is None) == (ddtheta is None):
            raise ValueError("ground_reaction needs exactly one of tau or ddtheta")
        if ddtheta is None:
            ddth = self.forward_dynamics(th, dth, tau, stance)
        else:
            ddth = check.vector("ddtheta", ddtheta, self.n)
        out = np.empty(2)
        self.K.ground_reaction_into(self.packed(stance), np.sin(th), np.cos(th), dth, ddth, out)
        return out

    # -- linear parameterisation (Yang eq. (2), (9)) ---------------------------------------
    def regressor_columns(self, kind="symmetric") -> np.ndarray:
        """Columns (i, j, kind-code) of the regressor; see :func:`kernels.regressor_into`.

        ``kind="symmetric"``: the base parameters M_ij (i <= j, structurally non-zero) and the
        mass moments mu_i. ``kind="rowwise"``: each row of the dynamics has its own inertia
        parameters, as Yang counts them (10 for the 3-link biped, §4.1).
        """
        return self._columns[_kind(kind)]

    @cached_property
    def _columns(self):
        lay = self.layouts[0]
        nz = lay.A[lay.com_rows] != 0.0
        coupled = (nz.T.astype(int) @ nz.astype(int)) > 0
        n = self.n
        sym = [(i, i, 1) for i in range(n)]
        sym += [(i, j, 0) for i in range(n) for j in range(i + 1, n) if coupled[i, j]]
        sym += [(i, i, 3) for i in range(n)]
        row = []
        for i in range(n):
            row.append((i, i, 1))
            row += [(i, j, 2) for j in range(n) if j != i and coupled[i, j]]
            row.append((i, i, 3))
        return {
            "symmetric": np.array(sym, dtype=np.int64),
            "rowwise": np.array(row, dtype=np.int64),
        }

    def parameter_names(self, kind="symmetric") -> list:
        """Names of the columns of :meth:`regressor`: M_ij entries and mu_i moments."""
        names = []
        for i, j, code in self.regressor_columns(kind):
            names.append(f"mu{i + 1}" if code == 3 else f"M{i + 1}{j + 1}")
        return names

    def parameters(self, kind="symmetric", stance=0) -> np.ndarray:
        """The parameter vector p of the true model, so that Y p = D ddtheta + h + G."""
        lay = self.layout(stance)
        return np.array(
            [lay.mu[i] if code == 3 else lay.M[i, j] for i, j, code in self.regressor_columns(kind)]
        )

    def regressor(self, theta, dtheta, ddtheta, kind="symmetric", stance=0) -> np.ndarray:
        """Y(theta, dtheta, ddtheta) with D ddtheta + h + G = Y p, linear in the parameters p
        (Yang 1994, eq. (2), (9))."""
        c = self._c
        cols = self._columns.get(kind) if type(kind) is str else None
        if c is not None and cols is not None:
            Y = np.empty((self.n, cols.shape[0]))
            if not c.regressor(self._P, stance, cols, theta, dtheta, ddtheta, Y):
                return Y
        th, dth = self._state(theta, dtheta)
        ddth = check.vector("ddtheta", ddtheta, self.n)
        cols = self.regressor_columns(kind)
        Y = np.empty((self.n, cols.shape[0]))
        self.K.regressor_into(self.packed(stance), cols, np.sin(th), np.cos(th), dth, ddth, Y)
        return Y

    # -- batched evaluation --------------------------------------------------------------
    def forward_dynamics_batch(self, theta, dtheta, tau, stance=0):
        """theta_ddot for N states at once (rows of NaN where D is singular)."""
        c = self._c
        if c is not None and type(theta) is np.ndarray and theta.ndim == 2:
            out = np.empty((theta.shape[0], self.n))
            if not c.forward_dynamics_batch(self._P, stance, theta, dtheta, tau, out):
                return out
        th = check.batch("theta", theta, self.n)
        dth = check.batch("dtheta", dtheta, self.n)
        tau = check.batch("tau", tau, self.n_inputs)
        if not th.shape[0] == dth.shape[0] == tau.shape[0]:
            raise ValueError(
                f"theta, dtheta and tau must have the same number of rows, got "
                f"{th.shape[0]}, {dth.shape[0]}, {tau.shape[0]}"
            )
        out = np.empty_like(th)
        self.K.forward_dynamics_batch(self.packed(stance), th, dth, tau, out)
        return out

    def mass_matrix_batch(self, theta, stance=0):
        """D(theta) for a batch of states, shape (k, n, n)."""
        c = self._c
        if c is not None and type(theta) is np.ndarray and theta.ndim == 2:
            out = np.empty((theta.shape[0], self.n, self.n))
            if not c.mass_matrix_batch(self._P, stance, theta, out):
                return out
        th = check.batch("theta", theta, self.n)
        out = np.empty((th.shape[0], self.n, self.n))
        self.K.mass_matrix_batch(self.packed(stance), th, out)
        return out

    def bias_batch(self, theta, dtheta, stance=0):
        """h + G for a batch of states, shape (k, n)."""
        c = self._c
        if c is not None and type(theta) is np.ndarray and theta.ndim == 2:
            out = np.empty((theta.shape[0], self.n))
            if not c.bias_batch(self._P, stance, theta, dtheta, out):
                return out
        th = check.batch("theta", theta, self.n)
        dth = check.batch("dtheta", dtheta, self.n)
        if th.shape != dth.shape:
            raise ValueError(f"theta and dtheta must have the same shape, got {th.shape}, {dth.shape}")
        out = np.empty_like(th)
        self.K.bias_batch(self.packed(stance), th, dth, out)
        return out

    def impact_batch(self, theta, dtheta, stance=0):
        """(dtheta_plus, impulse, stance_foot_velocity) for N pre-impact states."""
        c = self._c
        if c is not None and type(theta) is np.ndarray and theta.ndim == 2:
            N = theta.shape[0]
            dtp, imp, vb = np.empty((N, self.n)), np.empty((N, 2)), np.empty((N, 2))
            if not c.impact_batch(self._P, stance, theta, dtheta, dtp, imp, vb):
                return dtp, imp, vb
        th = check.batch("theta", theta, self.n)
        dth = check.batch("dtheta", dtheta, self.n)
        if th.shape != dth.shape:
            raise ValueError(f"theta and dtheta must have the same shape, got {th.shape}, {dth.shape}")
        N = th.shape[0]
        dtp, imp, vb = np.empty_like(th), np.empty((N, 2)), np.empty((N, 2))
        self.K.impact_batch(self.packed(stance), th, dth, dtp, imp, vb)
        return dtp, imp, vb


_F64 = np.dtype(np.float64)


@cache
def _checked_forward_dynamics(n, n_in):
    """forward_dynamics_into behind a finiteness check: 0 ok, 1 non-finite input, 2 singular."""
    fdi = kernels.forward_dynamics_into

    @njit(cache=True, nogil=True)
    def checked(P, theta, dtheta, tau, out, ws):
        s = ws[:n]
        c = ws[n : 2 * n]
        D = ws[2 * n :].reshape((n, n))
        for i in range(n):
            if not (math.isfinite(theta[i]) and math.isfinite(dtheta[i])):
                return 1
        for j in range(n_in):
            if not math.isfinite(tau[j]):
                return 1
        if not theta.flags.c_contiguous:
            return 1
        return 0 if fdi(P, theta, dtheta, tau, out, s, c, D) else 2

    return checked


def _declined(P, theta, dtheta, tau, out, ws):
    """No fast path (the C core's Kernels without its extension's calls): the checked path."""
    return 1


def friction_margin(force, mu: float | None = 0.66) -> float:
    """min(Rx + mu Ry, -Rx + mu Ry) of Chevallereau eq. (13); Ry for infinite friction.

    Positive when the force (or impulse) is upward and strictly inside the friction cone.
    """
    rx, ry = float(force[0]), float(force[1])
    if mu is None:
        return ry
    return min(rx + mu * ry, -rx + mu * ry)


#: (S = R^-1, the relabelling maps) by model structure (see :func:`layout.build`).
_STRUCTURAL: dict = {}


def _structural(model, lay: Layout) -> tuple:
    """(S, (perm, sign, shift)) of ``model``'s structure, derived once per structure: S is
    shared (read-only), the maps are copied by the engine."""
    key = (len(model.legs[0]), model.swing_frame, model.joints)
    value = _STRUCTURAL.get(key)
    if value is None:
        S = np.linalg.inv(lay.R)
        S.setflags(write=False)
        value = _STRUCTURAL[key] = (S, _relabel_maps(lay.frames))
    return value


def _relabel_maps(frames):
    n = len(frames)
    torso = n // 2
    perm = np.arange(n)[::-1].copy()
    sign = np.ones(n)
    shift = np.zeros(n)
    for i in range(n):
        m = perm[i]
        rho = 1 if i == torso else -1
        alpha = rho * frames[m, 0] * frames[i, 0]  # sin(theta') = alpha sin(theta)
        beta = rho * frames[m, 1] * frames[i, 1]  # cos(theta') = beta cos(theta)
        sign[i] = alpha * beta
        # (1, 1): theta; (-1, 1): -theta; (1, -1): pi - theta; (-1, -1): theta + pi.
        shift[i] = 0.0 if beta == 1 else np.pi
    return perm, sign, shift


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _kind(kind) -> str:
    if kind not in ("symmetric", "rowwise"):
        raise ValueError(f"kind must be 'symmetric' or 'rowwise', got {kind!r}")
    return kind


def _point(layout, name) -> str:
    if name not in layout.point_names:
        raise ValueError(f"unknown point {name!r}; known points: {', '.join(layout.point_names)}")
    return name
