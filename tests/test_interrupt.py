"""Ctrl-C (SIGINT) during a simulation keeps what was simulated (D164): ``simulate`` raises
``SimulationInterrupted`` (a KeyboardInterrupt) carrying the Result so far, status INTERRUPTED, whose
samples are those of the uninterrupted run; Python's handler is back after; ``bipedlab walk`` writes the
walk so far and exits 130.

The signal is the process's own, raised where the test says (``signal.raise_signal`` in the main
thread, inside a Python controller's call or beside the compiled loop's returns), so each case is
deterministic; the CLI case sends SIGINT to a walk in a subprocess.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

from bipedlab import _ccore
from bipedlab.control import ComputedTorque
from bipedlab.scenario import Scenario
from bipedlab.sim import SimulationInterrupted, Status, _interrupt, simulate

SIM = importlib.import_module("bipedlab.sim.simulate")  # the module (bipedlab.sim.simulate is the function)
SERIES = ("t", "stance", "step", "foot", "reaction", "theta", "dtheta", "tau", "reference", "reference_rate",
          "error", "internal")  # fmt: skip


class SignalsAt(ComputedTorque):
    """Computed torque in Python (``python_loop=True``) that raises SIGINT ``times`` times in its
    ``at``-th call, before computing that sample's torque."""

    at, times = 0, 1

    def compute(self, m):
        self.calls = getattr(self, "calls", 0) + 1
        if self.calls == self.at:
            for _ in range(self.times):
                signal.raise_signal(signal.SIGINT)
        return super().compute(m)


def walk(steps=4, cls=None, **extra):
    """(plant, controller, simulate keywords) of a ``steps``-step default walk; ``cls`` replaces the
    controller's class (same gains, same state)."""
    plant, ctrl, kw = Scenario(steps=steps).build()
    if cls is not None:
        ctrl.__class__ = cls
    return plant, ctrl, {**kw, **extra}


def same_prefix(part, whole):
    """Every series of ``part`` equals the first rows of ``whole``'s, bit for bit; so do its impacts."""
    m = part.t.size
    assert 0 < m < whole.t.size
    for k in SERIES:
        np.testing.assert_array_equal(getattr(part, k), getattr(whole, k)[:m], err_msg=k)
    assert len(part.impacts) <= len(whole.impacts)
    for a, b in zip(part.impacts, whole.impacts, strict=False):
        assert a.time == b.time and np.array_equal(a.dtheta_plus, b.dtheta_plus)


def default_handler():
    return signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _ctrl_c_at_the_first_return(monkeypatch):
    """A Ctrl-C (SIGINT) raised as the compiled loop first returns into Python."""
    drive, n = _ccore.drive, [0]

    def first(*a):
        code = drive(*a)
        n[0] += 1
        if n[0] == 1:
            signal.raise_signal(signal.SIGINT)
        return code

    monkeypatch.setattr(_ccore, "drive", first)


@pytest.fixture(autouse=True)
def _python_handler():
    """Every case starts (and must end) with Python's own handler."""
    assert default_handler()
    yield
    assert default_handler(), "the handler was not restored"


@pytest.fixture(scope="module")
def whole():
    """The uninterrupted 4-step walk, its controller in Python."""
    return simulate(*walk()[:2], python_loop=True, **walk()[2])


def test_ctrl_c_in_a_python_controller_keeps_the_samples_before_it(whole):
    cls = type("At700", (SignalsAt,), {"at": 700})
    plant, ctrl, kw = walk(cls=cls)
    with pytest.raises(SimulationInterrupted) as info:
        simulate(plant, ctrl, python_loop=True, **kw)
    err = info.value
    assert isinstance(err, KeyboardInterrupt)
    r = err.result
    assert r.status == Status.INTERRUPTED and not r.success
    # the 700th call was sample 699 (from 0): rows 0..698 are kept, none for the sample it was asked
    assert r.t.size == 699
    same_prefix(r, whole)
    t = f"{r.t[-1]:.6g}"
    assert f"t = {t} s" in str(err) and f"t = {t} s" in r.detail and r.detail in r.message
    assert "Ctrl-C" in Status.INTERRUPTED.message and r.metrics()["status"] == "interrupted"


def test_a_second_ctrl_c_raises_at_once_and_still_keeps_the_samples(whole):
    """The second SIGINT while the first is pending is Python's KeyboardInterrupt at once (a controller
    stuck in a loop can be stopped); raised inside the controller's call, the run still ends whole."""
    cls = type("Twice", (SignalsAt,), {"at": 300, "times": 2})
    plant, ctrl, kw = walk(cls=cls)
    with pytest.raises(SimulationInterrupted) as info:
        simulate(plant, ctrl, python_loop=True, **kw)
    assert isinstance(info.value.__context__, KeyboardInterrupt)  # the second one's, caught at the call
    assert info.value.result.t.size == 299
    same_prefix(info.value.result, whole)


