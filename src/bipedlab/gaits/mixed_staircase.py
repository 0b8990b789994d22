"""Mixed staircases: a staircase of differing rises, either sign, planned step by step before the walk.

Each step takes the design of its own rise from the stair table (:mod:`bipedlab.gaits.stair_designs`,
interpolated; within a family the design's rise moves at most :data:`SLEW` a step) and is re-anchored at
the post-impact state the step before actually leaves; its candidates (the design's own step, paced and
placed ones, the transition steps at a change of sign, the neighbouring designs' shapes, and where those
are refused the retries of :mod:`._mixed_deep`, :mod:`._mixed_climbs` and :mod:`._mixed_transit`) are
walked on the controller's nominal model under computed torque, which tracks a reference that starts at
its state exactly (the exactly tracked motion, Chevallereau et al. 2004 §III), and a clean one is kept;
the search backtracks where a step has none, and refuses before the walk, naming the step, where no plan
exists (docs/planner.md "Mixed staircases"; docs/decisions.md D28, D37, D44, D48, D55, D73, D78, D81-D83).
Seeded random staircases over the verified region: :func:`random_staircase`.
"""

from __future__ import annotations

import contextvars
import functools
import time
from functools import lru_cache

import numpy as np

from .. import _validation as check
from . import _mixed_budget, _mixed_cross, _mixed_jump, _mixed_pair, _mixed_signjoint, _mixed_transit
from .stair_designs import (
    _NEAR,
    _VIOLATIONS,
    BAND_BRANCHES,
    BANDWIDTH,
    CLIMB_BRANCHES,
    DESCENT_BRANCHES,
    DESCENT_GAPS,
    DESCENT_PACE,
    DESCENT_PUSH,
    MU,
    TREAD_HOLES,
    _gait,
    _key,
    _options,
    _range_words,
    _unwalked_between,
    corner_clearance,
    crouched_design,
    crouched_rises,
    held_climb,
    model_options,
    paced_options,
    stair_design,
    tabulated,
    tread_neighbours,
    tread_range,
)


def mixed_staircase_gait(model, rises, tread, *, retry_budget=None, family=None, **overrides):
    """A staircase of differing rises (either sign): each step re-anchored where the previous one left.

    Step k's reference has the shape and the touchdown posture of the design for its own rise
    (:func:`stair_design`, up: :func:`~bipedlab.gaits.tzafestas.stair_gait`, down:
    :func:`~bipedlab.gaits.tzafestas.descent_step`), but starts at the post-impact state the step
    before actually leaves, not at the periodic one of its own rise: started at its own rise's
    periodic state, the step after a change of rise asks a jump of the rates that the controller
    corrects at lambda = 150 with a burst of torque, and the stance foot slipped within 2 to 5
    steps (docs/planner.md). That state is found by walking the plan, step by step, on the
    controller's nominal model before the walk starts (docs/decisions.md, D28, D37): computed
    torque on the exact model tracks a reference that starts at the state exactly, so the
    exactly tracked motion (Chevallereau et al. 2004 §III, the zero dynamics) is the simulated one.

    The plan is cached by (model, rises, tread): building it costs one simulated step per stair
    (a few ms each on the C core) and one periodic step per new design rise (cached); the designs
    themselves are table lookups. A staircase of climbs only that this search refuses is searched
    again with one more tier, the climb's step time, fall and rate fade gridded at its actual
    post-impact state (:func:`bipedlab.gaits._mixed_climbs.climb_plan`, docs/decisions.md D82).

    ``retry_budget``: the simulated steps the retries of a refused plan may spend in all (None: the
    default, :func:`bipedlab.gaits._mixed_budget.limit_for`; D89 (budget)); spent, the plan is refused
    with the plain search's refusal and a clause naming it. Counted in steps, not seconds: a plan or a
    refusal is the same on any machine.

    ``family``: the descent designs each step takes (None: the stair table's, :func:`stair_design`;
    ``"crouched"``: :func:`~bipedlab.gaits.stair_designs.crouched_design`, one crouched family, opt-in, at
    the (model, tread)s :data:`~bipedlab.gaits.stair_designs.CROUCHED_FAMILY` has rows for: tzafestas-small
    at 0.362 m over -0.08 ... -0.01 m (docs/decisions.md D170 (crouchwalk)), tzafestas-human at 0.533 m over
    -0.11 ... -0.015 m (D174 (humancrouch)); a descent outside its rows is refused naming them, a climb
    takes the table's design, D175 (smallmixcrouch)). The retries' own tiers are the same; a plan is cached
    by its family too.

    Raises
    ------
    ValueError
        If a rise is outside the tabulated range (naming it, its index and the range), a gait
        option is given (each step's options come from its rise's design), ``retry_budget`` is not a
        whole number >= 0, ``family`` is not one of :data:`FAMILIES` or has no designs for the model at
        ``tread`` or for a rise (naming it), or a planned step does not land one stair ahead on the
        nominal model (naming the step).
    """
    check.model("model", model)
    check.stair_rows("model", model.name, "a mixed staircase")  # D124: no rows at all, not "beyond" each rise
    if isinstance(rises, str | bytes) or not hasattr(rises, "__iter__"):
        raise TypeError(f"rises must be a sequence of rises (m, one per stair), got {rises!r}")
    rises = tuple(check.finite(f"stair_height[{k}]", r) for k, r in enumerate(rises))
    if not rises:
        raise ValueError("rises must hold at least one rise, got an empty sequence")
    d = check.positive("stair_tread", tread)
    if overrides:
        raise ValueError(f"a mixed staircase takes no gait options (each step's come from its rise's "
                         f"design), "
                         f"got {', '.join(sorted(overrides))}")  # fmt: skip
    if family is not None:  # checked at the boundary, naming it (its rises one by one below)
        _family_rows(family, model.name, d)
    for k, r in enumerate(rises):
        try:
            design = _family_design(family, model.name, r, d, bands=False)
        except ValueError as e:
            raise ValueError(f"stair_height[{k}] = {r:g}: {e}") from None
        if r > 0.0 and held_climb(design):  # its steps are in-motion climbs and held descents
            raise ValueError(f"stair_height[{k}] = {r:g}: a climb below {_NEAR:g} m is a held touchdown "
                             f"(D69), which a mixed staircase does not plan; uniform, it walks")  # fmt: skip
    budget = _mixed_budget.check(retry_budget)
    budget = _mixed_budget.limit_for(len(rises)) if budget is None else budget
    # D97: a cached plan its budget could not find
    needed = _mixed_budget.needed(model, rises, d, budget, family)
    if needed is not None:
        raise needed
    # one budget over every retry (D89 (budget)); the deep retry's frames kept for the joint one go with it
    return _budgeted_plan(model, rises, d, budget, family)


def _budgeted_plan(model, rises, d, budget, family):
    """:func:`mixed_staircase_gait`'s plan under its retries' one ``budget`` (D89 (budget))."""
    with _mixed_budget.budgeted(budget) as spent, _mixed_pair.kept_for(spent):  # (D129)
        try:
            try:
                # the table's plan keyed as every caller of _mixed_plan keys it, (model, rises, tread)
                plan = _mixed_plan(model, rises, d, *(() if family is None else (family,)))
            except ValueError as first:  # a climbs-only staircase refused: searched again with the paced
                if not all(r > 0.0 for r in rises):  # climbs (D82)
                    raise
                from ._mixed_climbs import climb_plan

                try:
                    plan = climb_plan(model, rises, d)
                except ValueError:
                    raise first from None  # the first search's refusal, as before the retry
        except _mixed_budget.BudgetSpent as e:  # spent in any retry, the climbs' too
            if e.args[0] is not spent:  # an outer plan's budget (this plan is inside its search): its own
                raise
            raise _mixed_budget.spent_refusal(spent) from None
        _mixed_budget.found(model, rises, d, spent, family)
        return plan


#: The descent families a mixed plan may take its designs from (``mixed_staircase_gait``'s ``family``): the
#: stair table's (None) and the crouched family (:data:`~bipedlab.gaits.stair_designs.CROUCHED_FAMILY`,
#: D170 (crouchwalk)).
FAMILIES = ("crouched",)
#: The family of the plan being searched (set by :func:`_mixed_plan` around its search, from the argument its
#: cache is keyed by; None: the stair table's): read by :func:`_design`, :func:`_junctions`, :func:`_paced`
#: and a refusal's words, so that every retry's search takes the same family without each signature carrying
#: it. A context variable: a plan in another thread or asyncio task has its own.
_FAMILY: contextvars.ContextVar = contextvars.ContextVar("bipedlab_mixed_family", default=None)


def _family_rows(family, model_name, tread) -> list:
    """The rises (m, ascending) of ``family``'s rows for the model at ``tread``; an unknown family, or one
    with no rows there, refused naming it and where it has rows."""
    if family not in FAMILIES:
        raise ValueError(f"family must be None (the stair table's designs) or one of {', '.join(FAMILIES)}, "
                         f"got {family!r}")
    rows = crouched_rises(model_name, tread)
    crouched_design(model_name, rows[-1] if rows else -0.01, tread)  # no rows there: raises, naming where
    return rows


def _family_design(family, model_name, rise, tread, **kw):
    """A step's design in the descent ``family``: :func:`stair_design` (``kw`` its flags), or, in the
    crouched family (D170), a descent's :func:`crouched_design`; a climb takes the table's design in either
    (D175 (smallmixcrouch): D170 refused climbs)."""
    if family is not None and rise < 0.0:
        return crouched_design(model_name, rise, tread)
    return stair_design(model_name, rise, tread, **kw)


def _design(model_name, rise, tread, **kw):
    """:func:`_family_design` in the family of the plan being searched (:data:`_FAMILY`)."""
    return _family_design(_FAMILY.get(), model_name, rise, tread, **kw)


#: The most a mixed staircase's design rise moves in one step (m), within a family: a step
#: re-anchored after a change of rise slipped when its design jumped 2 cm or more, never at 1 cm.
SLEW = 0.01


def _design_rises(rises, junctions=()):
    """The rise whose design each step of a mixed staircase uses: its own, approached at :data:`SLEW`
    a step from the previous step's within a family (up or down); a change of sign takes its own.

    ``junctions`` (m): the tabulated rises where two families of designs meet (:func:`_junctions`): a
    design rise that would cross one stops on it for a step (D73): its own row, which each side's
    family interpolates to, so that a step never takes a shape halfway into the other family."""
    out = [rises[0]]
    for r in rises[1:]:
        p = out[-1]
        if (r > 0.0) != (p > 0.0):
            out.append(r)
            continue
        d = min(max(r, p - SLEW), p + SLEW)
        crossed = [j for j in junctions if min(p, d) + 1e-9 < j < max(p, d) - 1e-9]
        out.append(min(crossed, key=lambda j: abs(j - p)) if crossed else d)
    return out


def _junctions(model_name, tread):
    """The tabulated descents where a :data:`DESCENT_BRANCHES` interval meets its neighbour (m): the ends
    of the branch intervals, whose two sides interpolate between designs of different families. None in a plan
    of the crouched family (one family, D170)."""
    if _FAMILY.get() is not None:
        return ()
    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    band = BAND_BRANCHES.get((name, mm), set())
    return tuple(sorted({cm / 100.0 for key in DESCENT_BRANCHES.get((name, mm), {}) if key not in band
                         for cm in key}))


def _climb_junctions(model_name, tread):
    """The tabulated climbs where two families of climb designs meet (m): the end of each
    :data:`CLIMB_BRANCHES` interval whose table row the branch row replaces (0.04 m at tread 0.362 m:
    below it the low-lean family, D69 (lowsmall)), except the one-family :data:`BAND_BRANCHES`. Where
    :func:`_design_rises` is given them, a climb's design rise that would cross one stops on it for a step,
    as the descents' do (D73): only in the climbs' last retry (D82's addendum (lowjunction))."""
    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    band = BAND_BRANCHES.get((name, mm), set())
    return tuple(sorted({cm / 100.0 for key, rows in CLIMB_BRANCHES.get((name, mm), {}).items()
                         if key not in band for cm in rows}))


_EVENT_WORDS = dict(SLIP="slip", LIFTOFF="lift off", SCUFF="scuff", PENETRATION="penetrate the ground",
                    INADMISSIBLE_IMPACT="land with an inadmissible impact", TRIP="trip")


def _words(rises, n=6):
    text = ", ".join(f"{r:g}" for r in rises[:n])
    return text + (f", ... ({len(rises)} rises)" if len(rises) > n else "")


#: The climb -> descent transition steps a mixed staircase tries (D48): the parameters of
#: :func:`~bipedlab.gaits.tzafestas.transit_step` (:data:`_TRANSIT_NAMES`), each re-anchored at the
#: climb's post-impact state with the descent design's touchdown posture and walked on the nominal
#: model. Found by ``benchmarks/transit_steps.py``: 800 random draws scored on climbs of 0.05-0.11 m
#: (two stairs each) followed by descents of -0.01 to -0.04 m (the transition and the descent step
#: after it clean), then a greedy cover of 66 such pairs, the best covering first (it alone: 42). The last
#: six (D55): the same search after the starting climb and after one-stair climb flights.
TRANSITS = (
    (0.631, 0.63, 0.615, 1.709, 0.228, 0.556, 0.435, 3.653),
    (0.598, 0.658, 0.603, 1.347, 0.423, 0.447, 0.37, 2.57),
    (0.554, 0.776, 0.801, 1.636, 0.293, 0.61, 0.416, 0.947),
    (0.608, 0.616, 0.508, 1.065, 0.267, 0.475, 0.379, 3.474),
    (0.905, 0.501, 0.406, 0.854, 0.429, 0.83, 0.13, 0.58),
    (0.558, 0.8, 0.744, 1.513, 0.327, 0.417, 0.33, 0.681),
    (0.629, 0.733, 0.629, 1.069, 0.229, 1.166, 0.426, 0.965),
    (0.601, 0.638, 0.656, 1.488, 0.435, 0.621, 0.159, 3.739),
    # D55: after the starting climb and after a one-stair climb flight (its climb a transition step)
    (0.697, 0.606, 0.597, 1.169, 0.456, 0.461, 0.258, 0.153),
    (0.448, 0.8, 0.741, 1.647, 0.231, 1.334, 0.382, 0.954),
    (0.607, 0.501, 0.574, 1.22, 0.372, 0.987, 0.306, 3.825),
    (0.693, 0.481, 0.581, 1.647, 0.402, 0.749, 0.33, 3.457),
    (0.663, 0.631, 0.489, 1.059, 0.464, 0.561, 0.168, 2.64),
    (0.65, 0.566, 0.626, 1.29, 0.357, 0.906, 0.25, 3.407),  # after the starting climb, 0.06-0.08 m
)
#: More climb -> descent transition steps (D73), tried only after :data:`TRANSITS` (where none of those
#: is clean, or the backtracking has spent the clean ones), so that every plan TRANSITS made is unchanged.
#: From ``benchmarks/transit_steps.py --alone`` (a draw covers a pair where the transition alone is clean;
#: the descent after it is left to the plan's fallback candidates): 2000 draws (``--seed 22 --wide``) from
#: 0.11 m onto -0.04 m (two stairs each) gave 10 clean transitions; with this one the plan walks
#: (0.11, 0.11, -0.04, -0.04), with each of the other nine the descent after it fails.
LATE_TRANSITS = (
    (0.5, 0.885, 0.78, 1.348, 0.333, 0.494, 0.421, 3.861),  # 0.11 m onto -0.04 m
)
#: How many steps before the furthest one a mixed plan may change its choice of candidate (D48), while
#: it has simulated fewer than SIM_BUDGET steps per stair (a refusal's cost; an average step takes 3-5).
BACKTRACK, SIM_BUDGET = 6, 40
#: Least distance (m) from the swing foot to a stair's edge (the corner of a nose) a planned step
#: must keep (D48): a plan whose step 31 cleared a riser's corner by a fraction of a millimetre on its
#: own tripped on it, by 0.25 mm, in the walk (whose state differs from the plan's in the 5th digit).
#: Not more: the -0.014 m descent's own starting step clears the nose by 2.0 mm.
CORNER_CLEARANCE = 0.0015
#: And the least (m) a step that joins a descent deeper than DEEP_BELOW (m) keeps (D73): the table's own
#: -0.05 m design passes 0.98 mm from the nose in its second step planned alone (1.5 mm in its 20-step
#: walk, -0.07 m's 1.7 mm), and walks 60 steps clean; the whole plan's walk (:func:`_first_unplanned`)
#: still sends back any step that trips in it.
DEEP_CORNER_CLEARANCE, DEEP_BELOW = 0.0008, -0.045
#: The descent after a climb -> descent transition step, the fallback's fixed paces of the step before's
#: shape (D55): its step time times these.
SETTLE_PACES = (1.1, 1.2, 1.3)
#: How many times a mixed plan walked whole may send its search back to a step that did not walk.
MAX_VERIFY = 10
#: And each foot lands on its own tread at least this far (m) from its riser and its nose.
FOOTHOLD_MARGIN = 0.02
#: A mixed plan's foot placement (D48): a step starting more than this (m) off its foothold also gets
#: candidates whose stride brings the next foot back onto it; the candidates are ranked by their
#: support margin (in tenths of the weight) less PLACE_WEIGHT per metre of landing beyond it.
PLACE_TOLERANCE, PLACE_WEIGHT = 0.004, 100.0
#: A climb's stride per unit of step time its fall is delayed by (m; D45 measured ~6 mm per 0.01 at
#: 10 cm): the first guess of the plan's placing shift.
FALL_STRIDE = 0.6
_TRANSIT_NAMES = ("step_time", "swing_fraction", "knee_fraction", "knee_lift", "lift_fraction",
                  "torso_fraction", "dip", "lift")


def _transit_tables(model, rise, tread, design, th, dth, transits=None):
    """The climb -> descent candidates for a step onto ``rise``: :data:`TRANSITS` at the design's posture."""
    from .tzafestas import transit_step

    out = []
    posture = {k: design[k] for k in ("swing_knee", "stance_knee") if k in design}
    for x in TRANSITS if transits is None else transits:
        try:
            out.append(transit_step(model, rise, th, dth, tread=tread, **posture,
                                    **dict(zip(_TRANSIT_NAMES, x, strict=True))))  # fmt: skip
        except ValueError:  # no posture
            continue
    return out


#: The descent -> climb transition steps a mixed staircase tries (D55): the parameters of
#: :func:`~bipedlab.gaits.tzafestas.climb_transit_step` (:data:`_CLIMB_TRANSIT_NAMES`), each re-anchored
#: at the descent's post-impact state with the climb design's touchdown posture and walked on the
#: nominal model. Found by ``benchmarks/climb_transit_steps.py`` (a random search scored by the
#: transition and the step after it, then a greedy cover).
CLIMB_TRANSITS = (
    (0.541, 0.481, 0.807, 0.781, -0.056, 0.587, 0.07, 0.529, 0.993, 0.12, 0.083, 0.177, 2.28),
    (0.556, 0.58, 0.56, 0.428, 0.034, 0.637, 0.224, 0.699, 1.061, 0.301, 0.183, 0.273, 1.15),
    (0.446, 0.627, 0.76, 0.595, 0.361, 0.615, 0.117, 0.772, 1.062, 0.103, 0.212, 0.12, 2.934),
    (0.676, 0.556, 0.545, 0.434, 0.142, 0.422, 0.168, 0.669, 0.917, 0.17, 0.245, 0.388, 2.899),
)
#: And the climb after that one (D55): the same step's parameters, re-anchored at the first climb's
#: post-impact state (which arrives faster than the climb's cycle), found by the same search started
#: after the planned first climb.
CLIMB_SECONDS = (
    (0.56, 0.499, 0.613, 0.625, -0.023, 0.534, 0.068, 0.499, 0.791, 0.172, 0.063, 0.293, 0.08),
    (0.535, 0.577, 0.601, 0.72, -0.099, 0.633, 0.276, 0.604, 0.888, 0.333, 0.147, 0.272, 1.268),
)
_CLIMB_TRANSIT_NAMES = ("step_time", "swing_fraction", "knee_fraction", "torso_fraction", "knee_lift",
                        "lift_fraction", "dip", "descent_start", "descent_end", "retract", "knee_retract",
                        "match_fraction", "lift")


def _climb_transit_tables(model, rise, tread, design, th, dth, transits=None):
    """The descent -> climb candidates for a step onto ``rise``: :data:`CLIMB_TRANSITS` at the design's
    touchdown posture (its lean, its torso's lean; the tread lengthened by its ``reach``)."""
    from .tzafestas import STAIR_DESIGN, climb_transit_step

    out = []
    posture = {k: design.get(k, STAIR_DESIGN[k]) for k in ("lean", "torso_lean")}
    reach = design.get("reach", 0.0)
    for x in CLIMB_TRANSITS if transits is None else transits:
        p = dict(zip(_CLIMB_TRANSIT_NAMES, x, strict=True))
        p["descent"] = (p.pop("descent_start"), p.pop("descent_end"))
        try:
            out.append(climb_transit_step(model, rise, th, dth, tread=tread + reach, **posture, **p))
        except ValueError:  # no posture
            continue
    return out


