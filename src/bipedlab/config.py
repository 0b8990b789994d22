"""Walk settings from a TOML file: the command-line options of ``bipedlab walk`` as keys.

A config file is a flat TOML table whose keys are the fields of
:class:`bipedlab.scenario.Scenario` (``model``, ``controller``, ``bandwidth`` ...), with
``lambda`` accepted for ``bandwidth`` (the option is ``--lambda``) and ``out`` for the output
directory; ``controller_options`` and ``gait_options`` are sub-tables. Unknown keys, wrong
types and out-of-range values are errors that name the key and what is accepted.

``model`` is a catalogue name, a model file (``model = "my-biped.toml"``, a path relative to the
config file) or the model itself, inline: a ``[model]`` table holding what a model file holds
(:mod:`bipedlab.models.files`); a file or table is read, checked and registered under its name,
and the scenario names it.

Examples
--------
>>> settings = parse_settings({"model": "tzafestas-small", "lambda": 100, "steps": 4})
>>> settings.scenario.bandwidth, settings.scenario.steps, settings.out
(100.0, 4, None)
>>> parse_settings({"stepz": 4})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: unknown key 'stepz' in the walk settings; accepted: model, controller, lambda, bandwidth, ...
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from . import models as _models
from .scenario import Scenario

__all__ = ["WalkSettings", "accepted_keys", "load", "parse_settings"]

#: Keys of a walk config besides the scenario's own fields.
_EXTRA = ("lambda", "out")


@dataclass(frozen=True)
class WalkSettings:
    """A validated scenario, the output directory (None: the default) and the raw table read."""

    scenario: Scenario
    out: str | None = None
    source: str | None = None  # the config file's path
    table: dict = field(default_factory=dict)  # the file's contents, echoed into summary.json


def accepted_keys() -> list[str]:
    """Every key a walk config may hold, in the order the help lists them."""
    fields = Scenario.fields()
    return fields[:2] + ["lambda"] + fields[2:] + ["out"]


def parse_settings(table: Mapping, *, source: str | None = None) -> WalkSettings:
    """Validate a table of walk settings (a TOML file's contents, or the options).

    Raises
    ------
    ValueError
        Naming the key: unknown keys (with the accepted ones), wrong types, out-of-range
        values, ``lambda`` and ``bandwidth`` both given.
    """
    where = f" in {source}" if source else ""
    if not isinstance(table, Mapping):
        raise ValueError(f"the walk settings{where} must be a table, got {type(table).__name__}")
    accepted = accepted_keys()
    data = _lift_terrain_options(dict(table), accepted, where)
    if "lambda" in data:
        if "bandwidth" in data:
            raise ValueError(f"give lambda or bandwidth{where}, not both (they are the same gain)")
        data["bandwidth"] = data.pop("lambda")
    if data.get("steps") is not None and data.get("duration") is not None:  # the duration won silently (D159)
        raise ValueError(f"give steps or duration{where}, not both (got steps {data['steps']!r} and duration "
                         f"{data['duration']!r}): the walk is counted in one of them")
    out = data.pop("out", None)
    if out is not None and not isinstance(out, str):
        raise ValueError(f"out must be a directory path (a string){where}, got {out!r}")
    if "model" in data and not (isinstance(data["model"], str) and _models.known(data["model"])):
        # a model file (relative to the config file) or an inline [model] table: read, checked and
        # registered, and the scenario names it (bipedlab.models.resolve)
        data["model"] = _models.resolve(data["model"], relative_to=source).name
    listed = _listed_stairs(data)
    if listed and "steps" not in data and "duration" not in data:  # a staircase given stair by stair
        data["steps"] = listed
    try:
        scenario = Scenario.from_mapping(data)
    except ValueError as err:
        raise ValueError(f"{err}{where}") from None
    return WalkSettings(scenario, out, source, dict(table))


def _listed_stairs(data) -> int | None:
    """The number of stairs of a staircase listed stair by stair (``stair_height = [0.05, -0.03, ...]``,
    ``--stair-height 0.05,-0.03,...``), or None: the stair gaits walk one stair per step, so such a walk's
    default length is the staircase's, not 20 steps (the default is validated with the rest, so a malformed
    list is refused by its own field)."""
    if data.get("terrain") != "stairs":
        return None
    rise = data.get("stair_height")
    if isinstance(rise, str) and "," in rise:
        return len(rise.split(","))
    if isinstance(rise, list | tuple) and len(rise) > 1:
        return len(rise)
    return None


def _lift_terrain_options(data: dict, accepted, where) -> dict:
    """Move a registered terrain's option written at the top level (``slope = 0.05``) into
    ``terrain_options``; any other unknown key is an error naming it and the accepted ones."""
    from . import terrain_registry

    known = terrain_registry.options()
    for key in list(data):
        if key in accepted:
            continue
        if key not in known:
            extra = ", ".join(sorted(set(known) - set(accepted)))
            raise ValueError(f"unknown key {key!r} in the walk settings{where}; accepted: "
                             f"{', '.join(accepted)} (and a terrain's option: {extra})")  # fmt: skip
        table = data.setdefault("terrain_options", {})
        if not isinstance(table, Mapping):
            break  # Scenario names the malformed table
        if key in table:
            raise ValueError(f"terrain option {key!r} given twice{where} (at the top level and in "
                             f"[terrain_options])")  # fmt: skip
        data["terrain_options"] = {**table, key: data.pop(key)}
    return data


def load(path) -> WalkSettings:
    """Read and validate a TOML walk config (a name ending ``.json``: the same keys as a JSON object).

    Raises
    ------
    ValueError
        The file is missing, not TOML (or JSON), or holds an invalid setting (see :func:`parse_settings`).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ValueError(f"cannot read config file {str(path)!r}: {err.strerror}") from None
    except UnicodeDecodeError as err:
        raise ValueError(
            f"config file {str(path)!r} is not UTF-8 text (byte {err.start}: {err.reason}); "
            "TOML files must be UTF-8"
        ) from None
    if path.suffix.lower() == ".json":  # the same keys as a JSON object, as a model file may be (D159)
        try:
            table = json.loads(text)
        except json.JSONDecodeError as err:
            raise ValueError(f"config file {str(path)!r} is not valid JSON: {err}") from None
        return parse_settings(table, source=str(path))
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        json_like = text.lstrip().startswith("{")
        hint = " (a JSON file is read as JSON when its name ends .json)" if json_like else ""
        raise ValueError(f"config file {str(path)!r} is not valid TOML: {err}{hint}") from None
    return parse_settings(table, source=str(path))
