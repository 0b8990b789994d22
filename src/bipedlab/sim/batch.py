"""Many robots advanced by one compiled call: ``simulate_batch(plants, controllers, ...)``.

A sweep or a Monte Carlo study runs the same walk on hundreds of perturbed robots. Run one by
one, each run pays Python's price (validation, packing, a compiled call per run, the Result);
here every run is prepared as :func:`bipedlab.simulate` prepares it (:func:`.simulate.prepare`),
their buffers are laid end to end in a few flat arrays, and one call of the compiled
:func:`~._core.drive_many` advances them all, ``numba.prange`` spreading the robots over the
threads. Each robot runs the same compiled :func:`~._core.drive` on its own memory as
:func:`bipedlab.simulate` would, so every Result is bitwise the one ``simulate`` returns
(only ``Result.wall_time`` differs: it is the robot's share of the batch's wall time).
With ``lanes=True`` the plants of up to 8 robots advance together in SIMD lanes
(:mod:`._lanes_loop`; on the C core its port ``_csrc/lanes.c``, :mod:`bipedlab._ccore_lanes`,
the groups over Python threads): several times the throughput, Results equal to
``simulate``'s to rounding rather than bitwise.

Only built-in controllers (those with a compiled law, :meth:`AbstractController.compiled`)
run in the batch; a Python controller needs the interpreter at every sample: use
:func:`bipedlab.simulate` for it.
"""

from __future__ import annotations

import os
import sys
import time
import warnings
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .. import _ccore, _ccore_lanes
from .._jit import numba  # numba's threads on the numba core, numba imported on first use
from ..dynamics import lanes_codegen as LC
from . import _core as C
from . import _lanes_loop
from . import options as _opts
from .result import Result
from .simulate import InitialState, PreparedRun, prepare

__all__ = ["simulate_batch", "simulate_jobs", "advance_batch", "structure", "Workspace"]


def _per_robot(field: str, value, count: int, single) -> list:
    """``value`` for each of ``count`` robots: one value for all, or a sequence of ``count``."""
    if single(value):
        return [value] * count
    try:
        values = list(value)
    except TypeError:
        raise ValueError(f"{field} must be one value or a sequence of {count}, got {value!r}") from None
    if len(values) != count:
        raise ValueError(f"{field} has {len(values)} entries for {count} robots")
    return values


def _one_initial(value) -> bool:
    # One state: an InitialState, a dict, or a pair (theta, dtheta) of 1-D vectors. A list of
    # states has states (not numbers) as entries, whose np.ndim is not 1.
    if value is None or isinstance(value, InitialState | dict):
        return True
    try:
        return len(value) == 2 and np.ndim(value[0]) == 1 and np.ndim(value[1]) == 1
    except (TypeError, ValueError):
        return False


def _one_seed(value) -> bool:
    return value is None or isinstance(value, int | np.integer)


def simulate_batch(
    plants: Sequence,
    controllers: Sequence,
    *,
    initial=None,
    seed=None,
    threads: int | None = None,
    lanes: bool = False,
    **options,
) -> list[Result]:
    """Simulate N robots together: ``[simulate(plants[i], controllers[i], ...) for i]``.

    Parameters
    ----------
    plants : sequence of BipedModel
        The N true robots; one structure (link count, inputs, joint layout), each its own
        parameters (e.g. :meth:`BipedModel.perturbed`).
    controllers : sequence of AbstractController
        One built-in (compiled) controller per robot: JointPD, ComputedTorque, SlidingMode...
        of any kinds and parameters. The same object may appear several times (each run
        starts from its :meth:`reset`).
    initial : InitialState, (theta, dtheta), or a sequence of N of them
        One initial state for all, or each robot's.
    seed : int, None, or a sequence of N
        One seed for all (every robot then draws the same noise), or each robot's.
    threads : int, optional
        Threads of the call, 1 to NUMBA_NUM_THREADS (default ``numba.get_num_threads()``, i.e.
        NUMBA_NUM_THREADS; on the C core with numba not imported, the same number read without
        importing it: :func:`_thread_limit`).
    lanes : bool, default False
        Advance the plants of the runs that allow it in SIMD lanes (see
        :func:`advance_batch`): several times the throughput, Results equal to
        :func:`bipedlab.simulate`'s to rounding rather than bitwise.
    **options
        Any other option of :func:`bipedlab.simulate` (:data:`bipedlab.sim.options.OPTIONS`:
        terrain, steps, duration, control_period, substep, method, mu, torque_noise, ...), or
        ``options=SimOptions(...)``, common to all robots.

    Returns
    -------
    list of Result
        In the order of ``plants``; bitwise those of :func:`bipedlab.simulate` run one by one,
        ``wall_time`` apart (the batch's wall time over N), unless ``lanes``.

    Raises
    ------
    ValueError
        On mismatched lengths or structures, a Python controller, or any argument that
        :func:`bipedlab.simulate` refuses (the message names the robot).
    """
    _opts.check_names(options.keys() - {"options"}, "simulate_batch")
    plants, controllers = list(plants), list(controllers)
    if not plants:
        raise ValueError("plants is empty: give at least one robot")
    if len(controllers) != len(plants):
        raise ValueError(f"{len(plants)} plants but {len(controllers)} controllers")
    count = len(plants)
    initials = _per_robot("initial", initial, count, _one_initial)
    seeds = _per_robot("seed", seed, count, _one_seed)
    jobs = [
        (p, c, {**options, "initial": x0, "seed": s})
        for p, c, x0, s in zip(plants, controllers, initials, seeds, strict=True)
    ]
    return simulate_jobs(jobs, threads=threads, lanes=lanes)


