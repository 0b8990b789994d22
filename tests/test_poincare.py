"""The Poincaré analysis (bipedlab.analysis.poincare) against the analytic cycle of
Chevallereau, Formal'sky & Djoudi (2004) and against long simulated walks."""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.analysis import CyclicAnalysis
from bipedlab.analysis.poincare import analyze
from bipedlab.analysis.section import ReturnMap, controller_state
from bipedlab.control.time_scaling import TimeScaling
from bipedlab.paths import reference_path

CP = 0.0005  # the Chevallereau studies' sampling period (studies/chevallereau.py)


@pytest.fixture(scope="module")
def rabbit():
    model, path = models.get("rabbit"), reference_path()
    cyc = CyclicAnalysis(model, path, n=401)
    res = analyze(
        plant=model, controller=TimeScaling(model, path), initial=(path.theta(0.0), path.dtheta(0.0) * 2.9),
        control_period=CP, substep=CP, steps=(1e-4, 1e-5),
    )  # fmt: skip
    return model, path, cyc, res


def test_rabbit_dominant_multiplier_is_the_analytic_contraction(rabbit):
    """Validation 1: on the designed path under the time-scaling law (30), the linearised
    return map of s_dot is (f(0+)/f(1-))^2 (Chevallereau Remark 1, eq. (46)); the other
    multipliers are those of the finite-time output convergence (27), which ends within the
    step: near 0."""
    _, _, cyc, res = rabbit
    assert res.fixed_point.converged and res.fixed_point.residual < 1e-9
    assert res.verdict == "stable"
    assert abs(cyc.ratio - 0.688972) < 1e-6  # the number the issue quotes for our path
    lam = res.multipliers
    assert abs(lam[0].imag) < 1e-9
    assert abs(lam[0].real - cyc.ratio) < 1e-3
    assert np.all(np.abs(lam[1:]) < 1e-3)
    # 11 = 2 x 5 link states + (s, s_dot) - 1 constraint (the trailing foot on the ground)
    assert lam.size == 11
    # the error estimate is the change between the two steps of the study, and small
    assert res.error < 1e-4


def test_rabbit_fixed_point_is_the_cycle_of_eq_40(rabbit):
    """The fixed point's s_dot equals s_dot_c of eq. (40) (to the sampled loop's bias: the
    0.5 ms zero-order hold keeps the robot within ~2e-5 rad of the path, and s_dot within
    ~1e-4 of the continuous law's), with s back at the path's start and the robot on the path."""
    model, path, cyc, res = rabbit
    x = res.fixed_point.x
    names = res.names
    sdot = x[names.index("sdot")]
    assert abs(sdot - cyc.sdot_cycle) / cyc.sdot_cycle < 1e-4
    assert abs(x[names.index("s")]) < 1e-4
    assert np.allclose(x[:5], path.theta(0.0), atol=1e-4)
    assert np.allclose(x[5:10], path.dtheta(0.0) * sdot, atol=1e-3)
    # the one-step simulations counted: warm-up, Newton, the study's 2 x 2 x 11 central differences
    assert res.evaluations >= 1 + 2 * 2 * 11


def test_section_states_of_the_builtin_controllers():
    from bipedlab.scenario import Scenario

    for name, expect in (("ct", 0), ("pd", 0), ("smc", 12)):
        plant, ctl, _ = Scenario(controller=name).build()
        st = controller_state(ctl)
        assert len(st.names) == expect, name
    with pytest.raises(ValueError, match="adaptation"):
        controller_state(ctl, adaptation="maybe")


def test_return_map_refuses_mixed_staircases_and_run_options():
    from bipedlab.control import Passive
    from bipedlab.terrain import Staircase, Stairs

    m = models.get("rabbit")
    with pytest.raises(ValueError, match="mixed staircase .*0.08, 0.1 m"):
        ReturnMap(m, Passive(m), terrain=Staircase(rises=(0.1, 0.08, 0.1), tread=0.3))
    # a uniform flight, as Stairs or as a Staircase of equal rises, is one more coordinate
    for t in (Stairs(rise=0.1, tread=0.3, count=3), Staircase(rises=(0.1,) * 3, tread=0.3)):
        pm = ReturnMap(m, Passive(m), terrain=t)
        assert pm.names[-1] == "tread_offset" and pm.carried == (pm.dim - 1,) and pm.flight.rise == 0.1
    with pytest.raises(ValueError, match="steps"):
        ReturnMap(m, Passive(m), steps=3)


