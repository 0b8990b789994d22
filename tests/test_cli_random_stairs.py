"""``bipedlab walk --random-stairs KIND``: a seeded random staircase from the main command (D153).

The rises are :func:`bipedlab.gaits.mixed_staircase.random_staircase`'s for the model at its tread, one
stair per step, seeded by ``--seed``; the walk is then the rise list's, so what plans and walks is what
the mixed-staircase tests verify. These tests check the wiring and the refusals, not the planner.
"""

from __future__ import annotations

import pytest

from bipedlab.cli import RANDOM_STAIRS, _walk_settings, build_parser, main
from bipedlab.gaits.mixed_staircase import random_staircase


def settings(*argv):
    return _walk_settings(build_parser().parse_args(["walk", "--quiet", *argv])).scenario


@pytest.mark.parametrize("kind", sorted(RANDOM_STAIRS))
def test_each_kind_draws_random_staircases_rises_for_the_model_at_its_tread(kind):
    sign, step, flight = RANDOM_STAIRS[kind]
    for model, tread in (("tzafestas-small", 0.362), ("tzafestas-human", 0.533)):
        sc = settings("--model", model, "--random-stairs", kind, "--steps", "12", "--seed", "4")
        assert sc.terrain == "stairs" and sc.stair_tread == pytest.approx(tread) and sc.steps == 12
        assert sc.stair_height == random_staircase(model, tread, 12, seed=4, sign=sign, step=step,
                                                   flight=flight)  # fmt: skip
        rises = sc.stair_height
        assert len(rises) == 12 and 0.0 not in rises
        if sign:  # one sign: every rise of it
            assert all(r * sign > 0.0 for r in rises)


def test_the_seed_defaults_to_zero_and_moves_the_draw():
    assert settings("--random-stairs", "descents", "--steps", "8").stair_height == random_staircase(
        "tzafestas-small", 0.362, 8, seed=0, sign=-1)
    assert (settings("--random-stairs", "descents", "--steps", "8", "--seed", "1").stair_height
            != settings("--random-stairs", "descents", "--steps", "8").stair_height)  # fmt: skip


def test_the_printed_line_gives_the_same_walk_again(capsys):
    for model in ("tzafestas-small", "tzafestas-human"):
        argv = ["--model", model, "--random-stairs", "flights", "--steps", "10", "--seed", "2"]
        drawn = settings(*argv)
        _walk_settings(build_parser().parse_args(["walk", *argv]))
        line = capsys.readouterr().out.strip()
        assert line.startswith("bipedlab walk: --random-stairs flights (seed 2, 10 stairs): --terrain stairs")
        given = line.split("): ", 1)[1].split()  # the options it names, given back as they are
        again = settings("--model", model, *given)
        assert again.stair_height == drawn.stair_height and again.stair_tread == drawn.stair_tread
        assert again.terrain == "stairs" and again.steps == 10


def test_a_refused_walk_prints_no_staircase_and_a_long_one_says_what_is_verified(capsys):
    with pytest.raises(ValueError, match="gives no --uncertainty"):  # a check after the draw (review11)
        _walk_settings(build_parser().parse_args(["walk", "--random-stairs", "descents", "--steps", "3",
                                                  "--pattern", "random", "--seed", "3"]))  # fmt: skip
    assert "--stair-height=" not in capsys.readouterr().out  # refused after the draw: nothing said of it
    _walk_settings(build_parser().parse_args(["walk", "--random-stairs", "descents", "--steps", "101"]))
    out = capsys.readouterr().out
    assert "(seed 0, 101 stairs)" in out and "verified up to 100 stairs" in out
    _walk_settings(build_parser().parse_args(["walk", "--random-stairs", "descents", "--steps", "100"]))
    assert "verified up to" not in capsys.readouterr().out


@pytest.mark.parametrize("argv, words", [
    (("--random-stairs", "up"), "--random-stairs must be one of descents, descent-walk"),
    (("--random-stairs", "climbs", "--stair-height", "0.05"), "give it or --stair-height"),
    (("--random-stairs", "climbs", "--terrain", "slope"), "the terrain must be stairs, got 'slope'"),
    (("--random-stairs", "climbs", "--duration", "2"), "give steps, not a duration (got duration 2.0)"),
    (("--random-stairs", "flights", "--stair-tread", "0.42"), "no region of both signs is measured for "
     "tzafestas-small at tread 0.42 m"),
    (("--random-stairs", "descents", "--model", "rabbit"), "no registered gait walks model 'rabbit' on "
     "terrain 'stairs'"),
])  # fmt: skip
def test_bad_random_stairs_are_refused_naming_the_flag_or_the_range(argv, words):
    with pytest.raises(ValueError) as err:
        settings(*argv)
    assert words in str(err.value)
    if "tread 0.42" in words:  # random_staircase's "give region" is Python's: the command's way is named
        assert "--stair-height with a list of your own rises" in str(err.value)


def test_a_random_staircase_walks_from_the_main_command(tmp_path, capsys):
    out = tmp_path / "w"
    code = main(["walk", "--random-stairs", "descents", "--steps", "3", "--seed", "5", "--no-animation",
                 "--out", str(out)])  # fmt: skip
    text = capsys.readouterr().out
    assert code == 0, text
    assert "--random-stairs descents (seed 5, 3 stairs" in text and "completed_steps" in text
    assert (out / "summary.json").exists()


