"""The Result's deferred fields (D62): read from the run's own tables when first accessed.

A Result of :func:`bipedlab.simulate` forms its series, events, impacts, joint map and actuated
joints on first access. Each field must be what it was when formed at once: the log's columns
bit for bit (checked against numpy slices of the run's log, an independent reading of the same
rows), the same dtypes, shapes and layout, the records equal field by field; pickling, copying
and ``dataclasses.replace`` see the values, never the run's tables; a run advanced again after
its finish leaves its first Result as it was; a batch's Result (its tables in a workspace that
the next chunk overwrites) forms every field at once.
"""

from __future__ import annotations

import copy
import dataclasses
import pickle

import numpy as np
import pytest

from bipedlab import _ccore, models, simulate
from bipedlab.control import ComputedTorque
from bipedlab.control import _laws as L
from bipedlab.sim import _core as C
from bipedlab.sim.batch import simulate_jobs
from bipedlab.sim.result import DEFERRED
from bipedlab.sim.simulate import prepare

#: Deferred on the C core (its bl_log_block); numba's loop forms every field at once, as ever.
pytestmark = pytest.mark.skipif(not _ccore.use_c(), reason="the C core defers the Result's fields")

MODEL = models.get("tzafestas-small")
A, KNEE, RATE = 0.25, 0.2, 1.4
TH0 = np.array([-A, -A, 0.0, -A, -A - KNEE])
DTH0 = np.array([RATE, RATE, 0.0, 0.0, 0.0])
OPTS = dict(steps=2, duration=1.5, contact="record", mu=None)


def controller():
    return ComputedTorque(MODEL, np.array([0.0, A, A, KNEE]), bandwidth=25.0)


def finished():
    """(the PreparedRun after finish, its Result, nothing read yet)."""
    run = prepare(MODEL, controller(), initial=(TH0, DTH0), **OPTS)
    run.advance()
    return run, run.finish()


def same(x, y) -> bool:
    """Equal bit for bit: arrays by dtype, shape, bytes, layout and writeability; records field by field."""
    if isinstance(x, np.ndarray):
        return (
            isinstance(y, np.ndarray) and x.dtype == y.dtype and x.shape == y.shape
            and x.tobytes() == y.tobytes() and x.flags.c_contiguous == y.flags.c_contiguous
            and x.flags.writeable == y.flags.writeable
        )  # fmt: skip
    if isinstance(x, tuple):
        return isinstance(y, tuple) and len(x) == len(y) and all(map(same, x, y))
    if dataclasses.is_dataclass(x):
        names = [f.name for f in dataclasses.fields(x)]
        return type(x) is type(y) and all(same(getattr(x, k), getattr(y, k)) for k in names)
    return type(x) is type(y) and x == y


def log_columns(run) -> dict:
    """The series read straight from the run's log with numpy (C-contiguous copies)."""
    n, n_in = run.n, run.n_in
    rows = run.Lg[: int(run.X[C.X_NLOG])]
    o = C.C_THETA
    cut = {
        "t": rows[:, C.C_T], "stance": rows[:, C.C_STANCE].astype(int), "step": rows[:, C.C_STEP].astype(int),
        "foot": rows[:, C.C_FX : C.C_FY + 1], "reaction": rows[:, C.C_RX : C.C_RY + 1],
        "theta": rows[:, o : o + n], "dtheta": rows[:, o + n : o + 2 * n],
    }  # fmt: skip
    o += 2 * n
    for k, name in enumerate(("tau", "reference", "reference_rate", "error")):
        cut[name] = rows[:, o + k * n_in : o + (k + 1) * n_in]
    cut["internal"] = rows[:, o + 4 * n_in :]
    return {k: np.ascontiguousarray(v) for k, v in cut.items()}


