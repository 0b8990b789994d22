"""``bipedlab analyze path``: the cyclic-gait analysis of a path (Chevallereau et al. 2004 §IV-V);
``bipedlab analyze gait``: the Poincaré analysis of a walk (:mod:`.gait_cli`).

Wired into :mod:`bipedlab.cli` by ``add_parser(subparsers)``; ``run(args)`` does the work.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "analyze",
        help="analyse a reference path (Chevallereau §IV-V) or a walk's Poincaré map (is my gait stable?)",
    )
    sub = p.add_subparsers(dest="what", metavar="WHAT")
    q = sub.add_parser("path", help="the cyclic gait of a joint path q_r(s)")
    q.add_argument("--model", default="rabbit", help="catalogue model (default rabbit)")
    q.add_argument("--path", help="JSON file {'coefficients': 5 x 5} (default: the studies' path)")
    q.add_argument("--design", action="store_true", help="design a path with the options below instead")
    q.add_argument("--step-length", type=float, default=0.45, help="m (with --design)")
    q.add_argument("--hip-height", type=float, default=0.74, help="m (with --design)")
    q.add_argument("--torso-lean", type=float, default=0.1, help="rad (with --design)")
    q.add_argument("--clearance", type=float, default=0.04, help="m (with --design)")
    q.add_argument("--objective", default="smooth", help="smooth or stability (with --design)")
    q.add_argument("--mu", type=float, default=0.66, help="friction coefficient (default 0.66)")
    q.add_argument("--out", help="directory for the figures and analysis.json")
    q.add_argument("--json", action="store_true", help="machine-readable output")
    from . import gait_cli

    gait_cli.add_parser(sub)
    p.set_defaults(func=run)


def _path(args, model):
    from ..paths import GaitSpec, PolynomialPath, design_path, reference_path

    if args.design:
        spec = GaitSpec(
            step_length=args.step_length, hip_height=args.hip_height, torso_lean=args.torso_lean,
            clearance=args.clearance, objective=args.objective, mu=args.mu, f_min=12.0,
        )  # fmt: skip
        res = design_path(model, spec)
        if res.constraint_violation > 1e-6:
            print(f"warning: the designer did not meet the spec ({res.message}; violation "
                  f"{res.constraint_violation:.3g})", file=sys.stderr)  # fmt: skip
        return res.path
    if args.path:
        where = f"--path {args.path!r}"
        try:
            data = json.loads(Path(args.path).read_text(encoding="utf-8"))
        except OSError as err:
            raise ValueError(f"{where}: cannot read it ({err.strerror})") from None
        except UnicodeDecodeError as err:
            raise ValueError(f"{where} is not UTF-8 text (byte {err.start}: {err.reason})") from None
        except json.JSONDecodeError as err:
            raise ValueError(f"{where} is not JSON: {err}") from None
        try:
            return PolynomialPath.from_dict(data)
        except (ValueError, TypeError) as err:
            # A ragged table ("inhomogeneous shape") or a wrong size: say which file.
            raise ValueError(
                f"{where}: 'coefficients' must be a 5 x 5 table of numbers (one row per joint): {err}"
            ) from None
    return reference_path(model.name)


def run(args) -> int:
    from .. import models
    from .cyclic import CyclicAnalysis

    if getattr(args, "what", None) == "gait":
        from . import gait_cli

        return gait_cli.run(args)
    if getattr(args, "what", None) != "path":
        print("bipedlab: error: say what to analyze: 'bipedlab analyze path' or 'bipedlab analyze gait'",
              file=sys.stderr)  # fmt: skip
        return 2
    from .. import _paths

    try:
        if args.out is not None:  # "" refused (D125), not read as "not given"
            _paths.check_output_dir(args.out, "--out")  # before any work
        model = models.get(args.model)
        path = _path(args, model)
        a = CyclicAnalysis(model, path, mu=args.mu)
        summary = a.summary()
    except (ValueError, OSError) as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    summary["path"] = path.to_dict()
    from ..studies.base import provenance

    summary["settings"] = {"model": model.name, "mu": args.mu, "path_file": args.path, "design": args.design}
    summary["provenance"] = provenance()
    if args.out:
        from . import plots

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "analysis.json").write_text(json.dumps(summary, indent=2))
        for name, fn in (("f-phi", plots.plot_f_phi), ("phase", plots.plot_phase_portrait),
                         ("return-map", plots.plot_return_map), ("reaction", plots.plot_reaction_bounds),
                         ("existence", plots.plot_existence)):  # fmt: skip
            fn(a).savefig(out / f"{name}.png", dpi=100)
        plots.close_all()
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"path on {model.name} (mu = {args.mu})")
    for key, label in (("f0", "f(0+)"), ("f1", "f(1-)"), ("phi1", "Phi(1-)"), ("phi_m", "Phi_m"),
                       ("s_g", "s_g"), ("criterion", "corollary criterion"), ("sdot_min", "s_dot_m (Thm 1)"),
                       ("sdot_cycle", "s_dot_c (40)"), ("ratio", "(f(0+)/f(1-))^2"),
                       ("sdot_upper", "upper s_dot(k), friction"),
                       ("sdot_upper_liftoff", "upper, take-off")):  # fmt: skip
        print(f"  {label:<28} {summary[key]:.6g}")
    print(f"  {'stable (corollary)':<28} {summary['stable']}")
    return 0
