"""The ``bipedlab`` command: a thin layer over the library.

Subcommands live in small functions; each parses its own arguments and calls the library.
"""

from __future__ import annotations

import argparse
import json
import re
import sys

import numpy as np

from . import __version__, models


def _floats(text: str, field: str) -> np.ndarray:
    try:
        values = np.array([float(v) for v in text.replace(" ", "").split(",") if v != ""])
    except ValueError:
        values = None
    if values is None or not np.isfinite(values).all():
        # Bad input: exit 2, as every usage error (exit 1 means "the walk ended early").
        print(f"bipedlab: error: {field} must be comma-separated finite numbers, got {text!r}",
              file=sys.stderr)  # fmt: skip
        raise SystemExit(2)
    return values


def _model_table(model) -> list[dict]:
    rows = []
    for leg_index, leg in enumerate(model.legs):
        for seg in leg:
            rows.append(dict(link=f"leg{leg_index}.{seg.name}", **_seg(seg)))
    rows.append(dict(link="torso", **_seg(model.torso)))
    return rows


def _seg(seg) -> dict:
    return dict(mass=seg.mass, length=seg.length, com=seg.com, inertia=seg.inertia)


def _print_table(rows: list[dict]) -> None:
    print(f"  {'link':<14}{'mass kg':>10}{'length m':>10}{'com m':>9}{'I kg m^2':>11}")
    for r in rows:
        print(f"  {r['link']:<14}{r['mass']:>10.4g}{r['length']:>10.4g}{r['com']:>9.4g}{r['inertia']:>11.4g}")


def cmd_models(args) -> int:
    if args.show is not None:
        if args.name is not None:
            print(f"bipedlab: error: give the model once (NAME {args.name!r} or --show {args.show!r})",
                  file=sys.stderr)  # fmt: skip
            return 2
        args.name = args.show
    if args.name is None:
        if args.json:
            out = [
                dict(name=n, source=models.get(n).source, links=_model_table(models.get(n)))
                for n in models.names()
            ]
            print(json.dumps(out, indent=2))
            return 0
        for name in models.names():
            m = models.get(name)
            print(f"{name}: {m.n_links} links, {m.n_inputs} actuated joints, {m.total_mass:.4g} kg")
            print(f"  source: {m.source}")
            _print_table(_model_table(m))
            if m.notes:
                print(f"  notes: {m.notes}")
            print()
        return 0
    try:
        model = models.resolve(args.name)  # a catalogue name or a model file (read and checked)
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    if args.toml:
        # a catalogue model is written under another name: its own is refused when read back
        own_name = f"my-{model.name}" if model.name in models.names() else None
        sys.stdout.write(models.to_toml(model, name=own_name))
        return 0
    n = model.n_links
    theta = _floats(args.state, "--state") if args.state else np.zeros(n)
    dtheta = _floats(args.rates, "--rates") if args.rates else np.zeros(n)
    for flag, values in (("--state", theta), ("--rates", dtheta)):
        if values.shape != (n,):  # named as the option, with the model's coordinates
            names = ", ".join(model.angle_names)
            print(f"bipedlab: error: {flag} must hold {n} numbers ({model.name}'s {names}), "
                  f"got {values.size}",
                  file=sys.stderr)  # fmt: skip
            return 2
    try:
        D = model.mass_matrix(theta, args.stance)
        G = model.gravity_vector(theta, args.stance)
        h = model.bias(theta, dtheta, args.stance) - G
        foot = model.swing_foot(theta, args.stance)
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    if not all(np.isfinite(a).all() for a in (D, G, h, foot)):
        # Finite angles and rates can still overflow (a rate of 1e200 squared): no NaN table.
        print(
            f"bipedlab: error: the dynamics of {model.name} overflow at --state {args.state!r} "
            f"--rates {args.rates!r} (non-finite D, h, G or foot position); give smaller values",
            file=sys.stderr,
        )
        return 2
    report = dict(
        name=model.name,
        source=model.source,
        coordinates=list(model.angle_names),
        theta=theta.tolist(),
        dtheta=dtheta.tolist(),
        stance=args.stance,
        mass_matrix=D.tolist(),
        h=h.tolist(),
        G=G.tolist(),
        input_matrix=model.input_matrix.tolist(),
        swing_foot=foot.tolist(),
        links=_model_table(model),
    )
    own = models.registered().get(model.name)
    if own is not None:  # a model of one's own: where it came from, what it walks as, all of it as data
        report.update(file=own[1], walks_as=own[0], notes=model.notes, description=model.to_mapping())
    if model.name.startswith("yang-kneeless"):
        from .models import yang

        report["yang_coefficients"] = {sup: yang.coefficients(model, sup) for sup in ("right", "left")}
        report["yang_exchange_coefficients"] = {
            ex: yang.exchange_coefficients(model, ex) for ex in ("right-to-left", "left-to-right")
        }
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    np.set_printoptions(precision=6, suppress=True, linewidth=120)
    print(f"{model.name}  ({model.source})")
    if own is not None:
        print(f"read from {own[1] or 'a mapping'}; walks as {own[0] or 'nothing of the catalogue'}"
              + (f"\nnotes: {model.notes}" if model.notes else ""))  # fmt: skip
    _print_table(report["links"])
    print(f"coordinates: {', '.join(model.angle_names)}   stance leg: {args.stance}")
    print(f"theta  = {theta}\ndtheta = {dtheta}")
    print(f"D(theta) =\n{D}")
    print(f"h(theta, dtheta) = {h}")
    print(f"G(theta) = {G}")
    print(f"E =\n{model.input_matrix}")
    print(f"swing foot (relative to stance foot) = {foot}")
    if model.name.startswith("yang-kneeless"):
        from .models import yang

        for support in ("right", "left"):
            coef = yang.coefficients(model, support)
            eq = "(19)" if support == "right" else "(21)"
            print(
                f"Yang eq. {eq}, {support} support: " + ", ".join(f"{k} = {v:.6g}" for k, v in coef.items())
            )
        for exchange, eq in (("right-to-left", "(20)"), ("left-to-right", "(22)")):
            coef = yang.exchange_coefficients(model, exchange)
            print(
                f"Yang eq. {eq}, {exchange} exchange: " + ", ".join(f"{k} = {v:.6g}" for k, v in coef.items())
            )
    return 0


