"""Descents robust to Table III's 45 % corners (issue 18, docs/decisions.md D71 (robustdown)): the
designs searched with the corners in the objective (``ROBUST_DESIGNS``), walked on the torso-light
corner under the sliding mode and checked on the trajectory, their claim (``REGION_45_ROBUST``)
rechecked both ways, and the walk's ``--robust-design`` flag."""

import numpy as np
import pytest

import stair_checks
from bipedlab import models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE

MU = 0.66
TREAD = 0.362
SMALL = "tzafestas-small"
#: The rows this branch adds (D71); -0.01 m is D49's.
NEW = sorted((k for k in SE.ROBUST_DESIGNS if k != (SMALL, -1, 362)), key=lambda k: (k[0], k[1]))
DEEPEST = min((k for k in NEW if k[0] == SMALL), key=lambda k: k[1], default=None)


def assert_clean_descent(r, rise, steps):
    """On the simulated trajectory, recomputed from the impulses and the reaction: every touchdown one
    stair of ``rise`` down, every impact admissible, the support reaction inside the cone, no contact
    event (:func:`stair_checks.assert_contacts_clean`)."""
    stair_checks.assert_contacts_clean(r, rise, steps, MU)


def test_a_new_robust_descent_walks_the_torso_light_corner_where_the_tables_design_slips():
    """The deepest new row descends 12 stairs cleanly on the torso-light corner under the sliding mode
    of Table III's bounds (checked on the trajectory); the table's design at that rise slips there."""
    assert DEEPEST, "no robust descent beyond -0.01 m is tabulated"
    name, cm, mm = DEEPEST
    rise, small = cm / 100.0, models.get(SMALL)
    plant = SE.corner_plant(small, "torso-light")
    r = SE.simulate_case(small, rise, TREAD, SE.robust_design(SMALL, rise, TREAD), plant=plant, smc=True,
                         steps=12)  # fmt: skip
    assert_clean_descent(r, rise, 12)
    old = SE.simulate_case(small, rise, TREAD, SD.stair_design(SMALL, rise, TREAD), plant=plant, smc=True,
                           steps=12)  # fmt: skip
    assert SE.first_violation(old) is not None and SE.first_violation(old)[0] == "SLIP"


def test_the_recorded_grade_is_continuous_through_a_slip_and_the_graded_one_where_clean():
    """recorded_margin: a walk that only slips (recorded on, every step made) scores its friction margin
    (mu F_n - |F_t| over a tenth of the weight), recomputed here from the reaction; a clean walk scores
    graded_margin's."""
    small = models.get(SMALL)
    plant = SE.corner_plant(small, "torso-light")
    opts = SD.stair_design(SMALL, -0.02, TREAD)
    r = SE.simulate_case(small, -0.02, TREAD, opts, plant=plant, smc=True, steps=6)
    kinds = {e.kind.name for e in r.events if e.kind.name in SD._VIOLATIONS}
    assert kinds and kinds <= {"SLIP", "LIFTOFF"} and len(r.impacts) == 6
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    w = 0.1 * r.total_mass * r.gravity
    own = min(np.min(MU * fn[ok] - np.abs(ft[ok])), np.min(fn[ok])) / w
    events = min(e.value for k in ("slip", "liftoff") for e in r.events_of(k)) / w
    assert own < 0.0 and events < 0.0
    assert SE.recorded_margin(r, -0.02, TREAD, 6) == pytest.approx(min(own, events) - 0.05, rel=1e-12)
    assert SE.graded_margin(r, -0.02, TREAD, 6) < -1.0  # the step count's grade: flat across a slip's size
    clean = SE.simulate_case(small, -0.02, TREAD, opts, steps=6)
    assert SD.clean(clean, -0.02)
    assert SE.recorded_margin(clean, -0.02, TREAD, 6) == SE.graded_margin(clean, -0.02, TREAD, 6)


