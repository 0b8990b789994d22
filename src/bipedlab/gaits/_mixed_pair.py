"""Two descents of a mixed staircase searched jointly: the deep stair's step chosen for the step after it.

A uniform random descent over the small biped's range (-0.07 ... -0.01 m, tread 0.362 m) that the deep
retry (:mod:`._mixed_deep`, docs/decisions.md D81 (mixdeep)) refuses is refused at a step ``k`` that no
candidate leaves clean from any of the clean candidates of step ``k - 1``: after a deep stair, a jump of
3 cm or more *up* (-0.065 then -0.03 m) slips 30-45 ms after the impact whatever step ``k`` is searched
for the post-impact state, because step ``k - 1`` arrives on the deep stair too fast. Each of step
``k - 1``'s candidates was chosen for itself (and, in the deep tier, for the next rise's own design and a
few draws). This module searches step ``k - 1`` *jointly* with step ``k``: each drawn held descent step
``k - 1`` (the deep tier's parameters, :data:`~._mixed_deep.DEEP_NAMES`, the actual rise's touchdown
posture, torso vertical, Tzafestas et al. 1996 §4.3 (ii)) is simulated from its state on the nominal model
and, where clean, step ``k`` is drawn from where it lands (:data:`PAIR_NEXT` draws); a step ``k - 1`` is
kept only where some step ``k`` after it is clean, and the clean step ``k`` is remembered for the state it
starts from (:class:`Pairs`), so that the plan's search, going on, tries it first. Clean means what it
means for every candidate of the plan: the impact admissible (Chevallereau et al. 2004 eq. (20), (23)), no
contact event, the foot on its tread and clear of every edge.

Used only in a retry of a plan that the deep retry refuses (:func:`~.mixed_staircase._mixed_plan`), where
a step has no clean candidate from the candidate of the step before in use; every plan made without it is
unchanged bit for bit. Since D122 (uniformedge) also inside the deep retry of a staircase of descents only,
from where its furthest step stalls (:func:`joins`, :func:`stalled`): the plans that retry found before
the stall are unchanged, a staircase with a climb keeps the deep retry as it was. Since D129 (hundred), in
a staircase of descents longer than 50 stairs, the joint retry resumes from the deep retry's frames where
a whole-plan walk sent that retry back (:func:`resumes`), not from step 1.
"""

from __future__ import annotations

import weakref
from contextlib import contextmanager

import numpy as np

from ._mixed_deep import _FAILURES, _rows, drawn

#: How many draws of step k - 1 the joint search simulates, how many of the clean ones (the slowest
#: arrivals on the deep stair first) it searches step k after, and how many draws of step k after each.
PAIR_DRAWS, PAIR_TRY, PAIR_NEXT = 60, 6, 16
#: The joint search stops at this many clean pairs (the backtracking's alternatives).
PAIR_ENOUGH = 2
#: The local draws about a tabulated row: each parameter scaled by 1 + this times a standard normal draw,
#: the step time by a uniform draw of :data:`PAIR_PACES` (slower than the table's: the deep stair's step
#: must land slowly enough for the jump after it, D81).
PAIR_SPREAD, PAIR_PACES = 0.15, (0.8, 2.2)


def pair_options(j, rises, model_name="tzafestas-small", tread=0.362, salt=0, n=PAIR_DRAWS):
    """``n`` parameter sets of the held descent step ``j`` of ``rises``, seeded by the step, its rise and
    the next (and ``salt``: step k - 1's and step k's draws differ): alternately about a tabulated row and
    uniform in the deep tier's box (:data:`~._mixed_deep.DEEP_LO` ... :data:`~._mixed_deep.DEEP_HI`)."""
    nxt = rises[j + 1] if j + 1 < len(rises) else 0.0
    seed = (salt, j, int(round(abs(rises[j]) * 1e4)), int(round(abs(nxt) * 1e4)))
    rng = np.random.default_rng(seed)
    rows = _rows(model_name, tread)
    for i in range(n):
        yield drawn(rng, rows, i, PAIR_SPREAD, PAIR_PACES)  # as the deep tier draws, about its own spread


#: The paces (times its step time) of step k's own design tried first after each step k - 1.
OWN_PACES = (1.0, 1.2, 1.4)


