"""Running a sweep: one run -> one row, chunks of runs on an executor, results in a store.

The unit of work shipped to a worker is a *chunk*: the config and a list of run indices.
:func:`run_chunk` turns the chunk's :class:`~bipedlab.sweep.config.RunSpec` list into rows:
it prepares every run (:meth:`Scenario.build` plus the sweep's initial-state and simulate
settings), hands the whole list to :func:`simulate_many` — which advances the runs of
built-in (compiled) controllers together in one compiled call (``bipedlab.sim.batch``) and
any other run alone — and makes one row per Result.

A row holds the keys, the run's settings (one column per axis), the outcome (``status``:
the simulator's :class:`~bipedlab.sim.Status` in lower case, a fall is a result like any
other; ``"error"`` with an ``error`` message when the run raised or its worker crashed
repeatedly), the metrics of :meth:`Result.metrics`, the provenance and the full run
description as JSON. Only ``attempts`` and ``wall_time_s`` depend on the execution; every
other column is a function of the config and the run index alone.
"""

from __future__ import annotations

import functools
import json
import platform
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .config import RunSpec, SweepConfig

__all__ = [
    "run_chunk",
    "simulate_many",
    "prepare",
    "run_indices",
    "error_rows",
    "run_sweep",
    "SweepSummary",
    "SweepInterrupted",
    "EXECUTION_COLUMNS",
    "METRIC_COLUMNS",
    "PROVENANCE_COLUMNS",
]

METRIC_COLUMNS = (
    "status",
    "success",
    "error",
    "steps",
    "sim_time",
    "average_tracking_error",
    "mean_speed",
    "peak_torque",
    "cost_of_transport",
    "all_impacts_admissible",
)
#: Columns that depend on how the sweep was executed, not on the physics.
EXECUTION_COLUMNS = ("attempts", "wall_time_s")
PROVENANCE_COLUMNS = (
    "bipedlab_version",
    "numpy_version",
    "scipy_version",
    "numba_version",
    "python_version",
)


@functools.cache
def provenance() -> dict:
    """Versions of bipedlab and the numerical stack in *this* process (the worker's)."""
    import scipy

    from .._jit import numba_version
    from .._version import __version__

    return {
        "bipedlab_version": __version__,
        "numpy_version": np.__version__,
        "scipy_version": scipy.__version__,
        "numba_version": numba_version(),
        "python_version": platform.python_version(),
    }


def _head(config_hash: str, spec: RunSpec) -> dict:
    row = {"config_hash": config_hash, "run_index": spec.index, "seed_key": spec.seed_key}
    row["draw"] = spec.draw
    row["seed"] = spec.seed
    row.update(spec.settings)
    return row


def _tail(spec: RunSpec, attempts: int, wall: float) -> dict:
    row = {"attempts": attempts, "wall_time_s": wall}
    row.update(provenance())
    row["scenario"] = json.dumps(spec.to_json(), sort_keys=True)
    return row


def _failed(message: str) -> dict:
    return {
        "status": "error",
        "success": False,
        "error": message,
        "steps": None,
        "sim_time": float("nan"),
        "average_tracking_error": float("nan"),
        "mean_speed": float("nan"),
        "peak_torque": float("nan"),
        "cost_of_transport": float("nan"),
        "all_impacts_admissible": None,
    }


class _Invalid(Exception):
    """A run whose values make no scenario (its message is already the row's error)."""


def prepare(spec: RunSpec):
    """(plant, controller, simulate keywords) of ``spec``: its scenario built, with its
    initial-state changes and simulate options applied."""
    if spec.scenario is None:
        raise _Invalid(spec.error)
    plant, ctrl, kwargs = spec.scenario.build()
    theta0, dtheta0 = (np.array(v, dtype=float) for v in kwargs["initial"])
    n = theta0.size
    for key in ("theta_offset", "dtheta_offset"):
        for link in spec.initial.get(key, {}):
            if not 1 <= link <= n:
                raise ValueError(f"initial.{key}.{link}: the model has links 1..{n}")
    dtheta0 *= spec.initial.get("speed_scale", 1.0)
    for link, value in spec.initial.get("theta_offset", {}).items():
        theta0[link - 1] += value
    for link, value in spec.initial.get("dtheta_offset", {}).items():
        dtheta0[link - 1] += value
    kwargs["initial"] = (theta0, dtheta0)
    kwargs.update(spec.simulate)
    return plant, ctrl, kwargs