def test_cli_analyze_gait_writes_results_and_figures(tmp_path, capsys):
    import json

    from bipedlab.cli import main

    out = tmp_path / "g"
    argv = ["analyze", "gait", "--jacobian-steps", "1e-4,1e-5", "--basin", "--basin-random", "1",
            "--basin-amplitudes", "0.01,0.3", "--basin-steps", "20", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "verdict" in text and "basin:" in text
    res = json.loads((out / "results.json").read_text())
    assert res["verdict"] == "stable" and res["period"] == 1
    assert len(res["step_study"]) == 2 and res["one_step_simulations"] > 2 * 2 * 9
    assert 0.0 < res["basin"]["fraction"] <= 1.0
    # the smallest amplitude along the dominant eigenvector returns: x* attracts
    assert res["basin"]["directions"][next(iter(res["basin"]["directions"]))]["radius"] >= 0.01
    for name in ("multipliers.png", "basin.png"):
        assert (out / name).stat().st_size > 1000


@pytest.mark.parametrize(
    "argv, field",
    [(["--jacobian-steps", "a,b"], "--jacobian-steps"),
     (["--terrain", "stairs", "--stair-height", "0.08,0.1", "--gait", "tzafestas-stairs"], "0.08, 0.1"),
     (["--basin-steps", "0"], "--basin-steps"), (["--model", "nope"], "nope")],
)  # fmt: skip
def test_cli_analyze_gait_bad_input_exits_2(argv, field, capsys):
    from bipedlab.cli import main

    assert main(["analyze", "gait", *argv]) == 2
    assert field in capsys.readouterr().err


def _decay_matches(res, tolerance=0.05, steps=30):
    from bipedlab.analysis.poincare import walk_decay

    d = walk_decay(res.return_map, res, steps=steps)
    print(f"walk decay {d['rate']:.6f}, dominant multiplier {res.spectral_radius:.6f}")
    assert d["status"] == "COMPLETED_STEPS" and d["steps_used"] >= 5
    assert abs(d["rate"] - res.spectral_radius) / res.spectral_radius < tolerance, d
    return d


def test_rabbit_long_walk_decays_at_the_dominant_multiplier(rabbit):
    """Validation 3 for Chevallereau's gait: one continuous walk (its control clock running on
    through the impacts) from x* perturbed along the dominant eigenvector."""
    _decay_matches(rabbit[3], steps=20)


@pytest.mark.parametrize("controller", ["ct", "smc"])
def test_tzafestas_long_walk_decays_at_the_dominant_multiplier(controller):
    """Validation 3 for the Tzafestas gait (§4.1) under computed torque and sliding mode."""
    from bipedlab.scenario import Scenario

    res = analyze(Scenario(controller=controller), steps=(1e-4, 1e-5))
    assert res.verdict == "stable"
    _decay_matches(res)


def test_compass_gait_long_walk_decays_at_the_dominant_multiplier():
    """Validation 3 for the passive compass gait (Goswami et al. 1998, 3 deg): a complex pair
    dominates, so |d_k| oscillates about the decay that the fit measures."""
    from bipedlab.control import Passive
    from bipedlab.terrain import HeightFunction

    m = models.get("compass-gait")
    gamma = np.deg2rad(3.0)
    terrain = HeightFunction(lambda x: -np.tan(gamma) * np.asarray(x), x_min=-3.0, x_max=60.0)
    pm = ReturnMap(m, Passive(m), terrain=terrain, mu=None, arm_distance=0.05)
    x0 = pm.project(np.array([-0.2187, 0.0, 0.3234, 1.0918, 0.0, 0.3772]))
    res = analyze(plant=m, controller=Passive(m), initial=(x0[:3], x0[3:]), start=x0, terrain=terrain,
                  mu=None, arm_distance=0.05, steps=(1e-4, 1e-5))  # fmt: skip
    _decay_matches(res)


def test_yang_timed_exchange_section_is_the_whole_state():
    """Yang's timed exchange (§III) leaves the swing foot where it is: no constraint, so the
    section is all 2 x 3 states (the estimates frozen: adaptation off)."""
    from bipedlab.control.adaptive import AdaptiveInverseDynamics
    from bipedlab.gaits import yang as gait
    from bipedlab.sim.simulate import TimedExchange

    m = models.get("yang-kneeless")
    ctl = AdaptiveInverseDynamics(m, gait.reference(), kv=6.325, kp=10.0, Q=1e4, adapt=False)
    res = analyze(plant=m, controller=ctl, initial=gait.initial_state(), exchange=TimedExchange(gait.PERIOD),
                  mu=None, contact="record", steps=(1e-5,))  # fmt: skip
    assert res.fixed_point.converged and res.multipliers.size == 6
    assert res.verdict == "stable" and "frozen" in res.controller_note


@pytest.fixture(scope="module")
def tzafestas_ct():
    from bipedlab.scenario import Scenario

    sc = Scenario(controller="ct")
    return sc, analyze(sc, steps=(1e-5,))


def test_gait_sensitivity_norm_is_in_the_linear_regime(tzafestas_ct):
    """Hobbelen & Wisse (2007)'s norm is a linearisation: halving the disturbances leaves the
    norms per unit disturbance nearly unchanged, and the step down's deviations decay step by
    step at the dominant multiplier."""
    from bipedlab.analysis.robustness import gait_sensitivity

    _, res = tzafestas_ct
    a = gait_sensitivity(res.return_map, res, step_down=1e-3, push=1e-2, steps=25)
    b = gait_sensitivity(res.return_map, res, step_down=5e-4, push=5e-3, steps=25)
    for kind in ("step_down", "push"):
        assert a[kind]["completed"] == 25 and a[kind]["gsn"] > 0
        assert abs(a[kind]["gsn"] - b[kind]["gsn"]) / a[kind]["gsn"] < 0.05, kind
    dev = np.abs(np.array(a["step_down"]["per_step"])[:, 0])  # step times
    ratios = dev[3:10] / dev[2:9]
    assert np.allclose(ratios, res.spectral_radius, rtol=0.05)


def test_uncertainty_corners(tzafestas_ct):
    from bipedlab.analysis.robustness import CORNERS, corner_multipliers

    sc, res = tzafestas_ct
    c = corner_multipliers(sc, uncertainty=0.45, steps=(1e-5,))
    assert set(c["corners"]) == set(CORNERS)
    radii = [v["spectral_radius"] for v in c["corners"].values()]
    assert c["largest"] == max(radii) and c["corners"][c["worst_corner"]]["spectral_radius"] == c["largest"]
    assert all(0.0 < r < 1.0 for r in radii)
    # a perturbed plant is a different cycle: the corners differ from the exact model
    assert max(abs(r - res.spectral_radius) for r in radii) > 1e-4


def test_a_scenario_map_crosses_to_a_worker_as_its_recipe(tzafestas_ct):
    """The basin's chunks run on sweep executors (local pool, Dask): the map pickles as its
    scenario and evaluates P bitwise as the original does (a 2-process LocalPool gave the same
    basin as this process, measured once: 17 s of worker start-up for 48 starts)."""
    import pickle

    _, res = tzafestas_ct
    pm = res.return_map
    other = pickle.loads(pickle.dumps(pm))
    x = res.fixed_point.x
    assert np.array_equal(other(x), pm(x))
    assert other.recipe == pm.recipe and other.evaluations == pm.evaluations  # each counted its own call


def test_cli_analyze_gait_of_yangs_walk(capsys):
    """The scenario of `bipedlab walk --model yang-kneeless` (Yang's gait, timed exchanges,
    adaptive law): its estimates frozen in the section, a stable cycle."""
    import json

    from bipedlab.cli import main

    assert main(["analyze", "gait", "--model", "yang-kneeless", "--jacobian-steps", "1e-5", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["verdict"] == "stable" and len(res["multipliers"]) == 6
    assert "frozen" in res["controller_state"]


def test_a_corner_that_falls_before_a_cycle_is_a_row_not_an_error(monkeypatch):
    """usertrial (D159): at a large uncertainty one corner's walk falls before its first section point;
    ``corner_multipliers`` gives that corner the verdict "falls" (radius NaN) and names it the worst, the
    largest radius being the others' (stand-in analyses: no walk is simulated)."""
    from types import SimpleNamespace

    from bipedlab.analysis import poincare
    from bipedlab.analysis.robustness import CORNERS, corner_multipliers

    radii = dict(zip(CORNERS, (0.5, 0.7, 0.6, None), strict=True))

    def analyze(scenario, **_):
        r = radii[scenario.pattern]
        if r is None:
            raise poincare.NoSectionPoint("the walk's first 1 step(s) did not complete: no section point")
        return SimpleNamespace(verdict="stable", spectral_radius=r, error=1e-9, evaluations=3)

    monkeypatch.setattr(poincare, "analyze", analyze)
    sc = SimpleNamespace(replace=lambda **kw: SimpleNamespace(**kw))
    c = corner_multipliers(sc, uncertainty=2.0)
    fell = CORNERS[3]
    assert c["corners"][fell]["verdict"] == "falls" and np.isnan(c["corners"][fell]["spectral_radius"])
    assert "did not complete" in c["corners"][fell]["error"]
    assert c["worst_corner"] == fell and c["largest"] == 0.7
    assert isinstance(poincare.NoSectionPoint("x"), ValueError)  # callers that caught ValueError still do
