"""tzafestas-human's uniformly random climbs at tread 0.533 m widened to 0.02 ... 0.14 m (docs/decisions.md
D136 (climbs); 0.04 ... 0.13 m since D116 (humanmix)).

``RANDOM_CLIMB_LOWEST`` and ``RANDOM_CLIMB_HIGHEST`` ("tzafestas-human", 533) are where all ten 50-step
staircases of seeds 0-9 (and the 100-step ones of seeds 0-3) planned cold under the planner's own retry
budget and walked clean (``benchmarks/mixed_region.py --model tzafestas-human --tread 0.533 --sign=1``). The
1 cm random walks of climbs share the constants; tests/test_mixed_human.py walks both kinds as drawn by the
constants. Here the measured edges are pinned (drawn with ``lowest=`` / ``highest=``, not the constants),
and the uniform draws, which need the climbs' retries, are checked to plan without the last of them (the
stopped design rises, D82's addendum; D136's measurement: the paced retry, at one seed the jump retry)
before their walk. Every walk is checked on the simulated
trajectory (computed torque, lambda = 150, the exact model, mu = 0.66) by test_stair_designs._check_walk:
each impact admissible (Chevallereau et al. 2004, eq. (20), (23) recomputed from the recorded impulse), the
reaction inside the cone, no contact event, every foot on its own tread, the swing foot never below the
staircase.
"""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import mixed_staircase as MS
from stair_checks import walk_plan
from test_stair_designs import _check_walk

NAME, TREAD = "tzafestas-human", 0.533
KEY = (NAME, 533)
HUMAN = models.get(NAME)
#: The uniform climbs' range measured in D136 (50 steps seeds 0-9, 100 steps seeds 0-3).
LOWEST, HIGHEST = 0.02, 0.14


def _uniform(seed, n=50):
    return MS.random_staircase(NAME, TREAD, n, seed=seed, sign=1, lowest=LOWEST, highest=HIGHEST)


def test_the_human_s_random_climbs_are_drawn_in_the_measured_range_past_d116_s_edges():
    """The constants are the measured range, and the ten 50-step uniform draws go past both of D116's edges
    (0.04, 0.13 m) to within 2 mm of the new ones, so the slow walks verify the widened part."""
    assert (MS.RANDOM_CLIMB_LOWEST[KEY], MS.RANDOM_CLIMB_HIGHEST[KEY]) == (LOWEST, HIGHEST)
    assert MS._drawn_range(NAME, TREAD, 1) == (LOWEST, HIGHEST)
    rises = np.concatenate([_uniform(seed) for seed in range(10)])
    assert rises.min() >= LOWEST and rises.max() <= HIGHEST
    assert rises.min() <= LOWEST + 0.002 and rises.max() >= HIGHEST - 0.002
    assert (rises < 0.04).sum() > 10 and (rises > 0.13).sum() > 10
    assert np.array_equal(rises[:50], MS.random_staircase(NAME, TREAD, 50, seed=0, sign=1))  # as drawn


def _plans_before_the_stopped_retry_and_walks_clean(rises):
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    plan = MS.mixed_staircase_gait(HUMAN, rises, TREAD)
    assert MB.LAST[0].searches[-1]["search"] in ("plain", "paced", "jump")  # no stopped retry needed
    m = _check_walk(walk_plan(HUMAN, plan, rises, TREAD), rises, tread=TREAD, model=HUMAN)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_the_human_s_uniform_climbs_in_the_widened_range_of_50_steps_plan_and_walk(seed):
    """D136: nine by the paced retry, seed 5 by the jump retry (the plain search refused at steps 2-48),
    2881-6010 new simulated steps of the 7500, 7-17 s of CPU each."""
    _plans_before_the_stopped_retry_and_walks_clean(_uniform(seed))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_the_human_s_uniform_climbs_in_the_widened_range_of_100_steps_plan_and_walk(seed):
    """D136: all four by the paced retry, 5913-9724 new simulated steps of the 15 000."""
    _plans_before_the_stopped_retry_and_walks_clean(_uniform(seed, 100))
