"""The ``bipedlab`` command: a thin layer over the library.

Subcommands live in small functions; each parses its own arguments and calls the library.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from . import __version__, models


def _floats(text: str, field: str) -> np.ndarray:
    try:
        return np.array([float(v) for v in text.replace(" ", "").split(",") if v != ""])
    except ValueError:
        raise SystemExit(f"bipedlab: error: {field} must be comma-separated numbers, got {text!r}") from None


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
        model = models.get(args.name)
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    n = model.n_links
    theta = _floats(args.state, "--state") if args.state else np.zeros(n)
    dtheta = _floats(args.rates, "--rates") if args.rates else np.zeros(n)
    try:
        D = model.mass_matrix(theta, args.stance)
        G = model.gravity_vector(theta, args.stance)
        h = model.bias(theta, dtheta, args.stance) - G
        foot = model.swing_foot(theta, args.stance)
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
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
    from . import export

    try:
        model = models.get(args.name)
        text = export.export(model, args.format, args.base)
    except ValueError as err:
        print(f"bipedlab: error: {err}", file=sys.stderr)
        return 2
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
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
    names = studies.names() if args.all else [args.name]
    for name in names:
        try:
            studies.get(name)
        except ValueError as err:
            print(f"bipedlab: error: {err}", file=sys.stderr)
            return 2
    failed = 0
    for name in names:
        out = args.out if (args.out and not args.all) else (f"{args.out}/{name}" if args.out else None)
        res = studies.run(name, quick=args.quick, out=out)
        print(f"{name}: {len(res.rows)} rows -> {out or 'out/' + name}/results.json")
        for row in res.rows:
            print(f"  {row.quantity:<48} paper {row.paper!s:>10}  ours {row.ours!s:>10} {row.unit}")
        failed += res.passed is False
    return 1 if failed else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bipedlab",
        description="Simulate and control planar biped walking robots (Tzafestas 1996, "
        "Chevallereau 2004, Yang).",
    )
    parser.add_argument("--version", action="version", version=f"bipedlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser("models", help="list the model catalogue, or evaluate one model's dynamics")
    p.add_argument("name", nargs="?", help="model name (omit to list the catalogue)")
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
    p.add_argument("name", help="model name (see 'bipedlab models')")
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
    p.set_defaults(func=cmd_study)
    from .analysis import cli as analysis_cli  # bipedlab analyze path (Chevallereau §IV-V)

    analysis_cli.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 0
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
