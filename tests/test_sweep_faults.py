"""Killed processes: a worker SIGKILLed mid-sweep, the sweep itself killed and resumed, a run
that kills its worker every time. Every run ends up recorded exactly once."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from bipedlab.sweep import load_config, read_results, run_sweep
from bipedlab.sweep.runner import EXECUTION_COLUMNS, run_indices
from bipedlab.sweep.store import ResultStore

psutil = pytest.importorskip("psutil")

# 20 walks of 60 steps (~0.06 s each): long enough to kill a worker while runs are in flight.
# The posture gait (Tzafestas §4.1, held touchdown posture): these tests are about processes,
# not gaits, and its plan is made in ~0.01 s where the default gait's cycle search takes ~1.6 s
# of CPU in every fresh process (each pool worker, each Dask worker, each restarted one: D58).
SWEEP = """
[sweep]
name = "faults"
seed = 99
draws = 10

[base]
model = "tzafestas-small"
controller = "ct"
gait = "posture"
pattern = "random"
steps = 60

[[axes]]
name = "uncertainty"
values = [0.2, 0.6]
"""
N_RUNS = 20
SRC = str(Path(__file__).resolve().parents[1] / "src")


def start(config: Path, out: Path, *args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    cmd = [sys.executable, "-m", "bipedlab.cli", "sweep", str(config), "--out", str(out), "--no-progress"]
    return subprocess.Popen(
        cmd + list(args),
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def wait_for_first_part(proc: subprocess.Popen, store: ResultStore, timeout=300.0) -> None:
    t0 = time.monotonic()
    while not (store.parts.is_dir() and any(store.parts.glob("part-*.jsonl"))):
        if proc.poll() is not None:
            raise AssertionError(f"the sweep ended before any part was written: {proc.communicate()}")
        if time.monotonic() - t0 > timeout:
            proc.kill()
            raise AssertionError("no part file within the timeout")
        time.sleep(0.005)


def pool_workers(proc: subprocess.Popen) -> list:
    kids = psutil.Process(proc.pid).children(recursive=True)
    return [p for p in kids if any("spawn_main" in part for part in p.cmdline())]


def physics(rows):
    return [{k: v for k, v in r.items() if k not in EXECUTION_COLUMNS} for r in rows]


@pytest.fixture(scope="module", autouse=True)
def warm_numba_cache():
    """Compile here once, so that the subprocesses load numba's disk cache instead of compiling.

    The sweep's own path (the batched lanes), not just ``simulate``: on a cold cache the
    workers would otherwise compile the lane loop (minutes) inside the kill tests' timeouts.
    """
    rows = run_indices(load_config(tomllib.loads(SWEEP)), [0])
    assert rows[0]["status"] != "error"


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("faults") / "faults.toml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def killed_worker_rows(sweep_file):
    """Run the sweep on 2 workers and SIGKILL one of them as soon as the first chunk is in."""
    out = sweep_file.with_name("killed-worker.csv")
    store = ResultStore(out, load_config(sweep_file).hash)
    proc = start(sweep_file, out, "--workers", "2", "--chunk", "1")
    wait_for_first_part(proc, store)
    workers = pool_workers(proc)
    assert workers, "no pool worker process found"
    recorded_at_kill = len(store.rows())
    os.kill(workers[0].pid, signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    return recorded_at_kill, read_results(out), stdout


def test_a_killed_worker_runs_are_retried_and_every_result_exists_once(killed_worker_rows):
    recorded_at_kill, rows, stdout = killed_worker_rows
    assert recorded_at_kill < N_RUNS  # the kill came mid-sweep
    assert sorted(r["run_index"] for r in rows) == list(range(N_RUNS))  # exactly once each
    assert len({(r["config_hash"], r["run_index"], r["seed_key"]) for r in rows}) == N_RUNS
    # the runs in flight on the broken pool were computed again, and none became an error
    assert max(r["attempts"] for r in rows) == 2
    assert all(r["status"] != "error" for r in rows), [r["error"] for r in rows]
    assert f"computed {N_RUNS}" in stdout


def test_a_killed_sweep_resumes_with_only_the_missing_keys(sweep_file, killed_worker_rows):
    out = sweep_file.with_name("killed-sweep.parquet")
    config = load_config(sweep_file)
    store = ResultStore(out, config.hash)
    proc = start(sweep_file, out, "--workers", "1", "--chunk", "2")
    wait_for_first_part(proc, store)
    os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its workers, at once
    proc.communicate(timeout=60)
    assert not out.exists()  # never consolidated
    before = store.recorded_indices()
    assert 0 < len(before) < N_RUNS
    summary = run_sweep(config, out, workers=0, resume=True, progress=False)
    assert summary.skipped == len(before)
    assert summary.computed == N_RUNS - len(before)
    rows = read_results(out)
    assert [r["run_index"] for r in rows] == list(range(N_RUNS))
    # the same rows as the sweep that lost a worker: the physics never depends on the execution
    _, other, _ = killed_worker_rows
    assert physics(rows) == physics(other)


def test_a_killed_dask_worker_runs_are_rescheduled(sweep_file, killed_worker_rows):
    pytest.importorskip("distributed")
    out = sweep_file.with_name("killed-dask-worker.parquet")
    store = ResultStore(out, load_config(sweep_file).hash)
    proc = start(sweep_file, out, "--dask-local", "2", "--chunk", "1")
    wait_for_first_part(proc, store)
    workers = pool_workers(proc)
    assert len(workers) == 2, [w.cmdline() for w in workers]
    recorded_at_kill = len(store.rows())
    os.kill(workers[0].pid, signal.SIGKILL)  # its nanny starts a new one
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    assert recorded_at_kill < N_RUNS
    rows = read_results(out)
    assert [r["run_index"] for r in rows] == list(range(N_RUNS))
    assert all(r["status"] != "error" for r in rows)
    _, other, _ = killed_worker_rows
    assert physics(rows) == physics(other)


POISON = 4


def poison_task(config, indices):
    """A task whose run POISON kills its worker process, every time."""
    if POISON in indices:
        os.kill(os.getpid(), signal.SIGKILL)
    return run_indices(config, indices)


def test_a_run_that_always_kills_its_worker_becomes_an_error_row(tmp_path):
    config = load_config(
        {
            "sweep": {"seed": 5, "draws": 8},
            "base": {"steps": 2, "gait": "posture", "pattern": "random", "uncertainty": 0.3},
        }
    )
    out = tmp_path / "poison.csv"
    summary = run_sweep(
        config, out, workers=2, chunk_size=2, max_attempts=2, task=poison_task, progress=False
    )
    rows = read_results(out)
    assert [r["run_index"] for r in rows] == list(range(8))
    bad = rows[POISON]
    assert bad["status"] == "error" and bad["attempts"] == 2
    assert bad["error"].startswith("worker crashed 2 time(s)") and "BrokenProcessPool" in bad["error"]
    assert all(r["status"] == "completed_steps" for r in rows if r["run_index"] != POISON)
    assert (summary.errors, summary.crashed, summary.computed) == (1, 1, 8)


def raising_task(config, indices):
    """A task that raises (not a dead worker) for run POISON."""
    if POISON in indices:
        raise RuntimeError("no such luck")
    return run_indices(config, indices)


@pytest.mark.parametrize("workers", [0, 1])
def test_a_task_that_raises_is_an_error_row_not_a_crash(tmp_path, workers):
    config = load_config({"sweep": {"seed": 5, "draws": 6}, "base": {"steps": 2, "gait": "posture"}})
    out = tmp_path / "raise.csv"
    summary = run_sweep(
        config, out, workers=workers, chunk_size=3, max_attempts=2, task=raising_task, progress=False
    )
    rows = read_results(out)
    assert [r["run_index"] for r in rows] == list(range(6))
    bad = rows[POISON]
    assert bad["status"] == "error" and bad["attempts"] == 2
    assert bad["error"] == "task failed 2 time(s) running this run: RuntimeError: no such luck"
    assert all(r["success"] for r in rows if r["run_index"] != POISON)
    assert (summary.errors, summary.crashed) == (1, 0)


class _PoolThatBreaksAtSubmit:
    """A stand-in for ProcessPoolExecutor that runs tasks at once, in this process.

    The first pool made accepts ``ok_submits`` tasks, then its next ``submit`` raises
    ``BrokenProcessPool``, as a real pool's does when a worker died after the last result
    came back: the race the landing CI of 2026-12-22 hit. Later pools never break.
    """

    made = 0

    def __init__(self, workers, mp_context=None, initializer=None, initargs=(), ok_submits=3):
        type(self).made += 1
        self.left = ok_submits if type(self).made == 1 else None

    def submit(self, fn, *args):
        from concurrent.futures import Future
        from concurrent.futures.process import BrokenProcessPool

        if self.left is not None:
            if self.left == 0:
                raise BrokenProcessPool("a worker died after the last result")
            self.left -= 1
        fut = Future()
        fut.set_result(fn(*args))
        return fut

    def shutdown(self, wait=True, cancel_futures=False):
        pass


def index_rows(config, indices):
    return [{"run_index": i} for i in indices]


def test_a_pool_found_broken_at_submit_is_restarted_and_the_chunk_runs_once(monkeypatch):
    from bipedlab.sweep import executors

    monkeypatch.setattr(executors, "ProcessPoolExecutor", _PoolThatBreaksAtSubmit)
    monkeypatch.setattr(_PoolThatBreaksAtSubmit, "made", 0)
    pool = executors.LocalPool(2)
    recorded = []
    pool.run(index_rows, None, [[i] for i in range(7)], recorded.extend, max_attempts=2)
    assert sorted(r["run_index"] for r in recorded) == list(range(7))  # each exactly once
    # the chunk refused by the broken pool never ran: no attempt is counted against it
    assert all(r["attempts"] == 1 for r in recorded)
    assert (pool.restarts, _PoolThatBreaksAtSubmit.made) == (1, 2)


def numba_threads_task(config, indices):
    """Launch numba's thread pool, then compile: what a pooled run on a cold cache does."""
    import numba

    @numba.njit(parallel=True)
    def total(n):
        s = 0.0
        for i in numba.prange(n):
            s += i
        return s

    @numba.njit
    def later(x):
        return x + 1

    total(10)  # launches the thread pool
    later(1)  # a compile after the launch reloads numba's config from the environment
    return [
        {"run_index": i, "config": numba.config.NUMBA_NUM_THREADS, "threads": numba.get_num_threads()}
        for i in indices
    ]