def cmd_export_model(args) -> int:
    from . import _paths, export

    try:
        model = models.resolve(args.name)  # a catalogue name or a model file
        if args.out is not None:
            _paths.check_output_file(args.out, "--out")
        text = export.export(model, args.format, args.base)
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        from pathlib import Path

        Path(args.out).parent.mkdir(parents=True, exist_ok=True)  # as walk --out: a missing folder is made
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as err:
        print(f"bipedlab: error: cannot write {args.out!r}: {err.strerror}", file=sys.stderr)
        return 2
    T, _ = export.coordinate_map(model, args.format, args.base)
    print(
        f"wrote {args.out}: {model.name}, {args.format}, {args.base} base, joints "
        f"{', '.join(export.joint_names(model, args.base))} (q = T theta; bipedlab.export.coordinate_map)",
        file=sys.stderr,
    )
    return 0


def _progress(args):
    """A tqdm-compatible ``progress(iterable, desc=..., total=...)`` or None when it is off."""
    if not _progress_enabled(args):
        return None
    from functools import partial

    from tqdm import tqdm

    return partial(tqdm, leave=False)


def cmd_study(args) -> int:
    from . import studies

    if args.list or (args.name is None and not args.all):
        known = studies.names()
        if not known:
            print("no studies are registered yet")
        for name in known:
            st = studies.get(name)
            print(f"{name}: {st.title} ({st.paper})")
        return 0
    from . import _paths

    names = studies.names() if args.all else [args.name]
    for name in names:
        try:
            studies.get(name)
            if args.out is not None:  # checked before any study runs ("" refused, not the default)
                _paths.check_output_dir(args.out if not args.all else f"{args.out}/{name}", "--out")
        except ValueError as err:
            print(f"bipedlab: error: {err}", file=sys.stderr)
            return 2
    progress = _progress(args)
    failed = 0
    todo = progress(names, desc="studies", unit="study") if (progress and len(names) > 1) else names
    for name in todo:
        out = args.out if (args.out and not args.all) else (f"{args.out}/{name}" if args.out else None)
        res = studies.run(name, quick=args.quick, out=out, progress=progress)
        print(f"{name}: {len(res.rows)} rows -> {out or 'out/' + name}/results.json")
        for row in res.rows:
            print(f"  {row.quantity:<48} paper {row.paper!s:>10}  ours {row.ours!s:>10} {row.unit}")
        if res.passed is False:  # exit 1 said why: the study's acceptance and its own notes
            why = " ".join(str(n) for n in res.notes) or "see the rows above"
            print(f"bipedlab: study {name} did not meet its acceptance checks (exit 1): {why}",
                  file=sys.stderr)  # fmt: skip
        failed += res.passed is False
    return 1 if failed else 0


# -- report ----------------------------------------------------------------------------------
def cmd_report(args) -> int:
    from . import _paths, report

    try:
        _paths.check_output_file(args.out, "--out")
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    try:
        path, warnings = report.write_report(
            args.out, args.results, run_missing=not args.no_run, quick=not args.full, progress=_progress(args)
        )
    except OSError as err:
        print(f"bipedlab: error: cannot write the report {args.out!r}: {err.strerror}", file=sys.stderr)
        return 2
    for w in warnings:
        print(f"bipedlab: warning: {w}", file=sys.stderr)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0


def _add_report_parser(sub) -> None:
    p = sub.add_parser(
        "report",
        help="gather every study (and the last walk) into one self-contained HTML file",
        description="Read RESULTS/NAME/results.json of every registered study; a study without "
        "results is run first in its --quick form (--full: the full form; --no-run: listed as not "
        "run). RESULTS/walk (from 'bipedlab walk') is included when present.",
    )
    p.add_argument("--out", default="out/report.html", help="the HTML file (default out/report.html)")
    p.add_argument("--results", default="out", help="directory of the studies' results (default out)")
    p.add_argument("--no-run", action="store_true", help="do not run studies that have no results")
    p.add_argument("--full", action="store_true", help="run missing studies in full, not --quick")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_report)


# -- walk ------------------------------------------------------------------------------------
#: Options of ``bipedlab walk`` -> keys of the walk settings (bipedlab.config); None = not given.
_WALK_OPTIONS = {
    "model": "model",
    "controller": "controller",
    "bandwidth": "bandwidth",
    "gait": "gait",
    "uncertainty": "uncertainty",
    "pattern": "pattern",
    "seed": "seed",
    "terrain": "terrain",
    "steps": "steps",
    "duration": "duration",
    "mu": "mu",
    "control_period": "control_period",
    "out": "out",
}


def _progress_enabled(args) -> bool:
    return not getattr(args, "quiet", False) and sys.stdout.isatty()


