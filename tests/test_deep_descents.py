"""tzafestas-small below its deepest descent row (-0.07 m, tread 0.362 m): what binds, measured (D85).

Continued from the -0.07 m row with the stance knee kept on the periodic step's stance rate
(``benchmarks/stair_designs.py --deep``), the periodic step walks clean to -0.085 m, so friction on it
(|F_t|/F_n 0.56 of mu = 0.66 at -0.08 m) is not the limit; the starting step from the upright posture is:
its stance knee yields from straight to the held posture's bend (0.93 rad at -0.075 m, 0.98 at -0.08 m)
and unloads the stance foot, the more the deeper. Each claim of the refusal's words (``DESCENT_LIMIT``)
is checked here on a simulated walk of the designs the searches found.
"""

import numpy as np
import pytest

import stair_checks
from bipedlab import cli, models
from bipedlab.gaits import stair_designs as SD

SMALL, TREAD = "tzafestas-small", 0.362
#: The searches' best designs (DESCENT_SEARCHED and the starting push, rounded to 4 decimals, D85):
#: -0.075 m on the 20-step walk and 3 steps on the periodic step (its 60-step walk: one 0.3 mm scuff);
#: -0.08 m to -0.09 m on the periodic step alone, each continued from the one before.
DEEP = {
    -0.075: (0.1257, 0.4948, 0.4489, 0.7914, 1.2485, 0.4225, 1.4135, 0.9285, 0.3076, 0.6375),
    -0.08: (0.1389, 0.4939, 0.4548, 0.8176, 1.2605, 0.4245, 1.4107, 0.9786, 0.3151, 0.6225),
    -0.085: (0.1495, 0.4934, 0.4595, 0.8191, 1.3121, 0.4267, 1.4107, 1.0198, 0.3166, 0.6205),
    -0.09: (0.149, 0.5006, 0.4615, 0.8198, 1.3068, 0.4242, 1.4104, 1.0594, 0.3154, 0.6216),
}


def _design(rise):
    if rise == -0.07:
        return SD.STAIR_TABLE[SD._key(SMALL, rise, TREAD)][0]
    return DEEP[rise]


def _starting_step_least_load(rise):
    """The least normal force (N) under the stance foot through the starting step, and the walk."""
    r = SD.simulate_design(models.get(SMALL), rise, TREAD, SD._options(_design(rise), rise), steps=3)
    fn = r.reaction[:, 1]
    first = np.isfinite(fn) & (r.t < r.impacts[0].time)
    return float(fn[first].min()), r


@pytest.mark.parametrize("rise", [-0.075, -0.08, -0.10])
def test_a_descent_below_the_table_is_refused_naming_what_binds(rise):
    with pytest.raises(ValueError) as e:
        SD.stair_design(SMALL, rise, TREAD)
    words = str(e.value)
    assert "descends 0 to -0.07 m at tread 0.362 m" in words
    assert SD.DESCENT_LIMIT[(SMALL, 362)] in words
    assert "the starting step from the upright posture, not the periodic step" in words


def test_the_cli_refuses_it_before_the_walk(capsys):
    assert cli.main(["walk", "--terrain", "stairs", "--stair-height=-0.08", "--steps", "3"]) == 2
    assert "the starting step from the upright posture, not the periodic step" in capsys.readouterr().err


def test_the_periodic_step_at_0_08_m_down_walks_clean_within_the_friction_cone():
    """3 steps started on the -0.08 m design's periodic step, checked on the trajectory: every impact
    admissible, the reaction inside the cone at mu = 0.66, no contact event, the swing foot over the
    stance tread's nose by the table's 5 mm, and the friction it uses well short of mu."""
    M = models.get(SMALL)
    r = SD.simulate_cycle(M, -0.08, TREAD, SD._options(DEEP[-0.08], -0.08))
    stair_checks.assert_contacts_clean(r, -0.08, SD.CYCLE_STEPS, SD.MU)
    assert SD.nose_clearance(r, TREAD) > SD.NOSE_CLEARANCE
    assert SD.walk_margin(r, -0.08, TREAD, SD.CYCLE_STEPS) > SD.MIN_MARGIN
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.max(np.abs(ft[ok]) / fn[ok]) < 0.6  # of mu = 0.66 (measured 0.558)


def test_the_starting_step_unloads_the_stance_foot_the_deeper_it_goes():
    """The refusal's claim: the least normal force of the starting step falls with the depth (17 N at
    -0.07 m, the table's row, 10 N at -0.075 m, 1.5 N at -0.08 m, of the weight's 292 N), and at -0.08 m
    the stance foot slips in the starting step and the walk does not make its third stair."""
    loads = {}
    for rise in (-0.07, -0.075, -0.08):
        loads[rise], r = _starting_step_least_load(rise)
    weight = r.total_mass * r.gravity
    assert loads[-0.07] > loads[-0.075] > loads[-0.08] > 0.0
    assert loads[-0.075] < 0.05 * weight and loads[-0.08] < 0.01 * weight
    assert [e.step for e in r.events_of("slip")][:1] == [0]
    assert not SD.clean(r, -0.08) or len(r.impacts) < 3


def test_at_0_075_m_only_the_first_steady_step_scuffs():
    """The nearest the family came: at -0.075 m the walk's only contact event in its first steps is a
    scuff of the upper tread's edge by the first steady step, under 1 mm deep."""
    _, r = _starting_step_least_load(-0.075)
    kinds = {k for k in stair_checks.EVENTS if r.events_of(k)}
    assert kinds == {"scuff"}
    scuffs = r.events_of("scuff")
    assert [e.step for e in scuffs] == [1] and -0.001 < scuffs[0].value < 0.0
    assert all(i.admissible for i in r.impacts) and len(r.impacts) == 3


def test_the_periodic_step_walks_to_0_085_m_and_scuffs_at_0_09_m():
    """The periodic step's own limit: at -0.085 m clean (margin 0.15, its least normal force 21 N), at
    -0.09 m the swing foot scuffs the upper tread's edge at every step (4.4 mm deep)."""
    M = models.get(SMALL)
    r = SD.simulate_cycle(M, -0.085, TREAD, SD._options(DEEP[-0.085], -0.085))
    stair_checks.assert_contacts_clean(r, -0.085, SD.CYCLE_STEPS, SD.MU)
    assert SD.walk_margin(r, -0.085, TREAD, SD.CYCLE_STEPS) > SD.MIN_MARGIN
    r = SD.simulate_cycle(M, -0.09, TREAD, SD._options(DEEP[-0.09], -0.09))
    scuffs = r.events_of("scuff")
    assert [e.step for e in scuffs] == list(range(SD.CYCLE_STEPS))
    assert all(-0.006 < e.value < -0.003 for e in scuffs)


def test_the_nearest_design_at_0_075_m_misses_the_table_by_one_scuff_in_60_steps():
    """-0.075 m, 60 steps: every impact admissible, one contact event, the 0.3 mm scuff of step 1."""
    r = SD.simulate_design(models.get(SMALL), -0.075, TREAD, SD._options(DEEP[-0.075], -0.075),
                           steps=SD.VERIFY_STEPS)  # fmt: skip
    assert len(r.impacts) == SD.VERIFY_STEPS and all(i.admissible for i in r.impacts)
    events = [e for k in stair_checks.EVENTS for e in r.events_of(k)]
    assert [(e.kind.name, e.step) for e in events] == [("SCUFF", 1)]
    assert -0.0005 < events[0].value < 0.0