def simulate_spec(spec: RunSpec):
    """Simulate ``spec`` alone (:func:`prepare`, then :func:`bipedlab.simulate`)."""
    from ..sim import simulate

    plant, ctrl, kwargs = prepare(spec)
    return simulate(plant, ctrl, **kwargs)


_WORKSPACE = threading.local()


def simulate_many(
    jobs: list[tuple], *, threads: int | None = None, lanes: bool = False, metrics: bool = False
) -> list[tuple]:
    """Simulate ``(plant, controller, kwargs)`` jobs: ``[(Result or the exception, wall s)]``.

    Every job is prepared as :func:`bipedlab.simulate` prepares it
    (:func:`bipedlab.sim.simulate.prepare`; a job it refuses gets its exception). The jobs
    whose controller is a built-in compiled law are advanced together, one
    :func:`bipedlab.sim.batch.advance_batch` call per model structure (``threads``: its
    thread count, default numba's; 1 in the pool's workers; ``lanes``: plants in SIMD lanes);
    any other job runs alone. The Results are bitwise those of one :func:`bipedlab.simulate`
    per job (to rounding with ``lanes``); a batched job's wall time is its own preparation and
    finish plus its share of the batch call. With ``metrics``, each job's
    :meth:`Result.metrics` dict stands for its Result (the same values,
    :meth:`bipedlab.sim.simulate.PreparedRun.metrics`, without building the Result).
    """
    from ..sim.batch import Workspace, advance_batch, structure
    from ..sim.simulate import prepare

    # This thread's batch buffers, kept from chunk to chunk: every run is read (finished)
    # below before this returns, so the next call may lay its runs out in them again.
    workspace = _WORKSPACE.__dict__.get("workspace")
    if workspace is None:
        workspace = _WORKSPACE.workspace = Workspace()

    out: list = [None] * len(jobs)
    runs, walls = {}, [0.0] * len(jobs)
    groups: dict = {}
    for k, (plant, ctrl, kwargs) in enumerate(jobs):
        t0 = time.perf_counter()
        try:
            run = prepare(plant, ctrl, **kwargs)
        except Exception as err:  # noqa: BLE001 - one run's failure, recorded in its row
            out[k] = err
        else:
            runs[k] = run
            if run.compiled:
                groups.setdefault(structure(run), []).append(k)
        walls[k] = time.perf_counter() - t0
    batched = {k for ks in groups.values() for k in ks}
    for g, ks in enumerate(groups.values()):
        t0 = time.perf_counter()
        advance_batch([runs[k] for k in ks], threads=threads, lanes=lanes, workspace=workspace.part(g))
        share = (time.perf_counter() - t0) / len(ks)
        for k in ks:
            walls[k] += share
    for k, run in runs.items():
        t0 = time.perf_counter()
        try:
            if k not in batched:
                run.advance()
            out[k] = run.metrics() if metrics else run.finish(wall_time=walls[k] + time.perf_counter() - t0)
        except Exception as err:  # noqa: BLE001
            out[k] = err
        walls[k] += time.perf_counter() - t0
    return list(zip(out, walls, strict=True))


def _outcome(res) -> dict:
    """The row's outcome columns of a Result, its metrics dict, or the run's exception."""
    if isinstance(res, _Invalid):
        return _failed(str(res))
    if isinstance(res, Exception):
        return _failed(f"{type(res).__name__}: {res}")
    m = res if isinstance(res, dict) else res.metrics()
    return {
        "status": m["status"],
        "success": m["status"].startswith("completed"),
        "error": m.get("error", ""),  # a user controller's failure (status controller_error)
        "steps": int(m["steps"]),
        "sim_time": float(m["duration"]),
        "average_tracking_error": float(m["average_tracking_error"]),
        "mean_speed": float(m["mean_speed"]),
        "peak_torque": float(m["peak_torque"]),
        "cost_of_transport": float(m["cost_of_transport"]),
        "all_impacts_admissible": bool(m["all_impacts_admissible"]),
    }


