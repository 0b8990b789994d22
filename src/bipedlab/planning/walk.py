"""A walk planned step by step on the nominal model: stairs up or down, a mixed staircase, a ramp.

The planner designs step k from the state the designed step k-1 leaves after its impact and
from the terrain ahead as a sensor on the stance foot reads it (:meth:`Foothold.from_terrain`);
the plan is computed before the walk starts on the controller's nominal model (D28
in docs/decisions.md says why not online), so a terrain beyond the biped is refused before
the first step, with its limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validation as check
from ..gaits.reference import StepReference
from .planner import Foothold, Margins, PlanRefused, StepPlanner, planner_for

__all__ = ["WalkPlan", "plan_walk", "plan_slope_walk", "slope_design", "terrain_for", "default_tread",
           "design_grid"]  # fmt: skip


def default_tread(model) -> float:
    """The stride (and stair tread) the planner walks by default: 0.362 m on the small biped
    (the stair study's tread), scaled with the leg length on the others."""
    leg = sum(s.length for s in model.legs[0])
    return round(0.362 * leg / 0.634, 3)


@dataclass(frozen=True)
class WalkPlan:
    """A planned walk: the GaitPlan fields, the terrain, and each step's design.

    ``designs[0]`` is the starting step (Fig. 8); ``torso`` the largest touchdown torso lean
    used (0: vertical throughout); ``margin`` the smallest normalised margin of any step.
    """

    reference: StepReference
    theta0: np.ndarray
    dtheta0: np.ndarray
    outputs: np.ndarray
    terrain: object
    designs: tuple
    rises: tuple
    tread: float

    blend = 0.0

    @property
    def torso(self) -> float:
        return max(abs(d.torso) for d in self.designs)

    @property
    def margin(self) -> float:
        return min(d.score for d in self.designs)

    def gait_plan(self):
        from ..gaits.plan import GaitPlan

        return GaitPlan(self.reference, self.theta0, self.dtheta0, self.outputs, 0.0)


def terrain_for(rises=None, *, tread, slope=None, steps=20):
    """The terrain of a planned walk: a staircase of ``rises`` (one per stair; a uniform flight
    is ``(h,) * n``), treads ``tread`` deep, the first riser half a tread ahead of the start so
    that every foothold is mid-tread; or the ramp ``slope``."""
    from ..terrain import Slope, Staircase, Stairs

    d = check.positive("tread", tread)
    if slope is not None:
        return Slope(float(slope))
    rises = tuple(float(r) for r in rises)
    if len(set(rises)) == 1:
        h = rises[0]
        return Stairs(rise=abs(h), tread=d, start=0.5 * d, count=len(rises),
                      direction="up" if h > 0 else "down")  # fmt: skip
    return Staircase(rises, tread=d, start=0.5 * d)


#: Periodic designs on a rise grid, per (planner, tread): the mixed staircase's steps start
#: from their parameters interpolated in the rise (a continuation, so each is warm-started).
_GRIDS: dict = {}


def design_grid(planner: StepPlanner, tread, rises):
    """Periodic designs at ``rises`` (sorted), each warm-started from its neighbour toward 0."""
    rises = sorted(float(r) for r in rises)
    out = {}
    ups = [r for r in rises if r >= 0.0]
    downs = [r for r in rises if r < 0.0][::-1]
    for seq in (ups, downs):
        warm = None
        for r in seq:
            try:
                d = planner.design(r, tread, warm=warm)
            except PlanRefused:
                continue
            out[r] = d
            warm = d.params
    return out


def _interpolated(planner, tread, rise, grid):
    """The periodic design at ``rise``: exact if cached, else warm-started from the grid's
    nearest designs' interpolated parameters (a short search)."""
    keys = sorted(grid)
    if not keys:
        return planner.design(rise, tread)
    lo = [k for k in keys if k <= rise]
    hi = [k for k in keys if k >= rise]
    if lo and hi:
        a, b = lo[-1], hi[0]
        wgt = 0.0 if b == a else (rise - a) / (b - a)
        warm = (1 - wgt) * grid[a].params + wgt * grid[b].params
    else:
        warm = grid[lo[-1] if lo else hi[0]].params
    return planner.design(rise, tread, warm=warm, maxiter=60)


def plan_walk(model, *, rises=None, slope=None, tread=None, steps=20, mu=0.66, margins=None,
              torque_limit=None, start_knee=0.25) -> WalkPlan:
    """Plan a walk of ``steps`` steps on stairs (``rises``: one rise per stair, either sign; a
    number means a uniform flight) or on a ramp (``slope``), one stair per step.

    Raises :class:`PlanRefused` before any step when a stair or the ramp is beyond the biped
    (the message names the limit: the binding constraint and the feasible range found), and
    ValueError / TypeError naming the argument and its value before any work for a model that is not
    a 5-link Tzafestas biped (:data:`SLOPE_WALK`, or a model file walking as one), ``steps`` not a
    positive integer, neither or both of ``rises`` and ``slope``, a rise that is not a finite number
    (a uniform one: nonzero), an empty rise list, a non-finite slope or a tread that is not positive.
    """
    from ..control.computed_torque import torso_vertical_outputs

    check.model("model", model)
    _planned_model(model, "the step planner's walk")
    steps = check.count("steps", steps)
    d = default_tread(model) if tread is None else check.positive("tread", tread)
    if (rises is None) == (slope is None):
        raise ValueError(f"plan_walk takes rises (stairs) or slope (a ramp), one of them, got "
                         f"rises={rises!r}, slope={slope!r}")  # fmt: skip
    if slope is not None:
        slope = check.finite("slope", slope)
    elif (isinstance(rises, int | float | np.number) and not isinstance(rises, bool)) or (
            isinstance(rises, np.ndarray) and rises.ndim == 0):  # a number, a 0-d array included
        h = check.finite("rises", rises)
        if h == 0.0:
            raise ValueError("rises (a uniform flight's rise) must be a nonzero finite number (up positive, "
                             "down negative), got 0.0")  # fmt: skip
        rises = (h,) * steps
    else:
        if isinstance(rises, str | bytes) or not hasattr(rises, "__iter__"):
            raise TypeError(f"rises must be a number or a sequence of numbers (m, one per stair), "
                            f"got {rises!r}")
        rises = tuple(check.finite(f"rises[{k}]", r) for k, r in enumerate(rises))
        if not rises:
            raise ValueError("rises must hold at least one rise, got an empty sequence")
    planner = planner_for(model, mu, Margins() if margins is None else margins, torque_limit)
    if slope is not None:
        terrain = terrain_for(tread=d, slope=slope)
    else:
        terrain = terrain_for(rises, tread=d)
    # The footholds: mid-tread, one stair per step (one stride along a ramp).
    xs = d * np.arange(steps + 1)
    ys = np.asarray(terrain.height(xs), dtype=float)
    step_rises = np.diff(ys)
    # Every distinct rise first (the refusal comes before the walk): periodic designs.
    targets = {}
    if slope is not None:
        targets[None] = planner.design(float(slope) * d, d, slope=float(slope))
    else:
        distinct = sorted({round(float(r), 6) for r in step_rises})
        if len(distinct) <= 3:
            for r in distinct:
                targets[r] = planner.design(r, d)
        else:
            grid = _grid_for(planner, d, distinct)
            for r in distinct:
                targets[r] = grid.get(r) or _interpolated(planner, d, r, grid)
    designs = []
    tables = []
    x = 0.0
    state = None
    for k in range(steps):
        fh = Foothold.from_terrain(terrain, x, d)
        target = targets[None] if slope is not None else targets[round(float(step_rises[k]), 6)]
        if k == 0:
            th0, dth0, step = planner.start(fh, target, start_knee)
        else:
            step = planner.transition(state, fh, target)
            if step is None or not step.feasible:
                why = "no touchdown" if step is None else f"binding: {step.binding}, margin {step.score:.2f}"
                raise PlanRefused(
                    f"step {k + 1} (rise {step_rises[k - 1]:+.3f} m -> {step_rises[k]:+.3f} m) has no "
                    f"admissible transition on {model.name} at mu = {planner._mu_words()} ({why})"
                )
        designs.append(step)
        tables.append(step.table)
        state = (step.theta_plus, step.dtheta_plus)
        x += d
    return WalkPlan(StepReference(tuple(tables)), th0, dth0, torso_vertical_outputs(model), terrain,
                    tuple(designs), tuple(float(r) for r in step_rises), d)  # fmt: skip


def _grid_for(planner, d, rises):
    lo, hi = min(rises), max(rises)
    key = (id(planner), d)
    grid = _GRIDS.setdefault(key, {})
    step = 0.02 * planner.L / 0.634
    want = set(np.round(np.arange(math.floor(lo / step), math.ceil(hi / step) + 1) * step, 6))
    missing = sorted(r for r in want if r not in grid)
    if missing:
        grid.update(design_grid(planner, d, sorted(set(missing) | {0.0})))
    return grid


#: The bipeds the ramp gait is for (its settings per grade: :data:`bipedlab.planning.ramps.RAMP_DESIGNS`).
SLOPE_WALK = ("tzafestas-small", "tzafestas-human")


def slope_design(planner: StepPlanner, slope, *, q_h, q_k, swing_time, knee_time, knee_lift, lift_fraction,
                 stance_knee=0.0, torso=0.0, hip_raise=0.0, grade=False):
    """The periodic held-posture step on a ramp: the touchdown posture of eq. (60)-(61) with
    the swing foot ``slope`` x stride up (the stride follows from the posture; a fixed-point
    iteration on the rise), and the step-to-step fixed point (Chevallereau eq. (22)). Raises
    :class:`PlanRefused` when there is no periodic step or a margin is not met.

    ``stance_knee`` bends the stance knee at touchdown (the swing leg's inverse kinematics keeps
    the stride), ``torso`` leans the torso forward (rad; Tzafestas §4.3 (ii) keeps it vertical:
    on a climb a forward lean moves the centre of mass ahead of the stance foot, the gravity
    torque that pays for the height gained), ``hip_raise`` lifts the swing hip at mid-swing.
    ``grade``: return the design's smallest normalised margin, or where there is no periodic
    step the planner's graded penalty (-6 to -2: how close the step-to-step map came), instead
    of the design (a search's objective, which must not be flat where the planner refuses).
    """
    from ..gaits.tzafestas import touchdown_posture
    from .planner import _uniform_foothold

    s = check.finite("slope", slope)
    rise = 0.0
    for _ in range(60):
        th, stride = touchdown_posture(planner.model, q_h, q_k, rise)
        new = s * stride
        if abs(new - rise) < 1e-13:
            break
        rise = new
    fh = _uniform_foothold(rise, stride, s)
    p = np.array([th[0], stance_knee, swing_time, knee_time, knee_lift, lift_fraction, hip_raise], float)
    d, why, pen = planner._cycle(p, float(torso), fh, 1.2 * math.sqrt(planner.L / 0.634))
    if grade:  # the design's own grade (a search's, where it refuses): its score, or how far off
        return d.score if d is not None else pen
    if d is None:
        raise PlanRefused(f"slope {s:+.3f} has no periodic step for {planner.model.name} at mu = "
                          f"{planner._mu_words()} ({why}; stride {stride:.3f} m)")  # fmt: skip
    if not d.feasible:
        raise PlanRefused(f"slope {s:+.3f} is beyond {planner.model.name} at mu = {planner._mu_words()} "
                          f"(binding: {d.binding}, margin {d.score:.2f})")  # fmt: skip
    return d, stride


def _planned_model(model, what):
    """The catalogue biped ``model`` walks as (its base: a model of one's own plans for itself with its
    base's settings), if it is one the step planner's walks are for (:data:`SLOPE_WALK`), else a
    ValueError naming it."""
    from ..models import base_of

    base = base_of(model.name)
    if base not in SLOPE_WALK:
        who = repr(base) if base == model.name else f"{model.name!r} (walking as {base!r})"
        step = ("; a 5-link biped's periodic step on uniform ground: StepPlanner(model).design(rise, "
                "stride)" if model.n_links == 5 else "")  # fmt: skip
        raise ValueError(f"{what} is for the 5-link bipeds {' and '.join(SLOPE_WALK)} (and model files "
                         f"walking as them), whose settings and strides it is measured with, not {who}. "
                         f"{check.walks_instead(model)}{step}")  # fmt: skip
    return base


def plan_slope_walk(model, slope, *, steps=20, mu=0.66, margins=None, **settings) -> WalkPlan:
    """Plan ``steps`` steps up or down the ramp ``slope`` (rise over run): the periodic step
    (:func:`slope_design`), a starting step from the upright posture landing on it (Fig. 8),
    then each step planned from the designed post-impact state of the one before
    (:meth:`StepPlanner.transition`) and the terrain ahead (:meth:`Foothold.from_terrain`).

    The family's settings are the walk-verified ones of the biped at that grade
    (:data:`bipedlab.planning.ramps.RAMP_DESIGNS`, interpolated between whole percents), overridden
    by ``settings`` (keywords of :func:`slope_design`, and ``start_knee``: the starting step's
    swing-knee bend). Without ``settings``, a grade beyond the walk-verified range is refused
    before the first step, naming the limit (:data:`~bipedlab.planning.ramps.RAMP_LIMITS`). A model
    that is not one of :data:`SLOPE_WALK` (or walks as one), a non-finite ``slope`` or ``steps`` not a
    positive integer is a ValueError / TypeError naming it, before any work.
    """
    from ..control.computed_torque import torso_vertical_outputs
    from ..terrain import Slope
    from . import ramps

    check.model("model", model)
    base = _planned_model(model, "the ramp gait")  # a model of one's own walks its base's settings
    s = check.finite("slope", slope)
    steps = check.count("steps", steps)
    planner = planner_for(model, mu, Margins() if margins is None else margins)
    table = ramps.ramp_settings(base, s)
    if table is None and not settings:
        _refuse_ramp(base, s, planner)
    opts = {**ramps.WALKING, **(table or {}), **settings}
    start_knee = opts.pop("start_knee")
    target, stride = slope_design(planner, s, **opts)
    terrain = Slope(s)
    designs, tables = [], []
    x = 0.0
    th0 = dth0 = state = None
    for k in range(steps):
        fh = Foothold.from_terrain(terrain, x, stride, behind=stride + 0.3)  # the trailing foot's too
        if k == 0:
            th0, dth0, step = planner.start(fh, target, start_knee)
            foot = model.engine.swing_foot(th0)
            if foot[1] < float(terrain.height(foot[0])):
                raise PlanRefused(f"slope {s:+.3f}: the starting posture's swing foot (knee bent "
                                  f"{start_knee:.3f} rad) is below the ramp")  # fmt: skip
        else:
            step = planner.transition(state, fh, target)
            if step is None:
                raise PlanRefused(f"step {k + 1} on slope {slope:+.3f}: no touchdown from the planned state")
        designs.append(step)
        tables.append(step.table)
        state = (step.theta_plus, step.dtheta_plus)
        x += stride
    return WalkPlan(StepReference(tuple(tables)), th0, dth0, torso_vertical_outputs(model), terrain,
                    tuple(designs), tuple(float(slope) * stride for _ in designs), stride)  # fmt: skip


# -- registrations: the ``slope`` terrain and the ``planned`` gait ----------------------------------
def _refuse_ramp(name, slope, planner):
    """Raise :class:`PlanRefused` for a grade outside the walk-verified range of ``name``."""
    from . import ramps

    grades = ramps.tabulated(name)
    if not grades:
        raise PlanRefused(f"slope {slope:+.3f}: no walk-verified ramp design for {name}")
    (lo, why_lo), (hi, why_hi) = ramps.RAMP_LIMITS.get(name, ((grades[0], ""), (grades[-1], "")))
    why = why_hi if slope > hi else why_lo
    where = "beyond" if slope > hi or slope < lo else "inside a gap of"
    raise PlanRefused(
        f"slope {slope:+.3f} is {where} {name}'s ramps at mu = {ramps.MU:g} (walk-verified "
        f"{lo:+.2f} to {hi:+.2f}: {ramps.verified_words(planner)}"
        + (f"; beyond: {why}" if why else "") + ")"
    )


def _slope_terrain(values, scenario):
    from ..terrain import Slope

    return Slope(values["slope"])


def _planned_gait(model, scenario):
    """The planner's walk at the scenario's mu: on its ramp (:func:`plan_slope_walk`), or over any
    other terrain registered for this gait (``bumps``, a user's height function) by
    :func:`bipedlab.planning.terrain_walk.plan_terrain_walk`."""
    steps = scenario.steps if scenario.steps is not None else 40
    if scenario.terrain != "slope":
        from .terrain_walk import plan_terrain_walk

        bad = sorted(set(scenario.gait_options) - {"start_knee"})
        if bad:  # each step's settings are the ramp table's at its grade: only the start's knee is free
            raise ValueError(f"gait_options {', '.join(map(repr, bad))}: not options of the planned walk "
                             f"over terrain {scenario.terrain!r} (its option there: start_knee)")  # fmt: skip
        wp = plan_terrain_walk(model, scenario.terrain_object(), steps=steps + 2, mu=scenario.mu,
                               **scenario.gait_options)  # fmt: skip
        return wp.gait_plan()
    slope = dict(scenario.terrain_options).get("slope", 0.05)
    wp = plan_slope_walk(model, slope, steps=steps + 2, mu=scenario.mu, **scenario.gait_options)
    return wp.gait_plan()


def _register():
    from .. import _validation as chk
    from ..scenario import register_gait
    from ..terrain_registry import TerrainOption, register_terrain

    register_gait(
        "planned", _planned_gait, terrains=("slope",), models=tuple(SLOPE_WALK),
        description="the step planner (bipedlab.planning): held-posture steps planned on the ramp or the "
                    "profile ahead",
    )  # fmt: skip
    register_terrain(
        "slope", _slope_terrain,
        options=[TerrainOption("slope", 0.05, check=lambda v: _slope_value(chk.finite("slope", v)),
                               help="ramp grade, rise over run, either sign (default 0.05)")],
        description="a ramp y = slope x (contact monitors use its normal)",
    )  # fmt: skip
    from .terrain_walk import register_bumps

    register_bumps()


def _slope_value(v):
    if abs(v) > 1.0:
        raise ValueError(f"slope must be within [-1, 1] (rise over run), got {v!r}")
    return v
