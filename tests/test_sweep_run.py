"""Running sweeps: rows independent of the executor, the worker count and the order; resume;
physics outcomes and errors as rows; plain-data results files."""

from __future__ import annotations

import json
import math

import pytest

from bipedlab.scenario import Scenario
from bipedlab.sweep import load_config, read_results, run_sweep
from bipedlab.sweep.runner import EXECUTION_COLUMNS, simulate_spec
from bipedlab.sweep.store import ResultStore, write_table

# 16 three-step walks: random plants at two levels, two initial speeds (the faster one does
# not walk: a physics outcome), and a substep longer than the control period (an error row).
TINY = {
    "sweep": {"name": "tiny", "seed": 2026, "draws": 2},
    "base": {
        "model": "tzafestas-small", "controller": "ct", "gait": "posture", "pattern": "random", "steps": 3,
    },  # fmt: skip
    "axes": [
        {"name": "uncertainty", "values": [0.1, 1.0]},
        {"name": "initial.speed_scale", "values": [1.0, 2.0]},
        {"name": "simulate.substep", "values": [0.0005, 0.004]},
    ],
}


def physics(rows):
    """The rows without the execution columns (attempts, wall time)."""
    return [{k: v for k, v in r.items() if k not in EXECUTION_COLUMNS} for r in rows]


def same(a, b):
    """Rows equal column by column (NaN equal to NaN: the metrics of error rows)."""
    if len(a) != len(b):
        return False
    for ra, rb in zip(a, b, strict=True):
        if ra.keys() != rb.keys():
            return False
        for k in ra:
            x, y = ra[k], rb[k]
            if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
                continue
            if x != y or type(x) is not type(y):
                return False
    return True


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The sweep computed in this process, in index order."""
    out = tmp_path_factory.mktemp("ref") / "ref.parquet"
    summary = run_sweep(load_config(TINY), out, workers=0, progress=False)
    return summary, read_results(out)


def test_rows_carry_keys_settings_outcomes_and_provenance(reference):
    summary, rows = reference
    config = load_config(TINY)
    assert summary.n_runs == summary.computed == len(rows) == 16
    assert [r["run_index"] for r in rows] == list(range(16))
    assert {r["config_hash"] for r in rows} == {config.hash}
    assert [r["seed_key"] for r in rows] == [str(i) for i in range(16)]
    for r in rows:
        spec = config.spec(r["run_index"])
        assert r["uncertainty"] == spec.settings["uncertainty"]
        assert r["seed"] == spec.scenario.seed
        assert r["bipedlab_version"] and r["numpy_version"] and r["numba_version"]
        assert json.loads(r["scenario"])["scenario"] == spec.scenario.to_dict()
        if r["simulate.substep"] == 0.004:  # substep > control period: the simulator refuses
            assert r["status"] == "error" and "substep" in r["error"] and not r["success"]
        else:
            assert r["status"] != "error" and r["error"] == ""
    good = [r for r in rows if r["status"] != "error"]
    walked = [r for r in good if r["initial.speed_scale"] == 1.0]
    assert all(r["status"] == "completed_steps" and r["steps"] == 3 for r in walked)
    # twice the gait's initial rates: it does not walk, and that is a row like any other
    fast = [r for r in good if r["initial.speed_scale"] == 2.0]
    assert fast and all(not r["success"] and r["status"] != "completed_steps" for r in fast)
    assert summary.errors == 8 and summary.crashed == 0 and summary.falls == len(fast)


def _direct(config, i):
    """Result.metrics() of run i's scenario simulated directly (and via simulate_spec)."""
    from bipedlab import simulate

    spec = config.spec(i)
    plant, ctrl, kw = Scenario.from_mapping(spec.scenario.to_dict()).build()
    kw["initial"] = (kw["initial"][0], kw["initial"][1] * spec.initial["speed_scale"])
    kw["substep"] = spec.simulate["substep"]
    return simulate(plant, ctrl, **kw).metrics(), simulate_spec(spec).metrics()


