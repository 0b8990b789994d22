"""The one entry point: ``simulate(model, controller, *, ...) -> Result``."""

from __future__ import annotations

import dataclasses
import math
import threading
import time
import weakref
from dataclasses import dataclass

import numpy as np

from .. import _ccore
from .. import _validation as check
from ..control import _laws as L
from ..control.base import AbstractController, Measurement
from ..terrain import AbstractTerrain, Flat, Staircase, Stairs
from . import _core as C
from . import _interrupt
from . import options as _opts
from . import result as _metrics
from ._interrupt import SimulationInterrupted
from .options import MAX_LOG_BYTES, MIN_PERIOD, SimOptions
from .result import _SOURCE, Event, EventKind, Impact, Result, Status
from .result import DEFERRED as _DEFERRED

__all__ = [
    "simulate", "prepare", "PreparedRun", "TimedExchange", "InitialState", "MIN_PERIOD", "MAX_LOG_BYTES",
    "log_estimate", "SimOptions", "SimulationInterrupted",
]

@dataclass(frozen=True)
class TimedExchange:
    """Support exchange at fixed times t = k * period after the previous one (Yang §III).

    The impact map is applied at that instant wherever the swing foot is; swing-foot contact
    with the ground is not modelled (Yang's kneeless biped scrapes the ground by design).
    """

    period: float

    def __post_init__(self):
        object.__setattr__(self, "period", check.positive("exchange period", self.period))


@dataclass(frozen=True)
class InitialState:
    """Initial link angles and rates in the stance labelling, and which leg is in support."""

    theta: np.ndarray
    dtheta: np.ndarray
    stance: int = 0
    foot: tuple = (0.0, None)  # world x of the stance foot; y defaults to the terrain height


def _initial(model, initial, n=None) -> InitialState:
    if initial is None:
        raise ValueError("initial must be given: an InitialState or (theta, dtheta)")
    if isinstance(initial, InitialState):
        theta, dtheta, stance, foot = initial.theta, initial.dtheta, initial.stance, initial.foot
    elif isinstance(initial, dict):
        i = InitialState(**initial)
        theta, dtheta, stance, foot = i.theta, i.dtheta, i.stance, i.foot
    else:
        # A pair: its fields straight from it, the defaults for the rest (no record made and
        # unpacked again: the same validated values, ~3 us a run, D57).
        try:
            theta, dtheta = initial
        except (TypeError, ValueError):
            raise ValueError(f"initial must be an InitialState or (theta, dtheta), got {initial!r}") from None
        stance, foot = 0, (0.0, None)
    n = model.n_links if n is None else n
    th = _vector("initial theta", theta, n)
    dth = _vector("initial dtheta", dtheta, n)
    return _initial_state((th, dth, check.stance(stance), foot))


_F64 = np.dtype(np.float64)

#: Under ``max_wall_time``, a compiled law's loop returns to read the clock after at most this many
#: control samples (D169): ~15 ms of computed torque at 2 ms on one core, the read ~10 us of it.
WALL_CHECK_SAMPLES = 4096
#: The impact table's first rows at most (grown by doubling as it fills, as the log is): a step-counted
#: run made one row per step up front, 238 GiB for ``steps=10**9`` (D169).
IMPACT_ROWS = 1024


def _vector(field: str, value, n: int) -> np.ndarray:
    """:func:`~bipedlab._validation.vector` of ``value``: a contiguous float64 vector of ``n``
    finite numbers is returned as it is (the very array, as ``np.ascontiguousarray`` returns it),
    checked finite on its Python floats (the same test as ``np.isfinite``, without numpy's ufunc
    machinery, ~40 us in the loop's wake, D62); anything else goes through the check itself."""
    if (type(value) is np.ndarray and value.dtype == _F64 and value.shape == (n,) and value.flags.c_contiguous
            and all(map(math.isfinite, value.tolist()))):  # fmt: skip
        return value
    return check.vector(field, value, n)


