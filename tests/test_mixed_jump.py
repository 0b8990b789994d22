"""A same-sign jump searched over two steps at once (docs/decisions.md D99 (jumpclimb)): the jump tier of a
refused staircase of climbs' last retry (bipedlab.gaits._mixed_jump).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import pytest

from bipedlab.control.computed_torque import ComputedTorque
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import _mixed_jump as MJ
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.planning import PlanRefused
from bipedlab.sim import simulate
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Staircase
from test_stair_designs import SMALL, TREAD, _check_walk

NAME = "tzafestas-small"


def _margins_positive(m):
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def _walk(plan, rises):
    """The plan walked as ``bipedlab walk`` walks it (computed torque on the exact model, mu = 0.66)."""
    ct = ComputedTorque(SMALL, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
    return simulate(SMALL, ct, initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)),
                    terrain=Staircase(rises=rises, tread=TREAD, start=0.2), steps=len(rises), mu=SD.MU,
                    contact="record")  # fmt: skip


def test_jumps_and_the_climbs_the_retry_aims_at():
    rises = (0.03, 0.031, 0.09, 0.085, 0.02, 0.021, 0.022)
    jumps = [False, False, True, False, True, False, False]
    assert [MJ.is_jump(rises, j) for j in range(len(rises))] == jumps
    # the jump and the climb before it (a jump no candidate lands clean is chosen for by the step before),
    # never the starting step nor the last one (no step after it to pair with)
    assert [MJ.near_jump(rises, j) for j in range(len(rises))] == [False, True, True, True, True, False,
                                                                   False]  # fmt: skip
    assert MJ.aims(rises, 4) == {2, 3, 4} and MJ.aims(rises, 6) == {4} and MJ.aims(rises, -1) == frozenset()
    assert MJ.aims(rises, 6, before=4) == {2, 3, 4}
    assert not MJ.is_jump((0.05, -0.05), 1)  # a change of sign is the cross tier's (D91), not a jump
    # a 1 cm random walk has no jump: the retry refuses it as it was, simulating nothing
    walk = MS.random_staircase(NAME, TREAD, 50, seed=2, sign=1, step=0.01, lowest=0.01)
    refused = PlanRefused("mixed staircase ...: step 3 (onto a rise of 0.02 m from one of 0.02 m) would slip")
    with pytest.raises(PlanRefused) as e:
        MJ.retry(SMALL, walk, TREAD, refused)
    assert e.value is refused
