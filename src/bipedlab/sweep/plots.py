"""The usual figures of a sweep: a metric against an axis (mean and worst case), the fall rate.

Statistics per (curve, x) group, from the rows of a results file:

* ``mean`` and ``worst`` of the metric over the runs that **completed** (a fallen run's
  tracking error covers a shorter walk and would mix two questions); ``worst`` is the
  maximum, or the minimum for metrics where larger is better (:data:`LARGER_IS_BETTER`);
* ``fall_rate``: the fraction of the physics runs (error rows excluded) that did not
  complete, whatever the status (fell, slipped, tripped, ...);
* ``n``, ``completed``, ``errors``: counts.
"""

from __future__ import annotations

import math
from pathlib import Path

from .runner import EXECUTION_COLUMNS, METRIC_COLUMNS, PROVENANCE_COLUMNS
from .store import KEY_COLUMNS, read_results

__all__ = ["summarize", "plot_results", "axis_columns", "LARGER_IS_BETTER"]

LARGER_IS_BETTER = ("mean_speed", "steps", "sim_time")
_FIXED = set(KEY_COLUMNS) | set(METRIC_COLUMNS) | set(EXECUTION_COLUMNS) | set(PROVENANCE_COLUMNS)
_FIXED |= {"draw", "seed", "scenario"}


def axis_columns(rows: list[dict]) -> list[str]:
    """The settings columns of the rows: every column that is not a fixed one, in order."""
    names = []
    for row in rows[:1]:
        names = [k for k in row if k not in _FIXED]
    return names


def _stat(runs, metric):
    """(mean, worst, run index of the worst) of ``metric`` over ``runs``, finite values only."""
    vals = [
        (r[metric], r.get("run_index")) for r in runs if r[metric] is not None and math.isfinite(r[metric])
    ]
    if not vals:
        return float("nan"), float("nan"), None
    pick = min if metric in LARGER_IS_BETTER else max
    worst, index = pick(vals, key=lambda v: v[0])
    return sum(v for v, _ in vals) / len(vals), worst, index


def summarize(rows: list[dict], x: str, metric: str, by: str | None = None) -> list[dict]:
    """One dict per (``by`` value, ``x`` value): n, completed, errors, fall_rate, mean, worst,
    worst_run (the run index of the worst case, to rerun it from its row's ``scenario``)."""
    if not rows:
        raise ValueError("no rows to summarize")
    for name, col in (("x", x), ("metric", metric), ("by", by)):
        if col is not None and col not in rows[0]:
            raise ValueError(f"{name} column {col!r} is not in the results; columns: {', '.join(rows[0])}")
    groups: dict = {}
    for r in rows:
        groups.setdefault((r[by] if by else None, r[x]), []).append(r)
    out = []
    for (b, xv), rs in groups.items():
        physics = [r for r in rs if r["status"] != "error"]
        completed = [r for r in physics if r["success"]]
        mean, worst, worst_run = _stat(completed, metric)
        out.append(
            {
                "by": b,
                "x": xv,
                "n": len(rs),
                "completed": len(completed),
                "errors": len(rs) - len(physics),
                "fall_rate": (1.0 - len(completed) / len(physics)) if physics else float("nan"),
                "mean": mean,
                "worst": worst,
                "worst_run": worst_run,
            }
        )
    out.sort(key=lambda d: (str(d["by"]), d["x"]))
    return out


def _default_x(rows, axes):
    for a in axes:
        if len({r[a] for r in rows}) > 1 and not isinstance(rows[0][a], str):
            return a
    if axes:
        return axes[0]
    raise ValueError("the results have no axis columns: give --x")


def _default_by(rows, axes, x):
    for a in axes:
        if a != x and isinstance(rows[0][a], str | bool) and len({r[a] for r in rows}) > 1:
            return a
    return None


def format_table(table: list[dict], x: str, metric: str, by: str | None) -> str:
    """The summary as text: one line per group, with the worst run's index."""
    head = f"{by or '':>14} {x:>14} {'runs':>6} {'done':>6} {'errors':>6} {'fall %':>7}"
    head += f" {'mean ' + metric:>30} {'worst':>12} {'worst run':>10}"
    lines = [head]
    for d in table:
        lines.append(
            f"{str(d['by'] if by else ''):>14} {str(d['x']):>14} {d['n']:>6} {d['completed']:>6} "
            f"{d['errors']:>6} {100 * d['fall_rate']:>7.1f} {d['mean']:>30.5g} {d['worst']:>12.5g} "
            f"{'' if d['worst_run'] is None else d['worst_run']:>10}"
        )
    return "\n".join(lines)


def plot_results(path, folder, *, x=None, metric="average_tracking_error", by=None) -> list[Path]:
    """Write ``metric.png`` (mean and worst against ``x``), ``fall_rate.png`` and ``summary.txt``
    (:func:`format_table`) into ``folder``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_results(path)
    if not rows:
        raise ValueError(f"{str(path)!r} has no rows")
    missing = [c for c in ("status", "success", "run_index") if c not in rows[0]]
    if missing:
        raise ValueError(
            f"{str(path)!r} is not a sweep's results: no {', '.join(missing)} column "
            f"(columns: {', '.join(map(str, rows[0]))[:200]})"
        )
    axes = axis_columns(rows)
    x = x or _default_x(rows, axes)
    by = by if by is not None else _default_by(rows, axes, x)
    table = summarize(rows, x, metric, by)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    curves: dict = {}
    for d in table:
        curves.setdefault(d["by"], []).append(d)
    values = {d["x"] for d in table}
    # An infinite value (a friction axis's inf: no friction limit, D113) has no place on a numeric axis:
    # matplotlib drops the point without a word, so such an axis is drawn as evenly spaced labels.
    infinite = any(isinstance(v, float) and not math.isfinite(v) for v in values)
    categorical = isinstance(table[0]["x"], str | bool) or infinite
    labels = sorted(values) if infinite else sorted(values, key=str)

    def xs(ds):
        return [labels.index(d["x"]) for d in ds] if categorical else [d["x"] for d in ds]

    files = []
    fig, (ax_m, ax_w) = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for b, ds in curves.items():
        label = f"{by} = {b}" if by else None
        ax_m.plot(xs(ds), [d["mean"] for d in ds], "o-", label=label)
        ax_w.plot(xs(ds), [d["worst"] for d in ds], "s--", label=label)
    ax_m.set_title(f"mean {metric} (completed runs)")
    ax_w.set_title(f"worst {metric} (completed runs)")
    for ax in (ax_m, ax_w):
        ax.set_xlabel(x)
        ax.grid(alpha=0.3)
        if categorical:
            ax.set_xticks(range(len(labels)), [str(v) for v in labels])
    if by:
        ax_m.legend()
    fig.tight_layout()
    files.append(folder / f"{metric}.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 4))
    for b, ds in curves.items():
        ax.plot(xs(ds), [100 * d["fall_rate"] for d in ds], "o-", label=f"{by} = {b}" if by else None)
    ax.set_xlabel(x)
    ax.set_ylabel("runs that did not complete (%)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    if categorical:
        ax.set_xticks(range(len(labels)), [str(v) for v in labels])
    if by:
        ax.legend()
    fig.tight_layout()
    files.append(folder / "fall_rate.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    files.append(folder / "summary.txt")
    files[-1].write_text(format_table(table, x, metric, by) + "\n")
    return files
