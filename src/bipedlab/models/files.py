"""Models as files: a biped written in TOML or JSON, read, checked and registered by name.

A model file is one of two kinds (docs/guide/adding-a-model.md, "A model file"):

* **a catalogue model with changes**: ``base = "tzafestas-small"`` and, per segment, the numbers
  that differ (``[torso] mass = 20.0``; ``[thigh]`` changes the thigh of both legs, ``[leg1.thigh]``
  the thigh of leg 1 only);
* **a full description**: ``legs``, ``torso``, ``joints`` (and ``swing_frame``, ``gravity`` ...)
  as :class:`~bipedlab.models.BipedModel` takes them; :meth:`BipedModel.to_mapping` writes one.

Every field is checked where it is read: an unknown key, a wrong type, a non-finite number, a
mass, length or inertia that is not positive, a centre of mass beyond its link are refused with
the file, the field and the value named. A model read from a file is registered under its name
(``name = ...``, else the file's stem): :func:`bipedlab.models.get` returns it, and the walk's
gaits, controllers and defaults are its *base*'s (the catalogue model it changes, or for a full
description the catalogue biped of the same structure whose leg is nearest in length).

Examples
--------
>>> from bipedlab import models
>>> m = models.from_mapping({"name": "heavy-small", "base": "tzafestas-small", "torso": {"mass": 16.0}})
>>> m.torso.mass, m.legs[0][1].mass, models.base_of("heavy-small")
(16.0, 5.28, 'tzafestas-small')
>>> models.from_mapping({"name": "x", "base": "tzafestas-small", "torso": {"mass": -1.0}})
Traceback (most recent call last):
...
ValueError: model 'x': torso.mass = -1.0: must be a positive finite number (kg)
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from .description import BipedModel, Joint, Segment

__all__ = ["load", "from_mapping", "register", "resolve", "base_of", "registered", "is_model_file",
           "to_toml", "SUFFIXES"]  # fmt: skip

#: The file kinds a model may be written in (by suffix).
SUFFIXES = (".toml", ".json")
#: A segment's numbers and their units (the fields of :class:`Segment`).
SEGMENT_FIELDS = {"mass": "kg", "length": "m", "com": "m", "inertia": "kg m^2"}
#: Top-level keys of each kind of file.
_COMMON = ("name", "base", "source", "notes", "gravity")
_FULL = _COMMON + ("legs", "torso", "joints", "swing_frame", "angle_names")
_JOINT_KEYS = ("name", "inner", "outer", "sign", "actuated")


@dataclass(frozen=True)
class _Registered:
    model: BipedModel
    base: str | None  # the catalogue model whose gaits, controllers and defaults it takes
    path: str | None  # the file it was read from


#: Models registered by name (from files, mappings or :func:`register`), beside the catalogue.
_OWN: dict[str, _Registered] = {}


# -- reading ------------------------------------------------------------------------------------
def is_model_file(spec) -> bool:
    """Whether ``spec`` (a --model value) names a file: it ends .toml or .json, or a file exists there."""
    if isinstance(spec, Path):
        return True
    if not isinstance(spec, str):
        return False
    return spec.lower().endswith(SUFFIXES) or Path(spec).is_file()


def load(path, *, register_it: bool = True) -> BipedModel:
    """Read a model file (TOML or JSON by suffix; another suffix is read as TOML), check every
    field and, unless ``register_it`` is false, register it under its name (:func:`register`).

    Raises
    ------
    ValueError
        The file is missing or unreadable, not TOML/JSON, or holds a bad field (named, with its
        value and the file).
    """
    if not isinstance(path, str | os.PathLike) or isinstance(path, bytes):
        # A model held in Python is from_mapping's (a dict) or register's (a BipedModel); pathlib's
        # "expected str, bytes or os.PathLike object" named neither.
        hint = " (a dict of fields: models.from_mapping)" if isinstance(path, Mapping) else ""
        raise ValueError(f"a model file's path must be a str or a Path, got {type(path).__name__} "
                         f"{path!r}{hint}")  # fmt: skip
    path = Path(path)
    where = f"model file {str(path)!r}"
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ValueError(f"cannot read {where}: {err.strerror}") from None
    except UnicodeDecodeError as err:
        raise ValueError(f"{where} is not UTF-8 text (byte {err.start}: {err.reason})") from None
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(text, parse_constant=lambda c: float(c))  # NaN/Infinity: refused below
        except json.JSONDecodeError as err:
            raise ValueError(f"{where} is not valid JSON: {err}") from None
    else:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"{where} is not valid TOML: {err}") from None
    return from_mapping(data, default_name=path.stem, where=where, path=str(path), register_it=register_it)


def from_mapping(data, *, default_name=None, where=None, path=None, register_it: bool = True) -> BipedModel:
    """A model from plain data (a TOML table, a JSON object, :meth:`BipedModel.to_mapping`'s result),
    every field checked; registered under its name unless ``register_it`` is false.

    Parameters
    ----------
    data : mapping
        ``base`` plus per-segment changes, or a full description (``legs``, ``torso``, ``joints``).
    default_name : str, optional
        The name where ``data`` gives none (a file's stem).
    where : str, optional
        What to call the data in errors (a file); default ``model 'NAME'``.
    path : str, optional
        The file it came from (kept with the registration, shown by ``bipedlab models``).
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"{where or 'a model'} must be a table of fields, got {type(data).__name__}")
    name = data.get("name", default_name)
    if name is None:
        raise ValueError(f"{where or 'a model'}: name is missing (the name the model is registered under)")
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"{where or 'a model'}: name = {name!r}: must be a non-empty string")
    where = where or f"model {name!r}"
    ctx = _Context(where)
    if register_it:  # a name it is registered under: not a catalogue one (read alone, any name is data)
        _check_name(ctx, name)
    full = any(k in data for k in ("legs", "joints"))
    accepted = _FULL if full else None
    if full:
        for key in data:
            if key not in accepted:
                raise ValueError(f"{where}: unknown key {key!r} in a full description; accepted: "
                                 f"{', '.join(accepted)}")  # fmt: skip
        model, base = _full(ctx, data, name)
    elif "base" in data:
        model, base = _changed(ctx, data, name)
    else:
        raise ValueError(f"{where}: give base = a catalogue model (with per-segment changes) or a full "
                         f"description (legs, torso, joints); it has neither (keys: "
                         f"{', '.join(map(str, data)) or 'none'})")  # fmt: skip
    if register_it:
        register(model, base=base, path=path)
    return model


