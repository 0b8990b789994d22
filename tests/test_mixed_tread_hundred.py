"""A 100-stair random staircase at another tabulated tread (docs/decisions.md D161 (long100tread)).

Until D161 the 100-stair draws were measured only at tzafestas-small's 0.362 m and tzafestas-human's 0.533 m
(D116); at the other tabulated treads the default draws (``VERIFIED_DRAWS``) were verified at 50 stairs
(D143, D147, D148). D161 measured seeds 0-3 of 100 stairs at each of them
(``benchmarks/mixed_region.py --steps 100 --seeds 0-3 --model M --tread T --sign=...``). The slow test walks
the cheapest draw that held with more than one rise in its range (the small biped's uniform climbs at 0.35 m,
seed 1: plain, 0.9 s of CPU; the 0.30 m and the human's 0.47 m descents are one rise, -0.01 m, repeated),
checked on the simulated trajectory (computed torque, the exact model, mu = 0.66) by
test_stair_designs._check_walk: every impact admissible (Chevallereau et al. 2004, eq. (20), (23) recomputed
from the recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the
swing foot never below the staircase.
"""

import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import mixed_staircase as MS
from stair_checks import walk_plan
from test_stair_designs import _check_walk

MODEL, TREAD, SEED = "tzafestas-small", 0.35, 1


@pytest.mark.slow
def test_a_hundred_stair_climb_at_0_35_m_plans_under_the_planner_s_budget_and_walks():
    """D161: the 100-stair default draw of uniform climbs at 0.35 m (0.05 ... 0.12 m, its table) planned cold
    under the planner's own retry budget for 100 stairs, and walked clean on the exact model."""
    biped = models.get(MODEL)
    rises = MS.random_staircase(MODEL, TREAD, 100, seed=SEED, sign=1)
    assert len(rises) == 100 and min(rises) <= 0.052 and max(rises) >= 0.118, (min(rises), max(rises))
    MS._mixed_plan.cache_clear()  # cold, as measured
    plan = MS.mixed_staircase_gait(biped, rises, TREAD)
    assert MB.LAST[0].spent <= MB.LAST[0].limit, dict(MB.LAST[0].by)
    m = _check_walk(walk_plan(biped, plan, rises, TREAD), rises, tread=TREAD, model=biped)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
