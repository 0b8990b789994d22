"""Ctrl-C in a sweep (D164): the driver stops at once (the chunks not started cancelled, a pool's workers
terminated rather than waited for), the chunks recorded are kept, ``SweepInterrupted`` says how many, and
a resumed sweep computes the rest: the rows those of an uninterrupted sweep.

The Ctrl-C is SIGINT to the driver, sent by the task of one run (STOP), which then sleeps a minute: a
driver that waited for its workers' chunks would take that minute.
"""

from __future__ import annotations

import os
import signal
import time
import tomllib

import pytest

from bipedlab.sweep import load_config, read_results, run_sweep
from bipedlab.sweep.runner import EXECUTION_COLUMNS, SweepInterrupted, run_indices
from bipedlab.sweep.store import ResultStore

SWEEP = """
[sweep]
seed = 11
draws = 6

[base]
steps = 6
gait = "posture"
pattern = "random"

[[axes]]
name = "uncertainty"
values = [0.2, 0.6]
"""
CONFIG = tomllib.loads(SWEEP)
N_RUNS = 12
STOP = 5
#: The driver's pid, for the tasks in the pool's or Dask's workers (their parent is not always it).
DRIVER = "BIPEDLAB_TEST_SWEEP_DRIVER"


def stopping_task(config, indices):
    """Run STOP's chunk sends the driver SIGINT (a Ctrl-C) and then takes a minute."""
    if STOP in indices:
        os.kill(int(os.environ[DRIVER]), signal.SIGINT)
        time.sleep(60)
    return run_indices(config, indices)


def physics(rows):
    return [{k: v for k, v in r.items() if k not in EXECUTION_COLUMNS} for r in rows]


@pytest.fixture(scope="module")
def config():
    return load_config(CONFIG)


@pytest.fixture(scope="module")
def reference(config, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ref.csv"
    run_sweep(config, out, workers=0, progress=False)
    rows = read_results(out)
    assert len(rows) == N_RUNS and all(r["status"] != "error" for r in rows)
    return physics(rows)


@pytest.fixture
def driver(monkeypatch):
    monkeypatch.setenv(DRIVER, str(os.getpid()))
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def interrupted(config, out, **kwargs):
    """Run the sweep to its Ctrl-C: (the SweepInterrupted, the seconds of the whole call)."""
    t0 = time.perf_counter()
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(config, out, chunk_size=1, task=stopping_task, progress=False, **kwargs)
    return info.value, time.perf_counter() - t0


def resumed_equal(config, out, err, reference):
    """The parts hold the runs the error counts; a resumed sweep computes the others; every row is the
    uninterrupted sweep's."""
    store = ResultStore(out, config.hash)
    kept = store.recorded_indices()
    assert err.kept == err.new == len(kept) and STOP not in kept
    assert isinstance(err, KeyboardInterrupt)
    assert str(err) == f"sweep interrupted: {len(kept)} of {N_RUNS} runs recorded"
    assert physics(sorted(store.rows(), key=lambda r: r["run_index"])) == [reference[i] for i in sorted(kept)]
    summary = run_sweep(config, out, workers=0, resume=True, progress=False)
    assert summary.skipped == len(kept) and summary.computed == N_RUNS - len(kept)
    assert physics(read_results(out)) == reference


def test_in_this_process(config, reference, driver, tmp_path):
    out = tmp_path / "inline.csv"
    err, seconds = interrupted(config, out, workers=0)
    assert err.kept == STOP  # the chunks before STOP's, one run each, in order
    assert seconds < 30  # the sleep came after the signal: never reached
    resumed_equal(config, out, err, reference)


def test_on_a_process_pool_the_workers_are_terminated(config, reference, driver, tmp_path):
    import multiprocessing

    out = tmp_path / "pool.csv"
    err, seconds = interrupted(config, out, workers=2)
    assert seconds < 30, seconds  # STOP's worker sleeps 60 s: it was not waited for
    deadline = time.monotonic() + 10
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not multiprocessing.active_children()  # no worker left behind
    resumed_equal(config, out, err, reference)


def test_on_dask_the_futures_are_cancelled(config, reference, driver, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "dask.csv"
    err, seconds = interrupted(config, out, dask_local=2)
    assert seconds < 40, seconds  # the cluster's close included; STOP's task sleeps 60 s
    resumed_equal(config, out, err, reference)


def test_the_command_line_says_what_was_kept(config, driver, tmp_path, capsys, monkeypatch):
    """``bipedlab sweep`` on Ctrl-C: exit 130 and one line with the runs kept and what --resume does."""
    from bipedlab.cli import INTERRUPTED, main
    from bipedlab.sweep import runner

    real = runner.run_sweep

    def with_the_stopping_task(*args, **kwargs):
        return real(*args, **{**kwargs, "task": stopping_task, "chunk_size": 1})

    monkeypatch.setattr(runner, "run_sweep", with_the_stopping_task)  # sweep.cli imports it when it runs
    path = tmp_path / "s.toml"
    path.write_text(SWEEP)
    out = tmp_path / "s.csv"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "0", "--no-progress"]) == INTERRUPTED
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("bipedlab sweep: interrupted (Ctrl-C) after ")
    assert err.endswith(f": {STOP} of {N_RUNS} runs kept ({STOP} by this sweep) in {out}.parts/; "
                        f"--resume computes the other {N_RUNS - STOP}")  # fmt: skip