def _walk_settings(args):
    """The config file's settings (validated on their own first, so an error names the file)
    overridden by the options given on the command line."""
    from . import config

    table: dict = {}
    loaded = None
    replaced = _walk_length(args)
    if args.config:
        loaded = config.load(args.config, drop=replaced)  # the file's length a flag replaces: not checked
        table = dict(loaded.table)
        if "model" in table:  # a model file (relative to the config) or [model] table: read and registered
            table["model"] = loaded.scenario.model
        if "lambda" in table:
            table["bandwidth"] = table.pop("lambda")
    for option, key in _WALK_OPTIONS.items():
        value = getattr(args, option)
        if value is not None:
            table[key] = value
    if getattr(args, "random_stairs", None) is not None and "terrain" not in table:
        table["terrain"] = "stairs"  # --random-stairs implies the staircase (its tread flag then belongs)
    timed = table.get("duration")
    if getattr(args, "random_stairs", None) is not None and isinstance(timed, int | float) \
            and not isinstance(timed, bool):
        # said in --random-stairs' words before the scenario's own stairs-and-duration refusal (D159)
        raise ValueError(f"--random-stairs draws one stair per step: give steps, not a duration (got "
                         f"duration {float(timed)!r})")  # fmt: skip
    # The terrains' own options (bipedlab.terrain_registry): a scenario field, or a key of
    # terrain_options (the config file's table updated, not replaced).
    from .scenario import Scenario
    from .terrain_registry import options as terrain_options

    fields = set(Scenario.fields())
    for name, opt in terrain_options().items():
        value = getattr(args, _TERRAIN_DEST + name, None)
        if value is None:
            continue
        _check_terrain_flag(opt, value, table.get("terrain", "flat"))
        if name in fields:
            table[name] = value
        else:
            own = table.get("terrain_options")
            table["terrain_options"] = {**(own if isinstance(own, dict) else {}), name: value}
    # the stair gait's flags (gaits/landing.py, stair_envelope; the mixed planner's descent family, D170)
    flags = {flag: True for flag in ("landing_feedback", "robust_design") if getattr(args, flag, False)}
    if getattr(args, "descent_family", None) is not None:
        flags["family"] = args.descent_family
    if flags:
        own = table.get("gait_options")
        table["gait_options"] = {**(own if isinstance(own, dict) else {}), **flags}
    merged = config.parse_settings(table)  # a pattern's name checked first: an unknown one is named so
    drawn = None
    if getattr(args, "random_stairs", None) is not None:  # the drawn staircase is the walk's rise list
        drawn = _random_rises(args, table, merged.scenario)
        table["stair_height"] = list(drawn)
        merged = config.parse_settings(table)
    _check_pattern(args, table)
    _check_stair_flags(args, merged.scenario)
    if drawn is not None and not args.quiet:  # said once every check has passed (review11)
        print(_random_words(args.random_stairs, merged.scenario, drawn, _descent_family(merged.scenario)))
    if loaded is None:
        return merged
    return config.WalkSettings(merged.scenario, merged.out, loaded.source, loaded.table)


def _walk_length(args) -> tuple:
    """The config file's keys the command line's walk length replaces: ``--steps`` replaces a file's
    ``duration`` and ``--duration`` its ``steps`` (a file's ``duration`` won over ``--steps`` given to
    override it; D159), left out before the file is checked (review13). Both flags together are refused (a
    duration won silently: ``--steps 4 --duration 0.3`` walked one step)."""
    steps, duration = getattr(args, "steps", None), getattr(args, "duration", None)
    if steps is not None and duration is not None:
        raise ValueError(f"give --steps or --duration, not both (got --steps {steps} and --duration "
                         f"{duration:g}): the walk is counted in one of them")  # fmt: skip
    return ("duration",) if steps is not None else ("steps",) if duration is not None else ()


#: ``--random-stairs`` kinds: :func:`bipedlab.gaits.mixed_staircase.random_staircase`'s (sign, step, flight)
#: for each, in the words of its :data:`~bipedlab.gaits.mixed_staircase.VERIFIED_DRAWS` (uniform draws, 1 cm
#: random walks, flights of both signs, one random walk of both signs).
RANDOM_STAIRS = {
    "descents": (-1, None, 4), "descent-walk": (-1, 0.01, 4), "climbs": (1, None, 4),
    "climb-walk": (1, 0.01, 4), "flights": (0, None, 4), "walk": (0, None, None),
}  # fmt: skip