def _own(model_name, rise, tread):
    """Step k's own design (its rise's, the table's family, the starting step's push left out) at
    :data:`OWN_PACES`: the shapes step k's own candidates start from, before the draws."""
    from .stair_designs import DESCENT_PUSH, stair_design

    try:
        o = {k: v for k, v in stair_design(model_name, rise, tread, branches=False).items()
             if k != DESCENT_PUSH}
    except ValueError:  # no design at this rise
        return []
    return [{**o, "step_time": o["step_time"] * p} for p in OWN_PACES]


def _key(state):
    """What a remembered step is keyed by: the state it starts from, exactly (the plan's simulations are
    deterministic: the same candidate from the same state lands in the same state, to the bit)."""
    th, dth = np.asarray(state.theta, float), np.asarray(state.dtheta, float)
    return int(state.stance), th.tobytes(), dth.tobytes()


class Pairs:
    """The steps k the joint search found clean, by the state each starts from, and the frames (step k - 1,
    its state) already searched (each once)."""

    def __init__(self):
        self.next, self.searched = {}, set()

    def remembered(self, state):
        """The clean steps (tables) the joint search found from ``state``: tried first there."""
        return list(self.next.get(_key(state), ()))


def wanted(rises, j):
    """Whether step j (a descent after a descent, onto a descent) is searched jointly with step j + 1."""
    return 1 < j + 1 < len(rises) and rises[j] < 0.0 and rises[j - 1] < 0.0 and rises[j + 1] < 0.0


def pair_tried(model, rises, tread, j, state, try_table, try_next, pairs):
    """Step j searched jointly with step j + 1 from step j's start ``state`` (an InitialState):
    ``try_table(table)`` simulates step j ((table, result, margin or None)), ``try_next(table, state)``
    step j + 1 ((result, margin or None)). Returns the clean pairs' steps j as (table, result, margin)
    (margin: the worse of the pair's), best first; each one's clean step j + 1 is remembered in ``pairs``
    for the state it starts from."""
    from ..sim.simulate import InitialState
    from .tzafestas import descent_step

    key = (j, _key(state))
    if key in pairs.searched:
        return []
    pairs.searched.add(key)
    th0, dth0 = state.theta, state.dtheta  # relabelled already: stance leg first (the plan's states)
    landed = []  # step j's clean draws
    for opts in pair_options(j, rises, model.name, tread):
        try:
            table = descent_step(model, rises[j], th0, dth0, tread=tread, **opts)
        except _FAILURES:  # no held touchdown posture with these knees at this rise
            continue
        t = try_table(table)
        if t[2] is not None:
            landed.append(t)
    # the slowest arrivals on the stair first: a fast one leaves no clean step after it (D81, D90)
    landed.sort(key=lambda t: float(t[1].impacts[0].dtheta_minus[0]))
    out = []
    # the next step's options do not depend on the landing: made once (its own design, then the draws)
    nexts = [*_own(model.name, rises[j + 1], tread), *pair_options(j + 1, rises, model.name, tread, salt=1,
                                                                  n=PAIR_NEXT)]
    for t in landed[:PAIR_TRY]:
        imp = t[1].impacts[0]
        th, dth = model.relabel(imp.theta, imp.dtheta_plus)
        nxt = InitialState(np.asarray(th), np.asarray(dth), 1 - state.stance, tuple(imp.foot))
        for opts2 in nexts:
            try:
                table2 = descent_step(model, rises[j + 1], th, dth, tread=tread, **opts2)
            except _FAILURES:
                continue
            m2 = try_next(table2, nxt)[1]
            if m2 is not None:
                pairs.next.setdefault(_key(nxt), []).append(table2)
                out.append((t[0], t[1], min(t[2], m2)))
                break
        if len(out) >= PAIR_ENOUGH:
            break
    return sorted(out, key=lambda t: -t[2])


def splice(frame, model, rises, tread, j, step, pairs):
    """Where step j + 1 has no clean candidate from step j's candidate in use: step j (``frame``: the
    plan's [its start state, its clean candidates best first, the one in use, ...]) searched jointly
    with step j + 1 (:func:`pair_tried`; ``step(table, state, count)``: the plan's counted simulation of
    step count - 1), its clean pairs put next in line."""
    if not wanted(rises, j):
        return
    st, good, i = frame[0], frame[1], frame[2]
    new = pair_tried(model, rises, tread, j, st, lambda t: (t, *step(t, st, j + 1)),
                     lambda t, s: step(t, s, j + 2), pairs)
    frame[1] = good[:i + 1] + new + good[i + 1:]