def simulate_jobs(jobs: Sequence[tuple], *, threads: int | None = None, lanes: bool = False) -> list[Result]:
    """:func:`simulate_batch` for ``(plant, controller, simulate keywords)`` jobs, each with
    its own keywords (steps, terrain, noise, control period... may differ between robots).

    Raises ValueError as :func:`simulate_batch`, naming the job.
    """
    t0 = time.perf_counter()
    runs = []
    for i, job in enumerate(jobs):
        try:
            plant, ctrl, kwargs = job
        except (TypeError, ValueError):
            raise ValueError(f"job {i} must be (plant, controller, keywords), got {job!r}") from None
        if "python_loop" in kwargs or getattr(kwargs.get("options"), "python_loop", False):
            raise ValueError(f"job {i}: python_loop is for simulate; the batch runs the compiled loop only")
        try:
            runs.append(prepare(plant, ctrl, **kwargs))
        except ValueError as err:
            raise ValueError(f"robot {i}: {err}") from None
    if not runs:
        raise ValueError("no robots: give at least one job")
    advance_batch(runs, threads=threads, lanes=lanes)
    share = (time.perf_counter() - t0) / len(runs)
    return [r.finish(wall_time=share) for r in runs]


def _offsets(sizes) -> np.ndarray:
    """Where each of arrays of ``sizes`` starts in their concatenation, and the end (N+1 int64)."""
    off = np.zeros(len(sizes) + 1, dtype=np.int64)
    np.cumsum(np.asarray(sizes, dtype=np.int64), out=off[1:])
    return off


