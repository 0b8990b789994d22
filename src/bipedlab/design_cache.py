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

The rest of a walk of one's own biped is made ready here too (:func:`prepare_walk`, what ``bipedlab walk``
calls, docs/decisions.md D102 (ownbiped2)): on flat ground the ``tzafestas`` gait walks at its base's
settings, or at the nearest point of a small grid of settings that walks it clean (:func:`flat_settings`);
and every walk is first walked on the nominal model, so that one that would slip, lift a foot or end early
is refused before it, naming the step, the time and the limit (:func:`violation`). The robust designs
(``--robust-design``), searched for the catalogue bipeds only, are refused by name. That check walks the
walk as ``bipedlab walk`` does (its contact events ending it): where the plant is the nominal model (no
uncertainty) its result is the walk itself, bit for bit, and is walked, not simulated again
(:func:`ready_walk`); gait options the user gave are walked as given, the check's finding said (D110
(ownreuse)).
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

__all__ = ["cache_dir", "design_key", "rows_for", "stair_designs_for", "ensure_stairs", "DesignRefused",
           "prepare_walk", "ready_walk", "ReadyWalk", "users_options", "flat_settings", "dry_run",
           "violation", "FLAT_GRID"]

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
    row, another the two rows 1 cm apart around it (the table interpolates between them); for a listed
    staircase, also every whole centimetre between two successive rises of one sign (D102 (ownbiped2))."""
    rows = set()
    for r in rises:
        cm = float(r) * 100.0
        if abs(cm - round(cm)) < 1e-6:
            rows.add(round(cm) / 100.0)
        else:
            rows |= {math.floor(cm) / 100.0, math.ceil(cm) / 100.0}
    # A listed staircase: the mixed plans try each step with the designs between its rise and the one
    # before (halfway, and the rows 1 cm about it: gaits/mixed_staircase.py), which must be rows of the
    # table, as the catalogue's are; every whole centimetre between two successive rises of one sign.
    rises = [float(r) for r in rises]
    for a, b in zip(rises[:-1], rises[1:], strict=True):
        if a * b > 0.0:
            lo, hi = sorted((a, b))
            cms = range(math.ceil(lo * 100.0 - 1e-6), math.floor(hi * 100.0 + 1e-6) + 1)
            rows |= {c / 100.0 for c in cms}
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
    a file of their key exists, or joined from the files of each rise designed alone where all are found
    and their rows 1 cm apart walk the midpoint (:func:`_from_singles`), else designed (``designer``,
    default :func:`bipedlab.gaits.design_stairs`); with ``cache``, written there.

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
    designs, hit = None, False
    if path is not None and len(rises) > 1:
        designs, hit = _from_singles(model, rises, tread, source, log, designer)
    if designs is None:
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
    return designs, path, hit


def _from_singles(model, rises, tread, source, log, designer):
    """The rows at ``rises`` joined from each rise's own design (read from its cache file, else designed
    alone and cached: a staircase's rows are then shared with the walks of each rise and of other
    staircases), and whether all were read: (StairDesigns or None, bool). None where a rise is refused
    alone (the set is then designed together: :func:`~bipedlab.gaits.design_stairs` may reach it from
    another row of the set) or where two rows 1 cm apart do not walk their midpoint (the set's design mends
    such a gap)."""
    from . import models
    from .gaits.stair_homotopy import StairDesigns, _unwalked_midpoints

    found, read = [], True
    for r in rises:
        one, _, hit = stair_designs_for(model, [r], tread, log=log, designer=designer)
        read = read and hit
        if one.refused or one.gaps or len(one.designs) != 1:
            return None, False
        found.append(one.designs[0])
    joined = StairDesigns(model.name, source, float(tread), tuple(sorted(found, key=lambda d: d.rise)))
    gaps = _unwalked_midpoints(model, models.get(source), joined, log)
    return (None, False) if gaps else (joined, read)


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


# -- the rest of a walk of one's own biped: flat ground's settings and the check before the walk ---------
#: Flat ground for a model of one's own walks the ``tzafestas`` gait at its base's settings
#: (``scenario.TZAFESTAS_WALK``); where they do not walk it clean, the settings of this grid, nearest the
#: base's first (in steps of the grid), until one does. Measured (D102 (ownbiped2)): 4 of 8 copies of
#: tzafestas-small within x0.7-1.3 per segment slip just after the first impact at the base's settings
#: (the stance foot's normal force falls to 5-50 N); each walks 20 steps clean at 12-19 of these 108.
FLAT_GRID = {
    "step_time": (0.35, 0.4, 0.45, 0.5),  # s, the nominal step time T (Tzafestas §4.1)
    "swing_fraction": (0.5, 0.6, 0.7),  # of T, the swing hip's swing
    "q_h": (0.3, 0.4, 0.5),  # rad, the swing hip at touchdown
    "q_k": (0.2, 0.3, 0.4),  # rad, the swing knee at touchdown
}


def _clean(result, steps) -> bool:
    """The walk made its steps (or its duration), every impact admissible, no contact event but touchdowns."""
    from .sim.result import EventKind

    done = result.status.success
    made = steps is None or result.n_steps == steps
    quiet = all(e.kind in (EventKind.TOUCHDOWN, EventKind.EXCHANGE) for e in result.events)
    return done and made and quiet and all(i.admissible for i in result.impacts)


def _nominal(scenario):
    """The scenario on its nominal model (uncertainty 0): what the gait was made for."""
    return dataclasses.replace(scenario, uncertainty=0.0) if scenario.uncertainty else scenario


def dry_run(scenario):
    """The scenario walked on its nominal model with every contact event recorded (not stopped at)."""
    return _nominal(scenario).run(contact="record")


def _check(scenario):
    """The scenario walked on its nominal model as ``bipedlab walk`` walks it: a slip, a lift-off, an
    inadmissible impact or a penetration ends it (``contact="stop"``, the simulator's default). Until such
    an event it is :func:`dry_run`'s walk, bit for bit (the flag only stops the run: measured on 8 walks of 4
    model files, D110 (ownreuse)), so it is clean exactly where the dry run is; and with no uncertainty it
    is the walk itself (:func:`_as_walk`)."""
    return _nominal(scenario).run()


def _as_walk(scenario, result):
    """:func:`_check`'s result as the walk's own: where the plant is the nominal model (no uncertainty) the
    walk is that very simulation; else None (the perturbed plant is simulated by the walk)."""
    return result if scenario.uncertainty == 0.0 else None


def _words(scenario, result) -> str:
    """:func:`violation` of :func:`_check`'s ``result``: read on the dry run (every event recorded, the
    worst friction over the whole walk), which is ``result`` itself where nothing stopped it."""
    return violation(result if result.status.success else dry_run(scenario), scenario.mu)


def violation(result, mu) -> str:
    """The first thing wrong with a walk (:func:`dry_run`'s), in words naming the limit: the first contact
    event (its step, its time and what it measured), an inadmissible impact (Chevallereau et al. 2004,
    eq. (20)), or the status where the walk ended early."""
    import numpy as np

    from .sim.result import EventKind

    bad = [e for e in result.events if e.kind not in (EventKind.TOUCHDOWN, EventKind.EXCHANGE)]
    if bad:
        e = bad[0]
        at = f"at step {e.step + 1} (t = {e.time:.3f} s)"
        if e.kind == EventKind.SLIP:
            ft, fn = result.reaction[:, 0], result.reaction[:, 1]
            ok = np.isfinite(fn) & (fn > 0.0)
            need = float(np.max(np.abs(ft[ok]) / fn[ok])) if ok.any() else math.inf
            return (f"the stance foot slips {at}: the reaction leaves the friction cone (needs |F_t|/F_n up "
                    f"to {need:.3g}, mu = {mu:g}; least normal force {float(np.min(fn[ok])):.3g} N)")
        if e.kind == EventKind.LIFTOFF:
            return f"the stance foot lifts off {at} (vertical reaction {e.value:.3g} N, must stay > 0)"
        if e.kind == EventKind.INADMISSIBLE_IMPACT:
            return (f"an impact is inadmissible {at} (Chevallereau et al. 2004, eq. (20); margin "
                    f"{e.value:.3g})")
        if e.kind == EventKind.SCUFF:
            n = sum(1 for b in bad if b.kind == EventKind.SCUFF)
            return (f"the swing foot scuffs the ground {at}, {-e.value * 1000.0:.2g} mm below its surface (a "
                    f"contact the simulator does not model: the foot passes through; {n} scuff"
                    f"{'s' if n > 1 else ''} in the walk, no other contact event)"
                    if n == len(bad) else
                    f"the swing foot scuffs the ground {at}, {-e.value * 1000.0:.2g} mm below its surface, "
                    f"and {len(bad) - n} other contact events follow")  # fmt: skip
        return f"{e.kind.name.lower().replace('_', ' ')} {at} (value {e.value:.3g})"
    if any(not i.admissible for i in result.impacts):
        k = next(k for k, i in enumerate(result.impacts) if not i.admissible)
        return f"impact {k + 1} is inadmissible (Chevallereau et al. 2004, eq. (20))"
    return f"it ends early ({result.status.name.lower()} after {result.n_steps} steps: {result.message})"


def flat_settings(scenario):
    """The ``tzafestas`` gait's settings that walk ``scenario`` (flat ground, a model of one's own) clean on
    its nominal model: ``{}`` where its base's do, else the :data:`FLAT_GRID` point nearest the base's that
    does (its steps, or its duration).

    Raises
    ------
    DesignRefused
        Neither the base's settings nor any of the grid walk it; the message names what fails at the base's.
    """
    return _flat_search(scenario)[0]


def _flat_search(scenario):
    """:func:`flat_settings`'s point, with the clean walk (:func:`_check`) that chose it: (point, Result)."""
    import itertools

    from . import models
    from .scenario import TZAFESTAS_WALK

    base = models.base_of(scenario.model)
    steps = None if scenario.duration is not None else scenario.steps
    first = _check(scenario)
    if _clean(first, steps):
        return {}, first
    own = TZAFESTAS_WALK[base]
    grid = [dict(zip(FLAT_GRID, p, strict=True)) for p in itertools.product(*FLAT_GRID.values())]

    def spacing(k):
        v = FLAT_GRID[k]
        return (max(v) - min(v)) / (len(v) - 1) if len(v) > 1 else 1.0

    def distance(point):  # in steps of the grid from the base's settings; rounded, so that ties keep the
        return round(sum(abs(v - own[k]) / spacing(k) for k, v in point.items()), 9)  # grid's order

    for point in sorted(grid, key=distance):
        if all(abs(v - own[k]) < 1e-12 for k, v in point.items()):
            continue  # the base's own settings, walked above
        try:
            r = _check(dataclasses.replace(scenario, gait_options=point))
        except ValueError:  # no touchdown at these settings (the gait's own refusal): the next point
            continue
        if _clean(r, steps):
            return point, r
    words = ", ".join(f"{k} {v[0]:g}-{v[-1]:g}" for k, v in FLAT_GRID.items())
    raise DesignRefused(f"no flat-ground gait for {scenario.model}: the tzafestas gait at {base}'s settings "
                        f"does not walk it ({_words(scenario, first)}), nor do any of the "
                        f"{len(grid)} settings tried ({words}; design_cache.FLAT_GRID){_YOURS}")  # fmt: skip


