"""A change of sign searched over two steps at once: the transition and the step after it (D91 (lowcross)).

A mixed plan (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`) designs each step for the
state the step before leaves, one step at a time: the searched tier of :mod:`._mixed_transit` (D83)
designs a transition step (:func:`~bipedlab.gaits.tzafestas.transit_step`, climb -> descent;
:func:`~bipedlab.gaits.tzafestas.climb_transit_step`, descent -> climb) for the state it starts from and
scores it by that step alone. Onto a deep descent (-0.06, -0.07 m) after a low or a 0.07 m climb the
transitions it finds land clean, but every one leaves the biped in a state from which the descent after
it lands with an inadmissible impact (Chevallereau et al. 2004, eq. (20), (23): the trailing foot does
not lift) or slips; from a shallow descent onto a 0.11 m climb, the second climb trips. The step that
was scored alone is right, the state it leaves is not: what the transition must be chosen for is the
pair.

The **cross tier** (:func:`cross_tried`) is that search: a Nelder-Mead over the transition step's
parameters (the searched tier's, :func:`~bipedlab.gaits._mixed_transit._parametrised`) whose objective
is the worse of the transition's score (:func:`~bipedlab.gaits._mixed_transit.step_score`) and the best
score of the step after it among a few candidates re-anchored at the state the transition leaves
(:func:`next_tables`: the plan's own candidates for that step and the same design re-timed,
:data:`NEXT_PACES`). The tier returns the transitions whose pair is clean, best first, and keeps the
next steps that made them so (:data:`_KEPT`), which it returns as the next step's candidates where the
plan asks it there (the plan checks each as its own candidates, and the whole plan's walk checks all).

Where the pair search ends with no clean pair onto a descent, the descent after the transition is searched
in turn for the states the best transitions leave (:func:`next_searched`, D100 (cross2)): the pair search
varies the transition and tries fixed next steps; from the states 0.01 m climbs onto -0.06/-0.07 m leave,
none of those is clean, a held descent designed for the state is.

Only in the plan's last retry (:func:`retry`), after the search, the junction retry, the second search
of :mod:`._mixed_transit` and the deep retry have all refused: every plan that walked before is unchanged
bit for bit. Every simulation goes through the plan's ``step`` closure (counted in its ``sims``).
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ._mixed_transit import LOG_LENGTH

#: The tier's name in the plan's ``tiers_order`` (tried after every other one).
TIER = "cross"
#: The joint search's budget: pair evaluations of one search (each one transition and up to
#: ``len(next_tables)`` next steps simulated, ~5-8 steps), the starts it takes (the posed transitions
#: scoring best alone), and the most searches one retry runs (in all, and at one step).
CROSS_EVALS, CROSS_STARTS, MAX_CROSS, MAX_STEP_CROSS = 150, 6, 6, 2
#: The search stops at a clean pair whose worse score reaches this.
CROSS_ENOUGH = 0.05
#: The paces (times the step time) of the next step's design re-anchored at the transition's state, beside
#: the plan's own candidates: after a transition the biped arrives slower or faster than the design's cycle.
NEXT_PACES = (0.9, 1.1, 1.2, 1.35)
_searches = [0]
#: And every tabulated descent design's shape re-anchored there at these paces (a descent after it).
NEXT_SHAPE_PACES = (1.0, 1.2, 1.4)
#: The transitions scored as pairs before the simplex: the best-scoring alone of the searched tier's starts.
PAIR_STARTS = 60
_step_searches: dict = {}
#: (step, the next step's start state rounded) -> the next-step tables that made a kept pair clean.
_KEPT: dict = {}
#: The ids of the step tables the tier returned for a clean pair (their plan ranks them alone, first).
_PAIRED: set = set()
#: The changes of sign the retry's search designs with the tier (:func:`retry`).
_AT: set = set()
#: (rises, "planned" or "refused", CPU seconds) of the latest LOG_LENGTH retries (for the benchmarks).
CROSSED: deque = deque(maxlen=LOG_LENGTH)
#: (step, pair evaluations, the best pair score, clean pairs found) of each joint search (for the benchmarks).
SEARCHED: deque = deque(maxlen=LOG_LENGTH)


def _key(j, th, dth):
    return (j, tuple(np.round(np.asarray(th, float), 9)), tuple(np.round(np.asarray(dth, float), 9)))


def paired(t, ids=None):
    """Whether the plan's candidate ``t`` ((table, result, margin)) is one the tier found in a clean pair
    (or the step after it that made the pair clean). ``ids``: a pair tier's own ids (default this tier's,
    :data:`_PAIRED`; the jump tier's, :mod:`._mixed_jump`, D99)."""
    return id(t[0]) in (_PAIRED if ids is None else ids)


