"""The 45 % corners on stairs (issue 18, docs/decisions.md D49 (corners)): why the torso corners fail,
checked against a perfect law, and the design robust to all four corners where one was found."""

import numpy as np
import pytest

import stair_checks
from bipedlab import models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE

MU = 0.66
TREAD = 0.362
SMALL = "tzafestas-small"


def assert_clean_walk(r, rise, tread=TREAD, steps=20):
    """On the simulated trajectory: every touchdown one stair of ``rise``, every impact admissible, the
    reaction inside the cone, no event (:func:`stair_checks.assert_contacts_clean`)."""
    stair_checks.assert_contacts_clean(r, rise, steps, MU)


def test_a_perfect_law_fails_the_torso_corners_as_the_sliding_mode_does_at_10_cm():
    """The failure is the reference's on that plant, not the law's: computed torque with the corner's own
    model (tracking exact to integration) fails in the same step, the same way, as the sliding mode
    with Table III's bounds, while both walk the exact model."""
    small = models.get(SMALL)
    light = SE.corner_diagnosis(small, 0.10, TREAD, "torso-light")
    assert light["exact"] is None
    assert light["smc"][:2] == light["ideal"][:2] == ("INADMISSIBLE_IMPACT", 1)
    # the first touchdown lands with the stance leg further over, so the trailing foot is pushed down
    for law in ("smc_impact", "ideal_impact"):
        assert light[law]["liftoff"] < 0.0 < light["exact_impact"]["liftoff"]
        assert light[law]["theta1"] - light["exact_impact"]["theta1"] > 0.02
    # both laws land within a millimetre of each other: the tracking is not what differs
    assert abs(light["smc_impact"]["stride"] - light["ideal_impact"]["stride"]) < 1e-3
    heavy = SE.corner_diagnosis(small, 0.10, TREAD, "torso-heavy")
    assert heavy["smc"][:2] == heavy["ideal"][:2] == ("SLIP", 1)
    assert heavy["ideal_normal"] < 0.05  # the normal force all but vanishes after the first impact
    exact = SE.simulate_case(small, 0.10, TREAD, SD.stair_design(SMALL, 0.10, TREAD))
    fn = exact.reaction[:, 1]
    assert np.nanmin(fn) / (exact.total_mass * exact.gravity) > 0.1


def test_a_uniform_corner_walks_the_exact_models_motion_under_a_perfect_law():
    """Every mass and inertia times 1.45 scales D, h and G alike: with the plant's own model computed
    torque walks the exact model's trajectory (the free stance-leg angle included) to rounding, with
    the reaction times 1.45; a change of the torso/legs ratio (torso-heavy) changes the motion."""
    small = models.get(SMALL)
    opts = SD.stair_design(SMALL, 0.10, TREAD)
    exact = SE.simulate_case(small, 0.10, TREAD, opts, steps=4)
    for pattern, same in (("heavy", True), ("torso-heavy", False)):
        plant = SE.corner_plant(small, pattern)
        r = SE.simulate_case(small, 0.10, TREAD, opts, plant=plant, steps=4, estimate=plant)
        n = min(len(r.t), len(exact.t))
        gap = np.max(np.abs(r.theta[:n] - exact.theta[:n]))
        if same:
            assert len(r.t) == len(exact.t) and gap < 1e-9, gap
            ok = np.isfinite(exact.reaction[:, 1])
            assert np.allclose(r.reaction[ok], 1.45 * exact.reaction[ok], rtol=1e-8, atol=1e-6)
        else:
            assert gap > 1e-2, gap


def test_the_robust_descent_walks_the_torso_light_corner_where_the_tables_design_slips():
    """-0.01 m: the design searched with the corners in the objective descends 20 stairs cleanly on the
    torso-light corner under the sliding mode; the table's design slips in step 1 there."""
    small = models.get(SMALL)
    plant = SE.corner_plant(small, "torso-light")
    r = SE.simulate_case(small, -0.01, TREAD, SE.robust_design(SMALL, -0.01, TREAD), plant=plant, smc=True)
    assert_clean_walk(r, -0.01)
    old = SE.simulate_case(small, -0.01, TREAD, SD.stair_design(SMALL, -0.01, TREAD), plant=plant, smc=True)
    assert SE.first_violation(old)[:2] == ("SLIP", 1)