#: Said with a refusal of bipedlab's own settings: the user's are walked.
_YOURS = "; gait options of your own (a config file's gait_options) are walked as given"
#: Gait options that pick one of bipedlab's designs rather than set the gait: a walk with only these is still
#: bipedlab's (the stair rows designed for the model; the landing feedback, which checks its own plan).
_DESIGN_FLAGS = frozenset(("landing_feedback", "robust_design"))


def users_options(scenario) -> dict:
    """The gait options of ``scenario`` that set the gait (the user's), :data:`_DESIGN_FLAGS` left out."""
    return {k: v for k, v in (scenario.gait_options or {}).items() if k not in _DESIGN_FLAGS}


@dataclasses.dataclass(frozen=True)
class ReadyWalk:
    """A walk made ready by :func:`ready_walk`.

    Attributes
    ----------
    scenario : Scenario
        The scenario to walk (flat ground's settings put into its ``gait_options``).
    result : Result or None
        The walk itself, simulated by the check (:func:`_check`: the nominal model is the plant, the contact
        events end it as in any walk): walk it instead of simulating it again. None where the walk was not
        simulated (a catalogue model, or a perturbed plant: ``uncertainty`` > 0).
    finding : str or None
        Where the user's gait options do not walk clean on the nominal model, what the check found
        (:func:`violation`): the walk is walked as asked, and this is said before it.
    """

    scenario: object
    result: object = None
    finding: str | None = None