def test_the_crouched_family_draws_and_walks_deeper_descents(tmp_path, capsys):
    # --descent-family crouched: random_staircase's family draws (to CROUCHED_DESCENT_DEEPEST, -0.08 m,
    # D170) and the mixed planner's crouched designs; the printed line gives the same walk again
    argv = ["--random-stairs", "descents", "--descent-family", "crouched", "--steps", "12", "--seed", "7"]
    drawn = settings(*argv)
    assert drawn.stair_height == random_staircase("tzafestas-small", 0.362, 12, seed=7, sign=-1,
                                                  family="crouched")  # fmt: skip
    assert min(drawn.stair_height) < -0.055  # deeper than the table's verified draws reach
    assert drawn.gait_options == {"family": "crouched"}
    out = tmp_path / "w"
    code = main(["walk", *argv, "--no-animation", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert text.split("\n")[0].endswith("--descent-family crouched") and "completed_steps" in text
    given = text.split("\n")[0].split("): ", 1)[1].split()
    again = settings(*given)
    assert again.stair_height == drawn.stair_height and again.gait_options == drawn.gait_options


def test_the_crouched_family_draws_its_random_walks_of_descents_deeper():
    # D175: --random-stairs descent-walk --descent-family crouched draws the family's 1 cm walks (to
    # CROUCHED_WALK_DESCENT_DEEPEST, -0.08 m; the table's to -0.07 m since D177) and plans them in the family
    argv = ["--random-stairs", "descent-walk", "--descent-family", "crouched", "--steps", "50", "--seed", "3"]
    drawn = settings(*argv)
    assert drawn.stair_height == random_staircase("tzafestas-small", 0.362, 50, seed=3, sign=-1, step=0.01,
                                                  family="crouched")  # fmt: skip
    assert min(drawn.stair_height) < -0.075 and drawn.gait_options == {"family": "crouched"}


@pytest.mark.parametrize("argv, words", [
    (("--descent-family", "crouched"), "--descent-family is for stairs (--terrain stairs"),
    (("--terrain", "stairs", "--stair-height=-0.07", "--descent-family", "crouched"),
     "plans a staircase of differing rises"),
    # review20: named by the command's flags, not random_staircase's arguments (sign=1, flight=4)
    (("--random-stairs", "climbs", "--descent-family", "crouched"),
     "--random-stairs climbs draws climbs, whose climbs are the stair table's, drawn without a family: "
     "--descent-family crouched draws descents (--random-stairs descents or descent-walk); leave it out"),
    (("--random-stairs", "climb-walk", "--descent-family", "crouched"),
     "--random-stairs climb-walk draws a random walk of climbs, whose climbs"),
    (("--model", "tzafestas-human", "--random-stairs", "walk", "--descent-family", "crouched"),
     "--random-stairs walk draws a walk of both signs, whose climbs are the stair table's"),
    (("--random-stairs", "flights", "--descent-family", "crouched"), "not verified in the crouched family"),
    (("--random-stairs", "descents", "--descent-family", "crouched", "--landing-feedback"),
     "--landing-feedback walks a uniform flight's own design: give one"),
    (("--random-stairs", "descents", "--descent-family", "crouched", "--robust-design"),
     "--robust-design walks a uniform flight's own design: give one"),
    (("--model", "tzafestas-human", "--stair-tread", "0.5", "--random-stairs", "descents", "--descent-family",
      "crouched"), "the crouched family has no designs for tzafestas-human at tread 0.5 m"),  # 0.533 m: D174
])  # fmt: skip
def test_a_descent_family_where_it_does_not_apply_is_refused_naming_it(tmp_path, capsys, argv, words):
    code = main(["walk", *argv, "--steps", "3", "--no-animation", "--quiet", "--out", str(tmp_path / "w")])
    err = capsys.readouterr().err
    assert code == 2 and words in err and err.count("\n") == 1, err  # one line, no traceback
    assert not (tmp_path / "w").exists()  # refused before the walk


def test_a_config_file_s_descent_family_draws_the_family_s_rises_too(tmp_path, capsys):
    # review18: [gait_options] family = "crouched" was planned in the family but its rises drawn over the
    # table's range (to -0.055 m), and the printed line left the family out
    config = tmp_path / "walk.toml"
    config.write_text('[gait_options]\nfamily = "crouched"\n')
    argv = ("--random-stairs", "descents", "--steps", "12", "--seed", "7")
    flag = settings(*argv, "--descent-family", "crouched")
    got = _walk_settings(build_parser().parse_args(["walk", "--config", str(config), *argv])).scenario
    assert got.stair_height == flag.stair_height and got.gait_options == {"family": "crouched"}
    assert min(got.stair_height) < -0.055
    line = capsys.readouterr().out.split("\n")[0]
    assert line.endswith("--descent-family crouched"), line
    bad = tmp_path / "climbs.toml"
    bad.write_text('[gait_options]\nfamily = "crouched"\n')
    words = r"""without a family: the config file's \[gait_options\] family = "crouched" draws descents"""
    with pytest.raises(ValueError, match=words):  # refused at the draw
        settings("--config", str(bad), "--random-stairs", "climbs", "--steps", "4")
