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
    p.add_argument(
        "--max-runs", type=int, metavar="N",
        help="refuse a sweep of more than N runs (default 100000; counted before any run is made)",
    )  # fmt: skip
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
    except KeyboardInterrupt as err:
        from ..cli import INTERRUPTED
        from .runner import SweepInterrupted

        if not isinstance(err, SweepInterrupted):
            raise  # before the runs (reading the file): the command line's one line
        left = err.summary.n_runs - err.kept
        print(f"bipedlab sweep: interrupted (Ctrl-C) after {err.summary.wall_seconds:.1f} s: {err.kept} of "
              f"{err.summary.n_runs} runs kept ({err.new} by this sweep) in {err.summary.path}.parts/; "
              f"--resume computes the other {left}", file=sys.stderr)  # fmt: skip
        return INTERRUPTED
    except MemoryError:
        print("bipedlab sweep: error: out of memory building the sweep: lower --max-runs", file=sys.stderr)
        return 2


#: Control samples per second of one worker, for the estimate printed before a sweep (the
#: scalar loop's ~4e5 for the 5-link model; lanes are faster, so the estimate errs long).
SAMPLES_PER_SECOND = 4e5


def estimate_seconds(config, workers: int) -> float:
    """A rough wall time of ``config`` on ``workers`` processes, from its base scenario."""
    from .._limits import STEP_TIME

    base = config.base
    dt = float(config.simulate.get("control_period", base["control_period"]))
    span = base["duration"] if base["duration"] is not None else base["steps"] * STEP_TIME
    return config.n_runs * (span / dt) / (SAMPLES_PER_SECOND * max(1, workers))


def _sweep(args) -> int:
    import os

    from .. import _paths
    from .._limits import check_run_count
    from .config import load_config
    from .runner import run_sweep

    if args.max_runs is not None and args.max_runs < 1:
        raise ValueError(f"--max-runs must be a positive integer, got {args.max_runs}")
    config = load_config(args.config, max_runs=args.max_runs)
    check_run_count(config.n_runs, args.max_runs)
    # "" refused by check_output_file (D125), not read as "not given" and the default written
    out = Path(args.config).with_suffix(".parquet") if args.out is None else args.out
    if args.dry_run:
        return _dry_run(config)
    out = _paths.check_output_file(out, "--out")  # before any run
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    seconds = estimate_seconds(config, workers)
    print(
        f"{config.name}: {config.n_runs} runs, about {_duration(seconds)} on {max(1, workers)} "
        f"idle worker(s) (the simulation alone, at {SAMPLES_PER_SECOND:.0e} control samples/s each: "
        f"each run's set-up and a loaded machine not counted; the progress bar's estimate follows the "
        f"measured rate)",
        file=sys.stderr,
    )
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


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _dry_run(config) -> int:
    grid = " x ".join(f"{a.name} ({len(a)})" for a in config.grid_axes) or "no grid"
    random = ", ".join(f"{a.name} ~ {a.kind}{list(a.spec)}" for a in config.axes if not a.is_grid)
    print(f"{config.name}: {config.n_runs} runs = {grid} x {config.draws} draw(s); config {config.hash}")
    print(f"estimated time: about {_duration(estimate_seconds(config, 1))} on one idle worker "
          f"(the simulation alone; each run's set-up and a loaded machine not counted)")
    if random:
        print(f"random per run: {random}")
    for i in sorted({0, 1, 2, config.n_runs - 1} & set(range(config.n_runs))):
        spec = config.spec(i)
        print(f"  run {i}: {spec.settings} seed {spec.seed}" + (f" ERROR {spec.error}" if spec.error else ""))
    return 0


def _plot(args) -> int:
    from .. import _paths
    from . import plots

    path = Path(args.plot)
    folder = path.with_name(path.stem + "-figures") if args.figures is None else args.figures  # "" refused
    folder = _paths.check_output_dir(folder, "--figures")  # before reading or drawing anything
    files = plots.plot_results(path, folder, x=args.x, metric=args.metric, by=args.by)
    print(files[-1].read_text(), end="")
    for f in files:
        print(f"wrote {f}")
    return 0
