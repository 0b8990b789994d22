"""A large same-sign jump searched over two steps at once: the jump and the climb after it (D99 (jumpclimb)).

A uniformly random staircase of climbs from 0.01 m
(:func:`~bipedlab.gaits.mixed_staircase.random_staircase`) has jumps of 5-9 cm between neighbouring
rises. The plan (:func:`~bipedlab.gaits.mixed_staircase.mixed_staircase_gait`) designs each step for the
state the step before leaves and scores it by that step alone: after a jump from a low stair onto a high
one (seed 7: 0.011 -> 0.092 m) the jump lands clean, but every candidate of the climb after it slips,
and the paced retry (:mod:`._mixed_climbs`) spends the retries' budget backtracking there. As at a change
of sign (:mod:`._mixed_cross`, D91), the jump must be chosen for the pair.

The **jump tier** (:func:`jump_tried`) is that search at a climb after a climb that is a jump (its rise
differs from the one before by at least :data:`JUMP`) or the step before one (:func:`near_jump`): the
step's candidates (the paced climbs of :mod:`._mixed_climbs`, then the parametrised climb steps of the
searched tier, :func:`~bipedlab.gaits._mixed_transit._parametrised`) simulated in turn, each clean one
scored as a pair as it comes (the worse of its :func:`~bipedlab.gaits._mixed_transit.step_score` and the
best score of the next step's candidates, :func:`~bipedlab.gaits._mixed_cross.next_tables`), at most
:data:`PAIR_STARTS`, then a Nelder-Mead over the parametrised step's parameters from the best pairs where
no pair is good enough. The steps whose pair is clean are the step's only candidates in that search, and
the next steps that made them clean are returned as the next step's candidates (:data:`_KEPT`). Every
simulation goes through the plan's ``step`` closure (counted in its ``sims`` and drawn from the retries'
budget, :mod:`._mixed_budget`).

It runs only in the last retry of a staircase of climbs (:func:`retry`, called by
:func:`~bipedlab.gaits._mixed_climbs.climb_plan` where every search before it refused), aimed at the
climbs near a jump just before the step the refusal names: every plan that walked before is unchanged bit
for bit (docs/decisions.md D99 (jumpclimb)).

**High risers** (D142 (highriser)): a climb 5 cm or more above the climb before it
(:func:`~bipedlab.gaits._mixed_climbs.high_riser`; seed 7's 0.037 -> 0.098 m) trips on its riser from the
slow, short landing the low stair leaves, whatever the tier pairs before it. Where a refusal of one of the
retry's searches (or, where the retries before it left it little of the budget, :data:`HIGH_FIRST`, the
refusal handed to it) names a step from one before a high riser to two after it, the tier also tries the
high riser's own climbs (:func:`~bipedlab.gaits._mixed_climbs.high_riser_climbs`: slower, the fall later,
the touchdown at the stride to the foothold) at it and at the step after it, last of their candidates, and
as the next step's in the pairs before them; the high risers and the steps before them are aimed at, and
those searches' first aims are the widened ones. They run only where D99's searches, run first and as they
were, are refused, or in their place where the retries before left this one less than half the budget and
the handed refusal is near a high riser: a plan D99's searches find otherwise is the one they found.
"""

from __future__ import annotations

from collections import deque
from functools import partial

import numpy as np

from ._mixed_cross import _keep, _key, _simplex_search
from ._mixed_cross import paired as _paired
from ._mixed_cross import wanted as _wanted
from ._mixed_transit import LOG_LENGTH