def test_a_pool_worker_runs_numba_on_one_thread_and_can_compile_after_a_parallel_call():
    from bipedlab.sweep import executors

    config = load_config({"sweep": {"seed": 1, "draws": 1}, "base": {"steps": 1}})
    recorded = []
    executors.LocalPool(1).run(numba_threads_task, config, [[0]], recorded.extend, max_attempts=1)
    assert [r.get("error") for r in recorded] == [None]
    assert (recorded[0]["config"], recorded[0]["threads"]) == (1, 1)


def _alive(pids) -> list:
    out = []
    for pid in pids:
        try:
            p = psutil.Process(pid)
            if p.status() != psutil.STATUS_ZOMBIE:
                out.append(pid)
        except psutil.NoSuchProcess:
            pass
    return out


def test_killing_the_driver_alone_ends_its_workers_then_the_sweep_resumes(sweep_file, killed_worker_rows):
    """SIGKILL of the driver's pid only (not its process group): the pool workers and the
    resource tracker exit by themselves (issue 17); the resumed sweep computes only the
    missing runs and gives the same rows as a sweep never killed."""
    out = sweep_file.with_name("killed-driver.csv")
    config = load_config(sweep_file)
    store = ResultStore(out, config.hash)
    proc = start(sweep_file, out, "--workers", "2", "--chunk", "1")
    wait_for_first_part(proc, store)
    workers = [p.pid for p in pool_workers(proc)]
    assert workers, "no pool worker process found"
    # every child (the workers, the resource tracker), the workers first: the pool may have
    # started one more since
    kids = sorted(set(workers) | {p.pid for p in psutil.Process(proc.pid).children(recursive=True)})
    os.kill(proc.pid, signal.SIGKILL)  # the driver alone
    proc.wait(timeout=60)  # not communicate(): orphans would hold its pipes open
    t0 = time.monotonic()
    while _alive(kids) and time.monotonic() - t0 < 20.0:
        time.sleep(0.1)
    left = _alive(kids)
    for pid in left:  # do not leave them behind even when the test fails
        os.kill(pid, signal.SIGKILL)
    proc.stdout.close()
    proc.stderr.close()
    assert not left, f"{len(left)} of the driver's {len(kids)} children outlived it"
    assert not out.exists()
    before = store.recorded_indices()
    assert 0 < len(before) < N_RUNS
    summary = run_sweep(config, out, workers=0, resume=True, progress=False)
    assert summary.skipped == len(before) and summary.computed == N_RUNS - len(before)
    rows = read_results(out)
    assert [r["run_index"] for r in rows] == list(range(N_RUNS))
    _, other, _ = killed_worker_rows
    assert physics(rows) == physics(other)


