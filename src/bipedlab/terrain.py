"""Terrain: flat ground, stairs (up, down or a mixed staircase), ramps, and a user height function.

Each terrain is a frozen, validated dataclass with ``height(x)`` for Python callers and a
packed float64 array (``packed()``) that the compiled simulator reads. A user height
function is tabulated once (default 1 mm spacing) so that the compiled loop can evaluate it;
the table is exact at the grid points and linear between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _validation as check
from ._jit import njit

FLAT, STAIRS, TABLE, STAIRCASE, SLOPE = 0, 1, 2, 3, 4

__all__ = ["Flat", "Stairs", "Staircase", "Slope", "HeightFunction", "AbstractTerrain"]


def _compiled(name):
    """``terrain_height`` or ``terrain_slope`` as the compiled core runs it: C when built (no
    numba compile), else the numba function below. ``bipedlab._ccore`` is imported by name:
    an import statement would make it a source of the numba cache's dependency graph
    (``_numba_cache``), and every edit of the loader would recompile the loop."""
    import importlib

    return getattr(importlib.import_module("bipedlab._ccore"), name)()


class AbstractTerrain:
    """A ground profile y = H(x), single-valued; treads horizontal."""

    def packed(self) -> np.ndarray:  # pragma: no cover - interface
        """The terrain as the float array that the compiled simulator reads (its kind first)."""
        raise NotImplementedError

    def height(self, x):
        """Terrain height at x (vectorised)."""
        xs = np.asarray(x, dtype=float)
        P = self.packed()
        f = _compiled("terrain_height")
        out = np.array([f(P, float(v)) for v in xs.ravel()])
        return out.reshape(xs.shape) if xs.ndim else float(out[0])

    def gradient(self, x):
        """dH/dx at x (vectorised): the local ground normal is (-H', 1) / sqrt(1 + H'^2)."""
        xs = np.asarray(x, dtype=float)
        P = self.packed()
        f = _compiled("terrain_slope")
        out = np.array([f(P, float(v)) for v in xs.ravel()])
        return out.reshape(xs.shape) if xs.ndim else float(out[0])


@dataclass(frozen=True)
class Flat(AbstractTerrain):
    """Horizontal ground at height ``level`` (m)."""

    level: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "level", check.finite("terrain level", self.level))

    def packed(self):
        """``[FLAT, level]``: the packed form read by the compiled terrain height."""
        return np.array([FLAT, self.level])


@dataclass(frozen=True)
class Stairs(AbstractTerrain):
    """A flight of stairs (Tzafestas §4.3): flat ground, then ``count`` stairs.

    Parameters
    ----------
    rise : float
        Height of each stair in m (> 0); 0.10 m in the paper.
    tread : float
        Depth of each stair in m (> 0).
    start : float
        x of the first riser (m).
    count : int
        Number of stairs (>= 1); after the last, the ground stays level.
    direction : {"up", "down"}
    """

    rise: float = 0.10
    tread: float = 0.30
    start: float = 0.20
    count: int = 10
    direction: str = "up"

    def __post_init__(self):
        object.__setattr__(self, "rise", check.positive("stairs rise", self.rise))
        object.__setattr__(self, "tread", check.positive("stairs tread", self.tread))
        object.__setattr__(self, "start", check.finite("stairs start", self.start))
        if not isinstance(self.count, int | np.integer) or self.count < 1:
            raise ValueError(f"stairs count must be a positive integer, got {self.count!r}")
        if self.direction not in ("up", "down"):
            raise ValueError(f"stairs direction must be 'up' or 'down', got {self.direction!r}")
        if self.rise > 2.0 * self.tread:
            raise ValueError(
                f"stairs rise ({self.rise} m) more than twice the tread ({self.tread} m) is not a stair"
            )

    def packed(self):
        """``[STAIRS, start, signed rise, tread, count]``: the packed form read by the compiled terrain
        height.
        """
        sign = 1.0 if self.direction == "up" else -1.0
        return np.array([STAIRS, self.start, self.rise * sign, self.tread, float(self.count)])


@dataclass(frozen=True)
class Staircase(AbstractTerrain):
    """A staircase of treads ``tread`` deep whose risers have the heights ``rises`` (m, either
    sign: up positive, down negative), the first riser at x = ``start``.

    Tread k (k = 1..len(rises)) spans [start + (k-1) tread, start + k tread) at the height
    sum(rises[:k]); before ``start`` the ground is at 0, after the last tread it stays level.
    A uniform flight is ``Staircase((h,) * n)``; :class:`Stairs` is that case by name.
    """

    rises: tuple = (0.10,)
    tread: float = 0.30
    start: float = 0.20

    def __post_init__(self):
        try:
            rises = tuple(float(r) for r in self.rises)
        except (TypeError, ValueError):
            raise ValueError(f"staircase rises must be a sequence of numbers, got {self.rises!r}") from None
        if not rises:
            raise ValueError("staircase rises must hold at least one rise")
        for k, r in enumerate(rises):
            if not math.isfinite(r):
                raise ValueError(f"staircase rises[{k}] must be finite, got {r!r}")
        object.__setattr__(self, "rises", rises)
        d = check.positive("staircase tread", self.tread)
        object.__setattr__(self, "tread", d)
        object.__setattr__(self, "start", check.finite("staircase start", self.start))
        for k, r in enumerate(rises):
            if abs(r) > 2.0 * d:
                raise ValueError(
                    f"staircase rises[{k}] = {r} m is more than twice the tread ({d} m): not a stair"
                )

    @property
    def heights(self) -> np.ndarray:
        """Height of each tread (the cumulative rises)."""
        return np.cumsum(self.rises)

    def packed(self):
        return np.concatenate([[STAIRCASE, self.start, self.tread, float(len(self.rises))], self.heights])


@dataclass(frozen=True)
class Slope(AbstractTerrain):
    """A ramp: the plane y = slope (x - start), ``slope`` rise over run (either sign).

    Tzafestas §4.3's "any anomalous surface"; the contact monitors use its normal
    (-slope, 1) / sqrt(1 + slope^2) for the friction cone and the lift-off test.
    """

    slope: float = 0.05
    start: float = 0.0

    def __post_init__(self):
        s = check.finite("slope", self.slope)
        if abs(s) > 1.0:
            raise ValueError(f"slope must be within [-1, 1] (rise over run, 45 degrees), got {s!r}")
        object.__setattr__(self, "slope", s)
        object.__setattr__(self, "start", check.finite("slope start", self.start))

    def packed(self):
        return np.array([SLOPE, self.start, self.slope])


#: The most points a :class:`HeightFunction` tabulates (40 MB of heights).
MAX_TABLE_POINTS = 5_000_000


@dataclass(frozen=True)
class HeightFunction(AbstractTerrain):
    """A user profile y = f(x), tabulated on [x_min, x_max] at ``resolution`` (m).

    Outside the interval the end heights continue level.
    """

    function: object = None
    x_min: float = -2.0
    x_max: float = 20.0
    resolution: float = 1e-3
    _table: np.ndarray = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if not callable(self.function):
            raise ValueError(f"terrain function must be callable, got {self.function!r}")
        lo = check.finite("terrain x_min", self.x_min)
        hi = check.finite("terrain x_max", self.x_max)
        res = check.positive("terrain resolution", self.resolution)
        if hi <= lo:
            raise ValueError(f"terrain x_max ({hi}) must exceed x_min ({lo})")
        span = (hi - lo) / res  # a float first: x_max = 1e300 would make a 300-digit int of it
        if not span <= MAX_TABLE_POINTS - 1:  # the table is ceil(span) + 1 points
            raise ValueError(f"terrain table of about {span + 1:.3g} points (x from {lo:g} to {hi:g} m every "
                             f"{res:g} m) is too large (at most {MAX_TABLE_POINTS:.0e}): shorten the "
                             "profile's range or raise its resolution")  # fmt: skip
        count = int(math.ceil(span)) + 1
        xs = lo + res * np.arange(count)
        try:
            ys = np.asarray(self.function(xs), dtype=float)
        except Exception:  # a scalar-only function: evaluate point by point
            ys = _pointwise(self.function, xs)
        if ys.shape != xs.shape:
            try:
                ys = np.broadcast_to(ys, xs.shape).astype(float)
            except ValueError:
                raise ValueError(f"terrain function returned shape {ys.shape} for {xs.size} points x (an "
                                 "array of x): it must return one height per x, or one number") from None
        if not np.isfinite(ys).all():
            bad = xs[~np.isfinite(ys)][0]
            raise ValueError(f"terrain function is not finite at x = {bad}")
        table = np.concatenate([[TABLE, lo, res, float(count)], ys])
        table.setflags(write=False)
        object.__setattr__(self, "_table", table)

    def packed(self):
        """``[TABLE, x_min, resolution, count, heights...]``: the packed form read by the compiled terrain
        height.
        """
        return self._table


def _pointwise(function, xs) -> np.ndarray:
    """``function`` at each x in turn (one that takes a number only); an exception it raises, or a
    height that is not a number, is said with the x where it happened (before D167, the function's
    own traceback, or "could not convert string to float", named neither the terrain nor x)."""
    ys = np.empty(xs.size)
    for k, v in enumerate(xs):
        try:
            y = function(float(v))
        except Exception as err:
            raise ValueError(f"terrain function raised {type(err).__name__} at x = {float(v):g}: "
                             f"{err}") from err  # fmt: skip
        try:
            ys[k] = float(y)
        except (TypeError, ValueError):
            raise ValueError(f"terrain function returned {y!r} at x = {float(v):g}, "
                             "not a height (m)") from None
    return ys


@njit(cache=True, nogil=True)
def terrain_height(T, x):
    """H(x) of a packed terrain (compiled)."""
    kind = int(T[0])
    if kind == FLAT:
        return T[1]
    if kind == STAIRS:
        x0, rise, tread, count = T[1], T[2], T[3], T[4]
        if x < x0:
            return 0.0
        k = math.floor((x - x0) / tread) + 1.0
        if k > count:
            k = count
        return k * rise
    if kind == STAIRCASE:
        x0, tread, count = T[1], T[2], int(T[3])
        if x < x0:
            return 0.0
        j = int(math.floor((x - x0) / tread))
        if j > count - 1:
            j = count - 1
        return T[4 + j]
    if kind == SLOPE:
        return T[2] * (x - T[1])
    lo, res, count = T[1], T[2], int(T[3])
    u = (x - lo) / res
    if u <= 0.0:
        return T[4]
    if u >= count - 1:
        return T[4 + count - 1]
    i = int(math.floor(u))
    w = u - i
    return (1.0 - w) * T[4 + i] + w * T[4 + i + 1]


@njit(cache=True, nogil=True)
def terrain_slope(T, x):
    """dH/dx of a packed terrain at x (compiled): 0 on treads, the ramp's slope, the table's
    difference quotient (its right one at a grid point)."""
    kind = int(T[0])
    if kind == SLOPE:
        return T[2]
    if kind != TABLE:
        return 0.0
    lo, res, count = T[1], T[2], int(T[3])
    u = (x - lo) / res
    if u < 0.0 or u >= count - 1:
        return 0.0
    i = int(math.floor(u))
    return (T[4 + i + 1] - T[4 + i]) / res


@njit(cache=True, nogil=True)
def riser_near(T, x, tol):
    """True when a stair riser (a jump of H) lies within ``tol`` of x."""
    kind = int(T[0])
    if kind == STAIRCASE:
        x0, tread, count = T[1], T[2], int(T[3])
    elif kind == STAIRS:
        x0, tread, count = T[1], T[3], int(T[4])
    else:
        return False
    k = round((x - x0) / tread)
    if k < 0:
        k = 0
    if k > count - 1:
        k = count - 1
    return abs(x - (x0 + k * tread)) <= tol
