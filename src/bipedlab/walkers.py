"""RABBIT and Yang's kneeless biped in the scenario registry: their papers' gaits and laws.

Registered on import of :mod:`bipedlab.scenario`, so that ``bipedlab walk --model rabbit``
and ``bipedlab walk --model yang-kneeless`` walk under their papers' controllers by default
(:data:`bipedlab.scenario.MODEL_DEFAULTS`):

The gaits:

``chevallereau-path`` (rabbit, flat)
    The designed path q_r(s) of the Chevallereau studies (:func:`bipedlab.paths.reference_path`:
    the quartic of :func:`bipedlab.paths.design_path` for ``REFERENCE_SPEC``, Chevallereau et
    al. 2004 §III.A, §VI), started on the path at s = 0 with s_dot(0) = s_dot_c, the cyclic
    motion's eq. (40) (``gait_options``: ``sdot0`` for another start). It is a geometric
    path, for the path-tracking laws only: the time-indexed trackers (``ct``, ``pd``, ``smc``)
    are refused on RABBIT (tracking q_r(s*(t)) against the clock leaves the unactuated
    rotation free, and it slips or lifts off within a few steps; Chevallereau §I, §III.B).
``yang`` (yang-kneeless, flat)
    Yang's desired gait eq. (23)-(24) (:mod:`bipedlab.gaits.yang`) from its state at t = 0;
    the support exchanges at t = kT, T = 0.64 s (Yang §III), through the rigid impact map
    (which has the form of Yang's eq. (20), (22)); the swing foot scrapes the ground by design
    (a kneeless biped), so no touchdown guard is used. Yang's biped walks on level ground
    only: it is refused on stairs.

The controllers:

``time-scaling`` (rabbit, ``chevallereau-path``)
    :class:`~bipedlab.control.time_scaling.TimeScaling`, Chevallereau et al. 2004 §III.B,
    eq. (26)-(30), with the finite-time feedback (27). ``controller_options``: ``nu``,
    ``eps``, ``at_impact``, ``singular_tol``, ``sdot0``, ``law``.
``path-ct`` (rabbit, ``chevallereau-path``)
    Computed torque on the same path: the time-scaling law with the feedback of eq. (52),
    K_p = lambda^2, K_v = 2 lambda from ``bandwidth`` (``kp``/``kv`` options override), as
    Chevallereau §VI.B.
``path-tracking`` (tzafestas-small, tzafestas-human; ``tzafestas-stairs``, ``tzafestas``)
    :class:`~bipedlab.control.path_tracking.PathTracking`, Chevallereau et al. 2004 §III.B, eq.
    (28)-(31), on a geometric path of all five angles built from the gait itself
    (:mod:`bipedlab.gaits.stair_path`): the gait's time-indexed reference is walked once on the
    controller's nominal model under computed torque (lambda = 150, mu = 0.66), each of its first
    ``path_steps`` (12) steps becomes a path q_r(s), s = t / T (on stairs with the tabulated rise's
    settings, :func:`bipedlab.gaits.stair_path.design_path`; on level ground smoothed on ``knots``
    (8) intervals); s_ddot from the unactuated row, s_dot projected (31) at each impact. The feedback
    (``law``) is ``sliding-mode`` by default (Tzafestas et al. 1996's surface e_dot + lambda e,
    boundary layer ``phi``, lambda = the scenario's bandwidth), or ``computed-torque`` (52) (K_p =
    lambda^2, K_v = 2 lambda), or ``finite-time`` (27). ``controller_options``: ``law``, ``phi``,
    ``k``, ``kp``, ``kv``, ``nu``, ``eps``, ``at_impact``, ``knots``, ``path_steps``.
``adaptive`` (yang-kneeless, ``yang``)
    :class:`~bipedlab.control.adaptive.AdaptiveInverseDynamics`, Yang §II, §IV.1: K_p =
    lambda^2, K_v = 2 lambda from ``bandwidth`` (Yang's K_p = 10, K_v = 6.325 are lambda =
    sqrt(10), the model's default bandwidth), Gamma^-1 = 0.14, Q = 10^4, dead zone 0.2 s
    (options passed through).
``slotine-li`` (yang-kneeless, ``yang``)
    :class:`~bipedlab.control.adaptive.SlotineLi` (Slotine & Li 1987), the comparison Yang's
    conclusion invites.

``ct`` also drives Yang's biped (tracking the link angles of Yang's gait; at the model's
default lambda = sqrt(10), Yang's gains, it walks; at lambda = 150 the jump of the desired gait
at each exchange lifts the stance foot).
"""

