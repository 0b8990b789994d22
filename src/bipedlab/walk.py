"""``bipedlab walk``: one walk simulated, with the figures and numbers of a paper.

:func:`walk` runs a :class:`~bipedlab.scenario.Scenario` and writes into a directory:

========================  =====================================================================
``summary.json``          status, steps, duration, average tracking error, mean speed, peak
                          torque, admissibility of every impact, the impact table, the
                          settings used (and the config file's contents), provenance
``events.csv``            one row per event: impacts (step length, height, duration, impulse,
                          admissible) and any fall, slip, lift-off, trip ...
``result.npz``            every time series (:meth:`Result.to_npz`)
``angles.png``            tracked angles against their references (Tzafestas Fig. 15, 22)
``errors.png``            tracking errors (Tzafestas Fig. 9, 24)
``torques.png``           joint torques (Tzafestas Fig. 10, 23)
``com.png``               centre of mass against time and its path (Tzafestas Fig. 21)
``stick.png``             stick diagram (Tzafestas Fig. 12, 20)
``walk.gif``              the animated stick figure (``walk.mp4`` too when ffmpeg is present)
========================  =====================================================================

A walk that ends early (a fall, a slip ...) still writes everything up to its end; its
``summary.json`` says so (``status``, ``message``). A walk interrupted by Ctrl-C while it is
simulated writes ``summary.json`` (status ``interrupted``), ``events.csv`` and ``result.npz`` of what
was simulated, no figure, and raises :class:`WalkInterrupted` (a KeyboardInterrupt; D164).
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .scenario import Scenario

__all__ = ["WalkOutcome", "WalkInterrupted", "walk", "summary", "event_rows", "FIGURES"]

#: File name -> what it shows (also the captions of the walk's section in the report).
FIGURES = {
    "angles.png": "Tracked angles (solid) against their references (dashed); grey lines: impacts "
    "(as Tzafestas Fig. 15, 22).",
    "errors.png": "Tracking errors |e_j| and their sum (as Tzafestas Fig. 9, 11, 24).",
    "torques.png": "Joint torques (as Tzafestas Fig. 10, 19, 23).",
    "com.png": "Centre of mass against time and its path (as Tzafestas Fig. 21).",
    "stick.png": "Stick diagram every 0.05 s (as Tzafestas Fig. 12, and Fig. 20 on stairs).",
}
_EVENT_COLUMNS = (
    "time",
    "step",
    "kind",
    "step_length",
    "step_height",
    "step_duration",
    "admissible",
    "impulse_x",
    "impulse_y",
    "value",
)


@dataclass(frozen=True)
class WalkOutcome:
    """What :func:`walk` produced: the simulation, its summary and the files written."""

    result: object
    summary: dict
    files: tuple
    out: Path

    @property
    def success(self) -> bool:
        return self.result.success


def _finite(value):
    """JSON-safe value: non-finite floats become None, numpy scalars Python ones."""
    if isinstance(value, dict):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, np.ndarray):
        return _finite(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)


def event_rows(result) -> list[dict]:
    """The event table: one row per impact and per other event (fall, slip ...), by time.

    Touchdown and exchange events are the impacts themselves, so they appear once, as the
    impact row (step length and height in m, step duration in s, impulse in N s).
    """
    rows = []
    for imp in result.impacts:
        rows.append(
            dict(
                time=imp.time,
                step=imp.step,
                kind="impact",
                step_length=imp.step_length,
                step_height=imp.step_height,
                step_duration=imp.step_duration,
                admissible=bool(imp.admissible),
                impulse_x=float(imp.impulse[0]),
                impulse_y=float(imp.impulse[1]),
                value=None,
            )
        )
    for ev in result.events:
        if ev.kind.name in ("TOUCHDOWN", "EXCHANGE"):
            continue
        row = dict.fromkeys(_EVENT_COLUMNS)
        row.update(time=ev.time, step=ev.step, kind=ev.kind.name.lower(), value=ev.value)
        rows.append(row)
    rows.sort(key=lambda r: r["time"])
    return rows


def summary(result, scenario: Scenario, *, gait: str, config=None) -> dict:
    """The numbers of ``summary.json`` (all JSON-safe; NaN written as null)."""
    from .studies.base import provenance

    out = dict(result.metrics())
    out["message"] = result.message
    out["success"] = result.success
    out["settings"] = scenario.to_dict()
    out["gait"] = gait
    if config is not None:
        out["config_file"] = config.source
        out["config"] = config.table
    out["simulation"] = {k: v for k, v in result.settings.items() if k not in ("terrain",)}
    out["impacts"] = [r for r in event_rows(result) if r["kind"] == "impact"]
    out["events"] = [r for r in event_rows(result) if r["kind"] != "impact"]
    out["provenance"] = provenance()
    return _finite(out)


#: The longest walk animated (simulated s): 4500 frames at 15 fps. A longer walk (an
#: endurance run of 100000 steps is ~14 h) would take hours to draw; its animation is skipped
#: and summary.json's ``notes`` say so.
MAX_ANIMATION_SECONDS = 300.0
#: The most stick figures drawn in stick.png (every 0.05 s, or sparser for a long walk).
MAX_STICKS = 400


def _stick_every(result) -> float:
    """Every 0.05 s, or sparser so that at most :data:`MAX_STICKS` figures are drawn."""
    return max(0.05, result.duration / MAX_STICKS)


def provenance_lines(result, scenario) -> list[str]:
    """The ``# key: value`` lines heading events.csv: which bipedlab, the scenario (its seed
    included) and the simulator's settings (read with ``pandas.read_csv(comment="#")``, or
    skip the lines starting with '#')."""
    from ._version import __version__

    sim = {k: v for k, v in result.settings.items() if k != "terrain"}
    return [
        f"# bipedlab: {__version__}",
        f"# status: {result.status.name.lower()}",
        f"# seed: {scenario.seed}",
        f"# scenario: {json.dumps(_finite(scenario.to_dict()), sort_keys=True)}",
        f"# simulation: {json.dumps(_finite(sim), sort_keys=True)}",
    ]


def _write_events(rows, path: Path, header: list[str] = ()) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        for line in header:
            fh.write(line + "\n")
        w = csv.DictWriter(fh, fieldnames=_EVENT_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})


def _with_options(scenario: Scenario, build):
    """Call ``build``; a TypeError from the user's extra options becomes a ValueError naming them."""
    try:
        return build()
    except TypeError as err:
        given = {
            k: v
            for k, v in (
                ("controller_options", scenario.controller_options),
                ("gait_options", scenario.gait_options),
            )
            if v
        }
        if not given:
            raise  # not the user's options: a bug, let it show
        shown = "; ".join(f"{k} {v}" for k, v in given.items())
        raise ValueError(
            f"controller {scenario.controller!r} / gait {scenario.gait_name()!r} rejected {shown}: {err}"
            f"{_accepted(err)}"
        ) from None


