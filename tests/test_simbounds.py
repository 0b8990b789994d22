"""The simulator's and the sweep's boundary defects that the API trial reported (docs/decisions.md D167,
its "Reported" list), mended (D169 (simbounds)).

Each test is one call of that list and checks what it says or does now; the runs are short (a step or
two, or a wall-clock limit well under a second), so the file takes a few seconds.
"""

from __future__ import annotations

import csv
import dataclasses
import importlib
import json
import math
import sys

import numpy as np
import pytest

from bipedlab import Scenario, models, simulate
from bipedlab.control.base import AbstractController
from bipedlab.sim import _core as C
from bipedlab.sweep import load_config, run_sweep

# the module, not the function of the same name that bipedlab.sim exports
S = importlib.import_module("bipedlab.sim.simulate")


@pytest.fixture(scope="module")
def walk():
    """The default scenario's plant, controller and options, its steps and duration left out."""
    plant, ctrl, kw = Scenario(steps=1).build()
    return plant, ctrl, {k: v for k, v in kw.items() if k not in ("steps", "duration", "seed")}


@pytest.fixture(scope="module")
def step1():
    return Scenario(steps=1).run()


# -- 1. a step-counted run is bounded -------------------------------------------------------------
def test_a_billion_steps_allocates_no_table_per_step(walk):
    """``steps=10**9`` was numpy's "Unable to allocate 238. GiB": the impact table was made one row per
    step before the run. It is made at most IMPACT_ROWS rows now and grows as the log does."""
    plant, ctrl, kw = walk
    run = S.prepare(plant, ctrl, **kw, steps=10**9)
    assert run.shapes["Im"][0] == S.IMPACT_ROWS + 4
    assert S.prepare(plant, ctrl, **kw, steps=3).shapes["Im"][0] == 64


class _TickingClock:
    """The simulator's wall clock (``time.perf_counter`` as sim/simulate.py reads it) replaced by one that
    advances ``tick`` seconds at every read, so that a wall-time limit is met after a known count of reads."""

    def __init__(self, monkeypatch, tick=0.05):
        self.now, self.tick, self.reads = 0.0, tick, 0
        monkeypatch.setattr(S, "time", type(sys)("fake_time"))
        S.time.perf_counter = self

    def __call__(self):
        self.reads += 1
        self.now += self.tick
        return self.now

    def checks(self):
        """The reads of the limit's checks: all but the run's start (prepare) and its end (finish)."""
        return self.reads - 2


def test_a_billion_steps_runs_in_its_log_budget_until_its_wall_time(walk, monkeypatch):
    """The run itself: thinned to ``max_log_bytes`` (the smallest budget, so that it thins within the
    wall time), ended by ``max_wall_time`` with its samples, as a duration-counted run is."""
    plant, ctrl, kw = walk
    clock = _TickingClock(monkeypatch, tick=0.01)
    r = simulate(plant, ctrl, **kw, steps=10**9, max_log_bytes=2**16, max_wall_time=0.3)
    assert r.status.name == "TIMEOUT" and "max_wall_time (0.3 s) reached" in r.detail
    # The limit is read at every loop return, WALL_CHECK_SAMPLES samples apart at most: a clock that
    # ticks 0.01 s a read passes 0.3 s past the start at the 31st check or the 32nd (rounding), so
    # the run holds at most that many returns' samples (a count, not a timing: D176; the wall-clock
    # bound it replaces was flaky on a shared machine).
    checks = clock.checks()
    assert checks <= 32
    assert round(r.t[-1] / kw["control_period"]) <= checks * S.WALL_CHECK_SAMPLES
    width = C.log_width(r.theta.shape[1], r.tau.shape[1], r.internal.shape[1])
    assert r.settings["log_stride"] > 1 and len(r.t) * width * 8 <= 2**16
    assert r.n_steps > 10 and np.all(np.diff(r.t) > 0)


