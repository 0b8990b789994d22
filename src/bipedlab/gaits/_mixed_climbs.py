"""Random climbs in a mixed staircase: a climb's step searched over its pace and its fall's timing.

A climb of the in-motion family (:func:`~bipedlab.gaits.tzafestas.stair_gait`; Tzafestas et al. 1996,
§4.3 (iii)) lands where its foot meets the tread, which the dynamics decide: re-anchored at the state
the step before leaves (:func:`~bipedlab.gaits.mixed_staircase.mixed_staircase_gait`), a low climb
(0.01-0.04 m, the low-lean family) from another rise's state strides 3-4 cm short, and the foot drifts
back along the treads until a step trips on a riser or lands inadmissibly (the trailing foot not
lifting, Chevallereau et al. 2004, eq. (23)) some stairs later. The fall's timing alone, the
plan's placing handle (D45), brings the foot forward only by making the impact inadmissible: a later
fall lands the swing foot with the stance leg further past the vertical. The step time is the other
handle: the reference's timing slowed by 10 % lands the same shape 5-6 cm further on, with the
trailing foot lifting (measured from the state a 0.036 m starting step leaves, onto 0.032 m: the
design's own step lands 0.10 m from the riser and slips, slowed by 10 % with the fall 0.03 of the step
earlier it lands 0.14 m, clean).

:func:`paced_climbs` is that search, a grid over the two (:data:`CLIMB_PACES` x :data:`CLIMB_SHIFTS`)
on the step's own design re-anchored at the actual post-impact state: the last tier of candidates a
climb after a climb gets (the "paced" tier of the plan's search), tried only in the plan's retry
(:func:`climb_plan`) after the search as it was refuses, so every plan that walked before is
unchanged (docs/decisions.md D82 (mixclimb)). A staircase of both signs refused at a climb after a climb
gets the same tier with the posed steps at its changes of sign (:func:`mixed_retry`, D114 (lowmix2)).

A high riser (a climb 5 cm or more above the climb before it, :func:`high_riser`) is slower still to
climb from the low stair's landing: :func:`high_riser_climbs`, tried by the jump retry's tier near its
refusals (:mod:`._mixed_jump`, D142 (highriser)).
"""

from __future__ import annotations

import itertools
from functools import lru_cache

#: The step time's factors the "paced" tier tries (slower first: the low climbs re-anchored land short).
CLIMB_PACES = (1.1, 1.05, 1.15, 0.95, 1.2, 0.9)
#: And the fall's shifts (fractions of the step time; D45's handle, ~6 mm of stride per 0.01 at 10 cm).
CLIMB_SHIFTS = (-0.03, 0.0, -0.06, 0.03)
CLIMB_MATCHES = (1.0, 2.0)


def paced_climbs(model, rise, tread, design, th, dth):
    """A climb onto ``rise`` re-anchored at ``th, dth`` (the post-impact state it starts from) with its
    design's shape (``design``: :func:`~bipedlab.gaits.stair_designs.stair_design`'s options), its step
    time scaled by each of :data:`CLIMB_PACES` and its fall (``descent``) shifted by each of
    :data:`CLIMB_SHIFTS`: the steady step tables, in that order (pace outer). A fall shifted before
    the swing's end ends the swing with it (as the plan's placing does, D55); a combination with no
    touchdown posture or an impossible timing is skipped."""
    from .stair_designs import model_options, stair_design

    shapes = [dict(design)]
    own = stair_design(model.name, rise, tread, bands=False)
    if own != shapes[0]:  # a design rise slewed towards the stair's (SLEW): its own rise's shape too
        shapes.append(own)
    out = []
    for shape in shapes:
        out += _paced(model, rise, tread, {**model_options(model.name), **shape}, th, dth)
    return out


