"""The changes of sign of a mixed staircase beyond the tabulated transition steps (D83 (mixtransit)).

A mixed plan (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`) that its search refuses is
searched once more with one more tier of candidates, the **posed tier**, tried at a step only where
every earlier tier left it no clean candidate (so every plan that walked before is the one it was,
bit for bit, and a refused staircase costs a second search):

* a climb -> descent transition step (:func:`~bipedlab.gaits.tzafestas.transit_step`) with the
  touchdown posture (``swing_knee``, ``stance_knee``) of *every* tabulated descent design, not only its
  own rise's: onto a descent of 5-7 cm after a climb, the deep designs' bent stance knee (0.65-0.88
  rad) makes the touchdown hard enough that no tabulated transition lands admissibly (the impulse
  leaves the cone, or the swing foot scuffs the nose); landed with a shallow design's straighter
  stance leg on the same deep stair, the same transitions land clean, and the descent after it is a
  descent between different designs, which the plan's wide tier already handles;
* the two descents after a transition step: every tabulated descent design's shape at a wider range
  of paces (:data:`POSED_PACES`), the transition leaving the biped slower or faster than any design's
  cycle;
* a descent -> climb transition step (:func:`~bipedlab.gaits.tzafestas.climb_transit_step`) and the
  climb after it with the touchdown posture (``lean``, ``torso_lean``, ``reach``) of every tabulated
  climb design; onto a high climb also the high transitions (:data:`HIGH_TRANSITS`, D123 (gridlast)),
  each with a posture of its own, as onto a deep descent the deep ones (:data:`DEEP_TRANSITS`, D115).

And after it the **searched tier** (:func:`searched_steps`): where the posed candidates leave a step none
clean, the step designed for the state it starts from, a small Nelder-Mead over its parameters scored on
the step simulated from that state (:func:`step_score`). Both only at a change of sign and the two steps
after it, in a staircase of both signs (the one-sign staircases have their own retries).

Each candidate is simulated and checked by the plan exactly as its own candidates are.
"""

from __future__ import annotations

from collections import deque

#: The tiers a refused plan's second search adds, tried in this order after the plan's own (D83).
TIERS = ("posed", "searched")
#: The paces (times the design's step time) of the posed tier's descents after a transition step.
POSED_PACES = (0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)


def posed_steps(model, rises, tread, designs, j, th, dth, arrival):
    """Step j's posed-tier candidates (tables) from the post-impact state ``th, dth`` (arriving at
    ``arrival`` rad/s); ``designs``: the plan's design of each step. Empty where the tier has none."""
    from . import mixed_staircase as MS
    from . import stair_designs as SD

    if j < 1:
        return []
    r, p = rises[j], rises[j - 1]
    if r < 0.0 < p:  # climb -> descent: the tabulated transitions at every descent design's posture, and
        # onto a deep descent the deep transitions with their own (D115 (deepmix))
        deep = family_steps(model, rises, tread, j, th, dth)
        return _posed_transits(model, r, tread, designs[j], th, dth, SD) + deep
    if r < 0.0 and p < 0.0 and j > 1 and (rises[j - 2] > 0.0 or (j > 2 and rises[j - 3] > 0.0)):
        return _posed_descents(model, r, tread, th, dth, SD)  # the two descents after a transition step
    if r > 0.0 > p:  # descent -> climb; onto a high climb also the high transitions (D123 (gridlast))
        high = high_steps(model, rises, tread, j, th, dth)
        transits = MS.CLIMB_TRANSITS + MS.CLIMB_SECONDS
        return _posed_climbs(model, r, tread, designs[j], th, dth, SD, transits) + high
    if r > 0.0 and p > 0.0 and j > 1 and rises[j - 2] < 0.0:  # the climb after a descent -> climb one
        return _posed_climbs(model, r, tread, designs[j], th, dth, SD, MS.CLIMB_SECONDS + MS.CLIMB_TRANSITS)
    return []


def _descent_rows(model, tread, SD):
    out = []
    for dr in SD.tabulated(model.name, tread, -1):
        try:
            out.append(SD.stair_design(model.name, dr, tread, branches=False, bands=False))
        except ValueError:  # no design there
            continue
    return out


def _posed_transits(model, rise, tread, design, th, dth, SD):
    from . import mixed_staircase as MS
    out = []
    own = tuple(design.get(k, 0.0) for k in ("swing_knee", "stance_knee"))
    for row in _descent_rows(model, tread, SD):
        if tuple(row.get(k, 0.0) for k in ("swing_knee", "stance_knee")) == own:  # tried by the plan already
            continue
        out += MS._transit_tables(model, rise, tread, row, th, dth, MS.TRANSITS + MS.LATE_TRANSITS)
    return out