def log_estimate(model, *, steps=None, duration=None, control_period=_opts.DEFAULTS["control_period"],
                 step_time=0.5, n_internal=0,
                 max_log_bytes=None) -> dict:  # fmt: skip
    """How big a run's sample log would be, before running it.

    Parameters
    ----------
    model : BipedModel
    steps, duration : int, float
        As :func:`simulate`; with steps only, ``step_time`` seconds per step are assumed.
    control_period : float
    step_time : float
        Assumed duration of one step (s), for a run bounded by steps.
    n_internal : int
        The controller's internal-state columns.
    max_log_bytes : int, optional
        The log's memory budget (default :data:`MAX_LOG_BYTES`).

    Returns
    -------
    dict
        ``samples`` (estimated), ``full_bytes`` (the whole log), ``stride`` (every how
        many samples are kept in the budget, 1 if all) and ``kept_bytes``.
    """
    span = duration if duration is not None else (steps or 0) * step_time
    if steps is not None and duration is not None:
        span = min(duration, steps * step_time)
    samples = int(span / control_period) + 1
    width = C.log_width(model.n_links, model.n_inputs, n_internal)
    budget = MAX_LOG_BYTES if max_log_bytes is None else max_log_bytes
    rows = 1 << max(8, (int(budget) // (8 * width)).bit_length() - 1)
    stride = 1
    while samples / stride > rows:
        stride *= 2
    return dict(samples=samples, full_bytes=samples * width * 8, stride=stride,
                kept_bytes=min(samples // stride + 1, rows) * width * 8)  # fmt: skip


def _numbers(field: str, value, shape: tuple) -> np.ndarray:
    """A user controller's output as a float array of ``shape``, or a ValueError saying what
    it returned (strings, a wrong shape)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must return {shape[0]} numbers, got {value!r:.200}") from None
    if arr.shape != shape:
        raise ValueError(f"{field} must return shape {shape}, got {arr.shape}")
    return arr


def simulate(model, controller: AbstractController, *, initial=None, options=None, **kwargs) -> Result:
    """Simulate a biped walking under a controller, step after step.

    Single support is integrated with the torques held between control samples; when the
    swing foot reaches the terrain moving downward, the impact map (Tzafestas eq. (18)-(20))
    is applied, the legs are exchanged, and the next step begins (Tzafestas §2.4, §4.1;
    Chevallereau §II.B.3-4).

    The options (every parameter after ``initial``) are declared once, in
    :data:`bipedlab.sim.options.OPTIONS`; they may be given as keywords, grouped in a
    :class:`~bipedlab.sim.options.SimOptions` record (``options=``), or both (the keywords
    override the record). Any other keyword is a TypeError.

    Parameters
    ----------
    model : BipedModel
        The plant (the *true* robot, perturbed or not). The controller never sees it.
    controller : AbstractController
        A built-in controller runs inside the compiled loop; any other runs in Python.
    initial : InitialState or (theta, dtheta)
        Initial state in the stance labelling.
<options>
    options : SimOptions, optional
        The options above as one record; a keyword given beside it overrides its field.

    Returns
    -------
    Result

    Raises
    ------
    SimulationInterrupted
        Ctrl-C (SIGINT) while the run advanced in the main thread under Python's default handler:
        the run stops at the next return of the compiled loop (or after the Python controller's call)
        and ``err.result`` is the Result so far, status ``INTERRUPTED``, every sample logged up to
        then. A KeyboardInterrupt, so a loop over many simulations stops as before. A second Ctrl-C
        while the first is pending raises KeyboardInterrupt at once (D164).

    Examples
    --------
    >>> import numpy as np
    >>> from bipedlab import models, simulate
    >>> from bipedlab.control import ComputedTorque
    >>> from bipedlab.sim.options import SimOptions
    >>> m = models.get("tzafestas-small")
    >>> ct = ComputedTorque(m, [0.0, 0.0, 0.0, 0.0], bandwidth=50.0)
    >>> r = simulate(m, ct, initial=(np.zeros(5), np.zeros(5)), duration=0.1, exchange=None)
    >>> r.status.name
    'COMPLETED_DURATION'

    The same run with its options grouped, one of them overridden:

    >>> short = SimOptions(duration=0.1, exchange=None, mu=None)
    >>> r = simulate(m, ct, initial=(np.zeros(5), np.zeros(5)), options=short, mu=0.66)
    >>> r.settings["mu"], r.settings["duration"]
    (0.66, 0.1)
    """
    run = _prepare(model, controller, initial, options, kwargs, "simulate")
    mode = _interrupt.guard()  # Ctrl-C recorded, read between the loop's calls (D164)
    if not mode:  # another thread, or a handler of the caller's own: as ever
        try:
            run.advance()
        except SimulationInterrupted as err:  # that handler raised in a Python controller's call
            err.result = run.finish()
            raise
        return run.finish()
    run.watch = True
    try:
        run.advance()
        res = run.finish()
    except SimulationInterrupted as err:
        err.result = run.finish()
        raise
    finally:
        pending = _interrupt.release(mode)  # the handler back first: no later Ctrl-C is lost
    if pending:
        # A Ctrl-C at the very return that ended the run (or while its Result was made): the run is
        # whole, and the caller still asked to stop.
        raise SimulationInterrupted(f"simulation interrupted (Ctrl-C) as it ended ({res.status.name})", res)
    return res


def _drive():
    """The loop that runs: the C port of :func:`~._core.drive` when the compiled core is built
    (:mod:`bipedlab._ccore`; ``BIPEDLAB_CORE`` forces one), else numba's. Same arrays, same
    return codes."""
    return _ccore.drive if _ccore.use_c() else C.drive


class PreparedRun:
    """One run between :func:`prepare` and :meth:`finish`: its packed inputs (plant ``Ps``,
    terrain ``T``, relabelling ``RL``, options ``O``, torque limit, controller ``kind, cp, cs,
    rp``), its state ``X`` and the caller-owned buffers the compiled :func:`~._core.drive`
    writes (log ``Lg``, events ``Ev``, impacts ``Im``, noise, scratch).

    The log, event, impact and noise buffers are made on first use (:attr:`shapes` gives
    their shapes): a batch (:func:`bipedlab.sim.batch.advance_batch`) lays them out in its
    own arrays, and a run it advances never makes its own.
    """

    #: The buffers made on first use.
    BUFFERS = ("Lg", "Ev", "Im", "noise_meas", "noise_tau")
    #: Whether :meth:`advance` reads a Ctrl-C's request (:mod:`._interrupt`): set by :func:`simulate`
    #: while its handler is in place; a batch's runs and a caller's own :meth:`advance` do not.
    watch = False

    def __init__(self, **fields):
        self.__dict__.update(fields)

    def __getattr__(self, name):
        # Only called for a missing attribute: a buffer not made yet.
        if name not in PreparedRun.BUFFERS or "shapes" not in self.__dict__:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        shapes = self.shapes
        if name in ("noise_meas", "noise_tau"):
            # Drawn here, at the first use: the stream's first block, as ever.
            self.noise_meas, self.noise_tau = self.noise(shapes["noise_meas"][0])
        else:
            # The log not zeroed (~25-80 us for W1's 4096 rows): the loop writes every column of
            # each row it logs (_core._log, _log_reaction), and no row past X[X_NLOG] is read.
            a = np.empty(shapes["Lg"]) if name == "Lg" else np.zeros(shapes[name])
            setattr(self, name, a)
            self._made[name] = a  # this run's own: its Result may read it later (finish)
        return self.__dict__[name]

    def _owns_tables(self) -> bool:
        """Whether the log, event and impact tables are arrays this run made (not a batch's
        workspace, which the next chunk overwrites): only then may its Result read them later."""
        d, made = self.__dict__, self._made
        return all(made.get(k) is d.get(k) is not None for k in ("Lg", "Ev", "Im"))

    @property
    def noisy(self) -> bool:
        """Whether the run draws measurement or torque noise (else its noise is zeros)."""
        return self.noisy_meas or self.noisy_tau

    @property
    def compiled(self) -> bool:
        """Whether the controller runs inside the compiled loop (a built-in law)."""
        return self.kind != L.EXTERNAL

    def advance(self, code: int | None = None) -> None:
        """Run the compiled loop to the end of the run, growing the buffers when they fill
        and calling a Python controller at each sample.

        ``code`` is the return code of a :func:`~._core.drive` call already made on these
        buffers (by a batch): it is handled first, as if this loop had made that call.
        """
        r = self
        state, watch = _interrupt.STATE, r.watch
        if r.lent:
            # finish() lent these tables to a Result that reads them later: it keeps them, this
            # run goes on in copies (advance after finish, never in simulate()'s own flow).
            for k in ("Lg", "Ev", "Im"):
                setattr(r, k, r.__dict__[k].copy())
                r._made[k] = r.__dict__[k]
            r.lent = False
        n, n_in, controller = r.n, r.n_in, r.controller
        n_cs = r.cs.shape[0]
        drive = _drive()  # once per call: a Python controller re-enters the loop every sample
        r.ran_c = drive is _ccore.drive
        # The wall-clock limit of a compiled law is read at the loop's returns, made to come often (a
        # Python controller's run returns at every sample and reads it there).
        timed = r.max_wall_time is not None and r.kind != L.EXTERNAL
        while True:
            if code is None:
                if watch and state.requested:  # a Ctrl-C while Python ran (the controller, _make_room)
                    r._interrupted()
                Lg = r.Lg
                if timed:
                    # A compiled law under max_wall_time: the loop handed a prefix of the log, so that it
                    # returns (BUFFER_FULL) after WALL_CHECK_SAMPLES samples at most and the clock is read.
                    end = int(r.X[C.X_NLOG]) + WALL_CHECK_SAMPLES
                    if end < Lg.shape[0]:
                        Lg = Lg[:end]
                code = drive(
                    r.Ps, r.T, r.RL, r.O, r.limit, r.X, Lg, r.Ev, r.Im, r.kind, r.cp, r.cs, r.rp,
                    r.noise_meas, r.noise_tau, r.ext, r.meas, r.scratch,
                )  # fmt: skip
            code, last = None, code
            if last == C.DONE:
                if r.stride > 1:
                    r._decimate(final=True)
                return
            if last == C.BAD_SCRATCH:  # pragma: no cover - a programming error, not user input
                raise RuntimeError("simulator scratch buffer too small")
            if watch and state.requested:  # a Ctrl-C while the loop ran: its buffers are whole here
                r._interrupted()
            X = r.X
            if last == C.BUFFER_FULL:
                if timed:
                    if time.perf_counter() - r.wall0 > r.max_wall_time:
                        r._timeout()
                        return
                    if not r._full():  # only the prefix filled: on with the same buffers
                        continue
                if not r._make_room():
                    return
                continue
            # NEED_TAU: a Python controller.
            if r.max_wall_time is not None and time.perf_counter() - r.wall0 > r.max_wall_time:
                r._timeout()
                return
            try:
                tau, ext_ref, cs = r._call_controller(controller, n, n_in, n_cs)
            except KeyboardInterrupt:
                # Raised in the controller's call (a second Ctrl-C, a nested simulate's, a handler of the
                # caller's own): nothing of the buffers was being changed, so the run ends with its samples.
                r._interrupted()
            except Exception as err:  # noqa: BLE001 - the user's code: its run ends with a status
                # The log holds every sample up to the last good one; no row is written for
                # the sample the controller failed at.
                X[C.X_STATUS] = C.CONTROLLER_ERROR
                r.detail = (
                    f"The controller {type(controller).__name__} failed at the sample t = {X[C.X_T]:.6g} s "
                    f"(step {int(X[C.X_STEP])}): {type(err).__name__}: {err}."
                )
                if r.stride > 1:
                    r._decimate(final=True)
                return
            r.ext[:n_in] = tau
            r.ext[n_in:] = ext_ref
            if n_cs:
                r.cs[:] = cs
            X[C.X_HAVE_TAU] = 1.0

    def _full(self) -> bool:
        """Whether a buffer of the run is full as the loop tests it (:func:`~._core.drive`'s
        BUFFER_FULL: the log, events, impacts or drawn noise), not only the prefix it was lent."""
        X = self.X
        return (X[C.X_NLOG] + 2 > self.Lg.shape[0] or X[C.X_NEV] + 8 > self.Ev.shape[0]
                or X[C.X_NIMP] + 2 > self.Im.shape[0] or X[C.X_K] >= self.noise_meas.shape[0])  # fmt: skip

    def _timeout(self) -> None:
        """End the run at its ``max_wall_time``: status TIMEOUT, every sample logged so far kept (the
        log thinned to its stride, as at any other end)."""
        t, step = self._end_early(C.TIMEOUT)
        self.detail = f"max_wall_time ({self.max_wall_time:g} s) reached at t = {t:.6g} s (step {step})."

    def _end_early(self, status) -> tuple:
        """Set ``status`` and finish the log as at any other early end (thinned to its stride, no row for
        a sample not logged yet); returns (t, step) of the Result's last sample (the loop's before the
        first): the state the loop had advanced to (X_T, one period on) is not logged, and naming it put
        the end past the Result's (review17)."""
        X = self.X
        X[C.X_STATUS] = status
        if self.stride > 1:
            self._decimate(final=True)
        nlog = int(X[C.X_NLOG])
        if nlog:
            last = self.Lg[nlog - 1]
            return last[C.C_T], int(last[C.C_STEP])
        return X[C.X_T], int(X[C.X_STEP])

    def _interrupted(self):
        """End the run at a Ctrl-C (D164): status INTERRUPTED, the log finished as at any other early
        end (no row for a sample not logged yet), and :class:`SimulationInterrupted` raised
        (:func:`simulate` gives it the Result; a caller of :meth:`advance` has :meth:`finish`)."""
        t, step = self._end_early(C.INTERRUPTED)
        self.detail = f"Ctrl-C at t = {t:.6g} s (step {step})."
        raise SimulationInterrupted(f"simulation interrupted (Ctrl-C) at t = {t:.6g} s, step {step}")

    def _call_controller(self, controller, n, n_in, n_cs):
        """The Python controller's (tau, reference columns, internal state) at this sample,
        each checked: a ValueError says what was wrong with its output."""
        X = self.X
        m = Measurement.from_array(self.meas, n)
        if X[C.X_HADIMPACT]:
            X[C.X_HADIMPACT] = 0.0
            controller.on_impact(m)
        tau = _numbers("controller.compute", controller.compute(m), (n_in,))
        ref = controller.reference(m)
        if ref is None:
            ext_ref = 0.0
        else:
            ext_ref = np.concatenate([_numbers("controller.reference", v, (n_in,)) for v in ref])
            if ext_ref.shape != (3 * n_in,):
                raise ValueError(
                    f"controller.reference must return (q_d, dq_d, e) of {n_in} numbers each, "
                    f"got {len(ref)} arrays"
                )
        state = _numbers("controller.state", controller.state(), (n_cs,)) if n_cs else None
        return tau, ext_ref, state

    def _make_room(self) -> bool:
        """After BUFFER_FULL: grow the full buffers, or, once the log is at its row budget,
        decimate it and recycle the drawn noise (memory then stays bounded). False when the run
        ended instead: its event or impact table at its budget (status RECORDS_FULL)."""
        r = self
        X = r.X
        # The events and impacts are kept whole (no decimation: each is a record of its own), doubling
        # up to the budget's rows; a run that fills them ends RECORDS_FULL with all it recorded, where
        # they grew without a bound (~0.3 GB per million steps, D176). Checked before the log is made
        # room in: a log thinned here and then ended would lose its last sample, the final state
        # (review19).
        full = None
        for name, used, room in (("Ev", X[C.X_NEV], 8), ("Im", X[C.X_NIMP], 2)):
            table = r.__dict__[name]
            if used + room > table.shape[0] and table.shape[0] >= r.record_rows[name]:
                full = name
        if full is not None:
            t, step = r._end_early(C.RECORDS_FULL)
            what = "event" if full == "Ev" else "impact"
            r.detail = (
                f"The {what} table filled its memory budget ({_opts.RECORD_BUDGET_FACTOR} x max_log_bytes = "
                f"{_opts.RECORD_BUDGET_FACTOR * r.log_bytes} bytes: {r.record_rows[full]} {what}s) at "
                f"t = {t:.6g} s (step {step})."
            )
            return False
        rows = r.Lg.shape[0]
        if rows < r.log_rows and r.stride == 1:
            # Doubling, as ever (whichever buffer filled), up to the budget; the noise drawn in
            # blocks of the growth: a run within the budget is unchanged, bit for bit.
            grow = min(rows, r.log_rows - rows)
            r.Lg = np.concatenate([r.Lg, np.zeros((grow, r.Lg.shape[1]))])
            m2, t2 = r.noise(grow)
            r.noise_meas = np.concatenate([r.noise_meas, m2])
            r.noise_tau = np.concatenate([r.noise_tau, t2])
        elif X[C.X_NLOG] + 2 > rows or X[C.X_K] >= r.noise_meas.shape[0]:
            r._decimate(final=False)
            # The noise: the samples not yet used, then one more block of the log's size
            # (drawn in order from the one stream: deterministic for a seed).
            k = int(X[C.X_K])
            left = r.noise_meas.shape[0] - k
            if left < rows:
                m2, t2 = r.noise(rows)
                if r.noisy:
                    m2 = np.concatenate([r.noise_meas[k:], m2])
                    t2 = np.concatenate([r.noise_tau[k:], t2])
                r.noise_meas, r.noise_tau = m2, t2
                X[C.X_K] = 0.0
        for name, used, room in (("Ev", X[C.X_NEV], 8), ("Im", X[C.X_NIMP], 2)):
            table = r.__dict__[name]
            if used + room > table.shape[0]:  # below its budget (above): doubled, the last time to it
                grow = min(table.shape[0], r.record_rows[name] - table.shape[0])
                setattr(r, name, np.concatenate([table, np.zeros((grow, table.shape[1]))]))
        made = r._made
        for k in ("Lg", "Ev", "Im"):
            if k in made:  # grown from this run's own: the new array is its own too
                made[k] = r.__dict__[k]
        return True

    def _decimate(self, final: bool) -> None:
        """Keep every ``stride``-th sample of the log: rows ``[0, kept)`` are samples 0,
        stride, 2 stride ... ; rows ``[kept, X_NLOG)`` the samples logged since, from
        ``first_raw`` on. Those are thinned to the stride, and while the kept rows fill more
        than half the budget the stride doubles (every other kept row dropped). ``final``:
        the run has ended; its last row (the final state) is kept whatever its index."""
        r = self
        X = r.X
        Lg = r.Lg
        end = int(X[C.X_NLOG])
        s, kept, g0 = r.stride, r.kept, r.first_raw
        raw = Lg[kept:end]
        sel = raw[(-g0) % s :: s]
        last_kept = (g0 + raw.shape[0] - 1) % s == 0
        Lg[kept : kept + sel.shape[0]] = sel  # kept <= first selected row: a forward copy
        kept += sel.shape[0]
        r.first_raw = g0 + raw.shape[0]
        if final:
            if raw.shape[0] and not last_kept:
                Lg[kept] = raw[-1]
                kept += 1
        else:
            while kept > Lg.shape[0] // 2:
                half = (kept + 1) // 2
                Lg[:half] = Lg[0:kept:2].copy()
                kept, s = half, 2 * s
        r.stride, r.kept = s, kept
        X[C.X_NLOG] = float(kept)
        r.settings["log_stride"] = s

    def metrics(self) -> dict:
        """:meth:`Result.metrics` of the run's :meth:`finish`, read from the buffers without
        building the Result (its ~12 arrays, events and impacts): what a sweep's row needs.

        The same functions (:mod:`.result`) on the Result's columns split from the log into
        this thread's reused arrays (the Result's values and layout), so the same numbers,
        bit for bit.
        """
        r = self
        X = r.X
        rows = r.Lg[: int(X[C.X_NLOG])]
        # The Result's columns, split from the log as finish splits them, into this thread's
        # reused arrays (fresh ones would cost a page fault per 4 kB; numpy's copies of the
        # log's strided column blocks ~50 us each): the same values in the same contiguous
        # layout (dtheta's product with the joint map goes through BLAS: the same bits).
        cols = _split(rows, r.n, r.n_in, _scratch(rows, r.n, r.n_in))
        t, foot, dtheta, tau, error = cols[0], cols[3], cols[6], cols[7], cols[10]
        imp = r.Im[: int(X[C.X_NIMP])]
        # An impact row's time, new stance foot x and admissibility: Impact.time, .foot[0] and
        # .admissible as _result reads them (columns 0, 3 and 9 of _core's impact rows).
        last = (float(imp[-1, _IMP_TIME]), imp[-1, _IMP_FOOT_X]) if imp.shape[0] else (None, None)
        model = r.model
        out = _metrics.metrics(
            Status(int(X[C.X_STATUS])), t, error, tau, dtheta, foot, r.eng.layouts[0].R,
            _actuated(model), model.total_mass, model.gravity, imp.shape[0], *last,
            all(bool(a) for a in imp[:, _IMP_ADMISSIBLE]),
        )  # fmt: skip
        if r.detail:
            out["error"] = r.detail
        return out

    def finish(self, wall_time: float | None = None) -> Result:
        """The :class:`Result` read from the buffers (``wall_time`` default: since prepare)."""
        r = self
        wall = time.perf_counter() - r.wall0 if wall_time is None else wall_time
        # The Result's series, events and impacts are read from this run's own tables when first
        # accessed (D62), on the C core (its bl_log_block); from a batch's workspace (which the next
        # chunk overwrites) or after numba's loop, at once.
        deferred = r.ran_c and r._owns_tables()
        res = _result(r.model, r.X, r.Lg, r.Ev, r.Im, r.n, r.n_in, r.names, r.eng, wall, r.settings, r.detail,
                      deferred)  # fmt: skip
        r.lent = r.lent or deferred
        return res


def prepare(model, controller: AbstractController, *, initial=None, options=None, **kwargs) -> PreparedRun:
    """Validate the arguments of :func:`simulate` and pack its inputs and buffers.

    The first half of :func:`simulate` (which is ``prepare(...).advance()`` then
    ``.finish()``); :func:`bipedlab.sim.batch.simulate_batch` prepares many runs this way and
    advances them together. Same parameters as :func:`simulate` (the options as keywords
    and/or ``options=SimOptions(...)``); raises its ValueErrors.

    The options that depend neither on the plant's parameters nor on the run's initial state,
    controller or seed (terrain, periods, method, exchange, limits, noise amplitudes, the
    monitors' thresholds: :data:`bipedlab.sim.options.SHARED`) are validated and packed once
    per set of values (:class:`_Options`) and shared by the runs that repeat it exactly (a
    sweep's chunk): a set with any other value, or a value not of a plain type, is validated
    afresh, so a bad option gets its ValueError in every run that has it.
    """
    return _prepare(model, controller, initial, options, kwargs, "prepare")


#: Places of the run's own options in :func:`~.options.resolve`'s list.
_VALID_NAMES = ("seed", "max_wall_time", "python_loop", "max_log_bytes")
_SEED, _MAX_WALL, _PY_LOOP, _LOG_BYTES = (_opts.INDEX[k] for k in _VALID_NAMES)
_OWN_INDEX = tuple((k, _opts.INDEX[k]) for k in _opts.OWN)
_CHECK_SEED, _CHECK_WALL, _CHECK_LOG_BYTES = (
    _opts.BY_NAME[k].check for k in ("seed", "max_wall_time", "max_log_bytes")
)


def _prepare(model, controller, initial, options, kwargs: dict, where: str) -> PreparedRun:
    wall0 = time.perf_counter()
    values = _opts.resolve(options, kwargs, where)
    # The run's own options, their validators called only for a value given (a sweep's run
    # pays ~0.5 us per call): None is each one's default.
    seed, log_bytes, max_wall_time = values[_SEED], values[_LOG_BYTES], values[_MAX_WALL]
    if seed is not None:
        seed = _CHECK_SEED(seed, model)
    log_bytes = MAX_LOG_BYTES if log_bytes is None else _CHECK_LOG_BYTES(log_bytes, model)
    if max_wall_time is not None:
        max_wall_time = _CHECK_WALL(max_wall_time, model)
    python_loop = values[_PY_LOOP]
    # The run's own options in Result.settings, each as declared (the shared ones: _Options);
    # a set of plain values (and their validated forms) made once and merged into each Result's.
    given = tuple(values[i] for _, i in _OWN_INDEX)
    valid = (seed, max_wall_time, python_loop, log_bytes)
    types = tuple(map(type, given + valid))  # 1, 1.0 and True are equal keys, not equal records
    own_key = (given, valid, types) if _PLAIN.issuperset(types) else None
    own = _OWN.get(own_key) if own_key is not None else None
    if own is None:
        own = _opts.settings(_opts.OWN, dict(zip(_opts.OWN, given, strict=True)),
                             dict(zip(_VALID_NAMES, valid, strict=True)), model)  # fmt: skip
        if own_key is not None:
            if len(_OWN) >= _OPTIONS_KEPT:
                _OWN.clear()
            _OWN[own_key] = own
    if not isinstance(controller, AbstractController):
        raise ValueError(f"controller must be an AbstractController, got {type(controller).__name__}")
    eng, n, n_in, leg_length, _ = _facts(model)
    if controller.n_inputs != n_in:
        raise ValueError(f"controller drives {controller.n_inputs} joints, model {model.name!r} has {n_in}")
    init = _initial(model, initial, n)
    values = _opts.shared(values)
    key = _options_key(n, n_in, leg_length, values)
    opts = None if key is None else _OPTIONS.get(key)
    if opts is None:
        # Validated in the declaration's order, the initial state's position before the late
        # options as always: a run with several bad inputs reports the same one, shared or not.
        opts = _Options.validate(model, eng, init, values)
        fx, fy = opts.foot
        if key is not None:
            if len(_OPTIONS) >= _OPTIONS_KEPT:
                _OPTIONS.clear()
            _OPTIONS[key] = opts
    else:
        fx, fy = _check_position(eng, init, opts.terrain, opts.ex_mode, opts.T)
    steps = opts.steps
    O = opts.O.copy()
    # The accelerometer costs one more dynamics evaluation per sample: only for controllers
    # that read Measurement.ddtheta.
    O[C.O_ACCEL] = 1.0 if getattr(controller, "needs_acceleration", False) else 0.0

    X = opts.X.copy()  # the state's constant entries (_Options.validate), then the run's own
    X[C.X_STANCE] = init.stance
    X[C.X_FX], X[C.X_FY] = fx, fy
    X[C.X_STATE : C.X_STATE + n] = init.theta
    X[C.X_STATE + n : C.X_STATE + 2 * n] = init.dtheta

    Ps, RL = _plant_arrays(eng)

    _reset(controller, {"n_links": n, "n_inputs": n_in})
    compiled = None if python_loop else controller.compiled()
    if compiled is None:
        kind = L.EXTERNAL
        cs = np.zeros(len(controller.internal_names))
        cp = np.zeros(1)
        rp = np.zeros(8)
    else:
        kind, cp, cs, rp = compiled
    n_cs = cs.shape[0]
    names = tuple(controller.internal_names)[:n_cs] if n_cs else ()

    width = C.log_width(n, n_in, n_cs)
    # The log's row budget (a power of two: the decimation halves it), and a first
    # allocation no larger (a fine period over a long duration asked for 6e10 rows).
    log_rows = 1 << max(8, (int(log_bytes) // (8 * width)).bit_length() - 1)
    capacity = min(opts.capacity, log_rows)
    impact_first = max(64, min(steps or 0, IMPACT_ROWS) + 4)
    noisy_meas, noisy_tau = opts.noisy_meas, opts.noisy_tau
    meas_sd, tau_amp = opts.meas_sd, opts.tau_amp
    # A generator only for a noisy run (a given seed is validated either way): seeding from
    # the OS's entropy when seed is None, and the generator, cost ~10-60 us per run.
    seq = np.random.SeedSequence(seed) if seed is not None or noisy_meas or noisy_tau else None
    rng = np.random.Generator(np.random.PCG64(seq)) if noisy_meas or noisy_tau else None

    def noise(count):
        # Drawn per block of samples, in order, from one stream: deterministic for a seed. A
        # noise-free run reads shared zeros (the loop never writes its noise).
        m = rng.standard_normal((count, 2 * n)) * meas_sd if noisy_meas else _zeros((count, 2 * n))
        tq = (rng.random((count, n_in)) * 2.0 - 1.0) * tau_amp if noisy_tau else _zeros((count, n_in))
        return m, tq

    # The event and impact tables' row budgets (RECORD_BUDGET_FACTOR x max_log_bytes each, never below
    # their first size).
    im_width, record_bytes = C.impact_width(n), _opts.RECORD_BUDGET_FACTOR * log_bytes
    record_rows = {"Ev": max(256, record_bytes // (8 * C.EV_WIDTH)),
                   "Im": max(impact_first, record_bytes // (8 * im_width))}  # fmt: skip
    shapes = {
        "Lg": (capacity, width),
        "Ev": (256, C.EV_WIDTH),
        "Im": (impact_first, im_width),
        "noise_meas": (capacity, 2 * n),
        "noise_tau": (capacity, n_in),
    }
    settings = {**opts.settings, **own, "controller": type(controller).__name__, "model": model.name}
    ext = np.zeros(4 * n_in)
    scratch = np.zeros(C.scratch_size(n, n_in))
    meas = np.zeros(L.M_THETA + 5 * n)
    return PreparedRun(
        model=model, controller=controller, eng=eng, n=n, n_in=n_in, names=names, Ps=Ps, T=opts.T.copy(),
        RL=RL, O=O, limit=opts.limit.copy(), X=X, shapes=shapes, kind=kind, cp=cp, cs=cs, rp=rp, ext=ext,
        meas=meas, scratch=scratch, noise=noise, noisy_meas=noisy_meas, noisy_tau=noisy_tau,
        settings=settings, wall0=wall0, max_wall_time=max_wall_time, log_rows=log_rows, log_bytes=log_bytes,
        record_rows=record_rows, stride=1, kept=0, first_raw=0, detail="", _made={}, lent=False, ran_c=False,
    )  # fmt: skip


def _reset(controller, info: dict) -> None:
    """``controller.reset(model_info=info)``, as documented (docs/guide/your-own-controller.md); a
    ``reset`` whose parameters cannot take it is a TypeError naming the signature expected, where
    Python's own said "got an unexpected keyword argument 'model_info'" (D169). A TypeError raised
    inside a ``reset`` that does take it is the controller's own, and goes up as it is."""
    try:
        controller.reset(model_info=info)
    except TypeError:
        import inspect

        try:
            inspect.signature(controller.reset).bind(model_info=info)
        except TypeError:
            raise TypeError(
                f"{type(controller).__name__}.reset must take the model's sizes as model_info: "
                f"def reset(self, model_info) (it is called as reset(model_info={info!r})), "
                f"got reset{inspect.signature(controller.reset)}"
            ) from None
        except ValueError:  # pragma: no cover - no signature to read (a builtin): its own error
            pass
        raise


#: The run's own options' Result.settings entries by (values given, validated), plain values only.
_OWN: dict = {}

#: Validated option sets by :func:`_options_key` (a few per process: one per set of values a
#: sweep's chunk repeats); cleared when full.
_OPTIONS: dict = {}
_OPTIONS_KEPT = 32
#: Option value types whose equality is their identity as an option (with a float's sign of
#: zero, which == ignores): the sets of such values are shared.
_PLAIN = frozenset((type(None), bool, int, float, str, TimedExchange))


#: id(terrain) -> (terrain, its key in :func:`_options_key`): the stairs of the latest runs.
_TERRAIN_KEYS: dict = {}


def _options_key(n: int, n_in: int, leg_length: float, values: tuple):
    """The key of an option set (the model's sizes and leg length, on which the defaults and
    shapes depend, each value's type, the values, the signs of zero floats), or None when a
    value is not plain (an array, a sequence, a user terrain): then it is not shared."""
    terrain, rest = values[0], values[1:]
    if terrain is None:
        tkey = None
    elif type(terrain) is Flat:
        tkey = (Flat, terrain.level, math.copysign(1.0, terrain.level))
    elif type(terrain) is Stairs or type(terrain) is Staircase:
        # every field (-0.0 apart from 0.0), as the settings hold it; a Staircase too (D107 (refusespeed):
        # a mixed plan simulates thousands of one-step runs on its staircase, each validated anew before:
        # ~0.8 ms of a ~4 ms step); its repr made once per terrain object (D117 (refusespeed2): ~30 us a
        # run for 100 stairs; a frozen record, and the entry holds it, so its id is not reused meanwhile)
        got = _TERRAIN_KEYS.get(id(terrain))
        if got is not None and got[0] is terrain:
            tkey = got[1]
        else:
            tkey = (type(terrain), repr(terrain))
            if len(_TERRAIN_KEYS) >= 64:
                _TERRAIN_KEYS.clear()
            _TERRAIN_KEYS[id(terrain)] = (terrain, tkey)
    else:
        return None
    types = tuple(map(type, rest))
    if not _PLAIN.issuperset(types):
        return None
    zeros = tuple(math.copysign(1.0, v) for v in rest if type(v) is float and v == 0.0)
    return (n, n_in, leg_length, tkey, types, rest, zeros)


class _Options:
    """The validated, packed options of :func:`prepare` shared by runs (see there): the
    terrain and its packed array ``T``, the options array ``O`` (but its accelerometer flag,
    the controller's), the torque limit and noise amplitudes, the log's capacity, the settings
    but the seed, controller and model; ``foot`` is the validating run's (x, y)."""

    def __init__(self, **fields):
        self.__dict__.update(fields)

    @classmethod
    def validate(cls, model, eng, init, values: tuple) -> _Options:
        """Validate the :data:`~.options.SHARED` options' ``values`` (in that order: each
        option's own check, then those relating options, the initial state's position, the
        ``late`` options) and pack ``O`` as declared (:func:`~.options.pack`)."""
        n = model.n_links
        v = _opts.validate_shared(values, model)
        _opts.check_together(v)
        raw = dict(zip(_opts.SHARED, values, strict=True))
        terrain, dt, h = v["terrain"], v["control_period"], v["substep"]
        t_end, steps = v["duration"], v["steps"]
        ex_mode = v["exchange"][0]
        # A writeable copy: numba types a read-only array (HeightFunction's table) apart, and
        # would compile the whole loop once more for it.
        T = np.array(terrain.packed(), dtype=float)
        limit, tau_amp, meas_sd = v["torque_limit"], v["torque_noise"], v["measurement_noise"]

        # Where the stance foot stands, and a check that the initial state is possible.
        foot = _check_position(eng, init, terrain, ex_mode)
        v.update(_opts.validate_shared(values, model, late=True))
        _opts.check_late(v)

        O = _opts.pack(v, n, C.O_SIZE)
        O.setflags(write=False)  # shared: prepare copies it
        # The state's entries that depend on the options alone (prepare copies them, then sets
        # the stance, the foot and the initial state): no accelerometer reading before the
        # first sample, the first step size, no episode open.
        X = np.zeros(C.X_STATE + 3 * n)
        X[C.X_STATE + 2 * n :] = np.nan
        X[C.X_HLAST] = h
        X[C.X_ACT_SLIP : C.X_ACT_SCUFF + 1] = -1.0
        X.setflags(write=False)

        capacity = int(min(t_end, 60.0) / dt) + 64 if math.isfinite(t_end) else 4096
        settings = _opts.settings(_opts.SHARED, raw, v, model)  # each as its option declares
        for a in (T, limit, tau_amp, meas_sd):
            a.setflags(write=False)  # shared: prepare copies T and the limit, the noise reads the rest
        return cls(
            terrain=terrain, T=T, h=h, t_end=t_end, steps=steps, ex_mode=ex_mode, O=O, X=X, limit=limit,
            tau_amp=tau_amp, meas_sd=meas_sd, noisy_meas=bool(meas_sd.any()),
            noisy_tau=bool(tau_amp.any()), capacity=capacity, settings=settings, foot=foot,
        )  # fmt: skip


def _check_position(eng, init: InitialState, terrain, ex_mode, T=None) -> tuple:
    """(x, y) of the stance foot, after a check that no point of the initial state is below
    the terrain (a ValueError naming the first, in the engine's point order).

    The points are the engine's (:meth:`Engine.points`' product) and the depths the same
    float operations per point as ever, but taken together: one terrain call for all (the
    terrains' own ``height`` is vectorised; a subclass's own ``height`` gets one point a call).
    ``T``: the terrain packed (a shared option set's, read-only), read in place of the packing
    that ``AbstractTerrain.height`` makes at each call: the same compiled height of the same
    array, so the same heights (D117 (refusespeed2): a mixed plan's one-step runs on its
    100-stair staircase packed it twice a run).
    """
    fx = check.finite("initial foot x", init.foot[0])
    # Flat ground's height is its level at every x (terrain_height's first case returns the
    # packed level, which height() gives back as this float): no compiled call per point.
    flat = type(terrain) is Flat
    # the packed heights: on the C core only (numba would compile its height once more for a read-only T)
    own = T is not None and type(terrain).height is AbstractTerrain.height and _ccore.use_c()
    if init.foot[1] is not None:
        fy = check.finite("initial foot y", init.foot[1])
    else:
        fy = terrain.level if flat else _ccore.terrain_height()(T, fx) if own else terrain.height(fx)
    lay = eng.layouts[init.stance]
    rows = _ground_rows(lay.point_names, ex_mode == C.EX_TIMED)
    xy, y_min = _ground_points(eng, lay, init.theta, init.stance, rows)
    if flat and fy + y_min - terrain.level >= -1e-9:
        # On flat ground the deepest point is the lowest: each depth is (fy + y) - level, rounded
        # twice, and rounding is monotone, so the least depth is the lowest y's, the same float
        # the vector below would hold there (D57). None below: nothing more to compute.
        return fx, fy
    x = fx + xy[:, 0]
    if flat:
        ground = terrain.level
    elif own:
        h = _ccore.terrain_height()
        ground = np.array([h(T, v) for v in x.tolist()])
    elif type(terrain).height is AbstractTerrain.height:
        ground = terrain.height(x)
    else:
        ground = np.array([terrain.height(v) for v in x])
    depth = fy + xy[:, 1] - ground
    below = np.flatnonzero(depth < -1e-9)
    if below.size:
        k = below[0]
        raise ValueError(
            f"initial state is impossible: the {lay.point_names[rows[k]]} is {-depth[k]:.4g} m below "
            f"the terrain (initial theta = {init.theta.tolist()})"
        )
    return fx, fy


#: The plant's packed arrays by engine (:func:`_plant_arrays`), weakly: a freed engine's go.
_PLANT_ARRAYS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _plant_arrays(eng) -> tuple:
    """``(Ps, RL)``: both stances' packed models stacked, and the relabelling (permutation,
    signs, shifts) as floats, made once per engine and shared read-only by its runs.

    An engine is its model's (a frozen description's cached property) and its packed arrays are
    read-only: a changed model is a new model with a new engine, so the identity is the key.
    Read-only also means the C core's address cache (``_ccore._readonly_address``) holds them.
    """
    hit = _PLANT_ARRAYS.get(eng)
    if hit is None:
        Ps = np.ascontiguousarray(np.stack([eng.packed(0), eng.packed(1)]))
        RL = np.concatenate([eng._relabel_perm.astype(float), eng._relabel_sign, eng._relabel_shift])
        Ps.setflags(write=False)
        RL.setflags(write=False)
        hit = _PLANT_ARRAYS[eng] = (Ps, RL)
    return hit


#: The initial state's points by (engine, stance, rows, angles' bytes): a sweep or benchmark
#: repeats one initial state; a few kept, cleared when full.
_POINTS: dict = {}
_POINTS_KEPT = 64


def _ground_points(eng, lay, theta: np.ndarray, stance: int, rows: np.ndarray) -> tuple:
    """The rows ``rows`` of the points of ``theta`` relative to the stance foot (read-only),
    and the least of their heights (``inf`` for none).

    Keyed on the angles' bytes (a validated float64 vector: the same bytes are the same angles,
    whatever array holds them) and the engine's identity, checked through a weak reference so a
    freed engine's entry is never taken for a new one at the same address."""
    key = (id(eng), stance, id(rows), theta.tobytes())
    hit = _POINTS.get(key)
    if hit is not None and hit[0]() is eng:
        return hit[1]
    xy = (lay.A @ eng._units(theta, stance))[rows]
    xy.setflags(write=False)
    if len(_POINTS) >= _POINTS_KEPT:
        _POINTS.clear()
    out = (xy, float(xy[:, 1].min()) if xy.shape[0] else math.inf)
    _POINTS[key] = (weakref.ref(eng), out)
    return out


_GROUND_ROWS: dict = {}


def _ground_rows(names: tuple, timed: bool) -> np.ndarray:
    """Rows of the points that must start above the terrain: all but the COMs and the stance
    foot (and the swing foot under a timed exchange, which scrapes the ground by design)."""
    rows = _GROUND_ROWS.get((names, timed))
    if rows is None:
        keep = [
            i
            for i, name in enumerate(names)
            if not (name.startswith("com") or name == "stance_foot" or (timed and name == "swing_foot"))
        ]
        rows = _GROUND_ROWS[(names, timed)] = np.array(keep, dtype=np.int64)
    return rows


def _result(model, X, Lg, Ev, Im, n, n_in, names, eng, wall_time, settings, detail="", deferred=False):
    """The run's :class:`Result`: its status and settings at once, its series, events and
    impacts (:data:`~.result.DEFERRED`) read from the tables by a :class:`_Tables` when first
    accessed (``deferred``), else all of them now."""
    src = _Tables(Lg[: int(X[C.X_NLOG])], n, n_in, Ev[: int(X[C.X_NEV])], Im[: int(X[C.X_NIMP])], model, eng)
    res = _new_result(Result)
    res.__dict__.update(
        status=_STATUS[code] if (code := int(X[C.X_STATUS])) in _STATUS else Status(code),
        internal_names=names, model_name=model.name, total_mass=model.total_mass, gravity=model.gravity,
        model=model, settings=settings, n_function_evaluations=int(X[C.X_NFEV]), wall_time=wall_time,
        detail=detail,
    )  # fmt: skip
    if deferred:
        res.__dict__[_SOURCE] = src
    else:
        res.__dict__.update(src.read_all())
    return res


_new_result = object.__new__


class _Tables:
    """What a deferred :class:`Result` reads its fields from (:data:`~.result.DEFERRED`): the run's
    log rows, event and impact rows (views of the run's own tables, which nothing writes after
    :meth:`PreparedRun.finish`), the model and engine. Each field is formed as the eager Result's
    was: a copy of its log columns (the same doubles as :func:`_split`'s), the records from one
    ``tolist`` of their rows."""

    __slots__ = ("rows", "n", "n_in", "ev", "im", "model", "eng", "left", "series_read", "frozen")

    def __init__(self, rows, n, n_in, ev, im, model, eng):
        self.rows, self.n, self.n_in, self.ev, self.im = rows, n, n_in, ev, im
        self.model, self.eng = model, eng
        self.left = len(_DEFERRED)
        self.series_read = False
        self.frozen = False  # every field formed from now on read-only (:func:`freeze_result`)

    def unformed_bytes(self, fields: dict) -> int:
        """The bytes of the array fields not formed yet (not in ``fields``, the Result's ``__dict__``):
        their shapes and dtypes as :meth:`_one` and :func:`_split` form them, without forming them."""
        m, width = self.rows.shape
        per_row = _ROW_BYTES.get((self.n, self.n_in, width))
        if per_row is None:
            per_row = {k: 8 * _block_of(k, self.n, self.n_in, width)[1] for k in _BLOCK_ORDER}
            per_row.update(t=8, stance=np.dtype(int).itemsize, step=np.dtype(int).itemsize)
            _ROW_BYTES[(self.n, self.n_in, width)] = per_row
        size = 0
        for k, b in per_row.items():
            if k not in fields:
                size += m * b
        if "joint_map" not in fields:
            size += self.eng.layouts[0].R.nbytes
        if "actuated" not in fields:
            size += _facts(self.model)[4].nbytes
        return size  # events, impacts: records, no array fields

    def _block(self, first: int, count: int) -> np.ndarray:
        rows = self.rows
        out = np.empty((rows.shape[0], count))
        if not count:
            return out
        # One pass over the rows in C (numpy's strided copy of a block: ~3x slower). The rows are a
        # prefix of the run's own C-contiguous log, out a fresh array: their addresses need no check.
        addr = _ccore._addr
        _ccore._lib.bl_log_block(addr(rows), rows.shape[1], rows.shape[0], first, count, addr(out))
        return out

    def read(self, name: str, fields: dict):
        """The field ``name`` of the Result, set in its ``fields`` (its ``__dict__``): a series alone
        if it is the first series read (a walk whose angles alone are read copies them alone), the
        series not read yet in one sweep over the rows (:func:`_split`) if another was (a reader
        of several pays what the eager Result paid, not one pass per series)."""
        if name in _SERIES_SET:
            if self.series_read:
                for k, v in self._series().items():
                    if k not in fields:
                        fields[k] = _read_only(v) if self.frozen else v
                        self.left -= 1
                return fields[name]
            self.series_read = True
        value = fields[name] = _read_only(self._one(name)) if self.frozen else self._one(name)
        self.left -= 1
        return value

    def _one(self, name: str):
        rows = self.rows
        block = _block_of(name, self.n, self.n_in, rows.shape[1])
        if block is not None:
            return self._block(*block)
        if name == "t":
            return rows[:, C.C_T].copy()
        if name in ("stance", "step"):
            return rows[:, C.C_STANCE if name == "stance" else C.C_STEP].astype(int)  # int() truncates too
        if name == "events":
            return _events(self.ev)
        if name == "impacts":
            return _impacts(self.im, self.n)
        if name == "joint_map":
            return self.eng.layouts[0].R.copy()
        if name == "actuated":
            return _actuated(self.model)
        raise AssertionError(name)  # pragma: no cover - DEFERRED's names only

    def _series(self) -> dict:
        """Every series, split in one sweep over the rows (:func:`_split`)."""
        rows, n, n_in = self.rows, self.n, self.n_in
        n_cs = rows.shape[1] - C.log_width(n, n_in, 0)
        return dict(zip(_SERIES, _split(rows, n, n_in, _columns(rows.shape[0], n, n_in, n_cs)), strict=True))

    def read_all(self) -> dict:
        """Every deferred field, the series split in one sweep over the rows (:func:`_split`)."""
        out = self._series()
        out.update(events=_events(self.ev), impacts=_impacts(self.im, self.n),
                   joint_map=self.eng.layouts[0].R.copy(), actuated=_actuated(self.model))  # fmt: skip
        return out


def _read_only(value):
    """``value`` (a field of a Result) with its arrays read-only: an array, or the arrays of each
    record of a tuple (the impacts'); returned."""
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif type(value) is tuple:
        for rec in value:
            for v in rec.__dict__.values():
                if isinstance(v, np.ndarray):
                    v.flags.writeable = False
    return value


def freeze_result(result: Result) -> int:
    """Make every array of ``result`` read-only (its fields' and its impacts'), those formed already
    now and, for a deferred Result (:data:`~.result.DEFERRED`), those not formed yet as they are
    formed (none is formed here); returns the bytes its array fields hold or will hold, the sum of
    their ``nbytes``. For a cache that hands one result to many readers (``gaits._mixed_budget``'s
    memo, D97): reading every field to freeze it cost ~0.2 ms a one-step run (D117 (refusespeed2)).
    """
    d = result.__dict__
    size = 0
    for name in _RESULT_FIELDS:
        v = d.get(name, _MISSING)
        if type(v) is np.ndarray:
            v.flags.writeable = False
            size += v.nbytes
        elif name == "impacts" and v is not _MISSING:
            _read_only(v)
    src = d.get(_SOURCE)
    if src is not None:
        src.frozen = True
        size += src.unformed_bytes(d)
        # its rows copied out of the run's log (whose capacity is thousands of rows): a kept result
        # holds about the bytes counted, and the run's buffers go now, as they went when every field
        # was formed here
        src.rows, src.ev, src.im = src.rows.copy(), src.ev.copy(), src.im.copy()
    return size


_MISSING = object()
_RESULT_FIELDS = tuple(f.name for f in dataclasses.fields(Result))
#: (n, n_in, log width) -> the bytes per log row of each deferred series (:meth:`_Tables.unformed_bytes`).
_ROW_BYTES: dict = {}

#: The Result's series in :func:`_columns`' order.
_SERIES = ("t", "stance", "step", "foot", "reaction", "theta", "dtheta", "tau", "reference", "reference_rate",
           "error", "internal")  # fmt: skip
_SERIES_SET = frozenset(_SERIES)
#: The series that are blocks of log columns, in the log's order (:func:`_core.log_width`).
_BLOCK_ORDER = (
    "foot", "reaction", "theta", "dtheta", "tau", "reference", "reference_rate", "error", "internal",
)  # fmt: skip


def _block_of(name: str, n: int, n_in: int, width: int):
    """(first column, count) of the series ``name`` in a log row of ``width`` columns (the layout
    :func:`~._core.split_log` reads), None for a series that is not a block."""
    if name not in _BLOCK_ORDER:
        return None
    sizes = (2, 2, n, n, n_in, n_in, n_in, n_in, width - C.log_width(n, n_in, 0))
    first = C.C_FX
    for k, size in zip(_BLOCK_ORDER, sizes, strict=True):
        if k == name:
            return first, size
        first += size
    raise AssertionError(name)  # pragma: no cover


def _events(ev) -> tuple:
    """The event records of the event rows: read from one ``tolist`` (Python floats, the same
    doubles), made without their frozen ``__init__``'s per-field ``object.__setattr__``."""
    kinds = EventKind._value2member_map_
    return tuple(_event((r[0], kinds[int(r[1])], int(r[2]), r[3], r[4])) for r in ev.tolist())


def _impacts(rows, n: int) -> tuple:
    """The impact records of the impact rows, each one's arrays views into one private copy of
    its rows (~5 us an impact)."""
    im = rows.copy()
    b = C.IMP_FIXED
    return tuple(
        _impact((
            r[_IMP_TIME], int(r[1]), int(r[2]), v[_IMP_FOOT_X : _IMP_FOOT_X + 2], r[5], r[6], r[7],
            bool(r[8]), bool(r[_IMP_ADMISSIBLE]), v[10:13], v[13:15], v[15:17], v[b : b + n],
            v[b + n : b + 2 * n], v[b + 2 * n : b + 3 * n],
        ))  # fmt: skip
        for r, v in zip(im.tolist(), im)  # noqa: B905 - the same rows
    )


def _record(cls):
    """A maker of ``cls`` (a frozen dataclass without ``__post_init__`` or slots) from its
    fields' values in declaration order, bypassing ``__init__``: the same object, its fields
    set in its ``__dict__`` as ``__init__``'s ``object.__setattr__`` calls would."""
    names = tuple(f.name for f in dataclasses.fields(cls))
    if hasattr(cls, "__post_init__") or hasattr(cls, "__slots__"):  # pragma: no cover - a guard
        raise TypeError(f"{cls.__name__} needs its __init__")
    new = object.__new__

    def make(values: tuple):
        obj = new(cls)
        obj.__dict__.update(zip(names, values, strict=True))
        return obj

    return make


_event, _impact, _initial_state = _record(Event), _record(Impact), _record(InitialState)


def _actuated(model) -> np.ndarray:
    """Indices of the actuated joints in q (Result.actuated): a fresh copy of the model's, formed
    once per model with its other facts (:func:`_facts`; ~15 us a run in the loop's wake, D57)."""
    return _facts(model)[4].copy()


#: (engine, n_links, n_inputs, leg_length, actuated joints) by model identity (:func:`_facts`),
#: checked through a weak reference (a freed model's id may come back for another); a few kept.
_FACTS: dict = {}


def _facts(model) -> tuple:
    """``(model.engine, model.n_links, model.n_inputs, model.leg_length, actuated)``, formed once per
    model (a frozen description: sums over its joints and segments that do not change; ~10 us a run
    in the loop's wake, D62). By identity, not by the model's hash, which hashes every field."""
    hit = _FACTS.get(id(model))
    if hit is not None and hit[0]() is model:
        return hit[1]
    # Not a model (a catalogue name): said here, where a model is first read, not as the
    # AttributeError of its joints (D169); a TypeError, as the controllers say it.
    check.model_like("model", model)
    act = np.array([j for j, jt in enumerate(model.joints) if jt.actuated], dtype=int)
    out = (model.engine, model.n_links, model.n_inputs, model.leg_length, act)
    if len(_FACTS) >= 64:
        _FACTS.clear()
    _FACTS[id(model)] = (weakref.ref(model), out)
    return out


#: A status code's member without the Enum call (~5 us in the loop's wake); Status() for any other.
_STATUS = dict(Status._value2member_map_)

#: Columns of an impact row (_core._impact) that the metrics read.
_IMP_TIME, _IMP_FOOT_X, _IMP_ADMISSIBLE = 0, 3, 9

_ZEROS: dict = {}


def _zeros(shape: tuple) -> np.ndarray:
    """A zero array of ``shape`` shared by every noise-free run (~0.5 MB for W1's 4096 rows,
    whose pages a fresh array faults in one by one as the loop reads it). Writeable (numba
    would compile the loop again for a read-only array), but never written: the loop only
    reads the noise, and a run that needs more rows concatenates a new array."""
    z = _ZEROS.get(shape)
    if z is None:
        if len(_ZEROS) >= 16:
            _ZEROS.clear()
        z = _ZEROS[shape] = np.zeros(shape)
    return z


def _columns(m: int, n: int, n_in: int, n_cs: int) -> tuple:
    """Fresh arrays for the Result's ``m`` rows: t, stance, step, foot, reaction, theta,
    dtheta, tau, reference, reference rate, error, internal."""
    return (
        np.empty(m), np.empty(m, dtype=int), np.empty(m, dtype=int), np.empty((m, 2)), np.empty((m, 2)),
        np.empty((m, n)), np.empty((m, n)), *(np.empty((m, n_in)) for _ in range(4)), np.empty((m, n_cs)),
    )  # fmt: skip


def _split(rows, n, n_in, out: tuple) -> tuple:
    """The log rows' columns into ``out`` (:func:`_columns`' arrays, at least ``rows`` long),
    in one compiled sweep (:func:`~._core.split_log`); returns their first ``len(rows)`` rows."""
    m = rows.shape[0]
    out = tuple(a[:m] for a in out)
    if _ccore.use_c() and out[1].dtype == np.int64:
        _ccore.split_log(rows, n, n_in, *out)
    else:
        C.split_log(rows, n, n_in, *out)
    return out


_SCRATCH = threading.local()


def _scratch(rows, n: int, n_in: int) -> tuple:
    """This thread's reused :func:`_columns` arrays for ``rows`` (grown as needed): for
    results that do not outlive the call (:meth:`PreparedRun.metrics`)."""
    key = (n, n_in, rows.shape[1] - C.log_width(n, n_in, 0))
    cache = _SCRATCH.__dict__.setdefault("columns", {})
    arrays = cache.get(key)
    if arrays is None or arrays[0].shape[0] < rows.shape[0]:
        arrays = cache[key] = _columns(max(rows.shape[0], 4096), *key)
    return arrays


# The options' signature and documentation, from their one declaration (bipedlab.sim.options).
simulate.__doc__ = simulate.__doc__.replace("<options>", _opts.parameters_doc())
simulate.__signature__ = _opts.signature(simulate)
prepare.__signature__ = _opts.signature(prepare)
