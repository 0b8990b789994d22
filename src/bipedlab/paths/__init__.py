"""Reference joint paths q_r(s) for path tracking (Chevallereau et al. 2004 §III.A, §VI).

>>> from bipedlab.paths import reference_path
>>> reference_path().degree
4
"""

from __future__ import annotations

from functools import cache

import numpy as np

from .designer import DesignResult, GaitSpec, design_path, path_from_parameters
from .kinematics import along, f_of_s, impact_margins, impact_slope
from .polynomial import Q_FROM_THETA, THETA_FROM_Q, PolynomialPath

__all__ = [
    "PolynomialPath", "GaitSpec", "DesignResult", "design_path", "path_from_parameters",
    "reference_path", "REFERENCE_SPEC", "REFERENCE_PARAMETERS", "UNSTABLE_SPEC", "UNSTABLE_PARAMETERS",
    "along", "f_of_s",
    "impact_margins", "impact_slope", "Q_FROM_THETA", "THETA_FROM_Q",
]  # fmt: skip

#: The gait of the studies: a 0.45 m step, hip 0.74 m high at impact, trunk 0.1 rad forward,
#: 4 cm clearance at mid-step, f(s) >= 11 kg m^2, s_dot_c at least 1.3 s_dot_m.
REFERENCE_SPEC = GaitSpec(step_length=0.45, f_min=11.0, existence_margin=0.3)

#: [q_r(1), dq_r/ds(1-), q_r(1/2)] found by ``design_path(rabbit, REFERENCE_SPEC)`` (SLSQP from
#: ``initial_guess``; success, constraint violation 8e-12). Stored so that every study and test
#: uses the same path without re-running the optimiser (~20 s); test_chevallereau_analysis checks
#: that it meets the spec, and a slow test that the designer still finds it.
REFERENCE_PARAMETERS = np.array([
    -0.04737876, -0.65437415, 0.49955659, 0.5329234, 0.1,
    0.29007703, 0.0446075, 0.0282054, -0.91404072, 0.20325241,
    -0.42815572, -0.31460452, 0.52696262, 0.74515132, 0.13037556,
])  # fmt: skip


#: A path whose cycle exists but is unstable (f(0+) > f(1-), Theorem 3; Fig. 6, third quadrant):
#: ``design_path(rabbit, UNSTABLE_SPEC)``, ratio (f(0+)/f(1-))^2 = 1.2, s_dot_c = 2.84.
UNSTABLE_SPEC = GaitSpec(step_length=0.45, f_min=12.0, min_ratio=1.2, max_ratio=2.0)
UNSTABLE_PARAMETERS = np.array([
    -0.23245333, -0.55849325, 0.67040671, 0.15160956, 0.1,
    0.3998478, 0.07292928, -1.19133709, -0.63607689, 0.57764685,
    -0.27482362, -0.5606344, 0.40385876, 0.56993473, 0.01913415,
])  # fmt: skip


@cache
def reference_path(model_name: str = "rabbit") -> PolynomialPath:
    """The studies' path on a catalogue model (closed by (22) on that model's impact map)."""
    from .. import models

    return path_from_parameters(models.get(model_name), REFERENCE_PARAMETERS)