def wanted(j, at=None):
    """Whether the retry's search designs step j with the tier even where it has clean candidates: a change
    of sign the retry aims at (``at``, default :data:`_AT`; a pair tier's own aims), or the step after one
    (where the kept next steps come in)."""
    at = _AT if at is None else at
    return j in at or j - 1 in at


def _simplex_search(objective, starts, evals, enough):
    """The Nelder-Mead of a pair search (this tier's and the jump tier's, :mod:`._mixed_jump`): from each
    of ``starts`` in turn (the initial simplex :func:`~bipedlab.gaits._mixed_transit._simplex`), minimising
    ``objective`` (minus the pair score) within ``evals`` evaluations in all (a start with 10 or fewer left
    is not run), stopped where ``enough()`` holds after an evaluation. Returns the objective's values, one
    per evaluation (none where ``enough()`` already holds)."""
    from scipy.optimize import minimize

    from . import _mixed_transit as MT

    seen = []
    if enough():
        return seen

    class _Enough(Exception):
        pass

    def counted(x):
        seen.append(objective(x))
        if enough():
            raise _Enough  # a clean pair good enough: the simplex stops here
        return seen[-1]

    for x0 in starts:
        left = evals - len(seen)
        if left <= 10:
            break
        x0 = np.asarray(x0, float)
        try:
            minimize(counted, x0, method="Nelder-Mead",
                     options=dict(maxfev=left, initial_simplex=MT._simplex(x0), xatol=1e-4,
                                  fatol=1e-4))  # fmt: skip
        except _Enough:
            break
    return seen


def _keep(model, j, found, kept, ids):
    """The steps j of the four best clean pairs of ``found`` ((pair score, tried step, [next table])), best
    first; each one's next tables kept in ``kept`` under the state it leaves (:func:`_key` of step j + 1) and
    its table's id added to ``ids`` (a pair tier's :data:`_KEPT` and :data:`_PAIRED`)."""
    out = []
    for _, t, nexts in sorted(found, key=lambda f: -f[0])[:4]:
        imp = t[1].impacts[0]
        th2, dth2 = model.relabel(imp.theta, imp.dtheta_plus)
        kept[_key(j + 1, th2, dth2)] = nexts
        ids.add(id(t[0]))
        out.append(t)
    return out


def is_change(rises, j):
    """Whether step j changes the staircase's sign (the steps the tier designs)."""
    return j >= 1 and (rises[j] > 0.0) != (rises[j - 1] > 0.0)