def _posed_descents(model, rise, tread, th, dth, SD):
    from .tzafestas import descent_step

    out = []
    for row in _descent_rows(model, tread, SD):
        shape = {k: v for k, v in row.items() if k != SD.DESCENT_PUSH}
        for pace in POSED_PACES:
            try:
                out.append(descent_step(model, rise, th, dth, tread=tread,
                                        **{**shape, "step_time": shape["step_time"] * pace}))  # fmt: skip
            except ValueError:  # no posture with that shape
                continue
    return out


def _posed_climbs(model, rise, tread, design, th, dth, SD, transits):
    from . import mixed_staircase as MS
    out = []
    own = tuple(design.get(k) for k in ("lean", "torso_lean", "reach"))
    for cr in SD.tabulated(model.name, tread, 1):
        try:
            row = SD.stair_design(model.name, cr, tread, bands=False)
        except ValueError:  # no design there
            continue
        if SD.held_climb(row) or tuple(row.get(k) for k in ("lean", "torso_lean", "reach")) == own:
            continue
        out += MS._climb_transit_tables(model, rise, tread, row, th, dth, transits)
    return out


#: D115 (deepmix): climb -> deep descent transition steps, each with its own touchdown posture: the 8
#: parameters of :data:`~bipedlab.gaits.mixed_staircase._TRANSIT_NAMES`, then the swing knee and the stance
#: knee at touchdown. From ``benchmarks/deep_transits.py`` (a random search of the 10 in a box, each draw
#: scored from the climbs' post-impact states by the transition and the descent after it, both clean as the
#: plan checks a step; then a greedy cover); docs/decisions.md D115 says on which pairs.
DEEP_TRANSITS: tuple = (
    (0.898, 0.544, 0.507, 1.165, 0.438, 0.858, 0.215, 1.553, 0.161, 0.28),
    (0.819, 0.548, 0.509, 1.232, 0.449, 0.811, 0.207, 1.625, 0.17, 0.251),
    (0.95, 0.507, 0.391, 1.387, 0.286, 0.812, 0.191, 1.293, 0.27, 0.175),
    (0.593, 0.772, 0.575, 1.637, 0.465, 1.318, 0.335, 1.757, 0.085, 0.441),  # 1-7 cm climbs onto -0.07 m
)


def family_steps(model, rises, tread, j, th, dth):
    """Step j's deep transitions (:data:`DEEP_TRANSITS`) from the post-impact state ``th, dth``: only at a
    climb -> descent onto a descent deeper than ``mixed_staircase.DEEP_BELOW`` (where D109 found the
    tabulated transitions at every posture, their searched and their paired variants, none clean)."""
    from . import mixed_staircase as MS

    if j < 1 or not rises[j] < MS.DEEP_BELOW or not rises[j - 1] > 0.0:
        return []
    return _postured(model, rises[j], tread, th, dth, DEEP_TRANSITS)


def _postured(model, rise, tread, th, dth, rows):
    """The climb -> descent transition steps onto ``rise`` of ``rows`` (:data:`DEEP_TRANSITS`' columns: the 8
    of ``_TRANSIT_NAMES``, then the swing and the stance knee at touchdown) from ``th, dth``; a row with no
    posture there is left out."""
    from . import mixed_staircase as MS
    from .tzafestas import transit_step

    out = []
    for x in rows:
        try:
            out.append(transit_step(model, rise, th, dth, tread=tread, swing_knee=x[8], stance_knee=x[9],
                                    **dict(zip(MS._TRANSIT_NAMES, x[:8], strict=True))))  # fmt: skip
        except ValueError:  # no posture
            continue
    return out


#: D130 (humantransit): climb -> descent transition steps of a model's own, each with its own touchdown
#: posture, by (model, tread in mm), in :data:`DEEP_TRANSITS`' columns (the 8 of ``_TRANSIT_NAMES``, then the
#: swing and the stance knee at touchdown); tried by a search of their own (:func:`own_retry`), with every
#: climb -> descent's own candidates. tzafestas-human's flights of both signs are refused where a
#: climb (0.07-0.09 m) -> descent (-0.025 ... -0.04 m) transition lands clean but the descent after it lands
#: clean only slowed (the posed tier's paces, arriving at 0.55-0.89 rad/s), and from there the biped falls
#: back before any descent -> climb transition touches down (400 random ones with their own posture: none).
#: From ``benchmarks/deep_transits.py --then --refused`` (the states two refused plans reach their change of
#: sign from; a draw covers one where the transition, a descent after it and a climb after that are all
#: clean as the plan checks a step; then a greedy cover); docs/decisions.md D130 says on which.
OWN_TRANSITS: dict = {
    ("tzafestas-human", 533): (
        (0.639, 0.844, 0.834, 1.158, 0.582, 1.292, 0.145, 1.708, 0.096, 0.092),
        (0.729, 0.618, 0.774, 1.118, 0.406, 1.352, -0.077, 2.547, 0.237, 0.162),
        (0.623, 0.68, 0.924, 1.531, 0.327, 1.324, 0.159, 2.775, 0.086, 0.094),  # 0.067 -> -0.02 m, D130's 2nd
    ),
}


