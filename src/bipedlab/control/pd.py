"""Local decoupled PD control (Tzafestas §4.2, Fig. 13)."""

from __future__ import annotations

from . import _laws as L
from ._builtin import CompiledController, resolve_gains


class JointPD(CompiledController):
    """tau_j = -K_P,j e_j - K_D,j de_j for each actuated joint, e = q - q_d.

    Parameters
    ----------
    structure : BipedModel
        Only its joint list is read (which joints are actuated), never its parameters.
    reference : PiecewisePolynomial, StepReference or array
        Desired joint coordinates of the actuated joints (a posture to hold if an array).
    kp, kd : float or array
        Gains; or give ``bandwidth`` lambda for K_P = lambda^2, K_D = 2 lambda (eq. (26)).

    Examples
    --------
    >>> from bipedlab import models
    >>> from bipedlab.control import JointPD
    >>> ctrl = JointPD(models.get("tzafestas-small"), [0.0, 0.0, 0.0, 0.0], bandwidth=20.0)
    >>> ctrl.kp.tolist()
    [400.0, 400.0, 400.0, 400.0]
    """

    kind = L.PD

    def __init__(self, structure, reference, kp=None, kd=None, *, bandwidth=None):
        kp, kd = resolve_gains("JointPD", kp, kd, bandwidth)
        super().__init__(structure, reference, kp, kd)