#: The wall time (s) each step of the last mixed plan cost until it was first reached (its candidates,
#: the backtracking it needed), for ``benchmarks/mixed_staircase.py``.
PLAN_STEP_TIMES: list = []
#: And their CPU time (s, this process): the wall time on a loaded machine is up to twice it.
PLAN_STEP_CPU: list = []


#: (model, tread in mm) where a mixed plan's per-step check excuses a scuff at lift-off (D148 (tread42)): one
#: that has ended within :data:`LIFTOFF_GRACE` s of the step's start. The search simulates each step alone,
#: its control grid restarted at the impact (the first sample at the post-impact state), where the walk holds
#: the sample from before the impact (Tzafestas Table III's zero-order hold, 2 ms); at tread 0.42 m the small
#: biped's 0.06 and 0.065 m climbs' own periodic step, simulated so, drags its trailing foot 5.1 um below the
#: tread from 1.5 to 3.0 ms, which the uniform flight's walk never does, and every climb after a climb below
#: 0.07 m was refused for it. Climbs after climbs only (the verified descents' plans unchanged); the whole
#: plan's walk (:func:`_first_unplanned`) still refuses any scuff.
LIFTOFF_GRACE_AT = {("tzafestas-small", 420)}
#: Two control periods (s): the restarted grid's first two samples.
LIFTOFF_GRACE = 0.004


#: (model, tread in mm) whose mixed plans also try each climb re-anchored at the biped's posture but at its
#: design's own post-impact rates (:func:`_design_rates_step`, D148 (tread42)).
DESIGN_RATES_AT = {("tzafestas-small", 420)}


def _design_rates_step(model, rise, tread, opts, th):
    """The climb ``opts`` (its gait's options, ``tread`` lengthened by its reach) re-anchored at the posture
    ``th`` with its designed touchdown's post-impact rates, not the arrival's (D148 (tread42)).

    At tread 0.42 m the small biped's climbs arrive at about 1.9 times their designed rates (the uniform
    0.07 m flight steps in 0.406 s, designed for 0.462 s): re-anchored at those rates (``post_impact``) every
    climb lifts its stance foot off and slips 58-64 ms in, while the periodic step, started at the designed
    state, walks only from its own rise's state; at the posture with the designed rates computed torque
    (Chevallereau et al. 2004 §III) corrects the rates alone, and the steps of 0.073 -> 0.065, 0.065 ->
    0.066 and 0.07 -> 0.079 m are clean (measured, D148)."""
    from .tzafestas import STAIR_DESIGN, _designed_start, stair_gait

    o = {**STAIR_DESIGN, **opts}
    _, rates = _designed_start(model, rise, tread, o["lean"], o["torso_lean"],
                               (o["stance_rate"], o["hip_rate"], o["knee_rate"], 0.0))  # fmt: skip
    return stair_gait(model, rise, tread=tread, post_impact=(th, rates), **opts).reference.tables[1]


def _clean_margin(r, rises, tread, k, w, grace=False):
    """Step k - 1 of a mixed plan, simulated (``r``), checked as the plan checks a step: None unless it
    lands one stair ahead, on its tread :data:`FOOTHOLD_MARGIN` clear of both ends, with no contact
    event and the swing foot :data:`CORNER_CLEARANCE` clear of every edge; else its worst support
    margin (friction and normal force, over ``w``). ``grace``: in a climb after a climb, a scuff over by
    :data:`LIFTOFF_GRACE` after the step's start is no event (:data:`LIFTOFF_GRACE_AT`, D148)."""
    if not r.impacts or abs(r.impacts[0].foot[1] - sum(rises[:k])) > 1e-6:
        return None
    start = float(r.t[0]) if len(r.t) else 0.0
    grace = grace and k > 1 and rises[k - 1] > 0.0 and rises[k - 2] > 0.0  # a climb after a climb only
    if any(e.kind.name in _VIOLATIONS and not (grace and e.kind.name == "SCUFF"
                                               and e.end_time <= start + LIFTOFF_GRACE) for e in r.events):
        return None
    deep = min(rises[k - 1], rises[k - 2] if k > 1 else 0.0) < DEEP_BELOW
    if corner_clearance(r, rises, tread) < (DEEP_CORNER_CLEARANCE if deep else CORNER_CLEARANCE):
        return None
    edge = 0.2 + (k - 1) * tread  # the riser of the stair the foot lands on: on its tread, clear
    if not edge + FOOTHOLD_MARGIN < r.impacts[0].foot[0] < edge + tread - FOOTHOLD_MARGIN:
        return None
    fn, ft = r.reaction[:, 1], r.reaction[:, 0]
    ok = np.isfinite(fn)
    return float(min(np.min(MU * fn[ok] - np.abs(ft[ok])), np.min(fn[ok]))) / w


def _neighbour_steps(model, rises, tread, design_rises, designs, j, th, dth, arrival):
    """Step j re-anchored at ``th, dth`` (the state it starts from, arriving at ``arrival``), plain
    and paced, with the shapes of the neighbouring designs: the step before's design rise, halfway
    to it, and the two tabulated designs about its own (a descent's, not its own design). Going up
    (D48) the same, the climb re-anchored (its touchdown at its own rise, the shape another's).
    ``design_rises``, ``designs``: the plan's (:func:`_design_rises`, their designs)."""
    from .tzafestas import descent_step, stair_gait

    own, prev = design_rises[j], design_rises[j - 1]
    out = []
    if own > 0.0:
        table = tabulated(model.name, tread, 1)
        # the low climbs (D69 (lowsmall), below LOW_CLIMB_FAMILY) are not neighbours of the verified ones:
        # the 0.04 m row beside a 0.05 m climb would add a candidate the verified plans did not have
        low = LOW_CLIMB_FAMILY.get((model.name.split("~")[0], int(round(tread * 1000))), 0.0)
        near = [r for r in table if abs(r - own) < 0.0101 and (r < low - 1e-9) == (own < low - 1e-9)]
        for dr in sorted({*near, *((round(prev, 3), round(0.5 * (own + prev), 3)) if prev > 0.0 else ())}
                         - {round(own, 3)}):  # fmt: skip
            try:  # a neighbour without a design (an own biped's rows more than 1 cm apart, D102): skipped,
                # as the descents' neighbours are, not the whole staircase refused
                opts = {**model_options(model.name), **_design(model.name, dr, tread, bands=False)}
                reach = opts.pop("reach", 0.0)
                out.append(stair_gait(model, rises[j], tread=tread + reach, post_impact=(th, dth),
                                      **opts).reference.tables[1])  # fmt: skip
            except ValueError:  # no design there, or no touchdown posture with that shape
                continue
        # and the transition steps' timings (D55): a climb within a flight whose re-anchored steps
        # all slip or trip from where the one before left it
        return out + _climb_transit_tables(model, rises[j], tread, designs[j], th, dth,
                                           CLIMB_TRANSITS + CLIMB_SECONDS)
    if prev >= 0.0:
        return out
    table = tabulated(model.name, tread, -1)
    near = [r for r in table if abs(r - own) < 0.0101]
    for dr in sorted({round(prev, 3), round(0.5 * (own + prev), 3), *near} - {round(own, 3)}):
        try:  # the table's families' shapes, not the gaps' branch rows (D63): the plans stay as verified
            shape = _design(model.name, dr, tread, branches=False)
        except ValueError:  # a rise in a gap of the designs, or between two kinds bridged by a branch
            continue
        for paced in (False, True):
            try:
                out.append(_paced(model, rises[j], tread, shape, th, dth, arrival) if paced
                           else descent_step(model, rises[j], th, dth, tread=tread, **shape))
            except ValueError:  # no posture, or no periodic step to pace by, with that shape
                continue
    if prev < 0.0 and j > 1:
        # The descents after a transition step from a high climb (D55): the transition arrives slow
        # (0.03-0.75 rad/s from 0.10 m against the cycle's 2.2), where the pace by the cycle's rate
        # (clipped at 1.4) lands the foot on the upper tread; the step before's shape slowed by
        # SETTLE_PACES walked from there (0.10, 0.10, -0.02, -0.03: at 1.2), and the biped stays
        # slower than the cycle for a few steps.
        shape = designs[j - 1]
        for pace in SETTLE_PACES:
            try:
                out.append(descent_step(model, rises[j], th, dth, tread=tread,
                                        **{**shape, "step_time": shape["step_time"] * pace}))
            except ValueError:  # no posture with that shape
                continue
    return out


def _junction_designs(model_name, tread, design_rises, designs, inside=False):
    """``designs`` with each climb whose design rise is the lower end of a :data:`CLIMB_BRANCHES` interval
    and that a step beside it crosses (the other end or beyond) taking the branch row (the lower end
    continued from the upper end's family, D69 (lowsmall)), its own rise's: so that the step across the
    junction starts from, or leaves, a state of one family (D78 (lowmixed)). A plan that crosses no
    junction keeps its designs (every plan verified before).

    ``inside``: also where the step before it takes a design rise strictly inside the interval (not only at
    the other end or beyond), or is on the junction with the branch row: a climb arriving on the junction
    from the interval's family keeps it while it stays there. The climbs' last retry (D82's addendum
    (lowjunction)), with the design rises stopped on the junction (:func:`_climb_junctions`)."""
    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    out = list(designs)
    band = BAND_BRANCHES.get((name, mm), set())
    for (lo, hi), rows in CLIMB_BRANCHES.get((name, mm), {}).items():
        if (lo, hi) in band:  # one family (D80 (band)): no junction to cross
            continue
        for cm, (row, _) in rows.items():
            end, other = cm / 100.0, (hi if cm == lo else lo) / 100.0
            for j, r in enumerate(design_rises):
                if abs(r - end) > 1e-9:
                    continue
                beside = [design_rises[i] for i in (j - 1, j + 1) if 0 <= i < len(design_rises)]
                past = [b > 0.0 and (b - end) * (other - end) >= (other - end) ** 2 - 1e-9 for b in beside]
                if inside and j > 0:  # arriving from inside the interval, or after a step that did
                    b = design_rises[j - 1]
                    past.append(b > 0.0 and (b - end) * (other - end) > 1e-9
                                or abs(b - end) <= 1e-9 and out[j - 1] == _options(row, b))
                if any(past):
                    out[j] = _options(row, r)
    return out


#: Where the "wide" tier (:func:`_wide_steps`) is tried: the (model, tread in mm) it was measured at
#: (D73, tread 0.362 m). At tread 0.42 m it sends (-0.03, 0.065, -0.015, -0.045), which plans without it
#: (tests/test_mixed_refusals.py), into a refusal at step 3: its extra candidates rank first and leave a
#: state the search then cannot leave within its budget. tzafestas-human at 0.533 m since D116 (humanmix):
#: without it its flights of both signs over -0.05 ... -0.01 / 0.05 ... 0.10 m planned at 7 of seeds 0-9
#: (a descent after a climb -> descent transition step refused), with it seeds 0 and 7 of the three plan.
#: D147 (tiers): tzafestas-small at 0.40 m and tzafestas-human at 0.60 m, where D143's probe
#: (``mixed_region.py --tiers``) widened the random descents; keyed, every claim D143 made at those treads
#: held, and the uniform descents hold to each table's end, -0.06 and -0.11 m (RANDOM_DESCENT_DEEPEST's
#: 400 and 600 entries: what was measured). tzafestas-human at 0.56 m is not keyed: with the tiers its
#: descents to -0.095 m plan 9 of 10 (seed 8 refused at step 28), -0.10 m 8 of 10 (D143), so nothing widens.
#: D157 (spantiers): three spans between rows, (model, lower, upper tread in mm), every tread strictly inside
#: (:func:`tier_keyed`; the shapes the blend's rows, :func:`tier_rises`), with ``_mixed_deep.DEEP_TIER`` (and
#: the small biped's ``_mixed_pair.JOIN_TIER``): keyed at the span's SPAN_TREADS in mixed_region.py's probe,
#: the uniform descents held at all ten to the narrower neighbour's verified edge, every one by the plain
#: search (the wide tier's candidates; no retry ran), where D154 had 7 and 9 of 10 with no tier:
#: tzafestas-small 0.40-0.42 m at 0.407 and 0.413 m over -0.06 ... -0.02 m; tzafestas-human 0.533-0.56 m at
#: 0.542 and 0.551 m to -0.08 m, 0.56-0.60 m at 0.573 and 0.587 m to -0.09 m. The spans' other verified
#: draws of descents re-measured with the keys, all ten again (VERIFIED_SPANS' comments).
WIDE_TIER = {("tzafestas-small", 362), ("tzafestas-human", 533), ("tzafestas-small", 400),
             ("tzafestas-human", 600),
             ("tzafestas-small", 400, 420), ("tzafestas-human", 533, 560), ("tzafestas-human", 560, 600)}


def tier_keyed(keys, model_name, tread):
    """Whether the tier keyed by ``keys`` (:data:`WIDE_TIER`, :data:`._mixed_deep.DEEP_TIER`,
    :data:`._mixed_pair.JOIN_TIER`) is tried for ``model_name`` at ``tread`` (m) (D157 (spantiers)).

    ``keys`` holds (model, tread in mm), a tabulated tread where the tier was measured, and (model, lower
    tread, upper tread in mm), a span: every tread strictly between those two neighbouring tabulated treads
    (D72's blends; verified at the span's :data:`SPAN_TREADS`, as :data:`VERIFIED_SPANS` is). A span's ends
    are keyed only by their own entries, so the plans at a tabulated tread are those of its own key.

    Raises
    ------
    ValueError
        If ``tread`` is not a positive finite number (naming it).
    """
    mm = int(round(check.positive("tread", tread) * 1000.0))
    name = model_name.split("~")[0]
    return (name, mm) in keys or any(len(k) == 3 and k[0] == name and k[1] < mm < k[2] for k in keys)


def tier_rises(model_name, tread):
    """The descents (m, ascending) whose designs' shapes the wide and deep tiers try at ``tread``
    (:func:`_wide_steps`, :func:`._mixed_deep._rows`): the table's at a tabulated tread (as before D157);
    strictly between two rows (a :func:`tier_keyed` span, D157), the blend's rows: each rise both neighbouring
    treads tabulate inside the blend's range (:func:`~bipedlab.gaits.stair_designs.tread_range`), its design
    the two rows blended (:func:`stair_design` at ``tread``)."""
    rises = tabulated(model_name, tread, -1)
    between = None if rises else tread_range(model_name, tread, -1)
    if between is None:
        return rises
    pair = tread_neighbours(model_name, tread, -1)
    both = set.intersection(*({round(r, 2) for r in tabulated(model_name, t, -1)} for t in pair))
    return sorted(r for r in both if between[0] - 1e-9 <= r <= between[1] + 1e-9)


def _wide_steps(model, rises, tread, j, th, dth, arrival):
    """Step j (a descent after a descent) re-anchored at ``th, dth`` with the shape of every tabulated
    descent design (the table's rows, :func:`stair_design` with ``branches=False``, and the
    :data:`DESCENT_BRANCHES` rows), plain and paced by ``arrival`` (after a transition step also slowed
    by :data:`SETTLE_PACES`): the last candidates of a descent whose own and neighbouring designs' steps
    all fail (D73). A jump of several centimetres between descents leaves the biped at a stance rate the
    neighbouring designs were not made for (2.6 rad/s after -0.047 m, against the -0.04 m cycle's
    2.2): a design of another depth (its stance-knee bend, its timing) lands it."""
    from .tzafestas import descent_step

    out = []
    name, mm = model.name.split("~")[0], int(round(tread * 1000.0))
    band = BAND_BRANCHES.get((name, mm), set())
    branches = [_options(row, -1.0) for key, rows in DESCENT_BRANCHES.get((name, mm), {}).items()
                if key not in band for row, _ in rows.values()]  # the branch rows' (D63): the other family
    for dr in (*tier_rises(model.name, tread), *branches):
        try:
            shape = dr if isinstance(dr, dict) else _design(model.name, dr, tread, branches=False)
        except ValueError:  # no design there
            continue
        shape = {k: v for k, v in shape.items() if k != DESCENT_PUSH}
        # after a transition step (it arrives nearly stalled, D55) also slowed by SETTLE_PACES
        for pace in (None, 1.0, *(SETTLE_PACES if j > 1 and rises[j - 2] > 0.0 else ())):
            try:
                out.append(_paced(model, rises[j], tread, shape, th, dth, arrival) if pace is None
                           else descent_step(model, rises[j], th, dth, tread=tread,
                                             **{**shape, "step_time": shape["step_time"] * pace}))
            except ValueError:  # no posture, or no periodic step to pace by, with that shape
                continue
    return out


def _first_unplanned(model, rises, tread, first, terrain, tables):
    """The whole plan (``tables``, after the starting step ``first``'s state) walked on the nominal model
    on ``terrain``: the first step that is not clean, or None."""
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..sim.simulate import InitialState
    from .reference import StepReference

    ct = ComputedTorque(model, StepReference(tuple(tables)), bandwidth=BANDWIDTH, outputs=first.outputs)
    r = simulate(model, ct, initial=InitialState(first.theta0, first.dtheta0, 0, (0.0, 0.0)),
                 terrain=terrain, steps=len(rises), mu=MU, contact="record")  # fmt: skip
    steps = np.asarray(r.step)
    worst = [j for j in range(len(rises)) if j >= len(r.impacts)]
    worst += [e.step for e in r.events if e.kind.name in _VIOLATIONS]
    for j, imp in enumerate(r.impacts[:len(rises)]):
        edge = 0.2 + j * tread
        on = edge + FOOTHOLD_MARGIN < imp.foot[0] < edge + tread - FOOTHOLD_MARGIN
        if abs(imp.foot[1] - sum(rises[:j + 1])) > 1e-6 or not on:
            worst.append(j)
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    low = np.isfinite(fn) & (np.minimum(MU * fn - np.abs(ft), fn) < 0.0)
    worst += [int(j) for j in np.unique(steps[low])]
    return min(worst) if worst else None


def _refusal(model, rises, tread, k, r):
    """The :class:`~bipedlab.planning.PlanRefused` (a ValueError) of a mixed plan refused at step k - 1,
    whose last try was ``r`` (a Result, None, "walk": the whole plan's walk failed there, or the
    exception that building or simulating the step's candidates raised, D67), naming the step and what
    went wrong."""
    from ..planning.planner import PlanRefused

    where = (f"step {k - 1} (onto a rise of {rises[k - 1]:g} m from one of "
             f"{rises[k - 2] if k > 1 else 0.0:g} m)")  # fmt: skip
    if isinstance(r, Exception):  # no candidate could be built or simulated from where the biped is
        return PlanRefused(f"mixed staircase {_words(rises)}: {where} has no step to try from where the "
                           f"step before leaves the biped ({type(r).__name__}: {r}) on the nominal model; "
                           f"{_range_words(model.name, tread)}"
                           f"{_family_words(model.name, tread)}")  # fmt: skip
    walked = isinstance(r, str)  # the furthest failure was the whole plan's walk (D55)
    r = None if walked else r
    bad = sorted({_EVENT_WORDS[e.kind.name] for e in (r.events if r is not None else ())
                  if e.kind.name in _VIOLATIONS})
    landed = r is not None and r.impacts and abs(r.impacts[0].foot[1] - sum(rises[:k])) < 1e-6
    what = ("does not walk as planned in the whole plan's walk" if walked else
            f"would {' and '.join(bad)}" if bad else
            f"would land or pass within {CORNER_CLEARANCE * 1000:g} mm of a stair's edge or "
            f"{FOOTHOLD_MARGIN * 100:g} cm of its tread's ends" if landed
            else f"does not land on stair {k}")  # fmt: skip
    return PlanRefused(f"mixed staircase {_words(rises)}: {where} {what} on the nominal model "
                      f"(contact monitors, Chevallereau eq. (13), (20)); "
                      f"{_range_words(model.name, tread)}{_region_words(model.name, tread)}"
                      f"{_family_words(model.name, tread)}")  # fmt: skip


def _family_words(model_name, tread):
    """'; planned in the crouched family ...' in a plan of it (:data:`_FAMILY`, D170, D174), or '': the
    table's range the refusal names is not the family's."""
    if _FAMILY.get() is None:
        return ""
    rows = crouched_rises(model_name, tread)
    key = _key(model_name, 0.0, tread)[::2]
    deepest = CROUCHED_DESCENT_DEEPEST.get(key)
    return (f"; planned in the crouched family (family={_FAMILY.get()!r}: descents {rows[-1]:g} to "
            f"{rows[0]:g} m" + ("" if deepest is None else f", random descents verified to {deepest:g} m")
            + f", {_FAMILY_ENTRY.get(key, 'D170')})")


#: (model, tread in mm) -> the decision entry that made the biped's crouched family there, named in a refusal.
_FAMILY_ENTRY = {("tzafestas-small", 362): "D170", ("tzafestas-human", 533): "D174"}


def _region_words(model_name, tread):
    """'; staircases of both signs verified at random inside ...' (:data:`MIXED_REGION`), or ''.

    The uniform range the refusal names is wider than the region where mixed staircases were verified:
    a user told "climbs 0-0.11 m" should also learn that a mixed list is only verified inside it."""
    region = MIXED_REGION.get(_key(model_name, 0.0, tread)[::2])
    if region is None:
        return ""
    (dlo, dhi), (ulo, uhi) = region
    return (f"; staircases of both signs are verified at random over {dhi:g} to {dlo:g} m down and "
            f"{ulo:g}-{uhi:g} m up (MIXED_REGION; docs/planner.md, 'Mixed staircases')")