def own_rows(model_name, tread):
    """The :data:`OWN_TRANSITS` rows of ``model_name`` at ``tread`` (m; keyed by the tread in mm), or ()."""
    from . import mixed_staircase as MS

    return OWN_TRANSITS.get(MS._key(model_name, 0.0, tread)[::2], ())


def own_steps(model, rises, tread, j, th, dth):
    """Step j's own transitions (:data:`OWN_TRANSITS`, of this model and tread) from the post-impact state
    ``th, dth``: only at a climb -> descent."""
    rows = own_rows(model.name, tread)
    if j < 1 or not rows or not rises[j] < 0.0 < rises[j - 1]:
        return []
    return _postured(model, rises[j], tread, th, dth, rows)


def own_first(model_name, tread, rises, refused):
    """D134 (humanshare): whether the model's own transitions are searched before the transit retry (and so
    not again after the deep one): it has :data:`OWN_TRANSITS` rows at ``tread`` and the plain search's
    refusal ``refused`` is at the descent just after a climb -> descent (:func:`slowed_descent`)."""
    return bool(own_rows(model_name, tread)) and slowed_descent(rises, _furthest(refused))


def slowed_descent(rises, k):
    """Whether step k (a refusal's step) is the descent just after a climb -> descent transition: where
    tzafestas-human's flights were refused for the descent after a transition landing only slowed (D130)."""
    return k >= 2 and rises[k] < 0.0 and rises[k - 1] < 0.0 < rises[k - 2]


def own_retry(model, rises, tread):
    """D130 (humantransit): the plan searched once more with :data:`OWN_TRANSITS` among every climb ->
    descent's candidates (:func:`own_steps`; the plain search's tiers, not the deep one's: with it the
    search spent 3x the steps and got no further). It runs where the model and tread have rows: before the
    transit retry where the plain search was refused at the descent just after a climb -> descent
    (:func:`slowed_descent`, what the rows are for; ``mixed_staircase._transit_retry``, D134 (humanshare):
    there the transit retry spent up to the whole budget before it), after the deep retry elsewhere
    (``mixed_staircase._mixed_retried``; run before it everywhere it found another plan of a flight the
    deep one plans, refused at the climb after such a descent: D130). A search, not a tier:
    a tier runs only where a step has no clean candidate, and the refused change of sign has some (the
    ones whose descent after lands only slowed). The plan, or the search's refusal."""
    from . import mixed_staircase as MS

    # (no searched tier in it: the searched tier's counts are left as the retries before left them, so the
    # cross retry after it runs as it did)
    return MS._mixed_search(model, rises, tread, False, own=True)


#: D123 (gridlast): descent -> high climb transition steps, each with its own touchdown posture, by (model,
#: tread in mm): the 13 parameters of :data:`~bipedlab.gaits.mixed_staircase._CLIMB_TRANSIT_NAMES`, then the
#: climb's lean, torso lean and reach (m). Tried in the posed tier at a descent -> climb onto a climb of
#: :data:`HIGH_FROM` m or more: from two -0.01 m descents every tabulated transition onto 0.11 m that lands
#: clean (at any climb design's posture; the searched ones too) arrives at the next stair at 1.0-1.1 rad/s,
#: where every candidate of the second 0.11 m climb trips. From ``benchmarks/deep_transits.py --up`` (a
#: random search of the 16 in a box, each draw scored from the descents' post-impact states by the
#: transition and the climb after it, both clean as the plan checks a step; then a greedy cover); D123 says
#: on which pairs.
HIGH_TRANSITS: dict = {
    ("tzafestas-small", 362): (
        (0.596, 0.607, 0.555, 1.051, -0.093, 0.741, 0.467, 0.742, 1.068, 0.218, 0.036, 0.14, 3.554,
         0.18, 0.557, -0.012),  # scored: -0.01 ... -0.02 m (1-2) onto 0.10-0.11 m; tried from HIGH_FROM
    ),
}
#: The least climb (m) after a descent the high transitions (:data:`HIGH_TRANSITS`) are tried onto.
HIGH_FROM = 0.105


