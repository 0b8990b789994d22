"""``bipedlab sweep``: the subcommand's messages, exit codes and outputs."""

from __future__ import annotations

from bipedlab.cli import main
from bipedlab.sweep import read_results

GOOD = """
[sweep]
name = "cli"
seed = 4
[base]
steps = 2
[[axes]]
name = "bandwidth"
values = [100.0, 150.0]
"""


def test_sweep_runs_resumes_and_plots(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(GOOD)
    out = tmp_path / "s.csv"
    assert main(["sweep", str(cfg), "--out", str(out), "--workers", "0", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "cli: 2 runs" in text and "computed 2, already there 0" in text
    assert "simulated s per wall s" in text
    assert [r["bandwidth"] for r in read_results(out)] == [100.0, 150.0]
    # a second run refuses to overwrite, --resume has nothing left to do
    assert main(["sweep", str(cfg), "--out", str(out), "--workers", "0", "--no-progress"]) == 2
    assert "exists; pass resume" in capsys.readouterr().err
    assert main(["sweep", str(cfg), "--out", str(out), "--resume", "--no-progress"]) == 0
    assert "computed 0, already there 2" in capsys.readouterr().out
    assert main(["sweep", "--plot", str(out), "--figures", str(tmp_path / "f")]) == 0
    assert (tmp_path / "f" / "fall_rate.png").exists()


def test_dry_run_prints_the_runs_and_runs_nothing(tmp_path, capsys):
    cfg = tmp_path / "d.toml"
    cfg.write_text(
        GOOD.replace("seed = 4", "seed = 4\ndraws = 3") + '[[axes]]\nname = "mu"\nuniform = [0.5, 1.0]\n'
    )
    assert main(["sweep", str(cfg), "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert "cli: 6 runs = bandwidth (2) x 3 draw(s)" in text and "mu ~ uniform[0.5, 1.0]" in text
    assert "  run 5: {'bandwidth': 150.0, 'mu': " in text
    assert not list(tmp_path.glob("*.parquet*"))


def test_sweep_errors_name_the_entry(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD.replace('name = "bandwidth"', 'name = "bandwith"'))
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bipedlab sweep: error: axes[0] 'bandwith': unknown axis")
    bad.write_text(GOOD.replace("seed = 4", "seed = -4"))
    assert main(["sweep", str(bad)]) == 2
    assert "[sweep] seed must be an integer >= 0, got -4" in capsys.readouterr().err
    bad.write_text(GOOD.replace("values = [100.0, 150.0]", "values = []"))
    assert main(["sweep", str(bad)]) == 2
    assert "axes[0] 'bandwidth': values is empty" in capsys.readouterr().err
    assert main(["sweep"]) == 2
    assert "give a sweep file" in capsys.readouterr().err
    assert main(["sweep", "--plot", str(tmp_path / "none.csv")]) == 2
    assert "no results file" in capsys.readouterr().err
    bad.write_text(GOOD)
    assert main(["sweep", str(bad), "--out", str(tmp_path / "x.json")]) == 2
    assert "results file must end in .parquet or .csv" in capsys.readouterr().err
