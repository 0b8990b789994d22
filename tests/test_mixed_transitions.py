"""Changes of sign beyond the tabulated transition steps (docs/decisions.md D83 (mixtransit)): the posed and
searched tiers of a refused mixed plan's second search (bipedlab.gaits._mixed_transit).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.control.computed_torque import ComputedTorque
from bipedlab.gaits import _mixed_cross as MX
from bipedlab.gaits import _mixed_signjoint as SJ
from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.reference import StepReference
from bipedlab.planning import PlanRefused
from bipedlab.sim import simulate
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Staircase
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

#: A climb onto a deep descent (refused before D83: no tabulated transition step lands admissibly at the
#: -0.05 m design's bent stance knee): the posed tier lands it with a shallower design's posture.
FORMERLY_REFUSED = (0.09, 0.09, -0.05, -0.05)


def _margins_positive(m):
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_a_climb_onto_a_deep_descent_walks_and_without_the_second_search_is_refused():
    _margins_positive(_check_walk(_mixed(FORMERLY_REFUSED), FORMERLY_REFUSED))
    saved, cross, joint = MT.retry, MX.retry, SJ.retry
    MS._mixed_plan.cache_clear()
    try:  # without the second search (and without the retries with its tiers: D91's cross, D127's sign-joint)
        MT.retry = lambda model, rises, tread, refused: (_ for _ in ()).throw(refused)
        MX.retry = SJ.retry = MT.retry
        with pytest.raises(PlanRefused, match=r"step 2 \(onto a rise of -0.05 m from one of 0.09 m\)"):
            MS.mixed_staircase_gait(SMALL, FORMERLY_REFUSED, TREAD)
    finally:
        MT.retry, MX.retry, SJ.retry = saved, cross, joint
        MS._mixed_plan.cache_clear()


def _state_on_top(rises):
    """The post-impact state on the top of the climbs ``rises`` (their plan walked on the nominal model)."""
    plan = MS._mixed_plan(SMALL, rises, TREAD)
    ct = ComputedTorque(SMALL, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
    r = simulate(SMALL, ct, initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)),
                 terrain=Staircase(rises=rises, tread=TREAD, start=0.2), steps=len(rises), mu=SD.MU,
                 contact="record")  # fmt: skip
    imp = r.impacts[-1]
    th, dth = SMALL.relabel(imp.theta, imp.dtheta_plus)
    return InitialState(np.asarray(th), np.asarray(dth), len(rises) % 2, tuple(imp.foot)), plan.outputs


def test_the_step_score_is_positive_on_a_clean_step_and_below_zero_on_a_failed_one():
    """step_score, checked against the plan's own check (_clean_margin) and the recorded events: of the
    tabulated transitions from the top of two 0.09 m climbs onto -0.05 m, at the -0.05 m design's posture
    (all refused, D83) and at the -0.03 m design's (one lands clean), each scores above zero exactly when
    it is clean; one that lands off its tread scores below -1."""
    rises = FORMERLY_REFUSED
    state, outputs = _state_on_top(rises[:2])
    terrain = Staircase(rises=rises, tread=TREAD, start=0.2)
    w = 0.1 * SMALL.total_mass * SMALL.gravity
    seen = {True: 0, False: 0}
    for dr in (-0.05, -0.03):
        posture = SD.stair_design(SMALL.name, dr, TREAD, bands=False)
        for table in MS._transit_tables(SMALL, -0.05, TREAD, posture, state.theta, state.dtheta,
                                        MS.TRANSITS + MS.LATE_TRANSITS):  # fmt: skip
            ct = ComputedTorque(SMALL, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=outputs)
            r = simulate(SMALL, ct, initial=state, terrain=terrain, steps=1, mu=SD.MU, contact="record")
            s = MT.step_score(SMALL, r, rises, TREAD, 3)
            ok = MS._clean_margin(r, rises, TREAD, 3, w) is not None
            if ok:
                assert s > 0.0
            if any(e.kind.name in SD._VIOLATIONS for e in r.events):
                assert s < 0.0
            if r.impacts and abs(r.impacts[0].foot[1] - sum(rises[:3])) > 1e-6:
                assert s < -1.0
            seen[ok] += 1
    assert seen[True] >= 1 and seen[False] >= 1  # both kinds were checked


def test_the_searched_tier_finds_a_clean_transition_where_no_tabulated_one_lands():
    """From the top of two 0.11 m climbs onto -0.06 m no tabulated transition at any descent design's posture
    is clean (the posed tier's candidates); the search from the state finds one, clean by the plan's check."""
    rises = (0.11, 0.11, -0.06, -0.06)
    state, outputs = _state_on_top(rises[:2])
    terrain = Staircase(rises=rises, tread=TREAD, start=0.2)
    w = 0.1 * SMALL.total_mass * SMALL.gravity
    designs = [SD.stair_design(SMALL.name, r, TREAD, bands=False) for r in rises]

    def clean(table):
        ct = ComputedTorque(SMALL, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=outputs)
        r = simulate(SMALL, ct, initial=state, terrain=terrain, steps=1, mu=SD.MU, contact="record")
        return MS._clean_margin(r, rises, TREAD, 3, w) is not None

    own = MS._transit_tables(SMALL, -0.06, TREAD, designs[2], state.theta, state.dtheta,
                             MS.TRANSITS + MS.LATE_TRANSITS)  # fmt: skip
    posed = MT.posed_steps(SMALL, rises, TREAD, designs, 2, state.theta, state.dtheta, 0.0)
    # the posed tier's tabulated transitions (D115's deep transitions, with postures of their own, after them)
    posed = posed[:len(posed) - len(MT.family_steps(SMALL, rises, TREAD, 2, state.theta, state.dtheta))]
    assert posed and not any(clean(t) for t in own + posed)
    MT._searches[0] = 0
    found = MT.searched_steps(SMALL, rises, TREAD, designs, 2, state.theta, state.dtheta, 0.0, state, outputs)
    assert found and all(clean(t) for t in found)


def test_a_plan_that_walked_before_is_unchanged():
    """The second search runs only on a refusal: a staircase the first search plans never reaches it."""
    rises = (0.05, 0.06, -0.02, -0.03)
    MS._mixed_plan.cache_clear()
    saved = MT.retry
    try:
        MT.retry = lambda *a: pytest.fail("the second search ran on a plan the first one found")
        MS.mixed_staircase_gait(SMALL, rises, TREAD)
    finally:
        MT.retry = saved
        MS._mixed_plan.cache_clear()


@pytest.mark.slow
@pytest.mark.parametrize("rises", [(0.11, 0.11, -0.06), (-0.01, -0.01, 0.11)])
def test_staircases_refused_before_d83_walk(rises):
    """tests/test_stair_designs.py's refusals before D83: an 11 cm climb onto -0.06 m, -0.01 m onto 0.11 m."""
    _margins_positive(_check_walk(_mixed(rises), rises))


# -- the change-of-sign grid (benchmarks/mixed_transitions.py), measured 2026-12-24 -----------------------
CLIMBS = tuple(cm / 100.0 for cm in range(1, 12))
DESCENTS = tuple(-cm / 100.0 for cm in range(7, 0, -1))
# Every pair walks both ways: D91 (lowcross) planned (0.02, -0.07) and (0.07, -0.06) by the cross tier, D115
# (deepmix) (0.01, -0.06/-0.07), (0.04, -0.07), (0.07, -0.07) by the deep transitions, D123 (gridlast)
# (-0.01 -> 0.11 m, the last refusal) by the high transitions.
GRID = [pytest.param(c, d, id=f"{c:g},{d:g}") for c in CLIMBS for d in DESCENTS]


@pytest.mark.slow
@pytest.mark.parametrize("c,d", GRID)
def test_the_grid_climb_then_descent_walks(c, d):
    rises = (c, c, d, d)
    _margins_positive(_check_walk(_mixed(rises), rises))


@pytest.mark.slow
@pytest.mark.parametrize("c,d", GRID)
def test_the_grid_descent_then_climb_walks(c, d):
    rises = (d, d, c, c)
    _margins_positive(_check_walk(_mixed(rises), rises))


# -- D123 (gridlast): descent -> high climb transitions with their own touchdown posture ------------------
#: The grid's last refusal until D123: from two -0.01 m descents every transition onto 0.11 m that landed
#: clean left the biped at 1.0-1.1 rad/s, where the second 0.11 m climb trips.
HIGH = (-0.01, -0.01, 0.11, 0.11)


def test_the_high_transitions_are_tried_only_at_a_descent_onto_a_high_climb():
    st, _ = _state_on_top((-0.01, -0.01))
    th, dth = st.theta, st.dtheta
    rows = MT.HIGH_TRANSITS[(SMALL.name, 362)]
    assert len(MT.high_steps(SMALL, HIGH, TREAD, 2, th, dth)) == len(rows)
    assert MT.high_steps(SMALL, (-0.01, -0.01, 0.10, 0.10), TREAD, 2, th, dth) == []  # below HIGH_FROM
    assert MT.high_steps(SMALL, (0.05, 0.11, 0.11), TREAD, 1, th, dth) == []  # a climb before, no descent
    assert MT.high_steps(SMALL, HIGH, TREAD, 3, th, dth) == []  # the climb after it
    assert MT.high_steps(SMALL, HIGH, 0.40, 2, th, dth) == []  # another tread: none searched for it
    # in the second search's posed tier, after the tabulated transitions at every climb design's posture
    designs = [SD.stair_design(SMALL.name, x, TREAD, bands=False) for x in HIGH]
    posed = MT.posed_steps(SMALL, HIGH, TREAD, designs, 2, th, dth, 0.0)
    high = MT.high_steps(SMALL, HIGH, TREAD, 2, th, dth)
    assert len(posed) > len(high)
    assert all(np.array_equal(a.coefficients, b.coefficients) for a, b in zip(posed[-len(high):], high,
                                                                              strict=True))  # fmt: skip


def test_the_grid_s_last_refusal_plans_by_a_high_transition_and_walks():
    """(-0.01, -0.01, 0.11, 0.11): the second search plans it (~80 new simulated steps, ~0.4 s), its step 2
    a high transition; the walk is clean on the trajectory."""
    MS._mixed_plan.cache_clear()
    plan = MS.mixed_staircase_gait(SMALL, HIGH, TREAD)
    # the state step 2 starts from, as the search reaches it (each step simulated alone from the one before)
    designs = [SD.stair_design(SMALL.name, x, TREAD, bands=False) for x in HIGH]
    terrain = Staircase(rises=HIGH, tread=TREAD, start=0.2)
    state = InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0))
    for k in (0, 1):
        ct = ComputedTorque(SMALL, StepReference((plan.reference.tables[k],)), bandwidth=SD.BANDWIDTH,
                            outputs=plan.outputs)  # fmt: skip
        r = simulate(SMALL, ct, initial=state, terrain=terrain, steps=1, mu=SD.MU, contact="record")
        state = MS._step_candidates(SMALL, HIGH, TREAD, designs, k + 1, r, state)[0]
    high = MT.high_steps(SMALL, HIGH, TREAD, 2, state.theta, state.dtheta)
    assert any(np.array_equal(plan.reference.tables[2].coefficients, t.coefficients) for t in high)
    _margins_positive(_check_walk(_mixed(HIGH), HIGH))


@pytest.mark.slow
def test_without_the_high_transitions_the_grid_s_last_refusal_is_refused():
    """As before D123 (~10 s of CPU): every retry refused, naming the plain search's step 2."""
    saved = dict(MT.HIGH_TRANSITS)
    MS._mixed_plan.cache_clear()
    try:
        MT.HIGH_TRANSITS.clear()
        with pytest.raises(PlanRefused, match=r"step 2 \(onto a rise of 0.11 m from one of -0.01 m\) would"):
            MS.mixed_staircase_gait(SMALL, HIGH, TREAD)
    finally:
        MT.HIGH_TRANSITS.update(saved)
        MS._mixed_plan.cache_clear()
