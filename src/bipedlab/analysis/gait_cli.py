"""``bipedlab analyze gait``: the Poincaré analysis of a walk (:mod:`bipedlab.analysis.poincare`).

It takes the scenario ``bipedlab walk`` takes (the same options, or ``--config``) and writes the
summary table, ``results.json`` and the figures (multipliers in the unit circle, basin slices).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

_SCENARIO_HELP = {
    "model": "catalogue model (default tzafestas-small)",
    "controller": "controller (default ct)",
    "gait": "gait (default auto)",
    "pattern": "perturbation pattern (default heavy)",
    "terrain": "flat, slope or a uniform flight of stairs (shift-invariant ground; a mixed staircase is "
               "refused)",
}


def add_parser(sub) -> None:
    from .. import models, scenario

    q = sub.add_parser(
        "gait",
        help="is this gait stable? fixed point, Floquet multipliers, basin, gait sensitivity (Poincaré map)",
        description="The step-to-step (Poincaré) map of a walk, evaluated by the simulator: its period-one "
        "fixed point by Newton's method (a period-two cycle when there is none), the Jacobian by "
        "central differences with a step-size study, the Floquet multipliers and the verdict "
        "(stable / unstable / marginal); optionally the basin of attraction, the gait sensitivity "
        "norm (Hobbelen & Wisse 2007) and the uncertainty corners (Tzafestas Table III). "
        "Writes results.json, multipliers.png and basin figures to --out. Exit status 2 on bad input.",
    )  # fmt: skip
    q.add_argument("--config", help="TOML file of walk settings (options given here override it)")
    q.add_argument("--model", help=f"catalogue model ({', '.join(models.names())}); default tzafestas-small")
    q.add_argument("--controller", help=f"controller ({', '.join(scenario.controller_names())}); default ct")
    q.add_argument("--lambda", dest="bandwidth", type=float, help="gain (K_P = lambda^2, K_D = 2 lambda)")
    q.add_argument("--gait", help=f"gait (auto, {', '.join(scenario.gait_names())}); default auto")
    q.add_argument("--uncertainty", type=float, help="plant perturbation E (0.45 = 45 %%), Tzafestas 4.4")
    q.add_argument("--pattern", help="perturbation pattern (default heavy)")
    q.add_argument("--seed", type=int, help="seed of the random pattern (and of the random basin directions)")
    q.add_argument("--terrain", help="terrain: flat, slope, or stairs of one rise (the stance foot's place "
                   "on the tread joins the section); a mixed staircase is refused (no shift maps it to "
                   "itself); default flat")  # fmt: skip
    _add_terrain_options(q)
    q.add_argument("--mu", type=float, help="friction coefficient of the contact monitor (default 0.66)")
    q.add_argument("--control-period", dest="control_period", type=float,
                   help="controller sampling period, s (default 0.002)")  # fmt: skip
    q.add_argument("--jacobian-steps", default="1e-3,1e-4,1e-5,1e-6",
                   help="central-difference steps of the Jacobian's step-size study, comma-separated "
                   "(scaled coordinates; default 1e-3,1e-4,1e-5,1e-6)")  # fmt: skip
    q.add_argument("--warmup", type=int, default=4, help="steps walked before Newton starts (default 4)")
    q.add_argument("--lead-in", dest="lead_in", type=int,
                   help="steps of the walk from its start through its reference's own per-step tables before "
                   "the warm-up (default: up to the reference's last table, the step the map repeats)")
    q.add_argument("--basin", action="store_true",
                   help="the basin of attraction along each eigenvector and random directions")  # fmt: skip
    q.add_argument("--basin-random", type=int, default=4, help="random basin directions (default 4)")
    q.add_argument("--basin-steps", type=int, default=30, help="N: return within N steps (default 30)")
    q.add_argument("--basin-amplitudes", default="0.01,0.03,0.1,0.3",
                   help="perturbation amplitudes, comma-separated (default 0.01,0.03,0.1,0.3)")  # fmt: skip
    q.add_argument("--basin-slice", type=int, default=0, metavar="GRID",
                   help="also a GRID x GRID slice in the plane of the two leading eigenvectors (default off)")
    q.add_argument("--workers", type=int, default=0,
                   help="processes for the basin's runs (a sweep LocalPool; 0: this process)")  # fmt: skip
    q.add_argument("--dask", metavar="ADDRESS", help="run the basin's chunks on this Dask scheduler")
    q.add_argument("--gsn", action="store_true",
                   help="the gait sensitivity norm for a 1 mm step down and a 0.01 N s push")  # fmt: skip
    q.add_argument("--corners", type=float, metavar="E",
                   help="also the spectral radius on the four uncertainty corners at level E (e.g. 0.45)")
    q.add_argument("--out", help="directory for results.json and the figures")
    q.add_argument("--json", action="store_true", help="print results.json instead of the table")
    q.set_defaults(steps=None, duration=None)


def _add_terrain_options(q) -> None:
    """The terrains' own options, as ``bipedlab walk`` has them (bipedlab.terrain_registry)."""
    try:
        from .. import cli
        from ..terrain_registry import options, owners
    except ImportError:  # pragma: no cover - a tree without the terrain registry
        return
    for name, opt in options().items():
        q.add_argument(
            opt.flag, dest=cli._TERRAIN_DEST + name, type=cli._cli_parse(opt.flag, opt.parse),
            metavar=name.upper(), help=f"{opt.help or name} [terrain {', '.join(owners(name))}]",
        )  # fmt: skip