#: The tier's name in the plan's ``tiers_order`` (tried after every other one).
TIER = "jump"
#: A climb after a climb whose rise differs from the one before by at least this (m) is a jump.
JUMP = 0.02
#: The retry's search's own backtracking bound (simulated steps a stair; the plain search's SIM_BUDGET is
#: 40): the tier's pair searches spend ~100-1000 steps where they run.
JUMP_BUDGET = 100
#: The step's clean candidates paired (half of them of each kind, as they come), the pair evaluations of
#: the simplex, its starts.
PAIR_STARTS, JUMP_EVALS, JUMP_STARTS = 12, 24, 2
#: The pairs whose next climb also gets the paced grid (:func:`~bipedlab.gaits._mixed_climbs.paced_climbs`).
NEXT_PACED = 2
#: The search stops at a clean pair whose worse score reaches this.
JUMP_ENOUGH = 0.05
#: The most searches one retry runs, in all and at one step.
MAX_JUMP, MAX_STEP_JUMP = 12, 2
#: How many steps before the refused step a climb the retry aims at may be (and how many more where a
#: search got no further than the one before it); the searches a retry runs.
AIM_BEFORE, AIM_WIDER, RETRIES = 2, 2, 6
#: D142 (highriser): a refused search's high risers are those from the step before the one it was refused at
#: to this many steps after it (:data:`_HIGH`).
HIGH_AFTER = 2
#: (model, tread in mm) whose jump retry takes the high risers near the refusal handed to it from its first
#: search on, its aims widened at once, where the searches before it left it less than HIGH_FIRST_LEFT of
#: the budget (D142; :func:`_high_first`): tzafestas-small's seed 7 from 0.01 m (30 % left) plans under the
#: default budget so (7004 new steps of the 7500; from a refused search on only, it needs 8878). Each plan
#: the retry found before has more left (seed 8 from 0.01 m 65 %, seed 2's 100 steps from 0.01 m 75 %: the
#: latter is refused at step 2 with the high risers first; tzafestas-human's seed 5 in 0.02 ... 0.14 m, 73 %,
#: is refused at step 12 so): those plans are unchanged, bit for bit.
HIGH_FIRST, HIGH_FIRST_LEFT = {("tzafestas-small", 362)}, 0.5

_searches = [0]
_step_searches: dict = {}
#: (step, its start state rounded) -> the next-step tables that made a kept pair clean.
_KEPT: dict = {}
#: The ids of the step tables the tier returned for a clean pair.
_PAIRED: set = set()
#: (step, its start state rounded) -> what the tier returned there: a later search of the same retry, which
#: repeats the one before it up to its refusal, takes it as found (no step simulated again).
_DONE: dict = {}
#: The jumps the retry's search designs with the tier.
_AT: set = set()
#: D142 (highriser): the high risers (:func:`~bipedlab.gaits._mixed_climbs.high_riser`) near a step that one
#: of the retry's searches' refusals (or the one handed to it, :data:`HIGH_FIRST`) names (:func:`_near_high`):
#: there and at the step after it the tier also tries the high riser's climbs
#: (:func:`~bipedlab.gaits._mixed_climbs.high_riser_climbs`), last, as the step's candidates and as the next
#: step's in the pair before it. Empty in D99's searches (:func:`retry` runs them first, as they were).
_HIGH: set = set()
#: (rises, "planned" or "refused", CPU seconds) of the latest LOG_LENGTH retries (for the benchmarks).
JUMPED: deque = deque(maxlen=LOG_LENGTH)
#: (step, pair evaluations, best pair score, clean pairs found) of each search (for the benchmarks).
SEARCHED: deque = deque(maxlen=LOG_LENGTH)


def is_jump(rises, j):
    """Whether step j (onto ``rises[j]``) is a climb after a climb that changes the rise by :data:`JUMP`."""
    return (j >= 1 and rises[j] > 0.0 and rises[j - 1] > 0.0
            and abs(rises[j] - rises[j - 1]) >= JUMP - 1e-9)  # fmt: skip


def near_jump(rises, j):
    """Whether the tier designs step j: a climb after a climb that is a jump or the step before one
    (a jump that no candidate lands clean is chosen for by the step before it)."""
    return (j >= 1 and j + 1 < len(rises) and rises[j] > 0.0 and rises[j - 1] > 0.0
            and (is_jump(rises, j) or is_jump(rises, j + 1)))  # fmt: skip


#: Whether the plan's candidate ``t`` ((table, result, margin)) is one the tier found in a clean pair
#: (:func:`~bipedlab.gaits._mixed_cross.paired`, this tier's :data:`_PAIRED`).
paired = partial(_paired, ids=_PAIRED)
#: Whether the retry's search designs step j with the tier even where it has clean candidates (a jump it
#: aims at or the step after one: :func:`~bipedlab.gaits._mixed_cross.wanted`, this tier's :data:`_AT`).
wanted = partial(_wanted, at=_AT)