def _accepted(err: TypeError) -> str:
    """The keyword arguments the builder an "unexpected keyword argument" TypeError names accepts, as
    "; it accepts a, b, ...", or '' where the builder is not one of bipedlab's functions or classes (a
    method named by its class, ``ComputedTorque.__init__``, is read from the class)."""
    import inspect
    import re
    import sys

    m = re.search(r"([\w.]+)\(\) got an unexpected keyword argument", str(err))
    if m is None:
        return ""
    owner = m[1].removesuffix(".__init__").split(".")[0]
    for name, module in list(sys.modules.items()):
        fn = getattr(module, owner, None) if name.split(".")[0] == "bipedlab" else None
        if callable(fn) and getattr(fn, "__name__", None) == owner:
            try:
                params = inspect.signature(fn).parameters.values()
            except (TypeError, ValueError):  # no signature to read: the TypeError alone
                return ""
            kinds = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
            names = [p.name for p in params if p.kind in kinds and p.name != "model"]
            return f"; it accepts {', '.join(names)}" if names else ""
    return ""


#: The simulator's settings a Result records as given that a walk given ``simulated`` checks against its own.
_SAME = ("steps", "duration", "mu", "control_period", "substep", "seed")


def _unlike(result, controller, sim_options) -> str:
    """Where ``result`` (recorded settings) is not the simulation of ``controller`` with ``sim_options``:
    the first setting that differs, in words; else ``""``. (The model is checked by name before.)"""
    got = result.settings or {}
    for key in _SAME:
        if key in got and got[key] != sim_options.get(key):
            return f"its {key} {got[key]!r}, this scenario's {sim_options.get(key)!r}"
    if "controller" in got and got["controller"] != type(controller).__name__:
        return f"its controller {got['controller']}, this scenario's {type(controller).__name__}"
    return ""


class WalkInterrupted(KeyboardInterrupt):
    """Ctrl-C while :func:`walk` simulated: the walk so far was written (``summary.json`` with status
    ``interrupted``, ``events.csv``, ``result.npz``), no figure and no animation (D164).

    A KeyboardInterrupt, as :class:`~bipedlab.sim.SimulationInterrupted` (its cause) is.

    Attributes
    ----------
    result : Result
        The walk up to the Ctrl-C (status ``INTERRUPTED``).
    files : tuple of Path
        The files written (fewer than the three when a second Ctrl-C stopped the writing).
    out : Path
        Their directory.
    cleared : tuple of str
        An earlier walk's files removed from ``out`` and not replaced by this walk's: its figures and
        animation, and its data files that a second Ctrl-C kept this walk from writing.
    """

    def __init__(self, message, result, files, out, cleared=()):
        super().__init__(message)
        self.result, self.files, self.out = result, tuple(files), Path(out)
        self.cleared = tuple(cleared)


