"""Every catalogue model walks from the main job (issue 18): RABBIT under Chevallereau's
time-scaling law, Yang's kneeless biped under Yang's adaptive law; the refusals of what does
not go together; the terrain registry; GaitPlan's new home.

The two 10-step walks through the CLI are made once per module (~15 s each with the GIF) and
read by several tests.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bipedlab import scenario as sc
from bipedlab import terrain_registry as tr
from bipedlab.cli import main
from bipedlab.scenario import Scenario

OUTPUTS = ("summary.json", "events.csv", "result.npz", "angles.png", "errors.png", "torques.png",
           "com.png", "stick.png", "walk.gif")  # fmt: skip


def _walk(tmp_path_factory, model):
    out = tmp_path_factory.mktemp(model) / "walk"
    code = main(["walk", "--model", model, "--steps", "10", "--out", str(out), "--quiet"])
    return code, out, json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def rabbit_walk(tmp_path_factory):
    return _walk(tmp_path_factory, "rabbit")


@pytest.fixture(scope="module")
def yang_walk(tmp_path_factory):
    return _walk(tmp_path_factory, "yang-kneeless")


# -- the two walks --------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["rabbit_walk", "yang_walk"])
def test_walk_of_each_new_model_exits_0_and_writes_every_output(which, rabbit_walk, yang_walk):
    # Both fixtures named (not request.getfixturevalue): tests/conftest.py groups the tests of a
    # module-scoped fixture on one worker from the fixtures a test names, and a fixture looked up
    # by name inside the test escaped it, so under -n 2 each walk ran twice (D112).
    code, out, s = {"rabbit_walk": rabbit_walk, "yang_walk": yang_walk}[which]
    assert code == 0
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 1000, name
    assert s["success"] and s["steps"] == 10 and s["all_impacts_admissible"]
    rows = [r for r in (out / "events.csv").read_text().strip().splitlines() if not r.startswith("#")]
    assert rows[0].startswith("time,step,kind") and sum(",impact," in r for r in rows) == 10
    from PIL import Image

    with Image.open(out / "walk.gif") as gif:
        assert gif.n_frames > 50  # ~15 frames per simulated second over 6 s


def test_rabbit_walks_the_designed_path_under_time_scaling(rabbit_walk):
    """Chevallereau et al. 2004 §III.B: on the exact model, started on the cycle (eq. (40)),
    every step lands the designed 0.45 m ahead (REFERENCE_SPEC), in the time the zero dynamics
    predict (t(1) = int ds / s_dot(s), eq. (49)), every impact admissible (eq. (20), (23)) and
    no slip or lift-off at mu = 0.66."""
    from bipedlab import models
    from bipedlab.analysis import CyclicAnalysis
    from bipedlab.paths import REFERENCE_SPEC, reference_path

    _, _, s = rabbit_walk
    assert s["settings"]["controller"] == "time-scaling" and s["gait"] == "chevallereau-path"
    assert s["settings"]["mu"] == 0.66 and s["events"] == []
    a = CyclicAnalysis(models.get("rabbit"), reference_path(), mu=0.66, n=2001)
    t_step = float(a.step_time(a.sdot_cycle)[-1])
    for imp in s["impacts"]:
        assert imp["admissible"]
        assert abs(imp["step_length"] - REFERENCE_SPEC.step_length) < 1e-3
        assert abs(imp["step_duration"] - t_step) < 0.01 * t_step
    assert s["average_tracking_error"] < 1e-3


def test_yang_walks_its_gait_under_the_adaptive_law(yang_walk):
    """Yang §III: support exchanges at t = kT, T = 0.64 s; infinite friction (the paper's
    no-slip assumption); the gains K_p = 10, K_v = 6.325 are lambda = sqrt(10)."""
    _, out, s = yang_walk
    st = s["settings"]
    assert st["controller"] == "adaptive" and s["gait"] == "yang" and st["mu"] is None
    assert math.isclose(st["bandwidth"], math.sqrt(10.0))
    times = [imp["time"] for imp in s["impacts"]]
    assert np.allclose(times, 0.64 * np.arange(1, 11), atol=1e-9)
    assert s["events"] == [] and s["simulation"]["exchange"].startswith("TimedExchange")
    # the walk's figures label Yang's outputs (link angles), not joint coordinates
    r = np.load(out / "result.npz")
    assert r["theta"].shape[1] == 3


def test_rabbit_path_ct_and_yang_slotine_li_are_selectable():
    r = Scenario(model="rabbit", controller="path-ct", steps=3).run()
    assert r.status.name == "COMPLETED_STEPS" and r.all_impacts_admissible()
    ctrl = Scenario(model="rabbit", controller="path-ct", steps=3).build()[1]
    assert ctrl.law == "computed-torque" and ctrl.kp == 150.0**2 and ctrl.kv == 300.0
    r = Scenario(model="yang-kneeless", controller="slotine-li", steps=4).run()
    assert r.status.name == "COMPLETED_STEPS" and r.all_impacts_admissible()
    r = Scenario(model="yang-kneeless", controller="ct", steps=4).run()  # at lambda = sqrt(10)
    assert r.status.name == "COMPLETED_STEPS"


def test_the_plant_is_perturbed_and_the_controller_keeps_the_nominal_model():
    for model in ("rabbit", "yang-kneeless"):
        s = Scenario(model=model, uncertainty=0.2, steps=4)
        plant, ctrl, _ = s.build()
        assert np.isclose(plant.torso.mass, 1.2 * s.estimate().torso.mass)
        held = ctrl.estimate if model == "rabbit" else ctrl.eng.model  # what the law computes with
        assert held.name == model and held.torso.mass == s.estimate().torso.mass
        r = s.run()
        assert r.status.name == "COMPLETED_STEPS" and r.all_impacts_admissible(), (model, r.message)


# -- defaults --------------------------------------------------------------------------------
def test_auto_settings_resolve_per_model_and_round_trip():
    assert (Scenario().controller, Scenario().bandwidth, Scenario().mu) == ("ct", 150.0, 0.66)
    r = Scenario(model="rabbit")
    assert (r.controller, r.gait_name(), r.mu) == ("time-scaling", "chevallereau-path", 0.66)
    y = Scenario.from_mapping({"model": "yang-kneeless", "controller": "auto", "mu": "auto"})
    assert (y.controller, y.gait_name(), y.mu) == ("adaptive", "yang", None)
    assert Scenario.from_mapping(y.to_dict()) == y
    # an explicit value wins over the model's default
    assert Scenario(model="yang-kneeless", mu=0.8, bandwidth=10.0).mu == 0.8
    assert sc.combinations()["rabbit"]["controllers"] == ["time-scaling", "path-ct"]


# -- refusals --------------------------------------------------------------------------------
REFUSED = [
    (["--model", "yang-kneeless", "--terrain", "stairs"],
     "no registered gait walks model 'yang-kneeless' on terrain 'stairs'"),
    (["--model", "yang-kneeless", "--gait", "yang", "--terrain", "stairs"],
     "model 'yang-kneeless' with gait 'yang' cannot walk on terrain 'stairs'"),
    (["--model", "tzafestas-small", "--controller", "time-scaling"],
     "controller 'time-scaling' does not drive model 'tzafestas-small' (it drives rabbit"),
    (["--model", "tzafestas-human", "--controller", "adaptive"],
     "controller 'adaptive' does not drive model 'tzafestas-human'"),
    (["--model", "rabbit", "--controller", "ct"],
     "controller 'ct' does not drive model 'rabbit' (it drives tzafestas-small, tzafestas-human, "
     "yang-kneeless; for rabbit use time-scaling, path-ct)"),
    (["--model", "rabbit", "--controller", "smc"], "controller 'smc' does not drive model 'rabbit'"),
    (["--model", "tzafestas-small", "--gait", "yang"], "gait 'yang' is for model yang-kneeless, not "
     "'tzafestas-small'"),
    (["--model", "rabbit", "--gait", "tzafestas"], "gait 'tzafestas' is for model tzafestas-small"),
    (["--model", "rabbit", "--terrain", "stairs"], "no registered gait walks model 'rabbit' on terrain "
     "'stairs'"),
]  # fmt: skip


@pytest.mark.parametrize("args, message", REFUSED)
def test_combinations_that_do_not_go_together_are_one_line_exit_2(tmp_path, capsys, args, message):
    assert main(["walk", "--out", str(tmp_path / "x"), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bipedlab: error: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "options, message",
    [
        ({"controller": "adaptive", "controller_options": {"gamma": 1}}, "rejected controller_options"),
        ({"gait_options": {"period": -1.0}}, "gait_options period must be a positive finite number"),
        ({"gait_options": {"speed": 2}}, "gait 'yang' takes gait_options period only, got speed"),
    ],
)
def test_bad_options_of_the_new_laws_and_gaits_name_them(tmp_path, options, message):
    from bipedlab.walk import walk

    s = Scenario(model="yang-kneeless", steps=1, **options)
    with pytest.raises(ValueError, match=message):
        walk(s, tmp_path / "x", animation=False)
    assert not (tmp_path / "x").exists()


def test_help_lists_the_new_controllers_gaits_and_what_goes_with_each_model(capsys):
    with pytest.raises(SystemExit):
        main(["walk", "--help"])
    out = capsys.readouterr().out
    for word in ("time-scaling", "path-ct", "adaptive", "slotine-li", "chevallereau-path", "yang",
                 "--stair-height", "rabbit: controllers time-scaling, path-ct"):  # fmt: skip
        assert word in out, word


# -- the terrain registry ----------------------------------------------------------------------
@pytest.fixture
def raised_floor():
    """A toy terrain: level ground at a chosen height, walked by Tzafestas's flat gait."""
    from bipedlab import _validation as check
    from bipedlab.terrain import Flat

    tr.register_terrain(
        "raised-floor", lambda v, s: Flat(v["floor_level"]),
        options=[tr.TerrainOption("floor_level", 0.0, check=lambda x: check.finite("floor_level", x),
                                  help="height of the floor, m")],
        description="level ground at floor_level", gaits=("tzafestas",),
    )  # fmt: skip
    yield
    tr.unregister_terrain("raised-floor")