def run_chunk(specs: list[RunSpec], config_hash: str, lanes: bool = False) -> list[dict]:
    """Rows of a chunk of runs: prepare each, simulate them all (:func:`simulate_many`, the
    batched kernel), one row each. A run that cannot be built or simulated (a bad
    option, a singular model) is an error row; every simulator status is a normal row."""
    outcomes: list = [None] * len(specs)
    jobs, where = [], []
    for k, spec in enumerate(specs):
        t0 = time.perf_counter()
        try:
            jobs.append(prepare(spec))
            where.append((k, time.perf_counter() - t0))
        except Exception as err:  # noqa: BLE001
            outcomes[k] = (err, time.perf_counter() - t0)
    for (k, t_prep), (res, wall) in zip(where, simulate_many(jobs, lanes=lanes, metrics=True), strict=True):
        outcomes[k] = (res, t_prep + wall)
    rows = []
    for spec, (res, wall) in zip(specs, outcomes, strict=True):
        rows.append({**_head(config_hash, spec), **_outcome(res), **_tail(spec, 1, wall)})
    return rows


def run_indices(config: SweepConfig, indices: list[int]) -> list[dict]:
    """The task shipped to workers: resolve the chunk's runs and compute their rows."""
    return run_chunk([config.spec(i) for i in indices], config.hash, lanes=config.lanes)


def error_rows(config: SweepConfig, indices, attempts: int, message: str) -> list[dict]:
    """Rows for runs whose worker crashed ``attempts`` times (recorded apart from physics)."""
    rows = []
    for i in indices:
        spec = config.spec(i)
        rows.append({**_head(config.hash, spec), **_failed(message), **_tail(spec, attempts, float("nan"))})
    return rows