def _random_rises(args, table, scenario) -> tuple:
    """The rises of ``--random-stairs KIND``: one stair per step of the walk, drawn by
    :func:`~bipedlab.gaits.mixed_staircase.random_staircase` over the range verified for the model at its
    tread (seeded by ``--seed``, 0 if not given), refused with its own words where that kind is not
    verified there (:func:`_random_words` says them, unless ``--quiet``)."""
    from .gaits.mixed_staircase import random_staircase

    kind = args.random_stairs
    if kind not in RANDOM_STAIRS:
        raise ValueError(f"--random-stairs must be one of {', '.join(RANDOM_STAIRS)}, got {kind!r}")
    if getattr(args, _TERRAIN_DEST + "stair_height", None) is not None or "stair_height" in table:
        raise ValueError("--random-stairs draws the rises: give it or --stair-height (stair_height), "
                         "not both")
    if table.get("terrain", "stairs") != "stairs":  # from --terrain or a config file's terrain
        raise ValueError(f"--random-stairs is a staircase: the terrain must be stairs, got "
                         f"{table['terrain']!r}")
    if scenario.duration is not None or scenario.steps is None:  # from --duration or a config file's
        raise ValueError(f"--random-stairs draws one stair per step: give steps, not a duration (got "
                         f"duration {scenario.duration!r})")
    sign, step, flight = RANDOM_STAIRS[kind]
    seed = 0 if scenario.seed is None else scenario.seed
    family = _descent_family(scenario)  # its own draws' range (CROUCHED_DESCENT_DEEPEST)
    if family is not None and (sign > 0 or flight is None):  # review20: named as given, not in Python's words
        given = (f"--descent-family {family}" if getattr(args, "descent_family", None) is not None else
                 f'the config file\'s [gait_options] family = "{family}"')  # fmt: skip
        what = {"climbs": "climbs", "climb-walk": "a random walk of climbs"}.get(kind, "a walk of both signs")
        raise ValueError(f"--random-stairs {kind} draws {what}, whose climbs are the stair table's, drawn "
                         f"without a family: {given} draws descents (--random-stairs descents or "
                         f"descent-walk); leave it out")  # fmt: skip
    try:
        by = {} if family is None else {"family": family}
        rises = random_staircase(scenario.model, scenario.stair_tread, scenario.steps, seed=seed, sign=sign,
                                 step=step, flight=flight, **by)  # fmt: skip
    except ValueError as err:
        if "range of your own" not in str(err):
            raise
        raise ValueError(f"{err} (in Python: bipedlab.gaits.mixed_staircase.random_staircase; here: "
                         "--stair-height with a list of your own rises)") from None
    return rises


def _descent_family(scenario):
    """The walk's descent family (``gait_options.family``: ``--descent-family`` or a config file's
    ``[gait_options] family``, D170), or None: the draws of ``--random-stairs`` and the planner take the
    same one (review18: a config file's family was planned but the rises drawn over the table's range)."""
    return dict(scenario.gait_options).get("family")


#: The longest random staircases verified (stairs): 50 at every verified (model, tread), 100 at
#: tzafestas-small's 0.362 m and tzafestas-human's 0.533 m (docs/planner.md, "Mixed staircases").
RANDOM_STAIRS_VERIFIED = 100


def _random_words(kind, scenario, rises, family=None) -> str:
    """What ``--random-stairs`` drew, as the options that give the same walk again (``--terrain stairs
    --stair-tread T --stair-height=...``, and ``--descent-family`` where the walk has one, from the flag or
    a config file), and a note past the lengths verified."""
    seed = 0 if scenario.seed is None else scenario.seed
    words = (f"bipedlab walk: --random-stairs {kind} (seed {seed}, {len(rises)} stairs): --terrain stairs "
             f"--stair-tread {scenario.stair_tread:g} --stair-height={','.join(f'{r:g}' for r in rises)}"
             + ("" if family is None else f" --descent-family {family}"))
    if len(rises) > RANDOM_STAIRS_VERIFIED:
        words += (f"\nbipedlab walk: note: random staircases are verified up to {RANDOM_STAIRS_VERIFIED} "
                  f"stairs; a longer one is planned the same way, and may be refused before the walk, naming "
                  f"its step")
    return words


def _check_terrain_flag(opt, value, terrain) -> None:
    """A terrain's flag given for a walk on another terrain (``--stair-height 0.05`` on flat ground)
    is refused, naming the flag and the terrain it belongs to: the walk would otherwise ignore it
    (a stair field) or name a ``terrain_options`` key the user never wrote. Its value is checked
    first, so that a bad value is named as such."""
    from .terrain_registry import owners

    opt.validate(value)
    mine = owners(opt.name)
    if not isinstance(terrain, str) or terrain in mine:
        return
    from .terrain_registry import terrain_names

    if terrain not in terrain_names():
        return  # an unknown terrain: the scenario names it and the known ones
    raise ValueError(f"{opt.flag} is an option of terrain {', '.join(mine)}, and this walk's terrain is "
                     f"{terrain!r} (add --terrain {mine[0]})")  # fmt: skip


def _check_pattern(args, table) -> None:
    """A perturbation pattern with no uncertainty is refused, naming both: ``--pattern`` chooses how
    ``--uncertainty E`` perturbs the plant (Tzafestas §4.4), and at the default E = 0 the plant is the
    exact model, so the walk would perturb nothing. ``--uncertainty 0`` given with it is walked as asked
    (the exact model, said so by the user)."""
    if "pattern" not in table or "uncertainty" in table:
        return
    given = (f"--pattern {args.pattern}" if args.pattern is not None
             else f"pattern = {table['pattern']!r} (in {args.config})")  # fmt: skip
    raise ValueError(f"{given} chooses how --uncertainty E perturbs the plant, and this walk gives no "
                     "--uncertainty (E = 0: the exact model, nothing perturbed); add --uncertainty E "
                     "(0.45: Table III's 45 %), or leave the pattern out")  # fmt: skip


def _stair_count_note(args, settings) -> str | None:
    """The one line that says a ``--stair-count`` (or a config's ``stair_count``) the walk does not use as
    given: a uniform flight below the walk's steps is raised to one stair more than them (the stair
    gaits walk a stair a step and design no landing: :func:`bipedlab.terrain_registry.flight_count`),
    and a rise list is the staircase as given, its count its length. None where the count is walked as
    given, or not given (the default is raised silently, as documented)."""
    from .terrain_registry import flight_count

    given = getattr(args, _TERRAIN_DEST + "stair_count", None)
    table = settings.table if settings.source else {}
    if given is not None:
        asked = f"--stair-count {given}"
    elif "stair_count" in table:
        asked = f"stair_count = {table['stair_count']} (in {settings.source})"
    else:
        return None
    sc = settings.scenario
    if sc.terrain != "stairs":
        return None
    if isinstance(sc.stair_height, tuple):
        return (f"note: {asked} is not used: a rise list (--stair-height) is the staircase as given, its "
                f"{len(sc.stair_height)} stairs")  # fmt: skip
    walked = flight_count(sc.stair_height, sc.stair_count, sc.steps)
    if walked == sc.stair_count:
        return None
    return (f"note: {asked} is raised to {walked} stairs, one more than the walk's {sc.steps} steps (a "
            "uniform flight has a stair for every step and one more)")