def next_tables(model, rises, tread, designs, j, r, state):
    """Step j's candidates from the impact that ends ``r`` (step j - 1 from ``state``): (its start
    state, tables): the plan's own (:func:`~bipedlab.gaits.mixed_staircase._step_candidates`) and the
    design's step re-timed by :data:`NEXT_PACES`."""
    from . import mixed_staircase as MS
    from .stair_designs import model_options
    from .tzafestas import STAIR_DESIGN, descent_step, stair_gait

    nxt, tables, _, _, _ = MS._step_candidates(model, rises, tread, designs, j, r, state)
    th, dth = nxt.theta, nxt.dtheta
    opts = dict(designs[j])
    for pace in NEXT_PACES:
        try:
            if rises[j] < 0.0:
                tables.append(descent_step(model, rises[j], th, dth, tread=tread,
                                           **{**opts, "step_time": opts["step_time"] * pace}))  # fmt: skip
            else:
                o = {**model_options(model.name), **opts}
                reach = o.pop("reach", 0.0)
                o["step_time"] = o.get("step_time", STAIR_DESIGN["step_time"]) * pace
                tables.append(stair_gait(model, rises[j], tread=tread + reach, post_impact=(th, dth),
                                         **o).reference.tables[1])  # fmt: skip
        except MS._FAILURES:  # no posture with that timing from this state
            continue
    if rises[j] < 0.0:  # a descent: every tabulated design's shape too (a shallow one's straight stance
        from . import _mixed_transit as MT  # lands the deep stair after a transition, D91)
        from . import stair_designs as SD

        for row in MT._descent_rows(model, tread, SD):  # every design's shape at three paces
            shape = {k: v for k, v in row.items() if k != SD.DESCENT_PUSH}
            for pace in NEXT_SHAPE_PACES:
                try:
                    tables.append(descent_step(model, rises[j], th, dth, tread=tread,
                                               **{**shape, "step_time": shape["step_time"] * pace}))
                except MS._FAILURES:
                    continue
    return nxt, tables


def scored_next(model, rises, tread, j, tables, nxt, try_next, enough, good):
    """The best :func:`~bipedlab.gaits._mixed_transit.step_score` of step j + 1's candidate ``tables``, each
    simulated from ``nxt`` by ``try_next`` (-3.0 where none simulates); the clean ones appended to ``good``
    as (score, table), stopping at the first whose score reaches ``enough`` (the rest are not needed). The
    pair score of the cross and jump tiers (:mod:`._mixed_jump`)."""
    from . import _mixed_transit as MT

    best = -3.0
    for table in tables:
        r2, m2 = try_next(table, nxt)
        if r2 is None:
            continue
        s2 = MT.step_score(model, r2, rises, tread, j + 2)
        best = max(best, s2)
        if s2 > 0.0 and m2 is not None:  # m2: the plan's step() margin, None unless clean
            good.append((s2, table))
            if s2 >= enough:
                break
    return best