def high_steps(model, rises, tread, j, th, dth):
    """Step j's high transitions (:data:`HIGH_TRANSITS`, of this model and tread) from the post-impact state
    ``th, dth``: only at a descent -> climb onto a climb of :data:`HIGH_FROM` or more."""
    from . import mixed_staircase as MS
    from .tzafestas import climb_transit_step

    rows = HIGH_TRANSITS.get(MS._key(model.name, 0.0, tread)[::2], ())
    if j < 1 or not rows or not rises[j] >= HIGH_FROM or not rises[j - 1] < 0.0:
        return []
    out = []
    for x in rows:
        p = dict(zip(MS._CLIMB_TRANSIT_NAMES, x[:13], strict=True))
        p["descent"] = (p.pop("descent_start"), p.pop("descent_end"))
        try:
            out.append(climb_transit_step(model, rises[j], th, dth, tread=tread + x[15], lean=x[13],
                                          torso_lean=x[14], **p))  # fmt: skip
        except ValueError:  # no posture
            continue
    return out


def steps(tier, model, rises, tread, designs, j, th, dth, arrival, state, outputs, start):
    """Step j's candidates of ``tier`` (:data:`TIERS`): :func:`posed_steps` or :func:`searched_steps`;
    none before ``start``, the step the second search starts its tiers at (:func:`retry`)."""
    if j < start or not near_change_of_sign(rises, j):
        return []
    if tier == "posed":
        return posed_steps(model, rises, tread, designs, j, th, dth, arrival)
    return searched_steps(model, rises, tread, designs, j, th, dth, arrival, state, outputs)


def near_change_of_sign(rises, j):
    """Whether step j is a change of sign or one of the two steps after one (the steps the tiers are for:
    a staircase of one sign, and the steps of a flight further from a change, are the other tiers')."""
    return any((rises[i] > 0.0) != (rises[i - 1] > 0.0) for i in range(max(1, j - 2), j + 1))


def retry(model, rises, tread, refused):
    """The plan searched again with the tiers :data:`TIERS` (:func:`posed_steps`, :func:`searched_steps`)
    at the steps from :data:`~bipedlab.gaits.mixed_staircase.BACKTRACK` before the one the refusal names
    on (the steps before it plan as the first search planned them: tiers there send the search down another
    path, which may get less far), refused again further on once more from there, and then with the
    tiers at every step, up to :data:`RETRIES` searches (each search is path-dependent: of the 50-step
    flights measured, one plans only the first way, another only the second). Only for a staircase of
    both signs, the tiers only at a change of sign and the two steps after it
    (:func:`near_change_of_sign`). Where every one is refused, ``refused`` (the first search's
    :class:`~bipedlab.planning.PlanRefused`, unchanged; the furthest refusal of the second search is
    kept in :data:`RETRIED`)."""
    from ..planning.planner import PlanRefused
    from . import mixed_staircase as MS

    if all((r > 0.0) == (rises[0] > 0.0) for r in rises):  # one sign: no change of sign to search
        raise refused
    best, starts, n = refused, [max(1, _furthest(refused) - MS.BACKTRACK), 1], 0
    tried = set()
    while starts and n < RETRIES:
        if starts[0] in tried:  # the same search again (a short staircase: both starts at step 1)
            starts.pop(0)
            continue
        start, n = starts.pop(0), n + 1
        tried.add(start)
        put_search_counts((0, {}))
        try:
            plan = MS._mixed_search(model, rises, tread, False, posed=start)
        except PlanRefused as again:
            if _furthest(again) > _furthest(best):  # further: once more from BACKTRACK before it
                best = again
                starts.insert(0, max(1, _furthest(again) - MS.BACKTRACK))
            continue
        RETRIED.append((rises, "planned", n))
        return plan
    RETRIED.append((rises, "refused", n, str(best)))
    refused.furthest_refusal = best  # the refusal that got furthest: where a later retry aims (D91)
    raise refused from None


#: D144 (long100): the paced transit search's name in the plan's budget (``Budget.by``, ``Budget.searches``)
#: and its key in :data:`~._mixed_budget.RETRY_SHARES`.
PACED_TIER = "pacedtransit"


def lone_deep(rises, j):
    """Whether step j (0 < j < len(rises) - 1) is a climb onto a descent deeper than
    ``mixed_staircase.DEEP_BELOW`` that a climb follows: a lone deep stair between climbs, whose two steps
    are changes of sign (no descent after a descent: the deep retry has no tier at either)."""
    from .mixed_staircase import DEEP_BELOW

    return rises[j - 1] > 0.0 and rises[j] < DEEP_BELOW and rises[j + 1] > 0.0