def prepare_walk(scenario, *, cache=True, notice=None, log=None):
    """A walk of a model of one's own made ready, as ``bipedlab walk`` makes it: the scenario to walk
    (:func:`ready_walk`'s, without the simulated walk)."""
    return ready_walk(scenario, cache=cache, notice=notice, log=log).scenario


def ready_walk(scenario, *, cache=True, notice=None, log=None) -> ReadyWalk:
    """A walk of a model of one's own made ready, as ``bipedlab walk`` makes it.

    On stairs (the ``tzafestas-stairs`` gait) the table rows it lacks are designed or read from the cache
    (:func:`ensure_stairs`); on flat ground (the ``tzafestas`` gait, no gait options given) the settings
    are its base's or the nearest of :data:`FLAT_GRID` that walks it (:func:`flat_settings`, put into the
    scenario's ``gait_options``). Then the walk is checked on the nominal model, walked as the walk walks it
    (:func:`_check`), so that a gait bipedlab chose that would fail during the walk is refused before it:
    every design and setting bipedlab makes for its own bipeds is checked on them, and one that is not clean
    (a slip, a lift-off, a scuff, a trip, an inadmissible impact, an early end) is no walk to show. Gait
    options the user gave (:func:`users_options`) are the user's walk: walked as given, the check's finding
    kept in ``finding`` and said (``notice``); the walk ends with its own status and events. Where the plant
    is the nominal model the check's simulation is the walk (``result``, D110 (ownreuse)). A catalogue
    model's scenario is returned as it is, nothing simulated.

    Raises
    ------
    DesignRefused
        A stair row refused, no flat setting, or bipedlab's nominal walk not clean (naming the step, the
        time and the limit: :func:`violation`).
    """
    from . import models

    if scenario.model not in models.registered():
        return ReadyWalk(scenario)
    model = models.get(scenario.model)
    gait = scenario.gait_name()
    if gait == "tzafestas-stairs" and (scenario.gait_options or {}).get("robust_design"):
        from .gaits.stair_envelope import ROBUST_DESIGNS

        held = ", ".join(sorted({k[0] for k in ROBUST_DESIGNS}))
        raise DesignRefused(f"robust_design (--robust-design): the designs robust to Tzafestas et al.'s "
                            f"Table III 45 % corners are searched for the catalogue bipeds only ({held}: "
                            f"stair_envelope.ROBUST_DESIGNS); none is made for a model of one's own "
                            f"({model.name}, walking as {models.base_of(model)}): walk its stairs without it "
                            f"(the rows designed for it), or search one with "
                            f"bipedlab.gaits.stair_envelope.search_robust")  # fmt: skip
    if scenario.terrain == "stairs" and gait == "tzafestas-stairs":
        rise = scenario.stair_height
        rises = rise if isinstance(rise, tuple) else (rise,)
        ensure_stairs(model, rises, scenario.stair_tread, cache=cache, notice=notice, log=log)
    if gait == "tzafestas" and not scenario.gait_options:
        point, r = _flat_search(scenario)
        if point:
            scenario = dataclasses.replace(scenario, gait_options=point)
            if notice is not None:
                notice(f"{model.name} does not walk clean at {models.base_of(model)}'s flat-ground "
                       f"settings; walking it at " + ", ".join(f"{k} = {v:g}" for k, v in point.items())
                       + " (design_cache.FLAT_GRID, the nearest that walks it clean)")  # fmt: skip
        return ReadyWalk(scenario, _as_walk(scenario, r))  # flat_settings walked it clean already
    r = _check(scenario)
    steps = None if scenario.duration is not None else scenario.steps
    if _clean(r, steps):
        return ReadyWalk(scenario, _as_walk(scenario, r))
    what = "stairs " + (", ".join(f"{h:+g}" for h in scenario.stair_height)
                        if isinstance(scenario.stair_height, tuple) else f"{scenario.stair_height:+g} m")
    where = what if scenario.terrain == "stairs" else f"terrain {scenario.terrain}"
    found = _words(scenario, r)
    yours = users_options(scenario)
    if not yours:
        raise DesignRefused(f"{model.name} would not walk {where} with the {gait} gait (checked on its "
                            f"nominal model before the walk): {found}{_YOURS}")  # fmt: skip
    if notice is not None:
        given = ", ".join(f"{k} = {v!r}" for k, v in sorted(yours.items()))
        notice(f"note: with the gait options given ({given}) {model.name} does not walk {where} clean on its "
               f"nominal model: {found}; walked as asked (bipedlab refuses only the settings it chooses)")
    return ReadyWalk(scenario, _as_walk(scenario, r), found)