def cross_tried(model, rises, tread, designs, j, th, dth, arrival, state, try_table, try_next):
    """Step j (a change of sign) searched with the step after it, from its post-impact state ``th, dth``
    (``state``: its InitialState): the tried transitions as ``try_table(table)`` returns them ((table,
    result, margin or None)), those whose pair is clean first. ``try_next(table, state)``: step j + 1
    simulated, (result, margin or None). Also the step after a change of sign (j - 1 one): the next
    steps kept by the search before (:data:`_KEPT`) that start at ``th, dth``."""
    from . import _mixed_transit as MT
    from . import stair_designs as SD

    kept = _KEPT.get(_key(j, th, dth))
    if kept:  # the step after a transition the tier chose: the next steps that made its pair clean
        _PAIRED.update(id(table) for table in kept)
        return [t for t in (try_table(table) for table in kept) if t[1] is not None]
    if not is_change(rises, j) or j + 1 >= len(rises) or j not in _AT:
        return []
    if _searches[0] >= MAX_CROSS or _step_searches.get(j, 0) >= MAX_STEP_CROSS:
        return []
    _searches[0] += 1
    _step_searches[j] = _step_searches.get(j, 0) + 1
    kind = "transit" if rises[j] < 0.0 else "climb"
    build, starts = MT._parametrised(model, rises, tread, designs, j, th, dth, kind, SD)
    found = []

    def alone(x):
        try:
            table = build(x)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return None, -10.0
        t = try_table(table)
        if t[1] is None:
            return None, -10.0
        return t, MT.step_score(model, t[1], rises, tread, j + 1)

    near = []  # (pair score, transition, the next step's start state) of the transitions clean alone (D100)

    def pair(x):
        t, s = alone(x)
        if t is None or s <= 0.0 or t[2] is None:  # the transition itself not clean: below every clean one
            return s - 3.0 if s <= 0.0 else -3.0
        try:
            nxt, tables = next_tables(model, rises, tread, designs, j + 1, t[1], state)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return -3.0
        s_alone, good = s, []
        s = min(s, scored_next(model, rises, tread, j, tables, nxt, try_next, CROSS_ENOUGH, good))
        near.append((s, s_alone, t, nxt))
        if good:
            good.sort(key=lambda g: -g[0])
            found.append((s, t, [g[1] for g in good]))
        return s

    single = sorted(((alone(x)[1], i) for i, x in enumerate(starts)), reverse=True)
    if not single or single[0][0] <= 0.0:  # no start's transition clean alone: no pair to search from
        SEARCHED.append((j, 0, -10.0, 0, -10.0))
        return []
    scored = sorted(((pair(starts[i]), i) for _, i in single[:PAIR_STARTS]), reverse=True)
    scored = [(v, starts[i]) for v, i in scored]
    opening = scored[0][0] if scored else -10.0  # the best start's pair score
    if found and max(f[0] for f in found) >= CROSS_ENOUGH or opening <= -3.0:
        # a start's pair is good enough, or no start's transition is clean (the pair's search starts from
        # a clean transition: the transition alone was searched by the second search's searched tier)
        scored = []
    # the objective's values, one per pair evaluation of the simplex
    _seen = _simplex_search(lambda x: -pair(x), [x0 for _, x0 in scored[:CROSS_STARTS]], CROSS_EVALS,
                            lambda: found and max(f[0] for f in found) >= CROSS_ENOUGH)  # fmt: skip
    best = max([-10.0] + [-o for o in _seen])
    SEARCHED.append((j, len(_seen), best, len(found), opening))
    if not found and rises[j] < 0.0 and rises[j + 1] < 0.0:  # D100 (cross2): no clean pair; the descent
        found += next_searched(model, rises, tread, designs, j, near, try_next)  # after it searched instead
    return _keep(model, j, found, _KEPT, _PAIRED)


#: D100 (cross2): where the pair search finds no clean pair onto a descent, the descent after the transition
#: is searched for the state each of the best transitions leaves (their number), a Nelder-Mead over the held
#: descent step's own parameters (:data:`~bipedlab.gaits._mixed_deep.DEEP_NAMES`) of at most
#: :data:`NEXT_EVALS` simulated steps each, from the best :data:`NEXT_STARTS` of every tabulated design's
#: shape at three paces.
NEXT_SEARCHED, NEXT_EVALS, NEXT_STARTS = 3, 100, 2
#: (step, transitions searched after, clean next steps found, the best next score) of each such search.
NEXT_FOUND: deque = deque(maxlen=LOG_LENGTH)


