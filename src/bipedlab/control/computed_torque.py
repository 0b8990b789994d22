"""Computed-torque control with an estimated model (Tzafestas §3.1, eq. (22)-(26), (60a)-(60b))."""

from __future__ import annotations

import numpy as np

from . import _laws as L
from ._builtin import CompiledController, resolve_gains


class ComputedTorque(CompiledController):
    """Feedback linearisation of the tracked joints with the *estimated* model.

    T_q = D_q u + h_q + G_q with u_j = ddq_d - K_D de - K_P e for the actuated joints, and, for
    a biped with an unactuated contact point, u_0 chosen so that T_q0 = 0 (eq. (60a)).

    Parameters
    ----------
    estimate : BipedModel
        The controller's model of the robot (the plant may be a perturbed one).
    reference : PiecewisePolynomial, StepReference or array
    bandwidth : float, optional
        lambda, giving K_D = 2 lambda, K_P = lambda^2 (eq. (26)); or give kp and kd.

    Examples
    --------
    >>> from bipedlab import models
    >>> from bipedlab.control import ComputedTorque
    >>> ct = ComputedTorque(models.get("tzafestas-small"), [0.0] * 4, bandwidth=150.0)
    >>> ct.kd.tolist()
    [300.0, 300.0, 300.0, 300.0]
    """

    kind = L.COMPUTED_TORQUE
    internal_names = ("q0_ddot_command",)

    def __init__(self, estimate, reference, kp=None, kd=None, *, bandwidth=None):
        kp, kd = resolve_gains("ComputedTorque", kp, kd, bandwidth)
        unact = [j for j, jt in enumerate(estimate.joints) if not jt.actuated]
        if unact not in ([], [0]):
            raise ValueError(
                f"ComputedTorque handles at most one unactuated joint, the ground joint; "
                f"{estimate.name!r} has unactuated joints {unact}"
            )
        super().__init__(estimate, reference, kp, kd)
        eng = estimate._engine
        self.estimate = estimate
        self._S = np.linalg.inv(eng.layouts[0].R)
        self._P = (eng.packed(0), eng.packed(1))

    def _cp(self) -> np.ndarray:
        return np.concatenate([super()._cp(), [self._P[0].size], self._S.ravel(), self._P[0], self._P[1]])
