"""A sweep as plain data: a base scenario, fixed settings, axes, a seed.

A sweep file (TOML) has these tables::

    [sweep]
    name = "uncertainty"      # cosmetic
    seed = 20261215           # root entropy of numpy.random.SeedSequence (required)
    draws = 50                # random draws per grid point (default 1)
    lanes = true              # plants in SIMD lanes (default); false: bitwise bipedlab.simulate

    [base]                    # a bipedlab.scenario.Scenario
    model = "tzafestas-small"
    controller = "ct"
    steps = 20

    [initial]                 # optional: speed_scale, theta_offset = [...], dtheta_offset = [...]
    [simulate]                # optional: options of bipedlab.simulate (axes.SIMULATE_OPTIONS)

    [[axes]]
    name = "uncertainty"
    linspace = [0.1, 2.0, 20]
    [[axes]]
    name = "gait_options.rate"
    uniform = [1.2, 1.4]

Run ``i`` of ``n_runs = (product of the grid lengths) * draws`` is grid point ``i // draws``
(the first grid axis varies slowest) and draw ``i % draws``. Its random stream is
``SeedSequence(seed, spawn_key=(i,))``: one independent stream per run, whatever the order
or the worker that computes it. The stream's first child draws the random axes (in the order
of the file); the second gives the scenario's ``seed`` (random plant pattern, noise) unless
the file fixes ``seed`` in ``[base]`` or as an axis.

The **config hash** is the SHA-256 of the canonical JSON of everything that decides the
physics (the fully resolved base scenario, the fixed settings, the axes, the seed, draws);
the name and the execution options (workers, chunks) are not part of it. ``lanes`` is: with it
(the default) the runs' plants advance in SIMD lanes (``bipedlab.sim.batch.advance_batch``),
whose rows agree with one :func:`bipedlab.simulate` per run to rounding, not bitwise; with
``lanes = false`` they are bitwise those of ``simulate``. Either way a row depends on the config
and the run index alone, not on how the runs were grouped, chunked or scheduled.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .axes import SIMULATE_OPTIONS, parse_axis

__all__ = ["SweepConfig", "RunSpec", "load_config", "FORMAT_VERSION"]

#: Bumped when the meaning of a config (and so its hash) changes. 2: the lane path and its
#: ``[sweep] lanes`` switch (rows now agree with ``simulate`` to rounding by default).
FORMAT_VERSION = 2
_TOP = ("sweep", "base", "initial", "simulate", "axes")
_SWEEP_KEYS = ("name", "seed", "draws", "lanes")
_INITIAL_KEYS = ("speed_scale", "theta_offset", "dtheta_offset")


@dataclass(frozen=True)
class RunSpec:
    """Everything one run needs, resolved from the config: plain data, cheap to ship.

    Attributes
    ----------
    index : int
        Run index in the sweep.
    seed_key : str
        The run's SeedSequence spawn key, ``"i"``.
    draw : int
        Draw index at its grid point.
    settings : dict
        Axis name -> this run's value (the results' settings columns).
    scenario : Scenario or None
        None when the run's values cannot make a scenario (a random draw outside a field's
        range, e.g. a negative ``mu``); ``error`` says why and the run becomes an error row.
    seed : int
        The scenario seed of the run (the scenario's, or the one it would have had).
    initial : dict
        ``speed_scale`` (float) and ``theta_offset``/``dtheta_offset`` ({link (1-based): value}).
    simulate : dict
        Extra keywords for :func:`bipedlab.simulate`.
    """

    index: int
    seed_key: str
    draw: int
    settings: dict
    scenario: object
    seed: int | None = None
    initial: dict = field(default_factory=dict)
    simulate: dict = field(default_factory=dict)
    error: str = ""

    def to_json(self) -> dict:
        """The run as plain data (its scenario, initial state and simulate options)."""
        return {
            "scenario": self.scenario.to_dict() if self.scenario is not None else None,
            "initial": {k: v for k, v in self.initial.items()},
            "simulate": dict(self.simulate),
        }


def _int(where: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{where} must be an integer >= {minimum}, got {value!r}")
    return value


def _offsets(where: str, value) -> dict:
    if not isinstance(value, list) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in value
    ):
        raise ValueError(f"{where} must be a list of finite numbers (one per link), got {value!r}")
    return {k + 1: float(v) for k, v in enumerate(value) if v != 0}


@dataclass(frozen=True)
class SweepConfig:
    """A parsed, validated sweep (see the module). Build with :meth:`from_mapping` or :func:`load_config`."""

    seed: int
    base: dict
    axes: tuple
    draws: int = 1
    name: str = "sweep"
    initial: dict = field(default_factory=dict)
    simulate: dict = field(default_factory=dict)
    fixed_seed: bool = False  # [base] sets seed: every run uses it
    lanes: bool = True  # [sweep] lanes: plants in SIMD lanes (see the module)
    auto: tuple = ()  # [base] fields left to the model (Scenario's "auto"): resolved per run's model
    #: The models of one's own the sweep walks (a model file or an inline ``[base.model]`` table, as a walk
    #: config takes them): {name: full description with its base}, registered wherever a run is made.
    models: dict = field(default_factory=dict)

    # -- parsing -------------------------------------------------------------------------
    @classmethod
    def from_mapping(cls, data, max_runs: int | None = None, *, source=None) -> SweepConfig:
        """Validate a sweep given as a dict (a parsed TOML file); errors name the entry.

        The runs are counted from the file before any grid is made: a sweep of more than
        ``max_runs`` runs (default :data:`bipedlab._limits.MAX_SWEEP_RUNS`) is refused. ``source``: the
        sweep file's path, which model files named in it are relative to.
        """
        from .._limits import check_run_count
        from ..scenario import Scenario

        if not isinstance(data, dict):
            raise ValueError(f"a sweep must be a table, got {type(data).__name__}")
        for key in data:
            if key not in _TOP:
                raise ValueError(f"unknown sweep table {key!r}; accepted: {', '.join(_TOP)}")
        head = data.get("sweep", {})
        if not isinstance(head, dict):
            raise ValueError(f"[sweep] must be a table, got {head!r}")
        for key in head:
            if key not in _SWEEP_KEYS:
                raise ValueError(f"[sweep]: unknown key {key!r}; accepted: {', '.join(_SWEEP_KEYS)}")
        if "seed" not in head:
            raise ValueError("[sweep]: seed is required (a non-negative integer: the root seed)")
        seed = _int("[sweep] seed", head["seed"], 0)
        draws = _int("[sweep] draws", head.get("draws", 1), 1)
        name = head.get("name", "sweep")
        if not isinstance(name, str):
            raise ValueError(f"[sweep] name must be a string, got {name!r}")
        lanes = head.get("lanes", True)
        if not isinstance(lanes, bool):
            raise ValueError(f"[sweep] lanes must be true or false, got {lanes!r}")

        base_in = data.get("base", {})
        raw_axes = data.get("axes", [])
        own: dict = {}
        if isinstance(base_in, dict) and "model" in base_in:
            base_in = {**base_in, "model": _own_model("[base] model", base_in["model"], source, own)}
        if isinstance(raw_axes, list):
            raw_axes = [_own_model_axis(f"axes[{k}]", t, source, own) for k, t in enumerate(raw_axes)]
        try:
            base = Scenario.from_mapping(base_in).to_dict()
        except ValueError as err:
            raise ValueError(f"[base]: {err}") from None
        # Settings left to the model ("auto": its paper's controller, gains, friction): an
        # axis over the model gives each model its own (see _scenario).
        from ..scenario import AUTO_FIELDS

        auto = tuple(k for k in AUTO_FIELDS if base_in.get(k, "auto") == "auto")

        initial = data.get("initial", {})
        if not isinstance(initial, dict):
            raise ValueError(f"[initial] must be a table, got {initial!r}")
        init = {}
        for key, value in initial.items():
            if key not in _INITIAL_KEYS:
                raise ValueError(f"[initial]: unknown key {key!r}; accepted: {', '.join(_INITIAL_KEYS)}")
            if key == "speed_scale":
                if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                    raise ValueError(f"[initial] speed_scale must be a finite number, got {value!r}")
                init[key] = float(value)
            else:
                init[key] = _offsets(f"[initial] {key}", value)

        sim = data.get("simulate", {})
        if not isinstance(sim, dict):
            raise ValueError(f"[simulate] must be a table, got {sim!r}")
        for key, value in sim.items():
            if key not in SIMULATE_OPTIONS:
                accepted = ", ".join(SIMULATE_OPTIONS)
                raise ValueError(f"[simulate]: unknown option {key!r}; accepted: {accepted}")
            if not isinstance(value, bool | int | float | str):
                raise ValueError(f"[simulate] {key} must be a number or a string, got {value!r}")

        if not isinstance(raw_axes, list):
            raise ValueError("axes must be an array of tables ([[axes]] entries)")
        # Counted before anything is made: a linspace of 1e9 values would be 8 GB.
        check_run_count(_count_runs(raw_axes) * draws, max_runs)
        axes, seen = [], set()
        for k, table in enumerate(raw_axes):
            axis = parse_axis(f"axes[{k}]", table)
            if axis.name in seen:
                raise ValueError(f"axes[{k}] {axis.name!r}: the axis is given twice")
            seen.add(axis.name)
            axes.append(axis)
        fixed_seed = isinstance(base_in, dict) and "seed" in base_in and base_in["seed"] is not None
        cfg = cls(seed, base, tuple(axes), draws, name, init, dict(sim), fixed_seed, lanes, auto, own)
        cfg._check_values()
        return cfg

    def _check_values(self) -> None:
        """Build the scenario of every grid value (and random bound) once, to fail at load time."""
        for k, axis in enumerate(self.axes):
            if "." in axis.name:
                continue  # options are checked by their factories, per run
            # a normal axis's spec is (mean, std): only the mean is a value of the target
            values = axis.spec[:1] if axis.kind == "normal" else axis.spec
            for v in values:
                try:
                    self._scenario({axis.name: v}, seed=None)
                except ValueError as err:
                    raise ValueError(f"axes[{k}] {axis.name!r} value {v!r}: {err}") from None

    # -- identity --------------------------------------------------------------------------
    def canonical(self) -> dict:
        """Everything that decides the physics, as plain JSON data."""
        initial = {
            k: ({str(i): x for i, x in sorted(v.items())} if isinstance(v, dict) else v)
            for k, v in sorted(self.initial.items())
        }
        out = {
            "format_version": FORMAT_VERSION,
            "seed": self.seed,
            "draws": self.draws,
            "fixed_seed": self.fixed_seed,
            "lanes": self.lanes,
            "base": self.base,
            "initial": initial,
            "simulate": dict(sorted(self.simulate.items())),
            "axes": [a.to_json() for a in self.axes],
        }
        if self.models:  # a model of one's own: its numbers decide the physics, not only its name
            out["models"] = self.models
        if self._varies_model:  # only then does "auto" decide anything the base does not say
            out["auto"] = [k for k in self.auto if not any(a.name == k for a in self.axes)]
        return out

    @functools.cached_property
    def _varies_model(self) -> bool:
        return any(a.name == "model" for a in self.axes)

    def canonical_json(self) -> str:
        """The sweep as sorted, canonical JSON: its hash keys the result rows, so a resumed sweep finds its
        own runs.
        """
        return json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"), allow_nan=False)

    @property
    def hash(self) -> str:
        """SHA-256 (hex) of :meth:`canonical_json`: the results' ``config_hash``."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()

    # -- runs ------------------------------------------------------------------------------
    # Cached (the config is immutable): spec(i) reads them for every run.
    @functools.cached_property
    def grid_axes(self) -> tuple:
        return tuple(a for a in self.axes if a.is_grid)

    @functools.cached_property
    def grid_shape(self) -> tuple:
        return tuple(len(a) for a in self.grid_axes)

    @functools.cached_property
    def n_runs(self) -> int:
        return math.prod(self.grid_shape) * self.draws  # Python ints: no int64 overflow

    def _scenario(self, changes: dict, seed):
        from ..scenario import Scenario

        _register_models(self.models)  # in a worker process, the sweep's own models are registered here

        mapping = {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.base.items()}
        if "model" in changes:  # the base's resolved defaults were its own model's
            for key in self.auto:
                mapping[key] = "auto"
        for name, value in changes.items():
            head, _, key = name.partition(".")
            if key and head in ("controller_options", "gait_options", "terrain_options"):
                mapping.setdefault(head, {})[key] = value
            elif not key:
                mapping[name] = value
        if seed is not None and "seed" not in changes and not self.fixed_seed:
            mapping["seed"] = seed
        return Scenario.from_mapping(mapping)

    def spec(self, index: int) -> RunSpec:
        """The :class:`RunSpec` of run ``index`` (0 <= index < n_runs)."""
        if isinstance(index, bool) or not isinstance(index, int | np.integer) or not 0 <= index < self.n_runs:
            raise ValueError(f"run index must be an integer in [0, {self.n_runs}), got {index!r}")
        index = int(index)
        point, draw = divmod(index, self.draws)
        grid_index = np.unravel_index(point, self.grid_shape) if self.grid_shape else ()
        # The run's stream SeedSequence(seed, spawn_key=(index,)) and its two children, made
        # directly: a child of spawn() is SeedSequence(entropy, spawn_key=parent's + (k,)), the
        # same state (the parent itself is never drawn from; ~10 us per run).
        axes_stream, seed_stream = (
            np.random.SeedSequence(self.seed, spawn_key=(index, k)) for k in range(2)
        )
        rng = np.random.Generator(np.random.PCG64(axes_stream))
        # 63 bits: fits a signed 64-bit results column.
        run_seed = int(seed_stream.generate_state(1, np.uint64)[0] >> np.uint64(1))
        settings, g = {}, 0
        for axis in self.axes:
            if axis.is_grid:
                settings[axis.name] = axis.spec[int(grid_index[g])]
                g += 1
            else:
                settings[axis.name] = axis.draw(rng)
        initial = {"speed_scale": self.initial.get("speed_scale", 1.0)}
        for key in ("theta_offset", "dtheta_offset"):
            initial[key] = dict(self.initial.get(key, {}))
        sim = dict(self.simulate)
        for name, value in settings.items():
            head, _, key = name.partition(".")
            if head == "initial":
                kind, _, link = key.partition(".")
                if kind == "speed_scale":
                    initial["speed_scale"] = float(value)
                else:
                    initial[kind][int(link)] = float(value)
            elif head == "simulate":
                sim[key] = value
        try:
            scenario, error = self._scenario(settings, run_seed), ""
            seed = scenario.seed
        except ValueError as err:  # a draw outside the field's range: an error row, not a crash
            scenario, error = None, f"ValueError: {err}"
            seed = settings.get("seed", self.base["seed"] if self.fixed_seed else run_seed)
        return RunSpec(index, str(index), draw, settings, scenario, seed, initial, sim, error)


def _count_runs(raw_axes: list) -> int:
    """The grid points of the axes as the file gives them (``values`` lengths, ``linspace``
    nums), before any is made; malformed entries count 1 (parse_axis reports them)."""
    count = 1
    for table in raw_axes:
        if not isinstance(table, dict):
            continue
        if isinstance(table.get("values"), list):
            count *= max(1, len(table["values"]))
        spec = table.get("linspace")
        num = spec[2] if isinstance(spec, list) and len(spec) == 3 else None
        if isinstance(num, int) and not isinstance(num, bool):
            count *= max(1, num)
    return count


def _own_model(where: str, spec, source, own: dict):
    """A sweep's model value: a catalogue name as it is; a model registered beside it, a model file (relative
    to the sweep file) or an inline table read, checked and registered (:func:`bipedlab.models.resolve`), kept
    in ``own`` as its full description and base, and named."""
    from .. import models
    from ..models.files import registered

    if isinstance(spec, str) and spec in models.names():  # the catalogue (a registered name is not one)
        return spec
    try:
        model = models.resolve(spec, relative_to=source)
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None
    own[model.name] = _description(model, registered()[model.name][0])
    return model.name


def _description(model, base) -> dict:
    """A registered model as the data that registers it again: its full description, and its base."""
    return {**model.to_mapping(), **({"base": base} if base else {})}


def _own_model_axis(where: str, table, source, own: dict):
    """An axis over ``model`` with its model files read (:func:`_own_model`); other axes as they are."""
    if not isinstance(table, dict) or table.get("name") != "model":
        return table
    out = dict(table)
    for kind in ("values", "choice"):
        if isinstance(out.get(kind), list):
            out[kind] = [_own_model(f"{where} {kind}[{k}]", v, source, own) for k, v in enumerate(out[kind])]
    return out


def _register_models(own: dict) -> None:
    """Register each of ``own`` (name -> full description) not registered as it is: a sweep's worker
    process starts with the catalogue alone."""
    if not own:
        return
    from .. import models
    from ..models.files import _OWN

    for name, description in own.items():
        held = _OWN.get(name)
        last = _CHECKED.get(name)
        if held is not None and last is not None and last[0] is held and last[1] is description:
            continue  # this description compared with this registration already (every run of a sweep asks)
        if held is None or _description(held.model, held.base) != description:
            models.from_mapping(description)
        _CHECKED[name] = (_OWN[name], description)


#: name -> (the registration, the sweep's description of it) :func:`_register_models` last found to match:
#: the full comparison once per registration and sweep, not once per run.
_CHECKED: dict = {}


def load_config(source, max_runs: int | None = None) -> SweepConfig:
    """A :class:`SweepConfig` from a TOML file path, a TOML string or a dict (``max_runs``:
    see :meth:`SweepConfig.from_mapping`)."""
    if isinstance(source, dict):
        return SweepConfig.from_mapping(source, max_runs)
    path = Path(source) if not (isinstance(source, str) and "\n" in source) else None
    if path is not None:
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise ValueError(f"cannot read sweep file {str(path)!r}: {err.strerror}") from None
        except UnicodeDecodeError as err:
            raise ValueError(
                f"sweep file {str(path)!r} is not UTF-8 text (byte {err.start}: {err.reason}); "
                "TOML files must be UTF-8"
            ) from None
    else:
        text = source
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        name = str(path) if path else "<string>"
        raise ValueError(f"sweep file {name!r} is not valid TOML: {err}") from None
    return SweepConfig.from_mapping(data, max_runs, source=str(path) if path is not None else None)