#: The walk's data files, in the order they are written (the summary last: a reader that finds it finds the
#: other two whole).
DATA_FILES = ("result.npz", "events.csv", "summary.json")


def _write_data(result, scenario, out: Path, gait: str, config, written=None) -> tuple[dict, list]:
    """``result.npz``, ``events.csv`` and ``summary.json`` of ``result`` written in ``out`` (made if
    needed): (the summary, the files). Each file goes to a temporary name first and is then renamed
    (``os.replace``), the summary last, and ``written`` (a list) gains each as it lands: a second Ctrl-C
    while they are written leaves every file either the earlier walk's or this one's, never torn, and
    the caller knows which are this one's (review15)."""
    out.mkdir(parents=True, exist_ok=True)
    written = [] if written is None else written
    info = summary(result, scenario, gait=gait, config=config)
    writers = {  # DATA_FILES' order
        "result.npz": lambda tmp: result.to_npz(tmp),
        "events.csv": lambda tmp: _write_events(event_rows(result), tmp, provenance_lines(result, scenario)),
        "summary.json": lambda tmp: tmp.write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8"),
    }
    for name, write in writers.items():
        final = out / name
        tmp = out / f".{final.stem}.partial{final.suffix}"  # the suffix kept: np.savez adds .npz otherwise
        try:
            write(tmp)
            os.replace(tmp, final)
        finally:
            tmp.unlink(missing_ok=True)
        written.append(final)
    return info, [out / name for name in reversed(DATA_FILES)]


def _clear_figures(out: Path) -> list:
    """Remove an earlier walk's outputs from ``out`` before an interrupted walk writes its data files:
    it draws no figure or animation, and an earlier walk's would sit beside its summary as if they were
    its own; its data files too, so that a second Ctrl-C while they are written leaves none of the
    earlier walk's beside them (review15). Returns the names of every file removed."""
    gone = []
    for name in (*FIGURES, "walk.gif", "walk.mp4", *reversed(DATA_FILES)):
        path = out / name
        if path.is_file():
            path.unlink()
            gone.append(name)
    return gone


