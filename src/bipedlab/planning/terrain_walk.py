"""A walk planned step by step over a user height function: bumps, an undulating ground, any
gentle enough profile y = H(x) (Tzafestas et al. 1996 §4.3: "any anomalous surface" given the
means to measure the height difference each time).

Each step is designed from what a sensor on the stance foot reads of the ground ahead
(:meth:`~bipedlab.planning.planner.Foothold.from_terrain`): the next foothold's height and
distance and the profile between the feet. The foothold is where the periodic ramp step of the
*local* grade lands, the grade being the chord between the stance foot and that foothold; the
stride depends on the grade (the touchdown posture of Tzafestas eq. (60)-(61) meets the ground
further or nearer as it rises), so the two are found together by a fixed-point iteration
(:func:`local_step`). The step's design is the ramp table's at that grade
(:func:`bipedlab.planning.ramps.ramp_settings`, :func:`~bipedlab.planning.walk.slope_design`),
and the step itself is planned by :meth:`~bipedlab.planning.planner.StepPlanner.transition` from
the state the step before leaves: its clearance checked over the real profile between the feet
(the height function's own heights, not a ramp), its impact (Chevallereau et al. 2004 eq. (20),
(23)) and its single-support reaction (eq. (13)) in the frames of the local ground normals under
the stance foot and at the foothold.

The plan is made before the walk (D28 in docs/decisions.md), so a profile with a step beyond the
biped is refused before the first step (:class:`~bipedlab.planning.planner.PlanRefused`), naming
the step, its local grade and rise, what failed and the limit (the walk-verified ramp range,
:data:`~bipedlab.planning.ramps.RAMP_LIMITS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validation as check
from ..gaits.reference import StepReference
from .planner import Foothold, Margins, PlanRefused, planner_for
from .walk import WalkPlan, _planned_model, slope_design

__all__ = ["TerrainWalkPlan", "plan_terrain_walk", "local_step", "bumps", "random_profile"]


@dataclass(frozen=True)
class TerrainWalkPlan(WalkPlan):
    """A :class:`~bipedlab.planning.walk.WalkPlan` over a height function, with each step's
    local grade (chord rise over stride), stride (m) and stance-foot x (m) (``rises`` holds
    each step's rise; ``tread`` the mean stride)."""

    grades: tuple = ()
    strides: tuple = ()
    stance_x: tuple = ()


# -- profiles ----------------------------------------------------------------------------------
def _length(steps, model_stride=0.55):
    return max(20.0, 5.0 + model_stride * float(steps))


def bumps(amplitude=0.02, wavelength=1.0, start=0.5, *, length=20.0, resolution=1e-3):
    """Sinusoidal ground from level: H(x) = A (1 - cos(2 pi (x - start) / L)) for x >= start,
    0 before (peak-to-peak 2A; the steepest grade 2 pi A / L; the join at ``start`` is smooth).

    ``amplitude`` A (m, finite, |A| <= 0.25; negative: a dip first), ``wavelength`` L (m, at
    least ``SAMPLES_PER_WAVELENGTH`` samples of ``resolution``: 0.02 m at 1 mm), ``start`` (m,
    finite), tabulated to ``length`` m (a :class:`bipedlab.terrain.HeightFunction`).
    """
    from ..terrain import HeightFunction

    a, lam, x0 = _bump_values(amplitude, wavelength, start)
    _resolved("bump_wavelength", lam, lam, resolution)
    k = 2.0 * math.pi / lam

    def h(x):
        x = np.asarray(x, dtype=float)
        return np.where(x >= x0, a * (1.0 - np.cos(k * (x - x0))), 0.0)

    return HeightFunction(h, -2.0, max(float(length), x0 + 1.0), resolution)


def random_profile(seed, amplitude=0.02, wavelength=1.5, start=0.5, *, count=3, length=20.0, resolution=1e-3):
    """A seeded smooth random ground: ``count`` sines of wavelengths drawn in [0.6, 1.6] x
    ``wavelength``, random phases, amplitudes drawn and scaled so that their sum of absolute
    amplitudes is ``amplitude``; faded in over one ``wavelength`` after ``start`` (level before,
    the fade 0.5 (1 - cos), so the join is smooth)."""
    from ..terrain import HeightFunction

    a, lam, x0 = _bump_values(amplitude, wavelength, start)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"random profile seed must be an integer, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    n = int(count)
    if n < 1:
        raise ValueError(f"random profile count must be a positive integer, got {count!r}")
    lams = lam * rng.uniform(0.6, 1.6, n)
    _resolved("bump_wavelength", lam, float(lams.min()), resolution)
    phases = rng.uniform(0.0, 2.0 * math.pi, n)
    amps = rng.uniform(0.5, 1.0, n)
    amps *= a / amps.sum()

    def h(x):
        x = np.asarray(x, dtype=float)
        u = np.clip((x - x0) / lam, 0.0, 1.0)
        fade = 0.5 * (1.0 - np.cos(math.pi * u))
        waves = zip(amps, lams, phases, strict=True)
        s = sum(ai * np.sin(2.0 * math.pi * (x - x0) / li + pi) for ai, li, pi in waves)
        return np.where(x >= x0, fade * s, 0.0)

    return HeightFunction(h, -2.0, max(float(length), x0 + 1.0), resolution)


def _amplitude(value):
    a = check.finite("bump_amplitude", value)
    if abs(a) > 0.25:
        raise ValueError(f"bump_amplitude must be within [-0.25, 0.25] m, got {value!r}")
    return a


def _wavelength(value):
    return check.positive("bump_wavelength", value)


#: The fewest table samples a wavelength of the ground spans: linear interpolation between samples h apart
#: misses a sine of wavelength L by up to A (pi h / L)^2 / 2, 1.2 % of its amplitude at 20 samples, while a
#: wavelength near the sample spacing aliases (at 1e-6 m a 1 mm table reads level ground, and a walk
#: "over" such bumps would be a flat walk under another name).
SAMPLES_PER_WAVELENGTH = 20


def _resolved(field, value, shortest, resolution):
    """Refuse a profile whose shortest wavelength ``shortest`` (m) the table of ``resolution`` (m) cannot
    represent (:data:`SAMPLES_PER_WAVELENGTH`), naming ``field`` and its ``value``."""
    need = SAMPLES_PER_WAVELENGTH * float(resolution)
    if shortest < need:
        what = "" if shortest == value else f" (its shortest sine {shortest:.3g} m)"
        samples = f"{SAMPLES_PER_WAVELENGTH} samples of the {resolution:g} m height table"
        raise ValueError(f"{field} must be at least {need:g} m ({samples}) to be walked as bumps, "
                         f"got {value!r}{what}")  # fmt: skip


def _start(value):
    return check.finite("bump_start", value)


def _bump_values(amplitude, wavelength, start):
    return _amplitude(amplitude), _wavelength(wavelength), _start(start)


# -- the planner's walk ------------------------------------------------------------------------
def local_step(model, terrain, x, grade=0.0, *, iterations=60, tol=1e-12):
    """The periodic ramp step of the local grade from a stance foot at world ``x``: the grade s
    between the stance foot and the foothold, the stride d and the rise, and the ramp table's
    settings at s. d is the stride of the touchdown posture (Tzafestas eq. (60)-(61) with the
    table's q_h, q_k at s) whose foot is ``rise`` up, and rise = H(x + d) - H(x): the stride
    depends on the grade and the grade on where the foot lands, so d solves
    F(d) = stride(s(d), rise(d)) - d = 0, by iteration from ``grade`` (a contraction on gentle
    ground), else by bisection of the sign change of F nearest the iteration's first stride
    (where the table's settings change fast with the grade the iteration can cycle).

    Returns (s, d, rise, settings); settings is None where s is outside the ramp table (the
    walk-verified range; the foothold is then the one the nearest tabulated grade's posture
    reaches, to name the grade). Raises PlanRefused where no stride lands on the ground.
    """
    from ..gaits.tzafestas import touchdown_posture
    from ..models import base_of
    from . import ramps

    base = base_of(model.name)  # a model of one's own: its base's ramp table
    y0 = float(terrain.height(x))
    grades = ramps.tabulated(base)
    lo, hi = grades[0], grades[-1]

    def stride(s, rise):
        opts = {**ramps.WALKING, **ramps.ramp_settings(base, min(max(s, lo), hi))}
        try:
            return touchdown_posture(model, opts["q_h"], opts["q_k"], rise)[1]
        except ValueError:  # the ground there is beyond the posture's reach
            return None

    def F(d):
        rise = float(terrain.height(x + d)) - y0
        got = stride(rise / d, rise)
        return None if got is None else got - d

    s, rise = float(grade), 0.0
    first = d = stride(s, rise)
    for _ in range(int(iterations)):
        if d is None:
            break
        rise = float(terrain.height(x + d)) - y0
        s = rise / d
        new = stride(s, rise)
        if new is not None and abs(new - d) < tol:
            d = new
            return s, d, rise, ramps.ramp_settings(base, s)
        d = new
    # Bisection: the sign changes of F on a 2 mm grid from 0.3 to 1.2 leg lengths, the root
    # nearest the first stride (the one the iteration started from) taken.
    leg = model.leg_length
    grid = np.arange(0.3 * leg, 1.2 * leg, 2e-3)
    vals = [F(g) for g in grid]
    roots = []
    for i in range(grid.size - 1):
        a, fa, b, fb = grid[i], vals[i], grid[i + 1], vals[i + 1]
        if fa is None or fb is None or fa * fb > 0.0:
            continue
        for _ in range(60):
            m = 0.5 * (a + b)
            fm = F(m)
            if fm is None:
                break
            a, fa, b, fb = (m, fm, b, fb) if fa * fm > 0.0 else (a, fa, m, fm)
        roots.append(0.5 * (a + b))
    if not roots:
        reach = "out of the touchdown posture's reach" if any(v is None for v in vals) else "never met"
        raise PlanRefused(f"no foothold from x = {x:.3f} m: the ground ahead is {reach} (the local grade "
                          f"near {s:+.2%})")  # fmt: skip
    ref = first if first is not None else 0.6 * leg
    d = min(roots, key=lambda r: abs(r - ref))
    rise = float(terrain.height(x + d)) - y0
    s = rise / d
    return s, d, rise, ramps.ramp_settings(base, s)


class _Finite:
    """A terrain read through a check: where a user's terrain returns NaN or inf (a height function
    undefined there), the walk is refused naming the method and x, not planned on NaN (whose comparisons
    are all false: a foothold "never met", a silent NaN margin)."""

    def __init__(self, terrain):
        self.terrain = terrain

    def _read(self, what, x):
        v = getattr(self.terrain, what)(x)
        arr = np.asarray(v, dtype=float)
        if not np.isfinite(arr).all():
            k = int(np.argwhere(~np.isfinite(arr.reshape(-1)))[0][0])
            at = float(np.asarray(x, dtype=float).reshape(-1)[k if np.ndim(x) else 0])
            raise ValueError(f"terrain.{what}(x) must be finite where the walk reads it, got "
                             f"{float(arr.reshape(-1)[k])} at x = {at:.6g} m "
                             f"(terrain {self.terrain!r})")  # fmt: skip
        return v

    def height(self, x):
        return self._read("height", x)

    def gradient(self, x):
        return self._read("gradient", x)


def plan_terrain_walk(model, terrain, *, steps=20, mu=0.66, margins=None, start_knee=None,
                      strict=True) -> TerrainWalkPlan:
    """Plan ``steps`` steps over ``terrain`` (any :class:`bipedlab.terrain.AbstractTerrain` with
    a gentle enough profile: a :class:`~bipedlab.terrain.HeightFunction`, a ramp), the stance
    foot starting at x = 0 upright (Fig. 8).

    Step k: the foothold where the periodic step of the local grade lands (:func:`local_step`);
    the periodic design at that grade with the ramp table's settings (:func:`slope_design`); the
    step planned from the post-impact state the step before leaves onto the foothold as a sensor
    reads it (:meth:`~bipedlab.planning.planner.StepPlanner.transition`): clearance over the
    terrain's own profile, impact and reaction in the local normals' frames, every margin met.

    Raises
    ------
    PlanRefused
        Before any step is walked, naming the step, its local grade and rise, what failed and the
        limit: a local grade outside the walk-verified ramp range
        (:data:`~bipedlab.planning.ramps.RAMP_LIMITS`), no periodic design at the grade, or a step
        whose transition misses a margin. ``strict=False`` keeps a step whose transition misses a
        margin (its ``Design`` says which) instead of refusing: to measure how conservative a
        refusal is by walking it; the ``planned`` gait never does.
    ValueError, TypeError
        Naming the argument and its value: a model that is not a 5-link Tzafestas biped, ``steps`` not
        a positive integer, ``terrain`` without ``height`` and ``gradient``, or a terrain that returns
        NaN or inf where the walk reads it (the start first).
    """
    from ..control.computed_torque import torso_vertical_outputs
    from . import ramps

    check.model("model", model)
    base = _planned_model(model, "the planned walk")  # a model of one's own walks its base's settings
    steps = check.count("steps", steps)
    if not hasattr(terrain, "height") or not hasattr(terrain, "gradient"):
        raise ValueError(f"terrain must be a bipedlab terrain (height and gradient), got {terrain!r}")
    plan_terrain = terrain  # the plan keeps the terrain given; the planner reads it checked
    terrain = _Finite(terrain)
    terrain.height(0.0), terrain.gradient(0.0)  # the start, before any work
    if margins is None:
        # The clearance the ramp table's designs were walk-verified with (5 mm through mid-swing,
        # ramps.CLEARANCE), not the planner's default 1.5 % of the leg: those designs meet the
        # latter with ~0 to spare on the ramp itself (its binding margin there), so any curvature
        # of the ground would refuse them on a fraction of a millimetre (D74 (rough)).
        leg = model.leg_length
        margins = Margins(clearance=ramps.CLEARANCE / leg)
    planner = planner_for(model, mu, margins)
    (lo, why_lo), (hi, why_hi) = ramps.RAMP_LIMITS[base]
    limit = (f"the limit: local grades {lo:+.0%} to {hi:+.0%}, the walk-verified ramp range of {base} "
             f"at mu = {ramps.MU:g} ({ramps.verified_words(planner)})")  # fmt: skip

    def where(k, x, s, rise, d):
        return (f"step {k + 1} (stance foot at x = {x:.3f} m: local grade {s:+.2%}, rise {rise:+.4f} m "
                f"over a stride of {d:.3f} m)")  # fmt: skip

    designs, tables, grades, strides, rises, xs = [], [], [], [], [], []
    x = 0.0
    s = float(terrain.gradient(0.0))
    th0 = dth0 = state = None
    for k in range(steps):
        try:
            s, d, rise, table = local_step(model, terrain, x, s)
        except PlanRefused as err:
            raise PlanRefused(f"step {k + 1}: {err}; {limit}") from None
        if table is None:
            why = why_hi if s > hi else why_lo
            raise PlanRefused(f"{where(k, x, s, rise, d)} is beyond {base}'s ramps: {limit}"
                              + (f"; beyond it: {why}" if why else ""))  # fmt: skip
        opts = {**ramps.WALKING, **table}
        knee = opts.pop("start_knee") if start_knee is None else float(start_knee)
        opts.pop("start_knee", None)
        try:
            target, stride = slope_design(planner, s, **opts)
        except PlanRefused as err:
            raise PlanRefused(f"{where(k, x, s, rise, d)}: {err}; {limit}") from None
        fh = Foothold.from_terrain(terrain, x, stride, behind=stride + 0.3)  # the trailing foot's too
        if k == 0:
            th0, dth0, step = planner.start(fh, target, knee)
            foot = model.engine.swing_foot(th0)
            if foot[1] < float(terrain.height(foot[0])):
                raise PlanRefused(f"{where(k, x, s, rise, d)}: the starting posture's swing foot (knee "
                                  f"bent {knee:.3f} rad) is below the ground")  # fmt: skip
            # The starting step is checked on the motions that decide a walk (its clearance
            # margin near lift-off is negative by construction from the upright start, as on the
            # ramps: the foot leaves the ground there): its impact, and the foot never below.
            hard = {m: v for m, v in step.margins.items() if not m.startswith("swing-foot")}
            if min(hard.values()) < 0.0 or step.margins["swing-foot clearance"] < -1.0:
                raise PlanRefused(f"{where(k, x, s, rise, d)}: the starting step is not admissible "
                                  f"({_failed(step)}); {limit}")  # fmt: skip
        else:
            step = planner.transition(state, fh, target)
            if step is None:
                raise PlanRefused(f"{where(k, x, s, rise, d)}: no touchdown from the planned state; {limit}")
            if strict and not step.feasible:
                raise PlanRefused(f"{where(k, x, s, rise, d)} has no admissible step from the state the "
                                  f"step before leaves ({_failed(step)}); {limit}")  # fmt: skip
        designs.append(step)
        tables.append(step.table)
        grades.append(s)
        strides.append(stride)
        rises.append(fh.rise)  # the foothold's height over the stance foot, as Foothold.from_terrain reads it
        xs.append(x)
        state = (step.theta_plus, step.dtheta_plus)
        x += stride
    return TerrainWalkPlan(StepReference(tuple(tables)), th0, dth0, torso_vertical_outputs(model),
                           plan_terrain, tuple(designs), tuple(rises), float(np.mean(strides)), tuple(grades),
                           tuple(strides), tuple(xs))  # fmt: skip


def _failed(step):
    """The binding constraint of a refused step, in words (the clearance's two ways of failing)."""
    name = min(step.margins, key=step.margins.get)
    v = step.margins[name]
    out = f"binding: {name}, margin {v:.2f}"
    if name == "swing-foot clearance":
        out += (": the swing foot passes below the ground before the foothold" if v < -1.0 else
                ": the swing foot passes closer to the ground than the clearance")  # fmt: skip
    return out


# -- the registered terrain ``bumps`` (walked by the ``planned`` gait) --------------------------
def _bumps_terrain(values, scenario):
    steps = getattr(scenario, "steps", None)
    length = _length(40 if steps is None else steps)
    a, lam, x0, seed = (values[k] for k in ("bump_amplitude", "bump_wavelength", "bump_start", "bump_seed"))
    if seed is None:
        return bumps(a, lam, x0, length=length)
    return random_profile(seed, a, lam, x0, length=length)


def _seed(value):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"bump_seed must be a nonnegative integer, got {value!r}")
    return int(value)