class _Context:
    """Where the data came from, for the errors."""

    def __init__(self, where):
        self.where = where

    def error(self, field, value, what) -> ValueError:
        return ValueError(f"{self.where}: {field} = {value!r}: {what}")

    def string(self, field, value) -> str:
        if not isinstance(value, str):
            raise self.error(field, value, f"must be a string, not {type(value).__name__}")
        return value

    def table(self, field, value) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.error(field, value, f"must be a table, not {type(value).__name__}")
        return value

    def number(self, field, value, *, unit="", positive=True) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(field, value, f"must be a number, not {type(value).__name__}")
        x = float(value)
        bound = "a positive" if positive else "a non-negative"
        if not math.isfinite(x) or (x <= 0.0 if positive else x < 0.0):
            raise self.error(field, value, f"must be {bound} finite number" + (f" ({unit})" if unit else ""))
        return x

    def integer(self, field, value) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(field, value, f"must be an integer, not {type(value).__name__}")
        return value


def _check_name(ctx, name):
    from . import names

    if "~" in name:
        raise ctx.error("name", name, "must not hold '~' (bipedlab names a perturbed copy NAME~...)")
    if name in names():
        raise ctx.error("name", name, f"is a catalogue model's name; give your model its own (the catalogue: "
                                      f"{', '.join(names())})")  # fmt: skip


def _segment_numbers(ctx, prefix, table, seg: Segment | None) -> dict:
    """The numbers of one segment table, checked (unknown keys and the com on the link included)."""
    own = {"name"} if seg is None else set()
    for key in table:
        if key not in SEGMENT_FIELDS and key not in own:
            raise ValueError(f"{ctx.where}: unknown key {key!r} in {prefix}; accepted: "
                             f"{', '.join([*sorted(own), *SEGMENT_FIELDS])}")  # fmt: skip
    values = {}
    for key, unit in SEGMENT_FIELDS.items():
        if key in table:
            values[key] = ctx.number(f"{prefix}.{key}", table[key], unit=unit, positive=key != "com")
        elif seg is not None:
            values[key] = getattr(seg, key)
        else:
            raise ValueError(f"{ctx.where}: {prefix}.{key} is missing (a segment gives mass, length, com "
                             f"and inertia)")  # fmt: skip
    if values["com"] > values["length"] * (1.0 + 1e-12):
        raise ctx.error(f"{prefix}.com", values["com"],
                        f"lies beyond the link: 0 <= com <= {prefix}.length = {values['length']:g} "
                        f"(m, from the segment's lower end)")  # fmt: skip
    return values