def _flat(arrays: list[np.ndarray], copy: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The arrays end to end (float64) and the offsets of each (N+1 int64)."""
    off = _offsets([a.size for a in arrays])
    flat = np.zeros(int(off[-1]))
    if copy:
        for a, lo, hi in zip(arrays, off[:-1], off[1:], strict=True):
            flat[lo:hi] = a.ravel()
    return flat, off


class Workspace:
    """Flat buffers kept from one batch to the next (:func:`advance_batch`'s ``workspace``).

    A batch lays its runs' logs, events, impacts and zero noise end to end in a few flat
    arrays, ~1.5 MB per W1 run; fresh ones cost the kernel's page faults and zeroing as the
    loop first writes them (~0.2-0.6 ms per W1 run, measured 2026-12-15, docs/sweeps.md).
    Reused, they are already mapped. The runs of a batch hold views of these buffers, so a
    workspace serves one batch at a time: a caller passes it again only once it has read the
    previous batch's runs (:func:`bipedlab.sweep.runner.simulate_many` finishes its runs
    before it returns). The log is not cleared between batches (the loop writes every row it
    logs, as with :func:`.simulate.prepare`'s ``np.empty`` log), events and impacts are
    zeroed, and the zero noise is never written (the loop only reads the noise).
    """

    def __init__(self):
        self._buffers: dict = {}
        self._parts: dict = {}

    def part(self, key) -> Workspace:
        """The workspace of one part of a batch (its own buffers): the runs of a batch that
        advance in separate compiled calls, or of separate batches read together, must not
        share buffers."""
        ws = self._parts.get(key)
        if ws is None:
            ws = self._parts[key] = Workspace()
        return ws

    def take(self, name: str, size: int, zero: bool) -> np.ndarray:
        """``size`` float64 of the buffer ``name`` (grown as needed), zeroed if ``zero``."""
        buf = self._buffers.get(name)
        if buf is None or buf.size < size:
            buf = self._buffers[name] = np.zeros(max(size, 0 if buf is None else 2 * buf.size))
            return buf[:size]
        out = buf[:size]
        if zero:
            out.fill(0.0)
        return out

    @property
    def nbytes(self) -> int:
        """Bytes kept, its parts' included."""
        return sum(b.nbytes for b in self._buffers.values()) + sum(w.nbytes for w in self._parts.values())


def _laid_out(runs: list[PreparedRun], name: str, workspace: Workspace | None) -> tuple:
    """(flat, offsets) of the runs' buffer ``name`` (:attr:`PreparedRun.BUFFERS`): zeros, or
    for noise that was drawn, the drawn values; in ``workspace`` when given."""
    off = _offsets([int(np.prod(r.shapes[name])) for r in runs])
    size = int(off[-1])
    if name.startswith("noise") and any(r.noisy for r in runs):
        return _flat([getattr(r, name) for r in runs], copy=True)
    if workspace is None:
        return np.zeros(size), off
    # Noise is read only: its zeros stay zeros. The log needs no clearing (see Workspace).
    return workspace.take(name, size, zero=name in ("Ev", "Im")), off


def _views(run: PreparedRun, name: str, flat: np.ndarray, off: np.ndarray, i: int) -> None:
    # The run's buffer becomes a view of the flat array the kernel writes: its results land
    # where PreparedRun.finish (or a serial continuation) reads them.
    shape = run.shapes[name] if name in PreparedRun.BUFFERS else getattr(run, name).shape
    setattr(run, name, flat[off[i] : off[i + 1]].reshape(shape))


def structure(run: PreparedRun) -> tuple:
    """What robots of one batch share: the sizes of the packed plant, state and workspaces,
    and the relabelling of the legs at an exchange (one model structure)."""
    return (run.Ps.shape, run.X.shape, run.scratch.shape, run.meas.shape, run.ext.shape, run.RL.tobytes())


def _check_structure(runs: list[PreparedRun]) -> None:
    first = runs[0]
    key = structure(first)
    for i, r in enumerate(runs):
        if r.X[C.X_K] != 0 or r.X[C.X_NLOG] != 0 or r.X[C.X_STATUS] != C.RUNNING:
            # The batch lays out empty logs instead of copying them.
            raise ValueError(f"robot {i}: advance_batch takes freshly prepared runs, this one has run")
        if not r.compiled:
            raise ValueError(
                f"robot {i}: controller {type(r.controller).__name__} has no compiled law; "
                "simulate_batch runs built-in controllers only: use bipedlab.simulate for it"
            )
        if structure(r) != key:
            raise ValueError(
                f"robot {i}: model {r.model.name!r} ({r.n} links, {r.n_in} inputs) has another "
                f"structure than robot 0's {first.model.name!r} ({first.n} links, {first.n_in} "
                "inputs): a batch holds robots of one structure"
            )


def _lane_key(run: PreparedRun):
    """(control period, substep, log width) of a run the lane loop can take, else None: a
    built-in law, RK4, a generated lane size with the biped's zero mass-matrix entries in
    both stances (:func:`~bipedlab.dynamics.lanes_codegen.tree_zeros_hold`), a control
    period of whole substeps, no timed exchange."""
    O = run.O
    if (run.n, run.n_in) not in LC.SIZES or int(O[C.O_METHOD]) != C.RK4 or int(O[C.O_EXCHANGE]) == C.EX_TIMED:
        return None
    if not all(LC.tree_zeros_hold(P) for P in run.Ps):
        return None
    ratio = O[C.O_DT] / O[C.O_H]
    if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9:
        return None
    # The lane loop stacks the logs row-wise: one log width (one controller state size) per call.
    return float(O[C.O_DT]), float(O[C.O_H]), run.shapes["Lg"][1]


def advance_batch(
    runs: list[PreparedRun],
    *,
    threads: int | None = None,
    lanes: bool = False,
    workspace: Workspace | None = None,
) -> None:
    """Advance prepared runs (:func:`.simulate.prepare`) to their end in one compiled call.

    Afterwards each run's :meth:`~.simulate.PreparedRun.finish` gives its Result. A run whose
    log fills up (longer than its first buffers) is continued alone, exactly as
    :func:`bipedlab.simulate` continues it.

    With ``lanes``, the runs the lane loop can take (:mod:`._lanes_loop`: RK4, a control
    period of whole substeps, a model size with a generated lane kernel) advance their plants
    :data:`~bipedlab.dynamics.lanes.LANES` at a time in SIMD lanes, the others as without:
    faster, and equal to :func:`bipedlab.simulate` to rounding instead of bitwise.

    ``workspace`` (a :class:`Workspace`): lay the runs' buffers out in its kept arrays
    instead of fresh ones (the same results; the runs then hold views of it until it serves
    the next batch).
    """
    if not runs:
        return
    _check_structure(runs)
    use_c = _ccore.use_c()
    # On the C core nothing numba compiled runs: the robots go over Python threads, and the
    # count is read without importing numba (D110 (ownreuse)), unless numba is imported already
    # (then its own count, which numba.set_num_threads may have changed: a sweep's worker sets 1).
    on_numba = not use_c or "numba" in sys.modules
    limit, default = (numba.config.NUMBA_NUM_THREADS, None) if on_numba else (_thread_limit(),) * 2
    if threads is None:
        threads = numba.get_num_threads() if on_numba else default
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer) or not 1 <= threads <= limit:
        raise ValueError(f"threads must be an integer in 1..{limit} (NUMBA_NUM_THREADS), got {threads!r}")
    threads = int(threads)
    parts: dict = {}
    for r in runs:
        parts.setdefault(_lane_key(r) if lanes else None, []).append(r)
    if use_c:
        for i, (key, part) in enumerate(parts.items()):
            _advance_part(part, key, None if workspace is None else workspace.part(i), threads=threads)
        return
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        for i, (key, part) in enumerate(parts.items()):
            _advance_part(part, key, None if workspace is None else workspace.part(i), threads=threads)
    finally:
        numba.set_num_threads(previous)


def _thread_limit() -> int:
    """NUMBA_NUM_THREADS as numba reads it at its import, without importing numba: the environment
    variable where it is set to an integer, else the CPUs this process may run on
    (``os.sched_getaffinity``, else ``os.cpu_count()``), numba's own rule (``numba.core.config``).
    The batch's thread count on the C core, where numba is not imported (D110 (ownreuse))."""
    text = os.environ.get("NUMBA_NUM_THREADS")
    if text is not None:
        try:
            return int(text)
        except ValueError:  # numba warns and takes its default; so does the batch
            warnings.warn(f"NUMBA_NUM_THREADS = {text!r} is not an integer: the CPU count is used",
                          RuntimeWarning, stacklevel=3)  # fmt: skip
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _advance_part(runs: list[PreparedRun], lane_key, workspace: Workspace | None = None, *,
                  threads: int = 1) -> None:  # fmt: skip
    """One compiled call for ``runs``: :func:`~._core.drive_many`, or with ``lane_key``
    (control period, substep) :func:`~._lanes_loop.drive_lanes`; on the C core their ports over
    ``threads`` Python threads (on numba, numba's count, set by :func:`advance_batch`)."""
    stack = {k: np.stack([getattr(r, k) for r in runs]) for k in ("Ps", "O", "limit", "X", "ext", "meas")}
    scratch = np.zeros((len(runs), runs[0].scratch.shape[0]))
    flats = {k: _flat([getattr(r, k) for r in runs]) for k in ("T", "cp", "cs", "rp")}
    # The log, events and impacts start empty: laid out, not copied (the runs never made
    # their own). The noise is copied only where it was drawn (zeros otherwise).
    for k in PreparedRun.BUFFERS:
        flats[k] = _laid_out(runs, k, workspace)
    width = {k: np.array([r.shapes[k][1] for r in runs], dtype=np.int64) for k in ("Lg", "Im")}
    kinds = np.array([r.kind for r in runs], dtype=np.int64)
    codes = np.full(len(runs), -1, dtype=np.int64)
    use_c = _ccore.use_c()
    if lane_key is None and use_c:
        _drive_each_c(runs, stack, scratch, flats, codes, threads)
        return
    if lane_key is None:
        # Iterations handed out one at a time: runs that end early free their thread.
        with numba.parallel_chunksize(1):
            C.drive_many(
                stack["Ps"], *flats["T"], runs[0].RL, stack["O"], stack["limit"], stack["X"], *flats["Lg"],
                width["Lg"], *flats["Ev"], *flats["Im"], width["Im"], kinds, *flats["cp"], *flats["cs"],
                *flats["rp"], *flats["noise_meas"], *flats["noise_tau"], stack["ext"], stack["meas"], scratch,
                codes,
            )  # fmt: skip
    else:
        dt, h = lane_key[:2]
        n, k = runs[0].n, runs[0].n_in
        lay = LC.layout(n, k)
        groups, sizes = _lane_groups(len(runs), LC.LANES)
        prow = np.array(LC.used_parameters(n, k), dtype=np.int64)
        rowwise = {}  # the 2-D arrays stacked row-wise, offsets in rows (see _lanes_loop._views)
        for name in ("Lg", "Ev", "Im", "noise_meas", "noise_tau"):
            flat, off = flats[name]
            w = runs[0].shapes[name][1]
            rowwise[name] = (flat.reshape(-1, w), off // w)
        args = (
            groups, sizes, stack["Ps"], *flats["T"], runs[0].RL, stack["O"], stack["limit"], stack["X"],
            *rowwise["Lg"], *rowwise["Ev"], *rowwise["Im"], kinds, *flats["cp"], *flats["cs"], *flats["rp"],
            *rowwise["noise_meas"], *rowwise["noise_tau"], stack["ext"], stack["meas"], scratch, codes, prow,
            lay["tau"], lay["rows"], int(round(dt / h)),
        )  # fmt: skip
        if use_c:
            # The C lane loop (D40 (clanes)): the groups over Python threads, nothing compiled.
            _ccore_lanes.drive_lanes(*args, threads=threads)
        else:
            with numba.parallel_chunksize(1):  # groups that end early free their thread
                _lanes_loop.drive_lanes(*args)
    for i, r in enumerate(runs):
        r.X = stack["X"][i]
        r.ext, r.meas, r.scratch = stack["ext"][i], stack["meas"][i], scratch[i]
        for k, (flat, off) in flats.items():
            _views(r, k, flat, off, i)
        if codes[i] != C.DONE:
            r.advance(int(codes[i]))


def _drive_each_c(runs, stack, scratch, flats, codes, threads) -> None:
    """``drive_many`` on the C core: each robot's own ``drive`` on its views of the batch's
    arrays, the robots spread over ``threads`` Python threads (ctypes
    releases the GIL for the call). Each robot runs the very function ``simulate`` runs, on
    its own memory: the results are those of N separate runs, bit for bit, as with numba."""
    for i, r in enumerate(runs):
        r.X = stack["X"][i]
        r.ext, r.meas, r.scratch = stack["ext"][i], stack["meas"][i], scratch[i]
        for k, (flat, off) in flats.items():
            _views(r, k, flat, off, i)

    def one(i):
        r = runs[i]
        codes[i] = _ccore.drive(
            r.Ps, r.T, r.RL, r.O, r.limit, r.X, r.Lg, r.Ev, r.Im, r.kind, r.cp, r.cs, r.rp, r.noise_meas,
            r.noise_tau, r.ext, r.meas, r.scratch,
        )  # fmt: skip

    threads = min(threads, len(runs))
    if threads > 1:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            list(pool.map(one, range(len(runs))))
    else:
        for i in range(len(runs)):
            one(i)
    for i, r in enumerate(runs):
        if codes[i] != C.DONE:
            r.advance(int(codes[i]))


def _lane_groups(count: int, lanes: int) -> tuple[np.ndarray, np.ndarray]:
    """Robots 0..count-1 in groups of ``lanes`` in order: (groups, sizes), -1 padded."""
    n_groups = -(-count // lanes)
    groups = np.full((n_groups, lanes), -1, dtype=np.int64)
    idx = np.arange(count)
    groups.reshape(-1)[:count] = idx
    sizes = np.minimum(lanes, count - lanes * np.arange(n_groups)).astype(np.int64)
    return groups, sizes