def test_each_deferred_field_is_the_logs_columns_bit_for_bit():
    run, res = finished()
    assert "_source" in res.__dict__  # nothing formed yet
    cols = log_columns(run)
    assert same(res.theta, cols["theta"])  # the first series read: its block alone
    assert "dtheta" not in res.__dict__
    assert same(res.tau, cols["tau"])  # a second: every series left in one sweep
    assert all(name in res.__dict__ for name in cols)
    assert res.theta.shape[0] > 100 and len(res.impacts) == 2  # a run with steps and impacts
    for name, want in cols.items():
        assert same(getattr(res, name), want), name
    # The rest against the same run's fields formed at once (the batch path's reading).
    eager = finished()[1].__dict__["_source"].read_all()
    for name in DEFERRED:
        assert same(getattr(res, name), eager[name]), name
    assert "_source" not in res.__dict__  # every field read: the run's tables let go
    assert res.n_steps == 2 and res.impacts[0].theta.base is res.impacts[1].theta.base


def test_fields_read_in_any_order_alone_are_the_same():
    ref = finished()[1]
    for name in reversed(DEFERRED):
        res = finished()[1]
        assert same(getattr(res, name), getattr(ref, name)), name
        assert res.__dict__["_source"].left == len(DEFERRED) - 1


def test_pickle_copy_and_replace_see_the_values_not_the_tables():
    ref = finished()[1]
    res = finished()[1]
    res.__dict__["model"] = None  # the fields alone (a model pickles without its engine since D167)
    back = pickle.loads(pickle.dumps(res))
    assert "_source" not in back.__dict__
    for name in DEFERRED:
        assert same(getattr(back, name), getattr(ref, name)), name
    for other in (copy.copy(finished()[1]), dataclasses.replace(finished()[1], detail="changed")):
        assert "_source" not in other.__dict__
        assert same(other.tau, ref.tau) and same(other.events, ref.events)
    assert dataclasses.replace(finished()[1], detail="changed").detail == "changed"


def test_a_run_advanced_after_finish_leaves_its_result_as_it_was():
    ref = finished()[1]
    run, res = finished()
    run.advance()  # the run is over: nothing to do, but the tables are the run's again
    run.Lg[:] = np.nan  # whatever the run does to its tables now
    run.Ev[:] = np.nan
    run.Im[:] = np.nan
    for name in DEFERRED:
        assert same(getattr(res, name), getattr(ref, name)), name


def test_a_batchs_result_forms_its_fields_at_once():
    jobs = [(MODEL, controller(), dict(initial=(TH0, DTH0), **OPTS))]
    (res,) = simulate_jobs(jobs)
    ref = finished()[1]
    assert "_source" not in res.__dict__
    for name in DEFERRED:
        assert same(getattr(res, name), getattr(ref, name)), name


def test_the_drive_wrapper_knows_the_python_controllers_kind():
    assert _ccore._EXTERNAL == L.EXTERNAL


def test_the_initial_vector_fast_path_refuses_what_the_check_refuses():
    for bad, words in (
        (np.array([0.0, np.nan, 0.0, 0.0, 0.0]), "initial theta must be finite"),
        (np.array([0.0, np.inf, 0.0, 0.0, 0.0]), "initial theta must be finite"),
        (np.zeros(4), "initial theta must have shape (5,)"),
        (np.zeros(10)[::2], None),  # not contiguous: copied and accepted by the check itself
    ):
        if words is None:
            res = simulate(MODEL, controller(), initial=(bad, DTH0), duration=0.004, exchange=None)
            assert np.array_equal(res.theta[0], bad)
            continue
        with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
            simulate(MODEL, controller(), initial=(bad, DTH0), duration=0.004, exchange=None)


def test_the_own_options_settings_are_each_runs_values_as_given():
    # prepare keeps the own options' settings per set of plain values: 1 and True are equal keys,
    # not equal records (python_loop is recorded as given).
    short = dict(initial=(TH0, DTH0), duration=0.004, exchange=None)
    first = simulate(MODEL, controller(), python_loop=True, **short).settings["python_loop"]
    second = simulate(MODEL, controller(), python_loop=1, **short).settings["python_loop"]
    assert first is True and type(second) is int and second == 1
