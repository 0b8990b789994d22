"""A change of sign onto a deep descent searched with the descents after it, in one search (D127 (signtier)).

A mixed plan (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`) that its plain search refuses
is retried by searches that each add tiers of their own: the **transit** retry (:mod:`._mixed_transit`,
D83) the posed and searched transition steps at the changes of sign (the posed tier with the deep
transitions of their own touchdown posture, :data:`~._mixed_transit.DEEP_TRANSITS`, D115), the **deep**
retry (:mod:`._mixed_deep`, D81) the held descents designed for the state a descent after a descent
starts from, braked where the biped arrives fast (Tzafestas et al. 1996 §4.3 (ii): the stance leg held
through the fall). No search has both. In a flight of both signs a climb of 0.05-0.10 m onto a descent of
-0.045 m or deeper followed by more deep descents needs both: the transit retry's search passes the
change of sign (a posed transition lands the deep stair admissibly, Chevallereau et al. 2004 eq. (20),
(23)) and is refused two or three stairs down, where the biped has gathered speed on the deep stairs
(arriving at 2.2-2.3 rad/s: of 1300 descents simulated from there 11 were clean, the others fell short of
the stair or slipped as the trailing foot lifted); the deep retry, which has the braked descents, has no
tier at the change of sign and is refused there, at the plain search's step, spending its bound in
backtracking over the climbs before it.

This retry (:func:`retry`) is the plan's search with both: the posed and searched steps at the changes of
sign from step 1 and the deep tier at every descent after a descent (``_mixed_search(..., posed=1,
deep=True)``), so the descents after a deep transition are designed for the state the transition leaves.
Only for a staircase of both signs with a climb onto a descent deeper than ``DEEP_BELOW`` followed by
another descent (:func:`wanted`), for a biped with the deep tier, and only after every retry of the plan
before it refused (the last, after the resumed ones: :func:`~bipedlab.gaits.mixed_staircase._mixed_plan`),
so every plan found before is the one it was, bit for bit; since D135 (smallchain) also **early**, right
after the transit retry and under its share and the stall clock (:func:`early`: where the plain search is
refused at that change of sign itself and the transit retry past the deep stairs after it, which D135
measured it to plan at 6327 of the 7500 steps the chain spent before it reached it). Every simulation goes
through the plan's
``step`` closure and draws from the plan's budget (:func:`~bipedlab.gaits._mixed_budget.draw`), the memo
handing back those an earlier search simulated.
"""

from __future__ import annotations

from collections import deque

#: The search's name in the plan's budget (``Budget.by``, ``Budget.searches``).
TIER = "signjoint"
#: (rises, "planned" or "refused", CPU seconds) of the latest retries (for the benchmarks).
JOINED: deque = deque(maxlen=256)


def wanted(model, rises, tread):
    """Whether :func:`retry` searches ``rises``: a staircase of both signs, for a biped with the deep tier
    (:data:`~._mixed_deep.DEEP_TIER`), with a climb onto a descent deeper than ``DEEP_BELOW`` that another
    descent follows (the change of sign that the transit retry passes and the deep one cannot)."""
    from . import mixed_staircase as MS
    from ._mixed_deep import DEEP_TIER

    if not MS.tier_keyed(DEEP_TIER, model.name, tread):
        return False
    return any(_deep_change(rises, j) for j in range(1, len(rises) - 1))


def _deep_change(rises, j):
    """Whether step j (0 < j < len(rises) - 1) is a climb onto a descent deeper than ``DEEP_BELOW`` that
    another descent follows."""
    from .mixed_staircase import DEEP_BELOW

    return rises[j - 1] > 0.0 and rises[j] < DEEP_BELOW and rises[j + 1] < 0.0


def early(model, rises, tread, refused):
    """D135 (smallchain): whether :func:`retry` runs early, after the transit retry and before the deep one
    (under its share and the stall clock, ``mixed_staircase._shared``): where the biped gives it a stall
    clock (:func:`~._mixed_budget.stall_for`), the plain search's refusal ``refused`` names the step
    of a climb onto a descent below ``DEEP_BELOW`` that another descent follows (the change of sign itself:
    the step the deep retry has no tier for), and the transit retry's furthest refusal
    (``refused.furthest_refusal``) is past the descents after it (the posed transition passed the change of
    sign and its deep stairs; the search refused on elsewhere), the transit retry refused, not stopped at
    its share or clock. D135's measurements: the flight from 0.03 m at seed 9 (refused at step 4, the transit
    retry at step 35) plans so under the default budget; where the transit retry is refused on the deep
    stairs after the change of sign (from 0.03 m, seed 3: at step 4, three stairs down), or the plain search
    one step or more after it (the region's seed 0: step 30, after 29), or the transit retry was stopped
    (to -0.055 m, seed 0: by its clock at 5041 new steps), the search run early spent the budget the cross
    or the deep retry plans with."""
    from . import _mixed_budget as MB
    from . import _mixed_transit as MT
    from . import mixed_staircase as MS

    if MB.stall_for(MS._key(model.name, 0.0, tread)[::2], TIER, len(rises)) is None:
        return False
    b = MB.current()
    if b is not None and any(s[2] == "transit" for s in b.stopped):  # stopped, not refused: not early
        return False
    j = MT._furthest(refused)
    n = len(rises)
    if not (0 < j < n - 1 and _deep_change(rises, j)):
        return False
    end = j + 1
    while end + 1 < n and rises[end + 1] < 0.0:  # the last of the descents after the change
        end += 1
    return MT._furthest(getattr(refused, "furthest_refusal", None)) > end


def retry(model, rises, tread, refused):
    """The plan searched with the posed and searched steps at the changes of sign from step 1 and the deep
    tier at the descents after a descent (the module's docstring), counted as the search :data:`TIER`.
    Raises ``refused`` (the plain search's refusal, unchanged) where :func:`wanted` does not hold or the
    search is refused."""
    import time

    from ..planning.planner import PlanRefused
    from . import _mixed_transit as MT
    from . import mixed_staircase as MS

    if not wanted(model, rises, tread):
        raise refused
    cpu = time.process_time()
    # the searched tier's counts of its searches (D83's MAX_SEARCHES) start afresh, as each transit search's
    MT.put_search_counts((0, {}))
    try:
        plan = MS._mixed_search(model, rises, tread, False, posed=1, deep=True, name=TIER)
    except PlanRefused:
        JOINED.append((rises, "refused", time.process_time() - cpu))
        raise refused from None
    JOINED.append((rises, "planned", time.process_time() - cpu))
    return plan