def _check_stair_flags(args, scenario) -> None:
    """``--landing-feedback``, ``--robust-design`` and ``--descent-family`` belong to the stair gait:
    elsewhere they are refused naming the flag, the gait and the terrain (not by the gait's factory's
    keyword error)."""
    for flag in ("landing_feedback", "robust_design", "descent_family"):
        if getattr(args, flag, None) not in (None, False) and scenario.gait_name() != "tzafestas-stairs":
            raise ValueError(
                f"--{flag.replace('_', '-')} is for stairs (--terrain stairs, gait tzafestas-stairs), not "
                f"gait {scenario.gait_name()!r} on terrain {scenario.terrain!r}"
            )
    if getattr(args, "descent_family", None) is not None:
        # the landing feedback and the robust designs are uniform flights' own designs: the family plans a
        # staircase of differing descents (review18: the gait's words named the option, not the flag)
        for flag in ("landing_feedback", "robust_design"):
            if getattr(args, flag, False):
                raise ValueError(f"--descent-family plans a staircase of differing descents; "
                                 f"--{flag.replace('_', '-')} walks a uniform flight's own design: give one")


def _print_walk_summary(s: dict, out=None) -> None:
    def num(v, fmt):
        return "n/a" if v is None else format(v, fmt)

    from .scenario import controller_scope

    sc = s["settings"]
    gains = f" (lambda = {sc['bandwidth']:g})" if controller_scope(sc["controller"])[2] else ""
    print(
        f"bipedlab walk: {sc['model']}, controller {sc['controller']}{gains}, "
        f"gait {s['gait']}, terrain {sc['terrain']}, uncertainty {sc['uncertainty']:g}"
    )
    rows = [
        ("status", s["status"]),
        ("steps", str(s["steps"])),
        ("duration", f"{num(s['duration'], '.3f')} s"),
        ("average tracking error", f"{num(s['average_tracking_error'], '.4g')} rad"),
        ("mean speed", f"{num(s['mean_speed'], '.3f')} m/s"),
        ("peak torque", f"{num(s['peak_torque'], '.4g')} N m"),
        ("cost of transport", num(s.get("cost_of_transport"), ".3f")),
        ("all impacts admissible", "yes" if s["all_impacts_admissible"] else "NO"),
    ]
    for name, value in rows:
        print(f"  {name:<24}{value}")
    if out is not None:
        print(f"  outputs in {out}/")


def _own_model_notice(scenario, args) -> None:
    """Say which file a model of one's own came from and which catalogue model it walks as."""
    own = models.registered().get(scenario.model)
    if own is None or args.quiet:
        return
    base, path = own
    print(f"bipedlab walk: model {scenario.model}" + (f" from {path}" if path else "")
          + (f", walking as {base} (its controllers, gaits and defaults)" if base else ""), file=sys.stderr)


def _no_base_hint(spec) -> str:
    """For a refused walk of a model file that walks as no catalogue model: why nothing drives it."""
    lost = [n for n, (base, path) in models.registered().items() if base is None and spec in (n, path)]
    if not lost:
        return ""
    return (f" ({lost[0]}: no catalogue model has its structure (segment names, joints, swing frame), so "
            "no gait or controller of bipedlab's is made for it; simulate it with your own: "
            "docs/guide/your-own-controller.md)")


def _own_walk(settings, args):
    """A model of one's own made ready to walk (bipedlab.design_cache.ready_walk): on stairs the table rows
    it lacks designed or read from the design cache and registered, on flat ground the gait's settings that
    walk it, and the walk checked on its nominal model, so that what would fail during the walk with the
    settings bipedlab chose is refused before it, a usage error (exit 2); gait options the user gave are
    walked as given, the check's finding said. (The settings with the scenario to walk, the walk itself
    where the check simulated it, else None: D110 (ownreuse).)"""
    import dataclasses

    from . import design_cache

    if settings.scenario.model not in models.registered():
        return settings, None

    def say(text):
        print(f"bipedlab walk: {text}", file=sys.stderr)

    log = None if args.quiet else (lambda line: say(f"  {line}"))
    cache = not args.no_design_cache
    ready = design_cache.ready_walk(settings.scenario, cache=cache, notice=say, log=log)
    return dataclasses.replace(settings, scenario=ready.scenario), ready.result


def _summary_first(summary: dict, *, animation: bool) -> None:
    """The result before the figures (D103): the table as soon as the walk is simulated."""
    _print_walk_summary(summary)
    print("  writing the figures" + (" and the animation" if animation else "") + " ...", flush=True)