def test_the_impact_table_grows_past_its_first_rows_as_before(walk, monkeypatch):
    """A walk of more steps than the table's first rows: the same impacts and samples as a walk whose
    table was made whole up front (the old layout, IMPACT_ROWS large)."""
    plant, ctrl, kw = walk
    monkeypatch.setattr(S, "IMPACT_ROWS", 4)
    grown = simulate(plant, ctrl, **kw, steps=80)
    monkeypatch.setattr(S, "IMPACT_ROWS", 10**6)
    whole = simulate(plant, ctrl, **kw, steps=80)
    assert grown.n_steps == whole.n_steps == 80
    assert np.array_equal(grown.theta, whole.theta) and np.array_equal(grown.t, whole.t)
    assert [i.time for i in grown.impacts] == [i.time for i in whole.impacts]


# -- 2. max_wall_time bounds a compiled law --------------------------------------------------------
def test_max_wall_time_ends_a_compiled_run(walk, monkeypatch):
    """``duration=1e9, max_wall_time=2`` under computed torque ran on past 40 s: the limit was read only
    for a Python controller. Now TIMEOUT, with every sample so far."""
    plant, ctrl, kw = walk
    assert ctrl.compiled() is not None
    clock = _TickingClock(monkeypatch)
    r = simulate(plant, ctrl, **kw, duration=1e9, max_wall_time=0.2)
    checks = clock.checks()
    assert r.status.name == "TIMEOUT" and checks <= 6  # 0.2 s past the start of a clock ticking 0.05 s a read
    assert round(r.t[-1] / kw["control_period"]) <= checks * S.WALL_CHECK_SAMPLES
    assert r.t[-1] > 1.0 and r.t.shape == (r.theta.shape[0],) and np.all(np.isfinite(r.theta))


def test_a_wall_time_that_is_not_reached_changes_nothing(walk):
    """The loop's returns under a wall-time limit leave the run bit for bit as it was, thinned or not."""
    plant, ctrl, kw = walk
    for extra in ({}, {"max_log_bytes": 2**16}):
        a = simulate(plant, ctrl, **kw, duration=30.0, **extra)
        b = simulate(plant, ctrl, **kw, duration=30.0, max_wall_time=1e6, **extra)
        assert a.status == b.status and a.settings.get("log_stride") == b.settings.get("log_stride")
        assert np.array_equal(a.t, b.t) and np.array_equal(a.theta, b.theta)
        assert np.array_equal(a.tau, b.tau, equal_nan=True)
        assert len(a.impacts) == len(b.impacts) > 50


# -- 3-5. options ------------------------------------------------------------------------------------
@pytest.mark.parametrize("field", ["steps", "seed"])
def test_a_bool_is_not_a_count(walk, field):
    """``steps=True`` walked one step (a bool is an int to Python)."""
    plant, ctrl, kw = walk
    opts = {"steps": 1, field: True}
    with pytest.raises(ValueError, match=f"{field} must be a .*integer.*, got True"):
        simulate(plant, ctrl, **kw, **opts)


@pytest.mark.parametrize("field, value", [
    ("duration", True), ("max_wall_time", True), ("control_period", np.True_), ("mu", True),
    ("min_step_time", False),
])  # fmt: skip
def test_a_bool_is_not_a_number(walk, field, value):
    """``float(True)`` is 1.0: ``duration=True`` ran a second, ``mu=True`` walked at mu = 1."""
    plant, ctrl, kw = walk
    opts = {"steps": 1, **kw, field: value}
    with pytest.raises(ValueError, match=rf"{field} must be a .*number.*, got {value!r}"):
        simulate(plant, ctrl, **opts)


