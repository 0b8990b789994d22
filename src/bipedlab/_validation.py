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