def _step_candidates(model, rises, tread, designs, k, r, state):
    """Step k's candidate references in a mixed plan, from the impact that ends ``r`` (step k - 1 from
    ``state``; ``designs``: each step's design): (the state step k starts from, its tables, the
    context of :func:`_neighbour_steps`, the descent cycle's stance rate a transition is ranked by or
    None, a climb's placing function or None)."""
    from ..sim.simulate import InitialState
    from .tzafestas import descent_step, stair_gait

    imp = r.impacts[0]
    th, dth = model.relabel(imp.theta, imp.dtheta_plus)
    arrival = float(imp.dtheta_minus[0])
    nxt = InitialState(np.asarray(th), np.asarray(dth), 1 - state.stance, tuple(imp.foot))
    opts = dict(designs[k])
    # The stride that brings the foot back to its foothold, (k + 1) treads from the start: steps
    # that land in motion (climbs, transitions) land a few mm long or short, and the drift adds up
    # to a trip on a riser within ~40 stairs (D48).
    stride = (k + 1) * tread - float(imp.foot[0])
    placed = abs(stride - tread) > PLACE_TOLERANCE
    if rises[k] < 0.0 < rises[k - 1]:  # climb -> descent: a step of its own (D48)
        tables = _transit_tables(model, rises[k], tread, opts, th, dth)
        if placed:
            tables += _transit_tables(model, rises[k], stride, opts, th, dth)
        rate = _cycle_rate(model, rises[k], tread, tuple(sorted(opts.items())))
        return nxt, tables, (th, dth, arrival), rate, None
    try:
        out = [_periodic_table(model, rises[k], tread, tuple(sorted(opts.items())))]
    except ValueError:  # no periodic step of this design at this rise (a design rise slewed towards it,
        out = []  # across the former gaps, D63): the re-anchored candidates below still may walk
    if rises[k] < 0.0:
        try:
            out.append(descent_step(model, rises[k], th, dth, tread=tread, **opts))
        except ValueError:  # no held touchdown from this state (D67): the others below still may walk
            pass
        try:  # and paced by the arrival's stance rate (D44)
            out.append(_paced(model, rises[k], tread, opts, th, dth, arrival))
        except ValueError:  # the design's periodic step: none at this rise (interpolated)
            pass
        if placed:  # a held touchdown lands where it is designed: back onto the foothold at once
            try:
                out.append(descent_step(model, rises[k], th, dth, tread=stride, **opts))
            except ValueError:  # no posture at that stride
                pass
    else:
        opts = {**model_options(model.name), **opts}
        reach = opts.pop("reach", 0.0)
        try:
            out.append(stair_gait(model, rises[k], tread=tread + reach, post_impact=(th, dth),
                                  **opts).reference.tables[1])  # fmt: skip
        except ValueError:  # no touchdown posture from this state (D67): the transitions may still walk
            pass
        if _key(model.name, 0.0, tread)[::2] in DESIGN_RATES_AT:  # D148 (tread42)
            shapes = [(opts, reach)]
            if rises[k - 1] > 0.0 and designs[k - 1] != designs[k]:  # and the step before's shape
                before = {**model_options(model.name), **designs[k - 1]}
                shapes.append((before, before.pop("reach", 0.0)))
            for shape, ahead in shapes:
                try:
                    out.append(_design_rates_step(model, rises[k], tread + ahead, shape, th))
                except ValueError:  # no touchdown posture
                    pass
        if rises[k - 1] < 0.0:  # descent -> climb: a step of its own too (D55)
            out += _climb_transit_tables(model, rises[k], tread, designs[k], th, dth)
        elif k > 1 and rises[k - 2] < 0.0:  # and the climb after it
            out += _climb_transit_tables(model, rises[k], tread, designs[k], th, dth, CLIMB_SECONDS)

        def place(shift):
            """The climb re-anchored with its fall (``descent``) delayed by ``shift`` of the step time."""
            from .tzafestas import STAIR_DESIGN

            d0, d1 = opts.get("descent", STAIR_DESIGN["descent"])
            moved = {**opts, "descent": (d0 + shift, d1 + shift)}
            if d0 + shift < opts.get("swing_fraction", STAIR_DESIGN["swing_fraction"]):
                moved["swing_fraction"] = d0 + shift  # a fall that early: the swing ends with it (D55)
            try:
                return stair_gait(model, rises[k], tread=tread + reach, post_impact=(th, dth),
                                  **moved).reference.tables[1]
            except ValueError:  # the fall would start before the swing ends
                return None

        return nxt, out, (th, dth, arrival), None, place
    return nxt, out, (th, dth, arrival), None, None


#: What building or simulating a mixed plan's candidate step may raise from an unusual state (D67): no
#: posture or touchdown (ValueError), a non-finite state (ValueError from the boundary checks), a
#: singular matrix; caught per candidate or per step, so the search goes on or refuses naming the step.
_FAILURES = (ValueError, ArithmeticError, np.linalg.LinAlgError)


@lru_cache(maxsize=32)
def _mixed_plan(model, rises, tread, family=None):
    """The mixed plan (:func:`mixed_staircase_gait`): :func:`_mixed_tabled`'s; where it is refused, the
    search again with the "deep" tier (:mod:`._mixed_deep`, D81 (mixdeep)), its refusal the first's; refused
    still, a staircase of both signs refused at a climb after a climb is searched with the climbs' paced tier
    (:func:`._mixed_climbs.mixed_retry`, D114 (lowmix2)), last, so every plan found before is unchanged (where
    the plain search's refusal is a climb across the 0.04 m junction, or a climb after a climb below it in a
    long staircase (:func:`._mixed_climbs.low_run`, D156), before the transit retry instead:
    :func:`_transit_retry`; no staircase drawn from 0.04 m up has either). In a staircase of both signs each
    retry runs under its share of the budget, and those stopped there are resumed last (:func:`_shared`,
    D120 (budgetsplit)), and those stopped where their furthest step stalls too (D135 (smallchain):
    :func:`._mixed_budget.stalling`). Refused still, the sign-joint retry (:func:`._mixed_signjoint.retry`,
    D127 (signtier): the posed and deep tiers in one search), last, with what is left of the budget; where the
    refusals' features call for it (:func:`._mixed_signjoint.early`, D135), also first after the transit
    retry, under its share and clock (refused there, the last call repeats its refused search, which the
    budget's :func:`~._mixed_budget.begin` skips); where the plain search is refused at a lone deep stair
    between climbs that the transit retry got past (:func:`._mixed_transit.paced_wanted`, D144 (long100)),
    the transit retry's first search with the climbs' paced tier too, there, under its share; where the
    transit retry of tzafestas-human's flights is refused at a climb -> descent after two climbs
    (:func:`._mixed_transit.unplaced_wanted`, D151 (humanflight)), before that, the deep retry's search
    ranked without the foothold, under its share.

    ``family``: the plan's descent family (:func:`mixed_staircase_gait`'s), set as :data:`_FAMILY` for the
    search here, so that the cache's entry of a family is always that family's search, whoever calls it
    (review18: called with ``"crouched"`` outside :func:`mixed_staircase_gait`, the table's plan was
    searched and kept under the crouched key, then served to ``family="crouched"``)."""
    token = _FAMILY.set(family)
    try:
        return _mixed_planned(model, rises, tread)
    finally:
        _FAMILY.reset(token)


def _mixed_planned(model, rises, tread):
    """:func:`_mixed_plan`'s search, in the family :data:`_FAMILY` names."""
    from ..planning.planner import PlanRefused
    from ._mixed_climbs import across_junction, low_run, mixed_retry

    # The searched tier's counts are module state: afresh for each plan, so that a plan never depends on
    # what the process planned before it (D156 found the climbs' retry reading a previous plan's, D163).
    _mixed_transit.put_search_counts((0, {}))
    try:
        return _mixed_tabled(model, rises, tread)
    except PlanRefused as first:
        early = ((_mixed_signjoint.early, "signjoint", _mixed_signjoint.retry),  # D135 (smallchain)
                 (_mixed_transit.unplaced_wanted, _mixed_transit.UNPLACED_TIER,  # D151: climb -> descent
                  _mixed_transit.unplaced_retry),  # after climbs
                 (_mixed_transit.paced_wanted, _mixed_transit.PACED_TIER,  # D144 (long100): a lone deep
                  _mixed_transit.paced_retry))  # stair between climbs
        for wanted, name, retry in early:
            if wanted(model, rises, tread, first):
                plan = _early_retry(name, retry, model, rises, tread, first)
                if plan is not None:
                    return plan
        try:
            return _mixed_retried(model, rises, tread, first)
        except PlanRefused:
            pass
        if not (across_junction(model, rises, tread, first)  # else run before the transit retry already
                or low_run(model, rises, tread, first)):  # (D156: in the low family too)
            try:
                # (first bound now: the name goes when this except block ends, and the retry may be resumed)
                climbs = functools.partial(mixed_retry, model, rises, tread, first)
                return _shared("climbs", climbs, model, rises, tread, first)
            except PlanRefused:
                pass
        try:
            return _resumed(first)  # refused, it raises first
        except PlanRefused:  # D127 (signtier): last, the transition and the deep descents in one search
            return _mixed_signjoint.retry(model, rises, tread, first)


def _early_retry(name, retry, model, rises, tread, first):
    """One of :func:`_mixed_plan`'s early retries, ``retry(model, rises, tread, first)``, under its share of
    the budget (:func:`_shared`, as ``name``): its plan, or None where it is refused, the searched tier's
    counts (D83), which it starts afresh, then put back, so the retries after it search as they did
    without it."""
    from ..planning.planner import PlanRefused

    counts = _mixed_transit.search_counts()
    try:
        return _shared(name, functools.partial(retry, model, rises, tread, first), model, rises, tread, first)
    except PlanRefused:
        _mixed_transit.put_search_counts(counts)
        return None


def _mixed_retried(model, rises, tread, first):
    """The retries of :func:`_mixed_plan` after :func:`_mixed_tabled` refused (``first``, raised where they
    are refused too): the deep one, the own transitions' (:func:`._mixed_transit.own_retry`, D130, where the
    model and tread have them and the own search did not run before the transit retry: D134), the cross one
    (:mod:`._mixed_cross`, D91) and the joint one (D90)."""
    from ..planning.planner import PlanRefused
    from ._mixed_deep import DEEP_TIER, braking

    def cross():
        return _mixed_cross.retry(model, rises, tread, first)  # D91 (lowcross): refused, it raises first

    deep = any(rises[i] < 0.0 and rises[i + 1] < 0.0 for i in range(len(rises) - 1))  # down after down
    if not deep or not tier_keyed(DEEP_TIER, model.name, tread):
        return _shared("cross", cross, model, rises, tread, first)
    # D130 (humantransit): the model's own climb -> descent transitions (where it has them) after the deep
    # retry; where the plain search was refused at the descent just after a climb -> descent (what they were
    # drawn for) the own search ran before the transit retry already (D134, _transit_retry)
    own = _mixed_transit.own_rows(model.name, tread)
    own_first = _mixed_transit.own_first(model.name, tread, rises, first)
    brake = braking(model.name, rises, tread)  # D141 (descbrake): the deep and joint retries of descents only
    try:
        deep_search = functools.partial(_mixed_search, model, rises, tread, False, deep=True, brake=brake)
        return _shared("deep", deep_search, model, rises, tread, first)
    except PlanRefused:
        if own and not own_first:
            try:
                return _mixed_transit.own_retry(model, rises, tread)
            except PlanRefused:
                pass
        try:
            return _shared("cross", cross, model, rises, tread, first)
        except PlanRefused:
            if not any(_mixed_pair.wanted(rises, j) for j in range(1, len(rises) - 1)):
                raise  # no descent between descents: the joint search would repeat the deep one's
    try:  # D90 (deepjoint): and again with two descents searched jointly where a step has none
        pair = functools.partial(_mixed_search, model, rises, tread, False, deep=True, pair=True, brake=brake)
        return _shared("pair", pair, model, rises, tread, first)
    except PlanRefused:
        raise first from None


def _shared(retry, run, model, rises, tread, first):
    """``run()``, the retry ``retry`` of a plan (a key of :data:`._mixed_budget.RETRY_SHARES`' entries), in a
    staircase of both signs under its first share of the budget (:func:`._mixed_budget.share_for`, D120
    (budgetsplit)) and its stall clock (:func:`._mixed_budget.stall_for`, D135 (smallchain)): stopped at
    either, it is kept for :func:`_resumed` and ``first`` (the plain search's refusal) is raised, so the next
    retry runs with the rest. Elsewhere (one sign, a biped without shares, a retry its entry does not name
    (D134), a staircase on the budget's floor, or no plan under way) ``run()``, as before D120."""
    b = _mixed_budget.current()
    key = _key(model.name, 0.0, tread)[::2]
    share = _mixed_budget.share_for(key, retry, len(rises))
    if b is None or share is None or all((r > 0.0) == (rises[0] > 0.0) for r in rises):
        return run()
    at = len(b.searches)
    # the searched tier's count of its searches in the plan (D83's MAX_SEARCHES), which the retries after
    # the transit one do not reset: a resumed retry starts from it again, as the search it goes on
    state = _mixed_transit.search_counts()
    clock = _mixed_budget.stall_for(key, retry, len(rises))  # D135 (smallchain): where it stalls, stopped too
    try:
        with _mixed_budget.shared(share), _mixed_budget.stalling(clock, len(rises)):
            return run()
    except _mixed_budget.ShareSpent as e:
        if e.args[0] is not b:  # an outer plan's share (this plan is inside its search): its own
            raise
    own = b.searches[at:]
    b.stopped.append((max((s["reach"] for s in own), default=-1), len(b.stopped), retry, (run, state)))
    if retry == "transit" and not hasattr(first, "furthest_refusal"):  # where the cross retry aims (D91)
        got = [s["refusal"] for s in own if s["refusal"] is not None]
        if got:
            first.furthest_refusal = max(got, key=_mixed_transit._furthest)  # the first of the furthest
    raise first from None


def _resumed(first):
    """D120 (budgetsplit): the retries :func:`_shared` stopped at their share, resumed with the rest of the
    budget, the furthest reaching first (then in the order they ran): each search again from step 1, the
    memo handing it every step it simulated before its stop (so it goes on where it stopped, as one
    search). Raises ``first`` where every one is refused (or none was stopped)."""
    from ..planning.planner import PlanRefused

    b = _mixed_budget.current()
    if b is not None:  # D128 (keptspeed): a resumed retry's kept tries of the searched tier are repeats
        b.resumed = True
    try:
        while b is not None and b.stopped:
            b.stopped.sort(key=lambda s: (-s[0], s[1]))
            *_, (run, counts) = b.stopped.pop(0)
            _mixed_transit.put_search_counts(counts)
            try:
                return run()
            except PlanRefused:
                continue
    finally:  # D131 (review8): only the resumed retries; the sign-joint retry after them draws as ever
        if b is not None:
            b.resumed = False
    raise first from None


def _mixed_tabled(model, rises, tread):
    """The mixed plan of the tabulated shapes: the search with each step's own design; where it is
    refused and a climb beside a junction of the climb families could take the branch row
    (:func:`_junction_designs`, D78 (lowmixed)), the search again with those designs. A plan the first
    search finds is the one found before (bit for bit); the second search's refusal is the one reported
    where it got no further than the first. Refused still, a staircase of both signs is searched again
    with the posed and searched steps at its changes of sign (:func:`._mixed_transit.retry`, D83
    (mixtransit)); refused then too, the first refusal is reported."""
    from ..planning.planner import PlanRefused

    try:
        return _mixed_search(model, rises, tread, False)
    except PlanRefused as first:
        _mixed_budget.refused(first)  # the retries below draw from the plan's budget (D89 (budget))
        design_rises = _design_rises(rises, _junctions(model.name, tread))
        try:
            plain = [_design(model.name, r, tread, bands=False) for r in design_rises]
        except ValueError:  # a design rise without a design: refused as it was
            raise first from None
        if _junction_designs(model.name, tread, design_rises, plain) == plain:
            return _transit_retry(model, rises, tread, first)  # D83 (mixtransit): the posed tier
        try:
            return _mixed_search(model, rises, tread, True)
        except PlanRefused:
            return _transit_retry(model, rises, tread, first)


def _transit_retry(model, rises, tread, first):
    """The transit retry (:func:`._mixed_transit.retry`, D83); before it, where the plain search's refusal
    ``first`` is a climb after a climb across the junction of the climb families, the climbs' retry
    (:func:`._mixed_climbs.mixed_retry`, D114 (lowmix2)): the transit retry's tiers are at the changes of
    sign, and spent there first a 100-step walk's budget went before the climbs' retry ran. Each under its
    share (:func:`_shared`, D120). Where the refusal is the descent just after a climb -> descent and the
    model and tread have their own transitions, the own search (:func:`._mixed_transit.own_retry`) before
    it (D134 (humanshare)). D156 (lowflights): the climbs' retry first at a climb after a climb inside the low
    family too (:func:`._mixed_climbs.low_run`, under its own share), and run first, with the searched tier's
    counts afresh (:func:`._mixed_climbs.first_retry`)."""
    from ..planning.planner import PlanRefused
    from ._mixed_climbs import LOW_TIER, across_junction, first_retry, low_run

    if across_junction(model, rises, tread, first):
        try:
            climbs = functools.partial(first_retry, model, rises, tread, first)
            return _shared("climbs", climbs, model, rises, tread, first)
        except PlanRefused:
            pass
    elif low_run(model, rises, tread, first):  # D156 (lowflights): a climb after a climb below the junction
        try:
            climbs = functools.partial(first_retry, model, rises, tread, first)
            return _shared(LOW_TIER, climbs, model, rises, tread, first)
        except PlanRefused:
            pass
    if _mixed_transit.own_first(model.name, tread, rises, first):
        # D134 (humanshare): refused at the descent just after a climb -> descent, the model's own
        # transitions first (what they were drawn for): the plain search with them spent 365-1333 new steps
        # in the human's flights, where the transit retry spent 3594-6763 (to the budget) before it
        try:
            return _mixed_transit.own_retry(model, rises, tread)
        except PlanRefused:
            pass
    return _shared("transit", lambda: _mixed_transit.retry(model, rises, tread, first), model, rises, tread,
                   first)


