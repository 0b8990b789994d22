"""The command line: --help, --version, models."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from bipedlab import __version__, models
from bipedlab.cli import main


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert __version__ in capsys.readouterr().out


def test_help_lists_commands(capsys):
    assert main([]) == 0
    assert "models" in capsys.readouterr().out


def test_models_lists_catalogue_with_sources(capsys):
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    for name in models.names():
        assert name in out
    assert "Table I" in out and "Westervelt" in out


def test_models_json_at_a_state_matches_the_engine(capsys):
    state = [0.1, -0.2, 0.05, 0.3, 0.1]
    rates = [1.0, 0.5, -0.2, 2.0, -1.0]
    args = [
        "models",
        "tzafestas-small",
        "--state",
        ",".join(map(str, state)),
        "--rates",
        ",".join(map(str, rates)),
    ]
    assert main(args + ["--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    m = models.get("tzafestas-small")
    assert np.allclose(report["mass_matrix"], m.mass_matrix(state), rtol=1e-15)
    assert np.allclose(np.add(report["h"], report["G"]), m.bias(state, rates), rtol=1e-14)
    assert np.allclose(report["swing_foot"], m.swing_foot(state))
    assert main(args) == 0
    assert "D(theta)" in capsys.readouterr().out


def test_models_bad_input(capsys):
    assert main(["models", "nao"]) == 2
    assert "unknown model 'nao'" in capsys.readouterr().err
    assert main(["models", "rabbit", "--state", "0,0"]) == 2
    assert "--state must hold 5 numbers" in capsys.readouterr().err  # the option named (D111)


def test_console_script_runs():
    out = subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", "models", "--json"], capture_output=True, text=True
    )
    assert out.returncode == 0
    assert {entry["name"] for entry in json.loads(out.stdout)} == set(models.names())


def test_a_closed_pipe_ends_the_command_quietly():
    """``bipedlab models | head -1``: the reader gone before the output is written ends the command with the
    shell's status for a closed pipe (141), not a traceback."""
    p = subprocess.Popen([sys.executable, "-m", "bipedlab.cli", "models"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)  # fmt: skip
    p.stdout.close()  # the reader goes away at once
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 141 and "Traceback" not in err and "BrokenPipe" not in err, err


def test_models_yang_prints_the_papers_coefficients(capsys):
    assert main(["models", "yang-kneeless"]) == 0
    out = capsys.readouterr().out
    for name in ("alpha_r12", "beta_l3", "gamma_r3", "eps_l1", "eps_r13"):
        assert name in out
    assert main(["models", "yang-kneeless", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["yang_exchange_coefficients"]["right-to-left"]["eps_l1"] == pytest.approx(
        0.745146, abs=1e-6
    )


def test_help_lists_walk_and_report(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "walk" in out and "report" in out and "study" in out


def test_walk_help_names_the_registered_controllers(capsys):
    from bipedlab import scenario

    with pytest.raises(SystemExit) as exc:
        main(["walk", "--help"])
    assert exc.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    for name in scenario.controller_names():
        assert name in out
    assert "--config" in out and "--uncertainty" in out and "--stair-height" in out


@pytest.fixture
def toy_studies(monkeypatch):
    import bipedlab.studies._load  # noqa: F401 - the real studies register now, not into ours
    from bipedlab.studies import base

    monkeypatch.setattr(base, "_REGISTRY", {})
    runs = []
    for name in ("toy-1", "toy-2"):

        @base.register(name, f"Toy {name}", "Toy (2000)")
        def run(quick, out, progress, name=name):
            runs.append((name, quick, progress))
            res = base.StudyResult(name, f"Toy {name}")
            res.add("speed", 0.5, 0.48, "m/s")
            res.passed = name != "toy-2"
            return res

    return runs


def test_study_list_and_all(toy_studies, tmp_path, capsys):
    assert main(["study", "--list"]) == 0
    out = capsys.readouterr().out
    assert "toy-1: Toy toy-1 (Toy (2000))" in out and "toy-2" in out
    # toy-2's checks fail: the run says so by its exit status
    assert main(["study", "--all", "--quick", "--out", str(tmp_path)]) == 1
    assert [(n, q) for n, q, _ in toy_studies] == [("toy-1", True), ("toy-2", True)]
    assert toy_studies[0][2] is None  # no progress bar when stdout is not a terminal
    assert (tmp_path / "toy-1" / "results.json").exists() and (tmp_path / "toy-2" / "results.json").exists()
    assert "paper        0.5  ours       0.48 m/s" in capsys.readouterr().out


def test_study_unknown_name(toy_studies, capsys):
    assert main(["study", "nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown study 'nope'" in err and "toy-1" in err


def test_walk_on_a_listed_staircase_walks_every_stair_by_default():
    """``--stair-height a,b,c`` without ``--steps``: the walk is the staircase's length (one stair per
    step), not the default 20 steps that the stair gaits would refuse; given steps are kept."""
    from bipedlab.cli import _walk_settings, build_parser

    def steps(*argv):
        return _walk_settings(build_parser().parse_args(["walk", *argv])).scenario.steps

    listed = ("--terrain", "stairs", "--stair-height", "0.03,0.07,-0.02,-0.05,0.1")
    assert steps(*listed) == 5
    assert steps(*listed, "--steps", "3") == 3
    assert steps("--terrain", "stairs", "--stair-height", "0.08") == 20  # a uniform flight: the default
    with pytest.raises(ValueError, match="--stair-height is an option of terrain stairs"):
        steps("--stair-height", "0.03,0.07")  # flat ground: a stairs flag is refused, not ignored (D111)
    from bipedlab.config import parse_settings  # a config file's table (or Python's) the same way

    assert parse_settings({"terrain": "stairs", "stair_height": [0.05, 0.06, -0.02]}).scenario.steps == 3
    with pytest.raises(ValueError, match="a stair walk is counted in steps"):  # not "steps 20 is more" (D159)
        parse_settings({"terrain": "stairs", "stair_height": [0.05, 0.06], "duration": 2.0})


def test_walk_prints_its_result_before_drawing_the_figures(tmp_path, capsys, monkeypatch):
    # D103: the summary table is the result, seen in a second or two; the figures and the
    # animation (seconds) come after it. What stdout held when the first figure was saved (each
    # figure is released unwritten: writing the five PNGs was most of the test's figure time, and
    # tests/test_walk.py's test_walk_writes_every_output checks a walk's PNGs are written; D118):
    import matplotlib.pyplot as plt

    from bipedlab.viz import style

    seen = []

    def save(fig, path):
        seen.append(capsys.readouterr().out)
        plt.close(fig)

    monkeypatch.setattr(style, "save", save)
    assert main(["walk", "--steps", "2", "--out", str(tmp_path / "w")]) == 0
    before, after = seen[0], capsys.readouterr().out
    assert before.startswith("bipedlab walk: tzafestas-small")
    assert "average tracking error" in before and "writing the figures and the animation" in before
    assert "outputs in" not in before and after.strip() == f"outputs in {tmp_path / 'w'}/"
    assert len(seen) == 5 and (tmp_path / "w" / "walk.gif").stat().st_size > 1000
