"""The simulator's options, declared once: ``OPTIONS``, and their record ``SimOptions``.

Each option of :func:`bipedlab.simulate` (and of :func:`~.simulate.prepare`,
:func:`~.batch.simulate_batch`, a sweep's ``[simulate]`` table, a return map) is one
:class:`Option` entry below: its name, default, numpydoc type, unit, description, its
validator (which raises a ValueError naming the option and the value) and the fields of the
packed options record ``O`` (:data:`.schema.OPTIONS`) that it fills. From this table come

* :class:`SimOptions`, the frozen record that groups them (``simulate(m, c,
  options=SimOptions(mu=0.5))``; keywords override it), in the manner of diffrax's option
  objects;
* the keyword signature of :func:`~.simulate.simulate` and :func:`~.simulate.prepare`
  (:func:`signature`), and the refusal of any other keyword (:func:`resolve`);
* the options' part of their numpydoc "Parameters" (:func:`parameters_doc`);
* the packing of ``O`` (:func:`pack`), which ``simulate._Options`` calls;
* the run's record of them, ``Result.settings`` (:func:`settings`: every option, each as its
  ``record`` says);
* the options a sweep may set (:data:`SWEEPABLE`, read by :mod:`bipedlab.sweep.axes`).

The validators run in the table's order, then the checks that relate two options
(:func:`check_together`), then (``simulate._Options``) the initial state's position, then the
validators of the options declared ``late``: a run with several bad inputs reports the first
in that order, whether its option set is shared or not.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
import operator
import textwrap
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validation as check
from ..terrain import AbstractTerrain, Flat
from . import schema

__all__ = [
    "Option", "OPTIONS", "SimOptions", "NAMES", "DEFAULTS", "SHARED", "SWEEPABLE", "MIN_PERIOD",
    "MAX_LOG_BYTES", "resolve", "pack", "check_together", "check_late", "parameters_doc", "signature",
    "check_names",
]  # fmt: skip

#: The shortest control period and substep accepted (s). The loop locates its targets to
#: 1e-12 s and compares times to 1e-13 s, and over a long walk (t ~ 1e4 s) the rounding of
#: t itself is ~1e-12 s, so a period within a few decades of that is not resolved (1e-300 s
#: never advances time); and at 1 us a simulated second already costs a million samples,
#: a thousand times finer than the fastest dynamics of a walking biped (the impacts apart,
#: which are events, not samples).
MIN_PERIOD = 1e-6

#: Default memory for one run's sample log (bytes); see ``max_log_bytes`` of :func:`simulate`.
MAX_LOG_BYTES = 128 * 2**20

#: The event and impact tables are kept whole (each a record, not a sample to thin), each within this
#: many times ``max_log_bytes``: 512 MiB by default, 2 097 152 impacts of the 5-link model; a run that
#: fills one ends with ``Status.RECORDS_FULL`` (D176). ``bipedlab walk`` refuses a walk of more steps
#: (``_limits.walk_step_limit``: its samples' limit alone let through up to 4e6 steps at the default
#: period, review19).
RECORD_BUDGET_FACTOR = 4

#: Short steps in a row that end a run as Zeno (``O``'s ``maxzeno``: not an option).
MAX_ZENO = 5.0


@dataclass(frozen=True)
class Option:
    """One simulator option.

    ``check(value, model)`` returns the validated value (what :func:`pack` and the run read)
    or raises a ValueError naming the option; ``packed`` names the fields of
    :data:`.schema.OPTIONS` it fills, with ``encode(validated)`` their values (default the
    validated value itself). ``shared``: validated once per set of values and shared by the
    runs that repeat it (``simulate._Options``); the others (seed, wall time, loop, log
    memory) are the run's own. ``sweep``: a plain scalar that a sweep's ``[simulate]`` table
    or a ``simulate.NAME`` axis may set. ``late``: validated after the initial state's
    position (as these always were: a run with an impossible start and a bad ``rtol`` reports
    the start).
    """

    name: str
    default: Any
    type: str
    doc: str
    unit: str = ""
    check: Callable | None = None
    packed: tuple[str, ...] = ()
    encode: Callable | None = None
    shared: bool = True
    sweep: bool = False
    late: bool = False
    #: How ``Result.settings`` records it: ``"valid"`` the validated value, ``"given"`` the value
    #: as given, or ``record(given, valid, model)`` (a plain, JSON-friendly form).
    record: Any = "valid"
    #: The Python annotation (the stub's, ``simulate.pyi``; ``inspect.signature``'s); default
    #: from ``type`` when that is a plain "float", "int" or "bool" (``| None`` if the default is).
    hint: str | None = None

    @property
    def annotation(self) -> str:
        """The option's annotation, as source text."""
        if self.hint is not None:
            return self.hint
        if self.type not in ("float", "int", "bool"):
            raise ValueError(f"option {self.name}: give a hint for its type {self.type!r}")
        return self.type + (" | None" if self.default is None else "")

    def validate(self, value, model):
        return value if self.check is None else self.check(value, model)

    def recorded(self, given, valid, model):
        """The option's entry in ``Result.settings``."""
        r = self.record
        if r == "valid":
            return valid
        if r == "given":
            return given
        return r(given, valid, model)