def _mixed_search(model, rises, tread, junction, paced=False, posed=False, deep=False, stop=False,
                  cross=False, pair=False, jump=False, name=None, own=False, brake=False, unplaced=False):
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..sim.simulate import InitialState
    from ..terrain import Staircase
    from .plan import GaitPlan
    from .reference import StepReference

    junctions = _junctions(model.name, tread)
    if stop:  # the climbs' junction stop (D82's addendum (lowjunction)): only in the climbs' last retry
        junctions = tuple(sorted(junctions + _climb_junctions(model.name, tread)))
    design_rises = _design_rises(rises, junctions)
    designs = []
    for j, r in enumerate(design_rises):
        try:
            designs.append(_design(model.name, r, tread, bands=False))  # D80: the plans as verified
        except ValueError as e:  # a slewed design rise without a design (none today: every one is inside)
            raise _refusal(model, rises, tread, j + 1, e) from None
    if junction:  # the retry across a junction of the climb families (D78; "inside": lowjunction)
        inside = {"inside": True} if junction == "inside" else {}  # D78's call as it was otherwise
        designs = _junction_designs(model.name, tread, design_rises, designs, **inside)
    # D90 (deepjoint): the joint retry counted as a search of its own, as D91's cross retry
    search = "pair" if pair else _mixed_cross.TIER if cross else _mixed_budget.label(junction, paced, posed,
                                                                                   deep, stop)
    search = name or search  # D127 (signtier): a retry's search under its own name
    # D114 (lowmix2): the cross tier's aims in its flags, as the jump tier's (D99): its second search, aimed
    # at other changes of sign, is not a repeat of the first (D108 found it skipped as one)
    flags = (paced, posed, deep, *((True, tuple(sorted(_mixed_cross._AT))) if cross else ()),
             *(("pair",) if pair else ()))
    if jump:  # D99 (jumpclimb): the jump retry a search of its own, each of its aims another search
        search, flags = _mixed_jump.TIER, (*flags, *_mixed_jump.flags())  # D142: its high risers
    if own:  # D130 (humantransit): the model's own climb -> descent transitions, a search of its own
        search, flags = "own", (*flags, "own")
    if brake:  # D141 (descbrake): a braking deep or joint retry is not a repeat of one that does not brake
        flags = (*flags, "brake")
    if unplaced:  # D151 (humanflight): ranked without the foothold, not a repeat of a search ranked with it
        flags = (*flags, "unplaced")
    place_weight = 0.0 if unplaced else PLACE_WEIGHT  # D151: the clean candidates by support margin alone
    same = _mixed_budget.begin(search, flags, design_rises, designs)
    if same is not None:  # D89 (budget): this search would repeat one refused before it, step for step
        raise same
    try:
        first = _gait(model, rises[0], tread, designs[0], 1)  # its starting step
    except _FAILURES as e:
        raise _mixed_budget.noted(_refusal(model, rises, tread, 1, e)) from None
    terrain = Staircase(rises=rises, tread=tread, start=0.2)
    w = 0.1 * model.total_mass * model.gravity
    grace = _key(model.name, 0.0, tread)[::2] in LIFTOFF_GRACE_AT  # D148 (tread42): a scuff at lift-off

    sims = [0]  # steps simulated: the backtracking's budget
    control = []  # the search's computed-torque controller, made at its first step (D117)

    def step(table, state, k):
        """Simulate step k - 1 of the plan from ``state``: (result, worst support margin) or None."""
        sims[0] += 1
        # D97 (refusefast): a simulation an earlier search of this plan made (or this one) is recalled,
        # not repeated: the same outcome, bit for bit, and no step of the budget drawn
        key = _mixed_budget.sim_key(model, rises, tread, first.outputs, table, state, k)
        kept = _mixed_budget.recall(key, 1, k - 1)
        if kept is None:
            _mixed_budget.draw(1, k - 1)  # the plan's budget (D89 (budget)): a retry's step spent, or stops
            try:
                # D117 (refusespeed2): the search's one controller re-armed with each step's table (the
                # same run, bit for bit), not made and validated anew at every step
                ref = StepReference((table,))
                ct = control[0].rearmed(ref) if control else ComputedTorque(model, ref, bandwidth=BANDWIDTH,
                                                                            outputs=first.outputs)
                if not control:
                    control.append(ct)
                r = simulate(model, ct, initial=state, terrain=terrain, steps=1, mu=MU, contact="record")
                kept = (r, _clean_margin(r, rises, tread, k, w, grace), None)
            except _FAILURES as e:  # a candidate that cannot be walked from this state (D67): not clean
                kept = (None, None, e.with_traceback(None))  # kept (D97) without the frames it held
            _mixed_budget.keep(key, kept)
        if kept[2] is not None:
            errors.append(kept[2])
            return None, None
        return kept[0], kept[1]

    errors = []  # the exceptions of the candidates that could not be simulated (D67)

    wide = tier_keyed(WIDE_TIER, model.name, tread)  # (model, tread mm) or a span of them (D157)
    from . import _mixed_deep
    from ._mixed_deep import DEEP_BUDGET, deep_tried, haste, hasty

    brake = brake and deep  # D141 (descbrake): braking is the deep tier's

    budget = (DEEP_BUDGET if deep else _mixed_jump.JUMP_BUDGET if jump else SIM_BUDGET) * len(rises)  # D81/99
    pairs = _mixed_pair.Pairs() if pair else None  # D90 (deepjoint): the joint search's clean steps
    # D122 (uniformedge): the deep retry of descents only splices as the joint search does where its
    # furthest step stalls (_mixed_pair.stalled), on from its own frames; grew: the sims when its furthest
    # step last grew, and that step (D129: not moved back by a failed whole-plan walk, so regrowing the
    # steps the walk sent the search back over is no growth)
    joins, grew = deep and not pair and _mixed_pair.joins(model.name, rises, tread), [0, 0]
    # D129 (hundred): in a long staircase of descents only the deep retry keeps its furthest frames after a
    # whole-plan walk sent it back, and the joint retry resumes from them (_mixed_pair.resumes), not step 1
    long = _mixed_pair.resumes(model.name, rises, tread)
    keeps, resume = joins and long, _mixed_pair.resumed(rises) if pair and long else None

    # The fallback tiers, in the order tried: the neighbouring designs' shapes, the wide tier (D73), the deep
    # tier's searched descents (D81 (mixdeep)), the late transitions (D73), the paced climbs (D82 (mixclimb)),
    # the posed and searched steps (D83 (mixtransit)); each retry's own only in its search.
    tiers_order = ("near", "wide", *(("deep",) if deep else ()), "late", *(("paced",) if paced else ()),
                   *(_mixed_transit.TIERS if posed else ()),
                   *((_mixed_cross.TIER,) if cross else ()),  # D91 (lowcross): the cross tier, last
                   *((_mixed_jump.TIER,) if jump else ()))  # D99 (jumpclimb): the jump tier, after it
    # the tiers searched with the step after (their own aims, kept next steps and paired steps)
    paired_tiers = (*((_mixed_cross,) if cross else ()), *((_mixed_jump,) if jump else ()))

    def walk(k, state, tables, ctx, rate=None, place=None, tiers=None):
        """Step k - 1's clean candidates, best support margin first (with ``rate``: the arrival's stance
        rate nearest it first), the last result tried and the fallback tiers tried. ``place``: a climb's
        reference with its fall delayed by a shift (of the step time): a climb lands in motion, where
        its foot meets the tread, so where the best candidate lands more than PLACE_TOLERANCE off its
        foothold, the fall is shifted, by secant steps on the simulated landing (up to three; D45's
        handle). The fallback tiers ("near": the neighbouring designs' shapes; "wide": every tabulated
        descent's, D73) are tried where ``tables`` leave no clean candidate, or, given ``tiers``, those
        tiers alone (a step whose clean candidates the backtracking has spent, D73)."""
        n0 = len(errors)
        tried = [t for t in ((table, *step(table, state, k)) for table in tables) if t[1] is not None]
        good = [t for t in tried if t[2] is not None]
        used = set()
        for tier in tiers_order:
            done = good and not (tier == "deep" and deep and all(hasty(t[1]) for t in good))  # D81: brake
            if done and tier == "deep" and brake and _mixed_deep.brakes(rises, k - 1):  # D141: and land calm
                done = any(_mixed_deep.calm(model, tread, t[1]) for t in good)
            # D91/D99: a change of sign's or a jump's pair is searched even where the step has clean ones
            done = done and not any(tier == m.TIER and m.wanted(k - 1) for m in paired_tiers)
            if tier == "paced":  # D82 (mixclimb): a climb after a climb, also where the clean ones land off
                from ._mixed_climbs import paced_wanted

                if not paced_wanted(rises, tread, k, good, tiers, ctx):
                    continue
            elif (tiers is None and done) or (tiers is not None and tier not in tiers) or k < 2 or not ctx:
                continue
            if tier == "wide" and not (rises[k - 1] < 0.0 and rises[k - 2] < 0.0 and wide):
                continue
            if tier == "deep" and not (rises[k - 1] < 0.0 and rises[k - 2] < 0.0):
                continue
            searched = (*_mixed_transit.TIERS, _mixed_cross.TIER, _mixed_jump.TIER)
            if tier not in searched and (tier == "late") != (rate is not None):
                continue
            # near: a descent whose own design's steps all slip from where the biped is (after a fast
            # arrival: -0.018 to -0.010 m in seed 0's 100-step staircase), the step re-anchored with the
            # neighbouring designs' shapes, one stair of its own rise down all the same; wide: a descent
            # between very different ones (D73: after -0.047 m, arriving at 2.6 rad/s, a -0.04 m stair
            # walks only with the shallow designs' straight stance), every tabulated descent's shape.
            used.add(tier)
            if tier == "near":
                tabs = _neighbour_steps(model, rises, tread, design_rises, designs, k - 1, *ctx)
            elif tier == "wide":
                tabs = _wide_steps(model, rises, tread, k - 1, *ctx)
            elif tier in _mixed_transit.TIERS:
                tabs = _mixed_transit.steps(tier, model, rises, tread, designs, k - 1, *ctx, state,
                                            first.outputs, posed)  # fmt: skip
            elif tier == "paced":  # a climb's pace and fall searched at its state (D82 (mixclimb))
                from ._mixed_climbs import paced_climbs

                tabs = paced_climbs(model, rises[k - 1], tread, designs[k - 1], *ctx[:2])
            elif tier == "late":
                tabs = _transit_tables(model, rises[k - 1], tread, designs[k - 1], *ctx[:2], LATE_TRANSITS)
            if tier == _mixed_cross.TIER:  # a change of sign searched with the step after it (D91 (lowcross))
                from ._mixed_cross import cross_tried

                more = cross_tried(model, rises, tread, designs, k - 1, *ctx, state,
                                   lambda t: (t, *step(t, state, k)), lambda t, s: step(t, s, k + 1))
            elif tier == _mixed_jump.TIER:  # a jump searched with the step after it (D99 (jumpclimb))
                more = _mixed_jump.jump_tried(model, rises, tread, designs, k - 1, *ctx, state,
                                              lambda t: (t, *step(t, state, k)),
                                              lambda t, s: step(t, s, k + 1))  # fmt: skip
            elif tier == "deep":  # a step searched for this state, simulated as drawn (D81 (mixdeep))
                more = deep_tried(model, rises, tread, k - 1, *ctx, lambda t: (t, *step(t, state, k)), state,
                                  lambda t, s: step(t, s, k + 1), brake=brake)
            else:
                more = [t for t in ((table, *step(table, state, k)) for table in tabs) if t[1] is not None]
            tried += more
            good += [t for t in more if t[2] is not None]
        last = tried[-1][1] if tried else (errors[-1] if len(errors) > n0 else None)

        def miss(t):  # where the foot landed from its foothold, k treads from the start (m)
            return float(t[1].impacts[0].foot[0]) - k * tread

        def off(t):  # how far past PLACE_TOLERANCE the foot landed from its foothold (m)
            return max(0.0, abs(miss(t)) - PLACE_TOLERANCE)

        if place is not None and good and min(off(t) for t in good) > 0.0:
            x = -miss(min(good, key=off)) / FALL_STRIDE  # the best one's miss, undone by the fall's timing
            seen = []  # (shift, miss) of the placed steps that landed on the stair
            for _ in range(3):
                table = place(x)
                if table is None:
                    break
                t = (table, *step(table, state, k))
                if t[1] is None:
                    break
                if t[1].impacts and abs(t[1].impacts[0].foot[1] - sum(rises[:k])) < 1e-6:
                    seen.append((x, miss(t)))
                if t[2] is not None:
                    good.append(t)
                    if off(t) == 0.0:
                        break
                if not seen:
                    break
                if len(seen) > 1 and abs(seen[-1][1] - seen[-2][1]) > 1e-6:  # secant
                    (x0, e0), (x1, e1) = seen[-2:]
                    x = x1 - e1 * (x1 - x0) / (e1 - e0)
                else:
                    x = seen[-1][0] - seen[-1][1] / FALL_STRIDE

        for m in paired_tiers:  # D91 (lowcross), D99 (jumpclimb): the paired steps alone
            if any(m.paired(t) for t in good):
                return [t for t in good if m.paired(t)], last, used
        if rate is not None:  # a transition step: the one that arrives nearest the descent's cycle
            return sorted(good, key=lambda t: abs(float(t[1].impacts[0].dtheta_minus[0]) - rate)
                          + place_weight * off(t)), last, used  # fmt: skip
        if brake and _mixed_deep.brakes(rises, k - 1):  # D141: onto a stair before a deep one, slowest first
            return sorted(good, key=lambda t: _mixed_deep.rank_key(model, t)), last, used
        return sorted(good, key=lambda t: -t[2] + place_weight * off(t)
                      + (haste(t[1]) if deep else 0.0)), last, used  # D81: the deep retry brakes

    verified = [0]

    state = InitialState(first.theta0, first.dtheta0, 0, (0.0, 0.0))
    # frames[j]: (the state step j starts from, its clean candidates best first, the one in use)
    good, last, _ = walk(1, state, [first.reference.tables[0]], None)
    # frames[j][3]: what step j's spare tiers need (its context, its rate, the tiers not yet tried), or None
    frames = [[state, good, 0, None]]
    fail, deepest = (1, last), 1  # the furthest step that failed (its count, its last result)
    if resume is not None:  # D129: the deep retry's kept frames (a walk-verified prefix), searched on
        frames, fail = resume
        deepest = len(frames)
    PLAN_STEP_TIMES.clear()
    PLAN_STEP_CPU.clear()
    clock, cpu = time.perf_counter(), time.process_time()
    while True:
        st, good, i, spare_tiers = frames[-1]
        if i >= len(good) and spare_tiers is not None and sims[0] < budget:
            # This step's clean candidates are spent: first its fallback tiers that it did not need
            # (D73): a step between very different descents may leave a state only another shape of
            # the step before's lets the next step leave.
            frames[-1][3] = None
            ctx_, rate_, rest = spare_tiers
            more, _, _ = walk(len(frames), st, [], ctx_, rate_, None, rest)
            if more:
                frames[-1][1] = good + more
                continue
        if i >= len(good):
            # This step's clean candidates are spent: the next best of the step before, within
            # BACKTRACK steps of the furthest one reached (a transition step that lands clean may
            # leave a state the descent after it cannot leave; bounded, so a plan stays cheap).
            spare = sims[0] < budget
            if len(frames) >= deepest - BACKTRACK + 2 and len(frames) > 1 and spare:
                frames.pop()
                frames[-1][2] += 1
                continue
            raise _mixed_budget.noted(_refusal(model, rises, tread, *fail))
        k = len(frames)
        if k == len(rises):
            # The plan walked whole, as the walk will: each step above was simulated from its start
            # state with the control period's grid restarted there, the walk's grid runs on through
            # the impacts (a plan's step 9 slipped 8 ms after its impact in the walk, not alone).
            plan = [f[1][f[2]][0] for f in frames]
            key = _mixed_budget.walk_key(model, rises, tread, first, plan)  # D97: walked before, recalled
            kept = _mixed_budget.recall(key, len(rises), len(rises))
            if kept is None:
                _mixed_budget.draw(len(rises), len(rises))  # the whole plan walked: as many steps (D89)
                try:
                    kept = (_first_unplanned(model, rises, tread, first, terrain, plan), None)
                except _FAILURES as e:  # the whole plan's walk cannot be simulated (D67)
                    kept = (None, e.with_traceback(None))  # kept (D97) without its frames
                _mixed_budget.keep(key, kept)
            bad, e = kept
            if e is not None:
                raise _mixed_budget.noted(_refusal(model, rises, tread, len(rises), e)) from None
            if bad is None:
                break
            if verified[0] >= MAX_VERIFY:
                from ..planning.planner import PlanRefused

                raise PlanRefused(f"mixed staircase {_words(rises)}: step {bad} (onto a rise of "
                                 f"{rises[bad]:g} m) does not walk as planned in the whole plan's walk on "
                                 f"the nominal model after {MAX_VERIFY} re-plans; "
                                 f"{_range_words(model.name, tread)}")  # fmt: skip
            verified[0] += 1
            if bad + 1 >= fail[0]:  # a refusal names it, not a step the search passed long before
                fail = (bad + 1, "walk")
            del frames[bad + 1:]
            frames[bad][2] += 1  # that step's next candidate, and the search goes on from there
            deepest = bad + 1
            continue
        try:
            nxt, tables, ctx, rate, place = _step_candidates(model, rises, tread, designs, k, good[i][1], st)
            if own:  # D130: at a climb -> descent the model's own transitions too
                tables = tables + _mixed_transit.own_steps(model, rises, tread, k, *ctx[:2])
            if pairs is not None:  # D90: a step the joint search found clean from here, tried first
                tables = pairs.remembered(nxt) + tables
            good_next, last_next, used = walk(k + 1, nxt, tables, ctx, rate, place)
        except _FAILURES as e:  # building this step's candidates failed from this state (D67): as if
            good_next, last_next, used = [], e, set()  # none walked; the search goes on (another state, or
            ctx = None  # a refusal)
        if good_next:
            rest = set(tiers_order) - used
            frames.append([nxt, good_next, 0, (ctx, rate, rest) if rest and ctx is not None else None])
            if len(frames) > len(PLAN_STEP_TIMES) + 1:  # reached for the first time: its cost, backtracking
                PLAN_STEP_TIMES.append(time.perf_counter() - clock)  # included
                PLAN_STEP_CPU.append(time.process_time() - cpu)
                clock, cpu = time.perf_counter(), time.process_time()
            if len(frames) > grew[1]:
                grew[:] = sims[0], len(frames)
            if keeps and verified[0] and len(frames) > deepest:  # D129: a whole walk's prefix searched on
                _mixed_pair.keep(frames, fail, rises)
            deepest = max(deepest, len(frames))
        else:
            if k + 1 >= fail[0]:
                fail = (k + 1, last_next)
            if joins and pairs is None and _mixed_pair.stalled(sims[0] - grew[0], len(rises)):
                pairs = _mixed_pair.Pairs()  # D122: joint from here on
            if pairs is not None and sims[0] < budget:  # D90: step k - 1 searched jointly with this one
                _mixed_pair.splice(frames[-1], model, rises, tread, k - 1, step, pairs)
            frames[-1][2] += 1
    tables = [f[1][f[2]][0] for f in frames]
    return GaitPlan(StepReference(tuple(tables)), first.theta0, first.dtheta0, first.outputs, 0.0)


def _design_cycle(model, rise, tread, options):
    """The periodic step (:func:`~bipedlab.gaits.tzafestas.walking_cycle`) of the descent design
    ``options`` (a dict), through the very cache entry its gait's (``descent_gait``) fills: each new
    design rise of a mixed staircase costs one cycle (~60 ms), not one per use. ValueError if none."""
    from .tzafestas import _cycle, _descent_posture

    o = dict(options)
    ks = o.get("stance_knee", 0.0)
    qh, qk = _descent_posture(model, rise, tread, o["swing_knee"], ks)
    T = o["step_time"]
    key = (model, T, qh, qk, o["swing_fraction"], o["knee_fraction"] * T / T, o["knee_lift"],
           o["lift_fraction"], rise, ks, o.get("yield_fraction", 0.0),
           o.get("start_load", 1.0))  # as walking_gait keys it
    return _cycle(*key)  # a missing cycle is searched once (tzafestas._NO_CYCLE, D67)


@lru_cache(maxsize=256)
def _cycle_rate(model, rise, tread, options):
    """The stance rate before touchdown on the periodic step of the descent design ``options``
    (:func:`~bipedlab.gaits.tzafestas.walking_cycle`'s omega), or None where it has none."""
    try:
        return float(_design_cycle(model, rise, tread, dict(options)).omega)
    except ValueError:
        return None


def _paced(model, rise, tread, options, theta_plus, dtheta_plus, arrival_rate):
    """:func:`paced_descent_step` with its cycle from :func:`_design_cycle` (the same pace,
    :func:`~.stair_designs.paced_options`; a crouched row's gain, D92, D170, the table's rows have none)."""
    from .tzafestas import descent_step

    o = {k: v for k, v in options.items() if k != DESCENT_PACE}
    omega = _design_cycle(model, rise, tread, o).omega
    return descent_step(model, rise, theta_plus, dtheta_plus, tread=tread,
                        **paced_options(options, omega, arrival_rate))  # fmt: skip


@lru_cache(maxsize=256)
def _periodic_table(model, rise, tread, options):
    """The periodic step's table of the design ``options`` at ``rise``: a mixed staircase's
    candidate "own" step, cached by what it depends on.

    A descent's gait would otherwise also search the starting step's push (a secant over the zero
    dynamics, ~0.15 s) that a mixed staircase never uses: its first step comes from the first
    rise's full gait. Any push gives the same periodic table, so the secant is skipped by naming one.
    """
    opts = dict(options)
    if rise < 0.0:
        opts.setdefault("start_rate", 1.0)
    return _gait(model, rise, tread, opts, 1).reference.tables[-1]  # re-anchored descents: the last