def register_bumps():
    """Register the terrain ``bumps`` (:func:`bumps`, or with ``bump_seed`` :func:`random_profile`)
    for the ``planned`` gait."""
    from ..terrain_registry import TerrainOption, register_terrain

    register_terrain(
        "bumps", _bumps_terrain,
        options=[
            TerrainOption("bump_amplitude", 0.01, check=_amplitude,
                          help="bumps: sinusoid amplitude A, m (default 0.01; H = A (1 - cos(2 pi (x - start)"
                               " / L)): peak-to-peak 2A; |A| <= 0.25)"),
            TerrainOption("bump_wavelength", 1.0, check=_wavelength,
                          help="bumps: wavelength L, m (default 1.0; at least 0.02 m; steepest grade 2 pi A /"
                               " L)"),
            TerrainOption("bump_start", 0.5, check=_start,
                          help="bumps: x where the bumps begin, m (default 0.5; level before)"),
            TerrainOption("bump_seed", None, parse=int, check=_seed,
                          help="bumps: a seed for a random smooth profile instead (three sines of "
                               "wavelengths 0.6-1.6 L, amplitudes summing to A)"),
        ],
        description="sinusoidal bumps (or a seeded random smooth profile) after level ground, walked by the "
                    "step planner",
        gaits=("planned",),
    )  # fmt: skip