@contextlib.contextmanager
def signal_at(where: str, nth: int):
    """SIGINT raised in the main thread right after the ``nth`` return of the compiled loop
    (``where="drive"``: the check after a return) or of ``_make_room`` (``"room"``: the check before the
    next call of the loop)."""
    calls = [0]
    if where == "drive":
        real = _ccore.drive

        def wrapped(*args):
            code = real(*args)
            calls[0] += 1
            if calls[0] == nth:
                signal.raise_signal(signal.SIGINT)
            return code

        owner, name = _ccore, "drive"
    else:
        real = SIM.PreparedRun._make_room

        def wrapped(self):
            room = real(self)  # False where the run ended there (RECORDS_FULL, D176)
            calls[0] += 1
            if calls[0] == nth:
                signal.raise_signal(signal.SIGINT)
            return room

        owner, name = SIM.PreparedRun, "_make_room"
    setattr(owner, name, wrapped)
    try:
        yield calls
    finally:
        setattr(owner, name, real)


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
@pytest.mark.parametrize("where", ["drive", "room"])
def test_a_compiled_run_stops_at_a_buffer_return(where):
    """The built-in controller in the compiled loop, on a log of 64 KiB (the least: a buffer return every
    few hundred samples, decimated): interrupted at its 3rd return, its kept rows are rows of the
    uninterrupted run's full log at the same sample times, its last sample included."""
    whole = simulate(*walk(steps=20)[:2], **walk(steps=20)[2])
    assert whole.settings.get("log_stride", 1) == 1
    with signal_at(where, 3) as calls, pytest.raises(SimulationInterrupted) as info:
        simulate(*walk(steps=20)[:2], **walk(steps=20)[2], max_log_bytes=65536)
    assert calls[0] == 3  # stopped right there: no later return
    r = info.value.result
    assert r.status == Status.INTERRUPTED and r.settings["log_stride"] > 1
    at = np.searchsorted(whole.t, r.t)
    assert at[-1] < whole.t.size - 1
    np.testing.assert_array_equal(whole.t[at], r.t)
    for k in SERIES:
        np.testing.assert_array_equal(getattr(whole, k)[at], getattr(r, k), err_msg=k)


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
def test_a_ctrl_c_at_the_return_that_ends_the_run_gives_it_whole():
    """The run ended at the very return the Ctrl-C came with: the caller is still stopped, with the
    whole run (its own status)."""
    whole = simulate(*walk()[:2], **walk()[2])
    with signal_at("drive", 1), pytest.raises(SimulationInterrupted) as info:
        simulate(*walk()[:2], **walk()[2])
    r = info.value.result
    assert r.status == Status.COMPLETED_STEPS
    for k in SERIES:
        np.testing.assert_array_equal(getattr(r, k), getattr(whole, k), err_msg=k)


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
def test_a_second_ctrl_c_as_the_handler_is_put_back_leaves_python_s_handler(monkeypatch):
    """A second Ctrl-C that reaches Python in release()'s own signal.signal (CPython hands a pending
    signal to the old handler first) raises KeyboardInterrupt, and Python's handler is back: later runs,
    with no Ctrl-C, complete (review15: they were each "interrupted" at t = 0)."""
    real = _interrupt._signal

    class Second:
        armed = False
        getsignal = staticmethod(real.getsignal)

        @staticmethod
        def signal(sig, handler):
            if Second.armed and handler is signal.default_int_handler:
                Second.armed = False
                signal.raise_signal(signal.SIGINT)  # the second Ctrl-C, at this instant
            return real.signal(sig, handler)

    monkeypatch.setattr(_interrupt, "_signal", Second)
    drive, n = _ccore.drive, [0]

    def first(*a):
        code = drive(*a)
        n[0] += 1
        if n[0] == 1:
            signal.raise_signal(signal.SIGINT)  # the first Ctrl-C
            Second.armed = True
        return code

    monkeypatch.setattr(_ccore, "drive", first)
    with pytest.raises(KeyboardInterrupt):
        simulate(*walk(steps=20)[:2], **walk(steps=20)[2], max_log_bytes=65536)
    assert n[0] >= 1 and not Second.armed  # both Ctrl-Cs were raised
    monkeypatch.setattr(_ccore, "drive", drive)
    assert default_handler() and not _interrupt.STATE.requested
    assert simulate(*walk()[:2], **walk()[2]).status == Status.COMPLETED_STEPS


def test_a_handler_of_the_callers_own_is_left_alone():
    seen = []
    old = signal.signal(signal.SIGINT, lambda s, f: seen.append(s))
    try:
        cls = type("At50", (SignalsAt,), {"at": 50})
        plant, ctrl, kw = walk(steps=1, cls=cls)
        r = simulate(plant, ctrl, python_loop=True, **kw)
        assert r.status == Status.COMPLETED_STEPS and seen == [signal.SIGINT]
        assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, old)