ORPHAN = """
import os, sys, time
from pathlib import Path

driver, log = int(sys.argv[1]), Path(sys.argv[2])
t0 = time.monotonic()
while os.getppid() == driver and time.monotonic() - t0 < 60:  # a worker still importing
    time.sleep(0.01)
from bipedlab.sweep.executors import _worker_init

_worker_init(driver)
log.write_text("the worker outlived its driver")
time.sleep(60)
"""


def test_a_worker_whose_driver_died_while_it_was_starting_exits(tmp_path):
    """The pool's initializer, run after the driver is gone (a spawned worker imports for ~1.5 s
    before it runs; the driver can be killed meanwhile): the worker exits at once. It lived on
    when it took ``os.getppid()``, by then init's pid, for the driver's (D58)."""
    log, err = tmp_path / "survived", tmp_path / "stderr"
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    # The "driver": starts the worker with its own pid, says the worker's pid, exits at once.
    driver = (
        "import os, subprocess, sys; "
        f"p = subprocess.Popen([sys.executable, '-c', {ORPHAN!r}, str(os.getpid()), {str(log)!r}], "
        f"stderr=open({str(err)!r}, 'w')); "
        "print(p.pid)"
    )
    out = subprocess.run([sys.executable, "-c", driver], env=env, capture_output=True, text=True, timeout=60)
    worker = int(out.stdout)
    t0 = time.monotonic()
    while _alive([worker]) and time.monotonic() - t0 < 60:
        time.sleep(0.05)
    left = _alive([worker])
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left and not log.exists(), "the orphaned worker lived on"
    assert err.read_text() == ""  # it exited by the initializer's check, not by an error
