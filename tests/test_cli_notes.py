"""What ``bipedlab walk`` says of an option it does not walk as given (D118): a ``--stair-count`` a uniform
flight raises to one stair more than the steps, or that a rise list leaves unused, is one line on stdout
naming both values; a ``--pattern`` with no ``--uncertainty`` (which would perturb nothing) is refused,
naming both flags. Each case stops before the walk itself (``no_walk``): these are the words only."""

from __future__ import annotations

import pytest

from bipedlab.cli import main


class _Walked(Exception):
    """The walk was reached: every check before it passed."""


@pytest.fixture
def no_walk(monkeypatch):
    import importlib

    def stop(*args, **kwargs):
        raise _Walked

    monkeypatch.setattr(importlib.import_module("bipedlab.walk"), "walk", stop)  # the module's


def run(capsys, tmp_path, *args):
    """(exit code or "walked", stdout, stderr) of ``bipedlab walk ARGS`` in this process."""
    try:
        code = main(["walk", "--no-animation", "--out", str(tmp_path / "o"), *map(str, args)])
    except _Walked:
        code = "walked"
    got = capsys.readouterr()
    return code, got.out, got.err


@pytest.mark.parametrize("args, line", [
    (["--stair-count", 2, "--steps", 5],
     "bipedlab walk: note: --stair-count 2 is raised to 6 stairs, one more than the walk's 5 steps"),
    (["--stair-count", 5, "--steps", 5, "--stair-height=-0.03"],
     "bipedlab walk: note: --stair-count 5 is raised to 6 stairs, one more than the walk's 5 steps"),
    (["--stair-count", 3, "--stair-height", "0.05,0.06"],
     "bipedlab walk: note: --stair-count 3 is not used: a rise list (--stair-height) is the staircase as "
     "given, its 2 stairs"),
])  # fmt: skip
def test_a_stair_count_not_walked_as_given_is_said(capsys, tmp_path, no_walk, args, line):
    code, out, err = run(capsys, tmp_path, "--terrain", "stairs", *args)
    assert code == "walked", err
    notes = [ln for ln in out.splitlines() if "--stair-count" in ln]
    assert len(notes) == 1 and notes[0].startswith(line), out


def test_a_config_s_stair_count_is_named_as_the_file_s(capsys, tmp_path, no_walk):
    cfg = tmp_path / "w.toml"
    cfg.write_text('terrain = "stairs"\nstair_count = 3\nsteps = 4\n')
    code, out, err = run(capsys, tmp_path, "--config", cfg)
    assert code == "walked", err
    assert f"note: stair_count = 3 (in {cfg}) is raised to 5 stairs, one more than the walk's 4 steps" in out


@pytest.mark.parametrize("args", [
    ["--stair-count", 12, "--steps", 5],  # walked as given
    ["--steps", 5],  # the default count, raised as documented (no count asked)
    ["--stair-count", 2, "--steps", 5, "--quiet"],  # --quiet: no notes
])  # fmt: skip
def test_no_note_where_the_count_is_walked_as_asked_or_quiet(capsys, tmp_path, no_walk, args):
    code, out, err = run(capsys, tmp_path, "--terrain", "stairs", *args)
    assert code == "walked", err
    assert "--stair-count" not in out and "stair_count" not in out, out


@pytest.mark.parametrize("args, given", [
    (["--pattern", "torso-heavy"], "--pattern torso-heavy"),
    (["--pattern", "random", "--seed", 3], "--pattern random"),
])  # fmt: skip
def test_a_pattern_without_uncertainty_is_refused_naming_both(capsys, tmp_path, no_walk, args, given):
    code, out, err = run(capsys, tmp_path, "--steps", 2, *args)
    assert code == 2, (code, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"bipedlab: error: {given} chooses how --uncertainty E "
                                                   "perturbs the plant, and this walk gives no --uncertainty")
    assert not (tmp_path / "o").exists()


def test_an_unknown_pattern_is_named_so_with_or_without_uncertainty(capsys, tmp_path, no_walk):
    """Not told to add an --uncertainty only to be told next that the pattern is unknown (D119)."""
    for extra in ([], ["--uncertainty", 0.3]):
        code, out, err = run(capsys, tmp_path, "--steps", 2, "--pattern", "bogus", *extra)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 2 and len(lines) == 1 and "unknown pattern 'bogus'" in lines[0], (code, err)


def test_a_config_s_pattern_without_uncertainty_is_refused_naming_the_file(capsys, tmp_path, no_walk):
    cfg = tmp_path / "w.toml"
    cfg.write_text('pattern = "torso-light"\nsteps = 2\n')
    code, out, err = run(capsys, tmp_path, "--config", cfg)
    assert code == 2 and f"pattern = 'torso-light' (in {cfg}) chooses how --uncertainty E" in err, err


@pytest.mark.parametrize("args", [
    ["--pattern", "torso-heavy", "--uncertainty", 0.45],
    ["--pattern", "torso-heavy", "--uncertainty", 0],  # the exact model, asked for in so many words
    ["--uncertainty", 0.3],  # the default pattern
])  # fmt: skip
def test_a_pattern_with_an_uncertainty_walks(capsys, tmp_path, no_walk, args):
    code, out, err = run(capsys, tmp_path, "--steps", 2, "--quiet", *args)
    assert code == "walked", err