def walk(
    scenario: Scenario | None = None,
    out="out/walk",
    *,
    config=None,
    animation: bool = True,
    fps: float = 15.0,
    progress: bool = False,
    mp4: bool | None = None,
    on_summary=None,
    simulated=None,
) -> WalkOutcome:
    """Simulate ``scenario`` and write its figures, animation, event table and summary to ``out``.

    Parameters
    ----------
    scenario : Scenario, optional
        The walk (default ``Scenario()``: tzafestas-small, computed torque lambda = 150,
        20 steps on flat ground).
    out : str or Path
        Output directory, created if needed. An earlier walk's ``walk.gif`` / ``walk.mp4`` there is
        removed before this walk's animation is drawn (or not drawn, or refused), so every file left in
        ``out`` is this walk's.
    config : WalkSettings, optional
        The config file it came from, echoed into ``summary.json``.
    animation : bool
        Write ``walk.gif`` (the slowest output, a few seconds for 20 steps).
    fps : float
        Frames per simulated second of the animation; checked before the walk is simulated (a positive
        finite number, at most :data:`bipedlab.viz.animate.MAX_GIF_FPS`). Too many frames for the walk's
        duration (:data:`bipedlab.viz.animate.MAX_FRAMES`) is known only once it is simulated: refused
        then, with the data files and figures already written.
    progress : bool
        Show a progress bar (tqdm) over the stages and the animation frames.
    mp4 : bool, optional
        Also write ``walk.mp4``; default: when ``ffmpeg`` is on the PATH.
    on_summary : callable, optional
        ``on_summary(summary)`` once the walk is simulated and its data files written, before
        the figures and the animation (the command line prints its table there, D103).
    simulated : Result, optional
        The walk already simulated: ``scenario``'s own simulation (that of ``Scenario.run()``), used
        instead of simulating it again. The command line passes the check of a model of one's own
        (:func:`bipedlab.design_cache.ready_walk`), which is that simulation bit for bit (D110). One
        of another model, or whose recorded steps, duration, mu, control period, substep, seed or
        controller differ from the scenario's, is refused (ValueError).

    Returns
    -------
    WalkOutcome

    Raises
    ------
    ValueError
        An invalid scenario (no gait for the terrain, a gait for another model ...).
    WalkInterrupted
        Ctrl-C while the walk was simulated: its data files of the walk so far were written (the
        exception's ``files``, ``result``). A Ctrl-C before (planning) or after (the figures) is
        Python's KeyboardInterrupt.

    Examples
    --------
    >>> import tempfile
    >>> from bipedlab.scenario import Scenario
    >>> with tempfile.TemporaryDirectory() as d:
    ...     done = walk(Scenario(steps=2), d, animation=False)
    ...     sorted(p.name for p in done.files)[:3], done.summary["steps"]
    (['angles.png', 'com.png', 'errors.png'], 2)
    """
    from tqdm import tqdm

    scenario = scenario if scenario is not None else Scenario()
    out = Path(out)
    # Errors in the scenario surface before any file is written.
    gait = scenario.gait_name()
    plan = _with_options(scenario, scenario.gait_plan)
    plant, controller, sim_options = _with_options(scenario, scenario.build)
    mp4 = shutil.which("ffmpeg") is not None if mp4 is None else mp4
    if animation:
        from .viz.animate import check_fps

        check_fps(fps)  # before the walk is simulated: the GIF is always drawn
    bar = tqdm(total=2 + len(FIGURES), desc="simulating", unit="stage", disable=not progress, leave=False)
    from .sim import SimulationInterrupted, simulate

    if simulated is None:
        try:
            result = simulate(plant, controller, **sim_options)  # what Scenario.run does
        except SimulationInterrupted as err:
            # Ctrl-C while the walk was simulated: what was simulated is written, no figure (D164); an
            # earlier walk's figures in ``out`` removed; a second Ctrl-C while writing stops the writing,
            # and the files that landed are named
            written: list = []
            bar.close()
            gone = _clear_figures(out)  # first: a second Ctrl-C leaves no earlier walk's file beside these
            try:
                _write_data(err.result, scenario, out, gait, config, written)
            except KeyboardInterrupt:
                pass
            # Named: the earlier walk's files that none of this walk's replaced (its figures; its data
            # files too where a second Ctrl-C stopped the writing: "nothing was written" alone hid that
            # the earlier walk's summary, events and result had been removed, review16). They were
            # removed first, so a file there now is this walk's.
            cleared = [n for n in gone if not (out / n).is_file()]
            raise WalkInterrupted(str(err), err.result, written, out, cleared) from err
    elif simulated.model_name != plant.name:
        raise ValueError(
            f"simulated: a walk of {simulated.model_name!r}, not of this scenario's {plant.name!r}"
        )
    elif unlike := _unlike(simulated, controller, sim_options):
        raise ValueError(f"simulated: not this scenario's walk ({unlike})")
    else:
        result = simulated
    bar.update()
    info, files = _write_data(result, scenario, out, gait, config)
    bar.update()
    if on_summary is not None:
        on_summary(info)

    from . import viz
    from .viz.style import save

    terrain = scenario.terrain_object()
    labels = list(plan.labels) if plan.labels else viz.output_labels(result, plan.outputs)
    bar.set_description("figures")
    drawers = {
        "angles.png": lambda: viz.plot_angles(result, labels=labels),
        "errors.png": lambda: viz.plot_errors(result, labels=labels),
        "torques.png": lambda: viz.plot_torques(result),
        "com.png": lambda: viz.plot_com(result)[0],
        "stick.png": lambda: viz.plot_stick(result, terrain=terrain, every=_stick_every(result)),
    }
    for name, draw in drawers.items():
        save(draw().figure, out / name)
        files.append(out / name)
        bar.update()
    bar.close()
    if animation and result.duration > MAX_ANIMATION_SECONDS:
        animation = False
        info.setdefault("notes", []).append(
            f"no animation: the walk lasts {result.duration:.0f} s, more than {MAX_ANIMATION_SECONDS:.0f} s"
        )
        (out / "summary.json").write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8")
    targets = ["walk.gif"] + (["walk.mp4"] if mp4 else []) if animation else []
    for name in ("walk.gif", "walk.mp4"):
        # An earlier walk's animation would sit beside this walk's files as if it were its own: one this
        # walk does not write (--no-animation, no ffmpeg, over MAX_ANIMATION_SECONDS; review16), and one
        # it does but is refused (too many frames for MAX_FRAMES, known only now; review17).
        (out / name).unlink(missing_ok=True)
    if animation:
        for name in targets:
            frames = tqdm(desc=name, unit="frame", disable=not progress, leave=False)

            def tick(i, n, frames=frames):
                frames.total = n
                frames.update()

            viz.animate(result, out / name, terrain=terrain, fps=fps, progress=tick)
            frames.close()
            files.append(out / name)
    return WalkOutcome(result, info, tuple(files), out)