def _floats(text: str, field: str) -> tuple:
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"{field} must be comma-separated numbers, got {text!r}") from None
    if not vals or any(not v > 0 for v in vals):
        raise ValueError(f"{field} must be positive numbers, got {text!r}")
    return vals


def _scenario(args):
    """The scenario of the options, read as ``bipedlab walk`` reads them (its config file
    overridden by the options; --steps and --duration do not apply)."""
    from .. import cli

    return cli._walk_settings(args).scenario


def _refuse_mixed_staircase(args) -> None:
    """--stair-height as a list of different rises: refused with the return map's reason (a
    mixed staircase has no step-to-step map). Entries that are not numbers are left to the
    scenario, which names them."""
    from .. import cli
    from .section import refuse_mixed

    value = getattr(args, cli._TERRAIN_DEST + "stair_height", None)  # parsed by the terrain's option
    if value is None or getattr(args, "terrain", None) not in (None, "stairs"):
        return
    try:
        rises = [float(r) for r in np.atleast_1d(value)]
    except (TypeError, ValueError):
        return
    refuse_mixed(rises)


def run(args) -> int:
    from .poincare import analyze, return_map

    try:
        steps = _floats(args.jacobian_steps, "--jacobian-steps")
        amps = _floats(args.basin_amplitudes, "--basin-amplitudes")
        if args.lead_in is not None and args.lead_in < 1:
            raise ValueError(f"--lead-in must be >= 1, got {args.lead_in}")
        for name in ("warmup", "basin_random", "basin_steps", "basin_slice", "workers"):
            if getattr(args, name) < 0:
                raise ValueError(f"--{name.replace('_', '-')} must be >= 0, got {getattr(args, name)}")
        if args.basin_steps < 1:
            raise ValueError(f"--basin-steps must be >= 1, got {args.basin_steps}")
        if args.corners is not None and args.corners < 0:
            raise ValueError(f"--corners must be >= 0, got {args.corners}")
        if args.out is not None:  # "" refused (D125), not read as "not given"
            from .. import _paths

            _paths.check_output_dir(args.out, "--out")  # before the analysis (minutes)
        _refuse_mixed_staircase(args)  # before the scenario, which would plan the whole list
        sc = _scenario(args)
        res = analyze(sc, steps=steps, warmup=args.warmup, lead_in=args.lead_in)
    except (ValueError, OSError) as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    out = res.to_dict()
    basin = sl = None
    if res.fixed_point.converged and (args.basin or args.gsn or args.basin_slice):
        from . import robustness

        pmap, _, _ = return_map(sc)
        executor = None
        if args.dask:
            from ..sweep.executors import DaskExecutor

            executor = DaskExecutor(args.dask)
        elif args.workers:
            from ..sweep.executors import LocalPool

            executor = LocalPool(args.workers)
        if args.basin or args.basin_slice:
            basin = robustness.basin(
                pmap, res, amplitudes=amps, random=args.basin_random, seed=sc.seed or 0,
                steps=args.basin_steps, executor=executor,
            )  # fmt: skip
            out["basin"] = basin.to_dict()
            if args.basin_slice:
                sl = robustness.basin_slice(pmap, res, basin, grid=args.basin_slice, extent=max(amps),
                                            executor=executor)  # fmt: skip
                out["basin_slice"] = sl
        if args.gsn:
            out["gait_sensitivity"] = robustness.gait_sensitivity(pmap, res)
        if executor is not None:
            executor.close()
        out["one_step_simulations_robustness"] = pmap.evaluations
    if args.corners is not None:
        from .robustness import corner_multipliers

        out["corners"] = corner_multipliers(sc, uncertainty=args.corners, steps=(steps[len(steps) // 2],))
    if args.out:
        from . import poincare_plots as plots

        d = Path(args.out)
        d.mkdir(parents=True, exist_ok=True)
        (d / "results.json").write_text(json.dumps(out, indent=2))
        plots.plot_multipliers(res).savefig(d / "multipliers.png", dpi=100)
        if basin is not None:
            plots.plot_basin(basin).savefig(d / "basin.png", dpi=100)
        if sl is not None:
            plots.plot_basin_slice(sl).savefig(d / "basin-slice.png", dpi=100)
        plots.close_all()
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"bipedlab analyze gait: {sc.model}, controller {sc.controller}, gait {sc.gait_name()}, "
          f"terrain {sc.terrain}, uncertainty {sc.uncertainty:g}")  # fmt: skip
    print(res.table())
    if basin is not None:
        print(f"basin: {basin.fraction:.0%} of {basin.returned.size} perturbed starts returned within "
              f"{basin.steps} steps")  # fmt: skip
        for name, r in zip(basin.directions, basin.radius(), strict=True):
            print(f"  {name:<32} radius >= {r:g}")
    if "gait_sensitivity" in out:
        g = out["gait_sensitivity"]
        print(f"gait sensitivity norm: step down {g['step_down']['gsn']:.4g} per m, "
              f"push {g['push']['gsn']:.4g} per N s (Hobbelen & Wisse 2007)")  # fmt: skip
    if "corners" in out:
        c = out["corners"]
        fallen = [k for k, v in c["corners"].items() if v["verdict"] == "falls"]
        if fallen:  # the worst corner is one that falls; the radius is the largest of the others
            print(f"uncertainty corners at {c['uncertainty']:g}: the walk falls before a cycle on "
                  f"{', '.join(fallen)}; largest spectral radius of the others {c['largest']:.4f}")
        else:
            print(f"uncertainty corners at {c['uncertainty']:g}: largest spectral radius {c['largest']:.4f} "
                  f"({c['worst_corner']})")  # fmt: skip
    if args.out:
        print(f"outputs in {args.out}/")
    return 0
