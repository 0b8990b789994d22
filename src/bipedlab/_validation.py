"""Input checks at the boundary of the library.

Every public function that takes user data calls one of these before the data reaches a
compiled kernel, so that bad input becomes a ``ValueError`` naming the field and the value,
never a silent NaN deep inside.
"""

from __future__ import annotations

import math

import numpy as np


def _not_bool(field: str, value, what: str) -> None:
    """Refuse a bool where a number is asked: ``float(True)`` is 1.0, so ``duration=True`` ran a second
    without a word (D169); numpy's bool too, which is no ``bool`` to ``isinstance``, and an array of
    bools (``np.array(True)``: ``float`` of it is 1.0 as well; review17)."""
    if isinstance(value, bool | np.bool_) or (isinstance(value, np.ndarray) and value.dtype == np.bool_):
        raise ValueError(f"{field} must be {what}, got {value!r} (a bool is not a number here)")


def positive(field: str, value: float) -> float:
    """Return ``value`` as a float if it is finite and > 0, else raise naming ``field``."""
    _not_bool(field, value, "a positive number")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a positive number, got {value!r}") from None
    if not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"{field} must be a positive finite number, got {value!r}")
    return x


def nonnegative(field: str, value: float) -> float:
    """Return ``value`` as a float if it is finite and >= 0, else raise naming ``field``."""
    _not_bool(field, value, "a non-negative number")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a non-negative number, got {value!r}") from None
    if not math.isfinite(x) or x < 0.0:
        raise ValueError(f"{field} must be a non-negative finite number, got {value!r}")
    return x


def finite(field: str, value: float) -> float:
    """Return ``value`` as a float if it is finite, else raise naming ``field``."""
    _not_bool(field, value, "a finite number")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{field} must be a finite number, got {value!r}")
    return x


def _floats(field: str, value, what: str) -> np.ndarray:
    """``value`` as a contiguous float64 array; numpy's own words for a value that is not numbers
    ("could not convert string to float: 'abc'") named no field, so they are said with it."""
    try:
        return np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{field} must be {what}, got {value!r} ({err})") from None


def vector(field: str, value, n: int) -> np.ndarray:
    """Return ``value`` as a contiguous float64 array of shape ``(n,)``, all finite."""
    arr = _floats(field, value, f"{n} numbers")
    if arr.shape != (n,):
        raise ValueError(f"{field} must have shape ({n},), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{field} must be finite, got {arr.tolist()}")
    return arr


def batch(field: str, value, n: int) -> np.ndarray:
    """Return ``value`` as a contiguous float64 array of shape ``(N, n)``, all finite."""
    arr = _floats(field, value, f"rows of {n} numbers")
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
        whole = isinstance(value, float | np.floating) and math.isfinite(value) and float(value).is_integer()
        hint = (f" (a float, even a whole one, is not a count, as for numpy's sizes: pass int({field}) = "
                f"{int(value)})") if whole else ""  # fmt: skip
        raise TypeError(f"{field} must be an integer, got {value!r}{hint}")
    if value < minimum:
        what = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
        raise ValueError(f"{field} must be {what}, got {value!r}")
    return int(value)


def rng(field: str, value) -> np.random.Generator:
    """Return the random generator ``value`` stands for, as numpy's ``default_rng`` reads a seed (numpy's SPEC
    7 convention): a whole number >= 0 (the same draws on every run), a non-empty list or tuple of them (the
    entropy numpy's ``SeedSequence`` pools, as ``default_rng([run, repeat])``), a
    ``numpy.random.SeedSequence`` or ``BitGenerator`` (a generator seeded from it), a
    ``numpy.random.Generator`` (itself: its stream is drawn from, so two calls given one generator draw two
    different sequences, as numpy's functions do), or None (fresh entropy from the operating system: different
    draws each run). Anything else is a TypeError naming ``field`` (a float, even whole, a string, a bool;
    numpy's ``default_rng`` refuses them too, in words naming neither the field nor the value), a negative
    number a ValueError."""
    accepted = ("a non-negative integer (or a non-empty list of them), a numpy SeedSequence or Generator, "
                "or None (fresh entropy), as numpy.random.default_rng takes a seed;")
    if value is None:
        return np.random.default_rng()
    if isinstance(value, np.random.Generator):
        return value
    if isinstance(value, np.random.SeedSequence | np.random.BitGenerator):
        return np.random.default_rng(value)
    if isinstance(value, list | tuple):
        whole = [isinstance(v, int | np.integer) and not isinstance(v, bool) for v in value]
        if not value or not all(whole):
            raise TypeError(f"{field} must be {accepted} got {value!r}")
        if min(value) < 0:
            raise ValueError(f"{field} must be {accepted} got {value!r}")
        return np.random.default_rng([int(v) for v in value])
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field} must be {accepted} got {value!r}")
    if value < 0:
        raise ValueError(f"{field} must be {accepted} got {value!r}")
    return np.random.default_rng(int(value))


