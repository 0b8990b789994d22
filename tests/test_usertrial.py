"""What a new user tripped on, mended at the boundary (docs/decisions.md D159 (usertrial)).

Each test is one command or call of the trial that gave a traceback, a misleading message or a silent
success, and checks what it says now; none simulates a walk (each is a refusal before any work, a parse,
or a walk's job replaced), so each takes well under a second.
"""

from __future__ import annotations

import json
import math

import pytest

from bipedlab.cli import INTERRUPTED, _uncertainty_note, _walk_settings, build_parser, main
from bipedlab.config import load, parse_settings
from bipedlab.scenario import Scenario


def settings(*argv):
    return _walk_settings(build_parser().parse_args(["walk", *argv]))


def refused(capsys, *argv) -> str:
    """The one line a command refused with (exit 2, nothing written)."""
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


# -- stairs and a duration ---------------------------------------------------------------------------
@pytest.mark.parametrize("rise", [0.07, [0.05, 0.06]])
def test_a_stair_walk_with_a_duration_is_refused_naming_it(rise):
    """``--terrain stairs --stair-height 0.07 --duration 15`` walked off its 21-stair flight and ended
    "slipped" after 21 steps; with a rise list it was refused as "steps 20 is more than the 2 stairs",
    20 being the default the user never gave. The stair gait counts a walk in steps."""
    with pytest.raises(ValueError, match=r"duration 15.0 on terrain 'stairs': .* counted in steps"):
        Scenario(terrain="stairs", stair_height=rise, duration=15.0)
    assert Scenario(terrain="stairs", stair_height=rise, steps=2).steps == 2  # steps walk as before
    assert Scenario(duration=15.0).duration == 15.0  # level ground keeps its duration


def test_random_stairs_with_a_duration_keeps_its_own_words():
    with pytest.raises(ValueError, match=r"--random-stairs draws one stair per step: give steps, not a "
                                         r"duration \(got duration 2.0\)"):  # fmt: skip
        settings("--random-stairs", "climbs", "--duration", "2")


# -- the walk's length ---------------------------------------------------------------------------
def test_the_command_lines_length_overrides_the_config_files(tmp_path):
    """A file's ``duration`` won over ``--steps`` (``--steps 2`` walked the file's 0.3 s), and both flags
    together walked the duration silently."""
    timed = tmp_path / "timed.toml"
    timed.write_text("duration = 0.3\n")
    counted = tmp_path / "counted.toml"
    counted.write_text("steps = 7\n")
    sc = settings("--config", str(timed), "--steps", "2").scenario
    assert (sc.steps, sc.duration) == (2, None)
    sc = settings("--config", str(counted), "--duration", "0.5").scenario
    assert sc.duration == 0.5
    with pytest.raises(ValueError, match=r"give --steps or --duration, not both \(got --steps 4 and "
                                         r"--duration 0.3\)"):  # fmt: skip
        settings("--steps", "4", "--duration", "0.3")
    with pytest.raises(ValueError, match=r"give steps or duration in .*both.toml, not both"):
        both = tmp_path / "both.toml"
        both.write_text("steps = 2\nduration = 1.0\n")
        load(both)


# -- values the flags take ---------------------------------------------------------------------------
@pytest.mark.parametrize("flag, value, words", [
    ("--mu", "-inf", "mu must be a positive number (inf: infinite friction), got -inf"),
    ("--mu", "0", "mu must be a positive number (inf: infinite friction), got 0.0"),
    ("--lambda", "-nan", "bandwidth (--lambda, lambda) must be a positive finite number, got nan"),
    ("--lambda", "0", "bandwidth (--lambda, lambda) must be a positive finite number, got 0.0"),
])  # fmt: skip
def test_a_bad_number_is_named_as_the_user_wrote_it(capsys, tmp_path, flag, value, words):
    """``--mu -inf`` was "expected one argument" (argparse took it for an option), ``--mu 0`` said "must be
    a positive finite number" though ``--mu inf`` is accepted, and ``--lambda 0`` named only bandwidth."""
    err = refused(capsys, "walk", flag, value, "--steps", "2", "--out", str(tmp_path / "w"))
    assert words in err
    assert not (tmp_path / "w").exists()


def test_minus_inf_is_a_value_of_every_number_flag():
    assert math.isinf(build_parser().parse_args(["walk", "--stair-height", "-inf"]).terrain__stair_height)
    with pytest.raises(ValueError, match="stair_height must be a finite number, got -inf"):
        settings("--terrain", "stairs", "--stair-height", "-inf")
    assert math.isnan(build_parser().parse_args(["walk", "--slope", "-NaN"]).terrain__slope)


