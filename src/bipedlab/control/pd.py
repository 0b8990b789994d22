"""Local decoupled PD control (Tzafestas §4.2, Fig. 13-17)."""

from __future__ import annotations

import numpy as np

from . import _laws as L
from ._builtin import CompiledController, resolve_gains


class JointPD(CompiledController):
    """tau_j = -K_P,j e_j - K_D,j de_j for each actuated joint, e = q - q_d.

    Parameters
    ----------
    structure : BipedModel
        Only its joint list and joint map q = R theta are read (which joints are actuated,
        how they relate to the link angles), never its parameters.
    reference : PiecewisePolynomial, StepReference or array
        Desired values of the tracked coordinates (a posture to hold if an array).
    kp, kd : float or array
        Gains; or give ``bandwidth`` lambda for K_P = lambda^2, K_D = 2 lambda (eq. (26)).
    outputs : array (n, n), optional
        R_out of tracked outputs z = R_out theta, as computed torque's ``outputs``. Each
        actuated joint j stays a local loop on its own error e_j = (z_j - z_d,j) / g_j with
        g_j = (R_out R^-1)[j, j], the output's sensitivity to that joint alone. With
        :func:`~bipedlab.control.computed_torque.torso_vertical_outputs` this is Tzafestas's
        eq. (59): the stance hip's reference q_r2 = theta2 - theta3_d, error e_2 = -theta3
        for an upright torso reference, so tau_2 = K_P theta3 + K_D dtheta3.

    Examples
    --------
    >>> from bipedlab import models
    >>> from bipedlab.control import JointPD
    >>> ctrl = JointPD(models.get("tzafestas-small"), [0.0, 0.0, 0.0, 0.0], bandwidth=20.0)
    >>> ctrl.kp.tolist()
    [400.0, 400.0, 400.0, 400.0]
    """

    kind = L.PD

    def __init__(self, structure, reference, kp=None, kd=None, *, bandwidth=None, outputs=None):
        kp, kd = resolve_gains("JointPD", kp, kd, bandwidth)
        super().__init__(structure, reference, kp, kd)
        self._outputs = None
        if outputs is not None:
            R = structure.engine.layouts[0].R
            R_out = np.asarray(outputs, dtype=float)
            if R_out.shape != R.shape or not np.isfinite(R_out).all():
                raise ValueError(f"outputs must be a finite {R.shape} matrix, got shape {R_out.shape}")
            idx = self.joint_indices.astype(int)
            g = (R_out @ np.linalg.inv(R))[idx, idx]
            if np.any(np.abs(g) < 1e-9):
                bad = [structure.joints[i].name for i in idx[np.abs(g) < 1e-9]]
                raise ValueError(
                    f"outputs: the tracked output of joint(s) {bad} does not depend on that joint "
                    "alone (zero diagonal of R_out R^-1); a local PD loop cannot drive it"
                )
            self._outputs = np.column_stack([R_out[idx], g]).ravel()

    def _cp(self) -> np.ndarray:
        base = super()._cp()
        return base if self._outputs is None else np.concatenate([base, self._outputs])