def test_a_registered_terrain_is_usable_by_scenario_cli_and_config(raised_floor, tmp_path, capsys):
    s = Scenario(terrain="raised-floor", terrain_options={"floor_level": 0.25}, steps=2)
    assert s.terrain_object().height(1.0) == 0.25 and s.gait_name() == "tzafestas"
    assert Scenario.from_mapping({"terrain": "raised-floor", "floor_level": 0.25, "steps": 2}) == s
    # the CLI has its flag (from the registry) and walks it
    out = tmp_path / "w"
    args = ["walk", "--terrain", "raised-floor", "--floor-level", "0.25", "--steps", "2", "--no-animation",
            "--quiet", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    summ = json.loads((out / "summary.json").read_text())
    assert summ["settings"]["terrain_options"] == {"floor_level": 0.25} and summ["steps"] == 2
    r = np.load(out / "result.npz")
    assert np.allclose(r["foot"][:, 1], 0.25)  # every stance foot on the raised floor
    # the same walk on flat ground, shifted up: the terrain, not a new gait, changed
    flat = Scenario(steps=2).run()
    assert r["theta"].shape == flat.theta.shape and np.allclose(r["theta"], flat.theta, atol=1e-9)
    # bad values and keys name the option, exit 2
    assert main(args[:3] + ["--floor-level", "nan"] + args[5:]) == 2
    assert "floor_level must be a finite number" in capsys.readouterr().err
    assert main(["walk", "--floor-level", "0.1", "--quiet", "--out", str(tmp_path / "y")]) == 2
    err = capsys.readouterr().err
    assert "--floor-level is an option of terrain raised-floor, and this walk's terrain is 'flat'" in err
    cfg = tmp_path / "c.toml"
    cfg.write_text('terrain = "raised-floor"\nsteps = 1\n[terrain_options]\nfloor_levl = 0.1\n')
    assert main(["walk", "--config", str(cfg), "--quiet", "--out", str(tmp_path / "z")]) == 2
    err = capsys.readouterr().err
    assert "terrain_options key 'floor_levl' is not an option of terrain 'raised-floor'" in err


def test_a_sweep_varies_a_registered_terrains_option(raised_floor):
    from bipedlab.sweep import load_config

    cfg = load_config({"sweep": {"seed": 1}, "base": {"terrain": "raised-floor", "steps": 1},
                       "axes": [{"name": "terrain_options.floor_level", "values": [0.0, 0.1]}]})  # fmt: skip
    runs = [cfg.spec(i).scenario for i in range(cfg.n_runs)]
    assert [s.terrain_object().height(0.0) for s in runs] == [0.0, 0.1]


def test_a_terrain_no_gait_walks_is_refused_naming_it(tmp_path, capsys):
    from bipedlab.terrain import Flat

    tr.register_terrain("ice-rink", lambda v, s: Flat())
    try:
        message = "no registered gait walks model 'tzafestas-small' on terrain 'ice-rink'"
        with pytest.raises(ValueError, match=message):
            Scenario(terrain="ice-rink")
    finally:
        tr.unregister_terrain("ice-rink")
    with pytest.raises(ValueError, match="unknown terrain 'ice-rink'; known: flat, stairs"):
        Scenario(terrain="ice-rink")


def test_stairs_options_still_validated_on_any_terrain():
    with pytest.raises(ValueError, match="stair_height must be a nonzero finite number"):
        Scenario(stair_height=0.0)
    with pytest.raises(ValueError, match="stairs rise .* more than twice the tread"):
        Scenario(terrain="stairs", stair_height=0.5, stair_tread=0.2)


def test_gait_plan_lives_in_gaits_and_the_old_name_still_imports():
    from bipedlab.gaits import GaitPlan
    from bipedlab.gaits.plan import GaitPlan as Plan
    from bipedlab.scenario import GaitPlan as Old

    assert GaitPlan is Plan is Old
    assert isinstance(Scenario(steps=1).gait_plan(), GaitPlan)
    # slope: the step planner's ramp, bumps: its user terrain (bipedlab.planning)
    assert sc.TERRAINS == ("flat", "stairs", "slope", "bumps")


# -- sweeps ----------------------------------------------------------------------------------
def test_a_sweep_over_the_models_gives_each_its_own_controller(tmp_path, capsys):
    from bipedlab.sweep import load_config, read_results

    text = """
[sweep]
seed = 1
[base]
steps = 2
[[axes]]
name = "model"
values = ["tzafestas-small", "rabbit", "yang-kneeless"]
"""
    specs = [load_config(text).spec(i).scenario for i in range(3)]
    assert [s.controller for s in specs] == ["ct", "time-scaling", "adaptive"]
    assert [s.mu for s in specs] == [0.66, 0.66, None]
    cfg = tmp_path / "m.toml"
    cfg.write_text(text + '[[axes]]\nname = "uncertainty"\nvalues = [0.0, 0.2]\n')
    out = tmp_path / "m.csv"
    assert main(["sweep", str(cfg), "--out", str(out), "--workers", "0", "--no-progress"]) == 0
    rows = read_results(out)
    assert len(rows) == 6 and all(r["status"] == "completed_steps" and r["steps"] == 2 for r in rows)
    # the explicit default is the same physics as the default, unless the model varies
    same = load_config(text.replace("steps = 2", 'steps = 2\ncontroller = "auto"'))
    assert same.hash == load_config(text).hash