# -- validators (each names its option and the value) -------------------------------------------
def _terrain(value, model):
    terrain = Flat() if value is None else value
    if not isinstance(terrain, AbstractTerrain):
        raise ValueError(f"terrain must be Flat, Stairs or HeightFunction, got {terrain!r}")
    return terrain


def _steps(value, model):
    # A bool is an int to Python: steps=True walked one step (D169).
    integer = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if value is not None and (not integer or value < 1):
        raise ValueError(f"steps must be a positive integer, got {value!r}")
    return value


def _duration(value, model):
    return math.inf if value is None else check.positive("duration", value)


def _period(field):
    def validate(value, model):
        v = check.positive(field, value)
        if v < MIN_PERIOD:
            raise ValueError(
                f"{field} must be at least {MIN_PERIOD:g} s, got {v!r}: the loop resolves times "
                "to ~1e-12 s, and a finer period is far below any time scale of a walking biped "
                "(a simulated second would cost over a million samples)"
            )
        return v

    return validate


def _one_of(field, choices):
    def validate(value, model):
        if value not in choices:
            listed = " or ".join(repr(c) for c in choices)
            raise ValueError(f"{field} must be {listed}, got {value!r}")
        return value

    return validate


def _positive(field):
    return lambda value, model: check.positive(field, value)


def _nonnegative(field):
    return lambda value, model: check.nonnegative(field, value)


def _finite(field):
    return lambda value, model: check.finite(field, value)


def _exchange(value, model):
    """(mode, period) of the exchange: the ``_core`` EX_* code and a timed one's period."""
    from . import _core as C
    from .simulate import TimedExchange

    if value == "touchdown":
        return C.EX_TOUCHDOWN, 0.0
    if value is None or value == "none":
        return C.EX_NONE, 0.0
    if isinstance(value, TimedExchange):
        return C.EX_TIMED, value.period
    raise ValueError(f"exchange must be 'touchdown', a TimedExchange or None, got {value!r}")


def _mu(value, model):
    # inf is infinite friction, as None is: Scenario, the command line (--mu inf) and a sweep's TOML
    # take inf for it, and float("inf") is what a user of those reaches for (D169).
    if value is None or _is_inf(value):
        return -1.0
    try:
        return check.nonnegative("mu", value)
    except ValueError:
        raise ValueError(f"mu must be a non-negative number, or None or inf for infinite friction, "
                         f"got {value!r}") from None


