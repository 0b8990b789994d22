"""The changes of sign of a mixed staircase beyond the tabulated transition steps (D83 (mixtransit)).

A mixed plan (:func:`bipedlab.gaits.stair_designs.mixed_staircase_gait`) that its search refuses is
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
* a descent after a transition step: every tabulated descent design's shape at a wider range of
  paces (:data:`POSED_PACES`), the transition leaving the biped slower or faster than any design's
  cycle;
* a descent -> climb transition step (:func:`~bipedlab.gaits.tzafestas.climb_transit_step`) and the
  climb after it with the touchdown posture (``lean``, ``torso_lean``, ``reach``) of every tabulated
  climb design.

Each candidate is simulated and checked by the plan exactly as its own candidates are.
"""

from __future__ import annotations

#: The paces (times the design's step time) of the posed tier's descents after a transition step.
POSED_PACES = (0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)


def posed_steps(model, rises, tread, designs, j, th, dth, arrival):
    """Step j's posed-tier candidates (tables) from the post-impact state ``th, dth`` (arriving at
    ``arrival`` rad/s); ``designs``: the plan's design of each step. Empty where the tier has none."""
    from . import stair_designs as SD

    if j < 1:
        return []
    r, p = rises[j], rises[j - 1]
    if r < 0.0 < p:  # climb -> descent: the tabulated transitions at every descent design's posture
        return _posed_transits(model, r, tread, designs[j], th, dth, SD)
    if r < 0.0 and p < 0.0 and j > 1 and rises[j - 2] > 0.0:  # the descent after a transition step
        return _posed_descents(model, r, tread, th, dth, SD)
    if r > 0.0 > p:  # descent -> climb
        return _posed_climbs(model, r, tread, designs[j], th, dth, SD, SD.CLIMB_TRANSITS + SD.CLIMB_SECONDS)
    if r > 0.0 and p > 0.0 and j > 1 and rises[j - 2] < 0.0:  # the climb after a descent -> climb one
        return _posed_climbs(model, r, tread, designs[j], th, dth, SD, SD.CLIMB_SECONDS + SD.CLIMB_TRANSITS)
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
    out = []
    own = tuple(design.get(k, 0.0) for k in ("swing_knee", "stance_knee"))
    for row in _descent_rows(model, tread, SD):
        if tuple(row.get(k, 0.0) for k in ("swing_knee", "stance_knee")) == own:  # tried by the plan already
            continue
        out += SD._transit_tables(model, rise, tread, row, th, dth, SD.TRANSITS + SD.LATE_TRANSITS)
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
    out = []
    own = tuple(design.get(k) for k in ("lean", "torso_lean", "reach"))
    for cr in SD.tabulated(model.name, tread, 1):
        try:
            row = SD.stair_design(model.name, cr, tread, bands=False)
        except ValueError:  # no design there
            continue
        if SD.held_climb(row) or tuple(row.get(k) for k in ("lean", "torso_lean", "reach")) == own:
            continue
        out += SD._climb_transit_tables(model, rise, tread, row, th, dth, transits)
    return out


def retry(model, rises, tread, refused):
    """The plan searched again with the posed tier (:func:`posed_steps`), or ``refused`` (the first
    search's :class:`~bipedlab.planning.PlanRefused`) raised where it is refused too."""
    from ..planning.planner import PlanRefused
    from . import stair_designs as SD

    try:
        return SD._mixed_search(model, rises, tread, False, posed=True)
    except PlanRefused:
        raise refused from None
