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
        how they relate to the link angles), its parameters only for ``gains="inertia"``.
    reference : PiecewisePolynomial, StepReference or array
        Desired values of the tracked coordinates (a posture to hold if an array).
    kp, kd : float or array
        Gains; or give ``bandwidth`` lambda for K_P = lambda^2, K_D = 2 lambda (eq. (26)).
    gains : {"literal", "inertia"}
        With ``bandwidth``: "literal" is eq. (26) in N m/rad (unstable under 2 ms sampling on
        Tzafestas's links, docs/reproductions/tzafestas.md); "inertia" scales each joint's
        gains by its nominal inertia (:func:`inertia_scaled_gains`, reading ``structure``'s
        parameters once, at construction), stable at 2 ms.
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

    def __init__(self, structure, reference, kp=None, kd=None, *, bandwidth=None, outputs=None,
                 gains="literal"):  # fmt: skip
        if gains not in ("literal", "inertia"):
            raise ValueError(f"gains must be 'literal' or 'inertia', got {gains!r}")
        if gains == "inertia":
            # K_P = lambda^2 d_j, K_D = 2 lambda d_j with d_j the joint's nominal inertia
            # (inertia_scaled_gains): the one reading of eq. (26) that is stable at 2 ms
            if bandwidth is None or kp is not None or kd is not None:
                raise ValueError("gains='inertia' needs bandwidth and no kp/kd")
            kp, kd = inertia_scaled_gains(structure, bandwidth, outputs=outputs)
            bandwidth = None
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

    def _cp_parts(self) -> list:
        base = super()._cp_parts()
        return base if self._outputs is None else base + [self._outputs]


def inertia_scaled_gains(model, bandwidth, *, outputs=None, posture=None):
    """(K_P, K_D) = (lambda^2 d, 2 lambda d): local PD loops whose fastest mode is at lambda.

    Linearised at ``posture`` (default upright, theta = 0) without gravity, the actuated
    outputs obey M_a z_a'' = tau with M_a^-1 = (D_z^-1)_aa (D_z = S_out^T D S_out, the mass
    matrix in the tracked coordinates, eq. (12a); the unactuated ground joint eliminated by
    T_z0 = 0). With K = lambda^2 diag(d), C = 2 lambda diag(d), the closed loop is
    z'' + 2 lambda W z' + lambda^2 W z = 0 with W = M_a^-1 diag(d). We take d_j = 1 /
    (M_a^-1)_jj (each joint's inertia with the others free), scaled so that the largest
    eigenvalue of W is 1: the fastest mode is critically damped at lambda (eq. (26)), the
    others slower. The gains are constants: the loops stay local and model-free at run time.

    Plain K_P = lambda^2, K_D = 2 lambda in N m/rad, eq. (26) read literally, is unstable
    under 2 ms sampling on these links for lambda >= 100 (K_D T_s / d_j far above 2); see
    docs/reproductions/tzafestas.md.

    Examples
    --------
    >>> from bipedlab import models
    >>> kp, kd = inertia_scaled_gains(models.get("tzafestas-small"), 10.0)
    >>> bool((kp > 0).all()) and kp.shape == (4,)
    True
    """
    from .. import _validation as check

    lam = check.positive("bandwidth", bandwidth)
    n = model.n_links
    R = model.engine.layouts[0].R
    R_out = R if outputs is None else np.asarray(outputs, dtype=float)
    th = np.zeros(n) if posture is None else check.vector("posture", posture, n)
    S = np.linalg.inv(R_out)
    Dz = S.T @ model.mass_matrix(th) @ S
    idx = [j for j, jt in enumerate(model.joints) if jt.actuated]
    Minv = np.linalg.inv(Dz)[np.ix_(idx, idx)]
    d = 1.0 / np.diag(Minv)
    rho = max(abs(np.linalg.eigvals(Minv @ np.diag(d))))
    d = d / rho
    return lam * lam * d, 2.0 * lam * d