def _is_inf(value) -> bool:
    """Whether ``value`` is +inf as a float, a numpy float or a 0-d float array (``np.array(np.inf)``,
    which ``mu=np.array(0.66)``'s acceptance makes a number here too; review17)."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind == "f":
        value = value[()]
    return isinstance(value, float | np.floating) and value == math.inf


def _floats(field, value, what: str) -> np.ndarray:
    """``value`` as a float array, else a ValueError "``field`` must be ``what``": a bool among its
    entries too (``float(True)`` is 1.0: ``torque_noise=True`` drew 1 N m of noise, ``torque_limit=True``
    saturated at 1 N m; review17, as ``_validation`` refuses one for a single number, D169)."""
    try:
        if any(isinstance(v, bool | np.bool_) for v in np.ravel(np.asarray(value, dtype=object))):
            raise ValueError("a bool")
        return np.asarray(value, dtype=float)
    except (ValueError, TypeError):
        raise ValueError(f"{field} must be {what}, got {value!r}") from None


def amplitudes(field, value, n):
    """``value`` as ``n`` non-negative finite numbers (one number for all), zeros for None."""
    if value is None:
        return np.zeros(n)
    what = f"a number or {n} numbers"
    try:
        arr = np.broadcast_to(_floats(field, value, what), (n,)).copy()
    except ValueError:  # a shape that does not broadcast, or what is not numbers
        raise ValueError(f"{field} must be {what}, got {value!r}") from None
    if not np.isfinite(arr).all() or np.any(arr < 0):
        raise ValueError(f"{field} must be non-negative and finite, got {arr.tolist()}")
    return arr


def _torque_limit(value, model):
    n_in = model.n_inputs
    limit = np.full(n_in, np.inf) if value is None else amplitudes("torque_limit", value, n_in)
    if np.any(limit == 0):
        raise ValueError(f"torque_limit must be positive, got {limit.tolist()}")
    return limit


def _torque_noise(value, model):
    return amplitudes("torque_noise", value, model.n_inputs)


def _measurement_noise(value, model):
    """The standard deviations of the 2n measured angles and rates."""
    n = model.n_links
    if value is None:
        return np.zeros(2 * n)
    # (text was numpy's "could not convert string to float", naming no option; review17)
    sd = np.atleast_1d(_floats("measurement_noise", value, "sigma or (sigma_theta, sigma_dtheta) >= 0"))
    if sd.size == 1:
        sd = np.array([sd[0], 0.0])
    if sd.shape != (2,) or not np.isfinite(sd).all() or np.any(sd < 0):
        raise ValueError(
            f"measurement_noise must be sigma or (sigma_theta, sigma_dtheta) >= 0, got {value!r}"
        )
    return np.repeat(sd, n)


def _seed(value, model):
    integer = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if value is not None and (not integer or value < 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {value!r}")
    return value


def _fall_hip_height(value, model):
    return 0.3 * model.leg_length if value is None else check.finite("fall_hip_height", value)


def _sensor_range(value, model):
    # Positive: at 0 the sensor reads the height under the stance foot less itself, 0 on every
    # terrain, as flat ground reads (a blind sensor said nothing, D169).
    return 0.5 * model.leg_length if value is None else check.positive("sensor_range", value)


def _arm_distance(value, model):
    # Not negative: the guard arms once the swing foot is ahead of the stance foot; a negative
    # distance armed it behind (at once, where a step starts), and a touchdown of the trailing
    # foot ended the step as it began (D169).
    return check.nonnegative("arm_distance", value)


def _max_wall_time(value, model):
    return None if value is None else check.positive("max_wall_time", value)


def _max_log_bytes(value, model):
    log_bytes = MAX_LOG_BYTES if value is None else value
    if isinstance(log_bytes, bool) or not isinstance(log_bytes, int | np.integer) or log_bytes < 2**16:
        raise ValueError(f"max_log_bytes must be an integer >= 65536, got {value!r}")
    return log_bytes


def _method_code(method):
    from . import _core as C

    return (C.RK4 if method == "rk4" else C.DOPRI5,)


# -- the declaration -------------------------------------------------------------------------------
#: Every option of :func:`bipedlab.simulate`, in its signature's order.
OPTIONS: tuple[Option, ...] = (
    Option("terrain", None, "Flat, Stairs or HeightFunction",
           "The ground; default flat ground at height 0.", check=_terrain,
           record=lambda given, valid, model: repr(valid), hint="AbstractTerrain | None"),
    Option("steps", None, "int",
           "Stop after this many support exchanges; give ``steps`` and/or ``duration``.",
           check=_steps, packed=("steps",), encode=lambda v: (-1.0 if v is None else float(v),)),
    Option("duration", None, "float", "Stop at this simulated time; give ``steps`` and/or ``duration``.",
           unit="s", check=_duration, packed=("tend",), record="given"),
    Option("control_period", 0.002, "float",
           "Sampling period of the controller (zero-order hold); 2 ms as Tzafestas Table III. At least "
           ":data:`MIN_PERIOD`.", unit="s", check=_period("control_period"), packed=("dt",), sweep=True),
    Option("substep", 0.0005, "float", "RK4 step (<= ``control_period``; at least :data:`MIN_PERIOD`).",
           unit="s", check=_period("substep"), packed=("h",), sweep=True),
    Option("method", "rk4", '{"rk4", "adaptive"}',
           "Fixed-step RK4, or adaptive Dormand-Prince 5(4) with ``rtol``, ``atol`` for reference runs.",
           check=_one_of("method", ("rk4", "adaptive")), packed=("method",), encode=_method_code, sweep=True,
           record="given", hint='Literal["rk4", "adaptive"]'),
    Option("rtol", 1e-10, "float", "Relative tolerance of the adaptive method.", check=_positive("rtol"),
           packed=("rtol",), late=True),
    Option("atol", 1e-12, "float", "Absolute tolerance of the adaptive method.", check=_positive("atol"),
           packed=("atol",), late=True),
    Option("exchange", "touchdown", '"touchdown", TimedExchange or None',
           "Touchdown-triggered support exchange (default), a time-triggered one, or none (a single-support "
           "run).", check=_exchange, packed=("exchange", "period"), encode=lambda v: v,
           record=lambda given, valid, model: str(given),
           hint='Literal["touchdown", "none"] | TimedExchange | None'),
    Option("mu", 0.66, "float or None",
           "Friction coefficient of the contact monitors (0.66, Chevallereau §VI); None for infinite "
           "friction.", check=_mu, packed=("mu",), record="given",
           hint="float | None"),
    Option("contact", "stop", '{"stop", "record"}',
           "Whether a contact violation (slip, lift-off, inadmissible impact, a non-foot point below the "
           "terrain) ends the run or is only recorded as an event.",
           check=_one_of("contact", ("stop", "record")), packed=("contact_stop",),
           encode=lambda v: (1.0 if v == "stop" else 0.0,), sweep=True, record="given",
           hint='Literal["stop", "record"]'),
    Option("torque_limit", None, "float or array", "Saturation |tau_j| <= limit, one number or one per "
           "input; default none.", unit="N m", check=_torque_limit,
           record=lambda given, valid, model: None if given is None else valid.tolist(),
           hint="ArrayLike | None"),
    Option("torque_noise", None, "float or array",
           "Amplitude a_j of uniform noise in [-a_j, a_j] added to each torque at each sample (the actuator "
           "noise of Yang §4.2); default none.", unit="N m", check=_torque_noise, sweep=True,
           record=lambda given, valid, model: valid.tolist(), hint="ArrayLike | None"),
    Option("measurement_noise", None, "float or (float, float)",
           "Standard deviation of Gaussian noise on the measured angles (and rates); default none.",
           unit="rad, rad/s", check=_measurement_noise, sweep=True,
           record=lambda given, valid, model: None if given is None else valid[[0, model.n_links]].tolist(),
           hint="float | tuple[float, float] | None"),
    Option("seed", None, "int", "Seed of the noise streams (numpy SeedSequence); the run is deterministic.",
           check=_seed, shared=False),
    Option("fall_hip_height", None, "float",
           "Hip height above the terrain under which the robot has fallen; default 30 % of the leg length.",
           unit="m", check=_fall_hip_height, packed=("hipmin",), sweep=True),
    Option("fall_torso_angle", 1.2, "float",
           "|Torso angle from vertical| beyond which the robot has fallen.",
           unit="rad", check=_positive("fall_torso_angle"), packed=("torsomax",), sweep=True),
    Option("min_step_time", 0.05, "float", "Steps shorter than this five times in a row end the run as Zeno.",
           unit="s", check=_nonnegative("min_step_time"), packed=("minstep",), late=True, sweep=True),
    Option("max_step_time", 5.0, "float", "A step longer than this ends the run as stalled.", unit="s",
           check=_positive("max_step_time"), packed=("maxstep",), late=True, sweep=True),
    Option("arm_distance", 0.0, "float",
           "The touchdown guard arms once the swing foot is this far ahead of the stance foot.", unit="m",
           check=_arm_distance, packed=("armd",), late=True),
    Option("sensor_range", None, "float",
           "How far ahead of the stance foot the terrain sensor looks; default half a leg.", unit="m",
           check=_sensor_range, packed=("sensor",)),
    Option("event_tolerance", 1e-12, "float", "Touchdown times are located to this many seconds.", unit="s",
           check=_positive("event_tolerance"), packed=("ttol",), late=True),
    Option("max_wall_time", None, "float",
           "Wall-clock limit of the run (status TIMEOUT, the samples so far kept). Read at each sample of a "
           "Python controller, and every 4096 control samples at most (``WALL_CHECK_SAMPLES``, ~15 ms of "
           "computed torque) of a built-in one; in ``simulate_batch`` only from the end of the batch's own "
           "first call of the loop (up to its first log, tens of simulated seconds), each run's limit "
           "counted from the batch's start as its runs go on one after another.",
           unit="s", check=_max_wall_time, shared=False),
    Option("python_loop", False, "bool",
           "Run a built-in controller through the Python path (for testing; same results).", shared=False,
           record="given"),
    Option("max_log_bytes", None, "int",
           "Memory for the sample log (default :data:`MAX_LOG_BYTES`, 128 MiB). A longer run keeps every "
           "k-th sample (k a power of two, doubled each time the log fills; the final sample always kept) "
           'and records k as ``result.settings["log_stride"]``: a 100000-step walk runs in bounded memory. '
           "Impacts and events are kept whole, each table within RECORD_BUDGET_FACTOR (4) times this budget "
           "(512 MiB by default, two million impacts): a run that fills one ends with status RECORDS_FULL, "
           "every sample and record so far kept. The metrics of a decimated run are computed on the kept "
           "samples.",
           unit="bytes", check=_max_log_bytes, shared=False),
)  # fmt: skip

#: The option names, in order; ``INDEX[name]`` is an option's place in that order.
NAMES: tuple[str, ...] = tuple(o.name for o in OPTIONS)
INDEX: dict[str, int] = {name: i for i, name in enumerate(NAMES)}
BY_NAME: dict[str, Option] = {o.name: o for o in OPTIONS}
#: Each option's default, by name.
DEFAULTS: dict[str, Any] = {o.name: o.default for o in OPTIONS}
_DEFAULT_VALUES: tuple = tuple(o.default for o in OPTIONS)
#: The options validated once per set of values (``simulate._Options``), in order (terrain first).
SHARED: tuple[str, ...] = tuple(o.name for o in OPTIONS if o.shared)
_SHARED_ITEMS = operator.itemgetter(*(INDEX[name] for name in SHARED))
#: The run's own options (validated per run, not shared), in order.
OWN: tuple[str, ...] = tuple(o.name for o in OPTIONS if not o.shared)
#: The options a sweep may set or vary (plain scalars; ``[simulate]``, ``simulate.NAME`` axes).
SWEEPABLE: tuple[str, ...] = tuple(o.name for o in OPTIONS if o.sweep)
#: The entries of ``Result.settings`` that are not options (who ran, on what; the log's stride
#: when it was decimated).
RUN_SETTINGS: tuple[str, ...] = ("controller", "model", "log_stride")

_OFFSETS = schema.OPTIONS.offsets()
_FILLED = {f for o in OPTIONS for f in o.packed}
#: The fields of ``O`` that no option fills: set by :func:`pack` (the Zeno count, the torso's
#: link, the walking direction) or by the run (``accel``: the controller's).
UNPACKED = tuple(f.name for f in schema.OPTIONS.fields if f.name not in _FILLED)


def _doc() -> str:
    return (
        "The simulator's options as one frozen record (the grouped form of :func:`bipedlab.simulate`'s\n"
        "keywords, declared in :data:`bipedlab.sim.options.OPTIONS`).\n\n"
        "``simulate(model, controller, initial=x0, options=opts, mu=0.5)``: the keywords given override\n"
        "the record's fields. Its values are validated where they are used (by :func:`bipedlab.simulate`,\n"
        "with its errors); ``dataclasses.replace(opts, mu=0.5)`` makes a changed copy.\n\n"
        "Parameters\n----------\n" + parameters_doc(indent="") + "\n\n"
        "Examples\n--------\n"
        ">>> from bipedlab.sim.options import SimOptions\n"
        ">>> fine = SimOptions(control_period=0.001, substep=0.00025, mu=None)\n"
        ">>> fine.mu is None, fine.method\n"
        "(True, 'rk4')\n"
    )


def _entry(o: Option, indent: str) -> str:
    text = o.doc + (f" Unit: {o.unit}." if o.unit else "")
    default = "optional" if o.default is None else f"default {o.default!r}"
    body = textwrap.fill(text, 92, initial_indent=indent + "    ", subsequent_indent=indent + "    ")
    return f"{indent}{o.name} : {o.type}, {default}\n{body}"


def parameters_doc(indent: str = "    ") -> str:
    """The options' entries of a numpydoc "Parameters" section, one per declared option."""
    return "\n".join(_entry(o, indent) for o in OPTIONS)