def test_mu_inf_is_infinite_friction_as_none(walk):
    """``mu=inf`` said "must be a non-negative finite number" where Scenario, the command line and a
    sweep's TOML take inf for infinite friction: simulate takes it too, the same run as None."""
    plant, ctrl, kw = walk
    kw = {**kw, "mu": 0.66}
    a = simulate(plant, ctrl, **{**kw, "mu": math.inf}, steps=2)
    b = simulate(plant, ctrl, **{**kw, "mu": None}, steps=2)
    assert a.settings["mu"] == math.inf and b.settings["mu"] is None
    assert np.array_equal(a.theta, b.theta) and a.n_steps == b.n_steps == 2
    for bad in (-math.inf, math.nan, -0.1):
        with pytest.raises(ValueError, match=r"mu must be a non-negative number, or None or inf for"):
            simulate(plant, ctrl, **{**kw, "mu": bad}, steps=1)


@pytest.mark.parametrize("opts, words", [
    ({"min_step_time": 2.0, "max_step_time": 1.0}, r"min_step_time \(2.0 s\) must not exceed max_step_time"),
    ({"min_step_time": 0.06, "max_step_time": 0.05}, r"min_step_time \(0.06 s\) must not exceed max_step"),
    ({"arm_distance": -1}, "arm_distance must be a non-negative finite number, got -1"),
    ({"sensor_range": 0}, "sensor_range must be a positive finite number, got 0"),
])  # fmt: skip
def test_step_time_bounds_arming_and_the_sensor_are_checked(walk, opts, words):
    """Each was accepted: a run whose every step ends it, a guard armed behind the stance foot, a sensor
    that reads 0 on every terrain."""
    plant, ctrl, kw = walk
    with pytest.raises(ValueError, match=words):
        simulate(plant, ctrl, **kw, steps=1, **opts)


def test_the_zeros_that_mean_something_still_walk(walk):
    """``min_step_time=0`` (no Zeno check) and ``arm_distance=0`` (the default) walk as before."""
    plant, ctrl, kw = walk
    r = simulate(plant, ctrl, **kw, steps=1, min_step_time=0.0, arm_distance=0.0)
    assert r.status.name == "COMPLETED_STEPS"


# -- 6-7. the model and the controller --------------------------------------------------------------
def test_a_models_name_is_said_to_be_a_name(walk):
    """``simulate("tzafestas-small", ...)`` was "'str' object has no attribute 'joints'"; the words are
    the controllers' (D167)."""
    _, ctrl, kw = walk
    with pytest.raises(TypeError, match=r"model must be a BipedModel, got 'tzafestas-small' "
                                        r"\(bipedlab.models.get\('tzafestas-small'\) is the model"):
        simulate("tzafestas-small", ctrl, **kw, steps=1)


class _Zero(AbstractController):
    n_inputs = 4

    def compute(self, m):
        return np.zeros(4)


class _OtherName(_Zero):
    def reset(self, info):
        self.info = info


class _Raises(_Zero):
    def reset(self, model_info):
        raise TypeError("a fault of the controller's own")


class _Positional(_Zero):
    def reset(self, *args, **kwargs):
        self.got = (args, kwargs)


def test_a_reset_of_another_signature_is_named(walk):
    """``def reset(self, info)`` was Python's "got an unexpected keyword argument 'model_info'" from
    inside simulate; a TypeError raised inside a reset that takes model_info is the controller's own."""
    plant, _, kw = walk
    with pytest.raises(TypeError, match=r"_OtherName.reset must take the model's sizes as model_info: "
                                        r"def reset\(self, model_info\) .* got reset\(info\)"):
        simulate(plant, _OtherName(), **kw, steps=1)
    with pytest.raises(TypeError, match="^a fault of the controller's own$"):
        simulate(plant, _Raises(), **kw, steps=1)
    c = _Positional()
    simulate(plant, c, **kw, duration=0.01)
    assert c.got == ((), {"model_info": {"n_links": 5, "n_inputs": 4}})