def paced_wanted(model, rises, tread, refused):
    """D144 (long100): whether :func:`paced_retry` runs, after the transit retry and before the deep one
    (``mixed_staircase._mixed_plan``): where the biped has a share for it in a staircase of both signs
    (:func:`~._mixed_budget.share_for`: tzafestas-small at 0.362 m, 27 stairs or more), the plain search's
    refusal ``refused`` names a lone deep stair between climbs (:func:`lone_deep`), and the transit retry
    got past it (its furthest refusal, ``refused.furthest_refusal``, set where it was refused or stopped, is
    further on): the posed tier passes the change of sign there (D144: 2 of 233 transitions clean, from one
    state, in the 100-stair flight at seed 0, 0.105 -> -0.049 -> 0.107 m), and the search is refused later.
    Exclusive of the early sign-joint retry's gate (``_mixed_signjoint.early``: a descent after the deep
    stair)."""
    from . import _mixed_budget as MB
    from . import mixed_staircase as MS

    n = len(rises)
    if n < 3 or MB.share_for(MS._key(model.name, 0.0, tread)[::2], PACED_TIER, n) is None:
        return False
    j = _furthest(refused)
    if not (0 < j < n - 1 and lone_deep(rises, j)):
        return False
    return _furthest(getattr(refused, "furthest_refusal", None)) > j


def paced_retry(model, rises, tread, refused):
    """D144 (long100): the transit retry's first search (the posed and searched tiers at the changes of
    sign from :data:`~bipedlab.gaits.mixed_staircase.BACKTRACK` steps before the plain search's refusal
    ``refused`` on) with the climbs' paced tier too (``_mixed_climbs.paced_climbs``, D82 (mixclimb): a climb
    after a climb designed for the state it starts from), counted as the search :data:`PACED_TIER`. In the
    100-stair flight at seed 0 (`MIXED_REGION`, climbs to 0.11 m) the transit retry's first search reached
    the whole staircase, its whole-plan walk failed at step 29 (planned by the plain search), and searching
    on from there it was refused at step 90-91, where after a deep change of sign (0.09 -> -0.048, -0.05,
    -0.043 m) the descent -> climb lands the biped too slow or too fast for the climb after it; with the
    paced climbs the same search passes there and plans (2662 new steps). Raises ``refused`` where it is
    refused."""
    from ..planning.planner import PlanRefused
    from . import mixed_staircase as MS

    start = max(1, _furthest(refused) - MS.BACKTRACK)  # where the transit retry's first search starts
    put_search_counts((0, {}))  # the searched tier's counts afresh, as each transit search's
    try:
        return MS._mixed_search(model, rises, tread, False, paced=True, posed=start, name=PACED_TIER)
    except PlanRefused:
        raise refused from None


#: D151 (humanflight): the (model, tread in mm) whose flights of both signs get the unplaced search
#: (:func:`unplaced_retry`) where the transit retry is refused at a climb -> descent after two climbs.
UNPLACED_AT = frozenset({("tzafestas-human", 533)})
#: The unplaced search's name (a search of its own in the plan's budget and its log).
UNPLACED_TIER = "unplaced"


def unplaced_wanted(model, rises, tread, refused):
    """D151 (humanflight): whether :func:`unplaced_retry` runs, right after the transit retry
    (``mixed_staircase._mixed_plan``, under its own share): the model and tread are in :data:`UNPLACED_AT`,
    the staircase has both signs,
    and the transit retry's furthest refusal (``refused.furthest_refusal``) is a climb -> descent after two
    climbs."""
    from . import mixed_staircase as MS

    if MS._key(model.name, 0.0, tread)[::2] not in UNPLACED_AT or all((r > 0.0) == (rises[0] > 0.0)
                                                                       for r in rises):  # fmt: skip
        return False
    j = _furthest(getattr(refused, "furthest_refusal", None))
    return 2 <= j < len(rises) and rises[j] < 0.0 < rises[j - 1] and rises[j - 2] > 0.0