def test_the_robust_search_goes_down_on_the_descents_parameters_with_the_nose_clearance():
    """search_robust at a negative rise searches DESCENT_SEARCHED and scores the exact case by the
    lesser of its graded margin and the nose clearance's (a descent's own search, D44)."""
    small = models.get(SMALL)
    warm = SE.ROBUST_DESIGNS[(SMALL, -1, 362)][0]
    which = SE.cases(small)[:1]
    x, worst, n, _ = SE.search_robust(small, -0.01, TREAD, warm, steps=4, maxiter=4, which=which)
    assert len(x) == len(SD.DESCENT_SEARCHED) and n <= 5
    opts = dict(zip(SD.DESCENT_SEARCHED, (float(v) for v in x), strict=True))
    (m, _, r), = SE.case_margins(small, -0.01, TREAD, opts, steps=4, which=which).values()
    nose = (SD.nose_clearance(r, TREAD) - SD.NOSE_CLEARANCE) / SD.NOSE_CLEARANCE
    assert worst == pytest.approx(min(m, nose), abs=1e-12)


def test_a_robust_design_outside_the_table_is_refused_naming_what_is_tabulated():
    words = r"no design robust .* rise -0.07 m.*tabulated: tzafestas-small at tread 0.362 m: -0.01, "
    with pytest.raises(ValueError, match=words):
        SE.robust_design(SMALL, -0.07, TREAD)
    with pytest.raises(ValueError, match="no design robust"):
        SE.robust_design(SMALL, -0.012, TREAD)  # not a whole centimetre: not the -0.01 m entry


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(SE.ROBUST_DESIGNS))
def test_every_robust_design_walks_exactly_the_corners_it_claims(key):
    """Both ways: the claimed corners descend (or climb) 20 stairs cleanly, the others do not; the exact
    model 60 under CT with a positive margin; the stored worst margin recomputed."""
    name, cm, mm = key
    rise, tread = cm / 100.0, mm / 1000.0
    M = models.get(name)
    opts = SE.robust_design(name, rise, tread)
    got = SE.case_margins(M, rise, tread, opts, steps=20)
    for label, (_, ok, r) in got.items():
        claimed = label == "CT exact" or label.removeprefix("SMC ") in SE.REGION_45_ROBUST[key]
        assert ok == claimed, label
        if claimed:
            assert_clean_walk(r, rise, tread)
    assert min(v for v, _, _ in got.values()) == pytest.approx(SE.ROBUST_DESIGNS[key][1], abs=1e-3)
    r = SD.simulate_design(M, rise, tread, opts, steps=SD.VERIFY_STEPS)
    assert SD.clean(r, rise) and SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS) > 0.0
    if rise < 0.0:
        assert SD.nose_clearance(r, tread) > SD.NOSE_CLEARANCE


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(SE.TORSO_FAILURES))
def test_the_torso_corners_fail_as_recorded_and_a_perfect_law_fails_them_too(key):
    """Every torso corner REGION_45 leaves out at a tabulated rise: its first violation under SMC is the
    recorded one, and computed torque with the corner's own model does not walk it either."""
    name, cm, mm = key
    rise, tread = cm / 100.0, mm / 1000.0
    for pattern, (kind, step) in SE.TORSO_FAILURES[key].items():
        assert pattern not in SE.REGION_45[key]
        d = SE.corner_diagnosis(models.get(name), rise, tread, pattern)
        assert d["exact"] is None
        assert d["smc"][:2] == (kind, step), (pattern, d["smc"])
        assert d["ideal"] is not None, pattern
    walked = {c for c in ("torso-heavy", "torso-light") if c in SE.REGION_45[key]}
    assert walked | set(SE.TORSO_FAILURES[key]) == {"torso-heavy", "torso-light"}


@pytest.mark.slow
def test_the_uniform_corners_left_out_of_the_45_percent_region_walk_under_a_perfect_law():
    """The heavy/light cases REGION_45 leaves out (tzafestas-small, tread 0.362 m) are the law's: computed
    torque with the corner's own model walks each 20 stairs cleanly where the sliding mode does not."""
    small = models.get(SMALL)
    out = [(h, c) for h in SD.tabulated(SMALL, TREAD) + SD.tabulated(SMALL, TREAD, sign=-1)
           for c in ("heavy", "light") if c not in SE.REGION_45[SD._key(SMALL, h, TREAD)]]  # fmt: skip
    assert len(out) >= 6
    for h, c in out:
        plant = SE.corner_plant(small, c)
        r = SE.simulate_case(small, h, TREAD, SD.stair_design(SMALL, h, TREAD), plant=plant, estimate=plant)
        assert_clean_walk(r, h)
