"""Bad input on every command: a one-line error with exit 2 before any work, an honest
status, or a completed run in bounded memory; never a traceback (issue 17).

The extreme inputs run in a subprocess under a 4 GB address-space cap (``RLIMIT_AS``), so a
regression that allocates without bound fails here instead of taking the machine.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bipedlab import _paths, report
from bipedlab.cli import main

SRC = str(Path(__file__).resolve().parents[1] / "src")
CAP = 4_000_000_000  # bytes of address space


def _cap(limit=CAP):
    def preexec():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return preexec


def start(*args, limit=CAP, cwd=None) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen(
        [sys.executable, "-m", "bipedlab.cli", *map(str, args)], env=env, cwd=cwd,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_cap(limit),
    )  # fmt: skip


def capped(*args, timeout=120, limit=CAP, cwd=None):
    """(exit code, stdout, stderr, wall seconds) of ``bipedlab ARGS`` under the cap."""
    t0 = time.perf_counter()
    proc = start(*args, limit=limit, cwd=cwd)
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err, time.perf_counter() - t0


def cli(capsys, *args):
    """(exit code, stderr) of ``main(args)`` in this process."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


def one_line_error(code, err, *words):
    assert code == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "error" in lines[0], err
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.fixture
def unwritable(tmp_path):
    """A directory no file can be created in (a read-only one; /sys for root)."""
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        (d / "probe").touch()
    except OSError:
        yield d
        d.chmod(0o700)
        return
    (d / "probe").unlink()
    d.chmod(0o700)
    try:
        (Path("/sys") / ".bipedlab-probe").touch()
    except OSError:
        yield Path("/sys")
        return
    pytest.skip("no unwritable directory here")


# -- output paths, checked before any work ---------------------------------------------------
SWEEP = """
[sweep]
seed = 1
[base]
steps = 1
"""


