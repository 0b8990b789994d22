"""Climb -> deep descent transitions with their own touchdown posture (docs/decisions.md D115 (deepmix)):
the second search's "family" tier (bipedlab.gaits._mixed_transit.DEEP_TRANSITS, family_steps).

A step is clean here as the mixed plan checks it (``mixed_staircase._clean_margin``: on its tread 2 cm
clear of both ends, no contact event, the corner clearance), simulated under computed torque (lambda = 150)
on the nominal model at mu = 0.66, each impact's admissibility (Chevallereau et al. 2004, eq. (20), (23))
recorded as a contact event where it fails.
"""

import numpy as np
import pytest

from bipedlab.control.computed_torque import ComputedTorque
from bipedlab.gaits import _mixed_cross as MX
from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.reference import StepReference
from bipedlab.sim import simulate
from bipedlab.terrain import Staircase
from test_mixed_transitions import _state_on_top
from test_stair_designs import SMALL, TREAD


def test_the_family_is_tried_only_at_a_climb_onto_a_descent_below_the_deep_line():
    st, _ = _state_on_top((0.06, 0.06))
    th, dth = st.theta, st.dtheta
    deep = MT.family_steps(SMALL, (0.06, 0.06, -0.055, -0.055), TREAD, 2, th, dth)
    assert len(deep) == len(MT.DEEP_TRANSITS)
    assert MT.family_steps(SMALL, (0.06, 0.06, -0.045, -0.045), TREAD, 2, th, dth) == []  # not below -0.045
    assert MT.family_steps(SMALL, (0.06, 0.06, -0.03, -0.03), TREAD, 2, th, dth) == []
    assert MT.family_steps(SMALL, (-0.02, -0.055, -0.055, -0.055), TREAD, 2, th, dth) == []  # no climb before
    assert MT.family_steps(SMALL, (0.06, 0.06, -0.055), TREAD, 0, th, dth) == []
    # in the second search's posed tier, after the tabulated transitions at every descent design's posture
    rises = (0.06, 0.06, -0.055, -0.055)
    posed = MT.posed_steps(SMALL, rises, TREAD, [SD.stair_design(SMALL.name, x, TREAD, bands=False)
                                                 for x in rises], 2, th, dth, 0.0)  # fmt: skip
    assert len(posed) > len(deep)
    assert all(np.array_equal(a.coefficients, b.coefficients) for a, b in zip(posed[-len(deep):], deep,
                                                                              strict=True))  # fmt: skip


def _run(rises, table, state, outputs):
    ct = ComputedTorque(SMALL, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=outputs)
    return simulate(SMALL, ct, initial=state, terrain=Staircase(rises=rises, tread=TREAD, start=0.2),
                    steps=1, mu=SD.MU, contact="record")  # fmt: skip


@pytest.mark.parametrize("pre,d,none_tabulated", [((0.06, 0.06), -0.055, True), ((0.08,), -0.05, False)],
                         ids=["0.06x2,-0.055", "0.08,-0.05"])  # fmt: skip
def test_a_deep_transition_is_clean_with_a_clean_descent_after_it(pre, d, none_tabulated):
    """From the climbs' post-impact state onto a deep descent (pairs of benchmarks/deep_transits.py's
    cover): a row of ``DEEP_TRANSITS`` is clean, with a clean descent among the next step's candidates from
    where it lands (``_mixed_cross.next_tables``); from two 0.06 m climbs onto -0.055 m no tabulated
    transition (``TRANSITS`` + ``LATE_TRANSITS``) at the descent design's own touchdown posture is clean."""
    rises = (*pre, d, d, d)
    j = len(pre)
    st, outputs = _state_on_top(pre)
    w = 0.1 * SMALL.total_mass * SMALL.gravity
    own = SD.stair_design(SMALL.name, d, TREAD, bands=False)
    tabulated = MS._transit_tables(SMALL, d, TREAD, own, st.theta, st.dtheta, MS.TRANSITS + MS.LATE_TRANSITS)
    clean = [MS._clean_margin(_run(rises, t, st, outputs), rises, TREAD, j + 1, w) for t in tabulated]
    assert tabulated and (not none_tabulated or all(c is None for c in clean))
    designs = [SD.stair_design(SMALL.name, x, TREAD, bands=False) for x in rises]
    pairs = 0
    for table in MT.family_steps(SMALL, rises, TREAD, j, st.theta, st.dtheta):
        r = _run(rises, table, st, outputs)
        if MS._clean_margin(r, rises, TREAD, j + 1, w) is None:
            continue
        nxt, tables = MX.next_tables(SMALL, rises, TREAD, designs, j + 1, r, st)
        pairs += any(MS._clean_margin(_run(rises, t, nxt, outputs), rises, TREAD, j + 2, w) is not None
                     for t in tables)  # fmt: skip
    assert pairs >= 1
    assert np.all(np.isfinite(np.asarray(MT.DEEP_TRANSITS, float)))


def test_a_grid_row_refused_before_plans_under_the_default_budget_and_walks():
    """(0.04, 0.04, -0.07, -0.07): refused by every retry before D115 (no start's transition clean alone for
    D91's cross tier); with the deep transitions the second search plans it (~100 new simulated steps)."""
    from test_mixed_cross import _margins_positive, _walk
    from test_stair_designs import _check_walk

    rises = (0.04, 0.04, -0.07, -0.07)
    MS._mixed_plan.cache_clear()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)
        _margins_positive(_check_walk(_walk(plan, rises), rises))
    finally:
        MS._mixed_plan.cache_clear()
