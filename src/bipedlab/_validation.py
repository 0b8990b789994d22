"""Input checks at the boundary of the library.

Every public function that takes user data calls one of these before the data reaches a
compiled kernel, so that bad input becomes a ``ValueError`` naming the field and the value,
never a silent NaN deep inside.
"""

from __future__ import annotations

import math

import numpy as np


def positive(field: str, value: float) -> float:
    """Return ``value`` as a float if it is finite and > 0, else raise naming ``field``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a positive number, got {value!r}") from None
    if not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"{field} must be a positive finite number, got {value!r}")
    return x


def nonnegative(field: str, value: float) -> float:
    """Return ``value`` as a float if it is finite and >= 0, else raise naming ``field``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a non-negative number, got {value!r}") from None
    if not math.isfinite(x) or x < 0.0:
        raise ValueError(f"{field} must be a non-negative finite number, got {value!r}")
    return x


def finite(field: str, value: float) -> float:
    """Return ``value`` as a float if it is finite, else raise naming ``field``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{field} must be a finite number, got {value!r}")
    return x


def vector(field: str, value, n: int) -> np.ndarray:
    """Return ``value`` as a contiguous float64 array of shape ``(n,)``, all finite."""
    arr = np.ascontiguousarray(value, dtype=np.float64)
    if arr.shape != (n,):
        raise ValueError(f"{field} must have shape ({n},), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{field} must be finite, got {arr.tolist()}")
    return arr


def batch(field: str, value, n: int) -> np.ndarray:
    """Return ``value`` as a contiguous float64 array of shape ``(N, n)``, all finite."""
    arr = np.ascontiguousarray(value, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != n:
        raise ValueError(f"{field} must have shape (N, {n}), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{field} must be finite; row {bad[0]} holds {arr[bad[0]].tolist()}")
    return arr


def stance(value) -> int:
    """Return the physical stance-leg index (0 or 1), else raise naming ``stance``."""
    if value not in (0, 1) or isinstance(value, bool):
        raise ValueError(f"stance must be 0 or 1 (the physical leg in support), got {value!r}")
    return int(value)


def count(field: str, value, minimum: int = 1) -> int:
    """Return ``value`` as an int if it is a whole number (int or numpy integer, not bool) >= ``minimum``;
    a TypeError naming ``field`` for another type (2.5 or "3" is not silently truncated or parsed), a
    ValueError below ``minimum``. A float is refused even where it is whole (50.0), as numpy refuses it
    for a size and ``range`` for a count: the message says so and names ``int(...)``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        whole = (isinstance(value, float | np.floating) and math.isfinite(value) and float(value).is_integer())
        hint = (f" (a float, even a whole one, is not a count, as for numpy's sizes: pass int({field}) = "
                f"{int(value)})") if whole else ""  # fmt: skip
        raise TypeError(f"{field} must be an integer, got {value!r}{hint}")
    if value < minimum:
        what = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
        raise ValueError(f"{field} must be {what}, got {value!r}")
    return int(value)


def rng(field: str, value) -> np.random.Generator:
    """Return the random generator ``value`` stands for, as numpy's ``default_rng`` reads a seed (numpy's
    SPEC 7 convention): a whole number >= 0 (the same draws on every run), a ``numpy.random.SeedSequence``
    or ``BitGenerator`` (a generator seeded from it), a ``numpy.random.Generator`` (itself: its stream
    is drawn from, so two calls given one generator draw two different sequences, as numpy's functions
    do), or None (fresh entropy from the operating system: different draws each run). Anything else is a
    TypeError naming ``field`` (a float, even whole, a string, a bool; numpy's ``default_rng`` refuses
    them too, in words naming neither the field nor the value), a negative number a ValueError."""
    accepted = ("a non-negative integer, a numpy SeedSequence or Generator, or None (fresh entropy), as "
                "numpy.random.default_rng takes a seed;")
    if value is None:
        return np.random.default_rng()
    if isinstance(value, np.random.Generator):
        return value
    if isinstance(value, np.random.SeedSequence | np.random.BitGenerator):
        return np.random.default_rng(value)
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field} must be {accepted} got {value!r}")
    if value < 0:
        raise ValueError(f"{field} must be {accepted} got {value!r}")
    return np.random.default_rng(int(value))


def model(field: str, value):
    """Return ``value`` if it is a :class:`bipedlab.models.description.BipedModel`, else a TypeError
    naming ``field`` (a name is looked up with ``bipedlab.models.get``, which the message says)."""
    from .models.description import BipedModel

    if not isinstance(value, BipedModel):
        hint = (f" (bipedlab.models.get({value!r}) is the model of that name)"
                if isinstance(value, str) else "")
        raise TypeError(f"{field} must be a BipedModel, got {value!r}{hint}")
    return value
