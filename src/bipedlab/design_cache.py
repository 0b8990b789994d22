"""Stair designs for a model of your own, designed once and kept on disk.

``bipedlab walk --model my-biped.toml --terrain stairs --stair-height 0.10`` needs a stair-table row
for the model at that rise and tread; a model read from a file has none. :func:`ensure_stairs` designs
the rows (:func:`bipedlab.gaits.design_stairs`: the catalogue biped's design continued to the model's
parameters, seconds to a minute or more a rise), registers them
(:func:`bipedlab.gaits.register_stair_designs`) and keeps them in a cache file, so that the next walk of
the same model reads them back instead of designing them again.

A cache file is keyed by a hash (:func:`design_key`) of everything the design depends on: the model's
physical parameters (every segment's numbers, the joints, the swing frame, gravity; not its name, source
or notes), the source biped it is continued from, the rises of the rows, the tread and bipedlab's
version. Change any of them and the key changes. The cache directory is ``$BIPEDLAB_CACHE`` where set,
else the user's cache directory (``$XDG_CACHE_HOME/bipedlab`` or ``~/.cache/bipedlab`` on Linux,
``~/Library/Caches/bipedlab`` on macOS, ``%LOCALAPPDATA%\\bipedlab\\Cache`` on Windows); never the
package's own directory. A refusal is kept too (the design is deterministic): ``cache=False``
(``--no-design-cache``) designs again and writes nothing.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import sys
from pathlib import Path

from ._version import __version__

__all__ = ["cache_dir", "design_key", "rows_for", "stair_designs_for", "ensure_stairs", "DesignRefused"]

#: The cache file's layout (bumped when it changes: an old file is then designed again, not misread).
FORMAT = 1


class DesignRefused(ValueError):
    """No stair design for the model at a rise asked: the message holds the design's own words."""


def cache_dir() -> Path:
    """Where the designs are kept: ``$BIPEDLAB_CACHE``, else the platform's user cache directory."""
    env = os.environ.get("BIPEDLAB_CACHE")
    if env:
        return Path(env).expanduser()
    if sys.platform == "win32":
        root = os.environ.get("LOCALAPPDATA") or str(Path.home() / "AppData" / "Local")
        return Path(root) / "bipedlab" / "Cache"
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / "bipedlab"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "bipedlab"


def _physics(model) -> dict:
    """The model's parameters that its dynamics read (its name, source, notes and angle names left out)."""
    m = model.to_mapping()
    return {k: m[k] for k in ("legs", "torso", "joints", "swing_frame", "gravity")}


def design_key(model, rises, tread, source) -> str:
    """The cache key of the rows at ``rises`` (m) and ``tread`` (m) for ``model`` continued from ``source``
    (a catalogue name): a SHA-256 of the model's physical parameters, the source, the rises, the tread and
    bipedlab's version and the designer's revision (``stair_homotopy.REVISION``: a design change between
    releases makes its designs again)."""
    from .gaits.stair_homotopy import REVISION

    data = dict(format=FORMAT, version=__version__, revision=REVISION, source=str(source),
                physics=_physics(model), rises=sorted(round(float(r), 6) for r in rises),
                tread=round(float(tread), 6))  # fmt: skip
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def rows_for(rises) -> tuple:
    """The table rows (whole centimetres, m) a walk of ``rises`` reads: a whole-centimetre rise its own
    row, another the two rows 1 cm apart around it (the table interpolates between them)."""
    rows = set()
    for r in rises:
        cm = float(r) * 100.0
        if abs(cm - round(cm)) < 1e-6:
            rows.add(round(cm) / 100.0)
        else:
            rows |= {math.floor(cm) / 100.0, math.ceil(cm) / 100.0}
    return tuple(sorted(r for r in rows if r != 0.0))


def _to_json(designs) -> dict:
    return dict(
        format=FORMAT,
        bipedlab=__version__,
        model=designs.model,
        source=designs.source,
        tread=designs.tread,
        designs=[dataclasses.asdict(d) for d in designs.designs],
        refused=[[float(r), why] for r, why in designs.refused.items()],
        gaps=[[a, b, why] for (a, b), why in designs.gaps.items()],
    )