def test_row_metrics_equal_a_direct_simulation(reference, tmp_path):
    """A row's numbers are those of Result.metrics() of the same scenario run directly: to
    rounding on the default lane path (the plants in SIMD lanes, tests/test_lanes_loop.py),
    bit for bit with ``[sweep] lanes = false``."""
    _, rows = reference
    config = load_config(TINY)
    exact = load_config({**TINY, "sweep": {**TINY["sweep"], "lanes": False}})
    assert config.lanes and not exact.lanes and config.hash != exact.hash
    out = tmp_path / "exact.csv"
    run_sweep(exact, out, workers=0, progress=False)
    exact_rows = read_results(out)
    for i in (0, 5):  # a completed walk and one that did not walk
        m, via_spec = _direct(config, i)
        for r in (rows[i], exact_rows[i]):
            assert r["status"] == m["status"] and r["steps"] == m["steps"]
        r = exact_rows[i]
        assert r["average_tracking_error"] == m["average_tracking_error"]
        assert r["sim_time"] == m["duration"]
        assert via_spec["peak_torque"] == r["peak_torque"]
        r = rows[i]
        for key, metric in (("average_tracking_error", "average_tracking_error"), ("sim_time", "duration"),
                            ("peak_torque", "peak_torque")):  # fmt: skip
            assert math.isclose(r[key], m[metric], rel_tol=1e-9), key


@pytest.mark.parametrize("workers", [1, 2, 4])
def test_identical_rows_with_any_worker_count_and_order(reference, tmp_path, workers):
    _, ref = reference
    out = tmp_path / "pool.parquet"
    run_sweep(load_config(TINY), out, workers=workers, chunk_size=3, shuffle=workers, progress=False)
    assert same(physics(read_results(out)), physics(ref))


def test_identical_rows_on_a_dask_local_cluster(reference, tmp_path):
    pytest.importorskip("distributed")
    _, ref = reference
    out = tmp_path / "dask.csv"
    summary = run_sweep(load_config(TINY), out, dask_local=2, chunk_size=2, shuffle=1, progress=False)
    assert summary.executor.startswith("dask")
    assert same(physics(read_results(out)), physics(ref))


def test_identical_rows_on_an_existing_dask_scheduler(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    _, ref = reference
    out = tmp_path / "sched.parquet"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None) as cluster:
        summary = run_sweep(load_config(TINY), out, scheduler=cluster.scheduler_address, progress=False)
        assert cluster.scheduler_address in summary.executor
        assert len(cluster.workers) == 1  # the sweep leaves the cluster it was given running
    assert same(physics(read_results(out)), physics(ref))
    with pytest.raises(ValueError, match="scheduler must be an address like tcp://HOST:PORT"):
        run_sweep(load_config(TINY), tmp_path / "x.csv", scheduler="localhost", progress=False)


def test_csv_round_trips_every_value(reference, tmp_path):
    _, ref = reference
    write_table(ref, tmp_path / "r.csv")
    assert same(read_results(tmp_path / "r.csv"), ref)


def test_resume_computes_only_the_missing_keys(reference, tmp_path):
    _, ref = reference
    config = load_config(TINY)
    out = tmp_path / "partial.csv"
    kept = [r for r in ref if r["run_index"] not in (2, 7, 8, 15)]
    write_table(kept, out)
    with pytest.raises(ValueError, match="exists; pass resume"):
        run_sweep(config, out, workers=0, progress=False)
    summary = run_sweep(config, out, workers=0, resume=True, progress=False)
    assert (summary.computed, summary.skipped) == (4, 12)
    rows = read_results(out)
    assert same(physics(rows), physics(ref))
    # nothing left to do: a second resume computes nothing
    again = run_sweep(config, out, workers=0, resume=True, progress=False)
    assert (again.computed, again.skipped) == (0, 16)