#: (model, tread in mm) -> the deepest rise (m) a random descent (:func:`random_staircase`) draws: the
#: range over which the random staircases were verified (D44: -0.03 m; D73: -0.04 m, 50 uniform draws at
#: seeds 0-9, 100 at seeds 0-7 and 50-step random walks of 1 cm at seeds 0-9 plan and walk; to -0.045 m
#: seeds 0, 3, 6 of 0-9 are refused, to -0.05 m all ten, a step after a jump of 3 cm or more up out of
#: the delayed-yield descents; the random walks of 1 cm to -0.07 m walk at 9 of seeds 0-9; D81 (mixdeep):
#: -0.045 m, the same staircases at every seed with the deep tier's retry, and the 1 cm walks to -0.07 m at
#: 10 of 10; to -0.05 m 8 of 10 uniform draws walk, a jump up out of a deep stair slipping; D90 (deepjoint):
#: -0.0475 m, 50 uniform draws at seeds 0-9 and 100 at seeds 0-7 (planned by the plain search and the deep
#: retry); with the joint search's retry (:mod:`._mixed_pair`) to -0.05 m the 50-step draws walk at all ten,
#: the 100-step ones at 6 of 8, the retry's budget spent; to -0.06 m seed 0 is refused; the 1 cm walks
#: keep RANDOM_WALK_DESCENT_DEEPEST). D98 (deep05): under D89's one budget, to -0.05 m, 50 steps 8 of 10 and
#: 100 steps 6 of 8: the deep retry spends the whole budget, the joint retry never runs (kept at -0.0475 m).
#: D115 (deepmix), with D97's memo: the deep retry stops at its own bound having drawn ~5800 new steps, the
#: joint one runs; 50 steps seed 6 plans (7482 of 7500), seed 2 is refused at step 48 (it plans at 8101):
#: kept at -0.0475 m. D122 (uniformedge): the deep retry of descents only splices as the joint search does
#: where its furthest step stalls (``_mixed_pair.JOIN_STALL``, 20 simulated steps a stair): to -0.05 m all
#: ten 50-step draws plan and walk (seed 2 at 4278 new steps of the 7500, its deep retry stalled at step 31
#: for 3151 of them on main; seed 6 at 7276), to -0.055 m all ten (seeds 5 and 8, refused on main with the
#: budget spent, at 4035 and 6551), so -0.055 m since; to -0.06 m 6 of 10. The 100-step draws hold at
#: -0.0475 m (D90, seeds 0-7), not at -0.055 m (seeds 1, 2 refused) nor at -0.05 m (seed 2). D129 (hundred):
#: the joint retry of a staircase of descents over 50 stairs resumes from the prefix the deep retry's
#: whole-plan walk verified (``_mixed_pair.resumes``): to -0.055 m seed 2 plans (14 596 new steps of the
#: 15 000), seed 1 is still refused (it plans with 17 450), so the 100-stair draws stay verified at -0.0475 m.
#: D137 (descents), main 7990486: to -0.06 m 6 of 10 again (0, 5, 7 the budget, the deep retry's own bound
#: met at steps 45, 35, 25; 2 not), to -0.0575 m 5 of 10; seed 7 is refused with 30 000 new steps too (12 763
#: drawn): past one or two deep stairs no step is clean from where the biped arrives, a missing step. D141
#: (descbrake): the deep and joint retries braking in descents only (``_mixed_deep.BRAKE_CALM`` at 7.0 rad/s,
#: measured, not keyed for this biped): to -0.06 m 8 of 10 (0 and 2 newly), to -0.0575 m 4, to -0.055 m 9
#: (seed 8 refused), so kept at -0.055 m without it.
RANDOM_DESCENT_DEEPEST: dict = {("tzafestas-small", 362): -0.055}
#: tzafestas-human at 0.533 m (D116 (humanmix), 50 uniform draws, seeds 0-9): to -0.08 m all ten plan and walk
#: (1.1-5.2 s of CPU, no retry: the wide tier in the plain search; without it seeds 7 and 8 were refused),
#: to -0.05 and -0.03 m all ten with no backtracking; to -0.09 m seed 1 is refused (step 20, -0.069 ->
#: -0.03 m, the deep and joint retries exhausted at 5619 new steps); to -0.11 m, before the deep retry, none.
#: D137 (descents), all ten seeds on main 7990486: to -0.09 m 5 of 10 (1, 5, 7 refused with the deep and joint
#: retries exhausted, 8 and 9 the budget; seed 9 refused with 30 000 too), to -0.085 m 7 of 10 (5, 7, 8).
#: D141 (descbrake), braking in descents only (``_mixed_deep.BRAKE_CALM``, 7.0 rad/s): to -0.085 m 8 of 10
#: (seed 8 by the deep retry; 5 and 7 refused at steps 9 and 25, after two deep stairs in a row), to -0.09 m
#: 6 of 10 (seed 9 newly), kept.
RANDOM_DESCENT_DEEPEST[("tzafestas-human", 533)] = -0.08
#: (model, tread in mm) -> the deepest rise (m) a random walk of descents (``sign=-1`` with ``step``) draws:
#: RANDOM_DESCENT_DEEPEST's value where those walks were verified (D81: -0.045 m, seeds 0-9), kept when it
#: moved (D90 (deepjoint): the 1 cm walks to -0.0475 m are refused at seeds 7 and 9 of 0-9, to -0.05 m at 7).
#: -0.07 m (the table's deepest held row) since D177: on today's planner the 1 cm walks drawn to -0.07 m plan
#: and walk at all of seeds 0-9 over 50 stairs (nine by the plain search, seed 7 by the deep retry, 3824 new
#: steps of 7500) and 0-3 over 100 (seeds 1 and 2 by the deep retry, 1452 and 3835 of 15 000), measured in
#: D175 (smallmixcrouch); tests/test_mixed_deep.py walked those 50-stair ones since D81.
RANDOM_WALK_DESCENT_DEEPEST: dict = {("tzafestas-small", 362): -0.07}
#: tzafestas-human at 0.533 m (D116): 1 cm walks to -0.06 m plan and walk at all of seeds 0-9 (the plain
#: search, no backtracking); to -0.07 m 9 of 10 (seed 8, step 29: -0.068 -> -0.069 m after a run of -0.06 ...
#: -0.07 m stairs, the deep and joint retries exhausted at 2233 new steps); to -0.11 m 6 of 10.
RANDOM_WALK_DESCENT_DEEPEST[("tzafestas-human", 533)] = -0.06
#: (model, tread in mm) -> the deepest rise (m) a random walk of descents of a ``step`` other than 1 cm
#: draws, where it is not :data:`RANDOM_WALK_DESCENT_DEEPEST`'s. review20: D177 measured the
#: 1 cm walks to -0.07 m only; the 2 cm walks drawn there (50 stairs, seeds 0-9, each planned cold under the
#: default budget, walked and checked on the trajectory) plan 7 of 10 (4, 5, 6 refused at steps 48, 8, 12:
#: inadmissible impacts and slips), drawn to D81's -0.045 m, their default before D177, 9 of 10 (seed 8
#: refused at step 15, a slip). So other steps keep their draws of before D177; no step but 1 cm is verified.
OTHER_STEP_WALK_DESCENT_DEEPEST: dict = {("tzafestas-small", 362): -0.045}
#: (model, tread in mm) -> the lowest rise (m) a random climb (``sign=+1``) draws: the range over which the
#: random climbs were verified. 0.05 m until D82 (mixclimb), so that the low climbs tabulated since D69
#: (lowsmall) left every seeded staircase as it was; 0.02 m since: 50 uniform draws walk at seeds 0-9 (as
#: from 0.04 m; from 0.03 m 9 of 10, from 0.01 m 8 of 10; 1 cm random walks from 0.02 m 8 of 10, from
#: 0.01 m all ten), with the retry's paced climbs (:mod:`bipedlab.gaits._mixed_climbs`); kept by D99
#: (jumpclimb): with the jump retry (:mod:`bipedlab.gaits._mixed_jump`) from 0.01 m seed 8 plans only given
#: 10400 simulated steps of retries (the default is 7500), seed 7 not at all. D122 (uniformedge), the jump
#: retry before the stopped one: from 0.01 m seed 8 plans and walks (4684 new steps: paced 2641, jump
#: 2043), seed 7 is refused (step 8; the paced retry reaches step 39, 0.093 -> 0.025 m, at 2576 new steps
#: and stalls there for 2685 more, the jump retry gets no further than step 40): 9 of 10, kept at 0.02 m.
#: D142 (highriser): 0.01 m since: with the high riser's climbs in the jump retry (:mod:`._mixed_jump`)
#: seed 7 plans (7004 new steps of the 7500: paced 5261, jump 1743; its step 41, 0.037 -> 0.098 m, tripped
#: from every state before) and all ten walk clean (0, 4, 5, 6, 9 by the plain search, 1 and 2 by the
#: junction retry, 3 by the paced one, 7 and 8 by the jump retry); 100 steps at seeds 0-3 2 of 4 as before
#: (1, and 2 by the jump retry; 0 and 3 refused with the 15 000 spent).
RANDOM_CLIMB_LOWEST: dict = {("tzafestas-small", 362): 0.01}
#: tzafestas-human at 0.533 m (D116 (humanmix), 50 uniform draws, seeds 0-9): in 0.04 ... 0.13 m
#: (RANDOM_CLIMB_HIGHEST) all ten plan and walk (each by the paced climbs' retry, 2115-5013 new steps of the
#: 7500; plan 10.3-19.0 s of CPU), in 0.04 ... 0.12 m too; over the whole table, 0.01 ... 0.16 m, 6 of 10
#: (seeds 0, 4, 5, 9: jumps of 3-13 cm, budget). Its 1 cm random walks in 0.04 ... 0.13 m walk at all ten
#: (seed 2 by the paced retry, 777 new steps), and over the whole table at all ten by the plain search.
#: D136 (climbs), on main at 7990486: in 0.02 ... 0.14 m all ten plan and walk (nine by the paced retry,
#: seed 5 by the jump retry; 2881-6010 new steps of the 7500, plan 7.0-17.2 s of CPU), and at 100 steps
#: seeds 0-3 (by the paced retry, 5913-9724 new steps of the 15 000); its 1 cm walks in 0.02 ... 0.14 m at
#: all ten (and 100 steps at 0-3) by the plain search: 0.02 m since (RANDOM_CLIMB_HIGHEST 0.14 m). Also all
#: ten in 0.03 ... 0.13, 0.04 ... 0.14, 0.03 ... 0.14 and 0.03 ... 0.15 m (50 steps); in 0.02 ... 0.15 m 9 of
#: 10 (seed 5: step 14, 0.147 -> 0.137 m, the paced and jump retries spending the budget at steps 11-12).
#: D152 (humanclimbs), the climbs' paced search under a stall clock (``_mixed_climbs.PACED_STALL``): in
#: 0.01 ... 0.14 m all ten plan and walk (seeds 1 and 5, refused by the budget before, by the jump retry at
#: 7030 and 7443 new steps of the 7500), and 100 steps at seeds 0-3 (at most 10 682 of the 15 000), its 1 cm
#: walks too (50 steps at 0-9, 100 at 0-3, the plain search): 0.01 m since (the table's lowest). 0.015 ...
#: 0.14 m 9 of 10 (seed 5, the budget); the top stays 0.14 m (0.145 and 0.15 m: seed 5 refused).
RANDOM_CLIMB_LOWEST[("tzafestas-human", 533)] = 0.01  # 0.02 m from D136 (climbs) to D152
#: (model, tread in mm) -> the lowest rise (m) a random walk of climbs (``sign=+1`` with ``step``) draws,
#: where it is not RANDOM_CLIMB_LOWEST's: tzafestas-small's 1 cm walks were verified from 0.01 m (D82: all ten
#: of seeds 0-9, 2, 3 and 8 by the retry; tests/test_mixed_climbs.py walks them), its uniform draws from 0.02
#: m only until D142 (from 0.01 m since, the same), and from 0.02 m D82 measured the walks at 8 of 10: until
#: D139 a walk drew from 0.02 m (the uniform draws' edge), a range whose ten were not all verified. The
#: human's walks are verified from its RANDOM_CLIMB_LOWEST (D136).
RANDOM_WALK_CLIMB_LOWEST: dict = {("tzafestas-small", 362): 0.01}
#: (model, tread in mm) -> the lowest climb (m) a random walk of both signs (``sign=0, flight=None``) draws:
#: RANDOM_CLIMB_LOWEST's value where those walks were verified (D55, D73), kept when it moved (D82). D109
#: (bothsigns), re-measured with D97's memo (50 steps, seeds 0-9, descents to -0.05 m): from 0.04 m 9 of
#: 10 (seed 8: step 28, -0.049 -> -0.047 m, budget), from 0.03 m 9 of 10 (seed 8: step 3, 0.035 -> 0.041 m
#: out of a descent, the retries exhausted), from 0.02 m 9 of 10 (seed 8: step 4, 0.034 -> 0.042 m, no
#: retry reaches it): kept at 0.05 m. D114 (lowmix2), with the climbs' retry inside a staircase of both signs
#: (:func:`bipedlab.gaits._mixed_climbs.mixed_retry`) and the cross retry mended: from 0.02 m all ten (seeds 2
#: and 8 by the climbs' retry, 2217 and 3015 new steps of the 7500; 1, 6, 7 by climb_plan, climbs only), so
#: 0.02 m since; 100 steps at seeds 0-3 only 2 of 4 (2: step 42, 0.035 -> 0.041 m, and 3: step 71, 0.034 ->
#: 0.043 m, both across the 0.04 m junction, the budget spent; the slow tests walk D109's 0.05 m draws at 100
#: steps); from 0.03 m 9 of 10 (seed 8: step 3, 0.035 -> 0.041 m, budget), from 0.01 m 9 of 10 (seed 6, climbs
#: only: climb_plan refused at step 3, 0.04 -> 0.037 m). Fewer walks change sign from 0.02 m (3 of 10, 6 from
#: 0.05 m): the climbs' longer span.
BOTH_SIGNS_CLIMB_LOWEST: dict = {("tzafestas-small", 362): 0.02}
#: tzafestas-human at 0.533 m (D116 (humanmix), 50 steps, seeds 0-9, descents to -0.06 m): from the table's
#: 0.01 m (to its 0.16 m top) all ten plan and walk by the plain search (0.8-2.6 s of CPU); the walk spends
#: most of its time in the climbs' 15 cm span: seeds 2 and 8 change sign (8 and 5 times), 3 descends only.
BOTH_SIGNS_CLIMB_LOWEST[("tzafestas-human", 533)] = 0.01
#: (model, tread in mm) -> the highest rise (m) a random climb (``sign=+1``) draws where it is below the
#: tabulated top (D116 (humanmix): tzafestas-human's climbs, measured with RANDOM_CLIMB_LOWEST's).
RANDOM_CLIMB_HIGHEST: dict = {("tzafestas-human", 533): 0.14}  # 0.13 m until D136 (climbs)
#: (model, tread in mm) -> the highest climb (m) a random walk of both signs (``sign=0, flight=None``) draws
#: where it is below the tabulated top (D116 (humanmix)).
BOTH_SIGNS_CLIMB_HIGHEST: dict = {}
#: (model, tread in mm) -> the rise (m) below which the climbs are the low family (D69 (lowsmall)), whose rows
#: are not neighbours of the others' in a mixed plan (:func:`_neighbour_steps`; D78 read it from
#: RANDOM_CLIMB_LOWEST).
LOW_CLIMB_FAMILY: dict = {("tzafestas-small", 362): 0.05}
#: (model, tread in mm) -> the deepest descent (m) a random walk of both signs (``sign=0, flight=None``)
#: draws: RANDOM_DESCENT_DEEPEST's value where those walks were verified (D73), kept when it moved (D81);
#: before D97's memo, to -0.045 and -0.0475 m seed 8 was refused. D109 (bothsigns), re-measured with the
#: memo (climbs from 0.05 m): to -0.05 m all ten 50-step walks of seeds 0-9 plan and walk (seeds 2, 8 by
#: the deep retry, 2385 and 1410 new steps of the 7500; seeds 2, 3, 8 draw below -0.045 m) and the 100-step
#: ones at seeds 0-3 (seed 2: 4083 of 15000), so -0.05 m since; to -0.045 m 9 of 10 (seed 8: step 33,
#: -0.038 -> -0.042 m after nine stairs of -0.038 ... -0.044 m, budget): each depth draws other walks.
#: D115 (deepmix): kept (its walks change sign near level ground: the deep transitions do not reach them).
BOTH_SIGNS_DESCENT_DEEPEST: dict = {("tzafestas-small", 362): -0.05}
#: tzafestas-human at 0.533 m (D116, climbs from 0.01 m): to -0.06 m all ten 50-step walks of seeds 0-9 plan
#: and walk; to -0.08 m 9 of 10 (seed 3, step 25: -0.066 -> -0.064 m after 25 stairs of -0.059 ... -0.08 m,
#: the deep and joint retries exhausted at 3555 new steps).
BOTH_SIGNS_DESCENT_DEEPEST[("tzafestas-human", 533)] = -0.06