def flags():
    """The jump retry's search's flags for the budget's repeats (:func:`~bipedlab.gaits._mixed_budget.begin`):
    its aims, and the high risers where it has any (D142), so a search with more of them is not a repeat."""
    return (TIER, tuple(sorted(_AT)), *((("high", tuple(sorted(_HIGH))),) if _HIGH else ()))


def _high_tables(model, rises, tread, designs, j, th, dth, state):
    """Step j's high riser climbs (:func:`~bipedlab.gaits._mixed_climbs.high_riser_climbs`) from ``th, dth``
    (``state``: its InitialState, whose stance foot the stride is measured from), where j is one of
    :data:`_HIGH` or the step after one (the slow, short landing of the high riser's climb leaves the next
    climb the same stride to make up); else none."""
    from . import _mixed_climbs as MC

    if j not in _HIGH and j - 1 not in _HIGH:
        return []
    stride = (j + 1) * tread - float(state.foot[0])  # to the foothold, as the plan's placing (D48)
    try:
        return MC.high_riser_climbs(model, rises[j], tread, designs[j], th, dth, stride)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        return []


def jump_tried(model, rises, tread, designs, j, th, dth, arrival, state, try_table, try_next):
    """Step j (a climb near a jump, :func:`near_jump`) searched with the step after it, from its post-impact
    state ``th, dth`` (``state``: its InitialState): the tried steps as ``try_table(table)`` returns them
    ((table, result, margin or None)): those in clean pairs (best pair first), or, where no candidate is
    clean alone, all that were tried. ``try_next(table,
    state)``: step j + 1 simulated, (result, margin or None). At the step after a jump the tier chose: the
    next steps kept with it (:data:`_KEPT`) that start at ``th, dth``."""
    from . import _mixed_climbs as MC
    from . import _mixed_cross as MX
    from . import _mixed_transit as MT
    from . import stair_designs as SD

    kept = _KEPT.get(_key(j, th, dth))
    before = []
    if kept:  # the step after a jump the tier chose: the next steps that made its pair clean
        _PAIRED.update(id(table) for table in kept)
        before = [t for t in (try_table(table) for table in kept) if t[1] is not None]
    if j not in _AT:  # the aims (:func:`aims`) are climbs near a jump only
        return before
    done = _DONE.get(_key(j, th, dth))
    if done is not None:  # searched from this very state by an earlier search of the retry: its outcome
        return before + done
    if _searches[0] >= MAX_JUMP or _step_searches.get(j, 0) >= MAX_STEP_JUMP:
        return before
    _searches[0] += 1
    _step_searches[j] = _step_searches.get(j, 0) + 1
    build, starts = MT._parametrised(model, rises, tread, designs, j, th, dth, "climb", SD)
    found = []
    paced_left = [NEXT_PACED]

    def scored(t):
        return MT.step_score(model, t[1], rises, tread, j + 1)

    def pair(t, s):
        """The pair score of the tried jump ``t`` (alone: ``s``); a clean pair is kept in ``found``."""
        if t is None or s <= 0.0 or t[2] is None:  # the jump itself not clean: below every clean one
            return s - 3.0 if s <= 0.0 else -3.0
        try:
            nxt, tables = MX.next_tables(model, rises, tread, designs, j + 1, t[1], state)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return -3.0
        good = []
        best = MX.scored_next(model, rises, tread, j, tables, nxt, try_next, JUMP_ENOUGH, good)
        if not good and rises[j + 1] > 0.0 and paced_left[0] > 0:
            # the next climb's own pace and fall searched at the jump's state too (D82's grid: 10 % of pace
            # moves a low climb's landing 5-6 cm), for the first few jumps whose next step is not clean
            paced_left[0] -= 1
            try:
                paced = MC.paced_climbs(model, rises[j + 1], tread, designs[j + 1], nxt.theta, nxt.dtheta)
                again = MX.scored_next(model, rises, tread, j, paced, nxt, try_next, JUMP_ENOUGH, good)
                best = max(best, again)
            except (ValueError, ArithmeticError, np.linalg.LinAlgError):
                pass
        if not good and (j + 1 in _HIGH or j in _HIGH):  # D142: a high riser's climbs next (or after it)
            high = _high_tables(model, rises, tread, designs, j + 1, nxt.theta, nxt.dtheta, nxt)
            best = max(best, MX.scored_next(model, rises, tread, j, high, nxt, try_next, JUMP_ENOUGH, good))
        s = min(s, best)
        if good:
            good.sort(key=lambda g: -g[0])
            found.append((s, t, [g[1] for g in good]))
        return s

    # the jump's candidates, the paced climbs (its own design retimed) then the parametrised steps, each
    # kind's clean ones paired as they come (a clean pair is most often the first or second one tried:
    # the grid is not walked past a pair good enough), at most PAIR_STARTS // 2 pairs of each kind
    try:
        paced = MC.paced_climbs(model, rises[j], tread, designs[j], th, dth)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        paced = []
    tried, pairs = [], []

    def enough():
        return found and max(f[0] for f in found) >= JUMP_ENOUGH

    high = _high_tables(model, rises, tread, designs, j, th, dth, state)  # D142: a high riser's own, last
    for kind in (paced, starts, high):
        n = 0
        for item in kind:
            if enough():
                break
            x = None if kind is not starts else item
            try:
                t = try_table(item if x is None else build(x))
            except (ValueError, ArithmeticError, np.linalg.LinAlgError):
                continue
            if t[1] is None:
                continue
            tried.append(t)
            s = scored(t)
            if s > 0.0 and t[2] is not None and n < PAIR_STARTS // 2:  # (of each kind)
                n += 1
                pairs.append((pair(t, s), x))
    if not pairs:  # no jump clean alone: no pair to search from
        SEARCHED.append((j, 0, -10.0, 0))
        _DONE[_key(j, th, dth)] = tried
        return before + tried

    def objective(x):
        try:
            t = try_table(build(x))
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return 10.0  # no step built: found unchanged, so the search is not yet enough
        return 10.0 if t[1] is None else -pair(t, scored(t))

    x0s = [p[1] for p in sorted((p for p in pairs if p[1] is not None), key=lambda p: -p[0])[:JUMP_STARTS]]
    seen = _simplex_search(objective, x0s, JUMP_EVALS, enough)
    best = max([-10.0] + [p[0] for p in pairs] + [-o for o in seen])
    SEARCHED.append((j, len(pairs) + len(seen), best, len(found)))
    out = _keep(model, j, found, _KEPT, _PAIRED)
    _DONE[_key(j, th, dth)] = out
    return before + out  # also the steps a pair before it kept (a pair of their own)