def _paced(model, rise, tread, opts, th, dth):
    from .tzafestas import STAIR_DESIGN, stair_gait

    reach = opts.pop("reach", 0.0)
    d0, d1 = opts.get("descent", STAIR_DESIGN["descent"])
    swing = opts.get("swing_fraction", STAIR_DESIGN["swing_fraction"])
    match = opts.get("match_fraction", STAIR_DESIGN["match_fraction"])
    out = []
    for fade, pace, shift in itertools.product(CLIMB_MATCHES, CLIMB_PACES, CLIMB_SHIFTS):
        moved = {**opts, "step_time": opts.get("step_time", STAIR_DESIGN["step_time"]) * pace,
                 "descent": (d0 + shift, d1 + shift), "match_fraction": match * fade}  # fmt: skip
        if d0 + shift < swing:
            moved["swing_fraction"] = d0 + shift
        try:
            out.append(stair_gait(model, rise, tread=tread + reach, post_impact=(th, dth),
                                  **moved).reference.tables[1])  # fmt: skip
        except ValueError:  # no posture, or a fall outside the step
            continue
    return out


@lru_cache(maxsize=32)
def climb_plan(model, rises, tread):
    """The retry of a refused staircase of climbs only: the plan's search (``_mixed_search``) with the
    "paced" tier (:func:`paced_climbs`) after the others, each step's own design, then, where a climb
    beside the 0.04 <-> 0.05 m junction takes the branch row (D78 (lowmixed)), with those designs, then
    with the jumps searched with the step after each (:func:`bipedlab.gaits._mixed_jump.retry`, D99
    (jumpclimb)), then with the design rises stopped on that junction (:func:`_stopped_plan`, D82's addendum
    (lowjunction); after the jumps since D122 (uniformedge)). Where a stall clock is keyed
    (:data:`PACED_STALL`, D152 (humanclimbs)) and stops the first search, the jump retry runs next (after the
    junction's branch-row search where the staircase crosses a junction; none is keyed there), then the first
    search goes on where it stopped and the retries after it run as before. Raises the last
    search's :class:`~bipedlab.planning.PlanRefused` if none plans."""
    from . import mixed_staircase as ms
    from . import stair_designs as sd

    design_rises = ms._design_rises(rises, ms._junctions(model.name, tread))
    plain = [sd.stair_design(model.name, r, tread, bands=False) for r in design_rises]
    junction = ms._junction_designs(model.name, tread, design_rises, plain) != plain
    stalled = None  # D152: the paced search stopped by its stall clock (PACED_STALL): its furthest step
    try:
        plan, stalled = _paced_clocked(model, rises, tread)
        if plan is not None:
            return plan
        first = stalled  # the jump retry aims at the steps before the furthest the paced search reached
    except ms._FAILURES as e:
        first = e
    if junction:
        try:
            return ms._mixed_search(model, rises, tread, True, paced=True)
        except ms._FAILURES as e:
            first = e
    from ._mixed_jump import retry

    # D99 (jumpclimb): the jumps searched with the step after each; since D122 (uniformedge) before the
    # stopped design rises, not after them (their two searches spent the budget getting less far)
    try:
        return retry(model, rises, tread, first)
    except ms._FAILURES as e:
        if stalled is None:
            return _stopped_plan(model, rises, tread, e)
    try:  # D152: the jump retry refused after a stalled paced search: the paced search goes on (the memo
        # hands it every step it simulated before its stop), then the retries after it as before
        return ms._mixed_search(model, rises, tread, False, paced=True)
    except ms._FAILURES as e:
        first = e
    try:
        return retry(model, rises, tread, first)
    except ms._FAILURES as e:
        return _stopped_plan(model, rises, tread, e)