from __future__ import annotations

import numpy as np

from .gaits.plan import GaitPlan
from .scenario import register_controller, register_gait, set_model_defaults

__all__ = ["path_plan", "yang_plan"]


def path_plan(model, scenario) -> GaitPlan:
    """The ``chevallereau-path`` gait: the designed path started on its cycle, s_dot(0) = s_dot_c of
    Chevallereau et al. 2004 eq. (40) (module docstring)."""
    from . import _validation as check
    from .analysis import CyclicAnalysis
    from .paths import Q_FROM_THETA, reference_path

    opts = dict(scenario.gait_options)
    sdot0 = opts.pop("sdot0", None)
    if opts:
        raise ValueError(f"gait 'chevallereau-path' takes gait_options sdot0 only, got {', '.join(opts)}")
    path = reference_path(model.name.split("~")[0])
    if sdot0 is None:
        sdot0 = CyclicAnalysis(model, path, mu=None, n=401).sdot_cycle  # eq. (40)
    sdot0 = check.positive("gait_options sdot0", sdot0)
    R = model.engine.layouts[0].R
    outputs = np.vstack([R[0], Q_FROM_THETA[:4]])  # the unactuated row stays; q1..q4 tracked
    return GaitPlan(
        None, path.theta(0.0), path.dtheta(0.0) * sdot0, outputs, 0.0, path=path,
        labels=("q1", "q2", "q3", "q4"),
    )  # fmt: skip


def yang_plan(model, scenario) -> GaitPlan:
    """The ``yang`` gait: Yang's eq. (23)-(24), exchanges at t = kT (module docstring)."""
    from . import _validation as check
    from .gaits import yang as gait
    from .sim.simulate import TimedExchange

    opts = dict(scenario.gait_options)
    period = check.positive("gait_options period", opts.pop("period", gait.PERIOD))
    if opts:
        raise ValueError(f"gait 'yang' takes gait_options period only, got {', '.join(opts)}")
    th0, dth0 = gait.initial_state()
    return GaitPlan(
        gait.reference(period), th0, dth0, np.eye(3), 0.0,
        simulate={"exchange": TimedExchange(period)},
        labels=("theta_stance", "theta_trunk", "theta_swing"),
    )  # fmt: skip


def _time_scaling(estimate, plan: GaitPlan, scenario):
    from .control.time_scaling import TimeScaling

    opts = dict(scenario.controller_options)
    if opts.get("law") == "computed-torque":
        opts.setdefault("kp", scenario.bandwidth**2)
        opts.setdefault("kv", 2.0 * scenario.bandwidth)
    return TimeScaling(estimate, plan.path, **opts)


def _path_ct(estimate, plan: GaitPlan, scenario):
    from .control.time_scaling import TimeScaling

    opts = {"kp": scenario.bandwidth**2, "kv": 2.0 * scenario.bandwidth, **scenario.controller_options}
    if opts.setdefault("law", "computed-torque") != "computed-torque":
        raise ValueError(f"controller 'path-ct' is the law computed-torque (52), not law={opts['law']!r}")
    return TimeScaling(estimate, plan.path, **opts)