def _changed(ctx, data, name):
    """``base`` plus per-segment changes."""
    from . import get, names

    base_name = ctx.string("base", data["base"])
    if base_name not in names():
        raise ctx.error("base", base_name, f"is not a catalogue model; known: {', '.join(names())}")
    base = get(base_name)
    seg_names = [s.name for s in base.legs[0]]
    leg_keys = [f"leg{i}" for i in range(len(base.legs))]
    accepted = (*_COMMON, base.torso.name, *dict.fromkeys(seg_names), *leg_keys)
    for key in data:
        if key not in accepted:
            raise ValueError(f"{ctx.where}: unknown key {key!r}; accepted: {', '.join(accepted)} (the "
                             f"segments of {base_name}: {base.torso.name}, {', '.join(seg_names)}; "
                             f"leg0/leg1 for one leg)")  # fmt: skip
    changes = []  # (field, old, new) for the notes

    def change(seg, prefix, table):
        values = _segment_numbers(ctx, prefix, ctx.table(prefix, table), seg)
        for k, v in values.items():
            if v != getattr(seg, k):
                changes.append(f"{prefix}.{k} {getattr(seg, k):g} -> {v:g}")
        return Segment(seg.name, **values)

    legs = [list(leg) for leg in base.legs]
    for key in dict.fromkeys(seg_names):  # a segment name: both legs
        if key in data:
            for leg in legs:
                for k, seg in enumerate(leg):
                    if seg.name == key:
                        leg[k] = change(seg, key, data[key])
    for i, key in enumerate(leg_keys):  # legN.<segment>: leg N only, after the both-legs change
        if key in data:
            table = ctx.table(key, data[key])
            for sname in table:
                if sname not in seg_names:
                    raise ValueError(f"{ctx.where}: unknown segment {key}.{sname!s}; the legs of {base_name} "
                                     f"hold {', '.join(seg_names)}")  # fmt: skip
            for k, seg in enumerate(legs[i]):
                if seg.name in table:
                    legs[i][k] = change(seg, f"{key}.{seg.name}", table[seg.name])
    torso = base.torso
    if torso.name in data:
        torso = change(torso, torso.name, data[torso.name])
    gravity = ctx.number("gravity", data["gravity"], unit="m/s^2") if "gravity" in data else base.gravity
    if gravity != base.gravity:
        changes.append(f"gravity {base.gravity:g} -> {gravity:g}")
    source = (ctx.string("source", data["source"]) if "source" in data
              else f"{base_name} ({base.source}), changed")  # fmt: skip
    notes = ctx.string("notes", data["notes"]) if "notes" in data else (
        f"{base_name} with " + ("; ".join(changes) if changes else "no change"))
    model = replace(base, name=name, legs=tuple(tuple(leg) for leg in legs), torso=torso, gravity=gravity,
                    source=source, notes=notes)  # fmt: skip
    return model, base_name