def cmd_walk(args) -> int:
    from . import _limits
    from .gaits.region45 import corner_note
    from .walk import walk as walk_job

    out, summary = None, []  # set as the walk goes: what a Ctrl-C's message can say was written (review13)
    try:
        settings = _walk_settings(args)
        out = "out/walk" if settings.out is None else settings.out  # "" refused (before_walk), not defaulted
        _limits.before_walk(settings.scenario, out)  # output path, period, size: before any work
        _own_model_notice(settings.scenario, args)
        settings, simulated = _own_walk(settings, args)  # the walk itself, where its check simulated it
        count = _stair_count_note(args, settings)  # a stair count the walk does not use as given
        if count and not args.quiet:
            print(f"bipedlab walk: {count}")
        large = _uncertainty_note(settings.scenario)
        if large and not args.quiet:
            print(f"bipedlab walk: {large}")
        note = corner_note(settings.scenario)  # a perturbed stair walk against the 45 % claims
        if note and not args.quiet:
            print(f"bipedlab walk: {note}")
        done = walk_job(
            settings.scenario,
            out,
            config=settings if settings.source else None,
            simulated=simulated,
            animation=not args.no_animation,
            progress=_progress_enabled(args),
            on_summary=lambda s: (summary.append(True),
                                  None if args.quiet else _summary_first(s, animation=not args.no_animation)),
        )
    except ValueError as err:
        print(f"bipedlab: error: {_as_given(str(err))}{_no_base_hint(args.model)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:
        # Ctrl-C, said in one line, not a traceback (D159): while the walk was simulated, the walk so far
        # is written (walk.WalkInterrupted, D164); once its summary is out, its data files are, the figures
        # or the animation not finished; before (reading the settings, planning), nothing
        from .walk import WalkInterrupted

        if isinstance(err, WalkInterrupted):
            r = err.result
            t = float(r.t[-1]) if r.t.size else 0.0
            names = [p.name for p in err.files]
            wrote = (", ".join(n + (f" (status {r.status.name.lower()})" if n == "summary.json" else "")
                               for n in names)
                     + " of the walk so far " + ("were" if len(names) > 1 else "was") + f" written to {out}/"
                     if names else f"nothing was written to {out}/ (a second Ctrl-C)")  # fmt: skip
            if names and len(names) < 3:
                wrote += " (a second Ctrl-C stopped the writing)"
            said = (f" at t = {t:.3f} s, {r.n_steps} step(s) completed: {wrote}, no figure"
                    + (f" (an earlier walk's {', '.join(err.cleared)} removed)" if err.cleared else ""))
        elif summary:
            said = (f": summary.json, events.csv and result.npz were written to {out}/, the figures and the "
                    f"animation not finished")  # fmt: skip
        else:
            said = ": " + ("nothing was written" if out is None else f"nothing was written to {out}/") + (
                " (stopped before the walk was simulated, or at once by a second Ctrl-C)")
        print(f"bipedlab: walk interrupted (Ctrl-C){said}", file=sys.stderr)
        return INTERRUPTED
    if not args.quiet:
        print(f"  outputs in {out}/")
    if not done.success:
        r = done.result
        print(
            f"bipedlab: the walk ended early ({r.status.name.lower()}) after {r.n_steps} steps at "
            f"t = {r.duration:.3f} s: {_for_the_command(r.message)} The outputs up to that point are in "
            f"{out}/."
            + (f" ({note[len('note: '):]})" if note else "") + _pd_hint(settings.scenario),
            file=sys.stderr,
        )
        return 1
    return 0


def _as_given(message: str) -> str:
    """An error in the words the user wrote: the gain's field is ``bandwidth``, its option ``--lambda``
    and its config key ``lambda`` or ``bandwidth`` (``--lambda 0`` said only "bandwidth must be ...")."""
    if message.startswith("bandwidth must"):
        return "bandwidth (--lambda, lambda) " + message[len("bandwidth "):]
    return message


#: Beyond this ``--uncertainty`` a note says how large the perturbation is: Tzafestas §4.4's largest
#: is 200 % (E = 2), and ``--uncertainty 45`` (meaning 45 %) scales the masses by up to 46 (D159).
LARGE_UNCERTAINTY = 2.0


def _uncertainty_note(scenario) -> str | None:
    """A line for an uncertainty beyond :data:`LARGE_UNCERTAINTY`, where a percentage was likely meant."""
    e = scenario.uncertainty
    if e <= LARGE_UNCERTAINTY:
        return None
    return (f"note: --uncertainty {e:g} scales masses and inertias by factors in [1/{1 + e:g}, {1 + e:g}] "
            f"(E is a fraction: 0.45 is Table III's 45 %; Tzafestas §4.4 goes to 2, 200 %)")


def _for_the_command(message: str) -> str:
    """A status message in the command's words: the simulator's advice to "pass contact='record'" (or a
    larger ``max_log_bytes``) is an argument of the Python API that no walk option sets, so it is said
    as such."""
    import re

    def say(match):
        run = "run" if match.group(1) == "p" else "Run"
        return f"{run} it from Python with Scenario.run(contact='record')"

    message = re.sub(r"([Pp])ass contact='record'", say, message)
    # RECORDS_FULL's advice: no walk option sets max_log_bytes (review19).
    message = message.replace("Pass a larger `max_log_bytes`, or run shorter stretches.",
                              "Walk fewer steps, or run it from Python with a larger "
                              "Scenario.run(max_log_bytes=...).")  # fmt: skip
    return message.replace("Raise `mu`", "Raise `mu` (--mu)")


#: The control period local PD's literal gains need (Tzafestas §4.2; docs/reproductions/tzafestas.md).
PD_PERIOD = 2e-5


def _pd_hint(scenario) -> str:
    """For local PD at the default sampling, which ends every walk at once: the period it needs."""
    if scenario.controller != "pd" or scenario.control_period <= PD_PERIOD:
        return ""
    return (f" (local PD at the literal gains K_P = lambda^2, K_D = 2 lambda (Tzafestas §4.2) needs a "
            f"control period of about {PD_PERIOD:g} s; this walk's is {scenario.control_period:g} s: "
            f"try --control-period {PD_PERIOD:g})")  # fmt: skip


#: Namespace prefix of the terrains' options (their flags come from bipedlab.terrain_registry).
_TERRAIN_DEST = "terrain__"


def _cli_parse(flag: str, parse):
    """An argparse type from a terrain option's parse: a ValueError becomes a usage error."""

    def convert(text):
        try:
            return parse(text)
        except ValueError as err:
            # int's own words ("invalid literal for int() with base 10") are Python's, not the option's
            why = "expected a whole number" if parse is int else err
            raise argparse.ArgumentTypeError(f"invalid value {text!r}: {why}") from None

    convert.__name__ = flag.lstrip("-")
    return convert


def _walk_epilog() -> str:
    """Which controllers and gaits go with which model (the registries, now)."""
    from . import scenario

    lines = ["models and what walks them (default first):"]
    for model, c in scenario.combinations().items():
        ctrls = [c["controller"]] + [k for k in c["controllers"] if k != c["controller"]]
        gaits = ", ".join(f"{g} ({'/'.join(t)})" for g, t in c["gaits"].items())
        lines.append(f"  {model}: controllers {', '.join(ctrls)}; gaits {gaits or 'none'}")
    d = scenario.describe()
    lines.append("controllers:")
    lines += [f"  {k}: {v}" for k, v in d["controllers"].items()]
    lines.append("terrains:")
    lines += [f"  {k}: {v}" for k, v in d["terrains"].items()]
    return "\n".join(lines)


def _add_walk_parser(sub) -> None:
    from . import scenario
    from .terrain_registry import options as terrain_options
    from .terrain_registry import owners

    p = sub.add_parser(
        "walk",
        help="simulate a walk and write its figures, animation, events and summary (the main job)",
        description="Simulate one walk (default: tzafestas-small, computed torque lambda = 150, 20 steps "
        "on flat ground; each model walks under its paper's controller by default: rabbit under "
        "Chevallereau's time scaling, yang-kneeless under Yang's adaptive law) and write to --out: "
        "walk.gif (and walk.mp4 with ffmpeg), angles.png, errors.png, torques.png, com.png, stick.png, "
        "events.csv, result.npz, summary.json. Exit status 1 when the robot falls (outputs up to the "
        "fall written), 2 on bad input (a model, controller, gait and terrain that do not go together "
        "included).",
        epilog=_walk_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--config", help="TOML (or .json) file holding the same settings (options given here "
                   "override it)")  # fmt: skip
    p.add_argument(
        "--model",
        help=f"catalogue model ({', '.join(models.names())}) or a model file (.toml or .json, "
        "docs/guide/adding-a-model.md); default tzafestas-small",
    )
    p.add_argument(
        "--controller",
        help=f"controller (auto, {', '.join(scenario.controller_names())}); default auto: the model's "
        "(ct for the Tzafestas bipeds, time-scaling for rabbit, adaptive for yang-kneeless)",
    )
    p.add_argument(
        "--lambda", dest="bandwidth", type=float,
        help="gain lambda (K_P = lambda^2, K_D = 2 lambda); default 150 (sqrt(10) for yang-kneeless)",
    )  # fmt: skip
    p.add_argument(
        "--gait",
        help=f"gait (auto, {', '.join(scenario.gait_names())}); default auto: the model's for the terrain",
    )
    p.add_argument(
        "--landing-feedback", action="store_true",
        help="stairs up (gait tzafestas-stairs, uniform rise): measure the foot's place on its tread at "
        "each impact and time the step's fall to land back at the design's (docs/planner.md)",
    )  # fmt: skip
    p.add_argument(
        "--robust-design", action="store_true",
        help="stairs (gait tzafestas-stairs, uniform rise): the design searched with Table III's 45 %% "
        "corners in the objective, where one is tabulated (docs/planner.md, \"The torso corners\")",
    )  # fmt: skip
    from .gaits.mixed_staircase import FAMILIES

    p.add_argument(
        "--descent-family", choices=FAMILIES,
        help="stairs (gait tzafestas-stairs): plan every descent in this design family, not the stair "
        "table's (the climbs keep the table's designs); 'crouched' walks tzafestas-small's random descents "
        "at tread 0.362 m to -0.08 m and tzafestas-human's at 0.533 m from -0.015 to -0.10 m (with "
        "--random-stairs descents it draws over that range, with descent-walk tzafestas-small's to -0.08 m "
        "and tzafestas-human's from -0.015 to -0.11 m; docs/planner.md, D170, D174, D175, D178)",
    )  # fmt: skip
    p.add_argument("--uncertainty", type=float, help="plant perturbation E (0.45 = 45 %%), Tzafestas 4.4")
    from .models.uncertainty import PATTERNS

    p.add_argument("--pattern", help=f"perturbation pattern ({', '.join(PATTERNS)}; default heavy; random "
                   "needs --seed)")  # fmt: skip
    p.add_argument("--seed", type=int, help="seed of the random pattern, of --random-stairs and of any noise")
    p.add_argument("--terrain", help=f"terrain ({', '.join(scenario.terrain_names())}); default flat")
    for name, opt in terrain_options().items():
        p.add_argument(
            opt.flag, dest=_TERRAIN_DEST + name, type=_cli_parse(opt.flag, opt.parse), metavar=name.upper(),
            help=f"{opt.help or name} [terrain {', '.join(owners(name))}]",
        )  # fmt: skip
    p.add_argument(
        "--random-stairs", metavar="KIND",
        help=f"a seeded random staircase, one stair per step ({', '.join(RANDOM_STAIRS)}): rises drawn over "
        "the range verified for the model at its tread (docs/planner.md, 'At a glance'), seeded by --seed "
        "(default 0), printed; implies --terrain stairs",
    )  # fmt: skip
    p.add_argument("--steps", type=int, help="number of steps (default 20)")
    p.add_argument("--duration", type=float, help="simulated seconds (instead of --steps)")
    p.add_argument(
        "--mu", type=float,
        help="friction coefficient of the contact monitor (default 0.66; infinite for yang-kneeless and "
        "compass-gait; inf: infinite friction)",
    )  # fmt: skip
    p.add_argument(
        "--control-period", dest="control_period", type=float,
        help="controller sampling period, s (default 0.002; local PD at lambda^2 gains needs ~2e-5)",
    )  # fmt: skip
    p.add_argument("--out", help="output directory (default out/walk)")
    p.add_argument(
        "--no-design-cache", action="store_true",
        help="stairs for a model file: design its stair rows again and keep nothing (default: read and "
        "write them in $BIPEDLAB_CACHE, else the user cache directory, e.g. ~/.cache/bipedlab)",
    )  # fmt: skip
    p.add_argument("--no-animation", action="store_true", help="skip the GIF/MP4 (the slowest output)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary table")
    p.set_defaults(func=cmd_walk)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line (no usage dump), exit status 2, and that takes a
    value beginning with a minus and a digit as a value, not an option: argparse (before Python 3.13)
    reads only ``-0.05`` or ``-5`` as a negative number, so ``--stair-height -0.05,0.05`` (a rise list
    that starts down), ``--slope -5e-2`` or ``--state -0.1,0.2,...`` were refused as "expected one
    argument" (D124); ``-inf`` and ``-nan`` are values as well, refused by the option's own check
    (D159). No option of bipedlab's begins with a digit, ``inf`` or ``nan``."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # -inf and -nan are values too (float() reads them): "--mu -inf" was "expected one argument" (D159)
        self._negative_number_matcher = re.compile(r"^-(\.?\d|(inf|infinity|nan)$)", re.IGNORECASE)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="bipedlab",
        description="Simulate and control planar biped walking robots (Tzafestas 1996, "
        "Chevallereau 2004, Yang).",
    )
    parser.add_argument("--version", action="version", version=f"bipedlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _add_walk_parser(sub)
    p = sub.add_parser(
        "models", help="list the model catalogue, or evaluate one model's dynamics (a catalogue name or file)"
    )
    p.add_argument("name", nargs="?", help="model name or model file (omit to list the catalogue)")
    p.add_argument("--show", metavar="MODEL", help="the model to show: a catalogue name or a model file "
                   "(.toml/.json, docs/guide/adding-a-model.md), read and checked")  # fmt: skip
    p.add_argument("--toml", action="store_true",
                   help="print the model's full description as a model file (to start your own)")  # fmt: skip
    p.add_argument("--state", help="link angles theta, comma-separated (rad); default zeros")
    p.add_argument("--rates", help="link rates dtheta, comma-separated (rad/s); default zeros")
    p.add_argument("--stance", type=int, default=0, choices=(0, 1), help="physical leg in support")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_models)
    p = sub.add_parser(
        "export-model",
        help="write a catalogue model as MJCF or URDF for MuJoCo and Pinocchio",
        description="Write a planar model (x-z plane, z up, revolute joints about +y) of a catalogue "
        "biped; joint coordinates q = T theta, see bipedlab.export.coordinate_map.",
    )
    p.add_argument("name", help="model name (see 'bipedlab models') or model file")
    p.add_argument("--format", required=True, help="mjcf or urdf")
    p.add_argument(
        "--base", default="pinned", help="pinned (stance foot on a world hinge, default) or floating"
    )
    p.add_argument("--out", help="output file (default: standard output)")
    p.set_defaults(func=cmd_export_model)
    p = sub.add_parser("study", help="run a reproduction study of the papers (see --list)")
    p.add_argument("name", nargs="?", help="study name")
    p.add_argument("--list", action="store_true", help="list the studies")
    p.add_argument("--all", action="store_true", help="run every study")
    p.add_argument("--quick", action="store_true", help="the fast form (as CI runs it)")
    p.add_argument("--out", help="output directory (default out/NAME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_study)
    _add_report_parser(sub)
    # -- sweep (bipedlab.sweep.cli owns its parser and runner) --
    from .sweep import cli as sweep_cli

    sweep_cli.add_parser(sub)
    from .analysis import cli as analysis_cli  # bipedlab analyze path (Chevallereau §IV-V)

    analysis_cli.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 0
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe met here, inside the handler below, not at the interpreter's exit
        return code
    except KeyboardInterrupt:
        # Ctrl-C outside a walk (a study, a sweep's driver, an analysis): one line and the shell's status
        # for it (128 + SIGINT), not a traceback (D159)
        print(f"bipedlab: {args.command or 'command'} interrupted (Ctrl-C)", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:
        # The reader of the output went away (``bipedlab walk | head``): stop quietly with the shell's
        # status for it (128 + SIGPIPE), not a traceback; stdout pointed at devnull so that the
        # interpreter's own flush at exit does not raise again.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return BROKEN_PIPE


#: ``main``'s exit status when its output's reader closed the pipe (128 + SIGPIPE, as the shell's tools).
BROKEN_PIPE = 141
#: ``main``'s exit status on Ctrl-C (128 + SIGINT, as the shell's tools).
INTERRUPTED = 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