def test_results_of_another_config_are_refused(reference, tmp_path):
    _, ref = reference
    out = tmp_path / "other.csv"
    write_table(ref, out)
    other = load_config({**TINY, "sweep": {"seed": 1, "draws": 2}})
    with pytest.raises(ValueError, match="holds results of another sweep"):
        run_sweep(other, out, workers=0, resume=True, progress=False)
    summary = run_sweep(other, out, workers=0, overwrite=True, progress=False)
    assert summary.computed == 16
    assert {r["config_hash"] for r in read_results(out)} == {other.hash}


def test_parts_are_atomic_and_consolidated_once(tmp_path, monkeypatch, reference):
    _, ref = reference
    store = ResultStore(tmp_path / "s.parquet", ref[0]["config_hash"])
    store.write_part(ref[:3])
    store.write_part(ref[2:5])  # a duplicate key: kept once
    (store.parts / ".tmp-interrupted").write_text('{"half a row')  # a write cut short
    import os

    def fail(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        store.write_part(ref[5:6])
    monkeypatch.undo()
    assert store.recorded_indices() == {0, 1, 2, 3, 4}
    rows = store.consolidate()
    assert [r["run_index"] for r in rows] == [0, 1, 2, 3, 4]
    assert not store.parts.exists()
    assert same(read_results(store.path), ref[:5])


def test_results_files_are_plain_data(reference, tmp_path):
    """Parquet columns are primitive types, no pickled Python objects anywhere."""
    import pyarrow.parquet as pq

    _, ref = reference
    write_table(ref, tmp_path / "r.parquet", {"k": "v"})
    schema = pq.read_schema(tmp_path / "r.parquet")
    for f in schema:
        assert str(f.type) in ("string", "int64", "double", "bool", "null"), (f.name, f.type)
    assert b"pandas" not in (schema.metadata or {})
    raw = (tmp_path / "r.parquet").read_bytes()
    assert b"cloudpickle" not in raw and b"\x80\x04\x95" not in raw  # no pickle protocol-4 frames


def test_a_random_draw_outside_a_fields_range_is_an_error_row(tmp_path):
    """mu ~ N(0.1, 1): the negative draws cannot build a scenario; they are rows, not a crash."""
    config = load_config(
        {
            "sweep": {"seed": 8, "draws": 12},
            "base": {"steps": 2},
            "axes": [{"name": "mu", "normal": [0.1, 1.0]}],
        }
    )
    spec = [config.spec(i) for i in range(12)]
    negative = {s.index for s in spec if s.settings["mu"] <= 0}
    assert 0 < len(negative) < 12
    assert all(spec[i].scenario is None and "mu must be a positive" in spec[i].error for i in negative)
    out = tmp_path / "mu.csv"
    summary = run_sweep(config, out, workers=0, progress=False)
    rows = read_results(out)
    assert {r["run_index"] for r in rows if r["status"] == "error"} == negative
    for i in negative:
        assert rows[i]["error"].startswith("ValueError: ") and rows[i]["mu"] == spec[i].settings["mu"]
        assert rows[i]["seed"] == spec[i].seed and rows[i]["attempts"] == 1
    assert summary.errors == len(negative) and summary.crashed == 0


def test_a_chunk_reaches_the_simulator_in_one_call(monkeypatch, reference, tmp_path):
    """The batched-kernel seam: run_chunk hands all the chunk's buildable runs to one
    simulate_many call, in order, and the rows are the same as one simulate per run."""
    from bipedlab.sweep import runner

    calls = []
    real = runner.simulate_many

    def spy(jobs, **kw):
        calls.append((len(jobs), kw))
        return real(jobs, **kw)

    monkeypatch.setattr(runner, "simulate_many", spy)
    _, ref = reference
    out = tmp_path / "seam.csv"
    run_sweep(load_config(TINY), out, workers=0, chunk_size=8, progress=False)
    # 2 chunks of 8 runs; the 4 runs per chunk whose substep the simulator refuses still reach it
    # [sweep] lanes: default true; a row needs the metrics only (no Result built)
    assert calls == [(8, {"lanes": True, "metrics": True})] * 2
    assert same(physics(read_results(out)), physics(ref))