@dataclass
class SweepSummary:
    """What :func:`run_sweep` did."""

    path: str
    n_runs: int
    computed: int = 0
    skipped: int = 0
    errors: int = 0
    crashed: int = 0
    falls: int = 0
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    executor: str = ""
    notes: list = field(default_factory=list)

    @property
    def rate(self) -> float:
        """Aggregate simulated seconds per wall second of the computed runs."""
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else float("nan")


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped :func:`run_sweep` (D164): the chunks not started were cancelled, the workers
    stopped, and the runs recorded so far kept in the results' part files, which a resumed sweep reads.

    A KeyboardInterrupt, as Python's is.

    Attributes
    ----------
    summary : SweepSummary
        The sweep as far as it went (``wall_seconds`` up to the Ctrl-C).
    kept : int
        Runs recorded in all (those of earlier sessions included).
    new : int
        Runs recorded by this session.
    """

    def __init__(self, summary: SweepSummary, kept: int, new: int):
        super().__init__(f"sweep interrupted: {kept} of {summary.n_runs} runs recorded")
        self.summary, self.kept, self.new = summary, kept, new


def _chunks(indices: list[int], size: int) -> list[list[int]]:
    return [indices[k : k + size] for k in range(0, len(indices), size)]


def auto_chunk(n_todo: int, workers: int) -> int:
    """Chunks small enough to balance the load and show progress, large enough to amortise."""
    return max(1, min(64, n_todo // max(1, 8 * workers)))


def _config(config) -> SweepConfig:
    """``config`` as a :class:`SweepConfig`: a path (str or Path) or a dict is loaded with
    :func:`~.config.load_config`, as ``bipedlab sweep`` loads its file; any other type is a TypeError
    saying what to pass ("'str' object has no attribute 'hash'" before, D169)."""
    import os

    from .config import load_config

    if isinstance(config, SweepConfig):
        return config
    if isinstance(config, str | os.PathLike | dict):
        return load_config(config)
    raise TypeError(
        f"config must be a SweepConfig, a sweep file's path or a dict (bipedlab.sweep.load_config), "
        f"got {type(config).__name__} {config!r:.100}"
    )


def run_sweep(
    config,
    out,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    resume: bool = False,
    overwrite: bool = False,
    chunk_size: int | None = None,
    max_attempts: int = 3,
    shuffle: int | None = None,
    progress: bool = True,
    task=None,
) -> SweepSummary:
    """Run ``config``, writing its rows to ``out`` (.parquet or .csv).

    Parameters
    ----------
    config : SweepConfig, str, Path or dict
        The sweep; a path (a TOML file) or a dict is read with :func:`~.config.load_config` first.
    workers : int
        Local process pool size (default: the CPU count); 0 runs in this process.
    scheduler : str
        Address of an existing Dask scheduler (``tcp://HOST:PORT``).
    dask_local : int
        Start a Dask LocalCluster with this many single-threaded worker processes.
    resume : bool
        Compute only the runs whose keys are not yet in ``out`` (and its part files).
    overwrite : bool
        Discard existing results first.
    chunk_size : int
        Runs per task (default :func:`auto_chunk`).
    max_attempts : int
        A run whose worker dies this many times is recorded as an error row.
    shuffle : int or None
        Submit the chunks in an order shuffled with this seed (the rows do not change).
    task : callable
        ``task(config, indices) -> rows`` (default :func:`run_indices`); a module-level
        function, importable by the workers.
    """
    from . import executors
    from .store import ResultStore

    config = _config(config)
    if resume and overwrite:
        raise ValueError("resume and overwrite exclude each other")
    if sum(x is not None for x in (scheduler, dask_local)) > 1:
        raise ValueError("give at most one of scheduler and dask_local")
    if max_attempts < 1:
        raise ValueError(f"max_attempts must be >= 1, got {max_attempts!r}")
    if chunk_size is not None and (isinstance(chunk_size, bool) or chunk_size < 1):
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    store = ResultStore(out, config.hash, {"bipedlab.sweep.config": config.canonical_json()})
    if overwrite:
        store.clear()
    elif store.exists() and not resume:
        raise ValueError(f"{str(store.path)!r} exists; pass resume to complete it or overwrite to replace it")
    done = store.recorded_indices() if resume else set()
    todo = [i for i in range(config.n_runs) if i not in done]
    if scheduler is None and dask_local is None:
        executors.LocalPool(workers)  # validates workers even when nothing is left to do
    if not todo:  # nothing to compute: start no pool and no cluster
        ex = executors.LocalPool(0)
    elif scheduler is not None or dask_local is not None:
        ex = executors.DaskExecutor(address=scheduler, n_workers=dask_local)
    else:
        ex = executors.LocalPool(workers)
    size = chunk_size or auto_chunk(len(todo), ex.parallelism())
    chunks = _chunks(todo, size)
    if shuffle is not None:
        np.random.default_rng(shuffle).shuffle(chunks)
    summary = SweepSummary(str(store.path), config.n_runs, skipped=len(done), executor=ex.describe())
    bar = _progress(len(todo), progress)
    t0 = time.perf_counter()

    def record(rows: list[dict]) -> None:
        store.write_part(rows)
        summary.computed += len(rows)
        for r in rows:
            if r["status"] == "error":
                summary.errors += 1
                summary.crashed += r["error"].startswith("worker crashed")
            else:
                summary.falls += not r["success"]
                summary.sim_seconds += r["sim_time"]
        if bar is not None:
            rate = summary.sim_seconds / max(time.perf_counter() - t0, 1e-9)
            bar.set_postfix_str(f"{rate:.3g} sim s/s, {summary.falls} falls, {summary.errors} errors")
            bar.update(len(rows))

    stopped = None
    try:
        if chunks:
            ex.run(task or run_indices, config, chunks, record, max_attempts=max_attempts)
    except KeyboardInterrupt as err:
        # Ctrl-C (D164): the executor has stopped its workers; the chunks recorded are in the parts, which
        # --resume reads. Counted from the parts themselves (a Ctrl-C inside record() cannot miscount).
        summary.wall_seconds = time.perf_counter() - t0
        kept = len(store.recorded_indices())
        stopped = SweepInterrupted(summary, kept, kept - len(done))
        raise stopped from err
    finally:
        try:
            ex.close()
        except KeyboardInterrupt:
            # A second Ctrl-C while the workers are closed (Dask's close takes seconds): the first one's
            # SweepInterrupted, with its count of kept runs, goes on out rather than this bare one (review15)
            if stopped is None:
                raise
        if bar is not None:
            bar.close()
    summary.wall_seconds = time.perf_counter() - t0
    rows = store.consolidate()
    if len(rows) != config.n_runs:  # pragma: no cover - an executor bug, never a physics outcome
        raise RuntimeError(f"the sweep recorded {len(rows)} of {config.n_runs} runs")
    return summary


def _progress(total: int, enabled: bool):
    if not enabled or total == 0:
        return None
    from tqdm import tqdm

    # tqdm shows the run rate and the estimated time left; the postfix the simulated rate.
    return tqdm(total=total, unit="run", dynamic_ncols=True, smoothing=0.1)
