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
    ValueError below ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field} must be an integer, got {value!r}")
    if value < minimum:
        what = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
        raise ValueError(f"{field} must be {what}, got {value!r}")
    return int(value)


def seed(field: str, value) -> int:
    """Return a random generator's seed: a whole number >= 0 (numpy's ``default_rng``), else raise
    naming ``field`` (TypeError for another type, ValueError below 0)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field} must be a non-negative integer (a random generator's seed), got {value!r}")
    if value < 0:
        raise ValueError(f"{field} must be a non-negative integer (a random generator's seed), got {value!r}")
    return int(value)


def model(field: str, value):
    """Return ``value`` if it is a :class:`bipedlab.models.description.BipedModel`, else a TypeError
    naming ``field`` (a name is looked up with ``bipedlab.models.get``, which the message says)."""
    from .models.description import BipedModel

    if not isinstance(value, BipedModel):
        hint = (f" (bipedlab.models.get({value!r}) is the model of that name)"
                if isinstance(value, str) else "")
        raise TypeError(f"{field} must be a BipedModel, got {value!r}{hint}")
    return value