#: (model, tread in mm) -> ((down lo, down hi), (up lo, up hi)) (m): the part of the tabulated region
#: a staircase of both signs draws its rises from (:func:`random_staircase` with ``sign=0``): where the
#: changes of sign were measured to walk (D48: -0.03 ... -0.015 and 0.05 ... 0.07 m; D73: the whole
#: descent range the random descents draw, -0.04 ... -0.01 m, and climbs to 0.10 m: 50-step flights
#: at seeds 0-9 walk; with climbs to 0.11 m seeds 0, 3, 9 are refused, with descents to -0.05 m seed 6;
#: D83 (mixtransit), with the second search: climbs to 0.11 m 9 of 10 (seed 0), descents to -0.05 m 9 of
#: 10 (seed 2), climbs from 0.01 m 8 of 10 (seeds 6, 8): not widened; D100 (cross2), re-measured after
#: D89-D91: descents to -0.045 m at all ten (so -0.045 m since), to -0.0475 m 9 of 10, to -0.05 m 8 of 10;
#: climbs to 0.105 m all ten, to 0.11 m 9 of 10, but both widenings together 9 of 10 (seed 0: the climbs'
#: limit kept at 0.10 m); climbs from 0.01 or 0.02 m 7 of 10); D104 (region3), re-measured with D97's memo
#: (the retries' budget counting only new simulations): descents to -0.05 m with climbs to 0.10 m at all
#: ten (seeds 2 and 8 by the transit and deep retries, 6874 and 7316 new steps of the 7500: within 8 and
#: 2.5 % of the budget; plan 1.7-28.4 s of CPU) and 100 steps at seeds 0-3 (seed 0: 11169 of 15000), so
#: -0.05 m since; climbs to 0.11 m with descents to -0.045 m all ten at 50 steps but 100 steps not at seed 2
#: (step 94, budget), and with descents to -0.05 m 9 of 10 (seed 9, step 4, budget): the climbs kept at
#: 0.10 m. D108 (lowclimbmix), the low climbs re-measured with the memo (descents to -0.05 m, climbs to
#: 0.10 m): climbs from 0.04 m at all ten at 50 steps (seed 6 by the transit and deep retries at 7293 new
#: steps of the 7500, within 3 %) and 100 steps at seeds 0-3 (at most 5688 of 15000), so 0.04 m since; from
#: 0.035 m 8 of 10 (seeds 3, 9: neither at a low climb), from 0.03 m 7 of 10 (seeds 2, 6 budget, 3 at step 1:
#: 0.047 -> -0.046 m), from 0.02 m 7 of 10 (seed 2 at step 1, 0.044 -> 0.036 m across the 0.04 m junction of
#: the climb families, 3 at step 1, 8 budget). D115 (deepmix), with the deep transitions (climb -> descent
#: below -0.045 m, ``_mixed_transit.DEEP_TRANSITS``; the change-of-sign grid 153 of 154): descents to
#: -0.06 m still 4 of 10 at 50 steps, as on main (seeds 1, 2, 8, 9 the budget, 3 at step 35, a climb, 6):
#: the descents kept at -0.05 m.
#: D114 (lowmix2), with the climbs' retry of a staircase of both
#: signs (:func:`bipedlab.gaits._mixed_climbs.mixed_retry`) and the cross retry mended: from 0.03 m 7 of 10
#: still (seeds 2, 3, 6: the budget spent by the transit, deep and cross retries at descents of -0.044 ...
#: -0.046 m), from 0.02 m seed 2 reaches step 42 by the climbs' retry and is refused: kept from 0.04 m.
#: D120 (budgetsplit), re-measured on main 899395a and with the retries' shares of the budget (each retry of
#: a staircase of both signs stopped at its share and resumed after the others): **climbs to 0.11 m** at
#: all ten 50-step flights (main too; seed 0 by the transit and deep retries, 4379 new steps of the 7500,
#: seeds 3, 8, 9 by the transit retry, 623-711), so 0.11 m since; 100 steps 3 of 4 (seed 0: step 55,
#: 0.105 -> -0.049 m, the budget, main too). Climbs from 0.03 m 7 of 10 (seed 2 plans with no budget, 9754
#: new steps; seeds 3 and 6 are refused with 30000 too); descents to -0.06 m 4 of 10 (1 and 2 plan with 7578
#: and 7728 new steps; 3, 6, 8, 9 refused with 30000 too): neither widened, nor by any split of the budget.
#: D127 (signtier), re-measured with the climbs to 0.11 m (each edge draws other flights from the same seeds)
#: and the sign-joint retry last (:mod:`._mixed_signjoint`): climbs from 0.03 m 7 of 10 (seeds 3, 6, 9, each
#: the budget: 3 and 6 plan with 8417 and 17529 new steps, 9 with 14081 by the new retry, refused by every
#: retry before it with 10748), descents to -0.055 m 9 of 10 (seed 3, step 1, refused with no budget too, the
#: new retry getting from step 14 to 40; seed 0 at 7261 of 7500), to -0.06 m 6 of 10 (seeds 0, 3, 6, 8, the
#: budget): not widened.
#: D132 (edges2), on main 38c8e6c (D127-D130 merged): from 0.03 m 8 of 10 (seed 3 plans, 7266 new steps of the
#: 7500, its cross searches 5267 where D127's spent 5502 to the budget; seeds 6 and 9 the budget as in D127),
#: to -0.055 m seed 3 still refused (the budget, as in D127): not widened.
#: D135 (smallchain), the transit and sign-joint retries stopped where their furthest step stalls and the
#: sign-joint retry early where the plain search is refused at a deep change of sign: from 0.03 m 9 of 10
#: (seed 9 at 6327 of 7500; seed 6 the budget, 15860 with no budget), to -0.06 m 7 of 10 (seed 0 at 7250;
#: seed 3 the budget; seeds 6 and 8 refused with 30000 too): not widened; every plan inside the same.
#: D144 (long100), the paced transit search (``_mixed_transit.paced_retry``) after the transit retry where the
#: plain search is refused at a lone deep stair between climbs: **100 steps 4 of 4** (seed 0, refused at step
#: 55 before, 0.105 -> -0.049 -> 0.107 m, with 30000 too, plans at 8193 of 15000; seeds 1-3 as before).
#: D156 (lowflights), on main 296d9d4: from 0.03 m 9 of 10 as in D135, but seed 6 (step 13, 0.039 -> 0.038 m,
#: a climb after a climb in the low family) refused with 30000 too (the climbs' retry, run last, refused at
#: step 49 with no searched step left); with the climbs' retry run first there (``_mixed_climbs.low_run``,
#: under its own share) it plans at 5037 new steps: **10 of 10**, the others as on main (seed 3 at 7266 of
#: 7500, its transit and cross retries; seed 9 at 6327); 100 steps 1 of 4 (seeds 0, 2, 3 the budget, none at
#: the new gate). Kept from 0.04 m: seed 3 within 3 % of the budget (D134's ~10 % margin asks for 6750) and
#: the 100-stair flights. From 0.02 m 6 of 10, from 0.01 m 7 of 10 (the budget; none at the new gate).
MIXED_REGION: dict = {
    ("tzafestas-small", 362): ((-0.05, -0.01), (0.04, 0.11)),
}
#: tzafestas-human at 0.533 m (D116 (humanmix), 50-step flights, seeds 0-9, with the wide tier and the deep
#: retry): over -0.04 ... -0.01 / 0.05 ... 0.09 m all ten plan and walk (seeds 3, 4, 5 by the transit and deep
#: retries, 532, 6458 and 5049 new steps of the 7500; plan 1.5-23.1 s of CPU); to -0.045 or -0.05 m down, or
#: to 0.10 m up, 9 of 10 each (seed 8 at step 18, -0.04 -> -0.044 m, and at step 41, 0.061 -> 0.063 m after a
#: descent; seed 5 at step 20, -0.025 -> -0.031 m: each the budget spent); climbs from 0.04 m: seed 4 refused
#: (step 12, 0.076 -> 0.07 m, budget); over -0.05 ... -0.01 / 0.05 ... 0.10 m 7 of 10 before the wide tier.
#: D130 (humantransit): to -0.045 m down, all ten (seed 8, refused at step 18 before, by the own search of the
#: human's climb -> descent transitions, ``_mixed_transit.OWN_TRANSITS``, 4033 new steps; the other nine by
#: the plain search); to -0.05 m or to 0.10 m still 9 of 10 (seed 8 at step 41, seed 5 at step 20: the
#: transit retry spends the whole budget before the own search runs).
#: D132 (edges2), on main 38c8e6c (D127-D130 merged): **climbs to 0.10 m** with descents to -0.045 m at all
#: ten 50-step flights (seeds 0-7, 9 by the plain search; seed 8 by the own search, 4288 new steps of the
#: 7500) and the four 100-step ones (seed 0 by the transit and deep retries, 5810 of 15000), so 0.10 m since;
#: to -0.05 m still 9 of 10 with climbs to 0.09 m or to 0.10 m (seed 8 at step 41, the transit retry spending
#: the budget), to 0.11 m 9 of 10 (seed 8 at step 18, the own search at step 32 when the budget ends).
#: D134 (humanshare): **climbs to 0.11 m**, all ten 50-step flights (seeds 8 and 9, refused at the descent
#: just after a climb -> descent, by the own search run before the transit retry there, 1333 and 752 new
#: steps of the 7500; 4 and 6 by the transit retry, 2796, and the transit and deep, 3758; the other six by
#: the plain search) and the four 100-step ones (seed 0 by the transit retry stopped at its share, 75 a
#: stair, and the deep retry: 9064 of 15000, 14705 before the share). -0.05 m kept: with climbs to 0.11 m
#: its ten and four plan too, but near the budget (seed 8 at 7194 of 7500; 100 steps seed 1 at 14852 of
#: 15000), and with climbs to 0.09 or 0.10 m seed 8 is refused at step 41 (a climb after a climb after a
#: descent; the budget: with 30000 it plans, 13647 new steps).
#: D151 (humanflight): **descents to -0.05 m**, all ten 50-step flights (seed 8 by the unplaced search after
#: the transit retry, ``_mixed_transit.unplaced_retry``, 5402 new steps of the 7500, 7194 before; the other
#: nine as before) and the four 100-step ones (seed 1 at 14852 of 15000, the whole chain, as in D134); with
#: the climbs to 0.10 m all ten too (seed 8 at 4606, refused before); to 0.09 m seed 8 still refused
#: at step 41. Seed 8's climb -> descent after step 41 failed not at the nose but at its start: the climbs
#: the search ranked first by the foothold land mid-tread, the hip too far behind the stance foot to get over
#: it.
#: D156 (lowflights), on main 296d9d4 (D130-D155 merged; climbs last measured low in D116, seed 4 refused from
#: 0.04 m): **climbs from 0.01 m** (the human's uniform climbs' floor, D152), all ten 50-step flights over
#: -0.05 ... -0.01 / 0.01 ... 0.11 m (seeds 1-7 by the plain search; 0 and 9 by the transit and deep retries,
#: 4827 and 4185 new steps of the 7500; 8 by the transit, unplaced, deep and own searches, 5563) and the four
#: 100-step ones (1 plain; 0, 2, 3 by the transit retry stopped at its share and the deep retry, 9510, 9471,
#: 10433 of 15000). From 0.04, 0.03 and 0.02 m all ten too (the most 5069, 4454, 4610 new steps; 100 steps
#: from 0.04 m 4 of 4, the most 2417): no floor between them refused a flight.
#: D166 (humanflighthigh), on main 25a4898 (climbs above 0.11 m last measured in D132): **climbs to 0.125 m**,
#: all ten 50-stair flights over -0.05 ... -0.01 / 0.01 ... 0.125 m (nine by the plain search, seed 9 by the
#: transit retry, 1174 new steps of the 7500), with descents to -0.04 m all ten too (plain), and the four
#: 100-stair ones (three plain; seed 2 by the deep retry after the transit retry, refused at 6366 new steps,
#: and the unplaced search, stopped at its share, 4401, at step 26: 14082 of 15000, 6 % inside). To 0.12 m all
#: ten 50-stair flights too (the most 4369: seed 1, the transit retry stopped and the deep one; with descents
#: to -0.04 m 4948), but its 100-stair flight at seed 2 is refused at step 72 (0.023 -> -0.043 m; with 30000
#: too). To 0.13 m and to 0.14 m 9 of 10 (seed 5 at step 21, a descent -> climb two stairs after a climb ->
#: descent, -0.036 -> 0.107 / 0.115 m; refused with 30000 too), with descents to -0.04 m to 0.13 m 8 of 10
#: (seeds 5, 8); to 0.16 m 7 of 10 (seeds 6, 8, 9, the budget).
#: D171 (humanflightdesc), on main 2f71dfe: descents past -0.05 m kept out. With the climbs to 0.125 m, to
#: -0.055 m 9 of 10 (seed 8, the budget: 14326 new steps plan it) and 100 stairs 3 of 4 (seed 0 at step 54,
#: -0.013 -> 0.117 m, refused with 30000 too); to -0.06 m 9 of 10 (seed 8, the budget) and 100 stairs 1 of 4;
#: to -0.07 m 8 of 10, to -0.08 m 4 of 10 (missing steps: refused with 30000 too). Lower tops: -0.055 m to
#: 0.11 m 9 of 10, to 0.10 m 10 of 10 (seed 2 at 7483 of 7500) but 100 stairs 3 of 4; -0.06 m 9 of 10 to
#: either.
MIXED_REGION[("tzafestas-human", 533)] = ((-0.05, -0.01), (0.01, 0.125))

# ---- D143 (treadmix): the random staircases at the other tabulated treads, and what each (model, tread)
# ---- verifies. Measured with benchmarks/mixed_region.py --model M --tread T --sign=-1|1 (50 stairs, seeds
# ---- 0-9, each plan cold under the planner's own retry budget of 7500 new simulated steps, walked on the
# ---- exact model at mu = 0.66 and checked on the trajectory), on main c5ff332. At these treads the wide
# ---- tier and the deep retry were off (WIDE_TIER, _mixed_deep.DEEP_TIER: 0.362 / 0.533 m only; since D147
# ---- (tiers) keyed at 0.40 / 0.60 m too, re-measured there); elsewhere a refused staircase of descents is
# ---- refused by the plain search with no retry; the paced climbs' retry
# ---- runs at any tread. Every verified edge is keyed, the table's top too (RANDOM_CLIMB_HIGHEST,
# ---- BOTH_SIGNS_CLIMB_HIGHEST at 0.12 m), so no verified default is an end read off the table.
#: tzafestas-small at 0.42 m: uniform descents over its whole table, -0.06 ... -0.01 m, all ten plan and walk
#: by the plain search (198-433 simulated steps; plan 1.1-9.7 s of CPU, the first building the cycles); its
#: 1 cm random walks over it too (198-205 steps).
RANDOM_DESCENT_DEEPEST[("tzafestas-small", 420)] = -0.06
#: D148 (tread42): and its 1 cm random walks of climbs over its whole table, 0.06 ... 0.08 m, all ten by the
#: plain search (363-665 steps, plan 0.6-1.0 s), with the lift-off grace and the design-rates climbs
#: (LIFTOFF_GRACE_AT, DESIGN_RATES_AT); its uniform climbs there 9 of 10 (seed 0 refused at step 16), not
#: listed. The edges keyed (the table's ends: the draws as before). D149 (lead): its uniform climbs over
#: 0.06 ... 0.077 m all ten by the plain search (366-452 steps, 0.6-0.8 s), over 0.06 ... 0.0775 m too, and
#: its 1 cm walks over 0.06 ... 0.077 m all ten; so the climbs are verified there, to 0.077 m, and the walks
#: are drawn to it too (benchmarks/mixed_region.py --tread 0.42 --sign=1 --highest 0.077 [--step 0.01]).
RANDOM_CLIMB_LOWEST[("tzafestas-small", 420)] = 0.06
RANDOM_CLIMB_HIGHEST[("tzafestas-small", 420)] = 0.077
#: tzafestas-small at 0.40 m: to -0.05 m all ten by the plain search (180-211 steps; to -0.04 m too; its
#: 1 cm walks to -0.05 m too, 198-209 steps); to -0.055 m 9 of 10 (seed 1 refused at step 10, -0.054 ->
#: -0.021 m: lift-off, with 30 000 too: no retry runs here); to the table's -0.06 m 3 of 10 (each refusal a
#: jump up out of a -0.057 ... -0.06 m stair). D147 (tiers): with the wide tier and the deep retry keyed at
#: 0.40 m (WIDE_TIER, DEEP_TIER, JOIN_TIER), on main da7233f: to the table's -0.06 m all ten (plain, 203-1290
#: steps, but seeds 3 and 6 by the deep retry, 1832 and 1440 new steps of the 7500; plan 1.0-4.8 s), to
#: -0.055 m all ten (plain, 185-407), to -0.05 m all ten as before (plain, 180-211); its 1 cm walks to
#: -0.06 m all ten (plain, 198-434), to -0.05 m too.
RANDOM_DESCENT_DEEPEST[("tzafestas-small", 400)] = -0.06
#: tzafestas-small at 0.35 m: uniform climbs over its whole table, 0.05 ... 0.12 m, all ten by the plain
#: search (222-277 steps, plan 0.4-0.9 s); its 1 cm walks too (178-237 steps).
RANDOM_CLIMB_LOWEST[("tzafestas-small", 350)] = 0.05
RANDOM_CLIMB_HIGHEST[("tzafestas-small", 350)] = 0.12
#: tzafestas-small at 0.30 m: its table's one descent, -0.01 m (so every draw is -0.01 m), and climbs over
#: its whole table, 0.11 ... 0.12 m, uniform and 1 cm walks: all ten each by the plain search (190-201
#: steps); flights of both signs over both (16-22 changes of sign each): all ten by the plain search
#: (347-597 steps, plan 0.5-2.0 s). Its walks of both signs never change sign (the descents' span is 0) and
#: are not listed.
RANDOM_DESCENT_DEEPEST[("tzafestas-small", 300)] = -0.01
RANDOM_CLIMB_LOWEST[("tzafestas-small", 300)] = 0.11
RANDOM_CLIMB_HIGHEST[("tzafestas-small", 300)] = 0.12
MIXED_REGION[("tzafestas-small", 300)] = ((-0.01, -0.01), (0.11, 0.12))
#: tzafestas-human at 0.47 m: its descents' part next to level ground is -0.01 m alone (DESCENT_GAPS: the
#: -0.02 ... -0.04 m rows lie past a gap and are not drawn); those staircases, uniform and walks, all ten by
#: the plain search (198 steps each). No climbs are tabulated there.
RANDOM_DESCENT_DEEPEST[("tzafestas-human", 470)] = -0.01
#: tzafestas-human at 0.50 m: uniform descents over the table's part next to level ground (-0.05 ... -0.01 m;
#: -0.06 m lies past DESCENT_GAPS' gap and is not drawn) and climbs over its whole table (0.05 ... 0.12 m):
#: all ten each by the plain search (190-198 and 294-982 steps; plan 0.5-2.3 s after the first); the 1 cm
#: walks of each over the same ranges too (198 and 214-289 steps).
RANDOM_DESCENT_DEEPEST[("tzafestas-human", 500)] = -0.05
RANDOM_CLIMB_LOWEST[("tzafestas-human", 500)] = 0.05
RANDOM_CLIMB_HIGHEST[("tzafestas-human", 500)] = 0.12
#: Its flights of both signs (``sign=0``) over the whole drawn region, -0.05 ... -0.01 / 0.05 ... 0.12 m: all
#: ten 50-step ones (16-22 changes of sign each; five by the plain search, 474-1775 steps; 0, 1, 8, 9 by the
#: transit retry, 628-1287 new steps of the 7500; seed 3 by the transit and cross retries, 5795, within 23 %
#: of the budget; plan 1.0-14.0 s). A refused staircase's words at 0.50 m name this region since (D143).
MIXED_REGION[("tzafestas-human", 500)] = ((-0.05, -0.01), (0.05, 0.12))
#: Its 1 cm random walks of both signs (``sign=0, flight=None``) over the same region: all ten by the plain
#: search (217-290 steps; four change sign, 2-4 times).
BOTH_SIGNS_DESCENT_DEEPEST[("tzafestas-human", 500)] = -0.05
BOTH_SIGNS_CLIMB_LOWEST[("tzafestas-human", 500)] = 0.05
BOTH_SIGNS_CLIMB_HIGHEST[("tzafestas-human", 500)] = 0.12
#: tzafestas-human at 0.56 m: climbs over its whole table, 0.05 ... 0.12 m, all ten by the paced climbs'
#: retry (the plain search refused at steps 2-30; 2208-3758 new steps of the 7500, plan 5.3-11.7 s); its
#: 1 cm walks too (six by the paced retry, 854-2224 new steps).
#: Descents: to -0.09 m all ten by the plain search (186-682 steps; to -0.08 and -0.06 m too); to -0.095 m 4
#: of 10, to -0.10 m 3 of 10, over the whole table, -0.11 m, 1 of 10 (refusals at steps 1-34, jumps of 2-8
#: cm out of or onto deep stairs and runs of them: lift-off, inadmissible impacts, scuffs; no retry runs
#: here: with the two tiers keyed, a probe, to -0.10 m 8 of 10, seeds 7 and 8 refused by the deep and joint
#: retries at 5485 and 6816 new steps). Its 1 cm walks of descents: to -0.085 m all ten (198 steps each; to
#: -0.08 m too), to -0.09 m 9 of 10 (seed 8, step 32: -0.083 m after a run of deep stairs).
RANDOM_CLIMB_LOWEST[("tzafestas-human", 560)] = 0.05
RANDOM_CLIMB_HIGHEST[("tzafestas-human", 560)] = 0.12
RANDOM_DESCENT_DEEPEST[("tzafestas-human", 560)] = -0.09
RANDOM_WALK_DESCENT_DEEPEST[("tzafestas-human", 560)] = -0.085
#: Its 1 cm random walks of both signs (``sign=0, flight=None``) over -0.08 ... -0.01 / 0.05 ... 0.12 m (the
#: walks' own depth): all ten (seeds 0, 4, 5, 7, 9 by the paced retry, 871-2687 new steps, the others by
#: the plain search; seeds 0, 1, 6, 7 change sign, 2, 2, 12 and 2 times).
BOTH_SIGNS_DESCENT_DEEPEST[("tzafestas-human", 560)] = -0.08
BOTH_SIGNS_CLIMB_LOWEST[("tzafestas-human", 560)] = 0.05
BOTH_SIGNS_CLIMB_HIGHEST[("tzafestas-human", 560)] = 0.12
#: tzafestas-human at 0.60 m: descents to -0.09 m all ten by the plain search (178-201 steps; to -0.08 and
#: -0.06 m too); to -0.095 m 9 of 10 (seed 6, step 11: -0.023 m after -0.095 m, inadmissible impact,
#: lift-off), to -0.10 m 5 of 10, over the whole table, -0.11 m, 2 of 10 (refusals at steps 4-30, as at
#: 0.56 m). Its 1 cm walks of descents: to -0.085 m all ten (to -0.08 m too), to -0.09 m 8 of 10 (seeds 3,
#: 8: steps 13, 32). D147 (tiers): with the wide tier and the deep retry keyed at 0.60 m (WIDE_TIER,
#: DEEP_TIER), on main da7233f: to the table's -0.11 m all ten (plain, 190-1541 steps, but seeds 5 and 9 by
#: the deep retry, 3627 and 1751 new steps of the 7500; plan 1.3-8.6 s), to -0.10 m all ten by the plain
#: search, the wide tier's candidates among them (180-720), to -0.095 m (178-502) and to -0.09 m as before
#: (178-201) too. Its 1 cm walks to -0.085 m all ten as before (198-220); to -0.09 m 7 of 10 (seeds 2, 3, 8
#: refused by the deep and joint retries at 2823-3729 new steps; seed 2 plans without the wide tier: its
#: candidates rank first, D73's addendum), to -0.095 m 8 of 10, to -0.10 m 7 of 10: the walks keep -0.085 m.
RANDOM_DESCENT_DEEPEST[("tzafestas-human", 600)] = -0.11
RANDOM_WALK_DESCENT_DEEPEST[("tzafestas-human", 600)] = -0.085
#: (model, tread in mm) -> the kinds of :func:`random_staircase` draw verified there (D143): "descents",
#: "descent walks" (``sign=-1``, uniform / with ``step``), "climbs", "climb walks" (``sign=+1``), "flights"
#: (``sign=0``), "walk of both signs" (``sign=0, flight=None``). A kind is verified where all ten 50-stair
#: draws of seeds 0-9 from its defaults plan and walk (the dicts above hold the edges, keyed wherever a kind
#: is verified); elsewhere :func:`random_staircase` draws it only from a range its caller gives.
#: tzafestas-small at 0.362 m and tzafestas-human at 0.533 m: every kind (D73-D139, D116; the comments
#: above). tzafestas-small at 0.42 m up: none of ten over its table's 0.06 ... 0.08 m (seeds 0-9 refused at
#: step 1 or 2, a slip, the paced retry exhausted at 48-96 new steps, with 30 000 too; a list of one rise,
#: 0.06 or 0.065 m four times, was refused the same way, 0.07 m planned: the re-anchored 0.42 m climbs, not
#: the draws; since D148 its 1 cm walks of climbs plan at all ten and its uniform climbs at 9, seed 0
#: refused at step 16, so "climb walks" only). Flights of both signs: tzafestas-small at 0.30 m and
#: tzafestas-human at 0.50 m all ten
#: (above); tzafestas-small at 0.42 m
#: over -0.06 ... -0.01 / 0.06 ... 0.08 m 0 of 10; tzafestas-human at 0.56 m over 0.533 m's region, -0.045
#: ... -0.01 / 0.05 ... 0.11 m, 2 of 10, and over -0.03 ... -0.01 / 0.05 ... 0.08 m 6 of 10 (three with
#: the budget spent, one with the retries exhausted at 6107 new steps). D158 (treadflights), re-measured
#: on main 296d9d4: tzafestas-small at 0.42 m 0 of 10 still (steps 1-9, at changes of sign and a descent
#: after a descent; with the small biped's 0.362 m shares, stall clocks, deep retry and splice keyed
#: in-process, 0 of 10 too); tzafestas-human at 0.56 m over -0.03 ... -0.01 / 0.05 ... 0.08 m 6 of 10,
#: over -0.05 ... -0.01 / 0.05 ... 0.12 m 4 of 10, over -0.02 ... -0.01 / 0.05 ... 0.07 m 9 of 10 (seed 1,
#: step 12, a climb after climbs after a descent; every retry refused at step 8), over -0.02 ... -0.01 /
#: 0.05 ... 0.06 m 8 of 10. Seeds 0 and 1 of -0.03 ... 0.08 m are refused with 30 000 new steps too (seed
#: 1 with 0.533 m's shares, deep retry, own transitions and unplaced search keyed in-process), so no key
#: of the 0.533 m retries makes a region hold: none listed.
VERIFIED_DRAWS: dict = {
    ("tzafestas-small", 362): frozenset({"descents", "descent walks", "climbs", "climb walks", "flights",
                                         "walk of both signs"}),
    ("tzafestas-human", 533): frozenset({"descents", "descent walks", "climbs", "climb walks", "flights",
                                         "walk of both signs"}),
    ("tzafestas-small", 420): frozenset({"descents", "descent walks", "climbs", "climb walks"}),  # D148, D149
    ("tzafestas-small", 400): frozenset({"descents", "descent walks"}),
    ("tzafestas-small", 350): frozenset({"climbs", "climb walks"}),
    ("tzafestas-small", 300): frozenset({"descents", "descent walks", "climbs", "climb walks", "flights"}),
    ("tzafestas-human", 470): frozenset({"descents", "descent walks"}),
    ("tzafestas-human", 500): frozenset({"descents", "descent walks", "climbs", "climb walks", "flights",
                                         "walk of both signs"}),
    ("tzafestas-human", 560): frozenset({"descents", "descent walks", "climbs", "climb walks",
                                         "walk of both signs"}),
    ("tzafestas-human", 600): frozenset({"descents", "descent walks"}),
}