def unplaced_retry(model, rises, tread, refused):
    """D151 (humanflight): the deep retry's search (the plain tiers and the deep one) with the clean
    candidates of every step ranked by their support margin alone, not less
    ``mixed_staircase.PLACE_WEIGHT`` per metre of landing off the foothold (D48's placement).

    tzafestas-human's flight at -0.05 m, seed 8 (climbs to 0.10 m), is refused where a climb -> descent
    follows two climbs (0.064 -> 0.066 -> -0.029 m): the transit retry's posed climbs land clean, and those
    the placement ranks first land mid-tread, the hip 0.44 m behind the new stance foot and too slow to get
    over it, so that no transition from there is clean (0 of 1500 random ones from each); the landings near
    the riser, ranked last, leave states some are. Unranked by the foothold, the search goes another way and
    plans (855 new steps). The ranking is the search's own argument (``unplaced``), never the module's
    weight changed, so a plan in another thread ranks as ever; its flags carry it, so that a deep retry
    after it is not taken for its repeat (D89). The plan, or ``refused`` where it is refused."""
    from ..planning.planner import PlanRefused
    from . import mixed_staircase as MS

    counts = search_counts()  # the searched tier's counts, put back for the retries after it
    try:
        return MS._mixed_search(model, rises, tread, False, deep=True, name=UNPLACED_TIER, unplaced=True)
    except PlanRefused:
        put_search_counts(counts)
        raise refused from None


def _furthest(refusal):
    """The step a mixed plan's refusal names (its message's first "step k"), or -1."""
    import re

    m = re.search(r"step (\d+)", str(refusal))
    return int(m.group(1)) if m else -1


# -- the searched step: a transition designed for the state the biped is actually in ---------------
#: The searched tier's budget: simulated steps of one search (each ~2-5 ms on the C core), and the
#: starts it takes (the best-scoring posed candidates).
SEARCH_EVALS, SEARCH_STARTS = 160, 3
#: And the most searches one plan's second search runs, in all and at one step (a refusal's cost: each
#: backtracking frame that reaches the tier would search again).
MAX_SEARCHES, MAX_STEP_SEARCHES = 16, 2
_searches = [0]
_step_searches: dict = {}


def search_counts():
    """The searched tier's counts of its searches in the plan under way (:data:`MAX_SEARCHES`,
    :data:`MAX_STEP_SEARCHES`), as :func:`put_search_counts` takes them back: a retry stopped and resumed
    later (D120), or one run early and refused (D135), leaves them as the retries after it expect."""
    return _searches[0], dict(_step_searches)


def put_search_counts(counts):
    """Set the searched tier's counts to ``counts`` (:func:`search_counts`' (all, by step); ``(0, {})``:
    afresh)."""
    _searches[0] = counts[0]
    _step_searches.clear()
    _step_searches.update(counts[1])
#: How many searches :func:`retry` runs at most.
#: The most entries the retries' logs keep (the latest): a sweep's process plans thousands of staircases.
LOG_LENGTH = 256
RETRIES = 4
#: (rises, "planned" or "refused", second searches run[, the furthest refusal]) of each retry this process
#: ran (for the benchmarks; the latest :data:`LOG_LENGTH`).
RETRIED: deque = deque(maxlen=LOG_LENGTH)
#: The search stops at a clean step whose score (the worst margin, :func:`step_score`) reaches this.
SEARCH_ENOUGH = 0.1
#: The least clearance (m) of the swing foot over the staircase (its height above the tread below it)
#: the score asks for between 10 % and 85 % of the step: a foot that grazes a tread scuffs.
SWING_GAP = 0.003