# -- 8. the Result ---------------------------------------------------------------------------------
@pytest.mark.parametrize("window, words", [
    ((0.2, 0.1), r"t_min \(0.2 s\) must not exceed t_max \(0.1 s\)"),
    ((100.0, 200.0), r"no control sample of the run lies in t_min = 100.0 ... t_max = 200.0 s \(the run's: "
                     r"\[0, "),
    ((math.nan, None), "t_min must be a finite number, got nan"),
    ((None, "x"), "t_max must be a finite number, got 'x'"),
])  # fmt: skip
def test_a_tracking_window_that_holds_nothing_is_refused(step1, window, words):
    """``average_tracking_error(t_min=0.2, t_max=0.1)`` and a window past the run were NaN silently."""
    with pytest.raises(ValueError, match=words):
        step1.average_tracking_error(*window)


def test_a_tracking_window_inside_the_run_is_the_same_average(step1):
    """A window given is the same number as before (the metrics' function, unchanged)."""
    from bipedlab.sim.result import average_tracking_error

    got = step1.average_tracking_error(0.05, 0.2)
    assert got == average_tracking_error(step1.t, step1.error, 0.05, 0.2) and math.isfinite(got) and got > 0
    assert step1.average_tracking_error() == step1.metrics()["average_tracking_error"]


def test_a_window_of_the_final_row_alone_is_refused(step1):
    """The final row carries no control sample (its error NaN): a window holding it alone was NaN."""
    assert np.isnan(step1.error[-1]).all()
    end = float(step1.t[-1])
    with pytest.raises(ValueError, match="no control sample of the run lies in t_min"):
        step1.average_tracking_error(end, end)


def test_npz_and_csv_into_a_missing_folder(step1, tmp_path):
    """``to_npz`` into a missing folder was zipfile's FileNotFoundError; the folder is made, as the
    walk's outputs' and ``animate``'s are."""
    step1.to_npz(tmp_path / "a" / "b" / "run.npz")
    step1.to_csv(str(tmp_path / "c" / "run.csv"))
    with np.load(tmp_path / "a" / "b" / "run.npz") as z:
        assert np.array_equal(z["theta"], step1.theta)
    assert (tmp_path / "c" / "run.csv").read_text().startswith("t,step,stance")
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match=r"to_npz path .*file.* is a file, not a directory"):
        step1.to_npz(tmp_path / "file" / "run.npz")


def test_to_pandas_without_pandas_says_what_to_install(step1, monkeypatch):
    """A bare "No module named 'pandas'" said neither that bipedlab does not install it nor what
    needs none."""
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ModuleNotFoundError, match=r"pip install pandas; Result.table\(\) .*to_csv\(\) need"):
        step1.to_pandas()


def _same_result(a, b):
    """Every field of two Results equal (the arrays bit for bit, NaN where NaN), the model aside."""
    from bipedlab.sim import _npz

    for k in (*_npz.SERIES, *_npz.INDICES):
        x, y = getattr(a, k), getattr(b, k)
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), k
    for name in ("status", "detail", "model_name", "total_mass", "gravity", "internal_names",
                 "n_function_evaluations", "wall_time", "message"):
        assert getattr(a, name) == getattr(b, name), name
    assert len(a.events) == len(b.events) and len(a.impacts) == len(b.impacts)
    assert a.events == b.events  # Event: numbers and an EventKind, compared as dataclasses
    for i, j in zip(a.impacts, b.impacts, strict=True):
        for f in dataclasses.fields(i):
            x, y = getattr(i, f.name), getattr(j, f.name)
            assert type(x) is type(y) and np.array_equal(x, y), f.name
    # (as JSON: a run without impacts has a NaN cost of transport, which == does not match)
    assert json.dumps(a.metrics(), sort_keys=True) == json.dumps(b.metrics(), sort_keys=True)