def test_dask_workers_start_ignoring_sigint(driver):
    """A terminal's Ctrl-C reaches the whole process group: the LocalCluster's workers are started with
    SIGINT ignored (review15's mend, 2f71dfe; before it each printed a traceback before the driver's
    line), and the driver's own handler is Python's again once the cluster is up (review16)."""
    pytest.importorskip("distributed")
    from bipedlab.sweep.executors import DaskExecutor

    ex = DaskExecutor(n_workers=1)
    try:
        handlers = ex.client.run(lambda: signal.getsignal(signal.SIGINT) == signal.SIG_IGN)
    finally:
        ex.close()
    assert handlers and all(handlers.values()), handlers
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_ctrl_c_while_the_workers_close_keeps_the_sweep_interrupted(config, driver, tmp_path, monkeypatch):
    """A second Ctrl-C during the executor's close (Dask's takes seconds) does not replace the first one's
    SweepInterrupted, which counts the runs kept (review15's mend, 2f71dfe; review16)."""
    from bipedlab.sweep import executors

    real = executors.LocalPool.close

    def close(self):
        real(self)
        raise KeyboardInterrupt  # the second Ctrl-C, as the workers are closed

    monkeypatch.setattr(executors.LocalPool, "close", close)
    # KeyboardInterrupt caught, not SweepInterrupted: a bare one escaping would stop pytest itself
    with pytest.raises(KeyboardInterrupt) as info:
        run_sweep(config, tmp_path / "closing.csv", workers=0, chunk_size=1, task=stopping_task,
                  progress=False)  # fmt: skip
    assert isinstance(info.value, SweepInterrupted), repr(info.value)
    assert info.value.kept == info.value.new == STOP