def step_score(model, r, rises, tread, k):
    """A continuous worst margin (positive: clean as the plan checks it) of step k - 1 of a mixed plan,
    simulated (``r``, contact="record"): the smallest of the touchdown impact's margins (Chevallereau
    et al. 2004, eq. (20), (23): the impulse cone's two sides / 10 N s, the trailing foot's lift-off
    velocity / 1 cm/s), the support margin (friction and normal force / 10 % of the weight), the
    swing foot's distance from every stair's edge over the plan's corner clearance, its height over the
    treads (:data:`SWING_GAP`), and the foothold's distance from its tread's ends over the foothold
    margin; each recorded contact event costs 0.1 more. A step that lands on another stair scores
    below -1, one that does not land below -2: a simplex climbs out of those plateaus by how far off
    they are (a landing on its tread, however bad, scores above -1)."""
    from . import mixed_staircase as MS
    from . import stair_designs as SD

    height = sum(rises[:k])
    if not r.impacts:
        return -3.0
    imp = r.impacts[0]
    edge = 0.2 + (k - 1) * tread  # the riser of the stair the foot must land on
    x = float(imp.foot[0])
    if abs(imp.foot[1] - height) > 1e-6:  # graded by how far (along the staircase) it is off its tread
        lo, hi = edge + MS.FOOTHOLD_MARGIN, edge + tread - MS.FOOTHOLD_MARGIN
        return -1.0 - min(1.0, max(lo - x, x - hi, 0.0) / 0.2)
    import numpy as np

    w = 0.1 * model.total_mass * model.gravity
    fn, ft = r.reaction[:, 1], r.reaction[:, 0]
    ok = np.isfinite(fn)
    sup = float(min(np.min(SD.MU * fn[ok] - np.abs(ft[ok])), np.min(fn[ok]))) / w
    deep = min(rises[k - 1], rises[k - 2] if k > 1 else 0.0) < MS.DEEP_BELOW
    need = MS.DEEP_CORNER_CLEARANCE if deep else MS.CORNER_CLEARANCE
    corner = (SD.corner_clearance(r, rises, tread) - need) / need
    place = (min(x - edge, edge + tread - x) - MS.FOOTHOLD_MARGIN) / MS.FOOTHOLD_MARGIN
    foot = np.asarray(r.foot)[:, :2] + r.swing_foot_offsets()
    t = np.asarray(r.t)
    mid = (t > t[0] + 0.1 * (imp.time - t[0])) & (t < t[0] + 0.85 * (imp.time - t[0]))
    h = np.concatenate([[0.0], np.cumsum(rises)])
    i = np.clip(np.floor((foot[mid, 0] - 0.2) / tread).astype(int) + 1, 0, len(rises))
    gap = float(np.min(foot[mid, 1] - h[i])) if mid.any() else SWING_GAP
    m = min(imp.margins[0] / 10.0, imp.margins[1] / 10.0, imp.margins[2] * 100.0, sup, corner, place,
            (gap - SWING_GAP) / SWING_GAP)  # fmt: skip
    bad = sum(1 for e in r.events if e.kind.name in SD._VIOLATIONS)
    m = float(min(m, 0.0) - 0.1 * bad if bad else m)
    # a landing on its tread, however bad, above any landing off it: its negative margins squashed
    # into (-1, 0) (monotone, so the simplex still climbs them)
    return m if m > 0.0 else float(np.expm1(m))


def searched_steps(model, rises, tread, designs, j, th, dth, arrival, state, outputs):
    """Step j designed for the state it starts from (``th, dth``; ``state``: the plan's InitialState of
    the step, its stance leg and foot): a Nelder-Mead over the step's handful of parameters (a climb ->
    descent transition's :data:`~bipedlab.gaits.mixed_staircase._TRANSIT_NAMES`, a descent's timing and
    knees, a descent -> climb transition's :data:`~bipedlab.gaits.mixed_staircase._CLIMB_TRANSIT_NAMES`),
    each try simulated from ``state`` under computed torque on the nominal model (``outputs``) and
    scored by :func:`step_score`, started from the best-scoring posed candidates
    (:data:`SEARCH_STARTS` of them, :data:`SEARCH_EVALS` simulated steps in all). Returns the clean
    tables it found (the best last found first; the plan checks each as its own candidates)."""
    import numpy as np

    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..terrain import Staircase
    from . import mixed_staircase as MS
    from . import stair_designs as SD
    from .reference import StepReference

    kind = _kind(rises, j)
    if kind is None or _searches[0] >= MAX_SEARCHES or _step_searches.get(j, 0) >= MAX_STEP_SEARCHES:
        return []
    _searches[0] += 1
    _step_searches[j] = _step_searches.get(j, 0) + 1
    build, starts = _parametrised(model, rises, tread, designs, j, th, dth, kind, SD)
    if not starts:
        return []
    terrain = Staircase(rises=rises, tread=tread, start=0.2)
    w = 0.1 * model.total_mass * model.gravity
    spent, found = [0], []
    MB = MS._mixed_budget
    # D128 (keptspeed): each try's outcome kept in the plan (what it depends on: this context and x)
    context = MB.try_context(model, rises, tread, outputs, kind, j, th, dth, state)

    def score(x):
        spent[0] += 1
        try:
            key = (context, MB._exact(x))
        except TypeError:  # a parameter with no exact key (none today): tried afresh, not kept
            key = None
        got = MB.tried(key)  # the plan's budget (D89 (budget)): drawn as ever (a resumed retry's kept: not)
        try:
            table = build(x)  # built even for a kept try: the plan's candidates are its own objects (kept)
            if got is None:
                ct = ComputedTorque(model, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=outputs)
                r = simulate(model, ct, initial=state, terrain=terrain, steps=1, mu=SD.MU, contact="record")
        except MS._FAILURES:  # no posture, a parameter out of its domain, a state that cannot be simulated
            MB.keep_try(key, (-10.0, False))
            return -10.0
        if got is None:
            s = step_score(model, r, rises, tread, j + 1)
            got = (s, s > 0.0 and MS._clean_margin(r, rises, tread, j + 1, w) is not None)
            MB.keep_try(key, got)
        if got[1]:
            found.append((got[0], table))
        return got[0]

    scored = sorted(((score(x), i) for i, x in enumerate(starts)), reverse=True)
    spent[0] = 0  # the starts' scores were the posed tier's candidates again: the budget is the simplex's
    if found and max(s for s, _ in found) >= SEARCH_ENOUGH:
        return [t for _, t in sorted(found, key=lambda f: -f[0])]
    from scipy.optimize import minimize

    for _, i in scored[:SEARCH_STARTS]:
        left = SEARCH_EVALS - spent[0]
        if left <= 10:
            break
        x0 = np.asarray(starts[i], float)
        simplex = _simplex(x0)
        minimize(lambda x: -score(x), x0, method="Nelder-Mead",
                 options=dict(maxfev=left, initial_simplex=simplex, xatol=1e-4, fatol=1e-4))  # fmt: skip
        if found and max(s for s, _ in found) >= SEARCH_ENOUGH:
            break
    return [t for _, t in sorted(found, key=lambda f: -f[0])[:4]]