def test_from_npz_reads_back_what_to_npz_wrote(walk, step1, tmp_path):
    """There was no way back from ``to_npz`` to a Result (only ``np.load``)."""
    from bipedlab.sim import Result

    step1.to_npz(tmp_path / "run.npz")
    back = Result.from_npz(tmp_path / "run.npz")
    assert len(step1.impacts) == 1 and step1.events
    _same_result(step1, back)
    assert back.model is models.get("tzafestas-small")  # the catalogue's, by the file's model name
    assert back.settings == json.loads(json.dumps(step1.settings, default=str))
    assert back.settings["seed"] == step1.settings["seed"] and back.settings["steps"] == 1
    assert np.array_equal(back.swing_foot_offsets(), step1.swing_foot_offsets())
    # A run with a detail (TIMEOUT), its plant given; one without impacts or events.
    plant, ctrl, kw = walk
    r = simulate(plant, ctrl, **kw, duration=1e9, max_wall_time=0.05)
    assert r.status.name == "TIMEOUT" and r.detail and r.impacts
    r.to_npz(str(tmp_path / "timeout"))  # np.savez adds .npz
    back = Result.from_npz(tmp_path / "timeout.npz", model=plant)
    _same_result(r, back)
    assert back.model is plant
    r = simulate(plant, ctrl, **kw, duration=0.01)
    assert not r.impacts and not r.events
    r.to_npz(tmp_path / "short.npz")
    _same_result(r, Result.from_npz(tmp_path / "short.npz"))


def test_from_npz_of_a_file_it_cannot_read_says_so(step1, tmp_path):
    from bipedlab.sim import Result

    step1.to_npz(tmp_path / "run.npz")
    with np.load(tmp_path / "run.npz") as z:
        old = {k: z[k] for k in z.files if k not in ("impact_step", "joint_map")}
    meta = json.loads(str(old["meta"]))
    del meta["detail"]
    old["meta"] = np.array(json.dumps(meta))
    np.savez(tmp_path / "old.npz", **old)
    with pytest.raises(ValueError, match=r"old.npz' lacks joint_map, meta detail, impact_step \(written by "
                                         r"bipedlab .*, whose to_npz wrote less"):
        Result.from_npz(tmp_path / "old.npz")
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ValueError, match=r"text.npz' is not an .npz file of arrays"):
        Result.from_npz(tmp_path / "text.npz")
    np.savez(tmp_path / "bare.npz", t=np.zeros(3))
    with pytest.raises(ValueError, match=r"bare.npz' holds no meta that Result.to_npz writes"):
        Result.from_npz(tmp_path / "bare.npz")
    with pytest.raises(FileNotFoundError):
        Result.from_npz(tmp_path / "missing.npz")


# -- 9. a sweep given by its path ------------------------------------------------------------------
TINY = '[sweep]\nseed = 1\ndraws = 2\n[base]\nsteps = 1\n'