def _start_state(queue, parent):
    """A spawned child's SIGINT at its entry (blocked?), then after the pool's initializer (blocked?,
    ignored?)."""
    from bipedlab.sweep.executors import _worker_init

    at_start = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    _worker_init(parent)
    after = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    queue.put((at_start, after, signal.getsignal(signal.SIGINT) == signal.SIG_IGN))


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no signal masks here")
def test_a_pool_worker_holds_sigint_until_its_initializer_ignores_it(driver):
    """A spawned worker runs its initializer only after its imports (~1.5 s): a Ctrl-C in that time raised
    KeyboardInterrupt in it (review16's "left"). Started inside ``_sigint_held`` (as LocalPool's submit is),
    it begins with SIGINT blocked, and the initializer leaves it ignored and unblocked (D176)."""
    import multiprocessing

    from bipedlab.sweep.executors import _sigint_held

    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()
    with _sigint_held():
        child = ctx.Process(target=_start_state, args=(queue, os.getpid()))
        child.start()
    try:
        assert queue.get(timeout=60) == (True, False, True)
    finally:
        child.join(timeout=30)
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, [])  # the driver's mask restored


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no signal masks here")
def test_the_drivers_ctrl_c_while_workers_start_is_held_not_lost(driver):
    """SIGINT ignored in the driver while workers start would drop a Ctrl-C. Blocked in the starting
    thread only, a Ctrl-C to the process comes at once through another thread or at the block's end, and
    one sent to that very thread is held until the block ends."""
    import threading

    from bipedlab.sweep.executors import _sigint_held

    with pytest.raises(KeyboardInterrupt):
        with _sigint_held():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
    reached = False
    with pytest.raises(KeyboardInterrupt):
        with _sigint_held():
            signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
            time.sleep(0.05)
            reached = True
    assert reached


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no signal masks here")
@pytest.mark.parametrize("where", ["main", "thread"])
def test_local_pool_submits_with_sigint_held(monkeypatch, where):
    """review19: the two tests above try ``_sigint_held`` itself; none failed with LocalPool's submit taken
    out of it. Here each submit (where the pool starts its workers) sees SIGINT blocked in the submitting
    thread, the main one or another (the mask is a thread's), and the thread's mask is as before once the
    sweep's chunks are recorded."""
    import threading
    from concurrent.futures import Future

    from bipedlab.sweep import executors

    held = []

    class Inline:
        def __init__(self, *args, **kwargs):
            pass

        def submit(self, fn, *args):
            held.append(signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, []))
            fut = Future()
            fut.set_result(fn(*args))
            return fut

        def shutdown(self, wait=True, cancel_futures=False):
            pass

    monkeypatch.setattr(executors, "ProcessPoolExecutor", Inline)
    rows, masks = [], []

    def sweep():
        masks.append(signal.pthread_sigmask(signal.SIG_BLOCK, []))
        executors.LocalPool(2).run(lambda config, chunk: [{"run_index": i} for i in chunk], None,
                                   [[0, 1], [2], [3, 4]], rows.extend)  # fmt: skip
        masks.append(signal.pthread_sigmask(signal.SIG_BLOCK, []))

    if where == "main":
        sweep()
    else:
        thread = threading.Thread(target=sweep)
        thread.start()
        thread.join(timeout=60)
    assert held == [True, True, True] and sorted(r["run_index"] for r in rows) == [0, 1, 2, 3, 4]
    assert len(masks) == 2 and masks[0] == masks[1] and signal.SIGINT not in masks[1]


_TRACKER_DIED = """
import multiprocessing, os, signal, sys, warnings
from multiprocessing import resource_tracker
from bipedlab.sweep.executors import _sigint_held

def entry(queue):
    queue.put(signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, []))

if __name__ == "__main__":
    warnings.simplefilter("ignore")
    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()  # its locks start the resource tracker, as a pool's do
    tracker = resource_tracker._resource_tracker
    os.kill(tracker._pid, signal.SIGKILL)  # then it dies (killed, out of memory)
    os.waitpid(tracker._pid, 0)
    tracker._pid = None
    with _sigint_held():
        child = ctx.Process(target=entry, args=(queue,))
        child.start()  # the spawn restarts the tracker
    print(queue.get(timeout=60))
    child.join(timeout=30)
"""


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no signal masks here")
def test_a_worker_starts_held_where_the_resource_tracker_is_restarted(tmp_path):
    """review19: a spawn restarts a dead resource tracker, and CPython's restart ends with SIGINT unblocked
    in the spawning thread: the worker spawned next started with SIGINT deliverable, as before D176."""
    import subprocess
    import sys
    from pathlib import Path

    script = tmp_path / "tracker_died.py"
    script.write_text(_TRACKER_DIED)
    src = str(Path(__file__).resolve().parents[1] / "src")
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "True", proc.stdout