#: D154 (treadspan): (model, lower tread, upper tread in mm) -> {kind: (lo, hi) rise (m)}: the kinds of
#: random staircase verified at treads strictly between two tabulated ones (D72's blends; the pair is
#: :func:`~bipedlab.gaits.stair_designs.tread_neighbours` of the kind's sign) and the range each draws there
#: by default: the blend's range (:func:`~bipedlab.gaits.stair_designs.tread_range`) clipped to what was
#: measured, and no wider than its neighbours' verified defaults. Verified at sampled treads inside the
#: span only (each entry's comment names them: all ten 50-stair draws of seeds 0-9 planned cold under the
#: planner's own retry budget and walked clean on the exact model, checked on the trajectory); a tread of
#: the span where a :data:`~bipedlab.gaits.stair_designs.TREAD_HOLES` band meets the range draws no default.
VERIFIED_SPANS: dict = {
    #: tzafestas-small, descents between 0.30 and 0.362 m (the blend's one rise, -0.01 m), at 0.321 and 0.341
    #: m: uniform and 1 cm walks 10 of 10 each (plain, 198 steps).
    ("tzafestas-small", 300, 362): {"descents": (-0.01, -0.01), "descent walks": (-0.01, -0.01)},
    #: climbs between 0.30 and 0.35 m (the blend's 0.11-0.12 m, from 0.308 m, TREAD_SPANS; the TREAD_HOLES
    #: band at 0.317-0.322 m draws no default), at 0.315 and 0.333 m: uniform and 1 cm walks 10 of 10 each
    #: (plain, 183-204 steps).
    ("tzafestas-small", 300, 350): {"climbs": (0.11, 0.12), "climb walks": (0.11, 0.12)},
    #: climbs between 0.35 and 0.362 m (the blend's 0.05-0.11 m; 0.35 m's verified 0.05-0.12 m, 0.362 m's
    #: 0.01-0.11 m), at 0.354 and 0.358 m: uniform and 1 cm walks 10 of 10 each (plain, 173-586 steps).
    ("tzafestas-small", 350, 362): {"climbs": (0.05, 0.11), "climb walks": (0.05, 0.11)},
    #: descents between 0.362 and 0.40 m (the blend's -0.03 ... -0.01 m, TREAD_LIMITS; the TREAD_HOLES band at
    #: 0.395-0.40 m draws no default), at 0.375 and 0.387 m: uniform and 1 cm walks 10 of 10 each (plain,
    #: 198).
    ("tzafestas-small", 362, 400): {"descents": (-0.03, -0.01), "descent walks": (-0.03, -0.01)},
    #: descents between 0.40 and 0.42 m, clear of the TREAD_HOLES band strictly between -0.02 and -0.01 m (at
    #: every tread of the span), at 0.407 and 0.413 m: uniform over -0.05 ... -0.02 m 10 of 10 each (plain,
    #: 182-372 steps; over -0.04 ... -0.02 m too), 1 cm walks over -0.06 ... -0.02 m 10 of 10 each (plain,
    #: 198-687); uniform over -0.06 ... -0.02 m 7 and 9 of 10 (refused at step 1, a scuff out of a -0.047 or
    #: -0.057 m stair, or step 32, lift-off after -0.06 m; no retry: the tiers are keyed at 0.40 m only). Also
    #: at 0.402 and 0.418 m, near the ends: uniform over -0.05 ... -0.02 m 10 of 10 each (plain). D157
    #: (spantiers): with the wide tier, the deep retry and its splice keyed over the span (WIDE_TIER),
    #: uniform over -0.06 ... -0.02 m (both neighbours' edge) 10 of 10 each (plain, 192-784 steps; plan
    #: 1.0-3.6 s), the 1 cm walks 10 of 10 each again (plain, 198-388); with the keys in the planner, at
    #: 0.402 and 0.418 m near the ends too (0.402 m seeds 1, 5 by the deep retry, 1610 and 1263 new steps).
    ("tzafestas-small", 400, 420): {"descents": (-0.06, -0.02), "descent walks": (-0.06, -0.02)},
    #: tzafestas-human, descents between 0.47 and 0.50 m, at 0.48 and 0.49 m: uniform and 1 cm walks over
    #: -0.01 m 10 of 10 each (plain, 198 steps), 0.47 m's verified; deeper the blend meets 0.47 m's gap
    #: (-0.02 ... -0.01 m, DESCENT_GAPS: -0.016 m refused before the walk), so the draws stop above it
    #: (_drawn_range).
    ("tzafestas-human", 470, 500): {"descents": (-0.01, -0.01), "descent walks": (-0.01, -0.01)},
    #: tzafestas-human between 0.50 and 0.533 m, at 0.511 and 0.522 m: uniform descents and their 1 cm walks
    #: over the blend's -0.05 ... -0.01 m (TREAD_LIMITS), 10 of 10 each (plain, 198 steps); uniform climbs
    #: over 0.05 ... 0.12 m 10 of 10 each (seed 8 at 0.511 m and 0, 1, 2, 4, 7 at 0.522 m by the paced climbs'
    #: retry, 1716-2429 new steps of the 7500), their 1 cm walks 10 of 10 (plain); one 1 cm walk of both signs
    #: over 0.50 m's -0.05 ... -0.01 / 0.05 ... 0.12 m, 10 of 10 each (plain; four change sign). Not the
    #: flights of both signs: over 0.533 m's MIXED_REGION before D151, -0.045 ... -0.01 / 0.05 ... 0.11 m (the
    #: narrower of the two), 10 of 10 at 0.511 and 0.522 m (16-22 changes of sign; 0.522 m seed 8 by the
    #: transit, cross and paced retries, 5476 new steps) and at 0.503 m, but at 0.530 m 8 of 10 (seed 8
    #: refused at step 18, -0.04 -> -0.044 m, a scuff, the transit and cross retries exhausted at 820 new
    #: steps; seed 9 at step 9, 0.109 -> 0.105 m, a slip, at 3683): a sample of the span failed, so none is
    #: keyed.
    ("tzafestas-human", 500, 533): {"descents": (-0.05, -0.01), "descent walks": (-0.05, -0.01),
                                    "climbs": (0.05, 0.12), "climb walks": (0.05, 0.12),
                                    "walk of both signs": ((-0.05, -0.01), (0.05, 0.12))},
    #: between 0.533 and 0.56 m, at 0.542 and 0.551 m: uniform descents to -0.07 m 10 of 10 each (plain,
    #: 190-205 steps; to -0.06 m too; to -0.08 m, 0.533 m's edge, 7 and 9 of 10: jumps up out of -0.077 ...
    #: -0.079 m stairs, refused at steps 9, 14, 25 with no retry, the tiers keyed at 0.533 m only), their 1 cm
    #: walks to -0.06 m (0.533 m's) 10 of 10 each (plain); uniform climbs over 0.05 ... 0.12 m 10 of 10 each,
    #: all twenty by the paced climbs' retry (2074-5018 new steps of the 7500; plan 4.5-11.4 s), their 1 cm
    #: walks 10 of 10 (0.551 m seeds 2, 3 by the paced retry, 510 and 1010); one 1 cm walk of both signs over
    #: -0.06 ... -0.01 / 0.05 ... 0.12 m (0.533 m's depth, 0.56 m's climbs) 10 of 10 each (five change sign;
    #: 14 plain, seed 1 at both by the transit, cross and paced retries, 5266 and 5315 new steps, within 29 %
    #: of the budget, 0.542 m seed 6 and 0.551 m seeds 5, 6, 7 by the paced retry after them, 742-3217; plan
    #: 0.4-18.3 s). No flights of both signs: 0.56 m has none verified (D143). Also at 0.535 and 0.558 m, near
    #: the ends: uniform descents to -0.07 m and uniform climbs 10 of 10 each (the climbs by the paced retry,
    #: 2117-3819 new steps). D157 (spantiers): with the wide tier and the deep retry keyed over the span
    #: (WIDE_TIER), uniform descents to -0.08 m (0.533 m's edge) 10 of 10 each (plain, 188-701 steps; plan
    #: 1.0-12.7 s); the 1 cm walks of descents 10 of 10 each again (plain, 198); the walks of both signs 10 of
    #: 10 each again (0.542 m all plain, 198-1575 steps; 0.551 m seed 1 by the transit, deep, cross and
    #: paced retries, 6141 new steps, seeds 5, 6, 7 by the paced one, 742-1201, the rest plain; plan
    #: 0.6-19.0 s); with the keys in the planner, to -0.08 m at 0.535 and 0.558 m near the ends too (plain).
    #: The climbs and climb walks are of one sign up: no tier is tried in them.
    ("tzafestas-human", 533, 560): {"descents": (-0.08, -0.01), "descent walks": (-0.06, -0.01),
                                    "climbs": (0.05, 0.12), "climb walks": (0.05, 0.12),
                                    "walk of both signs": ((-0.06, -0.01), (0.05, 0.12))},
    #: descents between 0.56 and 0.60 m, at 0.573 and 0.587 m: uniform to -0.08 m 10 of 10 each (plain,
    #: 182-192 steps; to -0.09 m, both neighbours' edge, 7 and 10 of 10: at 0.573 m seeds 2, 5, 7 refused at
    #: steps 31, 9, 25, jumps up out of -0.074 ... -0.087 m stairs), their 1 cm walks to -0.085 m (both
    #: neighbours') 10 of 10 each (plain, 198-212). Also at 0.563 and 0.597 m, near the ends: uniform to -0.08
    #: m 10 of 10 each (plain). D157 (spantiers): with the wide tier and the deep retry keyed over the span
    #: (WIDE_TIER), uniform to -0.09 m (0.56 m's edge, the narrower) 10 of 10 each (plain, 180-320 steps; plan
    #: 0.9-2.6 s), at 0.563 and 0.597 m near the ends too (plain); the 1 cm walks 10 of 10 each again (plain,
    #: 198-212). To -0.10 m 10 of 10 at 0.573 and 0.587 m too (plain; 3 of 10 each without the tiers), past
    #: 0.56 m's untiered -0.09 m, so not the default.
    ("tzafestas-human", 560, 600): {"descents": (-0.09, -0.01), "descent walks": (-0.085, -0.01)},
}
#: (model, lower tread, upper tread in mm) -> the treads (m) strictly inside the span at which each of its
#: :data:`VERIFIED_SPANS` kinds was measured (D154); where the tiers are keyed over the span (D157:
#: :data:`WIDE_TIER`'s (model, lower, upper) entries), measured with them at these treads.
SPAN_TREADS: dict = {
    ("tzafestas-small", 300, 362): (0.321, 0.341),
    ("tzafestas-small", 300, 350): (0.315, 0.333),
    ("tzafestas-small", 350, 362): (0.354, 0.358),
    ("tzafestas-small", 362, 400): (0.375, 0.387),
    ("tzafestas-small", 400, 420): (0.407, 0.413),
    ("tzafestas-human", 470, 500): (0.48, 0.49),
    ("tzafestas-human", 500, 533): (0.511, 0.522),
    ("tzafestas-human", 533, 560): (0.542, 0.551),
    ("tzafestas-human", 560, 600): (0.573, 0.587),
}


def _drawn_range(model_name, tread, sign, deepest=None, lowest=None, highest=None):
    """The range (lo, hi) (m) random rises of ``sign`` are drawn in: the tabulated one, going down its
    contiguous part next to level ground (above the deepest of :data:`DESCENT_GAPS`) and no deeper than
    ``deepest`` (default :data:`RANDOM_DESCENT_DEEPEST`); going up no lower than
    :data:`RANDOM_CLIMB_LOWEST` (or ``lowest``, m) and no higher than :data:`RANDOM_CLIMB_HIGHEST` (or
    ``highest``, m; D116 (humanmix)). At an untabulated tread between two rows, the blend's range instead
    of the table's (:func:`~bipedlab.gaits.stair_designs.tread_range`, D72; D154 (treadspan)), going down
    above both neighbours' gaps."""
    rises = tabulated(model_name, tread, sign)
    between = None if rises else tread_range(model_name, tread, sign)  # blended there (D72, D154)
    if not rises and between is None:
        raise ValueError(f"no stair design is tabulated for {model_name} at tread {tread} m going "
                         f"{'down' if sign < 0 else 'up'}"
                         f"{_unwalked_between(model_name.split('~')[0], tread, sign)}")  # fmt: skip
    lo, hi = (rises[0], rises[-1]) if rises else between[:2]
    key = _key(model_name, 0.0, tread)[::2]  # (model, tread in mm)
    if sign > 0:
        lo = max(lo, RANDOM_CLIMB_LOWEST.get(key, lo) if lowest is None else lowest)
        hi = min(hi, RANDOM_CLIMB_HIGHEST.get(key, hi) if highest is None else highest)
    if sign < 0:  # the contiguous part next to level ground: a gap's two kinds of design do not mix
        gaps = DESCENT_GAPS.get(key, ())
        if between is not None:  # a neighbour's gap is the blend's too (the planner refuses its rises)
            pair = tread_neighbours(model_name, tread, sign)
            gaps = [g for t in pair for g in DESCENT_GAPS.get((key[0], int(round(t * 1000))), ())]
        if deepest is None:
            deepest = RANDOM_DESCENT_DEEPEST.get(key, lo)
        lo = max([lo, deepest] + [b for _, b, _ in gaps])
    return lo, hi


def _designed(name, tread, sign):
    """Whether rises of ``sign`` are designed at ``tread``: tabulated there, or blended between two rows
    (:func:`~bipedlab.gaits.stair_designs.tread_range`)."""
    return _designed_range(name, tread, sign) is not None


def _designed_range(name, tread, sign):
    """(lo, hi) (m) of the rises of ``sign`` designed at ``tread``: the table's there, or the blend's between
    two rows (:func:`~bipedlab.gaits.stair_designs.tread_range`); None where neither is."""
    rises = tabulated(name, tread, sign)
    between = None if rises else tread_range(name, tread, sign)
    return (rises[0], rises[-1]) if rises else None if between is None else tuple(between[:2])


def _checked_range(model_name, tread, sign, lo, hi, given, top_given=False):
    """(lo, hi) (m), a random staircase's range of rises of ``sign`` at ``tread``, refused with a ValueError
    naming ``given`` (the caller's arguments that set it, as ``"deepest=-0.005"``) where it is empty (a
    caller's range outside the designed one, which :func:`_drawn_range` clips to). Between two tabulated
    treads, a :data:`~bipedlab.gaits.stair_designs.TREAD_HOLES` band at ``tread`` (rises the planner
    refuses there) at the range's upper end cuts it below the band, as :data:`VERIFIED_SPANS` does, unless
    the caller gave that end (``top_given``: a climb's ``highest``); a band inside the range is refused
    (review12)."""
    name, way = model_name.split("~")[0], "descents" if sign < 0 else "climbs"
    rises = tabulated(name, tread, sign)
    pair = None if rises else tread_neighbours(name, tread, sign)
    if pair:
        key = (name, int(round(pair[0] * 1000)), int(round(pair[1] * 1000)), sign)
        for a, b, ta, tb, why in TREAD_HOLES.get(key, ()):
            if not (ta + 1e-9 < tread < tb - 1e-9 and max(lo, a) < min(hi, b) - 1e-9):
                continue
            if b < hi - 1e-9 or top_given:
                raise ValueError(f"{given or 'the defaults'}: the {way} drawn over {lo:g} ... {hi:g} m at "
                                 f"tread {tread:g} m meet the rises strictly between {a:g} and {b:g} m, "
                                 f"which no design walks there (TREAD_HOLES: {why}); give a range clear "
                                 f"of them")  # fmt: skip
            hi = a  # the band at the top: drawn below it
    if lo > hi + 1e-12:
        designed = _designed_range(name, tread, sign) or (lo, hi)
        raise ValueError(f"{given or 'the defaults'}: no {way} are left to draw for {name} at tread "
                         f"{tread:g} m (the designed {way} there span {designed[0]:g} ... {designed[1]:g} m, "
                         f"less any TREAD_HOLES band)")  # fmt: skip
    return lo, hi


def _inside_designed(model_name, tread, sign, part):
    """A caller's flights ``region`` part (lo, hi) of ``sign``, refused with a ValueError naming it where it
    reaches past the rises designed at ``tread`` (the table's, or the blend's between two rows), as the draws
    of one sign are clipped to them (review13)."""
    name = model_name.split("~")[0]
    designed = _designed_range(name, tread, sign)
    way = "descents" if sign < 0 else "climbs"
    if designed is None or part[0] < designed[0] - 1e-9 or part[1] > designed[1] + 1e-9:
        where = "none" if designed is None else f"{designed[0]:g} ... {designed[1]:g} m"
        raise ValueError(f"region's {way} {part[0]:g} ... {part[1]:g} m reach past the {way} designed for "
                         f"{name} at tread {tread:g} m ({where})")  # fmt: skip
    return part


def _span(name, tread, kind, holes=True):
    """(key, range) of the :data:`VERIFIED_SPANS` entry that verifies ``kind`` at an untabulated ``tread``,
    or None: none keyed for the pair of tabulated treads around it, or a
    :data:`~bipedlab.gaits.stair_designs.TREAD_HOLES` band at ``tread`` meeting the range (there the planner
    refuses some of the rises drawn; not looked at with ``holes=False``). The range is (lo, hi) (m) for a
    kind of one sign, ((down lo, down hi), (up lo, up hi)) for one of both signs, keyed where both signs'
    neighbouring treads are the same pair."""
    sign = -1 if kind.startswith("descent") else 1 if kind.startswith("climb") else 0
    signs = (sign,) if sign else (-1, 1)
    if any(tabulated(name, tread, s) for s in signs):
        return None
    pairs = {tread_neighbours(name, tread, s) for s in signs}
    if len(pairs) != 1 or None in pairs or any(tread_range(name, tread, s) is None for s in signs):
        return None
    lo_mm, hi_mm = (int(round(t * 1000)) for t in pairs.pop())
    drawn = VERIFIED_SPANS.get((name, lo_mm, hi_mm), {}).get(kind)
    if drawn is None:
        return None
    for s, part in zip(signs, (drawn,) if sign else drawn, strict=True):
        for a, b, ta, tb, _ in () if not holes else TREAD_HOLES.get((name, lo_mm, hi_mm, s), ()):
            if ta + 1e-9 < tread < tb - 1e-9 and max(part[0], a) < min(part[1], b) - 1e-9:
                return None
    return (name, lo_mm, hi_mm), drawn


def _random_staircase_args(model_name, tread, n, seed, sign, step, flight, deepest, region, lowest,
                           highest=None):
    """:func:`random_staircase`'s arguments checked, each bad one named with its value (the tread as a float,
    ``n`` as an int and the generator). ``seed`` as numpy's ``default_rng`` takes one
    (:func:`bipedlab._validation.rng`, D124): a whole number >= 0 or a list of them, a SeedSequence, a
    Generator (drawn from, so the caller's stream moves on) or None (fresh entropy: the rises returned are
    then the only record of the staircase). ``n`` is a count: 50.0 is refused, as numpy refuses a float
    size."""
    from .. import models

    if not isinstance(model_name, str):
        raise TypeError(f"model_name must be a model's name (str), got {model_name!r}")
    base = model_name.split("~")[0]
    if base not in models.names() and base not in models.registered():
        raise ValueError(f"model_name {model_name!r} is not a catalogue model ({', '.join(models.names())}) "
                         "nor a registered one")  # fmt: skip
    check.stair_rows("model_name", model_name, "a random staircase")
    tread = check.positive("tread", tread)
    n = check.count("n", n)
    if isinstance(sign, bool) or sign not in (-1, 0, 1):
        raise ValueError(f"sign must be -1 (down), +1 (up) or 0 (both), got {sign!r}")
    if step is not None:
        check.positive("step", step)
    if flight is not None:
        check.count("flight", flight)
    if deepest is not None and check.finite("deepest", deepest) >= 0.0:
        raise ValueError(f"deepest must be a negative rise (m, the deepest descent drawn), got {deepest!r}")
    if lowest is not None:
        check.positive("lowest", lowest)
    if highest is not None:
        check.positive("highest", highest)
    if region is not None:
        try:
            box = np.asarray(region, dtype=float)
        except (TypeError, ValueError):
            box = None
        if box is None or box.shape != (2, 2) or not np.isfinite(box).all() or (box[:, 0] > box[:, 1]).any():
            raise ValueError(f"region must be ((down lo, down hi), (up lo, up hi)), finite, each lo <= hi, "
                             f"got {region!r}")  # fmt: skip
    return tread, n, check.rng("seed", seed)


