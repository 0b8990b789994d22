"""Sweep axes: what a sweep varies, as grids or as seeded random draws.

An axis names a *target* and gives its values:

* a **grid** (``values = [...]`` or ``linspace = [start, stop, num]``): every run of the sweep
  takes one of the values, and the grids form a Cartesian product;
* a **random draw** (``uniform = [low, high]``, ``loguniform = [low, high]``,
  ``normal = [mean, std]``, ``integers = [low, high]`` (both included) or
  ``choice = [...]``): every run draws its own value from its own random stream.

Targets
-------
``FIELD``
    A :class:`bipedlab.scenario.Scenario` field (``uncertainty``, ``controller``,
    ``bandwidth``, ``pattern``, ``terrain``, ``stair_height``, ``mu``, ``steps``, ...).
``controller_options.KEY``, ``gait_options.KEY``, ``terrain_options.KEY``
    One option of the controller or gait factory (``gait_options.rate``), or of the terrain
    (:mod:`bipedlab.terrain_registry`).
``initial.speed_scale``
    Factor on the gait's initial rates dtheta0 (Chevallereau's initial-speed ranges).
``initial.theta_offset.K``, ``initial.dtheta_offset.K``
    Offset added to the initial angle / rate of link K (1-based, stance labelling).
``simulate.OPTION``
    An option of :func:`bipedlab.simulate` (:data:`SIMULATE_OPTIONS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..sim import options as _sim_options

__all__ = ["Axis", "parse_axis", "check_target", "SIMULATE_OPTIONS", "INITIAL_TARGETS", "KINDS"]

GRID_KINDS = ("values", "linspace")
RANDOM_KINDS = ("uniform", "loguniform", "normal", "integers", "choice")
KINDS = GRID_KINDS + RANDOM_KINDS

#: Options of :func:`bipedlab.simulate` a sweep may set or vary (plain scalars only): those
#: declared ``sweep`` in :data:`bipedlab.sim.options.OPTIONS`.
SIMULATE_OPTIONS = _sim_options.SWEEPABLE
INITIAL_TARGETS = ("speed_scale", "theta_offset", "dtheta_offset")

# Scenario fields that are tables, not values: an axis varies one of their keys instead.
_TABLE_FIELDS = ("controller_options", "gait_options", "terrain_options")


def _scenario_fields() -> list[str]:
    from ..scenario import Scenario

    return [f for f in Scenario.fields() if f not in _TABLE_FIELDS]


def accepted_targets() -> str:
    return ", ".join(
        _scenario_fields()
        + ["controller_options.KEY", "gait_options.KEY", "terrain_options.KEY", "initial.speed_scale"]
        + ["initial.theta_offset.K", "initial.dtheta_offset.K", "simulate.OPTION"]
    )


def check_target(where: str, name) -> str:
    """Return ``name`` if it is a known target (see the module), else raise naming ``where``."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"{where}: an axis needs a name (a string), got {name!r}")
    head, _, rest = name.partition(".")
    ok = False
    if not rest:
        ok = name in _scenario_fields()
    elif head in _TABLE_FIELDS:
        ok = bool(rest) and "." not in rest
    elif head == "simulate":
        ok = rest in SIMULATE_OPTIONS
    elif head == "initial":
        kind, _, k = rest.partition(".")
        if kind == "speed_scale":
            ok = not k
        elif kind in ("theta_offset", "dtheta_offset"):
            ok = k.isdigit() and int(k) >= 1
    if not ok:
        raise ValueError(f"{where}: unknown axis {name!r}; accepted: {accepted_targets()}")
    return name


def _scalar(where: str, value, infinite: bool = False):
    """A plain TOML scalar (bool, int, float, str), finite (``infinite``: +inf allowed too, the friction
    coefficient's "no friction limit", as ``--mu inf`` and ``mu = inf`` in a scenario's TOML)."""
    if isinstance(value, bool | str):
        return value
    if isinstance(value, int | float):
        if infinite and value == math.inf:
            return value
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{where}: values must be finite, got {value!r}")
        return value
    raise ValueError(f"{where}: values must be numbers, strings or booleans, got {value!r}")


def _homogeneous(where: str, values: list) -> list:
    """One column type per axis (a results column): numbers (ints promoted), strings or bools."""
    kinds = {"bool" if isinstance(v, bool) else "str" if isinstance(v, str) else "num" for v in values}
    if len(kinds) > 1:
        raise ValueError(f"{where}: values mix {' and '.join(sorted(kinds))}: {values!r}")
    if kinds == {"num"} and any(isinstance(v, float) for v in values):
        return [float(v) for v in values]
    return list(values)