def aims(rises, furthest, before=None):
    """The climbs near a jump (:func:`near_jump`) at most ``before`` (default :data:`AIM_BEFORE`) steps
    before the step ``furthest`` a refusal names, that step included (frozenset; empty where ``furthest``
    is -1)."""
    if furthest < 0:
        return frozenset()
    before = AIM_BEFORE if before is None else before
    return frozenset(j for j in range(max(1, furthest - before), min(furthest, len(rises) - 2) + 1)
                     if near_jump(rises, j))


def retry(model, rises, tread, refused):
    """The plan of a staircase of climbs searched once more with the jump tier after every other one
    (and the paced climbs' tier, :mod:`._mixed_climbs`), aimed at the climbs near a jump before the furthest
    refusal so far, the aims of each search kept in the next; where a search gets no further, once more
    with the aims :data:`AIM_WIDER` steps further back. Where those searches are refused, they again with
    the high risers near their refusals (D142 (highriser), :data:`_HIGH`); where the retries before it left
    it little of the budget (:func:`_high_first`), with the high risers near the refusal handed to it from
    the first search on instead. The last retry of a staircase of climbs that every search before refused.
    Raises ``refused`` (the refusal of the search before, unchanged) where it too is refused."""
    import time

    from . import _mixed_transit as MT

    if not any(is_jump(rises, j) for j in range(1, len(rises))):
        raise refused
    cpu = time.process_time()
    furthest = MT._furthest(getattr(refused, "furthest_refusal", refused))
    try:
        first = _near_high(rises, furthest) if _high_first(model, tread) else frozenset()
        plan, seen = _searched(model, rises, tread, furthest, first or None)
        if plan is None and not first:  # D142: refused as before: again with the high risers by its refusals,
            high = frozenset().union(*(_near_high(rises, f) for f in seen))
            if high:  # from the handed refusal, afresh (the searches as where little budget is left)
                _clear()
                plan, _ = _searched(model, rises, tread, furthest, high)
        if plan is not None:
            JUMPED.append((rises, "planned", time.process_time() - cpu))
            return plan
    finally:
        _AT.clear()
        _clear()
    JUMPED.append((rises, "refused", time.process_time() - cpu))
    raise refused from None