def _path_tracking(estimate, plan: GaitPlan, scenario):
    from . import _validation as check
    from .control.path_tracking import PathTracking
    from .gaits import stair_path

    opts = dict(scenario.controller_options)
    knots = int(check.positive("controller_options knots", opts.pop("knots", stair_path.KNOTS)))
    n = int(check.positive("controller_options path_steps", opts.pop("path_steps", 12)))
    rise = scenario.stair_height
    if scenario.terrain == "stairs":
        if isinstance(rise, tuple) and len(set(rise)) > 1:
            raise ValueError("controller 'path-tracking' walks a uniform flight: one stair_height")
        rise = rise[0] if isinstance(rise, tuple) else rise
        path, _, _ = stair_path.design_path(estimate, rise, scenario.stair_tread, steps=n, plan=plan)
    else:
        path, _ = stair_path.path_of_plan(estimate, plan, scenario.terrain_object(), steps=n, knots=knots)
    lam = scenario.bandwidth
    opts.setdefault("law", "sliding-mode")
    opts = {"lam": lam, "kp": lam**2, "kv": 2.0 * lam, **opts}
    return PathTracking(estimate, path, **opts)


def _adaptive(estimate, plan: GaitPlan, scenario):
    from .control.adaptive import AdaptiveInverseDynamics

    opts = {"kp": scenario.bandwidth**2, "kv": 2.0 * scenario.bandwidth, **scenario.controller_options}
    return AdaptiveInverseDynamics(estimate, plan.reference, **opts)


def _slotine_li(estimate, plan: GaitPlan, scenario):
    from .control.adaptive import SlotineLi

    return SlotineLi(estimate, plan.reference, **scenario.controller_options)


register_gait(
    "chevallereau-path", path_plan, terrains=("flat",), models=("rabbit",),
    description="Chevallereau §III.A, §VI: the designed path q_r(s), started on its cycle (eq. (40))",
)  # fmt: skip
register_gait(
    "yang", yang_plan, terrains=("flat",), models=("yang-kneeless",),
    description="Yang §III eq. (23)-(24): exchanges at t = kT, T = 0.64 s",
)  # fmt: skip
register_controller(
    "time-scaling", _time_scaling, models=("rabbit",), gaits=("chevallereau-path",), bandwidth=False,
    description="path tracking by time scaling (Chevallereau §III.B, eq. (30); law=computed-torque: (52))",
)  # fmt: skip
register_controller(
    "path-ct", _path_ct, models=("rabbit",), gaits=("chevallereau-path",),
    description="computed torque on the path q_r(s(t)) (Chevallereau §VI.B, eq. (52)), K_p = lambda^2",
)  # fmt: skip
register_controller(
    "path-tracking", _path_tracking, models=("tzafestas-small", "tzafestas-human"),
    gaits=("tzafestas-stairs", "tzafestas"),
    description="path tracking of the gait's nominal motion q_r(s), s_ddot from the unactuated row "
                "(Chevallereau §III.B, eq. (30)); law=sliding-mode (default), computed-torque, finite-time",
)  # fmt: skip
register_controller(
    "adaptive", _adaptive, models=("yang-kneeless",), gaits=("yang",),
    description="adaptive inverse dynamics (Yang §II, eq. (8)-(16))",
)  # fmt: skip
register_controller(
    "slotine-li", _slotine_li, models=("yang-kneeless",), gaits=("yang",), bandwidth=False,
    description="Slotine-Li passivity-based adaptive control (Slotine & Li 1987)",
)  # fmt: skip
set_model_defaults("rabbit", controller="time-scaling", gait="chevallereau-path")
# The human-sized biped's stairs: Tzafestas's 0.362 m scaled by the legs' ratio (0.933 / 0.634 m),
# the tread its stair designs are tabulated at (gaits/stair_designs.py; docs/planner.md).
set_model_defaults("tzafestas-human", stair_tread=0.533)
# Yang's paper assumes the stance foot never slips (no friction model): infinite friction.
# lambda = sqrt(10): Yang's gains K_p = 10 I, K_v = 6.325 I are K_p = lambda^2, K_v = 2 lambda.
set_model_defaults(
    "yang-kneeless", controller="adaptive", gait="yang", mu=None, bandwidth=float(np.sqrt(10.0))
)