#: D152 (humanclimbs): (model, tread in mm) -> the stall clock of the paced search of a staircase of climbs
#: (simulated steps a stair, :func:`~bipedlab.gaits._mixed_budget.stalling`): where its furthest step has not
#: grown for as many new simulated steps, it is stopped, the jump retry runs (aimed at the steps before the
#: furthest it reached), and where that is refused the paced search goes on where it stopped (the memo hands
#: it every step it simulated before). Measured on tzafestas-human's uniform climbs (50 stairs, seeds 0-9):
#: in 0.01 ... 0.14 m seed 1's paced search sat still 2271 steps before step 46 and planned at 7951 new
#: steps, seed 5's 3024 at step 37 before its refusal, the jump retry planning after it at 9466: both over
#: the 7500. Stopped after 20 a stair (1000) they plan by the jump retry at 7030 and 7443. The verified
#: 0.02 ... 0.14 m plans' paced searches sat still at most 1743, 1714, 2464, 1515 steps (seeds 1, 4, 7, 9,
#: which plan by the jump retry now, at fewer steps) and the 100-stair ones at most 1839 (under the 2000 of
#: 100 stairs: unchanged). Not keyed for tzafestas-small (D155 (smallstall)): at 5, 10, 15, 20 or 30 a stair
#: its 100-stair climbs from 0.01 m plan no more (seeds 0 and 3 of 0-3 refused at steps the jump retry misses,
#: 94 and 80; unclocked with 30 000 steps, refused too), so its paced search runs unclocked.
PACED_STALL: dict = {("tzafestas-human", 533): 20}


def _paced_clocked(model, rises, tread):
    """The climbs' paced search (:func:`climb_plan`'s first) under its stall clock (:data:`PACED_STALL`):
    (the plan, None), or (None, a refusal naming the furthest step it reached) where the clock stopped it.
    Raises the search's refusal where it is refused. With no clock keyed, the search as it was."""
    from ..planning.planner import PlanRefused
    from . import _mixed_budget as MB
    from . import mixed_staircase as ms

    per = PACED_STALL.get(ms._key(model.name, 0.0, tread)[::2])
    b = MB.current()
    if per is None or b is None:
        return ms._mixed_search(model, rises, tread, False, paced=True), None
    at = len(b.searches)
    try:
        with MB.stalling(per * len(rises), len(rises)):
            return ms._mixed_search(model, rises, tread, False, paced=True), None
    except MB.Stalled as e:
        if e.args[0] is not b:  # an outer plan's clock: its own
            raise
    reach = max((s["reach"] for s in b.searches[at:]), default=-1)
    return None, PlanRefused(f"the paced search stalled at step {reach}")


def mixed_retry(model, rises, tread, refused):
    """The climbs' retry inside a staircase of both signs (D114 (lowmix2)): where every search of the plan
    refused it and the plain search's refusal, or the furthest refusal of the transit retry
    (:func:`~bipedlab.gaits._mixed_transit.retry`), names a climb after a climb, the plan's search with the
    "paced" tier (:func:`paced_climbs`) and the posed and searched steps at the changes of sign from step 1
    (``posed=1``, as the cross retry's), each step's own design; then with the junction's branch rows where
    they differ (D78); then with the design rises stopped on the 0.04 m junction (:func:`_stopped_tries`).
    Each of these refused at a descent after a descent (the paced climbs carried the plan past its climbing
    run onto deep stairs) is searched once more with the deep tier too (:mod:`._mixed_deep`, D81).
    A climbing run of a mixed staircase that crosses the junction of the climb families (0.044 -> 0.036 m)
    gets no other tier: :func:`climb_plan`'s runs only for a staircase of climbs only. Raises ``refused``
    (the plain search's refusal, unchanged) where none plans, or where neither refusal is at a climb after
    a climb (a change of sign's refusal is the transit and cross retries')."""
    from . import _mixed_transit as MT
    from . import mixed_staircase as ms
    from . import stair_designs as sd
    from ._mixed_deep import DEEP_TIER

    if all((r > 0.0) == (rises[0] > 0.0) for r in rises):  # one sign: climb_plan's (or no climbs at all)
        raise refused
    steps = {MT._furthest(refused), MT._furthest(getattr(refused, "furthest_refusal", refused))}
    if not any(1 <= j < len(rises) and rises[j] > 0.0 and rises[j - 1] > 0.0 for j in steps):
        raise refused
    design_rises = ms._design_rises(rises, ms._junctions(model.name, tread))
    try:
        plain = [sd.stair_design(model.name, r, tread, bands=False) for r in design_rises]
    except ValueError:  # a design rise without a design: refused as it was
        raise refused from None
    tries = [(False, False)]
    if ms._junction_designs(model.name, tread, design_rises, plain) != plain:
        tries.append((True, False))
    tries += [(junction, True) for junction in _stopped_tries(model, rises, tread)]
    deep = ms.tier_keyed(DEEP_TIER, model.name, tread)
    for junction, stop in tries:
        try:
            return ms._mixed_search(model, rises, tread, junction, paced=True, posed=1, stop=stop)
        except ms._FAILURES as again:
            j = MT._furthest(again)
            if not (deep and 1 <= j < len(rises) and rises[j] < 0.0 and rises[j - 1] < 0.0):
                continue
        try:  # refused at a descent after a descent: the deep tier too
            return ms._mixed_search(model, rises, tread, junction, paced=True, posed=1, deep=True, stop=stop)
        except ms._FAILURES:
            continue
    raise refused


