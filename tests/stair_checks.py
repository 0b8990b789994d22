"""Checks of a stair walk on its simulated trajectory, shared by the stair tests.

Each is recomputed from what the run recorded (the impulses, the trailing foot's velocity, the
reaction, the feet), not read from the run's own flags alone.
"""

import numpy as np
import pytest

from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.terrain import Staircase

#: The contact events a clean walk records none of.
EVENTS = ("slip", "liftoff", "scuff", "penetration", "trip", "inadmissible_impact")

#: The kinds of seeded random staircase (mixed_staircase.VERIFIED_DRAWS' names) and the arguments of
#: random_staircase that draw each (tests/test_mixed_human.py, tests/test_mixed_treads.py).
KINDS = {
    "descents": dict(sign=-1),
    "descent walks": dict(sign=-1, step=0.01),
    "climbs": dict(sign=1),
    "climb walks": dict(sign=1, step=0.01),
    "flights": dict(sign=0),
    "walk of both signs": dict(sign=0, flight=None),
}


def assert_contacts_clean(r, rise, steps, mu):
    """Every touchdown one stair of ``rise``; every impact admissible (impulse upward and inside the cone
    at ``mu``, the trailing foot lifting off: Chevallereau et al. 2004, eq. (20), (23)); the support
    reaction upward and inside the cone throughout; no contact event."""
    assert r.status.success and r.n_steps == steps, r.status
    assert [i.step_height for i in r.impacts] == pytest.approx([rise] * steps, abs=1e-9)
    for i in r.impacts:
        ix, iy = i.impulse[0], i.impulse[1]
        assert iy > 0.0 and abs(ix) < mu * iy, (ix, iy)
        assert i.trailing_foot_velocity[1] > 0.0
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < mu * fn[ok])
    for kind in EVENTS:
        assert not r.events_of(kind), kind


def assert_on_treads(r, steps, tread, clear, start=0.2):
    """Each touchdown on its own tread (stairs from ``start``), ``clear`` (m) from its riser and nose."""
    edges = start + tread * np.arange(steps)
    x = np.array([i.foot[0] for i in r.impacts])
    assert np.all(x > edges + clear) and np.all(x < edges + tread - clear), x - edges


def assert_over_staircase(r, rise, steps, tread, model, start=0.2):
    """The swing foot never below the staircase (sampled every 5th record) and clear of its corners
    (:data:`~bipedlab.gaits.mixed_staircase.CORNER_CLEARANCE`); going down, over the stance tread's nose."""
    stairs = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=start)
    gaps = []
    for k in range(0, len(r.t), 5):
        if r.step[k] < steps:
            foot = r.foot[k] + model.swing_foot(r.theta[k], int(r.stance[k]))
            gaps.append(foot[1] - stairs.height(foot[0]))
    assert min(gaps) > -1e-6
    assert SD.corner_clearance(r, (rise,) * (steps + 2), tread) > MS.CORNER_CLEARANCE
    if rise < 0.0:
        assert SD.nose_clearance(r, tread) > 0.0


def assert_clean_flight(r, rise, steps, tread, model, mu):
    """The whole check of a uniform flight on its trajectory: completed, every foot at its stair's height,
    :func:`assert_contacts_clean`, each touchdown 2 cm inside its tread, :func:`assert_over_staircase`."""
    assert r.status.name == "COMPLETED_STEPS", r.status
    assert [i.foot[1] for i in r.impacts] == pytest.approx(list(rise * np.arange(1, steps + 1)), abs=1e-9)
    assert_contacts_clean(r, rise, steps, mu)
    assert_on_treads(r, steps, tread, 0.02)
    assert_over_staircase(r, rise, steps, tread, model)


def assert_corners_as_claimed(name, rise, tread, options, claimed, steps=20):
    """Table III's 45 % corners measured both ways: each corner in ``claimed`` walks ``steps`` stairs
    clean under the sliding mode (:func:`~bipedlab.gaits.stair_envelope.cases`), each other one does not."""
    from bipedlab import models
    from bipedlab.gaits import stair_envelope as SE

    M = models.get(name)
    for label, plant, smc in SE.cases(M)[1:]:
        r = SE.simulate_case(M, rise, tread, options, plant=plant, smc=smc, steps=steps)
        walks = SD.clean(r, rise) and len(r.impacts) == steps
        assert walks == (label.split()[1] in claimed), (name, rise, tread, label)


def assert_row_at_its_margin(model, rise, tread, row, check):
    """A held near-level row ``(x, margin)`` walks the table's 60 stairs at its stored margin (to 1e-4),
    at least :data:`~bipedlab.gaits.stair_designs.MIN_MARGIN`, and passes ``check(r, rise, steps)``."""
    x, margin = row
    r = SD.simulate_design(model, rise, tread, SD._options(x, -1.0), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m >= SD.MIN_MARGIN
    check(r, rise, SD.VERIFY_STEPS)


def assert_clean_descent(r, rise, tread, steps=20, mu=0.66):
    """On the simulated trajectory going down: every touchdown one stair down on its tread 1 cm clear of
    riser and nose, every impact admissible, the reaction inside the cone, no contact event
    (:func:`stair_checks.assert_contacts_clean`), and the swing foot 5 mm clear of the stance tread's
    nose (the table's :data:`~bipedlab.gaits.stair_designs.NOSE_CLEARANCE`)."""
    assert_contacts_clean(r, rise, steps, mu)
    assert SD.nose_clearance(r, tread) >= SD.NOSE_CLEARANCE
    assert_on_treads(r, steps, tread, 0.01)


def scenario_walk(name, rise, steps=20):
    """``steps`` stairs of ``rise`` walked by ``name`` through :class:`bipedlab.Scenario` (the command line's
    path), every contact event recorded."""
    from bipedlab import Scenario

    s = Scenario(model=name, terrain="stairs", stair_height=rise, stair_count=steps + 2, steps=steps)
    return s.run(contact="record")


def stride(r, n=3):
    """The mean step length of the last ``n`` touchdowns (m): the settled stride."""
    return float(np.mean([i.step_length for i in r.impacts[-n:]]))


def walk_plan(model, plan, rises, tread, mu=0.66):
    """A mixed staircase's ``plan`` walked as ``bipedlab walk`` walks it: computed torque at the table's
    bandwidth on the exact ``model``, the staircase ``rises`` at ``tread`` (m) from x = 0.2 m, every contact
    event recorded."""
    from bipedlab.control.computed_torque import ComputedTorque
    from bipedlab.sim import simulate
    from bipedlab.sim.simulate import InitialState

    ct = ComputedTorque(model, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
    return simulate(model, ct, initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)),
                    terrain=Staircase(rises=tuple(rises), tread=tread, start=0.2), steps=len(rises), mu=mu,
                    contact="record")  # fmt: skip
