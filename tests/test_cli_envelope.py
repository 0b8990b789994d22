"""``bipedlab walk`` just outside its envelope, as a new user tries it (D111, docs/guide/command-line.md
"What a walk outside the envelope says"): each case is refused before any work, exit 2, with one line
naming the option and the value, or walks and says how it ended."""

from __future__ import annotations

import math

import pytest

from bipedlab.cli import _pd_hint, _walk_settings, build_parser, main
from bipedlab.config import parse_settings
from bipedlab.scenario import Scenario
from bipedlab.terrain_registry import parse_rises


def cli(capsys, *args):
    """(exit code, stderr) of ``bipedlab ARGS`` in this process."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    return code, capsys.readouterr().err


def refused(code, err, *words):
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "error" in lines[0] and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])


def settings(*argv):
    return _walk_settings(build_parser().parse_args(["walk", *map(str, argv)])).scenario


@pytest.mark.parametrize("args, words", [
    (["--slope", "0.05"], ["--slope is an option of terrain slope", "terrain is 'flat'",
                           "add --terrain slope"]),
    (["--stair-height", "0.05"], ["--stair-height is an option of terrain stairs", "add --terrain stairs"]),
    (["--terrain", "slope", "--stair-count", "4"], ["--stair-count is an option of terrain stairs",
                                                     "terrain is 'slope'"]),
    (["--terrain", "stairs", "--bump-amplitude", "0.02"], ["--bump-amplitude is an option of terrain bumps"]),
    # the value is named first when it is bad whatever the terrain
    (["--stair-tread", "0"], ["stair_tread must be a positive finite number, got 0.0"]),
    (["--slope", "nan"], ["slope must be a finite number, got nan"]),
    (["--landing-feedback"], ["--landing-feedback is for stairs", "gait 'tzafestas' on terrain 'flat'"]),
    (["--terrain", "slope", "--robust-design"], ["--robust-design is for stairs", "gait 'planned'"]),
])  # fmt: skip
def test_a_flag_of_another_terrain_or_gait_is_refused_naming_it(tmp_path, capsys, no_work, args, words):
    code, err = cli(capsys, "walk", "--steps", "2", "--quiet", "--out", tmp_path / "o", *args)
    refused(code, err, *words)
    assert not (tmp_path / "o").exists()


@pytest.fixture
def no_work(monkeypatch):
    """The walk itself must not start: every case here is refused at the boundary."""
    import importlib

    def refuse(*args, **kwargs):
        raise AssertionError("the walk started")

    monkeypatch.setattr(importlib.import_module("bipedlab.walk"), "walk", refuse)  # the module


def test_the_terrain_of_a_config_file_owns_the_flag(tmp_path):
    cfg = tmp_path / "w.toml"
    cfg.write_text('terrain = "slope"\nsteps = 2\n')
    assert settings("--config", cfg, "--slope", "0.03").terrain_options == {"slope": 0.03}
    assert settings("--terrain", "stairs", "--stair-height", "-0.03").stair_height == -0.03


def test_mu_inf_is_infinite_friction_everywhere():
    """``--mu inf`` (and ``mu = inf`` in TOML) was refused as "must be a positive finite number",
    leaving no way to ask for the friction-free contact the papers' constructions use."""
    assert Scenario(mu=math.inf).mu is None and Scenario(mu=math.inf) == Scenario(mu=None)
    assert settings("--mu", "inf", "--steps", "2").mu is None
    import tomllib

    assert parse_settings(tomllib.loads("mu = inf\nsteps = 2\n")).scenario.mu is None
    for bad in (-math.inf, math.nan, 0.0):
        with pytest.raises(ValueError, match=r"mu must be a positive number \(inf: infinite friction\)"):
            Scenario(mu=bad)


@pytest.mark.parametrize("text, words", [
    ("0.05,,0.06", "entry 2 of 3 is empty"),
    ("0.05,0.06,", "entry 3 of 3 is empty"),
    ("0.05,x", "entry 2 of 2 is 'x', not a number"),
    ("ten", "the rise is 'ten', not a number"),
])  # fmt: skip
def test_a_malformed_rise_list_names_its_entry(text, words):
    with pytest.raises(ValueError, match="expected a rise or comma-separated rises") as exc:
        parse_rises(text)
    assert words in str(exc.value)
    assert parse_rises(" 0.05 , -0.02 ") == (0.05, -0.02)  # spaces are fine


def test_models_state_of_the_wrong_size_names_the_option(capsys):
    code, err = cli(capsys, "models", "tzafestas-small", "--state", "1,2")
    refused(code, err, "--state must hold 5 numbers", "theta1", "got 2")
    code, err = cli(capsys, "models", "rabbit", "--rates", "1,2,3,4,5,6")
    refused(code, err, "--rates must hold 5 numbers", "got 6")


def test_a_model_on_a_terrain_none_of_its_gaits_walks_names_its_gaits(tmp_path, capsys):
    code, err = cli(capsys, "walk", "--model", "rabbit", "--terrain", "stairs", "--out", tmp_path)
    refused(code, err, "it walks on: flat; its gaits: chevallereau-path (flat))")
    assert "posture" not in err  # not every registered gait: the model's


