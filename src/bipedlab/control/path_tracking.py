"""Path tracking of all five angles for any 5-link biped: Chevallereau, Formal'sky & Djoudi (2004) §III.B.

The generalisation of :class:`~bipedlab.control.time_scaling.TimeScaling` (RABBIT's quartic path in
its relative angles) to a path given per step in the engine's own absolute angles, q_r(s) =
theta_r(s) of the five links (a :class:`~bipedlab.gaits.stair_path.SteppedPath`), s in [0, 1] a step
and the touchdown posture at s = 1 (Chevallereau et al. 2004, eq. (21)-(24)). The joints follow
theta_r(s(t)); the path parameter's acceleration s_ddot is the fifth input, chosen so that the
unactuated row holds (eq. (28)-(30)); s restarts at each impact (s -> s - 1), and s_dot is set by the
least-squares projection (31) of the post-impact rates on the next path's slope (the model may be
wrong, §VI.B), or kept.

The feedback on the path error e = theta_r(s) - theta (25) is one of: the finite-time law (27) of
Bhat & Bernstein, computed torque (52), or a sliding-mode feedback on Tzafestas et al.'s (1996)
surface sigma = e_dot + lambda e with a boundary layer Phi (their eq. (42)): lambda e_dot + k
sat(sigma / Phi), whose switching amplitude k is a constant or sized from a parameter box
(:meth:`PathTracking.box_gain`, Slotine & Li's construction for this law's structure).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .. import _validation as check
from ..gaits.stair_path import jet
from ..models.uncertainty import scaled_model
from ._box_gain import StackedDynamics
from .base import AbstractController, Measurement
from .time_scaling import TimeScaling, finite_time_feedback

__all__ = ["PathTracking", "box_vertices", "unactuated_row"]

LAWS = ("finite-time", "computed-torque", "sliding-mode")
GAINS = ("constant", "box")
LAYERS = ("balanced", "fixed")


def _sat(x):
    """sat(x) = clip(x, -1, 1) entrywise (np.clip's numbers; two ufunc calls instead of its wrapper)."""
    return np.minimum(np.maximum(x, -1.0), 1.0)


def box_vertices(model, e_m=0.45, e_I=None, e_l=0.10, e_d=0.20):
    """Models at the vertices of the parameter box in four groups, with the mass-only corners.

    The groups are the legs' masses and inertias (factor in [1/(1+e_m), 1+e_m], e_I for the
    inertias), the torso's, every length (e_l) and every COM distance (e_d), as the patterns of
    :func:`bipedlab.models.uncertainty.perturb` scale them (one factor per group, COM distances
    clipped to their link); a group at level 0 is not split. When lengths or COM distances are
    uncertain, the four mass corners with exact lengths (:func:`~bipedlab.models.uncertainty.perturb`'s
    ``heavy`` ... ``torso-light``, Table III's corner plants) are added: they are not vertices then.
    At Table III's levels (0.45, 0.45, 0.10, 0.20): 16 + 4 = 20 models.
    """
    e_m = check.nonnegative("e_m", e_m)
    e_I = e_m if e_I is None else check.nonnegative("e_I", e_I)
    e_l = check.nonnegative("e_l", e_l)
    e_d = check.nonnegative("e_d", e_d)

    def signs(level):
        return (-1.0, 1.0) if level > 0 else (0.0,)

    combos = list(itertools.product(signs(max(e_m, e_I)), signs(max(e_m, e_I)), signs(e_l), signs(e_d)))
    if e_l > 0 or e_d > 0:
        combos += [(a, b, 0.0, 0.0) for a in signs(max(e_m, e_I)) for b in signs(max(e_m, e_I))]
    n_leg = sum(len(leg) for leg in model.legs)
    levels = (e_m, e_I, e_l, e_d)
    return [
        scaled_model(model, levels, [legs_s, legs_s, sl, sd] * n_leg + [torso_s, torso_s, sl, sd],
                     f"{model.name}~vertex{legs_s:+g}{torso_s:+g}{sl:+g}{sd:+g}")  # fmt: skip
        for legs_s, torso_s, sl, sd in combos
    ]


def unactuated_row(input_matrix) -> np.ndarray:
    """w with w^T B = 0, w[0] = 1: the row of D theta_ddot + h = B tau that no torque enters.

    For a 5-link biped with 4 joint torques the left null space of B is one-dimensional; on the
    engine's absolute angles it is the rigid rotation about the stance foot (w^T (D theta_ddot + h)
    = 0 is the angular momentum balance about the foot, Chevallereau eq. (10)).
    """
    B = np.asarray(input_matrix, float)
    u, sv, _ = np.linalg.svd(B)
    if B.shape[1] != B.shape[0] - 1 or sv[-1] < 1e-9 * sv[0]:
        raise ValueError(f"the input matrix must have one unactuated direction, got shape {B.shape}")
    w = u[:, -1]
    return w / w[0]


class PathTracking(AbstractController):
    """Path tracking of theta_r(s) with s_ddot from the unactuated row (Chevallereau et al. 2004, eq. (30)).

    Parameters
    ----------
    estimate : BipedModel
        The controller's model (the plant itself for the exact case, the nominal model for §VI.B).
    path : SteppedPath
        ``path.step(k)`` is step k's path: ``q(s)``, ``dq(s)``, ``ddq(s)`` of the five angles.
    law : {"finite-time", "computed-torque", "sliding-mode"}
        The feedback added to q_ddot_d (module docstring): psi / eps^2 (27), Kv e_dot + Kp e (52), or
        lam e_dot + k sat((e_dot + lam e) / phi).
    nu, eps : float
        Parameters of (27).
    kp, kv : float
        Gains of (52) (1/s^2, 1/s).
    lam, phi, k : float
        The sliding surface's lambda (1/s), the boundary layer (rad/s) and the switching amplitude
        (rad/s^2) of ``gain="constant"``; ``k`` defaults to lam * phi, so that inside the layer the
        feedback is computed torque with a double pole at -lam.
    gain : {"box", "constant"}
        The sliding feedback's switching amplitude: k_i = F_i + eta sized at every sample from the
        parameter box (Notes; the default), or the constant ``k`` (docs/decisions.md D54's law).
    eta : float
        The sliding condition's margin (rad/s^2) of ``gain="box"`` (Tzafestas's Table III: 30).
    e_m, e_I, e_l, e_d : float
        The box ``gain="box"`` is sized for (:func:`box_vertices`; Table III: 0.45, 0.45 (e_I defaults
        to e_m), 0.10, 0.20, :class:`~bipedlab.control.SlidingMode`'s defaults).
    k_max : float
        Cap on the box gain (rad/s^2), and the fixed layer's value where its bound gives no k (Notes).
    layer : {"balanced", "fixed"}
        The box gain's boundary layer: Phi_i = k_i / lam per angle (inside it the feedback is computed
        torque with a double pole at -lam, as the constant gain's default), or the constant ``phi``.
    at_impact : {"project", "continue"}
        s_dot after the impact: eq. (31) from the post-impact rates, or kept.
    singular_tol : float
        Guard of §III.C on |w^T D theta_r'| (kg m^2).

    Notes
    -----
    **The box gain** (``law="sliding-mode", gain="box"``): Slotine & Li's construction (k = F + eta, F a
    bound on the model error of the closed loop's acceleration; Tzafestas et al. 1996, eq. (45)-(46),
    (63) do it in their outputs with interval bounds of D and H) derived for this law. The controller
    commands, with its model (D^, h^),

        theta_ddot_c = theta_r' s_ddot + v,  v = theta_r'' s_dot^2 + lam e_dot + k o sat(sigma / Phi),
        s_ddot = -w^T (D^ v + h^) / (w^T D^ theta_r')                                  (eq. (30))

    so theta_ddot_c = c0 + P (k o sat) with P = I - theta_r' w^T D^ / (w^T D^ theta_r') (a projection: the
    unactuated row fixes s_ddot) and c0 = P (theta_r'' s_dot^2 + lam e_dot) - theta_r' w^T h^ / (w^T D^
    theta_r'). The torques make D^ theta_ddot_c + h^ = B tau exactly (w^T of it is zero, so it lies in
    B's range), hence a plant (D, h) moves with

        theta_ddot = D^-1 (D^ theta_ddot_c + h^ - h) = theta_ddot_c + Delta,
        Delta = D^-1 (D^ c0 + h^ - h) - c0 + (D^-1 D^ - I) P f = A + G f,  f = k o sat(sigma / Phi).

    With s_ddot the controller's own (integrated in s, s_dot), the path error's surface sigma = e_dot +
    lam e obeys sigma_dot = theta_r' s_ddot + theta_r'' s_dot^2 - theta_ddot + lam e_dot = -k o sat(sigma
    / Phi) - Delta, so outside the layer sigma_i sigma_dot_i <= -eta |sigma_i| (Tzafestas eq. (43)) holds
    when k_i >= |Delta_i| + eta, for every model v of the box (:func:`box_vertices`), at the current
    state and path point. k enters Delta through f (the commanded acceleration carries the switching
    term), so the condition is implicit; two ways out (``layer``):

    * **balanced** (default), Phi_i = k_i / lam (Slotine & Li's balance of the layer with the gain,
      Tzafestas's (45) frozen in time): then f_i = sign(sigma_i) min(k_i, lam |sigma_i|), |f| <= lam
      |sigma| whatever k, and the explicit

          k_i = max_v (|A_v| + |G_v| lam |sigma|)_i + eta

      bounds |Delta_v,i| + eta on every v, inside the layer and out; it always exists (capped at
      ``k_max``). Inside the layer the feedback is lam e_dot + lam sigma: computed torque, double pole at
      -lam, as the constant gain's default k = lam Phi.
    * **fixed**, Phi = ``phi``, sat known at the current sigma: Delta_v = A_v + G_v (sat o k), and with
      k >= 0, |A_v + G_v sat k| <= |A_v| + |G_v sat| k (entrywise); with Abar = max_v |A_v|, Gbar =
      max_v |G_v sat| (entrywise over v), k = (I - Gbar)^-1 (Abar + eta) meets the condition on every v;
      it exists and is >= 0 when Gbar's spectral radius is below 1 (Perron-Frobenius: (I - Gbar)^-1 =
      sum Gbar^j >= 0), Slotine & Li's condition that the input-gain error be below one (their beta,
      Tzafestas's (56)-(57)), here on the projected D^-1 D^ - I. Where the radius is >= 1 the bound gives
      no k (``gain_infeasible`` counts those samples, ``gain_radius`` holds the radius; k = ``k_max``).

    With sigma = 0 both give k_i = max_v |A_v,i| + eta, the vertices' own error. The bound is exact for
    the models v; it bounds the box only as far as Delta's extremes over it lie at the vertices (Delta
    is not linear in the parameters: the vertices of four parameter groups are a cheap stand-in for eq.
    (63)'s interval bounds of every entry). ``k_last``, ``phi_last`` hold the last sample's k and Phi,
    ``gain_residual`` max(max_v |Delta_v(k)| + eta - k) over the angles outside the layer
    (0 when the bound holds). Cost: one D, h and 5x5 solve (six right-hand sides) per model and sample,
    all models in one numpy pass (:meth:`box_errors`: D and h are linear in each model's inertia
    coefficients and first mass moments, so the 20 models share one set of trigonometric factors; one
    batched solve): a 20-stair walk ~1-2.6 s of CPU against ~0.3-0.9 s with the constant gain (it was
    3-7 s with a loop over the models; docs/decisions.md D65 (pathfast)).
    """

    n_inputs = 4
    internal_names = ("s", "sdot", "sddot")

    def __init__(self, estimate, path, *, law="computed-torque", nu=0.9, eps=0.02, kp=22500.0, kv=300.0,
                 lam=150.0, phi=1.0, k=None, at_impact="project", singular_tol=1e-3, gain="box",
                 eta=30.0, e_m=0.45, e_I=None, e_l=0.10, e_d=0.20, k_max=1e4, layer="balanced"):  # fmt: skip
        check.model_like("PathTracking's estimate", estimate)
        if estimate.n_links != 5 or estimate.n_inputs != 4:
            raise ValueError(f"estimate must be a 5-link biped with 4 actuators, got {estimate.name!r}")
        if law not in LAWS:
            raise ValueError(f"law must be one of {', '.join(map(repr, LAWS))}, got {law!r}")
        if not 0.0 < float(nu) < 1.0:
            raise ValueError(f"nu must be in (0, 1), got {nu!r}")
        if gain not in GAINS:
            raise ValueError(f"gain must be one of {', '.join(map(repr, GAINS))}, got {gain!r}")
        if layer not in LAYERS:
            raise ValueError(f"layer must be one of {', '.join(map(repr, LAYERS))}, got {layer!r}")
        if at_impact not in ("continue", "project"):
            raise ValueError(f"at_impact must be 'continue' or 'project', got {at_impact!r}")
        if not callable(getattr(path, "step", None)):  # a single path (TimeScaling's) has no steps
            raise ValueError(f"path must be a stepped path (path.step(k) -> the path of step k: a gait "
                             f"plan's path, bipedlab.paths), got {type(path).__name__}")  # fmt: skip
        for name in ("q", "dq", "ddq"):
            if not callable(getattr(path.step(0), name, None)):
                raise ValueError(f"path.step(k) must have {name}(s), got {type(path.step(0)).__name__}")
        self.estimate, self.path, self.law, self.at_impact = estimate, path, law, at_impact
        self.nu = float(nu)
        self.eps = check.positive("eps", eps)
        self.kp = check.positive("kp", kp)
        self.kv = check.positive("kv", kv)
        self.lam = check.positive("lam", lam)
        self.phi = check.positive("phi", phi)
        self.k = self.lam * self.phi if k is None else check.positive("k", k)
        self.singular_tol = check.positive("singular_tol", singular_tol)
        self.gain, self.eta = gain, check.positive("eta", eta)
        self.k_max = check.positive("k_max", k_max)
        self.layer = layer
        self.levels = dict(e_m=e_m, e_I=e_I, e_l=e_l, e_d=e_d)
        self._vertices = [v.engine for v in box_vertices(estimate, **self.levels)] if gain == "box" else []
        self._stack = StackedDynamics(self._vertices) if self._vertices else None
        self._rhs = np.empty((len(self._vertices), 5, 6))  # box_errors' right-hand sides, reused
        self._I5 = np.eye(5)
        self._C, self._x6 = np.empty((5, 6)), np.ones(6)  # box gain scratch: [c0 | P]; (1, x)
        self._eng = estimate.engine
        B = np.asarray(self._eng.input_matrix, float)
        self._w = unactuated_row(B)
        self._B_pinv = np.linalg.pinv(B)
        self._BT = B.T  # actuated joint coordinates: q_j = B^T theta (virtual work)
        self._reset_state()

    def _reset_state(self):
        self.s, self.sdot, self.sddot = 0.0, math.nan, 0.0
        self.k_step = 0
        self._t_last = None
        self.singular_hits = 0
        self._ref = None
        self.k_last = np.full(5, math.nan)
        self.phi_last = np.full(5, math.nan)
        self.gain_residual = 0.0
        self.gain_radius = 0.0
        self.gain_infeasible = 0

    def reset(self, model_info) -> None:
        self._reset_state()

    #: (s, s_dot) carried to time t under the held s_ddot: TimeScaling's own integrator.
    _advance = TimeScaling._advance

    def project(self, dtheta, s, k=None) -> float:
        """Eq. (31): the s_dot minimising |theta_dot - theta_r'(s) s_dot|^2 on step k's path."""
        slope = self.path.step(self.k_step if k is None else k).dq(s)
        return float(np.asarray(dtheta) @ slope / (slope @ slope))

    def on_impact(self, m: Measurement) -> None:
        self._advance(m.t)
        self.s -= 1.0
        self.k_step += 1
        if self.at_impact == "project":
            self.sdot = self.project(m.dtheta, self.s)

    def feedback(self, e, de, k=None, phi=None):
        """The correction added to q_ddot_d (rad/s^2, per angle); ``k``, ``phi`` override the sliding
        amplitude and the layer (per angle: the box gain's)."""
        if self.law == "finite-time":
            return finite_time_feedback(e, de, self.nu, self.eps) / self.eps**2
        if self.law == "computed-torque":
            return self.kv * de + self.kp * e
        sigma = de + self.lam * e  # Tzafestas et al. 1996, eq. (42)'s surface
        k = self.k if k is None else k
        return self.lam * de + k * _sat(sigma / (self.phi if phi is None else phi))

    def box_errors(self, theta, dtheta, stance, D, h, dqr, a, den):
        """(A, G), arrays (m, 5) and (m, 5, 5): Delta_v = A_v + G_v f on each of the box's m models (Notes).

        ``a`` = theta_r'' s_dot^2 + lam e_dot, ``den`` = w^T D^ theta_r'. Views of :meth:`_box_error_matrix`.
        """
        E = self._box_error_matrix(theta, dtheta, stance, D, h, dqr, a, den)
        return E[:, :, 0], E[:, :, 1:]

    def _box_error_matrix(self, theta, dtheta, stance, D, h, dqr, a, den):
        """[A_v | G_v] for the m models, one (m, 5, 6) array: Delta_v = [A_v | G_v] (1, f).

        One numpy pass for all models, the numbers of a loop over their engines to rounding: their D_v
        and h_v from one set of trigonometric factors (:class:`~bipedlab.control._box_gain.StackedDynamics`),
        then one batched solve with six right-hand sides, D_v^-1 [D^ c0 + h^ - h_v | D^ P] - [c0 | P].
        """
        C = self._C  # [c0 | P], the commanded acceleration's affine map in f: theta_ddot_c = c0 + P f
        P = C[:, 1:]
        np.multiply.outer(dqr, self._w @ D, out=P)
        P /= -den
        P += self._I5  # P = I - theta_r' w^T D^ / den
        C[:, 0] = P @ a - dqr * float(self._w @ h) / den
        DC = D @ C
        DC[:, 0] += h
        Dv, hv = self._stack.evaluate(theta, dtheta, stance)
        rhs = self._rhs
        rhs[:] = DC
        rhs[:, :, 0] -= hv
        return np.linalg.solve(Dv, rhs) - C

    def box_gain(self, theta, dtheta, stance, D, h, dqr, a, sigma, den):
        """(k, Phi, residual): the switching amplitude k_i >= max_v |Delta_v,i| + eta and its layer (Notes).

        ``a`` = theta_r'' s_dot^2 + lam e_dot, ``sigma`` = e_dot + lam e, ``den`` = w^T D^ theta_r'.
        """
        E = self._box_error_matrix(theta, dtheta, stance, D, h, dqr, a, den)
        abs_sigma = np.abs(sigma)
        if self.layer == "balanced":
            # Phi_i = k_i / lam: f_i = sign(sigma_i) min(k_i, lam |sigma_i|): |f| <= lam |sigma| whatever k.
            x = self._x6  # (1, lam |sigma|): |A_v| + |G_v| lam |sigma| = |E_v| x
            np.multiply(abs_sigma, self.lam, out=x[1:])
            k = (np.abs(E) @ x).max(axis=0) + self.eta
            k = np.minimum(k, self.k_max)
            phi = k / self.lam
        else:
            A, G = E[:, :, 0], E[:, :, 1:]  # the fixed layer's bound reads the two parts apart
            sat = np.clip(sigma / self.phi, -1.0, 1.0)
            Gs = G * sat  # the known sat: Delta_v = A_v + (G_v sat) k
            # |A_v + Gs_v k| <= |A_v| + |Gs_v| k for k >= 0: k = (I - Gbar)^-1 (Abar + eta) meets every
            # vertex's condition at once; it exists (k >= 0) when Gbar's spectral radius is below 1.
            Gbar = np.max(np.abs(Gs), axis=0)
            rho = float(np.max(np.abs(np.linalg.eigvals(Gbar))))
            self.gain_radius = rho
            if rho < 1.0:
                k = np.linalg.solve(np.eye(5) - Gbar, np.max(np.abs(A), axis=0) + self.eta)
            else:  # the entrywise bound gives no k here (a k may exist, the bound cannot show it)
                self.gain_infeasible += 1
                k = np.full(5, self.k_max)
            k = np.minimum(k, self.k_max)
            phi = np.full(5, self.phi)
        outside = abs_sigma >= phi  # where the sliding condition is asked for
        if not outside.any():
            return k, phi, 0.0
        x = self._x6  # (1, f): A_v + G_v f = E_v x
        np.multiply(k, _sat(sigma / phi), out=x[1:])
        left = np.abs(E @ x).max(axis=0) + self.eta - k
        return k, phi, max(float(left[outside].max()), 0.0)

    def solve(self, theta, dtheta, stance, s, sdot):
        """(tau, s_ddot, (theta_r, theta_r' s_dot, e)) of Chevallereau et al. 2004, eq. (28)-(30), at a state
        and a path point."""
        qr, dqr, ddqr = jet(self.path.step(self.k_step), s)
        e = qr - theta  # eq. (25)
        dqr_s = dqr * sdot
        de = dqr_s - dtheta
        D = self._eng.mass_matrix(theta, stance)
        h = self._eng.bias(theta, dtheta, stance)
        den = float(self._w @ D @ dqr)  # N(q) dq_r/ds, eq. (30)
        if abs(den) < self.singular_tol:
            self.singular_hits += 1
            den = math.copysign(self.singular_tol, den if den != 0 else 1.0)
        dd = ddqr * sdot * sdot
        if self.law == "sliding-mode" and self.gain == "box":
            lam_de = self.lam * de
            sigma = de + self.lam * e
            a = dd + lam_de
            k, phi, self.gain_residual = self.box_gain(theta, dtheta, stance, D, h, dqr, a, sigma, den)
            self.k_last, self.phi_last = k, phi
            v = dd + (lam_de + k * _sat(sigma / phi))  # feedback(e, de, k, phi), its terms formed once
        else:
            v = dd + self.feedback(e, de)  # eq. (28) without the s_ddot term
        Dv_h = D @ v + h
        sddot = -float(self._w @ Dv_h) / den  # first line of (30): the unactuated row
        tau = self._B_pinv @ (D @ (dqr * sddot) + Dv_h)  # the other four
        return tau, sddot, (qr, dqr_s, e)

    def compute(self, m: Measurement) -> np.ndarray:
        if math.isnan(self.sdot):
            self.s = 0.0
            self.sdot = self.project(m.dtheta, 0.0)
            self._t_last = m.t
        else:
            self._advance(m.t)
        tau, self.sddot, self._ref = self.solve(m.theta, m.dtheta, m.stance, self.s, self.sdot)
        return tau

    def reference(self, m: Measurement):
        """(q_d, dq_d, e) of the actuated joints q_j = B^T theta."""
        qr, dqr, e = self._ref
        return self._BT @ qr, self._BT @ dqr, self._BT @ e

    def state(self) -> np.ndarray:
        return np.array([self.s, self.sdot, self.sddot])
