"""Low climbs (0.01-0.04 m, D69 (lowsmall)) in mixed staircases (docs/decisions.md D78 (lowmixed)): across the
junction of the two climb families at 0.04 <-> 0.05 m both ways, and beside descents.

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

#: Across the junction: up from the low-lean family onto the 0.05 m row's, and down from it.
UP_ACROSS = (0.03, 0.04, 0.05, 0.06)
DOWN_ACROSS = (0.05, 0.04, 0.03, 0.02)


def _margins_positive(m):
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def _refused_without_the_junction_designs(rises, match):
    """Without the retry's designs (each step its own rise's, as before D78) the staircase is refused
    where it crosses the junction: the branch row beside it is what makes it walk."""
    saved = MS._junction_designs
    MS._mixed_plan.cache_clear()
    try:
        MS._junction_designs = lambda name, tread, design_rises, designs: list(designs)
        with pytest.raises(ValueError, match=match):  # the search alone: without D82's paced retry
            MS._mixed_plan(SMALL, tuple(rises), TREAD)
    finally:
        MS._junction_designs = saved
        MS._mixed_plan.cache_clear()


def test_a_climb_across_the_junction_walks_and_without_the_branch_row_is_refused():
    _margins_positive(_check_walk(_mixed(UP_ACROSS), UP_ACROSS))
    _refused_without_the_junction_designs(UP_ACROSS, r"step 2 .onto a rise of 0.05 m from one of 0.04 m.")


def test_the_junction_designs_take_the_branch_row_only_beside_a_step_across():
    name = SMALL.name
    rises = (0.03, 0.04, 0.04, 0.05)
    designs = [SD.stair_design(name, r, TREAD) for r in rises]
    out = MS._junction_designs(name, TREAD, rises, designs)
    branch = SD._options(SD.CLIMB_BRANCHES[(name, 362)][(4, 5)][4][0], 0.04)
    assert out[:2] == designs[:2] and out[3] == designs[3]  # the step beside no crossing keeps its own
    assert out[2] == branch and out[2] != designs[2]
    assert MS._junction_designs(name, TREAD, (0.05, 0.06, -0.02), designs[:3]) == designs[:3]


@pytest.mark.slow
def test_a_descending_flight_across_the_junction_walks_and_without_the_branch_row_is_refused():
    _margins_positive(_check_walk(_mixed(DOWN_ACROSS), DOWN_ACROSS))
    _refused_without_the_junction_designs(DOWN_ACROSS, r"step \d .onto a rise of 0.0\d m from")


#: Longer flights across the junction, and low climbs beside descents (either order).
SLOW = (
    (0.02, 0.03, 0.04, 0.05, 0.06, 0.07),
    (0.07, 0.06, 0.05, 0.04, 0.03, 0.02, 0.01),
    (-0.02, 0.02, -0.01, 0.03),
    (0.03, -0.02, 0.02, -0.01),
    (-0.03, 0.02, 0.03, -0.01, 0.01, -0.02),
    (0.01, -0.01, 0.02, -0.02, 0.04, -0.03),
    (-0.04, 0.01, 0.02, 0.03, 0.04, 0.05, -0.02),
)


@pytest.mark.slow
@pytest.mark.parametrize("rises", SLOW)
def test_low_climbs_mix_with_the_rest(rises):
    _margins_positive(_check_walk(_mixed(rises), rises))


@pytest.mark.slow
def test_a_plan_the_first_search_finds_is_the_one_it_found_before():
    """A staircase crossing the junction that planned before D78 keeps its plan bit for bit: the retry's
    designs (with which it plans too, otherwise) are not used where each step's own designs plan."""
    rises = (0.06, 0.05, 0.04, 0.05, 0.06)
    MS._mixed_plan.cache_clear()
    plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)
    before = MS._mixed_search(SMALL, rises, TREAD, False)
    retry = MS._mixed_search(SMALL, rises, TREAD, True)
    same = [_same(a, b) for a, b in zip(plan.reference.tables, before.reference.tables, strict=True)]
    assert all(same) and len(same) == len(rises)
    assert not all(_same(a, b) for a, b in zip(before.reference.tables, retry.reference.tables, strict=True))


def _same(a, b):
    """Whether two steps' references (PiecewisePolynomial) are identical, bit for bit."""
    return (a.knots.shape == b.knots.shape and a.coefficients.shape == b.coefficients.shape
            and np.array_equal(a.knots, b.knots) and np.array_equal(a.coefficients, b.coefficients))