def next_searched(model, rises, tread, designs, j, near, try_next):
    """The clean pairs ((pair score, transition, [next table])) found by searching step j + 1 (a descent
    after the transition j) for the state each of the :data:`NEXT_SEARCHED` best transitions of ``near``
    ((pair score, alone score, transition, next start state)) leaves; each try is ``try_next`` (the plan's
    ``step`` closure) and scored by :func:`~bipedlab.gaits._mixed_transit.step_score`."""
    from scipy.optimize import minimize

    from . import _mixed_transit as MT
    from . import stair_designs as SD

    out, best = [], -10.0
    searched = 0  # the transitions searched after (each of near's is its own: pair() builds it afresh)
    for _, s_alone, t, nxt in sorted(near, key=lambda n: -n[0]):
        if searched >= NEXT_SEARCHED:
            break
        searched += 1
        th, dth = nxt.theta, nxt.dtheta
        build, starts = MT._parametrised(model, rises, tread, designs, j + 1, th, dth, "descent", SD)
        clean = []

        def score(x, nxt=nxt, build=build, clean=clean):
            try:
                table = build(x)
            except (ValueError, ArithmeticError, np.linalg.LinAlgError):
                return -10.0
            r2, m2 = try_next(table, nxt)
            if r2 is None:
                return -10.0
            s2 = MT.step_score(model, r2, rises, tread, j + 2)
            if s2 > 0.0 and m2 is not None:
                clean.append((s2, table))
            return s2

        scored = sorted(((score(x), i) for i, x in enumerate(starts)), reverse=True)
        evals = [0]

        class _Clean(Exception):
            pass

        def objective(x, evals=evals, clean=clean):
            evals[0] += 1
            v = score(x)
            if clean:
                raise _Clean
            return -v

        for v, i in scored[:NEXT_STARTS]:
            best = max(best, v)
            if clean or NEXT_EVALS - evals[0] <= 10:
                break
            x0 = np.asarray(starts[i], float)
            simplex = MT._simplex(x0)
            try:
                minimize(objective, x0, method="Nelder-Mead",
                         options=dict(maxfev=NEXT_EVALS - evals[0], initial_simplex=simplex, xatol=1e-4,
                                      fatol=1e-4))  # fmt: skip
            except _Clean:
                break
        if clean:
            clean.sort(key=lambda c: -c[0])
            best = max(best, clean[0][0])
            out.append((min(s_alone, clean[0][0]), t, [c[1] for c in clean]))
    NEXT_FOUND.append((j, searched, len(out), best))
    return out


def retry(model, rises, tread, refused):
    """The plan searched once more with the cross tier after every other one (and the second search's
    posed and searched tiers from step 1): the last retry of a staircase of both signs that every search
    before refused. Raises ``refused`` (the first search's refusal, unchanged) where it too is refused."""
    import time

    from ..planning.planner import PlanRefused
    from . import _mixed_transit as MT
    from . import mixed_staircase as MS

    if not any(is_change(rises, j) for j in range(len(rises) - 1)):
        raise refused
    cpu = time.process_time()
    # where D83's retry got furthest (it hands its furthest refusal on with the first one it raises)
    furthest = MT._furthest(getattr(refused, "furthest_refusal", refused))
    tried = set()
    for _ in range(RETRIES):
        at = aims(rises, furthest)
        if not at and furthest >= 0:  # D114 (lowmix2): no change of sign just before the furthest refusal
            at = aims(rises, MT._furthest(refused))  # (a climbing run after it): those before the first's
        if not at or at in tried:
            break
        tried.add(at)
        _AT.clear()
        _AT.update(at)
        _searches[0] = 0
        _step_searches.clear()
        try:
            plan = MS._mixed_search(model, rises, tread, False, posed=1, cross=True)
        except PlanRefused as again:
            f = MT._furthest(again)
            furthest = f if f > furthest else -1  # no further: the next aim would be the same
            continue
        finally:
            _KEPT.clear()
            _PAIRED.clear()
            _AT.clear()
        CROSSED.append((rises, "planned", time.process_time() - cpu))
        return plan
    CROSSED.append((rises, "refused", time.process_time() - cpu))
    raise refused from None


#: The most searches one retry runs (each aimed at the changes of sign before the furthest refusal so far).
RETRIES = 2
#: How many steps before the refused step a change of sign the retry aims at may be.
AIM_BEFORE = 2


def aims(rises, furthest):
    """The changes of sign (steps) a retry's search designs with the tier: those at most
    :data:`AIM_BEFORE` steps before the step ``furthest`` that a refusal names (frozenset; empty where
    none, or where ``furthest`` is -1)."""
    if furthest < 0:
        return frozenset()
    return frozenset(j for j in range(max(1, furthest - AIM_BEFORE), min(furthest, len(rises) - 2) + 1)
                     if is_change(rises, j))