#: How many steps before the refused one its climbing run may cross the families' junction (across_junction).
ACROSS_BEFORE = 2


def across_junction(model, rises, tread, refused):
    """Whether the step ``refused`` (a plan's refusal) names is a climb after a climb within
    :data:`ACROSS_BEFORE` steps after its climbing run crossed a junction of the climb families
    (:func:`~bipedlab.gaits.mixed_staircase._climb_junctions`, 0.04 m at tread 0.362 m: below it the low
    family, D69; 0.04 m itself on the upper side), in a staircase of both signs: where the climbs' retry
    (:func:`mixed_retry`) runs before the transit retry (D114 (lowmix2)). Never for climbs drawn from 0.04 m
    up."""
    from . import _mixed_transit as MT
    from . import mixed_staircase as ms

    j = MT._furthest(refused)
    if not 1 <= j < len(rises) or not (rises[j] > 0.0 and rises[j - 1] > 0.0) or all(r > 0.0 for r in rises):
        return False
    junctions = ms._climb_junctions(model.name, tread)
    for i in range(j, max(1, j - ACROSS_BEFORE) - 1, -1):
        if not (rises[i] > 0.0 and rises[i - 1] > 0.0):  # the climbing run starts here
            break
        if any((rises[i] < c) != (rises[i - 1] < c) for c in junctions):
            return True
    return False


#: D156 (lowflights): the name (in ``_mixed_budget.RETRY_SHARES``) of the climbs' retry run first, before the
#: transit retry, at a climb after a climb inside the low family (:func:`low_run`).
LOW_TIER = "lowclimbs"


def low_run(model, rises, tread, refused):
    """D156 (lowflights): whether the climbs' retry (:func:`first_retry`) runs before the transit retry, under
    its own share (``mixed_staircase._transit_retry``): in a staircase of both signs long enough for the
    retries' shares (:func:`~._mixed_budget.share_for`: tzafestas-small at 0.362 m, 27 stairs or more), the
    plain search's refusal ``refused`` names a climb after a climb both below the lowest junction of the
    climb families (:func:`~bipedlab.gaits.mixed_staircase._climb_junctions`, 0.04 m at 0.362 m: the
    low-lean family, D69). Never for climbs drawn from 0.04 m up (``MIXED_REGION`` before D156), nor for a
    biped without a junction (tzafestas-human). The 50-stair flight from 0.03 m at seed 6 (0.034, 0.032,
    0.039, 0.038 m from a descent, refused at step 13) is refused on main with 30 000 new steps too: the
    climbs' retry, run last, reaches step 49 with no searched step left (D83's count, spent by the retries
    before it); run first it plans with 5037 new steps of the 7500."""
    from . import _mixed_budget as MB
    from . import _mixed_transit as MT
    from . import mixed_staircase as ms

    n, j = len(rises), MT._furthest(refused)
    if not 1 <= j < n or all((r > 0.0) == (rises[0] > 0.0) for r in rises):
        return False
    if MB.share_for(ms._key(model.name, 0.0, tread)[::2], LOW_TIER, n) is None:
        return False
    junctions = ms._climb_junctions(model.name, tread)
    return bool(junctions) and all(0.0 < rises[i] < junctions[0] for i in (j - 1, j))