def test_run_sweep_reads_a_path(tmp_path):
    """``run_sweep("tiny.toml", ...)`` was "'str' object has no attribute 'hash'": a path (or a dict)
    is loaded as ``bipedlab sweep`` loads its file; the rows are the config's."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    a = run_sweep(str(path), tmp_path / "a.csv", workers=0, progress=False)
    b = run_sweep(load_config(path), tmp_path / "b.csv", workers=0, progress=False)
    assert a.n_runs == b.n_runs == a.computed == 2 and a.errors == 0
    rows = [list(csv.DictReader((tmp_path / f"{k}.csv").open())) for k in "ab"]
    same = ("config_hash", "run_index", "seed", "status", "steps", "sim_time", "peak_torque")
    assert [[r[k] for k in same] for r in rows[0]] == [[r[k] for k in same] for r in rows[1]]
    assert [r["steps"] for r in rows[0]] == ["1", "1"]


def test_run_sweep_of_another_type_says_what_to_pass(tmp_path):
    words = r"config must be a SweepConfig, a sweep file's path or a dict .* int 5"
    with pytest.raises(TypeError, match=words):
        run_sweep(5, tmp_path / "x.csv", workers=0, progress=False)
    with pytest.raises(ValueError, match="cannot read sweep file"):
        run_sweep(str(tmp_path / "missing.toml"), tmp_path / "x.csv", workers=0, progress=False)


def test_the_catalogue_model_is_unchanged_by_these_checks():
    """A control: the boundary checks leave a catalogue run as it was (a model given as a model)."""
    m = models.get("tzafestas-small")
    plant, ctrl, kw = Scenario(steps=2).build()
    assert plant == m
    r = simulate(plant, ctrl, **kw)
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 2


# -- review17 ------------------------------------------------------------------------------------
def test_a_0d_array_of_inf_is_infinite_friction_as_a_0d_array_of_a_number_is_friction(walk):
    """``mu=np.array(0.66)`` walked at 0.66 while ``mu=np.array(np.inf)`` was refused as "not a
    non-negative number, or None or inf"; a 0-d array of bools is no number (``float`` of it is 1.0)."""
    plant, ctrl, kw = walk
    a = simulate(plant, ctrl, **{**kw, "mu": np.array(np.inf)}, steps=1)
    b = simulate(plant, ctrl, **{**kw, "mu": None}, steps=1)
    assert np.array_equal(a.theta, b.theta) and a.n_steps == 1
    for field in ("mu", "duration"):
        with pytest.raises(ValueError, match=rf"{field} must be a .*number.*, got array\(True\)"):
            simulate(plant, ctrl, **{**kw, "steps": 1, field: np.array(True)})


def test_from_npz_gives_a_numpy_count_back_as_a_number(walk, tmp_path):
    """``steps=np.int64(1)`` came back from the file as the text ``'1'`` (JSON's ``default=str``)."""
    from bipedlab.sim import Result

    plant, ctrl, kw = walk
    r = simulate(plant, ctrl, **kw, steps=np.int64(1), seed=np.int64(2))
    r.to_npz(tmp_path / "run.npz")
    back = Result.from_npz(tmp_path / "run.npz")
    assert back.settings["steps"] == 1 and type(back.settings["steps"]) is int
    assert back.settings["seed"] == 2 and type(back.settings["seed"]) is int


def test_a_wall_time_limit_grows_no_buffer_that_is_not_full(walk):
    """The loop's returns at the end of each lent prefix are not a full log: the buffers stay as made
    (a return taken for a full one doubled the log at every prefix, up to its budget; review17)."""
    plant, ctrl, kw = walk
    sizes = []
    for limit in (None, 1e6):
        run = S.prepare(plant, ctrl, **kw, duration=30.0, max_wall_time=limit)
        run.advance()
        assert int(run.X[C.X_NLOG]) > 3 * S.WALL_CHECK_SAMPLES  # several prefixes lent
        sizes.append((run.Lg.shape, run.noise_meas.shape, run.Ev.shape, run.Im.shape))
    assert sizes[1] == sizes[0] and sizes[0][0] == run.shapes["Lg"]


def test_npz_and_csv_into_an_open_file_as_numpy_writes_them(step1, tmp_path):
    """``to_npz(io.BytesIO())`` and ``to_csv(io.StringIO())`` wrote as numpy does; the folder check
    (D169) refused them with "expected str, bytes or os.PathLike object" (review17)."""
    import io

    from bipedlab.sim import Result

    buf, text = io.BytesIO(), io.StringIO()
    step1.to_npz(buf)
    step1.to_csv(text)
    assert text.getvalue().startswith("t,step,stance")
    buf.seek(0)
    _same_result(step1, Result.from_npz(buf))
    with (tmp_path / "run.csv").open("w") as fh:
        step1.to_csv(fh)
    assert (tmp_path / "run.csv").read_text() == text.getvalue()