def _full(ctx, data, name):
    """A full description (what :meth:`BipedModel.to_mapping` writes)."""
    from . import names

    for key in ("legs", "torso", "joints"):
        if key not in data:
            raise ValueError(f"{ctx.where}: {key} is missing (a full description gives legs, torso and "
                             f"joints)")  # fmt: skip
    legs_data = data["legs"]
    if not isinstance(legs_data, list) or len(legs_data) != 2:
        # a long list of the wrong length is said by its length: its repr (every segment's table) ran
        # to hundreds of characters
        what = "must be a list of two legs, each a list of segments foot -> hip"
        if isinstance(legs_data, list) and len(repr(legs_data)) > 80:
            raise ValueError(f"{ctx.where}: legs is a list of {len(legs_data)}: {what}")
        raise ctx.error("legs", legs_data, what)

    def segment(prefix, value):
        table = ctx.table(prefix, value)
        if "name" not in table:
            raise ValueError(f"{ctx.where}: {prefix}.name is missing")
        sname = ctx.string(f"{prefix}.name", table["name"])
        return Segment(sname, **_segment_numbers(ctx, prefix, table, None))

    legs = []
    for i, leg in enumerate(legs_data):
        if not isinstance(leg, list) or not leg:
            raise ctx.error(f"legs[{i}]", leg, "must be a non-empty list of segments (foot -> hip)")
        legs.append(tuple(segment(f"legs[{i}][{k}]", s) for k, s in enumerate(leg)))
    torso = segment("torso", data["torso"])
    joints_data = data["joints"]
    if not isinstance(joints_data, list):
        raise ctx.error("joints", joints_data, "must be a list of joints (the ground joint first)")
    joints = []
    for k, jd in enumerate(joints_data):
        prefix = f"joints[{k}]"
        jt = ctx.table(prefix, jd)
        for key in jt:
            if key not in _JOINT_KEYS:
                raise ValueError(f"{ctx.where}: unknown key {key!r} in {prefix}; accepted: "
                                 f"{', '.join(_JOINT_KEYS)}")  # fmt: skip
        for key in ("name", "outer"):
            if key not in jt:
                raise ValueError(f"{ctx.where}: {prefix}.{key} is missing")
        inner = jt.get("inner")  # absent (TOML) or null (JSON): the ground
        sign = ctx.integer(f"{prefix}.sign", jt.get("sign", 1))
        if sign not in (1, -1):
            raise ctx.error(f"{prefix}.sign", sign, "must be +1 or -1")
        actuated = jt.get("actuated", True)
        if not isinstance(actuated, bool):
            raise ctx.error(f"{prefix}.actuated", actuated, "must be true or false")
        joints.append(Joint(ctx.string(f"{prefix}.name", jt["name"]),
                            None if inner is None else ctx.integer(f"{prefix}.inner", inner),
                            ctx.integer(f"{prefix}.outer", jt["outer"]), sign, actuated))  # fmt: skip
    kw = {}
    if "swing_frame" in data:
        frame = data["swing_frame"]
        if (not isinstance(frame, list) or len(frame) != 2
                or any(isinstance(v, bool) or v not in (1, -1) for v in frame)):  # fmt: skip
            raise ctx.error("swing_frame", frame, "must be a pair of +1/-1, e.g. [1, -1]")
        kw["swing_frame"] = tuple(frame)
    if "gravity" in data:
        kw["gravity"] = ctx.number("gravity", data["gravity"], unit="m/s^2")
    for key in ("source", "notes"):
        if key in data:
            kw[key] = ctx.string(key, data[key])
    if "angle_names" in data:
        an = data["angle_names"]
        if not isinstance(an, list) or any(not isinstance(a, str) for a in an):
            raise ctx.error("angle_names", an, "must be a list of strings, one per link")
        kw["angle_names"] = tuple(an)
    try:
        model = BipedModel(name=name, legs=tuple(legs), torso=torso, joints=tuple(joints), **kw)
    except ValueError as err:  # the structure's own checks (joint indices, leg lengths ...)
        raise ValueError(f"{ctx.where}: {err}") from None
    if "angle_names" in kw and len(kw["angle_names"]) != model.n_links:
        raise ctx.error("angle_names", data["angle_names"], f"must name the {model.n_links} links")
    if "base" in data:
        base = ctx.string("base", data["base"])
        if base not in names():
            raise ctx.error("base", base, f"is not a catalogue model; known: {', '.join(names())}")
        if _structure(model) != _structure(_catalogue(base)):
            raise ctx.error("base", base, "has another structure (segments, joints or swing frame) than "
                                          "this description: its gaits do not apply")  # fmt: skip
    else:
        base = infer_base(model)
    return model, base


def _catalogue(name):
    from . import get

    return get(name)


def _structure(model):
    return (tuple(tuple(s.name for s in leg) for leg in model.legs), model.torso.name, tuple(model.joints),
            tuple(model.swing_frame))  # fmt: skip


def infer_base(model) -> str | None:
    """The catalogue model of ``model``'s structure (segment names, joints, swing frame) whose leg is
    nearest in length (in ratio), or None where none has its structure."""
    from . import names

    same = [_catalogue(n) for n in names() if _structure(_catalogue(n)) == _structure(model)]
    if not same:
        return None
    return min(same, key=lambda m: abs(math.log(m.leg_length / model.leg_length))).name