@pytest.fixture
def files(tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    sweep = tmp_path / "s.toml"
    sweep.write_text(SWEEP)
    results = tmp_path / "r.csv"
    results.write_text(
        "config_hash,run_index,status,success,uncertainty,average_tracking_error\n"
        "h,0,completed_steps,True,0.1,0.5\n"
    )
    return f, sweep, results


def _commands(out, sweep, results, kind):
    """Each writing command with ``out`` as its output (a directory or a file)."""
    cmds = [
        ["walk", "--steps", "100000", "--no-animation", "--quiet", "--out", out],
        ["analyze", "path", "--out", out],
        ["analyze", "gait", "--out", out],
        ["study", "tzafestas-ct-bandwidth", "--quick", "--quiet", "--out", out],
        ["sweep", "--plot", results, "--figures", out],
    ]
    if kind == "file":  # commands whose output is a file
        cmds = [
            ["sweep", sweep, "--out", out, "--workers", "0", "--no-progress"],
            ["report", "--no-run", "--out", out],
            ["export-model", "rabbit", "--format", "urdf", "--out", out],
        ]
    return cmds


@pytest.fixture
def no_work(monkeypatch):
    """Every command's work refuses to start: a path error must come before it."""
    import importlib

    import bipedlab.analysis.cyclic
    import bipedlab.analysis.poincare
    import bipedlab.studies
    import bipedlab.sweep.plots
    import bipedlab.sweep.runner

    def refuse(*args, **kwargs):
        raise AssertionError("the work started before the output path was checked")

    sim = importlib.import_module("bipedlab.sim.simulate")  # the module, not the function
    for module, name in ((sim, "prepare"), (bipedlab.studies, "run"),
                         (bipedlab.analysis.cyclic, "CyclicAnalysis"), (bipedlab.sweep.plots, "plot_results"),
                         (bipedlab.sweep.runner, "run_sweep"), (report, "write_report"),
                         (bipedlab.analysis.poincare, "analyze")):  # fmt: skip
        monkeypatch.setattr(module, name, refuse)


@pytest.mark.parametrize("where", ["existing file", "under a file", "unwritable"])
def test_every_directory_output_is_checked_before_any_work(capsys, files, unwritable, no_work, where):
    f, sweep, results = files
    out = {"existing file": f, "under a file": f / "sub", "unwritable": unwritable / "sub"}[where]
    for cmd in _commands(out, sweep, results, "dir"):
        code, err = cli(capsys, *cmd)
        one_line_error(code, err, str(out) if where != "under a file" else str(f))


@pytest.mark.parametrize("where", ["a directory", "under a file", "unwritable"])
def test_every_file_output_is_checked_before_any_work(capsys, files, unwritable, tmp_path, no_work, where):
    f, sweep, results = files
    out = {"a directory": tmp_path, "under a file": f / "x.csv", "unwritable": unwritable / "x.csv"}[where]
    for cmd in _commands(out, sweep, results, "file"):
        code, err = cli(capsys, *cmd)
        one_line_error(code, err, "--out")
        assert not Path(str(out) + ".parts").exists()


def test_a_bad_out_exits_2_in_a_process_without_a_traceback(files):
    f, _, _ = files
    code, out, err, wall = capped("walk", "--steps", "100000", "--quiet", "--out", f / "x")
    one_line_error(code, err, "is a file, not a directory")


# -- extreme inputs under the cap --------------------------------------------------------------
def test_control_period_1e_9_is_refused_at_once(tmp_path):
    code, _, err, wall = capped("walk", "--control-period", "1e-9", "--steps", "2", "--quiet",
                                "--out", tmp_path)  # fmt: skip
    one_line_error(code, err, "control_period must be at least 1e-06 s")
    assert not any(tmp_path.iterdir())


def test_a_control_period_of_1e_300_in_a_config_is_refused(tmp_path):
    cfg = tmp_path / "w.toml"
    cfg.write_text("control_period = 1e-300\nsteps = 2\n")
    code, _, err, _ = capped("walk", "--config", cfg, "--quiet", "--out", tmp_path / "o")
    one_line_error(code, err, "control_period")


def test_uncertainty_5_gives_a_status_or_an_error(tmp_path):
    code, out, err, wall = capped("walk", "--uncertainty", "5", "--steps", "5", "--no-animation", "--quiet",
                                  "--out", tmp_path / "o")  # fmt: skip
    assert code in (0, 1, 2) and "Traceback" not in err, err
    if code == 1:  # the walk ended early: an honest status, its outputs written
        assert json.loads((tmp_path / "o" / "summary.json").read_text())["status"] != "running"


def test_a_1_m_stair_gives_a_status_or_an_error(tmp_path):
    code, out, err, wall = capped("walk", "--terrain", "stairs", "--stair-height", "1.0", "--steps", "4",
                                  "--no-animation", "--quiet", "--out", tmp_path / "o")  # fmt: skip
    assert code in (1, 2) and "Traceback" not in err, err


def _peak_rss(pid) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmHWM")


def _cpu_seconds(pid) -> float:
    """User + system CPU seconds the process ``pid`` has used (/proc/PID/stat, fields 14-15)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")
@pytest.mark.parametrize("cpu", [10.0, pytest.param(40.0, marks=pytest.mark.slow)])
def test_a_100000_step_walk_runs_in_bounded_memory(tmp_path, cpu):
    """The walk is announced with its log estimate, then runs with a flat memory use: under
    a 3 GB cap the old growing log died (MemoryError, exit 1) after 4.9 s of the walk's CPU
    (D112: measured with the log budget lifted, its peak 1.46 GB); now the process walks on
    (or completes) with its peak resident memory well under the cap. Watched until the walk
    has used ``cpu`` seconds of CPU, twice and eight times that (not wall time: on a loaded
    machine a 25 s watch saw fewer samples, on an idle one it cost 25 s of CPU), at most
    120 s of wall."""
    proc = start("walk", "--steps", "100000", "--no-animation", "--quiet", "--out", tmp_path / "o",
                 limit=3_000_000_000)  # fmt: skip
    peak = used = 0.0
    try:
        t0 = time.monotonic()
        while time.monotonic() - t0 < 120 and used < cpu and proc.poll() is None:
            try:
                peak = max(peak, _peak_rss(proc.pid))
                used = _cpu_seconds(proc.pid)
            except OSError:  # it ended between poll and read
                break
            time.sleep(0.25)
        code = proc.poll()
    finally:
        proc.kill()
        _, err = proc.communicate()
    assert code in (None, 0), err
    assert 0 < peak < 1.5e9, peak
    assert "keeping every" in err and "GiB log" in err


# -- smaller defects -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "args, words",
    [
        (["models", "rabbit", "--state", "a,b"], "--state must be comma-separated finite numbers"),
        (["models", "rabbit", "--state", "nan,0,0,0,0"], "--state"),
        (["models", "rabbit", "--state", "0,0,0,0,0", "--rates", "1e200,0,0,0,0"], "overflow"),
        (["models", "rabbit", "--state", "1,2"], "theta"),
        (["walk", "--seed", "-1", "--steps", "1", "--quiet"], "seed"),
        (["walk", "--duration", "1e12", "--quiet"], "control samples"),  # with --steps: both refused (D159)
    ],
)
def test_small_defects_are_one_line_errors(capsys, tmp_path, args, words):
    code, err = cli(capsys, *args, *(["--out", tmp_path / "o"] if args[0] == "walk" else []))
    one_line_error(code, err, words)


def test_models_at_a_huge_state_prints_no_nan(capsys):
    code, err = cli(capsys, "models", "rabbit", "--state", "1e308,1e308,1e308,1e308,1e308")
    out = capsys.readouterr().out
    assert code == 2 or (code == 0 and "nan" not in out.lower()), (code, out, err)


def test_a_negative_seed_in_a_sweep_file_names_seed(capsys, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[sweep]\nseed = 1\n[base]\nsteps = 1\nseed = -1\n")
    code, err = cli(capsys, "sweep", f, "--dry-run")
    one_line_error(code, err, "seed")


def test_non_utf8_toml_names_the_file(capsys, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_bytes(b"steps = 2\nmodel = '\xff\xfe'\n")
    for cmd in (["sweep", f, "--dry-run"], ["walk", "--config", f, "--quiet", "--out", tmp_path / "o"]):
        code, err = cli(capsys, *cmd)
        one_line_error(code, err, "bad.toml", "not UTF-8")


@pytest.mark.parametrize(
    "text, words",
    [
        ("config_hash,run_index,status,success,uncertainty\nh,0,completed_steps,True\n", "line 2: 4 fields"),
        ("config_hash,run_index,status,success,x\nh,zero,completed_steps,True,1\n", "'run_index' has 'zero'"),
        ("a,b\n1,2\n", "not a sweep's results"),
        (b"a,b\n\xff,2\n", "not UTF-8"),
    ],
)
def test_a_malformed_results_file_names_itself(capsys, tmp_path, text, words):
    f = tmp_path / "bad.csv"
    (f.write_bytes if isinstance(text, bytes) else f.write_text)(text)
    code, err = cli(capsys, "sweep", "--plot", f)
    one_line_error(code, err, "bad.csv", words)


def test_a_ragged_path_file_names_itself(capsys, tmp_path):
    f = tmp_path / "ragged.json"
    f.write_text(json.dumps({"coefficients": [[1, 2, 3], [1, 2]]}))
    code, err = cli(capsys, "analyze", "path", "--path", f)
    one_line_error(code, err, "ragged.json", "5 x 5")
    f.write_text("{not json")
    code, err = cli(capsys, "analyze", "path", "--path", f)
    one_line_error(code, err, "ragged.json", "not JSON")


# -- sweep sizes -----------------------------------------------------------------------------------
def _sweep_file(tmp_path, body):
    f = tmp_path / "big.toml"
    f.write_text("[sweep]\nseed = 1\n" + body)
    return f


@pytest.mark.parametrize(
    "body",
    [
        "[base]\nsteps = 2\n[[axes]]\nname = 'uncertainty'\nlinspace = [1, 2, 1000000000]\n",
        "draws = 1000000\n[base]\nsteps = 2\n[[axes]]\nname = 'uncertainty'\nuniform = [0, 1]\n",
        "draws = 100000\n[base]\nsteps = 2\n" + "".join(
            f"[[axes]]\nname = 'initial.theta_offset.{k}'\nvalues = {list(range(2000))}\n"
            for k in (1, 2, 3, 4, 5)
        ),
    ],
)
def test_a_huge_sweep_is_refused_before_it_is_made(tmp_path, body):
    code, _, err, wall = capped("sweep", _sweep_file(tmp_path, body), "--dry-run")
    one_line_error(code, err, "above the limit of 100000", "--max-runs")


def test_max_runs_raises_the_limit_and_the_count_is_printed(capsys, tmp_path):
    body = "draws = 150000\n[base]\nsteps = 20\n[[axes]]\nname = 'mu'\nuniform = [0.5, 1]\n"
    f = _sweep_file(tmp_path, body)
    code, err = cli(capsys, "sweep", f, "--dry-run")
    one_line_error(code, err, "150000 runs")
    assert main(["sweep", str(f), "--dry-run", "--max-runs", "200000"]) == 0
    out = capsys.readouterr().out
    assert "150000 runs" in out and "estimated time: about" in out
    code, err = cli(capsys, "sweep", f, "--dry-run", "--max-runs", "0")
    one_line_error(code, err, "--max-runs")


def test_a_sweep_says_its_run_count_and_duration_before_it_starts(capsys, tmp_path):
    f = _sweep_file(tmp_path, "[base]\nsteps = 1\n")
    assert main(["sweep", str(f), "--workers", "0", "--no-progress", "--out", str(tmp_path / "r.csv")]) == 0
    err = capsys.readouterr().err
    assert "1 runs, about" in err and "worker(s)" in err
    # What the estimate leaves out is said (D159: 50 s estimated, over 200 s taken at load 5)
    assert "the simulation alone" in err and "set-up and a loaded machine not counted" in err


# -- provenance and the report -----------------------------------------------------------------------
@pytest.mark.usefixtures("figures_unwritten")  # its outputs' provenance: the PNGs are not read
def test_walk_outputs_carry_provenance(tmp_path):
    from bipedlab import __version__
    from bipedlab.scenario import Scenario
    from bipedlab.walk import walk

    done = walk(Scenario(steps=2, seed=5, pattern="random", uncertainty=0.1), tmp_path, animation=False)
    with np.load(tmp_path / "result.npz") as z:
        meta = json.loads(str(z["meta"]))
    assert meta["bipedlab_version"] == __version__
    assert meta["settings"]["seed"] == 5 and meta["settings"]["control_period"] == 0.002
    head = [line for line in (tmp_path / "events.csv").read_text().splitlines() if line.startswith("#")]
    keys = {line[2:].split(":", 1)[0] for line in head}
    assert keys == {"bipedlab", "status", "seed", "scenario", "simulation"}
    assert f"# bipedlab: {__version__}" in head and "# seed: 5" in head
    assert json.loads(head[3].split(": ", 1)[1])["uncertainty"] == 0.1
    assert done.summary["provenance"]["bipedlab"] == __version__ or "bipedlab" in json.dumps(done.summary)


def test_the_report_refuses_figures_outside_their_directory(tmp_path):
    secret = tmp_path / "secret.png"
    secret.write_bytes(b"\x89PNG not really")
    d = tmp_path / "res" / "study"
    d.mkdir(parents=True)
    (d / "ok.png").write_bytes(b"\x89PNG")
    for bad in ("../../secret.png", str(secret), "../study/../../secret.png"):
        warnings = []
        html = report._figure(d, bad, "as Fig. 1", warnings)
        assert "not embedded" in html and "base64" not in html
        assert "leaves its results directory" in warnings[0]
    (d / "link.png").symlink_to(secret)
    warnings = []
    assert "base64" not in report._figure(d, "link.png", "as Fig. 1", warnings) and warnings
    warnings = []
    assert "base64" in report._figure(d, "ok.png", "as Fig. 1", warnings) and not warnings


def test_inside():
    assert _paths.inside("/a/b", "c/d.png") and not _paths.inside("/a/b", "../c.png")
    assert not _paths.inside("/a/b", "/etc/passwd")


def test_the_path_analysis_carries_provenance(capsys):
    from bipedlab import __version__

    assert main(["analyze", "path", "--json", "--mu", "0.7"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["provenance"]["bipedlab"] == __version__
    assert data["settings"]["model"] == "rabbit" and data["settings"]["mu"] == 0.7


def test_a_walk_of_more_steps_than_its_impact_budget_is_refused_before_it_starts(tmp_path):
    """review19: the samples' limit (1e9 at 0.5 s a step) let ``--steps 2200000`` through at the default
    period (up to 4e6; 2e7 at ``--control-period 0.01``), past the 2097152 impacts of D176's budget: the
    walk ran ~20 min and ended records_full. Now refused before it starts, the limit itself accepted."""
    from bipedlab import Scenario, _limits

    most = _limits.walk_step_limit(Scenario())
    assert most == 2**29 // 256 - 2
    for fields in ({"steps": 2_200_000}, {"steps": most + 1}, {"duration": (most + 1) * _limits.STEP_TIME},
                   {"steps": 19_999_000, "control_period": 0.01}):  # fmt: skip
        with pytest.raises(ValueError, match=rf"more than the {most} impacts a run records.*records_full"):
            _limits.before_walk(Scenario(**fields), tmp_path / "o")
    assert _limits.before_walk(Scenario(steps=most, control_period=0.01), tmp_path / "o")["stride"] >= 1


def test_records_full_is_told_in_the_command_s_words():
    """review19: RECORDS_FULL's advice, "Pass a larger `max_log_bytes`", is no walk option."""
    from bipedlab.cli import _for_the_command
    from bipedlab.sim.result import Status

    told = _for_the_command(Status.RECORDS_FULL.message)
    assert "Pass a larger" not in told and "Scenario.run(max_log_bytes=...)" in told
