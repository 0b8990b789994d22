"""Sweep throughput: simulated seconds per wall second of W1-like runs, by executor.

W1-like: tzafestas-small, computed torque (lambda = 150), posture gait, 10 steps, 2 ms
control, 0.5 ms RK4 (benchmarks/w1_walk.py), on a random plant of up to 30 % uncertainty.

* single run: one ``simulate`` in this process, median of repeats (no sweep machinery);
* local pool with 1 and 2 workers, and a Dask LocalCluster with 2 workers: whole sweeps
  through ``run_sweep`` (part files and consolidation included), median of repeats. Each is
  measured at N and 2N runs: the *end-to-end* rate of the 2N sweep, and the *marginal* rate
  (extra simulated seconds over extra wall seconds) which discounts the fixed cost of
  starting the workers (spawned processes importing bipedlab and loading the numba cache);
* the batched kernel ``bipedlab.sim.batch`` when it is importable.

The issue's target, 10^4 simulated s per wall s on the 2-core machine, is for the batched
path: per-run Python overhead caps the pool at about (cores x single-run rate).

    python benchmarks/sweep.py [--runs N] [--repeats R] [--no-dask]
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import cpu_name  # noqa: E402
from bipedlab.scenario import Scenario  # noqa: E402
from bipedlab.sweep import load_config, run_sweep  # noqa: E402


def w1_config(n: int, seed: int) -> dict:
    return {
        "sweep": {"name": "w1-like", "seed": seed, "draws": n},
        "base": {"model": "tzafestas-small", "controller": "ct", "pattern": "random", "steps": 10},
        "axes": [{"name": "uncertainty", "uniform": [0.0, 0.3]}],
    }


def single_rate(repeats: int) -> float:
    s = Scenario(steps=10)
    r = s.run()  # compile / load the cache
    assert r.success, r.status
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = s.run()
        rates.append(r.duration / (time.perf_counter() - t0))
    return float(np.median(rates))


def sweep_rates(n: int, repeats: int, **executor) -> tuple[float, float]:
    """(end-to-end rate of 2n runs, marginal rate between n and 2n runs), medians."""
    ends, margins = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeats):
            res = {}
            for size in (n, 2 * n):
                # a new seed each time: nothing is resumed or cached between measurements
                cfg = load_config(w1_config(size, seed=1000 * k + size))
                t0 = time.perf_counter()
                s = run_sweep(cfg, Path(tmp) / f"r{k}-{size}.csv", progress=False, **executor)
                res[size] = (s.sim_seconds, time.perf_counter() - t0)
            ends.append(res[2 * n][0] / res[2 * n][1])
            d_sim, d_wall = res[2 * n][0] - res[n][0], res[2 * n][1] - res[n][1]
            margins.append(d_sim / d_wall if d_wall > 0 else float("nan"))
    return float(np.median(ends)), float(np.median(margins))


def batched_rate(n: int, repeats: int) -> str:
    try:
        from bipedlab.sim import batch
    except ImportError:
        return "not available (bipedlab.sim.batch is not importable yet)"
    cfg = load_config(w1_config(n, seed=7))
    builds = [cfg.spec(i).scenario.build() for i in range(n)]
    plants = [b[0] for b in builds]
    ctrls = [b[1] for b in builds]
    kw = {k: v for k, v in builds[0][2].items() if k != "initial"}
    try:
        results = batch.simulate_batch(plants, ctrls, initial=builds[0][2]["initial"], **kw)
        rates = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            results = batch.simulate_batch(plants, ctrls, initial=builds[0][2]["initial"], **kw)
            rates.append(sum(r.duration for r in results) / (time.perf_counter() - t0))
    except TypeError as err:  # its API is not settled: say so rather than guess further
        return f"bipedlab.sim.batch found, but simulate_batch(plants, controllers, ...) failed: {err}"
    return f"{np.median(rates):.4g}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100, help="N: sweeps of N and 2N runs")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    print(f"CPU: {cpu_name()}, {os.cpu_count()} logical cores; load average {os.getloadavg()[0]:.2f}")
    print(f"W1-like sweeps of {args.runs} and {2 * args.runs} runs, medians of {args.repeats}")
    print("simulated seconds per wall second:")
    single = single_rate(max(5, 5 * args.repeats))
    print(f"  {'single run (simulate, this process)':<40}{single:>10.4g}")
    setups = [("local pool, 1 worker", dict(workers=1)), ("local pool, 2 workers", dict(workers=2))]
    if not args.no_dask:
        setups.append(("Dask LocalCluster, 2 workers", dict(dask_local=2)))
    print(f"  {'':<40}{'end-to-end':>12}{'marginal':>12}")
    for name, ex in setups:
        end, marginal = sweep_rates(args.runs, args.repeats, **ex)
        print(f"  {name:<40}{end:>12.4g}{marginal:>12.4g}")
    print(f"  {'batched kernel (bipedlab.sim.batch)':<40}{batched_rate(args.runs, args.repeats)}")
    print("target: >= 1e4 simulated s per wall s on 2 cores -- reachable only by the batched kernel")


if __name__ == "__main__":
    main()