def test_local_pd_at_the_default_period_ends_with_the_period_it_needs(tmp_path, capsys, monkeypatch):
    """``--controller pd`` at the default 2 ms lifts off at t = 0.004 s (Tzafestas §4.2's gains need
    ~2e-5 s); the refusal now says so, where before it only said "reduce vertical accelerations".
    (The figures are released unwritten: drawing them was 2.5 of the test's 3.7 s, and they say
    nothing of the message.)"""
    import matplotlib.pyplot as plt

    from bipedlab.viz import style

    monkeypatch.setattr(style, "save", lambda fig, path: plt.close(fig))
    assert _pd_hint(Scenario()) == "" and _pd_hint(Scenario(controller="pd", control_period=2e-5)) == ""
    code, err = cli(capsys, "walk", "--controller", "pd", "--steps", "1", "--no-animation", "--quiet",
                    "--out", tmp_path / "pd")  # fmt: skip
    assert code == 1 and "the walk ended early (liftoff)" in err, err
    assert "try --control-period 2e-05" in err and "this walk's is 0.002 s" in err
    assert (tmp_path / "pd" / "summary.json").exists()  # its data kept


def test_a_study_that_misses_its_acceptance_says_so_with_its_exit_1(tmp_path, capsys, monkeypatch):
    """``bipedlab study yang-adaptive --quick`` exits 1 (Yang's 10x acceptance is not met: its notes
    say why); the output listed the rows and nothing said what the 1 meant."""
    from bipedlab.studies import StudyResult, base

    def toy(quick, out, progress):
        res = StudyResult("toy-missed", "a study whose check fails")
        res.add("answer", 42.0, 41.0)
        res.notes.append("the answer is off by one.")
        res.passed = False
        return res

    base.names()  # the study modules imported first, so that the toy is removed after
    monkeypatch.setitem(base._REGISTRY, "toy-missed", base.Study("toy-missed", "toy", "none", toy))
    code, err = cli(capsys, "study", "toy-missed", "--out", tmp_path)
    assert code == 1
    assert err.strip() == ("bipedlab: study toy-missed did not meet its acceptance checks (exit 1): "
                           "the answer is off by one.")  # fmt: skip


def test_a_walk_that_ends_early_is_told_in_the_command_s_words():
    """The simulator's advice "pass contact='record'" is a Python argument no walk option sets."""
    from bipedlab.cli import _for_the_command
    from bipedlab.sim.result import Status

    told = {s: _for_the_command(s.message) for s in Status}
    assert not any("ass contact=" in m for m in told.values())
    assert "or run it from Python with Scenario.run(contact='record') to continue" in told[Status.LIFTOFF]
    slipped = told[Status.SLIPPED]
    assert slipped.startswith("The stance foot would slip") and "Raise `mu` (--mu)" in slipped
    assert told[Status.FELL] == Status.FELL.message  # nothing to say differently


def test_a_profile_too_long_to_tabulate_is_refused_in_a_readable_number(capsys, tmp_path):
    """``--bump-start 1e300`` printed a 300-digit point count and asked to "raise resolution", a setting
    the command does not have."""
    from bipedlab.terrain import MAX_TABLE_POINTS, HeightFunction

    code, err = cli(capsys, "walk", "--terrain", "bumps", "--bump-start", "1e300", "--steps", "2",
                    "--quiet", "--out", tmp_path / "o")  # fmt: skip
    refused(code, err, "terrain table of about 1e+303 points (x from -2 to 1e+300 m every 0.001 m)",
            "is too large (at most 5e+06)")  # fmt: skip
    assert len(err) < 300
    res = 0.5  # exact in binary: the largest table still made, and one point more refused
    table = HeightFunction(lambda x: 0 * x, 0.0, (MAX_TABLE_POINTS - 1) * res, res).packed()
    assert table.size == 4 + MAX_TABLE_POINTS  # [kind, x_min, resolution, count, heights...]
    with pytest.raises(ValueError, match="is too large"):
        HeightFunction(lambda x: 0 * x, 0.0, MAX_TABLE_POINTS * res, res)


@pytest.mark.parametrize(("mu", "beside"), [(1.0, "1"), (None, "inf")])
def test_a_stair_refusal_at_another_mu_says_the_designs_were_verified_at_the_table_s(mu, beside):
    """The stair table's range is named at mu = 0.66, where its designs were searched and walk-verified; at
    --mu 1 the refusal said so and nothing of the walk's own friction (D111's report, D113)."""
    s = Scenario(model="tzafestas-small", terrain="stairs", stair_height=0.2, steps=3, mu=mu)
    words = (r"rise 0\.2 m is beyond tzafestas-small at mu = 0\.66 \(.*\(the stair designs are searched and "
             rf"walk-verified at mu = 0\.66; this walk's mu = {beside} walks the same designs\)$")
    with pytest.raises(ValueError, match=words):
        s.gait_plan(cache=False)
    with pytest.raises(ValueError) as at_table:  # at the table's own mu: the words as before
        Scenario(model="tzafestas-small", terrain="stairs", stair_height=0.2, steps=3).gait_plan(cache=False)
    assert "walk-verified" not in str(at_table.value)