def _simplex(x0):
    """The initial simplex of a Nelder-Mead search from ``x0`` (of the searched tier here, the cross tier's
    pairs and its next descents, :mod:`._mixed_cross`, and the jump tier's, :mod:`._mixed_jump`): ``x0``
    and one vertex per parameter, that one moved by 5 % of its value, at least 0.02."""
    import numpy as np

    return np.vstack([x0] + [x0 + np.eye(len(x0))[n] * max(0.05 * abs(x0[n]), 0.02) for n in range(len(x0))])


def _kind(rises, j):
    if j < 1:
        return None
    r, p = rises[j], rises[j - 1]
    if r < 0.0 < p:
        return "transit"
    if r < 0.0 and p < 0.0:  # a descent after a descent
        return "descent"
    return "climb"  # a climb after a descent, or after a climb


def _parametrised(model, rises, tread, designs, j, th, dth, kind, SD):
    """(build: parameters -> table, starting parameter vectors) of step j's searched tier."""
    from . import mixed_staircase as MS
    from .tzafestas import climb_transit_step, descent_step, transit_step

    rise = rises[j]
    if kind == "transit":
        rows = [designs[j], *_descent_rows(model, tread, SD)]
        starts = []
        for row in rows:
            posture = {k: row[k] for k in ("swing_knee", "stance_knee") if k in row}
            for x in MS.TRANSITS + MS.LATE_TRANSITS:
                starts.append((*x, posture.get("swing_knee", 0.1), posture.get("stance_knee", 0.0)))
        names = MS._TRANSIT_NAMES

        def build(x):
            p = dict(zip(names, x[:-2], strict=True))
            return transit_step(model, rise, th, dth, tread=tread, swing_knee=float(x[-2]),
                                stance_knee=max(0.0, float(x[-1])), **p)  # fmt: skip

        return build, starts
    if kind == "descent":
        from ._mixed_deep import DEEP_NAMES as names  # a held descent step's own parameters (D81)

        starts = []
        for row in _descent_rows(model, tread, SD):
            for pace in (1.0, 1.2, 1.4):
                x = [row.get(n, 0.0) for n in names]
                x[1] *= pace
                starts.append(tuple(x))

        def build(x):
            p = dict(zip(names, (float(v) for v in x), strict=True))
            p["stance_knee"], p["yield_fraction"] = max(0.0, p["stance_knee"]), max(0.0, p["yield_fraction"])
            return descent_step(model, rise, th, dth, tread=tread, **p)

        return build, starts
    names = MS._CLIMB_TRANSIT_NAMES
    rows = []
    for cr in SD.tabulated(model.name, tread, 1):
        try:
            row = SD.stair_design(model.name, cr, tread, bands=False)
        except ValueError:
            continue
        if not SD.held_climb(row):
            rows.append(row)
    from .tzafestas import STAIR_DESIGN

    starts = []
    for row in [designs[j], *rows]:
        for x in MS.CLIMB_TRANSITS + MS.CLIMB_SECONDS:
            starts.append((*x, row.get("lean", STAIR_DESIGN["lean"]),
                           row.get("torso_lean", STAIR_DESIGN["torso_lean"]), row.get("reach", 0.0)))

    def build(x):
        p = dict(zip(names, (float(v) for v in x[:-3]), strict=True))
        p["descent"] = (p.pop("descent_start"), p.pop("descent_end"))
        return climb_transit_step(model, rise, th, dth, tread=tread + float(x[-1]), lean=float(x[-3]),
                                  torso_lean=float(x[-2]), **p)  # fmt: skip

    return build, starts