def _searched(model, rises, tread, furthest, high):
    """The jump retry's searches (:func:`retry`) from the refusal at step ``furthest``: (the plan or None,
    the steps their refusals named, ``furthest`` first). ``high``: None, the searches as D99's (no high
    riser); else the high risers their tier tries (:data:`_HIGH`) from the first search on, those near each
    refusal added, the high risers and the steps before them aimed at, the first search's aims the widened
    ones."""
    from ..planning.planner import PlanRefused
    from . import _mixed_transit as MT
    from . import mixed_staircase as MS

    grow = high is not None
    high = frozenset() if high is None else high
    at, before, widened = frozenset(), AIM_BEFORE, False
    if grow:  # the aims as wide as a search's that got no further (the searches before it stalled there)
        before, widened = AIM_BEFORE + AIM_WIDER, True
    seen = [furthest]
    for _ in range(RETRIES):
        more = aims(rises, furthest, before) | {j for h in high for j in (h - 1, h) if near_jump(rises, j)}
        if not more - at and high <= _HIGH:
            break
        at = at | more
        _AT.clear()
        _AT.update(at)
        _high(high)
        _searches[0] = 0
        _step_searches.clear()
        try:
            return MS._mixed_search(model, rises, tread, False, paced=True, jump=True), seen
        except PlanRefused as again:
            f = MT._furthest(again)
            seen.append(f)
            if grow:
                high = high | _near_high(rises, f)
            if f > furthest:
                furthest, before = f, AIM_BEFORE
            elif not widened:  # no further: the climbs a few steps further back too, once
                furthest, before, widened = f, AIM_BEFORE + AIM_WIDER, True
            elif not high - _HIGH:
                break
    return None, seen


def _high_first(model, tread):
    """Whether the jump retry starting now takes the high risers near the refusal handed to it from its first
    search on (:data:`HIGH_FIRST`): a biped and tread of it, with a budget of which less than
    :data:`HIGH_FIRST_LEFT` is left (none where the plan has no budget)."""
    from . import _mixed_budget as MB
    from . import mixed_staircase as MS

    b = MB.current()
    if MS._key(model.name, 0.0, tread)[::2] not in HIGH_FIRST or b is None or b.limit is None:
        return False
    return b.limit - b.spent < HIGH_FIRST_LEFT * b.limit


def _near_high(rises, f):
    """The high risers (:func:`~bipedlab.gaits._mixed_climbs.high_riser`) from the step before step ``f`` (a
    refusal's) to :data:`HIGH_AFTER` steps after it (frozenset)."""
    from ._mixed_climbs import high_riser

    return frozenset(h for h in range(f - 1, f + HIGH_AFTER + 1) if high_riser(rises, h))


def _high(high):
    """The retry's high risers (:data:`_HIGH`) set to ``high``; what the tier found at a high riser or the
    step before or after one that is new there is forgotten (:data:`_DONE`): its candidates or its
    pairs' next steps grow (D142)."""
    new = set(high) - _HIGH
    for key in [key for key in _DONE if {key[0] - 1, key[0], key[0] + 1} & new]:
        del _DONE[key]
    _HIGH.clear()
    _HIGH.update(high)


def _clear():
    _HIGH.clear()
    _KEPT.clear()
    _PAIRED.clear()
    _DONE.clear()