def _pair(where: str, kind: str, spec) -> tuple[float, float]:
    if not isinstance(spec, list | tuple) or len(spec) != 2:
        raise ValueError(f"{where}: {kind} must be [a, b], got {spec!r}")
    a, b = (_scalar(where, v) for v in spec)
    if isinstance(a, bool | str) or isinstance(b, bool | str):
        raise ValueError(f"{where}: {kind} must be two numbers, got {spec!r}")
    return a, b


@dataclass(frozen=True)
class Axis:
    """One axis of a sweep.

    Attributes
    ----------
    name : str
        The target (see the module).
    kind : str
        One of :data:`KINDS`.
    spec : tuple
        The grid values (``values``, ``linspace`` expanded) or the distribution's parameters.
    """

    name: str
    kind: str
    spec: tuple

    @property
    def is_grid(self) -> bool:
        return self.kind in GRID_KINDS

    def __len__(self) -> int:
        if not self.is_grid:
            raise TypeError(f"axis {self.name!r} is a random draw, not a grid")
        return len(self.spec)

    def draw(self, rng: np.random.Generator):
        """One value from this random axis, as a plain Python scalar."""
        k, s = self.kind, self.spec
        if k == "uniform":
            return float(rng.uniform(s[0], s[1]))
        if k == "loguniform":
            return float(math.exp(rng.uniform(math.log(s[0]), math.log(s[1]))))
        if k == "normal":
            return float(rng.normal(s[0], s[1]))
        if k == "integers":
            return int(rng.integers(s[0], s[1], endpoint=True))
        if k == "choice":
            return s[int(rng.integers(len(s)))]
        raise TypeError(f"axis {self.name!r} is a grid, not a random draw")

    def to_json(self) -> dict:
        # +inf (only a friction axis takes it: no friction limit) as TOML spells it, since strict JSON
        # (the sweep's canonical form, whose hash keys the rows) has no infinity
        spec = ["inf" if isinstance(v, float) and v == math.inf else v for v in self.spec]
        return {"name": self.name, self.kind: spec}


def parse_axis(where: str, table) -> Axis:
    """An :class:`Axis` from a TOML table; errors name ``where`` (e.g. ``axes[2] 'mu'``)."""
    if not isinstance(table, dict):
        raise ValueError(f"{where}: an axis must be a table, got {table!r}")
    name = table.get("name")
    where = f"{where} {name!r}" if isinstance(name, str) else where
    check_target(where, name)
    unknown = [k for k in table if k != "name" and k not in KINDS]
    if unknown:
        raise ValueError(
            f"{where}: unknown key {unknown[0]!r}; an axis has a name and one of {', '.join(KINDS)}"
        )
    kinds = [k for k in KINDS if k in table]
    if len(kinds) != 1:
        raise ValueError(f"{where}: give exactly one of {', '.join(KINDS)}, got {kinds or 'none'}")
    kind, spec = kinds[0], table[kinds[0]]
    if kind in ("values", "choice"):
        if not isinstance(spec, list):
            raise ValueError(f"{where}: {kind} must be a list, got {spec!r}")
        if not spec:
            raise ValueError(f"{where}: {kind} is empty")
        values = _homogeneous(where, [_scalar(where, v, infinite=name == "mu") for v in spec])
        return Axis(name, kind, tuple(values))
    if kind == "linspace":
        if not isinstance(spec, list) or len(spec) != 3:
            raise ValueError(f"{where}: linspace must be [start, stop, num], got {spec!r}")
        start, stop = _pair(where, kind, spec[:2])
        num = spec[2]
        if isinstance(num, bool) or not isinstance(num, int):
            raise ValueError(f"{where}: linspace num must be an integer, got {num!r}")
        if num < 1:
            raise ValueError(f"{where}: empty range (linspace num = {num})")
        if num > 1 and start == stop:
            raise ValueError(f"{where}: empty range (linspace from {start} to {stop})")
        return Axis(name, kind, tuple(float(v) for v in np.linspace(start, stop, num)))
    a, b = _pair(where, kind, spec)
    if kind == "normal":
        if b < 0:
            raise ValueError(f"{where}: normal std must be >= 0, got {b!r}")
    elif kind == "integers":
        if not all(isinstance(v, int) for v in (a, b)):
            raise ValueError(f"{where}: integers must be [low, high] integers, got {spec!r}")
        if b < a:
            raise ValueError(f"{where}: empty range (integers from {a} to {b})")
    else:
        if not b > a:
            raise ValueError(f"{where}: empty range ({kind} from {a} to {b})")
        if kind == "loguniform" and a <= 0:
            raise ValueError(f"{where}: loguniform needs 0 < low, got {a!r}")
    if kind == "integers":
        return Axis(name, kind, (int(a), int(b)))
    return Axis(name, kind, (float(a), float(b)))