def _draw_kind(sign, step, flight):
    """The kind of :func:`random_staircase` draw (a :data:`VERIFIED_DRAWS` word) its arguments ask for."""
    if sign == 0:
        return "walk of both signs" if flight is None else "flights"
    return ("descent" if sign < 0 else "climb") + ("s" if step is None else " walks")


#: The arguments of :func:`random_staircase` that give each kind of draw its range (D143).
_RANGE_ARGUMENTS = {"descents": ("deepest",), "descent walks": ("deepest",), "climbs": ("lowest", "highest"),
                    "climb walks": ("lowest", "highest"), "flights": ("region",),
                    "walk of both signs": ("deepest", "lowest", "highest")}


def _check_verified(name, tread, sign, step, flight, deepest, region, lowest, highest):
    """Refuse a draw whose kind is not verified at (``name``, ``tread``) (:data:`VERIFIED_DRAWS` at a
    tabulated tread, D143; :data:`VERIFIED_SPANS` between two, D154) unless its caller gives the range it is
    drawn from, naming the tread and where the kind is verified: a default range there would be the whole
    table (or blend), which no measurement backs."""
    kind = _draw_kind(sign, step, flight)
    if kind in VERIFIED_DRAWS.get((name, int(round(tread * 1000))), ()) or _span(name, tread, kind):
        return
    names = _RANGE_ARGUMENTS[kind]
    given = {"deepest": deepest, "lowest": lowest, "highest": highest, "region": region}
    if all(given[a] is not None for a in names):  # the caller's own range: the caller's claim
        return
    if kind != "flights" and not all(_designed(name, tread, s) for s in ((sign,) if sign else (-1, 1))):
        return  # no design there: the draw's own words name that (_drawn_range)
    where = ", ".join(f"{mm / 1000:g} m" for (m, mm), kinds in sorted(VERIFIED_DRAWS.items())
                      if m == name and kind in kinds) or "none"
    spans = ", ".join(f"{lo / 1000:g}-{hi / 1000:g} m" for (m, lo, hi), kinds
                      in sorted(VERIFIED_SPANS.items()) if m == name and kind in kinds) or "none"
    holed = _span(name, tread, kind, holes=False)  # keyed for the span, but a hole's band meets it here
    if holed is not None:
        (_, lo, hi), drawn = holed
        spans += (f"; at tread {tread:g} m a TREAD_HOLES band meets the {lo / 1000:g}-{hi / 1000:g} m span's "
                  f"range {drawn}")
    args = names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"
    lead = ("no region of both signs is measured" if kind == "flights"
            else f"random {kind.replace('walk of', 'walks of')} are not verified")  # fmt: skip
    table = "MIXED_REGION" if kind == "flights" else "VERIFIED_DRAWS, VERIFIED_SPANS"
    raise ValueError(f"{lead} for {name} at tread {tread:g} m ({table}; verified at tread {where}; "
                     f"between treads, at sampled treads of the spans {spans}; docs/planner.md, "
                     f"'Mixed staircases at other treads'): give {args} to draw from a range of your own")


#: (model, tread in mm) -> the deepest rise (m) :func:`random_staircase` draws for a plan of the crouched
#: family (``family="crouched"``, D170 (crouchwalk)): 50 uniform descents at seeds 0-9 planned cold under the
#: planner's default budget and walked clean (CT, exact model, mu = 0.66, checked on the trajectory) to
#: -0.06 m (8 by the plain search alone, 2 by the deep retry, at most 978 new steps; with the table's designs
#: 6 of 10 there, D137, so RANDOM_DESCENT_DEEPEST stays -0.055 m), to -0.07 m (6 plain, 4 the deep retry, at
#: most 2598) and to -0.08 m, the family's deepest row (all ten by the deep retry, 1903-4590 new steps of the
#: 7500); 100 stairs: see D170. tzafestas-human at 0.533 m (D174 (humancrouch)): its family's draws (from
#: -0.015 m, its shallowest row) to -0.09 and -0.10 m 10 of 10 (at most 3167 new steps; the table's designs
#: 2 of 10 to -0.10 m on its own draws), -0.105 m 6, -0.11 m 7 (shallow-to-deep jumps refused); 100 stairs
#: seeds 0-3: -0.09 m 4 of 4, -0.10 m 3 of 4 (seed 3 refused at step 74, with 30 000 new steps too).
CROUCHED_DESCENT_DEEPEST: dict = {("tzafestas-small", 362): -0.08, ("tzafestas-human", 533): -0.10}


#: (model, tread in mm) -> the deepest rise (m) a random walk of descents (``sign=-1`` with ``step``) draws
#: for a plan of the crouched family: where its walks were verified (D175 (smallmixcrouch): 1 cm walks to
#: -0.08 m, 10 of 10 at 50 stairs by the plain search alone; the table's walks to -0.07 m since D177,
#: :data:`RANDOM_WALK_DESCENT_DEEPEST`); tzafestas-human at 0.533 m (D178 (humanfamwalk)): to -0.11 m, the
#: family's deepest row, 10 of 10 at 50 stairs and 4 of 4 at 100 (seeds 0-3), all by the plain search alone
#: (the table's walks to -0.06 m); elsewhere ``deepest`` must be given.
CROUCHED_WALK_DESCENT_DEEPEST: dict = {("tzafestas-small", 362): -0.08, ("tzafestas-human", 533): -0.11}


#: What the family's flights of both signs were measured to plan (50 stairs, seeds 0-9), for the refusal of a
#: draw of them without a region: none holds 10 of 10, so none is a default.
_FAMILY_FLIGHTS = {
    ("tzafestas-small", 362): "D175: 8 of 10 over MIXED_REGION, 5 of 10 to -0.06 m; the table's, drawn "
                              "without a family, 10 of 10 over MIXED_REGION",
    ("tzafestas-human", 533): "D178: 5, 8 and 8 of 10 to -0.05, -0.06 and -0.08 m (descents from -0.015 m, "
                              "climbs 0.01 ... 0.125 m); the table's, drawn without a family, 10 of 10 over "
                              "MIXED_REGION",
}  # fmt: skip


def _crouched_draw(rng, n, model_name, tread, sign, step, flight, deepest, region, lowest, highest, family):
    """:func:`random_staircase`'s rises for a plan of the crouched family, each argument that does not go with
    it named: descents (uniform, or a random walk of ``step``) between ``deepest`` and the family's
    shallowest row, or flights of both signs whose descents are inside the family's rows and whose climbs
    inside the table's designed ones. Drawn with the same generator calls as the table's draws, so that one
    range gives the same rises with either family."""
    name = model_name.split("~")[0]
    rows = _family_rows(family, name, tread)
    key = (name, int(round(tread * 1000)))
    if sign == 1 or (sign == 0 and flight is None):
        raise ValueError(f"family={family!r} draws descents (sign=-1) or flights of both signs (sign=0 with "
                         f"flight), got sign={sign!r}, flight={flight!r}: the climbs are the table's, drawn "
                         f"without a family")  # fmt: skip
    for arg, v in (("lowest", lowest), ("highest", highest)) + ((("region", region),) if sign else ()):
        if v is not None:
            what = "descents" if sign else "flights"
            raise ValueError(f"family={family!r}: {arg} does not apply to {what}, got {arg}={v!r}")
    if sign == 0:
        if deepest is not None:
            raise ValueError(f"family={family!r}: flights take region, not deepest, got deepest={deepest!r}")
        if region is None:  # no default: the family's flights plan fewer than the table's (D175, D178)
            measured = _FAMILY_FLIGHTS.get(key, "not measured")
            raise ValueError(f"flights of both signs are not verified in the crouched family of {name} at "
                             f"tread {tread:g} m ({measured}): give region to draw from a range of your own")
        (dlo, dhi), up = region
        if dlo > dhi or dlo < rows[0] - 1e-9 or dhi > rows[-1] + 1e-9:
            raise ValueError(f"region's descents {dlo:g} ... {dhi:g} m reach past the crouched family of "
                             f"{name} at tread {tread:g} m ({rows[0]:g} ... {rows[-1]:g} m)")  # fmt: skip
        ups = _checked_range(model_name, tread, 1, *_inside_designed(model_name, tread, 1, up),
                             f"region={region!r}", True)  # fmt: skip
        return _flights(rng, n, [(dlo, dhi), ups], SLEW if step is None else float(step), flight)
    if deepest is None:
        table = CROUCHED_DESCENT_DEEPEST if step is None else CROUCHED_WALK_DESCENT_DEEPEST
        if key not in table:
            what = "random descents" if step is None else "random walks of descents"
            words = "CROUCHED_DESCENT_DEEPEST" if step is None else "CROUCHED_WALK_DESCENT_DEEPEST"
            raise ValueError(f"{what} of the crouched family are not verified for {name} at tread "
                             f"{tread:g} m ({words}): give deepest to draw from a range of your own")
        deepest = table[key]
    if deepest < rows[0] - 1e-9 or deepest > rows[-1] + 1e-9:
        raise ValueError(f"deepest={deepest!r} is outside the crouched family of {name} at tread {tread:g} m "
                         f"({rows[0]:g} to {rows[-1]:g} m)")
    return _one_sign(rng, n, deepest, rows[-1], step)


def random_staircase(model_name, tread, n, *, seed=0, sign=-1, step=None, flight=4, deepest=None,
                     region=None, lowest=None, highest=None, family=None):
    """``n`` rises (m, to the millimetre) drawn inside the tabulated range of ``sign`` (-1 down, +1 up);
    going down, its contiguous part next to level ground (above the deepest of :data:`DESCENT_GAPS`).

    Uniformly and independently (a seeded :func:`numpy.random.default_rng`), or, with ``step``
    (m), as a random walk: each rise within ``step`` of the one before, reflected at the range's ends.

    ``sign=0``: both signs, in flights that alternate up and down (the first one's sign drawn), each
    of 1 to ``flight`` stairs (uniform), inside :data:`MIXED_REGION`: a flight's first rise uniform in
    its sign's range, the next ones a random walk of ``step`` (default 0.01 m, :data:`SLEW`) in it.
    With ``flight=None``: one random walk of ``step`` over the whole region of both signs (the
    tabulated climbs and the descents' part next to level ground), the gap between them (level
    ground) taken in one step: long flights, fewer changes of sign.

    ``deepest`` (m): the deepest descent drawn instead of :data:`RANDOM_DESCENT_DEEPEST`'s (a random walk's
    default: :data:`RANDOM_WALK_DESCENT_DEEPEST`'s, D90 (deepjoint); of a ``step`` other than 1 cm,
    :data:`OTHER_STEP_WALK_DESCENT_DEEPEST`'s where it has one, review20); ``region``:
    ((down lo, down hi), (up lo, up hi)) instead of :data:`MIXED_REGION`'s (the staircases verified
    before D73 are drawn with ``deepest=-0.03`` and ``region=((-0.03, -0.015), (0.05, 0.07))``).
    ``lowest`` (m): going up (``sign=+1``), the lowest climb drawn instead of :data:`RANDOM_CLIMB_LOWEST`'s
    (a random walk's default: :data:`RANDOM_WALK_CLIMB_LOWEST`'s where it has one; no lower than the
    tabulated climbs; D82 (mixclimb)); in a random walk of both signs (``sign=0,
    flight=None``), instead of :data:`BOTH_SIGNS_CLIMB_LOWEST`'s (D109 (bothsigns)). ``highest`` (m): going
    up, the highest climb drawn instead of :data:`RANDOM_CLIMB_HIGHEST`'s (default: the tabulated top); in a
    random walk of both signs instead of :data:`BOTH_SIGNS_CLIMB_HIGHEST`'s (D116 (humanmix)).

    Each kind of draw (descents, climbs, each uniform or a random walk; flights; one walk of both signs)
    has defaults only at the (model, tread) where it was measured (:data:`VERIFIED_DRAWS`: every kind at
    tzafestas-small's 0.362 m and tzafestas-human's 0.533 m, some at other tabulated treads, D143
    (treadmix)) and, at a tread strictly between two tabulated ones (D72's blends), where
    :data:`VERIFIED_SPANS` keys it for that pair of treads (D154 (treadspan)): verified at sampled treads
    inside the span (:data:`SPAN_TREADS`, two each), its range the blend's clipped to what was measured
    there, and none where a :data:`~bipedlab.gaits.stair_designs.TREAD_HOLES` band at the tread meets it.
    Elsewhere it raises ValueError naming the tread, the treads and spans where that kind is verified,
    unless the call gives the range itself (``deepest``; ``lowest`` and ``highest``; ``region``; all three
    for a walk of both signs), which is then the caller's, unverified (between two rows, inside the blend's
    range, each end the caller did not give the span's, and below a ``TREAD_HOLES`` band at its top); a
    caller's range left empty there, or with a band inside it, raises ValueError naming the arguments (D160).

    The defaults' edges are where all ten 50-stair draws of seeds 0-9 plan and walk, at every (model, tread)
    alike (docs/planner.md, "Mixed staircases at other treads"); 100-stair draws were measured at 0.362 m
    (tzafestas-small) and 0.533 m (tzafestas-human, D116: seeds 0-3 of each kind) and, since D161
    (long100tread), of each kind verified at the other tabulated treads (seeds 0-3, under the planner's own
    budget for 100 stairs): all four plan and walk but the human's uniform descents at 0.60 m (2 of 4: steps
    64, the budget spent, and 50) and 0.56 m (3 of 4, step 78) and the small biped's uniform climbs at 0.42 m
    (3 of 4, step 91) and its 1 cm walks of climbs there (2 of 4, steps 81, 84), and the human's flights at
    0.50 m (3 of 4, every retry refused). At 0.533 m tzafestas-human's 100-stair flights of both signs hold
    in :data:`MIXED_REGION` (climbs to 0.125 m since D166; seed 2 within 6 % of the budget, and drawn with
    climbs to 0.12 m refused at step 72, with 30 000 new steps too). At 0.362 m
    tzafestas-small's 100-stair draws of seeds 0-3 hold in narrower ones: descents to -0.0475 m
    (``deepest=-0.0475``; to -0.055 m seeds 0, 2, 3 since D129, seed 1 refused with the budget spent), the
    random walks of both signs from 0.05 m (``lowest``); its uniform climbs from 0.01 m plan 2 of 4 (seeds 0
    and 3 refused at steps the retries miss, D142, D155); its flights of both signs hold in
    :data:`MIXED_REGION` itself (since D144: seed 0, with climbs to 0.11 m, by the paced transit search); a
    longer staircase has more stretches that may each need more of the retries' budget (D120, D122, D129). A
    draw outside what its length was verified for may be refused, before the walk, naming its step.

    ``family="crouched"`` (D170 (crouchwalk)): descents (``sign=-1``) for a plan of the crouched family
    (``mixed_staircase_gait(..., family="crouched")``), drawn as the default descents are but between the
    family's shallowest row and ``deepest``, no deeper than the family's deepest row (default: uniform,
    :data:`CROUCHED_DESCENT_DEEPEST`; a random walk of ``step``, :data:`CROUCHED_WALK_DESCENT_DEEPEST`, D175
    (smallmixcrouch); each where it was verified): for one range the same rises as without it. Flights of
    both signs (``sign=0`` with ``flight``, D175) draw their descents inside the family's rows and their
    climbs inside the table's designed ones, from a ``region`` the caller gives (none is verified in the
    family: its flights plan fewer than the table's). Climbs alone and one walk of both signs
    (``flight=None``) are refused: a family's plan takes its climbs from the table, so draw those without
    a family.
    """
    tread, n, rng = _random_staircase_args(model_name, tread, n, seed, sign, step, flight, deepest, region,
                                           lowest, highest)  # fmt: skip
    name, mm = model_name.split("~")[0], int(round(tread * 1000))
    if family is not None:
        return _crouched_draw(rng, n, model_name, tread, sign, step, flight, deepest, region, lowest, highest,
                              family)  # fmt: skip
    _check_verified(name, tread, sign, step, flight, deepest, region, lowest, highest)
    verified = _span(name, tread, _draw_kind(sign, step, flight))  # between two rows (D154)
    asked = (("deepest", deepest), ("lowest", lowest), ("highest", highest), ("region", region))
    given = ", ".join(f"{k}={v!r}" for k, v in asked if v is not None)  # named in a refusal of the range
    top_given = highest is not None  # the caller's, before a span's top fills it (review13)
    if sign == 0 and flight is None:
        if verified is not None:  # the span's verified region, where the caller gave no end of it
            (d0, _), (l0, h0) = verified[1]
            deepest = d0 if deepest is None else deepest
            lowest = l0 if lowest is None else lowest
            highest = h0 if highest is None else highest
        low = BOTH_SIGNS_CLIMB_LOWEST.get((name, mm)) if lowest is None else lowest
        high = BOTH_SIGNS_CLIMB_HIGHEST.get((name, mm), np.inf) if highest is None else highest
        if deepest is None:  # its own depth, not the random descents' (D81 (mixdeep) moved that one)
            deepest = BOTH_SIGNS_DESCENT_DEEPEST.get((name, mm))
        (dlo, dhi), (ulo, uhi) = (
            _checked_range(model_name, tread, s, *_drawn_range(model_name, tread, s, deepest, low, high),
                           given, s > 0 and top_given) for s in (-1, 1))  # fmt: skip
        walk, span = SLEW if step is None else float(step), (dhi - dlo) + (uhi - ulo)
        u, out = rng.uniform(0.0, span), []
        for _ in range(n):
            r = dlo + u if u <= dhi - dlo else ulo + (u - (dhi - dlo))
            out.append(float(round(r, 3)))
            u += rng.uniform(-walk, walk)
            u = abs(u) if u < 0.0 else 2.0 * span - u if u > span else u
        return tuple(out)
    if sign == 0:
        if int(flight) < 1:
            raise ValueError(f"flight must be a positive number of stairs, got {flight!r}")
        if region is None:
            region = verified[1] if verified is not None else MIXED_REGION[(name, mm)]
        regions = [_checked_range(model_name, tread, s, *_inside_designed(model_name, tread, s, part), given,
                                  True) for s, part in zip((-1, 1), region, strict=True)]  # fmt: skip
        return _flights(rng, n, regions, SLEW if step is None else float(step), flight)
    if sign < 0 and step is not None and deepest is None:  # the random walks' own depth (D90 (deepjoint))
        deepest = RANDOM_WALK_DESCENT_DEEPEST.get((name, mm))
        if abs(float(step) - 0.01) > 1e-12:  # review20: D177's depth is the 1 cm walks'
            deepest = OTHER_STEP_WALK_DESCENT_DEEPEST.get((name, mm), deepest)
    if sign > 0 and step is not None and lowest is None:  # the random walks' own lowest climb (D139)
        lowest = RANDOM_WALK_CLIMB_LOWEST.get((name, mm))
    lo, hi = _drawn_range(model_name, tread, sign, deepest, *((lowest, highest) if sign > 0 else ()))
    if verified is not None:  # between two rows: the span's range at each end the caller did not give (D154)
        mine = (deepest, None) if sign < 0 else (lowest, highest)
        lo = max(lo, verified[1][0]) if mine[0] is None else lo
        hi = min(hi, verified[1][1]) if mine[1] is None else hi
    lo, hi = _checked_range(model_name, tread, sign, lo, hi, given, sign > 0 and top_given)
    return _one_sign(rng, n, lo, hi, step)


def _one_sign(rng, n, lo, hi, step):
    """:func:`random_staircase`'s ``n`` rises of one sign over (lo, hi) (m, to the millimetre): uniform, or
    with ``step`` a random walk reflected at the ends."""
    if step is None:
        out = rng.uniform(lo, hi, n)
    else:
        out = [rng.uniform(lo, hi)]
        for _ in range(n - 1):
            r = out[-1] + rng.uniform(-step, step)
            out.append(lo + abs(r - lo) if r < lo else hi - abs(r - hi) if r > hi else r)
    return tuple(float(np.clip(round(float(r), 3), lo, hi)) for r in out)


def _flights(rng, n, regions, walk, flight):
    """:func:`random_staircase`'s ``n`` rises of both signs (m, to the millimetre): flights that alternate,
    the first one's sign drawn, each of 1 to ``flight`` stairs, its first rise uniform in ``regions[up]``
    ((lo, hi) of the descents, then of the climbs) and the next ones a random walk of ``walk`` in it."""
    out, up = [], bool(rng.random() < 0.5)
    while len(out) < n:
        lo, hi = regions[up]
        r = rng.uniform(lo, hi)
        for _ in range(int(rng.integers(1, int(flight) + 1))):
            out.append(float(np.clip(round(float(r), 3), lo, hi)))
            r += rng.uniform(-walk, walk)
            r = lo + abs(r - lo) if r < lo else hi - abs(r - hi) if r > hi else r
        up = not up
    return tuple(out[:n])