def first_retry(model, rises, tread, refused):
    """:func:`mixed_retry` run first, before the transit retry (``mixed_staircase._transit_retry``: at a climb
    across the junction, :func:`across_junction`, D114; in the low family, :func:`low_run`, D156), the
    searched tier's counts of its searches (D83's ``_mixed_transit.MAX_SEARCHES``) afresh, as each transit
    search's. D156 (lowflights): run first it started from what the plan before it in the process had left
    them at, so its plan depended on that plan (the flight from 0.03 m at seed 2 planned with the counts at
    none, 1958 new steps, and was refused, at the budget, with them at the most, 16); afresh, each plan is the
    one planned in a fresh process (the walks of both signs from 0.02 m at seeds 2 and 8 as D114 measured
    them, 2217 and 3015 new steps). Since D163 every plan starts with the counts afresh and nothing before
    this retry uses the searched tier, so the reset here changes nothing; it is kept so that the retry does
    not depend on what runs before it. Its plan, or ``refused``."""
    from . import _mixed_transit as MT

    MT.put_search_counts((0, {}))
    return mixed_retry(model, rises, tread, refused)


def _stopped_tries(model, rises, tread):
    """The junctions (``_mixed_search``'s ``junction``: False, "inside") the stopped search
    (:func:`_stopped_plan`) runs with: False where stopping on the 0.04 m junction changes the design
    rises, "inside" where the junction's branch row changes the designs; none where a design rise has no
    design."""
    from . import mixed_staircase as ms
    from . import stair_designs as sd

    junctions = ms._junctions(model.name, tread)
    stopped = ms._design_rises(rises, tuple(sorted(junctions + ms._climb_junctions(model.name, tread))))
    try:
        plain = [sd.stair_design(model.name, r, tread, bands=False) for r in stopped]
    except ValueError:  # a design rise without a design: refused as it was
        return []
    tries = []
    if stopped != ms._design_rises(rises, junctions):  # else the searches before searched these
        tries.append(False)
    if ms._junction_designs(model.name, tread, stopped, plain, inside=True) != plain:
        tries.append("inside")
    return tries


def _stopped_plan(model, rises, tread, refusal):
    """The climbs' last retry (D82's addendum (lowjunction)): the design rises stopped for a step on the
    junction of the climb families (0.04 m, :func:`~bipedlab.gaits.mixed_staircase._climb_junctions`) as the
    descents' are (D73), with each step's own design, then with the junction's branch row where the step
    arrives on it from inside the interval or a step beside it crosses it (``_junction_designs``,
    ``inside``). Only where it changes the design rises or the designs (:func:`_stopped_tries`); raises
    ``refusal`` (the search's before it) if none plans, so a refusal reads as it did."""
    from . import mixed_staircase as ms

    for junction in _stopped_tries(model, rises, tread):
        try:
            return ms._mixed_search(model, rises, tread, junction, paced=True, stop=True)
        except ms._FAILURES:
            continue
    raise refusal


#: The paced tier also runs where every clean candidate lands more than this (m) from its foothold: a low
#: climb walks 0.11-0.12 m from its riser (the foothold is 0.162 m), drifted further back it trips later.
PACED_OFF = 0.05


