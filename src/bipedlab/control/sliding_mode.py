"""Sliding-mode control with an estimated model (Tzafestas §3.2-3.3, §4.4-4.5, eq. (45)-(66)).

The law is computed torque (27a) whose commanded accelerations carry a robust term,
u_i = L_i [u_hat_i - kbar_i sat(s_i / Phi_i)] (61a), with integral sliding surfaces (61c), a
boundary layer Phi_i(t) integrated from the balancing conditions (45a-b), and gains L_i, beta_i
and discontinuity amplitudes k_i (56), (57), (63) computed at every sample from bounds of the
inertia matrix and of the bias over a box of parameter uncertainty (e_m, e_I, e_l, e_d).
The derivation, the misprints and the choices made are in ``docs/sliding-mode.md``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import _validation as check
from ..dynamics.layout import build
from ..models.description import Segment
from . import _laws as L
from ._builtin import CompiledController, bandwidth_gains, output_maps

__all__ = ["SlidingMode", "parameter_box"]


#: Readings of the integral term (SlidingMode's integral_reset, integral_outside) -> their code in cp.
INTEGRAL_RESET = {"step": L.SMC_RESET_STEP, "never": L.SMC_RESET_NEVER}
INTEGRAL_OUTSIDE = {"freeze": L.SMC_OUTSIDE_FREEZE, "reset": L.SMC_OUTSIDE_RESET, "drop": L.SMC_OUTSIDE_DROP}


def _choice(field: str, value, choices) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{field} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def _box(value: float, level: float) -> tuple[float, float]:
    # The uncertainty patterns of bipedlab.models.uncertainty scale by [1/(1+e), 1+e].
    return value / (1.0 + level), value * (1.0 + level)


def parameter_box(model, e_m=0.45, e_I=None, e_l=0.10, e_d=0.20, stance=0):
    """Bounds (M_lo, M_hi, mu_lo, mu_hi) of the inertia coefficients over a parameter box.

    Every mass, inertia, length and COM distance of ``model`` may be off by a factor in
    [1/(1+e), 1+e] (e = e_m, e_I, e_l, e_d; the box of :func:`bipedlab.models.uncertainty.perturb`).
    The engine's coefficients M = sum_k m_k A_k A_k^T + diag(I) and mu = sum_k m_k A_k (layout.py)
    are sums of products of non-negative factors: masses, inertias and, in A, the stance links'
    l and d and the swing links' l and (l - d) (Tzafestas's e_ld, §4.4). Each entry is therefore
    smallest with every factor at its low end (l - d lowest with l low and d high) and largest
    with every factor high: two models give the two bounds. Tzafestas bounds the same entries
    (the delta p_ij and Delta D[i, i] of §4.4) by the upper deviation only.

    Returns
    -------
    tuple of ndarray
        M_lo, M_hi (n, n) and mu_lo, mu_hi (n,), in the stance labelling of ``stance``.
    """
    e_m = check.nonnegative("e_m", e_m)
    e_I = e_m if e_I is None else check.nonnegative("e_I", e_I)
    e_l = check.nonnegative("e_l", e_l)
    e_d = check.nonnegative("e_d", e_d)
    stance = check.stance(stance)

    def seg(sg: Segment, high: bool, swing: bool) -> Segment:
        k = 1 if high else 0
        mass = _box(sg.mass, e_m)[k]
        inertia = _box(sg.inertia, e_I)[k]
        length = _box(sg.length, e_l)[k]
        # Stance links (and the torso) enter A by d; swing links by l - d: d moves the other way.
        com = _box(sg.com, e_d)[1 - k if swing else k]
        return Segment(sg.name, mass, length, min(com, length), inertia)

    def bound(high: bool):
        legs = [None, None]
        legs[stance] = tuple(seg(s, high, False) for s in model.legs[stance])
        legs[1 - stance] = tuple(seg(s, high, True) for s in model.legs[1 - stance])
        torso = seg(model.torso, high, False)
        lay = build(dataclasses.replace(model, legs=tuple(legs), torso=torso), stance)
        return np.array(lay.M), np.array(lay.mu)

    M_lo, mu_lo = bound(False)
    M_hi, mu_hi = bound(True)
    return M_lo, M_hi, mu_lo, mu_hi


class SlidingMode(CompiledController):
    """Tzafestas's sliding-mode controller for a biped with an unactuated contact point.

    T_q = D_hat_q u + h_hat_q + G_hat_q (27a) with, for each tracked output z_i,

    * u_i = L_i [u_hat_i - kbar_i sat(s_i / Phi_i)]                      (61a)
    * u_hat_i = ddz_r,i - 2 lam de_i - lam^2 e_i                          (61b)
    * s_i = de_i + 2 lam e_i + lam^2 int e_i, s_i = 0 at each step start  (61c), (51)
      (or at t = 0 only: ``integral_reset="never"``)
    * dPhi/dt + lam Phi = beta_d k(x_d) or dPhi/dt + lam Phi / beta_d^2 = k(x_d) / beta_d,
      Phi(0) = beta_d k(x_d(0)) / lam                                     (45a-b)
    * kbar_i = k_i(x) - k_i(x_d) + lam Phi_i / beta_d,i                   (46)
    * L_i = (beta_min beta_max)^(-1/2), beta_i = (beta_max / beta_min)^(1/2)   (56), (57)
    * k_i from (63) with the bounds of D_z and H_z over the parameter box (:func:`parameter_box`)

    and the free output's acceleration chosen so that the ground joint's torque vanishes (60a).

    Parameters
    ----------
    estimate : BipedModel
        The controller's model (the plant may be a perturbed one).
    reference : PiecewisePolynomial, StepReference or array
    bandwidth : float
        lam (Table III: 150).
    eta : float
        Sliding-condition margin eta_i = eta (Table III: 30), rad/s^2.
    e_m, e_I, e_l, e_d : float
        Uncertainty levels the bounds assume (Table III: 0.45, 0.45, 0.10, 0.20); e_I defaults
        to e_m.
    integral_fraction : float or None
        Integrate e_i only while |s_i| <= fraction * Phi_i (§4.5, Fig. 32-34: 0.5, 0.2); None
        integrates everywhere ("the entire region of s").
    integral_reset : {"step", "never"}
        When the integral's constant is set so that s_i = 0: at every step's first sample
        ("step", the default: each step is a new tracking problem from the post-impact state), or
        once, at the walk's first sample ("never": eq. (51) states only s_i(t = 0) = 0). In both,
        nothing is integrated over the sample interval that spans an impact.
    integral_outside : {"freeze", "reset", "drop"}
        What the integral does outside the window |s_i| <= fraction * Phi_i (§4.5 says only that
        "the integration ... is carried out only over a region around s = 0"): "freeze" (the
        default) holds it, "reset" sets it to 0, "drop" holds it but leaves it out of s_i
        (s_i = de_i + 2 lam e_i there). The window is tested on s_i with the stored integral.
        Without a fraction the window never closes and this has no effect.
    outputs : array (n, n), optional
        R_out of the tracked outputs, as :class:`ComputedTorque` (eq. (59): torso vertical).
    blend : float
        Seconds over which each step's initial errors are faded out, as :class:`ComputedTorque`.

    Examples
    --------
    >>> from bipedlab import models
    >>> from bipedlab.control import SlidingMode
    >>> smc = SlidingMode(models.get("tzafestas-small"), [0.0] * 4, bandwidth=150.0, integral_fraction=0.2)
    >>> smc.levels
    {'e_m': 0.45, 'e_I': 0.45, 'e_l': 0.1, 'e_d': 0.2}
    >>> smc.internal_names[10:14]
    ('integral1', 'integral2', 'integral3', 'integral4')
    """

    kind = L.SLIDING_MODE

    def __init__(
        self,
        estimate,
        reference,
        *,
        bandwidth=150.0,
        eta=30.0,
        e_m=0.45,
        e_I=None,
        e_l=0.10,
        e_d=0.20,
        integral_fraction=None,
        integral_reset="step",
        integral_outside="freeze",
        outputs=None,
        blend=0.0,
    ):
        check.model_like("SlidingMode's estimate", estimate)
        self.bandwidth = check.positive("bandwidth", bandwidth)
        self.eta = check.positive("eta", eta)
        self.levels = dict(
            e_m=check.nonnegative("e_m", e_m),
            e_I=check.nonnegative("e_I", e_m if e_I is None else e_I),
            e_l=check.nonnegative("e_l", e_l),
            e_d=check.nonnegative("e_d", e_d),
        )
        if integral_fraction is not None:
            integral_fraction = check.positive("integral_fraction", integral_fraction)
        self.integral_fraction = integral_fraction
        self.integral_reset = _choice("integral_reset", integral_reset, INTEGRAL_RESET)
        self.integral_outside = _choice("integral_outside", integral_outside, INTEGRAL_OUTSIDE)
        self.blend = check.nonnegative("blend", blend)
        unact = [j for j, jt in enumerate(estimate.joints) if not jt.actuated]
        if unact not in ([], [0]):
            raise ValueError(
                f"SlidingMode handles at most one unactuated joint, the ground joint; "
                f"{estimate.name!r} has unactuated joints {unact}"
            )
        n_act = sum(jt.actuated for jt in estimate.joints)
        per = ("integral", "boundary_layer", "surface", "kbar", "k", "k_desired", "beta",
               "beta_desired", "gain", "integrating")  # fmt: skip
        self.internal_names = (
            ("q0_ddot_command", "blend_step")
            + tuple(f"blend_{w}{j + 1}" for w in ("e0_", "de0_") for j in range(n_act))
            + tuple(f"{p}{j + 1}" for p in per for j in range(n_act))
            + ("last_sample_time",)
        )
        kp, kd = bandwidth_gains(self.bandwidth)
        super().__init__(estimate, reference, kp, kd)
        eng = estimate.engine
        self.estimate = estimate
        self._S, self._R_out, self._S_out = output_maps(eng, outputs, bool(unact))
        self._P = (eng.packed(0), eng.packed(1))
        self._box = tuple(
            np.concatenate([a.ravel() for a in parameter_box(estimate, **self.levels, stance=st)])
            for st in (0, 1)
        )
        self.reset()

    def _slot(self, name: str) -> int:
        return self.internal_names.index(name)

    def reset(self, model_info=None) -> None:
        self._cs = np.zeros(len(self.internal_names))
        self._cs[1] = -1.0  # no step seen yet
        i = self._slot("boundary_layer1")
        self._cs[i : i + self.n_inputs] = -1.0  # Phi not initialised: Phi(0) at the first sample

    def _cp_parts(self) -> list:
        frac = -1.0 if self.integral_fraction is None else self.integral_fraction
        return super()._cp_parts() + [
            self._P[0].size, self._S.ravel(), self._S_out.ravel(), self._R_out.ravel(),
            self.blend, self.bandwidth, self.eta, frac, self._P[0], self._P[1], self._box[0],
            self._box[1], INTEGRAL_RESET[self.integral_reset], INTEGRAL_OUTSIDE[self.integral_outside],
        ]  # fmt: skip

    def internal(self, result, name: str) -> np.ndarray:
        """Columns ``name1..nameN`` of ``result.internal`` (e.g. ``"surface"``), shape (T, n_inputs)."""
        i = self._slot(f"{name}1")
        return result.internal[:, i : i + self.n_inputs]