# -- the registry -------------------------------------------------------------------------------
def register(model: BipedModel, *, base: str | None = None, path: str | None = None) -> BipedModel:
    """Make ``model`` available by name beside the catalogue (:func:`bipedlab.models.get`, a
    :class:`~bipedlab.Scenario`'s ``model``, ``bipedlab walk --model``), walking as ``base`` walks
    (its controllers, gaits and defaults; None: inferred from the structure, :func:`infer_base`).

    Registering a name again replaces the model; the stair designs registered under that name for other
    parameters (rows, gaps, gait options: :func:`~bipedlab.gaits.stair_homotopy.unregister_stair_designs`)
    are dropped: they were designed for the old numbers.
    """
    if not isinstance(model, BipedModel):
        raise ValueError(f"register takes a BipedModel, got {type(model).__name__}")
    _check_name(_Context(f"model {model.name!r}"), model.name)
    old = _OWN.get(model.name)
    if old is not None and old.model != model:
        import sys

        homotopy = sys.modules.get("bipedlab.gaits.stair_homotopy")  # none registered if never imported
        if homotopy is not None:
            homotopy.unregister_stair_designs(model.name)
    _OWN[model.name] = _Registered(model, infer_base(model) if base is None else base, path)
    return model


def registered() -> dict:
    """{name: (base, path)} of the models registered beside the catalogue."""
    return {n: (r.base, r.path) for n, r in _OWN.items()}


def base_of(name) -> str:
    """The catalogue name whose gaits, controllers and defaults apply to model ``name`` (or a
    model): the name itself for a catalogue model, a registered model's base, the model's for a
    perturbed copy ``NAME~...``; a registered model without a base is its own."""
    name = getattr(name, "name", name)
    stem = name.split("~")[0]
    own = _OWN.get(stem)
    if own is not None:
        return own.base or stem
    return stem


def resolve(spec, *, relative_to=None) -> BipedModel:
    """The model ``spec`` names: a catalogue name, a registered one, a model file (a path ending .toml
    or .json, or an existing file; relative to ``relative_to`` where given) or a mapping (an inline
    ``[model]`` table). Files and mappings are read and registered.

    Raises
    ------
    ValueError
        Neither a known name nor a model file: the message names both (the known models and that no
        such file exists).
    """
    from . import get, names

    if isinstance(spec, Mapping):
        return from_mapping(spec, where=f"the [model] table{f' of {relative_to}' if relative_to else ''}")
    if isinstance(spec, BipedModel):
        return spec
    if not isinstance(spec, str | Path):
        raise ValueError(f"model must be a catalogue name, a model file or a table, got {spec!r}")
    if isinstance(spec, str) and (spec in names() or spec in _OWN):
        return get(spec)
    path = Path(spec)
    if relative_to is not None and not path.is_absolute():
        path = Path(relative_to).parent / path
    if is_model_file(spec) or path.is_file():
        if not path.is_file():
            raise ValueError(f"model {str(spec)!r}: no such model file ({str(path)!r} does not exist)")
        return load(path)
    own = f", {', '.join(_OWN)}" if _OWN else ""
    ends = " or ".join(SUFFIXES)
    raise ValueError(f"unknown model {spec!r}; known: {', '.join(names())}{own} (the catalogue), and no "
                     f"model file {str(path)!r} (a model file ends {ends})")  # fmt: skip


# -- writing ------------------------------------------------------------------------------------
def to_toml(model: BipedModel, *, name: str | None = None) -> str:
    """The model's full description (:meth:`BipedModel.to_mapping`) as a TOML file: what
    ``bipedlab models NAME --toml`` prints, a start for a file of your own. ``name``: the name to
    write (default the model's; a catalogue model's own name is refused when read back).

    Examples
    --------
    >>> import tomllib
    >>> from bipedlab import models
    >>> text = models.to_toml(models.get("rabbit"), name="my-rabbit")
    >>> models.from_mapping(tomllib.loads(text), register_it=False).legs == models.get("rabbit").legs
    True
    """
    m = model.to_mapping()
    if name is not None:
        m["name"] = name

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return repr(v)
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return json.dumps(v)  # a TOML basic string is a JSON string for these
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        raise TypeError(v)

    lines = [f"# {model.name}: {model.n_links} links (bipedlab.models.to_toml)"]
    for key in ("name", "source", "notes", "gravity", "swing_frame", "angle_names"):
        lines.append(f"{key} = {value(m[key])}")
    lines.append(f"torso = {value(m['torso'])}")
    lines.append("legs = [  # each leg foot -> hip; leg 0 stands first")
    for leg in m["legs"]:
        lines.append("  [" + ", ".join(value(s) for s in leg) + "],")
    lines.append("]")
    lines.append("joints = [  # the ground joint first (no inner: the ground)")
    lines += [f"  {value(j)}," for j in m["joints"]]
    lines.append("]")
    return "\n".join(lines) + "\n"
