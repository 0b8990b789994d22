"""Computed-torque control with an estimated model (Tzafestas §3.1, eq. (22)-(26), (60a)-(60b))."""

from __future__ import annotations

import copy

import numpy as np

from .. import _validation as check
from ..gaits.reference import as_reference
from . import _laws as L
from ._builtin import CompiledController, output_maps, resolve_gains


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
    blend : float
        Seconds over which the errors at the start of each step are faded out (0: off); see
        :func:`bipedlab.control._laws.computed_torque`.
    outputs : array (n, n), optional
        R_out: track z = R_out theta instead of the joint coordinates q = R theta (row 0 must
        stay the ground joint's). For Tzafestas's eq. (59), q_r2 = theta2 (torso kept
        vertical), use :func:`torso_vertical_outputs`, whose stance-hip row is theta3.

    Examples
    --------
    >>> from bipedlab import models
    >>> from bipedlab.control import ComputedTorque
    >>> ct = ComputedTorque(models.get("tzafestas-small"), [0.0] * 4, bandwidth=150.0)
    >>> ct.kd.tolist()
    [300.0, 300.0, 300.0, 300.0]
    """

    kind = L.COMPUTED_TORQUE
    internal_names = ("q0_ddot_command", "blend_step")

    def __init__(self, estimate, reference, kp=None, kd=None, *, bandwidth=None, outputs=None, blend=0.0):
        check.model_like("ComputedTorque's estimate", estimate)
        kp, kd = resolve_gains("ComputedTorque", kp, kd, bandwidth)
        self.blend = check.nonnegative("blend", blend)
        n_act = sum(jt.actuated for jt in estimate.joints)
        self.internal_names = ("q0_ddot_command", "blend_step") + tuple(
            f"blend_{w}{j + 1}" for w in ("e0_", "de0_") for j in range(n_act)
        )
        unact = [j for j, jt in enumerate(estimate.joints) if not jt.actuated]
        if unact not in ([], [0]):
            raise ValueError(
                f"ComputedTorque handles at most one unactuated joint, the ground joint; "
                f"{estimate.name!r} has unactuated joints {unact}"
            )
        super().__init__(estimate, reference, kp, kd)
        eng = estimate.engine
        self.estimate = estimate
        self._S, self._R_out, self._S_out = output_maps(eng, outputs, bool(unact))
        self._P = (eng.packed(0), eng.packed(1))

    def rearmed(self, reference) -> ComputedTorque:
        """This controller tracking ``reference`` instead: a new controller, whose gains, output maps and
        model are this one's (the same arrays, which a run reads and never writes), whose reference is its
        own and whose internal state (the blend's captured errors) starts fresh, as that of a controller
        made anew with ``reference`` does.

        For a planner that simulates thousands of one-step runs with one model, one set of gains and one
        output map, each with its own reference (``gaits.mixed_staircase``'s searches, D117
        (refusespeed2)): made anew, the controller validates its gains and inverts its output maps at each
        run (~0.15 ms). A run of the re-armed controller is that of the new one, bit for bit: the law
        reads the same packed parameters and the reference packed from the same tables. Change neither
        controller's gains or maps in place afterwards: they are shared.

        Parameters
        ----------
        reference : PiecewisePolynomial, StepReference or array
            As for the constructor (its joint count checked as there).

        Returns
        -------
        ComputedTorque
        """
        new = copy.copy(self)
        new.reference_signal = as_reference(reference, self.n_inputs)
        new._cs = np.zeros(max(len(self.internal_names), 1))  # CompiledController's own, fresh
        new.__dict__.pop("_packed", None)  # packed at its first run (CompiledController.compiled)
        return new

    def _cp_parts(self) -> list:
        return super()._cp_parts() + [self._P[0].size, self._S.ravel(), self._S_out.ravel(),
                                      self._R_out.ravel(), self.blend, self._P[0], self._P[1]]  # fmt: skip


def torso_vertical_outputs(model) -> np.ndarray:
    """R_out tracking the torso's absolute angle in place of the stance hip (Tzafestas eq. (59)).

    q_r2(t) = theta2(t) makes the stance-hip error q2 - theta2 = -theta3: the law then keeps
    theta3 (the torso from the vertical) at its reference, 0 in the paper.
    """
    R = model.engine.layouts[0].R.copy()
    torso = model.n_links // 2
    hip = next(j for j, jt in enumerate(model.joints) if jt.name == "stance_hip")
    R[hip] = 0.0
    R[hip, torso] = 1.0
    return R