@pytest.mark.parametrize("python_loop", [False, True])
def test_a_timeout_says_the_time_its_result_ends_at(walk, python_loop):
    """The detail named the state the loop had advanced to, one period past the Result's last sample
    (``reached at t = 24.476 s`` of a Result ending at 24.474 s); a Ctrl-C's words name the last
    sample kept (review17)."""
    plant, ctrl, kw = walk
    r = simulate(plant, ctrl, **kw, duration=1e9, max_wall_time=0.05, python_loop=python_loop)
    assert r.status.name == "TIMEOUT"
    assert f"reached at t = {r.t[-1]:.6g} s (step {int(r.step[-1])})" in r.detail


@pytest.mark.parametrize("field, value, words", [
    ("torque_noise", True, "torque_noise must be a number or 4 numbers, got True"),
    ("torque_limit", np.array([True, True, True, True]), "torque_limit must be a number or 4 numbers"),
    ("torque_limit", (40.0, 40.0, True, 40.0), "torque_limit must be a number or 4 numbers"),
    ("measurement_noise", (True, 1e-3), r"measurement_noise must be sigma or \(sigma_theta, sigma_dtheta\)"),
    ("measurement_noise", "x", r"measurement_noise must be sigma or .* got 'x'"),
])  # fmt: skip
def test_a_bool_is_no_amplitude(walk, field, value, words):
    """``torque_noise=True`` drew 1 N m of noise and ``torque_limit=True`` saturated at 1 N m (an array's
    ``float`` of True is 1.0); text for measurement_noise was numpy's words, naming no option (review17)."""
    plant, ctrl, kw = walk
    with pytest.raises(ValueError, match=words):
        simulate(plant, ctrl, **kw, steps=1, seed=1, **{field: value})


def test_amplitudes_of_numbers_walk_as_before(walk):
    """A control: numbers, numpy numbers and arrays of them are the amplitudes they were."""
    plant, ctrl, kw = walk
    kw = {**kw, "steps": 1, "seed": 1}
    a = simulate(plant, ctrl, **kw, torque_noise=0.5, torque_limit=40, measurement_noise=1e-4)
    b = simulate(plant, ctrl, **kw, torque_noise=np.full(4, 0.5), torque_limit=(40, 40, 40, 40.0),
                 measurement_noise=np.array([1e-4, 0.0]))  # fmt: skip
    assert np.array_equal(a.theta, b.theta) and np.array_equal(a.tau, b.tau, equal_nan=True)


def test_from_npz_refuses_a_models_name_for_the_model(step1, tmp_path):
    """``from_npz(path, model="tzafestas-small")`` put the text in ``Result.model`` (review17)."""
    from bipedlab.sim import Result

    step1.to_npz(tmp_path / "run.npz")
    with pytest.raises(TypeError, match=r"model must be a BipedModel, got .tzafestas-small. \(bipedlab"):
        Result.from_npz(tmp_path / "run.npz", model="tzafestas-small")


# -- D176: the event and impact tables within the run's memory budget -----------------------------------
def test_a_long_walk_ends_records_full_with_every_record_kept(walk):
    """The impact table doubled without a bound (~0.3 GB per million steps with the events): a walk of
    more steps than ``max_log_bytes`` holds impacts of now ends RECORDS_FULL, every impact and sample up to
    then kept, the same as the same walk's first steps run whole."""
    plant, ctrl, kw = walk
    budget = 2**16  # 4 x 2**16 bytes: 1024 impact rows of 32 doubles, less than the first table's 1028
    r = simulate(plant, ctrl, **kw, steps=3000, max_log_bytes=budget)
    rows = S.IMPACT_ROWS + 4
    assert r.status.name == "RECORDS_FULL" and not r.success
    words = f"impact table filled its memory budget (4 x max_log_bytes = {4 * budget} bytes: {rows} impacts)"
    assert words in r.detail
    assert rows - 2 <= len(r.impacts) <= rows and r.n_steps == len(r.impacts)
    whole = simulate(plant, ctrl, **kw, steps=r.n_steps)
    assert [i.time for i in r.impacts] == [i.time for i in whole.impacts]
    assert r.metrics()["status"] == "records_full" and "max_log_bytes" in r.status.message