SimOptions = dataclasses.make_dataclass(
    "SimOptions",
    [(o.name, Any, dataclasses.field(default=o.default)) for o in OPTIONS],
    frozen=True,
)
SimOptions.__module__ = __name__  # picklable (a sweep's jobs cross to workers)
SimOptions.__doc__ = _doc()


def _unknown(where: str, names) -> TypeError:
    name = sorted(names)[0]
    close = difflib.get_close_matches(name, NAMES, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return TypeError(
        f"{where}() got an unexpected keyword argument {name!r}{hint}; its options are: {', '.join(NAMES)}"
    )


def check_names(names, where: str) -> None:
    """Raise a TypeError if any of ``names`` is not a declared option (naming the closest)."""
    unknown = set(names) - INDEX.keys()
    if unknown:
        raise _unknown(where, unknown)


def resolve(options, keywords: dict, where: str = "simulate") -> list:
    """Every option's value, in :data:`NAMES`' order: ``options`` (a :class:`SimOptions`, a
    mapping of option names, or None for the defaults) overridden by ``keywords``. A keyword
    that is not an option is a TypeError, as for any function."""
    if options is None:
        values = list(_DEFAULT_VALUES)
    elif isinstance(options, SimOptions):
        values = [getattr(options, name) for name in NAMES]
    elif isinstance(options, Mapping):
        check_names(options, where)
        values = list(_DEFAULT_VALUES)
        for name, v in options.items():
            values[INDEX[name]] = v
    else:
        raise ValueError(f"options must be a SimOptions (or a mapping of option names), got {options!r:.200}")
    if keywords:
        if not INDEX.keys() >= keywords.keys():
            raise _unknown(where, keywords.keys() - INDEX.keys())
        for name, v in keywords.items():
            values[INDEX[name]] = v
    return values


def shared(values: list) -> tuple:
    """The :data:`SHARED` options' values of :func:`resolve`'s list, in order."""
    return _SHARED_ITEMS(values)


def validate_shared(values: tuple, model, late: bool = False) -> dict:
    """The :data:`SHARED` options (``values`` as :func:`shared` gives them) that are ``late``
    or not, validated in order: ``{name: validated value}``."""
    out = {}
    for name, v in zip(SHARED, values, strict=True):
        o = BY_NAME[name]
        if o.late == late:
            out[name] = o.validate(v, model)
    return out


def settings(names, given: dict, valid: dict, model) -> dict:
    """``Result.settings``' entries of the options ``names``: each as its ``record`` declares,
    from the value given and the validated one (:meth:`Option.recorded`)."""
    return {name: BY_NAME[name].recorded(given[name], valid[name], model) for name in names}


def settings_doc(indent: str = "    ") -> str:
    """What ``Result.settings`` holds, for a docstring: one line per option and run entry."""
    how = {"valid": "as validated", "given": "as given"}
    lines = [f"{indent}- ``{o.name}``: {how.get(o.record, 'in a plain form')}" for o in OPTIONS]
    lines += [f"{indent}- ``controller``, ``model``: the controller's class name, the plant's name",
              f"{indent}- ``log_stride``: every how many samples the log kept, when it was decimated"]
    return "\n".join(lines)


def check_together(valid: dict) -> None:
    """The checks that relate options (after each option's own)."""
    from . import _core as C

    h, dt = valid["substep"], valid["control_period"]
    if h > dt * (1 + 1e-12):
        raise ValueError(f"substep ({h} s) must not exceed control_period ({dt} s)")
    if valid["steps"] is None and math.isinf(valid["duration"]):
        raise ValueError("give steps or duration (or both)")
    if valid["exchange"][0] == C.EX_NONE and valid["steps"] is not None:
        raise ValueError("steps needs support exchanges; with exchange=None give duration")


def check_late(valid: dict) -> None:
    """The checks that relate ``late`` options (after each one's own, :func:`validate_shared`'s
    ``late=True``)."""
    lo, hi = valid["min_step_time"], valid["max_step_time"]
    if lo > hi:
        # Equal is taken: max_step_time=0.05 alone (the default min_step_time's) is a stall test's idiom.
        raise ValueError(
            f"min_step_time ({lo!r} s) must not exceed max_step_time ({hi!r} s): every step would end the "
            "run, as Zeno or as stalled"
        )


def pack(valid: dict, n: int, size: int) -> np.ndarray:
    """The options record ``O`` (:data:`.schema.OPTIONS`, ``size`` entries) of validated options:
    each option's fields as declared, the Zeno count, the torso's link (``n // 2``) and the
    walking direction; ``accel`` (the controller's) is left 0."""
    O = np.zeros(size)
    for o in OPTIONS:
        if o.packed:
            v = valid[o.name]
            for field, x in zip(o.packed, (v,) if o.encode is None else o.encode(v), strict=True):
                O[_OFFSETS[field]] = x
    O[_OFFSETS["maxzeno"]] = MAX_ZENO
    O[_OFFSETS["torso"]] = n // 2
    O[_OFFSETS["direction"]] = 1.0
    return O


#: The annotation of ``options=``.
OPTIONS_HINT = "SimOptions | Mapping[str, Any] | None"


def signature(func, leading: tuple[str, ...] = ("model", "controller")) -> inspect.Signature:
    """``func``'s signature with every option as a keyword (its default), then ``options``:
    what ``help`` and ``inspect`` show for a function that takes the options as ``**kwargs``."""
    own = inspect.signature(func)
    kw = inspect.Parameter.KEYWORD_ONLY
    params = [p for name, p in own.parameters.items() if p.kind != p.VAR_KEYWORD and name != "options"]
    params += [inspect.Parameter(o.name, kw, default=o.default, annotation=o.annotation) for o in OPTIONS]
    params.append(inspect.Parameter("options", kw, default=None, annotation=OPTIONS_HINT))
    return own.replace(parameters=params)
