"""A simple walking gait for the 5-link bipeds: straight stance leg, vertical torso, quintic swing.

Not the paper's references (Tzafestas Fig. 6-8 are not in the text); a documented gait that
walks under computed torque at λ = 150 within the contact constraints when the step-start
errors are blended out (``ComputedTorque(..., blend=0.15)``; see docs/tzafestas-notes.md).
Outputs (with :func:`bipedlab.control.computed_torque.torso_vertical_outputs`): stance knee
q1 = 0, torso theta3 = 0 (Tzafestas eq. (59)), swing hip q3 from -a to +a over ``swing_time``
(peak rate 3a/T at mid-swing), swing knee q4 from k through ``knee_mid`` back to k.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validation as check
from .reference import PiecewisePolynomial

__all__ = ["PostureGait", "posture_gait"]


@dataclass(frozen=True)
class PostureGait:
    reference: PiecewisePolynomial
    theta0: np.ndarray
    dtheta0: np.ndarray


def posture_gait(hip=0.25, knee=0.2, knee_mid=0.6, swing_time=0.3, rate=1.3) -> PostureGait:
    """The reference and a starting state (leaning back on the stance leg, rate ``rate``).

    Examples
    --------
    >>> g = posture_gait()
    >>> g.reference.n_joints, g.theta0.round(2).tolist()
    (4, [-0.25, -0.25, 0.0, -0.25, -0.45])
    """
    a = check.positive("hip", hip)
    k = check.nonnegative("knee", knee)
    km = check.nonnegative("knee_mid", knee_mid)
    tsw = check.positive("swing_time", swing_time)
    vals = np.array([[0, 0, -a, k], [0, 0, 0, km], [0, 0, a, k]], dtype=float)
    rates = np.array([[0, 0, 0, 0], [0, 0, 3.0 * a / tsw, 0], [0, 0, 0, 0]], dtype=float)
    ref = PiecewisePolynomial.hermite([0.0, tsw / 2, tsw], vals, rates, np.zeros_like(vals))
    w = check.finite("rate", rate)
    return PostureGait(ref, np.array([-a, -a, 0.0, -a, -a - k]), np.array([w, w, 0.0, 0.0, 0.0]))