def paced_wanted(rises, tread, k, good, tiers, ctx):
    """Whether the plan's search tries the paced tier for step k - 1: a climb after a climb, where no
    candidate is clean or every clean one lands more than :data:`PACED_OFF` from its foothold (k treads
    from the start), or where the backtracking asks for its spare tiers (``tiers``) and it is one."""
    if k < 2 or ctx is None or not (rises[k - 1] > 0.0 and rises[k - 2] > 0.0):
        return False
    if tiers is not None:
        return "paced" in tiers
    return not good or min(abs(float(t[1].impacts[0].foot[0]) - k * tread) for t in good) > PACED_OFF


#: A climb after a climb that rises at least this much (m) above the one before is a **high riser** (D142
#: (highriser)): from the low stair the biped arrives slow, its stance foot short on its tread, and the
#: design's step trips on the riser ahead (:func:`high_riser_climbs`).
HIGH_RISER = 0.05
#: The high riser's step times (factors of its design's) and its fall's delays (fractions of the step
#: time) :func:`high_riser_climbs` tries, slower and later than the paced tier's (:data:`CLIMB_PACES`,
#: :data:`CLIMB_SHIFTS`): measured at seed 7's 0.037 -> 0.098 m (D142), the design's step and the paced
#: grid trip on the riser from each of the 27 states the searches gave it; at the stride to the foothold
#: slowed by 1.3 with the fall 0.1-0.2 of the step later, every one of the 27 lands clean.
HIGH_PACES = (1.3, 1.5, 1.15)
HIGH_SHIFTS = (0.2, 0.3, 0.1, 0.0)


def high_riser(rises, j):
    """Whether step j (onto ``rises[j]``) is a high riser: a climb after a climb, :data:`HIGH_RISER` or more
    above it."""
    return 1 <= j < len(rises) and rises[j - 1] > 0.0 and rises[j] - rises[j - 1] >= HIGH_RISER - 1e-9


def high_riser_climbs(model, rise, tread, design, th, dth, stride):
    """A high riser's climb (:func:`high_riser`) onto ``rise`` re-anchored at ``th, dth`` with its
    own rise's shape and its design's (where the design rise is slewed towards it): the touchdown posture
    at ``stride`` (m: from the stance foot to the foothold, one tread on from it), its step time scaled
    by each of :data:`HIGH_PACES` and its fall (``descent``) delayed by each of :data:`HIGH_SHIFTS`, the
    steady step tables, in that order (shape outer, then pace). Also the climb after a high riser's: its
    landing is as slow and as short.

    Why (D142 (highriser)): after a low stair (0.037 m at seed 7's step 40) the stance foot lands 5-16 cm
    short of its foothold and the body moves on slowly, so the design's fall (Tzafestas et al. 1996 §4.3
    (iii): the foot comes down moving back) begins while the swing foot is still above the riser's face,
    and the foot meets the riser 1-4 cm below its nose. A slower step with a later fall lets the hip carry
    the foot past the nose before it falls; the stride to the foothold, not one tread, puts the touchdown
    posture on the tread. A combination with no touchdown posture is skipped."""
    from .stair_designs import model_options, stair_design
    from .tzafestas import STAIR_DESIGN, stair_gait

    shapes = [stair_design(model.name, rise, tread, bands=False)]  # the riser's own (its cycle clears it)
    if dict(design) != shapes[0]:
        shapes.append(dict(design))
    out = []
    for shape in shapes:
        opts = {**model_options(model.name), **shape}
        opts.pop("reach", None)  # the stride is to the foothold itself
        d0, d1 = opts.get("descent", STAIR_DESIGN["descent"])
        for pace, shift in itertools.product(HIGH_PACES, HIGH_SHIFTS):
            moved = {**opts, "step_time": opts.get("step_time", STAIR_DESIGN["step_time"]) * pace,
                     "descent": (d0 + shift, d1 + shift)}  # fmt: skip
            try:
                out.append(stair_gait(model, rise, tread=stride, post_impact=(th, dth),
                                      **moved).reference.tables[1])  # fmt: skip
            except ValueError:  # no posture at that stride, or a fall outside the step
                continue
    return out