def _from_json(data, model):
    """The designs of a cache file, renamed to ``model`` (the key does not hold the name)."""
    from .gaits.stair_homotopy import ContinuedDesign, StairDesigns

    if data.get("format") != FORMAT:
        raise ValueError(f"cache format {data.get('format')!r}, not {FORMAT}")
    designs = tuple(
        ContinuedDesign(**{**d, "model": model.name, "row": tuple(d["row"]), "path": tuple(d["path"])})
        for d in data["designs"]
    )
    return StairDesigns(model.name, data["source"], float(data["tread"]), designs,
                        {float(r): why for r, why in data["refused"]},
                        {(float(a), float(b)): why for a, b, why in data["gaps"]})  # fmt: skip


def stair_designs_for(model, rises, tread, *, cache=True, log=None, designer=None):
    """The designs of ``model`` at ``rises`` (whole centimetres) and ``tread``: read from the cache where
    a file of their key exists, else designed (``designer``, default
    :func:`bipedlab.gaits.design_stairs`) and, with ``cache``, written there.

    Returns
    -------
    (StairDesigns, Path or None, bool)
        The designs, the cache file (None without ``cache``), and whether they were read from it.
    """
    from .gaits.stair_homotopy import _source_for, design_stairs

    source = _source_for(model, None).name
    key = design_key(model, rises, tread, source)
    path = cache_dir() / "stair-designs" / f"{key}.json" if cache else None
    if path is not None and path.is_file():
        try:
            return _from_json(json.loads(path.read_text(encoding="utf-8")), model), path, True
        except (OSError, ValueError, KeyError, TypeError) as err:  # unreadable or another layout: design
            if log is not None:
                log(f"the cached design {path} is unreadable ({err}); designing again")
    designs = (designer or design_stairs)(model, list(rises), tread, log=log)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(_to_json(designs), indent=1), encoding="utf-8")
            os.replace(tmp, path)  # whole or not at all: another walk never reads half a file
        except OSError as err:
            if log is not None:
                log(f"the design was not cached ({path}: {err.strerror})")
            path = None
    return designs, path, False


def ensure_stairs(model, rises, tread, *, cache=True, notice=None, log=None, designer=None):
    """Make the stair gaits walk ``model`` at ``rises`` and ``tread``: the table rows it lacks designed (or
    read from the cache) and registered.

    Parameters
    ----------
    notice : callable, optional
        Told, in a sentence, what is being done (designing, read from the cache).
    log : callable, optional
        The design's own progress lines.

    Raises
    ------
    DesignRefused
        A row the walk needs could not be designed; the message holds the design's words.
    """
    from .gaits import stair_designs as SD
    from .gaits.stair_homotopy import register_stair_designs

    tread = float(tread)
    level = [r for r in rises if abs(float(r)) < SD._NEAR - 1e-9]  # the near-level bound, 1 cm
    if level:  # the catalogue's near-level steps are held touchdowns of their own table (NEAR_LEVEL, D69)
        raise DesignRefused(f"no stair design for {model.name} at rise {level[0]:g} m: within 1 cm of "
                            "level ground the stair gaits walk held touchdowns of the catalogue's own table, "
                            "which design_stairs does not continue to another biped (rises from 0.01 m "
                            "either way)")  # fmt: skip
    need = rows_for(rises)
    missing = tuple(r for r in need if SD._key(model.name, r, tread) not in SD.STAIR_TABLE)
    if not missing:
        return None
    words = ", ".join(f"{r:+.2f}" for r in missing)
    if notice is not None:
        notice(f"{model.name} has no stair design at rise {words} m, tread {tread:g} m: "
               + ("looking in the cache, else designing it" if cache else "designing it")
               + " (bipedlab.gaits.design_stairs; seconds to a minute or more a rise)")  # fmt: skip
    try:
        designs, path, hit = stair_designs_for(model, missing, tread, cache=cache, log=log, designer=designer)
    except ValueError as err:  # the model has no source to continue from, or a rise is not a stair row
        raise DesignRefused(f"no stair design for {model.name}: {err}") from None
    if notice is not None:
        where = f" (cache {path})" if path is not None else ""
        notice(("read from the cache" if hit else "designed") + f": {len(designs.designs)} of {len(missing)} "
               f"rows{where}")  # fmt: skip
    if designs.designs:
        register_stair_designs(model, designs)
    refused = {r: why for r, why in designs.refused.items() if r in missing}
    if refused:
        detail = "; ".join(f"{r:+.2f} m: {why}" for r, why in sorted(refused.items()))
        again = " (a cached refusal: --no-design-cache designs again)" if hit else ""
        raise DesignRefused(f"no stair design for {model.name} at tread {tread:g} m{again}: {detail}")
    return designs