def test_a_handler_of_the_callers_own_that_raises_still_gives_the_run_so_far():
    """A caller's handler that raises KeyboardInterrupt (asyncio's does on a second Ctrl-C) inside a
    Python controller's call: simulate() raises SimulationInterrupted with the run so far (review15: its
    ``result`` was None)."""

    def mine(sig, frame):
        raise KeyboardInterrupt("the caller's own")

    old = signal.signal(signal.SIGINT, mine)
    try:
        cls = type("At100", (SignalsAt,), {"at": 100})
        plant, ctrl, kw = walk(steps=2, cls=cls)
        with pytest.raises(SimulationInterrupted) as info:
            simulate(plant, ctrl, python_loop=True, **kw)
    finally:
        signal.signal(signal.SIGINT, old)
    r = info.value.result
    assert r is not None and r.status == Status.INTERRUPTED and 0 < r.t.size < 200


def test_no_handler_outside_the_main_thread():
    """No signal handler runs outside the main thread: a run there is watched by nothing, as before."""
    modes = []
    t = threading.Thread(target=lambda: modes.append(_interrupt.guard()))
    t.start()
    t.join()
    assert modes == [0] and default_handler()
    out = []
    t = threading.Thread(target=lambda: out.append(simulate(*walk(steps=1)[:2], **walk(steps=1)[2]).status))
    t.start()
    t.join()
    assert out == [Status.COMPLETED_STEPS]


def test_advance_without_simulate_keeps_its_buffers_on_a_keyboard_interrupt(whole):
    """``prepare().advance()`` (no handler of ours, as a batch's runs): a KeyboardInterrupt raised in the
    Python controller's call ends the run whole; ``finish()`` gives it."""

    class Raises(ComputedTorque):
        def compute(self, m):
            self.calls = getattr(self, "calls", 0) + 1
            if self.calls == 400:
                raise KeyboardInterrupt
            return super().compute(m)

    plant, ctrl, kw = walk(cls=Raises)
    run = SIM.prepare(plant, ctrl, python_loop=True, **kw)
    with pytest.raises(SimulationInterrupted) as info:
        run.advance()
    assert info.value.result is None
    r = run.finish()
    assert r.status == Status.INTERRUPTED and r.t.size == 399
    same_prefix(r, whole)


def test_a_nested_simulation_stops_both(whole):
    """A controller that simulates (a model-predictive one): the Ctrl-C stops the inner run and the outer
    one, each with its samples; the outer's error is the one raised."""

    class Plans(ComputedTorque):
        def compute(self, m):
            self.calls = getattr(self, "calls", 0) + 1
            if self.calls == 200:
                cls = type("At10", (SignalsAt,), {"at": 10})
                plant, ctrl, kw = walk(steps=1, cls=cls)
                simulate(plant, ctrl, python_loop=True, **kw)
            return super().compute(m)

    plant, ctrl, kw = walk(cls=Plans)
    with pytest.raises(SimulationInterrupted) as info:
        simulate(plant, ctrl, python_loop=True, **kw)
    inner = info.value.__context__
    assert isinstance(inner, SimulationInterrupted) and inner.result.t.size == 9
    assert info.value.result.t.size == 199
    same_prefix(info.value.result, whole)


@pytest.mark.numba
def test_the_numba_core_stops_the_same_way(whole):
    """``BIPEDLAB_CORE=numba``: the same loop points, the same kept samples."""
    old = os.environ.get(_ccore.ENV)
    os.environ[_ccore.ENV] = "numba"
    try:
        cls = type("At500", (SignalsAt,), {"at": 500})
        plant, ctrl, kw = walk(cls=cls)
        with pytest.raises(SimulationInterrupted) as info:
            simulate(plant, ctrl, python_loop=True, **kw)
        numba_whole = simulate(*walk()[:2], python_loop=True, **walk()[2])
    finally:
        if old is None:
            del os.environ[_ccore.ENV]
        else:
            os.environ[_ccore.ENV] = old
    r = info.value.result
    assert r.status == Status.INTERRUPTED and r.t.size == 499
    same_prefix(r, numba_whole)