def walks_instead(model) -> str:
    """What walks ``model`` (a :class:`~bipedlab.models.description.BipedModel` or a name), for a refusal
    to say what to use instead: the gaits (and their terrains) and the default controller that the
    scenario registry holds for the catalogue biped it walks as (:func:`bipedlab.models.base_of`), or,
    for a biped that walks as none, a controller of one's own."""
    from . import scenario
    from .models import base_of

    name = getattr(model, "name", model)
    base = base_of(name)
    c = scenario.combinations().get(base)
    if not c or not c["gaits"]:
        return (f"{name!r} walks as no catalogue biped: simulate it with a controller of your own "
                "(docs/guide/your-own-controller.md)")  # fmt: skip
    gaits = ", ".join(f"{g} ({'/'.join(t)})" for g, t in c["gaits"].items())
    walks_as = "" if base == name else f", walking as {base}"
    noun = "gait" if len(c["gaits"]) == 1 else "gaits"
    return (f"What walks {name!r}{walks_as}: {noun} {gaits} under controller {c['controller']} "
            f"(bipedlab walk --model {name if base == name else 'FILE'}; "
            f"Scenario(model={name!r}))")  # fmt: skip


def stair_rows(field: str, model_name: str, what: str) -> None:
    """Refuse ``model_name`` where no stair design is tabulated for it at any tread (the stair tables,
    :data:`bipedlab.gaits.stair_designs.STAIR_TABLE`, hold the two Tzafestas bipeds' and the rows a model
    of one's own was given with ``register_stair_designs``): a ValueError naming ``field``, the biped, what
    needs the rows (``what``), how to make them and what walks the biped instead. Not "the rise is
    beyond" the biped, as the per-rise refusal would say of a biped that has no rise at all."""
    from .gaits.stair_designs import STAIR_TABLE

    base = model_name.split("~")[0]
    held = sorted({k[0] for k in STAIR_TABLE})
    if base in held:
        return
    raise ValueError(
        f"{field} {model_name!r}: {what} is made from stair designs, and none is tabulated for {base!r} at "
        f"any tread (tabulated: {', '.join(held)}); a 5-link biped of one's own gets its rows from "
        f"bipedlab.gaits.design_stairs and register_stair_designs (docs/guide/adding-a-model.md, "
        f"\"Stairs for your own biped\"). {walks_instead(base)}"
    )


def model(field: str, value):
    """Return ``value`` if it is a :class:`bipedlab.models.description.BipedModel`, else a TypeError
    naming ``field`` (a name is looked up with ``bipedlab.models.get``, which the message says)."""
    from .models.description import BipedModel

    if not isinstance(value, BipedModel):
        hint = (f" (bipedlab.models.get({value!r}) is the model of that name)"
                if isinstance(value, str) else "")
        raise TypeError(f"{field} must be a BipedModel, got {value!r}{hint}")
    return value


def model_like(field: str, value):
    """Return ``value`` if it is a model (a :class:`~bipedlab.models.BipedModel`, or an object with
    its ``joints`` and ``n_links``), else a TypeError naming ``field``, as :func:`model`: a catalogue
    name given where a controller takes the model was an AttributeError from inside (``'str' object
    has no attribute 'joints'``)."""
    if hasattr(value, "joints") and hasattr(value, "n_links"):
        return value
    hint = f" (bipedlab.models.get({value!r}) is the model of that name)" if isinstance(value, str) else ""
    raise TypeError(f"{field} must be a BipedModel, got {value!r}{hint}")
