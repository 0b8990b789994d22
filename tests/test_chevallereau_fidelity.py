"""Chevallereau et al. (2004), issue 20 items 8-12: finite-time convergence off the path in the
hybrid simulation, the touchdown value of s, the torque-limit case of §V.C, the testbed's
parameters and where the modelling-error study's largest errors are.

Quick forms run in CI; the full studies are behind ``-m slow``. Where we do not reproduce the
paper's number, the test pins what we measured (docs/reproductions/chevallereau.md says why).
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models, studies
from bipedlab.analysis import CyclicAnalysis
from bipedlab.paths import reference_path
from bipedlab.studies import chevallereau_fidelity as fid
from bipedlab.studies.chevallereau import CONTROL_PERIOD

RABBIT = models.get("rabbit")


@pytest.fixture(scope="module")
def analysis():
    return CyclicAnalysis(RABBIT, reference_path(), n=401)


def _rows(res):
    return {r.quantity: r for r in res.rows}


# -- item 10: the torque case of §V.C ----------------------------------------------------------
def test_torque_on_path_is_the_simulated_law(analysis):
    """tau = J s_dot(k)^2 + L from the analysis against the torques the simulated law applies
    from an exact start (an independent computation: the controller's (30) in the simulator)."""
    p = reference_path()
    sd = analysis.sdot_cycle
    from bipedlab.control.time_scaling import TimeScaling
    from bipedlab.studies.chevallereau import walk

    r = walk(RABBIT, TimeScaling(RABBIT, p), p, sd, 1, contact="record")
    s = r.internal[:, 0]
    sel = (r.step == 0) & (s > 0.01) & (s < 0.99)
    pred = analysis.torque_on_path(sd)
    want = np.array([np.interp(s[sel], analysis.s, pred[j]) for j in range(4)]).T
    # sampled at 0.5 ms (zero-order hold) and interpolated on a 401-point grid: measured 1.1 N m
    # of a 159 N m peak
    assert np.abs(r.tau[sel] - want).max() < 0.01 * np.abs(want).max()


def test_torque_bounds_follow_the_case_analysis(analysis):
    """The torque rows are affine in s_dot(k)^2; the interval's ends are where the peak is tau_max."""
    J, L = analysis.torque_coefficients()
    for sd in (2.0, 2.7):
        np.testing.assert_allclose(analysis.torque_on_path(sd), J * sd**2 + L)
    lo, hi = analysis.torque_bounds(150.0).interval()
    assert lo == 0.0 and np.abs(analysis.torque_on_path(hi)).max() == pytest.approx(150.0, rel=1e-9)
    # measured: the cycle (s_dot_c = 2.539) needs 158 N m, so 150 N m leaves no cycle, 200 does
    assert hi < analysis.sdot_cycle < analysis.torque_bounds(200.0).interval()[1]
    # below the gravity torque nothing is admissible (some U_j non-empty)
    assert np.isnan(analysis.torque_bounds(50.0).interval()[0])
    with pytest.raises(ValueError, match="tau_max"):
        analysis.torque_bounds(-1.0)


def test_path_study_torque_rows_quick(quick_study):
    res, _ = quick_study("chevallereau-path")
    rows = _rows(res)
    below = rows["simulated peak |tau|, one step from 0.99 x the 150 N m bound"].ours
    above = rows["simulated peak |tau|, one step from 1.01 x the 150 N m bound"].ours
    assert below < 150.0 < above
    assert rows["s_dot(k) interval from |tau| < 150 N m (§V.C, torque case)"].ours[1] < 2.539


# -- item 8: finite-time convergence off the path --------------------------------------------
def test_settling_time_scales_with_eps():
    """Homogeneity of (27): e -> eps-scaled time. With e_dot = 0, x2 = eps e_dot, the loop in
    tau = t/eps does not depend on eps, so the settling time is proportional to eps."""
    t1 = fid.settling_times(0.02, 0.0, (1e-4,), eps=0.02)[0]
    t2 = fid.settling_times(0.02, 0.0, (1e-4,), eps=0.04, t_end=1.0)[0]
    assert t2 == pytest.approx(2 * t1, abs=2e-5)


def test_off_path_start_converges_within_the_bound_and_one_step(analysis):
    """The hybrid simulation's convergence time against the continuous loop's settling time.

    On the exact model (30) makes every coordinate obey e_ddot = -psi/eps^2; sampling at 0.5 ms
    delays convergence by a few periods (measured 0.7-3.5 ms over the study's cases).
    """
    p = reference_path()
    r, e0, de0 = fid.off_path_run(RABBIT, p, 0.02, analysis.sdot_cycle)
    c = fid.convergence(r, p, e0, de0)
    for tol in fid.TOLERANCES:
        m, b = c[f"measured_{tol:g}"], c[f"predicted_{tol:g}"]
        assert b - CONTROL_PERIOD <= m <= b + 8 * CONTROL_PERIOD
        assert m < c["step_time"]  # the paper: "less than the duration of one step"
    assert c["later"] < 1e-4  # tracking from the second step on (sampled: measured 1.5e-5)


def test_finite_time_study_quick(quick_study):
    res, _ = quick_study("chevallereau-finite-time")
    assert res.passed
    rows = _rows(res)
    # measured: the transient from 0.05 rad needs ~1.1 kN m and leaves the friction cone
    assert rows["peak |tau| in the first step, delta = 0.05 rad"].ours > 500
    assert rows["reaction outside the cone (mu = 0.66), delta = 0.05 rad"].ours > 0


# -- items 9 and 12: touchdown s, where the errors are ------------------------------------------
def test_modelling_error_touchdown_and_error_location_quick(quick_study):
    res, _ = quick_study("chevallereau-modelling-error")
    rows = _rows(res)
    td = rows["s at touchdown (controller's s when the swing foot lands)"]
    assert td.paper == 1.006
    # measured 1.0006: the foot lands later than s = 1, ten times closer to 1 than the paper's
    assert 1.0 < td.ours < 1.006
    early = rows["max tracking error, s < 0.1 of each step"].ours
    late = rows["max tracking error, s >= 0.1 of each step"].ours
    # measured: the largest error is in the first 10 % of each step (s ~ 0.08), only ~1 % above
    # the error carried along the rest of the step
    assert early > late > 0.9 * early
    assert rows["s at which each step's largest error occurs (median over steps)"].ours < 0.1


def test_touchdown_s_on_the_exact_model(quick_study):
    res, _ = quick_study("chevallereau-cycle")
    # exact model and start: the swing foot lands at s = 1 up to the sampled loop's error
    assert _rows(res)["s at touchdown, largest |s - 1| over the steps"].ours < 1e-3


# -- item 11: the testbed's parameters ---------------------------------------------------------
def test_testbed_model_has_the_transcribed_parameters():
    m = fid.testbed_model()
    assert m.total_mass == pytest.approx(12.0 + 2 * (6.8 + 3.2))
    assert m.torso.inertia == 1.33 and m.legs[0][1].inertia == 0.47 and m.legs[0][0].inertia == 0.20
    # COM from the proximal joint: 0.11 m below the hip, 0.24 m below the knee
    assert m.legs[0][1].length - m.legs[0][1].com == pytest.approx(0.11)
    assert m.legs[0][0].length - m.legs[0][0].com == pytest.approx(0.24)
    assert fid.testbed_model(20.0).total_mass == pytest.approx(40.0)


def test_parameters_study_quick(quick_study):
    res, _ = quick_study("chevallereau-parameters")
    rows = _rows(res)
    cat = rows["f(0+), catalogue (20 kg torso, Westervelt et al. 2003), our stored path"].ours
    tb = rows["f(0+), testbed (12 kg torso, Chevallereau et al. 2003), our stored path"].ours
    # neither parameter set brings f(0+) near the paper's 18.30 (measured 11.0 and 7.5)
    assert tb < cat < 0.7 * 18.30


@pytest.mark.slow
@pytest.mark.parametrize("name", ["chevallereau-finite-time", "chevallereau-parameters"])
def test_full_fidelity_studies(tmp_path, name):
    res = studies.run(name, quick=False, out=tmp_path)
    rows = _rows(res)
    if name == "chevallereau-finite-time":
        assert res.passed
        assert rows["max |e| in the second step, delta = 0.1 rad"].ours < 1e-4
    else:
        # measured: redesigned paths on both testbed variants are stable with f(0+) < 12
        for label in ("testbed (12 kg torso, Chevallereau et al. 2003)",
                      "testbed inertias and COMs, the paper's 20 kg torso"):  # fmt: skip
            assert rows[f"f(0+), {label}"].ours < 12.0
            assert rows[f"s_dot_c, {label}"].ours is not None