def test_the_robust_rows_interpolate_only_where_the_midpoint_was_walked():
    """Strictly inside a span of ROBUST_INTERPOLATED the design is the rows' linear interpolation, value by
    value, the starting push too: a row that stores none takes the push its own walk uses (the one
    starting_push validates for it on the nominal model); between other rows 1 cm apart it is refused."""
    assert SE.ROBUST_SEARCHED[:len(SD.DESCENT_SEARCHED)] == SD.DESCENT_SEARCHED
    for name, lo, hi, mm in SE.ROBUST_INTERPOLATED:
        biped, ends = models.get(name), []
        for c in (lo, hi):
            own = SE.robust_design(name, c / 100.0, mm / 1000.0)
            push = own.get("start_rate")
            if push is None:  # what its walk is planned with (stair_designs._gait)
                push = SD.starting_push(biped, c / 100.0, mm / 1000.0, tuple(sorted(own.items())))
            ends.append({"yield_fraction": 0.0, "start_load": 1.0, **own, "start_rate": push})
        mid = SE.robust_design(name, (lo + 0.25 * (hi - lo)) / 100.0, mm / 1000.0)
        assert set(mid) == set(SE.ROBUST_SEARCHED)
        for k in mid:
            assert mid[k] == pytest.approx(0.75 * ends[0][k] + 0.25 * ends[1][k], abs=1e-12), k
    # the spans follow the asked biped's own rows (before D146 they trailed the other biped's)
    own_spans = (r"rise -0.015 m.*tzafestas-small at tread 0.362 m: [^;]* "
                 r"\(interpolated between: .*-0.02 to -0.03 m")
    with pytest.raises(ValueError, match=own_spans):
        SE.robust_design(SMALL, -0.015, TREAD)
    with pytest.raises(ValueError, match="no design robust"):
        SE.robust_design(SMALL, -0.035, TREAD)  # two families: the midpoint does not walk


def test_the_walk_flag_refuses_a_rise_with_no_robust_design_naming_it_and_the_rows(tmp_path, capsys):
    from bipedlab.cli import main

    code = main(["walk", "--terrain", "stairs", "--stair-height=-0.07", "--robust-design", "--steps", "1",
                 "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2, err
    assert "no design robust to the 45 % corners at tzafestas-small rise -0.07 m, tread 0.362 m" in err
    assert "tabulated: tzafestas-small at tread 0.362 m: -0.01, -0.02" in err
    code = main(["walk", "--terrain", "stairs", "--stair-height=-0.01,-0.02", "--robust-design", "--steps",
                 "1", "--out", str(tmp_path / "y"), "--quiet", "--no-animation"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "the robust designs are for a uniform flight of stairs" in err, err


def test_the_gait_option_plans_what_the_robust_walks_were_measured_with():
    """gait_options={"robust_design": True} (the flag's) gives the plan simulate_case walks: the same
    reference tables, hence the same walk."""
    from bipedlab.scenario import Scenario

    name, cm, _ = DEEPEST or (SMALL, -1, 362)
    rise, small = cm / 100.0, models.get(SMALL)
    sc = Scenario(model=SMALL, terrain="stairs", stair_height=rise, gait_options={"robust_design": True},
                  steps=3)  # fmt: skip
    plan = sc.gait_plan(cache=False)
    own = SD._gait(small, rise, TREAD, SE.robust_design(SMALL, rise, TREAD))
    assert np.array_equal(plan.theta0, own.theta0) and np.array_equal(plan.dtheta0, own.dtheta0)
    assert np.array_equal(plan.reference.packed(), own.reference.packed())
    with pytest.raises(ValueError, match="robust_design takes no other gait option"):
        Scenario(model=SMALL, terrain="stairs", stair_height=rise, steps=3,
                 gait_options={"robust_design": True, "step_time": 0.4}).gait_plan(cache=False)  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("key", NEW)
def test_every_new_robust_descent_walks_exactly_the_corners_it_claims_and_60_on_the_exact_model(key):
    """REGION_45_ROBUST both ways (20 stairs under SMC at 45 %: clean on each claimed corner, not on the
    others) and the row's 60-step walk on the exact model under CT clean with a positive margin."""
    name, cm, mm = key
    rise, tread, biped = cm / 100.0, mm / 1000.0, models.get(name)
    opts = SE.robust_design(name, rise, tread)
    for p in SE.CORNERS:
        r = SE.simulate_case(biped, rise, tread, opts, plant=SE.corner_plant(biped, p), smc=True)
        assert SD.clean(r, rise) == (p in SE.REGION_45_ROBUST[key]), p
        if p in SE.REGION_45_ROBUST[key]:
            assert_clean_descent(r, rise, 20)
    r = SE.simulate_case(biped, rise, tread, opts, steps=SD.VERIFY_STEPS)
    assert_clean_descent(r, rise, SD.VERIFY_STEPS)
    assert SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS) > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("span", sorted(SE.ROBUST_INTERPOLATED))
def test_every_interpolated_midpoint_walks_all_four_corners(span):
    """The midpoint of each interpolated span descends 20 stairs cleanly on the exact model under CT and on
    every 45 % corner under SMC (checked on the trajectory)."""
    name, lo, hi, mm = span
    rise, small = (lo + hi) / 200.0, models.get(name)
    opts = SE.robust_design(name, rise, mm / 1000.0)
    for label, plant, smc in SE.cases(small):
        r = SE.simulate_case(small, rise, mm / 1000.0, opts, plant=plant, smc=smc)
        assert SD.clean(r, rise), label
        assert_clean_descent(r, rise, 20)