def test_uncertainty_beyond_the_papers_is_said():
    """``--uncertainty 45`` (meaning 45 %) scaled the masses by up to 46 and said nothing."""
    note = _uncertainty_note(Scenario(uncertainty=45.0, steps=2))
    assert "factors in [1/46, 46]" in note and "0.45 is Table III's 45 %" in note
    assert _uncertainty_note(Scenario(uncertainty=2.0, steps=2)) is None  # Tzafestas's 200 %: no note


# -- config files -------------------------------------------------------------------------------------
def test_a_json_config_is_read_as_json(tmp_path):
    good = tmp_path / "walk.json"
    good.write_text(json.dumps({"model": "tzafestas-human", "lambda": 100, "steps": 3}))
    sc = load(good).scenario
    assert (sc.model, sc.bandwidth, sc.steps) == ("tzafestas-human", 100.0, 3)
    bad = tmp_path / "bad.json"
    bad.write_text('{"steps": 2, "stepz": 1}')
    with pytest.raises(ValueError, match=r"unknown key 'stepz' in the walk settings in .*bad.json"):
        load(bad)
    broken = tmp_path / "broken.json"
    broken.write_text('{"steps": 2,')
    with pytest.raises(ValueError, match=r"broken.json' is not valid JSON: Expecting property name"):
        load(broken)
    misnamed = tmp_path / "walk.toml"  # JSON in a .toml file: TOML's error, and where JSON is read
    misnamed.write_text('{"steps": 2}')
    with pytest.raises(ValueError, match=r"not valid TOML: .*read as JSON when its name ends .json"):
        load(misnamed)


@pytest.mark.parametrize("table, words", [
    ({"terrain": "stairs", "stair_height": "0.05,0.06"}, "is a list: stair_height = [0.05, 0.06]"),
    ({"mu": "inf"}, "the bare number inf: mu = inf, unquoted in TOML"),
])  # fmt: skip
def test_a_config_value_in_the_flags_form_says_the_files_form(table, words):
    with pytest.raises(ValueError) as err:
        parse_settings({**table, "steps": 2})
    assert words in str(err.value)


def test_an_unknown_scenario_key_lists_every_key():
    """A sweep's ``[base]`` with a wrong key listed four keys and "..." (the walk's config lists all)."""
    with pytest.raises(ValueError) as err:
        Scenario.from_mapping({"stepz": 3})
    words = str(err.value)
    for key in Scenario.fields():
        assert key in words
    assert "a terrain's option: " in words and "slope" in words


# -- outputs and interruptions ----------------------------------------------------------------------
def test_export_model_makes_its_folder(tmp_path, capsys):
    """``export-model --out missing/x.urdf`` was "No such file or directory" (walk --out makes its folder)."""
    path = tmp_path / "missing" / "deep" / "rabbit.urdf"
    assert main(["export-model", "rabbit", "--format", "urdf", "--out", str(path)]) == 0
    assert path.read_text().lstrip().startswith("<")
    assert "wrote" in capsys.readouterr().err


def test_ctrl_c_in_a_walk_is_one_line(tmp_path, capsys, monkeypatch):
    """Ctrl-C during a long walk was a traceback from inside the C core's loop."""
    import importlib

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    # the module (bipedlab.walk the attribute is its function): cmd_walk imports walk from it when it runs
    monkeypatch.setattr(importlib.import_module("bipedlab.walk"), "walk", interrupted)
    out = tmp_path / "w"
    assert main(["walk", "--steps", "2", "--quiet", "--out", str(out)]) == INTERRUPTED == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "walk interrupted (Ctrl-C): nothing was written to" in err


def test_ctrl_c_in_another_command_is_one_line(capsys, monkeypatch):
    import importlib

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(importlib.import_module("bipedlab.studies"), "run", interrupted)
    assert main(["study", "tzafestas-ct-bandwidth", "--quick", "--quiet"]) == INTERRUPTED
    assert capsys.readouterr().err == "bipedlab: study interrupted (Ctrl-C)\n"


def test_an_unknown_gait_option_lists_the_accepted_ones(tmp_path, capsys):
    """usertrial (D159, the lead's mend): ``gait_options = {foo = 1}`` named only the builder's TypeError;
    the refusal now lists the options the gait's builder accepts (the model aside)."""
    cfg = tmp_path / "g.toml"
    cfg.write_text("gait_options = {foo = 1}\n")
    assert main(["walk", "--config", str(cfg), "--steps", "2", "--quiet", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "unexpected keyword argument 'foo'" in err and "; it accepts step_time, " in err
    assert "model," not in err.split("it accepts")[1]
