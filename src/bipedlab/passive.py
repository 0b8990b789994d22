"""Passive dynamic walking from the main job: the compass gait down a ramp, with no torque.

``bipedlab walk --model compass-gait --terrain slope --slope -0.0524`` walks the compass-gait
walker of Goswami, Thuilot & Espiau (1998) (McGeer 1990's passive dynamic walking) down a
3 degree ramp under the ``passive`` controller (:class:`~bipedlab.control.Passive`, zero torque
at every joint). Registered on import of :mod:`bipedlab.scenario`:

``passive-cycle`` (compass-gait, slope)
    Starts on the walker's period-one passive cycle for the scenario's ramp: Newton's method on
    the step-to-step map (:func:`bipedlab.analysis.poincare.fixed_point`) from legs at +-0.271
    rad about the slope normal and a stance rate of 1.09 rad/s (the cycle at 3 degrees). A
    ramp that rises, or one where no period-one cycle is found from that start, is refused with
    the reason. Measured (tests/test_passive.py): the cycle is found for slopes -0.01 to -0.1;
    20-step walks complete from -0.01 to -0.08; at -0.1 the cycle is no longer stable (past
    the walker's period doubling) and the walk ends in a lift-off after 12 steps; at -0.005
    Newton does not converge from the 3-degree start.
``passive`` (compass-gait)
    Zero torque. The swing foot passes through the ground at mid-stance, as in the papers'
    model (the legs would need knees or a foot retraction to clear it), so the walk ignores
    contact within 5 cm of the stance foot (``arm_distance``).
"""

from __future__ import annotations

import math

import numpy as np

from .gaits.plan import GaitPlan
from .gaits.reference import hold
from .scenario import register_controller, register_gait, set_model_defaults

__all__ = ["passive_cycle_plan", "SIMULATE"]

#: The simulator's options for a passive walker: no friction limit (the papers assume the
#: stance foot does not slip), and contact ignored near the stance foot (the swing foot's
#: scuffing at mid-stance, module docstring).
SIMULATE = {"arm_distance": 0.05}
#: The cycle at 3 degrees (Goswami et al. 1998's slope): half the inter-leg angle and the stance
#: rate just after heel strike, the start of the Newton iteration at every slope.
GUESS = {"alpha": 0.271, "rate": 1.09}


def _ramp(slope: float):
    """The ramp as a height function (the return map's shift-invariant form of a slope)."""
    from .terrain import HeightFunction

    return HeightFunction(lambda x: slope * np.asarray(x), x_min=-3.0, x_max=80.0)


def passive_cycle_plan(model, scenario) -> GaitPlan:
    """The ``passive-cycle`` gait: the walker started on its passive cycle for the ramp."""
    from .analysis.poincare import fixed_point
    from .analysis.section import ReturnMap
    from .control import Passive

    slope = float(dict(scenario.terrain_options).get("slope", 0.05))
    if not slope < 0.0:
        raise ValueError(
            f"slope {slope:g}: a passive walker needs a downhill ramp (slope < 0, e.g. -0.0524 for "
            "3 degrees); it has no energy source on level or rising ground"
        )
    gamma = math.atan(-slope)
    alpha, rate = GUESS["alpha"], GUESS["rate"]
    x = np.array([gamma - alpha, 0.0, gamma + alpha, rate, 0.0, rate * math.cos(2.0 * alpha)])
    pmap = ReturnMap(model, Passive(model), terrain=_ramp(slope), mu=None, **SIMULATE)
    fp = fixed_point(pmap, pmap.project(x))
    if not fp.converged:
        raise ValueError(
            f"slope {slope:g}: no period-one passive cycle of {model.name} found from the 3-degree "
            f"cycle's start ({_residual_words(fp.residual)}); from it the cycle is found for slopes of "
            "-0.01 to -0.1"
        )
    n = model.n_links
    theta0, dtheta0 = fp.x[:n], fp.x[n : 2 * n]
    return GaitPlan(hold(np.zeros(model.n_inputs)), theta0, dtheta0, simulate=dict(SIMULATE))


def _passive(estimate, plan, scenario):
    from .control import Passive

    return Passive(estimate)


register_gait(
    "passive-cycle", passive_cycle_plan, terrains=("slope",), models=("compass-gait",),
    description="passive dynamic walking down a ramp, started on its period-one cycle (Goswami et al. 1998)",
)  # fmt: skip
register_controller(
    "passive", _passive, models=("compass-gait",), bandwidth=False,
    description="zero torque: passive dynamics (McGeer 1990)",
)  # fmt: skip
set_model_defaults("compass-gait", controller="passive", gait="passive-cycle", mu=None)


def _residual_words(residual: float) -> str:
    """The failed cycle search's residual in words: a NaN means the walk from the start did not complete a
    step (it fell before the section), not a number near zero."""
    if not math.isfinite(residual):
        return "the walk from it falls before completing a step"
    return f"residual {residual:.2g}"
