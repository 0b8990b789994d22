"""The limits a command checks before it starts work, so that no input costs the machine.

``bipedlab walk``: the output directory must be writable (:mod:`._paths`), the control
period at least :data:`bipedlab.sim.simulate.MIN_PERIOD`, and the run at most
:data:`MAX_WALK_SAMPLES` control samples and :func:`walk_step_limit` steps (the impacts its
memory holds, D176); a run whose log exceeds its memory budget is
announced with the estimate and decimated (``simulate(max_log_bytes=...)``).
``bipedlab sweep``: at most :data:`MAX_SWEEP_RUNS` runs unless ``--max-runs`` raises it.
See docs/guide/command-line.md, "Exit codes and limits".
"""

from __future__ import annotations

import sys

__all__ = [
    "MAX_WALK_SAMPLES",
    "MAX_SWEEP_RUNS",
    "before_walk",
    "walk_estimate",
    "walk_step_limit",
    "check_run_count",
]

#: The most control samples one ``bipedlab walk`` may take (estimated before the run at
#: 0.5 s per step): ~40 min of compute at the ~4e5 samples/s measured for the 5-link model.
#: A 100000-step walk at the default 2 ms period is ~2.6e7 samples.
MAX_WALK_SAMPLES = 10**9

#: The most runs a sweep file may make without ``--max-runs``: 100000 runs of a 20-step walk
#: are ~20 min on 8 workers (a million draws took three hours); a larger count is more often
#: a typo in ``draws`` or a ``linspace`` than a plan.
MAX_SWEEP_RUNS = 100_000

#: Assumed duration of one step (s) where a run is bounded by steps (the catalogue's gaits
#: take 0.4-0.6 s a step).
STEP_TIME = 0.5


def walk_estimate(scenario) -> dict:
    """:func:`bipedlab.sim.simulate.log_estimate` of a walk scenario."""
    from . import models
    from .sim.simulate import log_estimate

    steps = None if scenario.duration is not None else scenario.steps
    return log_estimate(
        models.get(scenario.model), steps=steps, duration=scenario.duration,
        control_period=scenario.control_period, step_time=STEP_TIME,
    )  # fmt: skip


def walk_step_limit(scenario) -> int:
    """The most steps a walk may take: the rows of its impact table's budget at the default
    ``max_log_bytes`` (:data:`bipedlab.sim.options.RECORD_BUDGET_FACTOR` x
    :data:`~bipedlab.sim.options.MAX_LOG_BYTES`, D176), less the two the loop keeps free, so that no
    walk the command accepts by its steps ends ``RECORDS_FULL`` (one bounded by ``--duration`` is
    estimated at :data:`STEP_TIME` a step)."""
    from . import models
    from .sim import _core as C
    from .sim import options as _opts

    n = models.get(scenario.model).n_links
    return _opts.RECORD_BUDGET_FACTOR * _opts.MAX_LOG_BYTES // (8 * C.impact_width(n)) - 2


def before_walk(scenario, out) -> dict:
    """Check a walk before it runs: its output directory, its control period and its size
    (ValueErrors naming the option); say on stderr when its log will be decimated (even
    with --quiet: the figures and result.npz of such a walk hold every k-th sample only)."""
    from . import _paths
    from .sim.simulate import MIN_PERIOD

    _paths.check_output_dir(out, "--out")
    if scenario.control_period < MIN_PERIOD:
        raise ValueError(
            f"control_period must be at least {MIN_PERIOD:g} s, got {scenario.control_period!r}: a finer "
            "period is below what the simulator resolves (times to ~1e-12 s) and far below any time "
            "scale of a walking biped"
        )
    est = walk_estimate(scenario)
    if est["samples"] > MAX_WALK_SAMPLES:
        raise ValueError(
            f"the walk would take about {est['samples']:.3g} control samples (steps/duration over "
            f"control_period, {STEP_TIME:g} s a step), above the limit of {MAX_WALK_SAMPLES:.0e} "
            "(~40 min of compute): shorten it or lengthen the control period"
        )
    steps = scenario.steps if scenario.duration is None else scenario.duration / STEP_TIME
    most = walk_step_limit(scenario)
    if steps > most:
        # The samples' limit alone let through walks of up to 2e9 x control_period steps (4e6 at the
        # default period), past the impact table's budget: they ran ~20 min and ended records_full
        # (review19).
        raise ValueError(
            f"the walk would take about {steps:.3g} steps (--steps, or --duration at {STEP_TIME:g} s a "
            f"step), more than the {most} impacts a run records in its memory budget "
            "(RECORD_BUDGET_FACTOR x max_log_bytes, D176; it would end with status records_full): shorten it"
        )
    if est["stride"] > 1:
        print(
            f"bipedlab walk: about {est['samples']:.3g} samples, a {est['full_bytes'] / 2**30:.2f} GiB log: "
            f"keeping every {est['stride']}th sample or so ({est['kept_bytes'] / 2**20:.0f} MiB); "
            "impacts and events are kept whole",
            file=sys.stderr,
        )
    return est


def check_run_count(n_runs: int, max_runs: int | None) -> int:
    """The sweep's run count if it is within the limit (``max_runs``, default
    :data:`MAX_SWEEP_RUNS`), else a ValueError saying how to raise it."""
    limit = MAX_SWEEP_RUNS if max_runs is None else max_runs
    if n_runs > limit:
        raise ValueError(
            f"the sweep has {n_runs} runs, above the limit of {limit}: check its axes and draws, "
            "or raise the limit with --max-runs"
        )
    return n_runs
