"""W1's compiled loop alone: CPU time of ``PreparedRun.advance`` (the C or numba ``drive``),
without ``prepare`` and ``finish`` (issue 19, D41).

W1 as ``benchmarks/w1_walk.py`` builds it. Each run is prepared outside the timing, then its
``advance`` (the whole 10-step walk in the compiled loop) is timed with
``time.process_time_ns`` (CPU time of this process: a shared machine's other jobs do not
count, its cache and frequency effects do). Median and minimum over ``--runs`` runs.

    python benchmarks/w1_loop.py [--runs 150] [--spin SECONDS]

``--spin S`` runs the loop for about S seconds and prints nothing else: a target for
``perf record -e cpu-clock`` (the profile of D41).
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

from bipedlab import _ccore, models  # noqa: E402
from bipedlab.control import ComputedTorque  # noqa: E402
from bipedlab.gaits.tzafestas import walking_gait  # noqa: E402
from bipedlab.scenario import TZAFESTAS_WALK  # noqa: E402
from bipedlab.sim.simulate import prepare  # noqa: E402


def w1_prepare():
    """A fresh PreparedRun of W1 (a function: each timed run needs its own)."""
    m = models.get("tzafestas-small")
    g = walking_gait(m, **TZAFESTAS_WALK[m.name], post_impact_rates=True)
    ct = ComputedTorque(m, g.reference, bandwidth=150.0, outputs=g.outputs, blend=g.blend)
    kw = dict(initial=(g.theta0, g.dtheta0), steps=10, mu=0.66, contact="stop")
    return lambda: prepare(m, ct, **kw)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=150)
    ap.add_argument("--spin", type=float, default=0.0)
    args = ap.parse_args(argv)
    make = w1_prepare()
    run = make()
    run.advance()  # compile or load, and the check below
    res = run.finish()
    if res.status.name != "COMPLETED_STEPS" or res.n_steps != 10:
        raise SystemExit(f"W1 ended {res.status.name}")
    if args.spin > 0:
        t_end = time.perf_counter() + args.spin
        while time.perf_counter() < t_end:
            r = make()
            r.advance()
        return 0
    cpu = []
    for _ in range(args.runs):
        r = make()
        t0 = time.process_time_ns()
        r.advance()
        cpu.append(time.process_time_ns() - t0)
    ms = [c * 1e-6 for c in cpu]
    print(
        f"W1 loop ({_ccore.choice()} core), CPU ms per run over {args.runs}: "
        f"median {statistics.median(ms):.3f}, min {min(ms):.3f}, load {os.getloadavg()[0]:.2f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