# -- bipedlab walk ----------------------------------------------------------------------------------
#: A walk of 10000 steps (minutes of compute): SIGINT sent by a timer 0.5 s into the walk's own
#: simulation (bipedlab.sim.simulate wrapped here, so not earlier, in planning), which is then in
#: its first call of the compiled loop (~262144 samples, about a second).
_LAUNCH = """
import os, signal, sys, threading
import bipedlab.sim as sim
from bipedlab.cli import main
real = sim.simulate
def simulate(*args, **kwargs):
    if kwargs.get("steps") == 10000:
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    return real(*args, **kwargs)
sim.simulate = simulate
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
def test_a_walk_interrupted_while_simulated_writes_the_walk_so_far(tmp_path):
    out = tmp_path / "w"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    proc = subprocess.run(
        [sys.executable, "-c", _LAUNCH, "walk", "--steps", "10000", "--quiet", "--no-animation", "--out",
         str(out)],
        capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip
    assert proc.returncode == 130, proc.stderr
    line = proc.stderr.strip().splitlines()[-1]
    assert line.startswith("bipedlab: walk interrupted (Ctrl-C) at t = ") and "Traceback" not in proc.stderr
    assert ("result.npz, events.csv, summary.json (status interrupted) of the walk so far were written to "
            f"{out}/, no figure") in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["success"] is False
    assert summary["message"].startswith("Ctrl-C at t = ") and "interrupted" in summary["message"]
    assert f"at t = {summary['duration']:.3f} s, {summary['steps']} step(s) completed" in line
    assert 0 < summary["steps"] < 10000
    assert (out / "events.csv").read_text().splitlines()[1] == "# status: interrupted"
    with np.load(out / "result.npz") as npz:
        t = npz["t"]
    assert t.size > 1000 and t[-1] == pytest.approx(summary["duration"])
    assert sorted(p.name for p in out.iterdir()) == ["events.csv", "result.npz", "summary.json"]


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
@pytest.mark.parametrize("second", [False, True])
def test_an_interrupted_walk_leaves_no_earlier_walk_s_file_beside_its_own(tmp_path, monkeypatch, capsys,
                                                                         second):
    """In a folder an earlier walk wrote: the interrupted walk removes that walk's figures (it draws
    none) and writes its data files; a second Ctrl-C while they are written leaves only this walk's files
    that landed, each whole, and the line names them (review15)."""
    from bipedlab.cli import main

    walk_module = importlib.import_module("bipedlab.walk")  # the module (bipedlab.walk is the function)

    out = tmp_path / "w"
    args = ["walk", "--steps", "40", "--out", str(out), "--quiet", "--no-animation"]
    assert main(args) == 0
    assert {"angles.png", "stick.png", "summary.json"} <= {p.name for p in out.iterdir()}
    _ctrl_c_at_the_first_return(monkeypatch)
    if second:  # the second Ctrl-C while events.csv is written: result.npz has landed, the rest not
        real = walk_module._write_events

        def events(*a, **k):
            signal.raise_signal(signal.SIGINT)
            return real(*a, **k)

        monkeypatch.setattr(walk_module, "_write_events", events)
    assert main(args[:2] + ["400"] + args[3:]) == 130
    line = capsys.readouterr().err.strip().splitlines()[-1]
    figures = "angles.png, errors.png, torques.png, com.png, stick.png"
    left = sorted(p.name for p in out.iterdir())
    if second:
        assert left == ["result.npz"]
        assert "result.npz of the walk so far was written to" in line and "second Ctrl-C" in line
        # the earlier walk's summary and events were removed and not replaced: said (review16)
        assert f"an earlier walk's {figures}, summary.json, events.csv removed" in line
    else:
        assert left == ["events.csv", "result.npz", "summary.json"]
        assert line.endswith(f"no figure (an earlier walk's {figures} removed)")  # its data files replaced
        assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    with np.load(out / "result.npz") as npz:
        assert 0 < npz["t"][-1] < 20.0  # this walk's, not the earlier 40-step one's


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
def test_a_second_ctrl_c_before_any_file_landed_names_the_earlier_walk_s_files_removed(tmp_path, monkeypatch,
                                                                                       capsys):
    """A second Ctrl-C while result.npz (the first file) is written: nothing of this walk lands, and the
    earlier walk's data files, removed first, are named with its figures (review16: the line said only
    "nothing was written", the earlier walk's summary, events and result gone unsaid)."""
    from bipedlab.cli import main
    from bipedlab.sim import Result

    out = tmp_path / "w"
    args = ["walk", "--steps", "40", "--out", str(out), "--quiet", "--no-animation"]
    assert main(args) == 0
    def to_npz(self, path):
        signal.raise_signal(signal.SIGINT)  # the second Ctrl-C, before the file is begun

    _ctrl_c_at_the_first_return(monkeypatch)
    monkeypatch.setattr(Result, "to_npz", to_npz)
    assert main(args[:2] + ["400"] + args[3:]) == 130
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert not any(out.iterdir())
    said = f"nothing was written to {out}/ (a second Ctrl-C), no figure (an earlier walk's angles.png, "
    assert said in line
    assert line.endswith("stick.png, summary.json, events.csv, result.npz removed)")