def test_the_budget_of_the_records_is_max_log_bytes(walk):
    """A larger budget holds more impacts (the rows it names), and a walk inside it completes as before."""
    plant, ctrl, kw = walk
    run = S.prepare(plant, ctrl, **kw, steps=10**9, max_log_bytes=2**19)
    assert run.record_rows == {"Im": 2**21 // (8 * C.impact_width(5)), "Ev": 2**21 // (8 * C.EV_WIDTH)}
    default = S.prepare(plant, ctrl, **kw, steps=10**9).record_rows["Im"]
    assert default == 2**29 // 256 > 2 * 10**6  # `bipedlab walk` refuses more steps (_limits.walk_step_limit)
    assert simulate(plant, ctrl, **kw, steps=1200, max_log_bytes=2**17).status.name == "COMPLETED_STEPS"


def test_a_run_whose_records_fill_as_its_thinned_log_fills_keeps_its_last_sample(walk, monkeypatch):
    """review19: ``_make_room`` thinned the full log (its last sample dropped unless on the stride) and only
    then found the impact table at its budget, so the RECORDS_FULL Result ended one sample or more before
    the last one logged. Made to coincide here: at the first return that finds the thinned log full, the
    impact table is cut to its rows so far plus one and that made its budget."""
    plant, ctrl, kw = walk
    real, seen = S.PreparedRun._make_room, {}

    def coinciding(self):
        X = self.X
        if not seen and self.stride > 1 and X[C.X_NLOG] + 2 > self.Lg.shape[0]:
            used = int(X[C.X_NIMP])
            self.Im = self._made["Im"] = self.Im[: used + 1].copy()
            self.record_rows["Im"] = used + 1
            seen["t"], seen["impacts"] = self.Lg[int(X[C.X_NLOG]) - 1, C.C_T], used
        return real(self)

    monkeypatch.setattr(S.PreparedRun, "_make_room", coinciding)
    r = simulate(plant, ctrl, **kw, steps=3000, max_log_bytes=2**16)
    assert r.status.name == "RECORDS_FULL" and len(r.impacts) == seen["impacts"]
    assert r.settings["log_stride"] > 1 and r.t[-1] == seen["t"]
    assert f"at t = {seen['t']:.6g} s" in r.detail


def test_the_records_grow_to_their_budget_and_the_event_table_ends_a_run_too(walk, monkeypatch):
    """review19: D176's tests ended a run at the impact table's first size (its budget at 2**16) only. At
    2**17 the table doubles once, to the budget's 2048 rows (a growth of 1020, not 1028), and the run ends
    at them; an event table at its budget ends a run as well, naming the events."""
    plant, ctrl, kw = walk
    r = simulate(plant, ctrl, **kw, steps=2200, max_log_bytes=2**17)
    assert r.status.name == "RECORDS_FULL" and "bytes: 2048 impacts)" in r.detail
    assert 2046 <= len(r.impacts) <= 2048 and r.n_steps == len(r.impacts)
    whole = simulate(plant, ctrl, **kw, steps=r.n_steps)
    assert [i.time for i in r.impacts] == [i.time for i in whole.impacts]
    real = S.PreparedRun._make_room

    def events_at_256(self):  # the event table's first rows made its budget
        self.record_rows["Ev"] = 256
        return real(self)

    monkeypatch.setattr(S.PreparedRun, "_make_room", events_at_256)
    e = simulate(plant, ctrl, **kw, steps=2000)
    assert e.status.name == "RECORDS_FULL" and "The event table filled" in e.detail
    assert "256 events" in e.detail
    assert 248 <= len(e.events) <= 256
    assert [(v.time, v.kind) for v in e.events] == [(v.time, v.kind) for v in whole.events[: len(e.events)]]
