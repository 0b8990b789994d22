"""``bipedlab sweep``: run a sweep file, or draw the figures of a results file.

bipedlab sweep CONFIG.toml [--out RESULTS.parquet|.csv] [--workers N | --dask-local N |
               --scheduler tcp://HOST:PORT] [--resume | --overwrite] [--chunk N]
bipedlab sweep --plot RESULTS [--x AXIS] [--metric NAME] [--by COLUMN] [--figures DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Add the ``sweep`` subcommand to an ``argparse`` subparsers object."""
    p = subparsers.add_parser(
        "sweep",
        help="run a parameter sweep / Monte Carlo study from a TOML file, or plot its results",
        description="Run the runs of a sweep file (base scenario + grid and random axes) on a "
        "local process pool or on Dask, writing one row per run to Parquet or CSV; or draw the "
        "figures of a results file (--plot). See docs/sweeps.md.",
    )
    p.add_argument("config", nargs="?", help="sweep file (TOML)")
    p.add_argument("--out", help="results file, .parquet or .csv (default: CONFIG with .parquet)")
    p.add_argument("--workers", type=int, help="local process pool size (default: the CPU count; 0: inline)")
    p.add_argument("--dask-local", type=int, metavar="N", help="start a Dask LocalCluster of N workers")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--resume", action="store_true", help="compute only the runs missing from --out")
    p.add_argument("--overwrite", action="store_true", help="replace an existing results file")
    p.add_argument("--chunk", type=int, help="runs per task (default: automatic)")
    p.add_argument("--max-attempts", type=int, default=3, help="tries of a run whose worker dies (3)")
    p.add_argument("--shuffle", type=int, metavar="SEED", help="submit the runs in a shuffled order")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--dry-run", action="store_true", help="check the file, print its runs, run nothing")
    p.add_argument("--plot", metavar="RESULTS", help="draw the figures of a results file instead")
    p.add_argument("--x", help="--plot: the axis on the horizontal axis (default: the first grid axis)")
    p.add_argument("--metric", default="average_tracking_error", help="--plot: metric column")
    p.add_argument("--by", help="--plot: one curve per value of this column (default: a string axis)")
    p.add_argument("--figures", help="--plot: output folder (default: RESULTS without suffix + '-figures')")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the subcommand; 0 on success, 2 on bad input (the message names the entry)."""
    try:
        if args.plot is not None:
            return _plot(args)
        if args.config is None:
            raise ValueError("give a sweep file (bipedlab sweep CONFIG.toml) or --plot RESULTS")
        return _sweep(args)
    except ValueError as err:
        print(f"bipedlab sweep: error: {err}", file=sys.stderr)
        return 2


def _sweep(args) -> int:
    from .config import load_config
    from .runner import run_sweep

    config = load_config(args.config)
    out = Path(args.out) if args.out else Path(args.config).with_suffix(".parquet")
    if args.dry_run:
        return _dry_run(config)
    summary = run_sweep(
        config,
        out,
        workers=args.workers,
        scheduler=args.scheduler,
        dask_local=args.dask_local,
        resume=args.resume,
        overwrite=args.overwrite,
        chunk_size=args.chunk,
        max_attempts=args.max_attempts,
        shuffle=args.shuffle,
        progress=not args.no_progress,
    )
    print(
        f"{config.name}: {summary.n_runs} runs (config {config.hash[:12]}): computed {summary.computed}, "
        f"already there {summary.skipped}; {summary.falls} did not complete, {summary.errors} errors "
        f"({summary.crashed} crashed workers) on {summary.executor}"
    )
    if summary.computed:
        print(
            f"{summary.sim_seconds:.1f} simulated s in {summary.wall_seconds:.1f} wall s: "
            f"{summary.rate:.3g} simulated s per wall s"
        )
    print(f"results -> {summary.path}")
    return 0


def _dry_run(config) -> int:
    grid = " x ".join(f"{a.name} ({len(a)})" for a in config.grid_axes) or "no grid"
    random = ", ".join(f"{a.name} ~ {a.kind}{list(a.spec)}" for a in config.axes if not a.is_grid)
    print(f"{config.name}: {config.n_runs} runs = {grid} x {config.draws} draw(s); config {config.hash}")
    if random:
        print(f"random per run: {random}")
    for i in sorted({0, 1, 2, config.n_runs - 1} & set(range(config.n_runs))):
        spec = config.spec(i)
        print(f"  run {i}: {spec.settings} seed {spec.seed}" + (f" ERROR {spec.error}" if spec.error else ""))
    return 0


def _plot(args) -> int:
    from . import plots

    path = Path(args.plot)
    folder = Path(args.figures) if args.figures else path.with_name(path.stem + "-figures")
    files = plots.plot_results(path, folder, x=args.x, metric=args.metric, by=args.by)
    print(files[-1].read_text(), end="")
    for f in files:
        print(f"wrote {f}")
    return 0