#: D122 (uniformedge): where the deep retry of a staircase of descents only (:func:`joins`) has simulated
#: this many steps a stair (recalled ones counted, as its own bound counts them) since its furthest step
#: last grew, it splices as the joint search does (:func:`splice`) from there on, in its own frames: the
#: joint retry after it starts the prefix afresh, and under the plan's one budget it ran out where the deep
#: retry had stalled a stair or two short of the end (50 uniform descents to -0.05 m, seed 2: the deep
#: retry refused at step 49 of 50, the joint one at step 47 with the budget spent).
JOIN_STALL = 20
#: Where the deep retry turns joint (model, tread in mm): the small biped's, where it was measured.
#: D147 (tiers): 0.40 m too, with the deep retry there (``WIDE_TIER``'s comment: what was measured). D157
#: (spantiers): strictly between 0.40 and 0.42 m too (a span, ``mixed_staircase.tier_keyed``), as measured.
JOIN_TIER = {("tzafestas-small", 362), ("tzafestas-small", 400), ("tzafestas-small", 400, 420)}


def joins(model_name, rises, tread):
    """Whether the deep retry of ``rises`` turns joint where it stalls (:data:`JOIN_STALL`): a staircase of
    descents only, at a (model, tread) of :data:`JOIN_TIER`; a staircase with a climb keeps the deep
    retry as it was (its plans bit for bit)."""
    from .mixed_staircase import tier_keyed

    return tier_keyed(JOIN_TIER, model_name, tread) and all(r < 0.0 for r in rises)


def stalled(since, n_stairs):
    """Whether ``since`` simulated steps with no step further than before stall a deep retry of
    ``n_stairs`` stairs (:data:`JOIN_STALL` a stair)."""
    return since >= JOIN_STALL * n_stairs


#: D129 (hundred): a staircase of descents only longer than this (stairs) has its joint retry resume from
#: the deep retry's frames where a whole-plan walk sent that retry back (:func:`keep`, :func:`resumed`):
#: from the prefix the walk verified, searched on, instead of searching the prefix afresh. At 100 stairs the
#: afresh search recalls the deep retry's whole path (100 uniform descents to -0.055 m, seed 2: 14 050
#: recalled steps) against its own bound, which counts them (``DEEP_BUDGET`` a stair), and is refused where
#: the walk failed; resumed, it plans with 1056 new steps. Where no walk failed the joint retry searches
#: from step 1 as before (resumed from the deep retry's furthest frames instead, the same staircase's seed 1
#: needed 9719 new steps, not 4868); the 50-stair staircases the retries were sized on (D89, D122) keep the
#: afresh search, so their plans stay bit for bit.
RESUME_STAIRS = 50

#: The deep retry's kept frames, by the plan's budget (:func:`~._mixed_budget.current`): dropped when the
#: plan ends (:func:`kept_for`; the budget itself outlives it as ``_mixed_budget.LAST``, for the counts).
_KEPT: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@contextmanager
def kept_for(budget):
    """The plan of ``budget`` under way: the frames :func:`keep` kept for it are dropped as it ends (its
    candidates' results with them, as the plan's memo is, D105 (memofix))."""
    try:
        yield budget
    finally:
        _KEPT.pop(budget, None)


def resumes(model_name, rises, tread):
    """Whether the joint retry of ``rises`` resumes from the deep retry's frames: a staircase of descents
    only (:func:`joins`) longer than :data:`RESUME_STAIRS`."""
    return len(rises) > RESUME_STAIRS and joins(model_name, rises, tread)


def keep(frames, fail, rises):
    """The deep retry's frames (``frames``: the search's [start state, clean candidates best first, the one
    in use, spare tiers] per step; ``fail``: its furthest failure), kept (by the search, after a whole-plan
    walk failed) at their furthest reach since its last such walk, for the joint retry of the same plan
    (:func:`resumed`). Each frame is copied (the search goes on changing its own); the states and results
    in it are the search's, read only."""
    from . import _mixed_budget

    b = _mixed_budget.current()
    if b is not None:
        _KEPT[b] = (tuple(rises), [list(f) for f in frames], fail)


def resumed(rises):
    """The frames and furthest failure :func:`keep` kept for this plan's ``rises`` (copied again, so a
    resumed search leaves the kept ones as they are), or None: no plan under way or none kept."""
    from . import _mixed_budget

    b = _mixed_budget.current()
    got = _KEPT.get(b) if b is not None else None
    if got is None or got[0] != tuple(rises):
        return None
    return [list(f) for f in got[1]], got[2]
