"""``bipedlab walk`` and :func:`bipedlab.walk.walk`: outputs, summary, config files, falls,
bad input (one line, exit status 2, never a traceback)."""

from __future__ import annotations

import csv
import json
import re
import shutil

import numpy as np
import pytest

from bipedlab.cli import main
from bipedlab.scenario import Scenario

SUMMARY_KEYS = {
    "status",
    "steps",
    "duration",
    "average_tracking_error",
    "mean_speed",
    "peak_torque",
    "all_impacts_admissible",
    "settings",
}
FILES = {
    "summary.json",
    "events.csv",
    "result.npz",
    "angles.png",
    "errors.png",
    "torques.png",
    "com.png",
    "stick.png",
    "walk.gif",
}


@pytest.fixture(scope="module")
def three_steps(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    assert main(["walk", "--steps", "3", "--out", str(out), "--quiet"]) == 0
    return out


def test_walk_writes_every_output(three_steps):
    assert FILES <= {p.name for p in three_steps.iterdir()}
    for name in FILES - {"summary.json", "events.csv"}:
        assert (three_steps / name).stat().st_size > 2000, name


def test_summary_matches_an_independent_run(three_steps):
    s = json.loads((three_steps / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(s)
    ref = Scenario(steps=3).run()  # the same scenario, simulated again here
    assert s["status"] == "completed_steps" and s["steps"] == 3 == ref.n_steps
    for key in ("duration", "average_tracking_error", "mean_speed", "peak_torque"):
        assert s[key] == pytest.approx(ref.metrics()[key], rel=1e-12), key
    assert s["all_impacts_admissible"] is ref.all_impacts_admissible()
    assert s["settings"] == Scenario(steps=3).to_dict()  # the settings used, defaults included
    assert s["settings"]["model"] == "tzafestas-small" and s["settings"]["bandwidth"] == 150.0
    assert s["gait"] == Scenario().gait_name() and s["provenance"]["bipedlab"]


def test_event_table_lists_the_impacts(three_steps):
    lines = (three_steps / "events.csv").read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    ref = Scenario(steps=3).run()
    impacts = [r for r in rows if r["kind"] == "impact"]
    assert len(impacts) == 3
    for row, imp in zip(impacts, ref.impacts, strict=True):
        assert float(row["time"]) == pytest.approx(imp.time, abs=1e-12)
        assert float(row["step_length"]) == pytest.approx(imp.step_length, abs=1e-12)
        assert float(row["step_duration"]) == pytest.approx(imp.step_duration, abs=1e-12)
        assert row["admissible"] == str(bool(imp.admissible))
    # step times add up to the impact times
    assert np.isclose(sum(float(r["step_duration"]) for r in impacts), float(impacts[-1]["time"]))


def test_gif_has_one_frame_per_fifteenth_of_a_second(three_steps):
    from PIL import Image

    s = json.loads((three_steps / "summary.json").read_text())
    with Image.open(three_steps / "walk.gif") as im:
        n = im.n_frames
        assert im.size[0] >= 200
    # frames at every 1/15 s of simulated time plus the final sample
    assert abs(n - (int(s["duration"] * 15) + 1)) <= 1


def test_twenty_step_gif_is_small(tmp_path):
    # Its CPU budget (10 s) is measured by benchmarks/animate.py, not here: a timed test
    # fails on the shared machines under other jobs' load.
    from bipedlab import viz

    result = Scenario().run()
    viz.animate(result, tmp_path / "w.gif")
    assert (tmp_path / "w.gif").stat().st_size < 2_000_000


@pytest.mark.usefixtures("figures_unwritten")
def test_quiet_and_piped_output_has_no_progress_bar(tmp_path, capsys):
    assert main(["walk", "--steps", "1", "--out", str(tmp_path), "--no-animation"]) == 0
    out, err = capsys.readouterr()
    assert "average tracking error" in out and "%|" not in out + err  # stdout is not a terminal


@pytest.mark.usefixtures("figures_unwritten")
def test_config_file_is_used_echoed_and_overridden(tmp_path):
    cfg = tmp_path / "walk.toml"
    cfg.write_text('model = "tzafestas-human"\nlambda = 120\nsteps = 2\nout = "ignored"\n')
    out = tmp_path / "o"
    assert main(["walk", "--config", str(cfg), "--out", str(out), "--no-animation", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["settings"]["model"] == "tzafestas-human" and s["settings"]["bandwidth"] == 120.0
    assert s["steps"] == 2 and s["config_file"] == str(cfg)
    assert s["config"] == {"model": "tzafestas-human", "lambda": 120, "steps": 2, "out": "ignored"}


@pytest.mark.usefixtures("figures_unwritten")
def test_uncertainty_perturbs_the_plant(tmp_path):
    out = tmp_path / "u"
    args = ["walk", "--steps", "2", "--uncertainty", "0.45", "--seed", "3", "--out", str(out)]
    assert main(args + ["--no-animation", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    ref = Scenario(steps=2, uncertainty=0.45, seed=3).run()
    assert s["settings"]["uncertainty"] == 0.45 and s["settings"]["seed"] == 3
    assert s["peak_torque"] == pytest.approx(ref.peak_torque(), rel=1e-12)
    assert s["peak_torque"] != pytest.approx(Scenario(steps=2).run().peak_torque(), rel=1e-6)


def test_a_fall_exits_non_zero_with_the_outputs_written(tmp_path, capsys):
    settings = dict(steps=20, bandwidth=20.0, uncertainty=1.0, gait="posture")
    ref = Scenario(**settings).run()
    assert not ref.success  # this scenario does not finish (it slips at step 6)
    out = tmp_path / "fall"
    args = ["walk", "--lambda", "20", "--uncertainty", "1", "--gait", "posture", "--out", str(out), "--quiet"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ref.status.name.lower() in err and str(out) in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == ref.status.name.lower() and s["steps"] == ref.n_steps and not s["success"]
    assert (out / "walk.gif").stat().st_size > 2000 and (out / "stick.png").exists()


BAD = [
    (["--model", "nao"], "unknown model 'nao'; known: "),
    (["--controller", "lqr"], "unknown controller 'lqr'; known: auto, ct"),
    (["--terrain", "ice"], "unknown terrain 'ice'; known: flat, stairs"),
    (["--steps", "0"], "steps must be a positive integer, got 0"),
    (["--lambda", "-5"], "bandwidth (--lambda, lambda) must be a positive finite number, got -5.0"),
    (["--uncertainty", "-1"], "uncertainty must be a non-negative"),
    (["--stair-tread", "0"], "stair_tread must be a positive finite number, got 0.0"),
    (["--stair-count", "0"], "stair_count must be a positive integer, got 0"),
    (["--gait", "hop"], "unknown gait 'hop'; known: auto, posture"),
    # combinations that do not go together (tests/test_walkers.py has the rest)
    (["--model", "rabbit", "--controller", "ct"], "controller 'ct' does not drive model 'rabbit'"),
    (["--model", "yang-kneeless", "--terrain", "stairs"], "model 'yang-kneeless' on terrain 'stairs'"),
]


@pytest.mark.parametrize("args, message", BAD)
def test_bad_options_one_line_exit_2(tmp_path, capsys, args, message):
    assert main(["walk", "--out", str(tmp_path / "x"), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bipedlab: error: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()  # nothing written for a user's mistake


def test_stairs_without_a_stairs_gait_is_a_clear_error(tmp_path, capsys, monkeypatch):
    """With no gait registered for stairs, a stair walk is refused naming the model and the terrain, before
    any work. (The built-in stair gaits are taken out of the registry for it: with them the walk runs,
    which tests/test_stair_designs.py's command-line walks check, exit 0 and every impact admissible;
    D118: this test walked 2 stairs, GIF and figures, to assert an exit code in (0, 1).)"""
    from bipedlab import scenario

    stairs = [g for g in scenario.gait_names() if "stairs" in scenario.gait_terrains(g)]
    assert stairs  # Tzafestas §4.3's stair gait, at least
    monkeypatch.setattr(scenario, "_GAITS", {k: v for k, v in scenario._GAITS.items() if k not in stairs})
    code = main(["walk", "--terrain", "stairs", "--steps", "2", "--out", str(tmp_path / "x"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert "no registered gait walks model 'tzafestas-small' on terrain 'stairs'" in err
    assert not (tmp_path / "x").exists()


CONFIGS = [
    ('modle = "rabbit"\n', "unknown key 'modle' in the walk settings in {cfg}; accepted: model, controller"),
    ("steps = 2.5\n", "steps must be an integer, got 2.5 in {cfg}"),
    ('lambda = "fast"\n', "bandwidth (--lambda, lambda) must be a number, got 'fast' in {cfg}"),
    ("stair_height = 0.0\n", "stair_height must be a nonzero finite number (up positive, down negative)"),
    ('controller = "lqr"\n', "unknown controller 'lqr'"),
    ("lambda = 100\nbandwidth = 100\n", "give lambda or bandwidth in {cfg}, not both"),
    ("out = 3\n", "out must be a directory path (a string) in {cfg}, got 3"),
    ("steps = \n", "config file '{cfg}' is not valid TOML"),
]


@pytest.mark.parametrize("text, message", CONFIGS)
def test_bad_config_file_one_line_exit_2(tmp_path, capsys, text, message):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["walk", "--config", str(cfg), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message.format(cfg=cfg) in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    "args, message",
    [
        (["--steps", "abc"], "argument --steps: invalid int value: 'abc'"),
        (["--lambda"], "argument --lambda: expected one argument"),
        (["--colour", "red"], "unrecognized arguments: --colour red"),
    ],
)
def test_malformed_options_one_line_exit_2(capsys, args, message):
    with pytest.raises(SystemExit) as exc:
        main(["walk", *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert re.match(r"bipedlab( walk)?: error: ", err) and message in err and err.count("\n") == 1


def test_options_a_controller_does_not_take(tmp_path, capsys):
    cfg = tmp_path / "opts.toml"
    cfg.write_text("steps = 2\n[controller_options]\nbogus = 1\n")
    assert main(["walk", "--config", str(cfg), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "rejected controller_options {'bogus': 1}" in err and "'bogus'" in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


def test_missing_config_file(tmp_path, capsys):
    assert main(["walk", "--config", str(tmp_path / "none.toml")]) == 2
    assert "cannot read config file" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed (MP4 is optional)")
def test_mp4_with_ffmpeg(tmp_path):
    from bipedlab import viz

    result = Scenario(steps=1).run()
    viz.animate(result, tmp_path / "w.mp4", dpi=40)
    assert (tmp_path / "w.mp4").read_bytes()[4:8] == b"ftyp"  # an MP4 container


def test_walk_api_rejects_a_bad_fps():
    from bipedlab import viz

    result = Scenario(steps=1).run()
    with pytest.raises(ValueError, match="fps must be a positive number, got 0"):
        viz.frame_indices(result, 0)


@pytest.mark.parametrize("fps, words", [
    (1000.0, "fps 1000 is beyond what a GIF holds"),
    (0, "fps must be a positive finite number, got 0"),
    (True, "fps must be a positive finite number, got True"),
])  # fmt: skip
def test_walk_refuses_a_bad_fps_before_it_writes_anything(tmp_path, fps, words):
    from bipedlab.walk import walk

    with pytest.raises(ValueError, match=words):
        walk(Scenario(steps=1), tmp_path / "w", fps=fps)
    assert not (tmp_path / "w").exists()  # refused before the data files and figures (review16)


def test_a_walk_without_animation_removes_an_earlier_walk_s(tmp_path):
    from bipedlab.walk import walk

    out = tmp_path / "w"
    walk(Scenario(steps=1), out, mp4=False)
    assert (out / "walk.gif").is_file()
    (out / "walk.mp4").write_bytes(b"an earlier walk's")  # as if ffmpeg had been there before
    done = walk(Scenario(steps=1), out, animation=False)
    assert not (out / "walk.gif").exists() and not (out / "walk.mp4").exists()
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in done.files)


def test_a_walk_whose_animation_is_refused_leaves_no_earlier_animation(tmp_path, monkeypatch):
    """Too many frames is known only once the walk is simulated (MAX_FRAMES, after the data and the
    figures): an earlier walk's walk.gif stayed beside them as if it were this walk's (review17)."""
    import importlib

    from bipedlab.walk import walk

    animate = importlib.import_module("bipedlab.viz.animate")  # the module, not viz's function of its name
    out = tmp_path / "w"
    out.mkdir()
    (out / "walk.gif").write_bytes(b"an earlier walk's")
    monkeypatch.setattr(animate, "MAX_FRAMES", 3)  # a 1-step walk at 15 fps draws ~4 frames
    with pytest.raises(ValueError, match="more than the 3 an animation is drawn with"):
        walk(Scenario(steps=1), out, mp4=False)
    assert (out / "summary.json").is_file() and not (out / "walk.gif").exists()
