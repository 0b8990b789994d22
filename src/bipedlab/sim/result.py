"""What a simulation returns: time series, events, impacts, a status, metrics, export."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from . import _core as C


class Status(enum.IntEnum):
    """How a run ended. ``Status.X.message`` says what happened and what to try.

    ``TIMEOUT``, ``CONTROLLER_ERROR``, ``INTERRUPTED`` and ``RECORDS_FULL`` are set by the Python driver
    (:meth:`bipedlab.sim.simulate.PreparedRun.advance`), the others by the compiled loop. An
    ``INTERRUPTED`` Result is the one a Ctrl-C's :class:`~bipedlab.sim.SimulationInterrupted`
    carries (``err.result``): every sample up to the last one logged before the Ctrl-C.
    """

    RUNNING = C.RUNNING
    COMPLETED_STEPS = C.DONE_STEPS
    COMPLETED_DURATION = C.DONE_DURATION
    FELL = C.FELL
    SLIPPED = C.SLIPPED
    LIFTOFF = C.LIFTOFF
    NONFINITE = C.NONFINITE
    SINGULAR = C.SINGULAR
    ZENO = C.ZENO
    STALLED = C.STALLED
    INADMISSIBLE_IMPACT = C.INADMISSIBLE
    TRIPPED = C.TRIPPED
    COLLISION = C.COLLISION
    TIMEOUT = C.TIMEOUT
    CONTROLLER_ERROR = C.CONTROLLER_ERROR
    INTERRUPTED = C.INTERRUPTED
    RECORDS_FULL = C.RECORDS_FULL

    @property
    def success(self) -> bool:
        """Whether the run ended as asked (the steps or the duration reached)."""
        return self in (Status.COMPLETED_STEPS, Status.COMPLETED_DURATION)

    @property
    def message(self) -> str:
        """What the status means and, for a failure, how to fix it."""
        return _MESSAGES[self]


_MESSAGES = {
    Status.RUNNING: "The run has not finished.",
    Status.COMPLETED_STEPS: "Completed the requested number of steps.",
    Status.COMPLETED_DURATION: "Reached the requested duration.",
    Status.FELL: "The robot fell: the hip came below `fall_hip_height` or the torso leaned past "
    "`fall_torso_angle`. Check the gait's initial state and the controller's gains.",
    Status.SLIPPED: "The stance foot would slip: the ground reaction left the friction cone "
    "(Chevallereau eq. (13)). Raise `mu`, slow the gait, or pass contact='record' to continue.",
    Status.LIFTOFF: "The stance foot would lift off: the vertical ground reaction became "
    "non-positive. Reduce vertical accelerations, or pass contact='record' to continue.",
    Status.NONFINITE: "The state or the torques became non-finite (NaN or inf). Check the "
    "controller output; lower the control gains or the substep if the integration diverged.",
    Status.SINGULAR: "The mass matrix (or the impact map) became singular. Check the model's "
    "parameters and the state.",
    Status.ZENO: "Support exchanges came faster and faster (Zeno behaviour): the gait is not "
    "walking. Check the touchdown posture and the initial velocities.",
    Status.STALLED: "No step was completed within `max_step_time`: the robot stopped walking.",
    Status.INADMISSIBLE_IMPACT: "An impact was not admissible (Chevallereau eq. (20)): the impulse "
    "pointed down or out of the friction cone, or the trailing foot did not lift off. Pass "
    "contact='record' to continue and inspect `result.impacts`.",
    Status.TRIPPED: "The swing foot ran into a stair riser. Raise the foot clearance of the gait.",
    Status.COLLISION: "A point other than the feet (a knee, the hip, the torso) went below the "
    "terrain. Pass contact='record' to continue.",
    Status.TIMEOUT: "The run exceeded `max_wall_time` (the samples up to then are kept).",
    Status.CONTROLLER_ERROR: "The controller raised or returned torques that are not numbers of the "
    "right shape; the Result holds the run up to its last good sample (`result.detail` says when "
    "and what).",
    Status.INTERRUPTED: "The run was interrupted (Ctrl-C, SIGINT) before its end; the Result holds every "
    "sample logged up to then (`result.detail` says when), as an uninterrupted run has them.",
    Status.RECORDS_FULL: "The run's impacts or events filled their memory budget (four times "
    "`max_log_bytes` for each table) before its end; the Result holds every sample and record up to then "
    "(`result.detail` says when). Pass a larger `max_log_bytes`, or run shorter stretches.",
}


class EventKind(enum.IntEnum):
    TOUCHDOWN = C.EV_TOUCHDOWN
    EXCHANGE = C.EV_EXCHANGE
    SLIP = C.EV_SLIP
    LIFTOFF = C.EV_LIFTOFF
    PENETRATION = C.EV_PENETRATION
    SCUFF = C.EV_SCUFF
    INADMISSIBLE_IMPACT = C.EV_INADMISSIBLE
    FALL = C.EV_FALL
    TRIP = C.EV_TRIP
    NONFINITE = C.EV_NONFINITE
    SINGULAR = C.EV_SINGULAR
    ZENO = C.EV_ZENO
    STALL = C.EV_STALL


@dataclass(frozen=True)
class Event:
    """One event: its kind, when it started and ended, the step, and its value.

    ``value``: touchdown/exchange, the step length (m); slip, the worst friction margin (N);
    lift-off, the worst vertical reaction (N); penetration and scuff, the deepest point (m);
    inadmissible impact, the worst margin of Chevallereau eq. (20); fall, the hip height (m)
    or the torso angle (rad).
    """

    time: float
    kind: EventKind
    step: int
    value: float
    end_time: float


@dataclass(frozen=True)
class Impact:
    """One support exchange (Tzafestas §2.4, Chevallereau §II.B.4)."""

    time: float
    step: int
    stance_before: int
    foot: np.ndarray  # world position of the new stance foot
    step_length: float
    step_height: float
    step_duration: float
    timed: bool
    admissible: bool
    margins: np.ndarray  # [Ix + mu Iy, -Ix + mu Iy, trailing-foot vertical velocity]
    impulse: np.ndarray
    trailing_foot_velocity: np.ndarray
    theta: np.ndarray
    dtheta_minus: np.ndarray
    dtheta_plus: np.ndarray  # same labelling as dtheta_minus (before relabelling)


@dataclass(frozen=True)
class Result:
    """The outcome of :func:`bipedlab.simulate`.

    Time series are sampled at every control sample (and at each impact), in the stance
    labelling of the step they belong to (``stance``, ``step`` columns tell which).

    ``settings`` records how the run was made: every option of :func:`bipedlab.simulate`, each
    as its declaration in :data:`bipedlab.sim.options.OPTIONS` records it (its ``record``: the
    validated value, the value given, or a plain form such as the terrain's repr), then
    ``controller`` (the class name) and ``model`` (the plant's name), and ``log_stride`` when
    the log was decimated.
    """

    status: Status
    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    tau: np.ndarray
    reference: np.ndarray
    reference_rate: np.ndarray
    error: np.ndarray
    internal: np.ndarray
    internal_names: tuple
    stance: np.ndarray
    step: np.ndarray
    foot: np.ndarray
    reaction: np.ndarray
    events: tuple
    impacts: tuple
    model_name: str
    total_mass: float
    gravity: float
    model: object = field(default=None, repr=False, compare=False)  # the plant
    joint_map: np.ndarray = None  # q = joint_map @ theta
    actuated: np.ndarray = None  # indices of the actuated joints in q
    settings: dict = field(default_factory=dict)
    n_function_evaluations: int = 0
    wall_time: float = 0.0
    #: What went wrong, in this run's words (the controller's exception and the sample time of
    #: a CONTROLLER_ERROR, the simulated time and step of a TIMEOUT or INTERRUPTED run, the table,
    #: its rows and the time and step of a RECORDS_FULL run); empty otherwise.
    detail: str = ""

    # -- summaries ---------------------------------------------------------------------
    @property
    def message(self) -> str:
        """The status's message (what happened and, for a failure, how to fix it), preceded
        by this run's :attr:`detail` when it has one."""
        return f"{self.detail} {self.status.message}" if self.detail else self.status.message

    @property
    def success(self) -> bool:
        """Whether the run ended as asked: :attr:`Status.success` of its status."""
        return self.status.success

    @property
    def n_steps(self) -> int:
        """Number of completed steps (support exchanges)."""
        return len(self.impacts)

    @property
    def duration(self) -> float:
        """Simulated time from the first to the last sample (s)."""
        return duration(self.t)

    def swing_foot_offsets(self) -> np.ndarray:
        """(samples, 2): the swing foot relative to the stance foot at every logged sample, in m
        (Tzafestas et al. 1996, eq. (1): each stance's layout applied to the logged angles, all
        samples of a stance at once; ``Engine.swing_foot`` is one state's)."""
        eng = self.model.engine
        th = np.asarray(self.theta)
        stance = np.asarray(self.stance)
        rel = np.zeros((len(th), 2))
        for leg in (0, 1):
            rows = stance == leg
            if rows.any():
                lay = eng.layout(leg)
                row, fr = lay.row("swing_foot"), lay.frames
                rel[rows, 0] = np.sin(th[rows]) @ (row * fr[:, 0])
                rel[rows, 1] = np.cos(th[rows]) @ (row * fr[:, 1])
        return rel

    def events_of(self, kind) -> list:
        """The events of one kind (an :class:`EventKind` or its name), in time order."""
        if isinstance(kind, str):
            try:
                kind = EventKind[kind.upper()]
            except KeyError:
                raise ValueError(
                    f"unknown event kind {kind!r}; known: {', '.join(k.name for k in EventKind)}"
                ) from None
        kind = EventKind(kind)
        return [e for e in self.events if e.kind == kind]

    def average_tracking_error(self, t_min: float | None = None, t_max: float | None = None) -> float:
        """Time average of |e_1| + ... + |e_m| over the actuated joints (Tzafestas §4.2, Fig. 24).

        The average is the integral (trapezoidal, over the sample times) divided by the span.
        A window (``t_min``, ``t_max``, s) must be finite numbers, ``t_min`` <= ``t_max``, holding a
        control sample of the run; else a ValueError naming them (it was NaN without a word, D169).
        """
        if t_min is not None or t_max is not None:
            # The final row carries no control sample (its error NaN): a window of it alone was NaN too.
            _window(self.t[np.isfinite(self.error).all(axis=1)], t_min, t_max)
        return average_tracking_error(self.t, self.error, t_min, t_max)

    def mean_speed(self) -> float:
        """Forward distance of the stance foot over the time to the last impact (m/s)."""
        return mean_speed(self.t, self.foot, *self._last_impact())

    def peak_torque(self) -> float:
        """Largest |tau_j| over the run (N m)."""
        return peak_torque(self.tau)

    def cost_of_transport(self) -> float:
        """Mechanical cost of transport: integral of sum |tau_j dq_j| dt over m g distance."""
        return cost_of_transport(
            self.t, self.dtheta, self.tau, self.foot, self.joint_map, self.actuated, self.total_mass,
            self.gravity, *self._last_impact(),
        )  # fmt: skip

    def all_impacts_admissible(self) -> bool:
        """Whether every impact was admissible: impulse upward in the friction cone, trailing foot lifting
        off (Chevallereau et al. 2004, eq. (20), (23)).
        """
        return all(i.admissible for i in self.impacts)

    def metrics(self) -> dict:
        """The run's summary numbers by name (status, steps, duration, errors, speed, torque, cost of
        transport), as a sweep's row holds them (and ``error``, the :attr:`detail`, when the run has
        one).
        """
        out = metrics(
            self.status, self.t, self.error, self.tau, self.dtheta, self.foot, self.joint_map, self.actuated,
            self.total_mass, self.gravity, len(self.impacts), *self._last_impact(),
            self.all_impacts_admissible(),
        )  # fmt: skip
        if self.detail:
            out["error"] = self.detail
        return out

    def _last_impact(self) -> tuple:
        """(time, new stance foot x) of the last impact, (None, None) without impacts."""
        if not self.impacts:
            return None, None
        last = self.impacts[-1]
        return last.time, last.foot[0]

    # -- export --------------------------------------------------------------------------
    def arrays(self) -> dict:
        """Every time series and the impact table as plain arrays (names -> ndarray)."""
        out = {
            "t": self.t,
            "theta": self.theta,
            "dtheta": self.dtheta,
            "tau": self.tau,
            "reference": self.reference,
            "reference_rate": self.reference_rate,
            "error": self.error,
            "internal": self.internal,
            "stance": self.stance,
            "step": self.step,
            "foot": self.foot,
            "reaction": self.reaction,
        }
        if self.impacts:
            out["impact_time"] = np.array([i.time for i in self.impacts])
            out["impact_step_length"] = np.array([i.step_length for i in self.impacts])
            out["impact_duration"] = np.array([i.step_duration for i in self.impacts])
            out["impact_admissible"] = np.array([i.admissible for i in self.impacts])
            out["impact_impulse"] = np.array([i.impulse for i in self.impacts])
            out["impact_dtheta_minus"] = np.array([i.dtheta_minus for i in self.impacts])
            out["impact_dtheta_plus"] = np.array([i.dtheta_plus for i in self.impacts])
            # The rest of each record, so that Result.from_npz makes the impacts again (D169).
            out["impact_step"] = np.array([i.step for i in self.impacts])
            out["impact_stance_before"] = np.array([i.stance_before for i in self.impacts])
            out["impact_foot"] = np.array([i.foot for i in self.impacts])
            out["impact_step_height"] = np.array([i.step_height for i in self.impacts])
            out["impact_timed"] = np.array([i.timed for i in self.impacts])
            out["impact_margins"] = np.array([i.margins for i in self.impacts])
            out["impact_trailing_foot_velocity"] = np.array([i.trailing_foot_velocity for i in self.impacts])
            out["impact_theta"] = np.array([i.theta for i in self.impacts])
        if self.events:
            out["event_time"] = np.array([e.time for e in self.events])
            out["event_kind"] = np.array([int(e.kind) for e in self.events])
            out["event_value"] = np.array([e.value for e in self.events])
            out["event_step"] = np.array([e.step for e in self.events])
            out["event_end_time"] = np.array([e.end_time for e in self.events])
        return out

    def to_npz(self, path) -> None:
        """Write every array, the status and the settings to an .npz file (no pickle), its folder
        made if missing, or to an open binary file (``io.BytesIO()``); :meth:`from_npz` reads it back."""
        from . import _npz

        _npz.write(self, _output_file(path, "to_npz path"))

    @classmethod
    def from_npz(cls, path, model=None) -> Result:
        """The Result that :meth:`to_npz` wrote to ``path``: every array, event and impact, the
        status, detail and settings as written (the settings through JSON: a tuple comes back a
        list, a value JSON does not hold as the text it was written as).

        Parameters
        ----------
        path : str or Path
            An .npz file written by :meth:`to_npz` (``result.npz`` of ``bipedlab walk``).
        model : BipedModel, optional
            The plant, for what draws it (``plot("stick")``, ``animate``, ``swing_foot_offsets``).
            Default: the model of the file's model name, where ``bipedlab.models.get`` knows it
            (a catalogue or registered model), else None.

        Raises
        ------
        ValueError
            For a file that is not an .npz that :meth:`to_npz` wrote (what is missing is said).
        """
        from . import _npz

        return _npz.read(cls, path, model)

    def table(self) -> dict:
        """Column name -> 1-D array, one row per sample (the layout of ``to_pandas``)."""
        cols = {"t": self.t, "step": self.step, "stance": self.stance}
        for i in range(self.theta.shape[1]):
            cols[f"theta{i + 1}"] = self.theta[:, i]
            cols[f"dtheta{i + 1}"] = self.dtheta[:, i]
        for j in range(self.tau.shape[1]):
            cols[f"tau{j + 1}"] = self.tau[:, j]
            cols[f"q_ref{j + 1}"] = self.reference[:, j]
            cols[f"error{j + 1}"] = self.error[:, j]
        cols["foot_x"], cols["foot_y"] = self.foot[:, 0], self.foot[:, 1]
        cols["reaction_x"], cols["reaction_y"] = self.reaction[:, 0], self.reaction[:, 1]
        for k, name in enumerate(self.internal_names):
            cols[name] = self.internal[:, k]
        return cols

    def to_pandas(self):
        """A pandas DataFrame of :meth:`table` (pandas imported only here; bipedlab does not need it)."""
        try:
            import pandas as pd
        except ModuleNotFoundError:
            raise ModuleNotFoundError(
                "Result.to_pandas needs pandas, which bipedlab does not install (no extra of bipedlab's "
                "holds it): pip install pandas; Result.table() (a dict of columns) and Result.to_csv() need "
                "none"
            ) from None

        return pd.DataFrame(self.table())

    def to_csv(self, path) -> None:
        """Write :meth:`table` as CSV without needing pandas: to ``path`` (its folder made if missing)
        or to an open text file."""
        cols = self.table()
        names = list(cols)
        data = np.column_stack([np.asarray(cols[k], dtype=float) for k in names])
        path = _output_file(path, "to_csv path")
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="")

    # -- plotting hooks (matplotlib is imported by bipedlab.viz only) ----------------------
    def plot(self, kind: str = "angles", **kwargs):
        """Draw the run: ``kind`` one of angles, errors, torques, stick, com (:func:`bipedlab.viz.plot`);
        returns the matplotlib Axes.
        """
        from .. import viz

        return viz.plot(self, kind, **kwargs)

    def animate(self, path=None, **kwargs):
        """The walk animated: inline in a Jupyter notebook, else written to a file.

        Parameters
        ----------
        path : str or Path, optional
            A ``.gif`` or ``.mp4`` file to write. Without it, a notebook gets an
            :class:`~bipedlab.viz.notebook.InlineAnimation` (HTML5 + JavaScript, shown by the
            cell), and a script or a prompt gets ``walk.gif`` in the working directory.
        **kwargs
            ``model``, ``terrain``, ``fps`` (and ``dpi``) of :func:`bipedlab.viz.animate`.

        Returns
        -------
        InlineAnimation or Path
        """
        from ..viz import animate
        from ..viz.notebook import animate_inline, in_notebook

        if path is None and in_notebook():
            kwargs.pop("progress", None)
            return animate_inline(self, **kwargs)
        return animate(self, "walk.gif" if path is None else path, **kwargs)

    def _repr_html_(self) -> str:
        from ..viz.notebook import result_html

        return result_html(self)

    def __getstate__(self) -> dict:
        # A pickle or copy holds every field as read (the deferred ones read here), never the
        # run's buffers they would be read from.
        state = dict(self.__dict__)
        if state.pop(_SOURCE, None) is not None:
            state.update((name, getattr(self, name)) for name in DEFERRED)
        return state


#: The fields of a :class:`Result` made by :func:`bipedlab.simulate` that are read from the run's
#: buffers when first accessed (D62): the time series split from the sample log, the events and
#: impacts from their tables, the joint map and the actuated joints. The same values as ever,
#: bit for bit; a field never read is never formed (a walk whose angles alone are read pays for
#: one copy of them, not for the twelve arrays and the records).
DEFERRED = (
    "t", "theta", "dtheta", "tau", "reference", "reference_rate", "error", "internal", "stance", "step",
    "foot", "reaction", "events", "impacts", "joint_map", "actuated",
)  # fmt: skip
#: Where a deferred Result keeps what its deferred fields are read from (its ``__dict__``).
_SOURCE = "_source"


class _Deferred:
    """A field of :class:`Result` read on first access from the result's ``_source`` (an object
    with ``read(name, fields)``, which sets ``fields[name]`` and returns it, and ``left``, the
    count of deferred fields not set yet), then kept in the instance's ``__dict__`` like any
    field: a non-data descriptor, so a field already there (given to ``__init__``, or read once)
    is found first and this is not called again. The source is dropped once every deferred field
    is set."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __get__(self, obj, cls=None):
        if obj is None:
            return self
        d = obj.__dict__
        src = d.get(_SOURCE)
        if src is None:
            raise AttributeError(f"{type(obj).__name__!r} object has no attribute {self.name!r}")
        value = src.read(self.name, d)  # sets d[name] (and perhaps others: then left counts them)
        if not src.left:  # every deferred field read: the run's tables are no longer needed
            del d[_SOURCE]
        return value


for _name in DEFERRED:
    setattr(Result, _name, _Deferred(_name))
del _name


# -- the metrics: one definition, read by Result and by a sweep's row path -------------------
# A sweep's row needs only these numbers: bipedlab.sim.simulate.PreparedRun.metrics computes
# them with the functions below on views of the run's log, without building the Result. The
# arguments are the Result's fields (or views with the same values); only elementwise
# operations, exact maxima and numpy's sums in numpy's order, so both give the same bits.


def _output_file(path, option: str):
    """``path`` checked writable, its folder made if missing (as the walk's outputs and
    :meth:`Result.animate`'s are: zipfile's FileNotFoundError said nothing of it, D169); a str or
    a Path as given (``np.savez`` adds ``.npz`` to a name without it). An open file (anything with a
    ``write``: ``io.BytesIO()``, ``sys.stdout``), which numpy writes to as before, is the caller's, and
    passes unchecked (D169's check refused it as no path; review17)."""
    from .._paths import check_output_file

    if hasattr(path, "write"):
        return path
    check_output_file(path, option).parent.mkdir(parents=True, exist_ok=True)
    return path


def _window(t, t_min, t_max) -> None:
    """Refuse a time window that is not numbers, reversed, or holding none of the sample times ``t``
    (the run's control samples)."""
    from .. import _validation as check

    lo = -math.inf if t_min is None else check.finite("t_min", t_min)
    hi = math.inf if t_max is None else check.finite("t_max", t_max)
    if lo > hi:
        raise ValueError(f"t_min ({t_min!r} s) must not exceed t_max ({t_max!r} s)")
    if not np.any((t >= lo) & (t <= hi)):
        span = f"[{t[0]:.6g}, {t[-1]:.6g}] s" if t.size else "no samples"
        raise ValueError(f"no control sample of the run lies in t_min = {t_min!r} ... t_max = {t_max!r} s "
                         f"(the run's: {span})")


def duration(t) -> float:
    """:attr:`Result.duration` of the sample times ``t``."""
    return float(t[-1] - t[0]) if t.size else 0.0


def average_tracking_error(t, error, t_min=None, t_max=None) -> float:
    """:meth:`Result.average_tracking_error` of the series ``t`` and ``error``."""
    e = _row_sum(np.abs(error))
    keep = np.isfinite(e)  # the final row of a run carries no control sample
    if t_min is not None:
        keep &= t >= t_min
    if t_max is not None:
        keep &= t <= t_max
    t, e = t[keep], e[keep]
    if t.size < 2 or t[-1] <= t[0]:
        return float(e.mean()) if e.size else float("nan")
    return float(np.trapezoid(e, t) / (t[-1] - t[0]))


def mean_speed(t, foot, last_time, last_foot_x) -> float:
    """:meth:`Result.mean_speed`: the last impact's time and foot x (None: no impact)."""
    if last_time is None:
        return 0.0
    return float((last_foot_x - foot[0, 0]) / (last_time - t[0]))


def _row_sum(a) -> np.ndarray:
    """a.sum(axis=1) for a few columns, bit for bit: numpy reduces a short last axis column
    by column, left to right (((a0 + a1) + a2) + a3; tests/test_result_metrics.py checks it),
    ~4x slower than these column additions."""
    out = a[:, 0].copy()
    for j in range(1, a.shape[1]):
        np.add(out, a[:, j], out=out)
    return out


def _row_max(a) -> np.ndarray:
    """max_j a[i, j] per row, NaN where a row has a NaN: column by column (numpy's
    ``max(axis=1)`` over a few columns is ~6x slower); a maximum is exact in any order."""
    out = a[:, 0].copy()
    for j in range(1, a.shape[1]):
        np.maximum(out, a[:, j], out=out)
    return out


def peak_torque(tau) -> float:
    """:meth:`Result.peak_torque`: max |tau_j| over the samples whose torques are all finite."""
    # A row is finite iff its largest |tau_j| is (NaN propagates through the maximum).
    peaks = _row_max(np.abs(tau))
    finite = np.isfinite(peaks)
    return float(peaks[finite].max()) if finite.any() else 0.0


def cost_of_transport(t, dtheta, tau, foot, joint_map, actuated, total_mass, gravity, last_time, last_foot_x):
    """:meth:`Result.cost_of_transport`; ``dtheta`` C-contiguous as the Result's (its product
    with ``joint_map`` goes through BLAS)."""
    if last_time is None or t.size < 2:
        return float("nan")
    dq = dtheta @ joint_map.T
    power = _row_sum(np.abs(tau * dq[:, actuated]))
    keep = (t <= last_time) & np.isfinite(power)
    work = np.trapezoid(power[keep], t[keep])
    distance = last_foot_x - foot[0, 0]
    return float(work / (total_mass * gravity * distance)) if distance > 0 else float("nan")


def metrics(status, t, error, tau, dtheta, foot, joint_map, actuated, total_mass, gravity, n_steps,
            last_time, last_foot_x, admissible) -> dict:  # fmt: skip
    """:meth:`Result.metrics` from the Result's series and its impacts' count, last time and
    foot x (None without impacts), and whether all were admissible."""
    return {
        "status": status.name.lower(),
        "steps": n_steps,
        "duration": duration(t),
        "average_tracking_error": average_tracking_error(t, error),
        "mean_speed": mean_speed(t, foot, last_time, last_foot_x),
        "peak_torque": peak_torque(tau),
        "cost_of_transport": cost_of_transport(
            t, dtheta, tau, foot, joint_map, actuated, total_mass, gravity, last_time, last_foot_x
        ),
        "all_impacts_admissible": admissible,
    }
