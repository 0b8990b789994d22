"""Sweep throughput: simulated seconds per wall second of W1-like runs, by executor.

W1-like: tzafestas-small, computed torque (lambda = 150), the scenario's default gait
(Tzafestas §4.1, ``bipedlab.gaits.tzafestas``), 10 steps (~4.95 s simulated), 2 ms control,
0.5 ms RK4, on a random plant of up to 30 % uncertainty.

* single run: one ``simulate`` in this process, median of repeats (no sweep machinery);
* local pool with 1 and 2 workers, and a Dask LocalCluster with 2 workers: whole sweeps
  through ``run_sweep`` (part files and consolidation included), median of repeats. Each is
  measured at N and 2N runs: the *end-to-end* rate of the 2N sweep, and the *marginal* rate
  (extra simulated seconds over extra wall seconds) which discounts the fixed cost of
  starting the workers (spawned processes importing bipedlab and loading the numba cache);
* the batched path ``bipedlab.sim.batch`` (one compiled call advances many robots,
  ``numba.prange`` over them), in a child process allowed every core: ``simulate_batch`` on
  N prepared scenarios per thread count, without and with ``lanes`` (the plants of 8 robots
  per SIMD instruction: numba's ``bipedlab.sim._lanes_loop`` and, when the C core is built,
  C's ``_csrc/lanes.c``, in the same run), the compiled call alone
  (``advance_batch``: no ``prepare``, no ``finish``), and whole in-process sweeps
  (``run_sweep`` with ``workers=0``, whose chunks take the batched path, in lanes as sweeps do
  by default) with two chunk sizes. The local pool's workers also take the batched path for
  their chunks, one thread each.

The issue's target is 10^4 simulated s per wall s on the 2-core machine; the batched path
removes the per-run Python work, but the compiled loop itself bounds it at about (cores x
the single-run rate): see docs/sweeps.md, "Speed". The last two lines are the ceiling: the
lane plant alone (``rk4_record`` of 8 W1-like plants in calls of one 2 ms sample, from a
compiled loop: no law, monitors, loop bookkeeping or Python), in one process and in as many
processes at once as there are cores. No sweep of these runs can pass it on the machine.

    python benchmarks/sweep.py [--runs N] [--repeats R] [--no-dask]
"""

from __future__ import annotations

import os
import sys

# One thread everywhere (the pool's workers inherit it), except in the batched child.
for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    if not (_v == "NUMBA_NUM_THREADS" and "--batched-child" in sys.argv):
        os.environ[_v] = "1"

import argparse  # noqa: E402
import subprocess  # noqa: E402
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


def batched_rates(n: int, repeats: int) -> list[tuple[str, str]]:
    """Rates of the batched path, measured in a child process that may use every core.

    This process pins numba to one thread (so that the pool's workers inherit one thread
    each), and numba fixes its thread count at the first parallel call: the batched kernel
    (``numba.prange`` over the robots) is therefore timed in a fresh interpreter with
    NUMBA_NUM_THREADS = the core count.
    """
    env = dict(os.environ, NUMBA_NUM_THREADS=str(os.cpu_count() or 1))
    cmd = [sys.executable, __file__, "--batched-child", "--runs", str(n), "--repeats", str(repeats)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        return [("batched kernel (bipedlab.sim.batch)", "failed: " + out.stderr.strip().splitlines()[-1])]
    return [tuple(line.split("\t")) for line in out.stdout.strip().splitlines()]


def batched_child(n: int, repeats: int) -> None:
    """(name, rate) lines: simulate_batch on prepared scenarios per thread count, then whole
    in-process sweeps (run_sweep with workers=0, whose chunks take the batched path)."""
    import numba

    from bipedlab.sim.batch import advance_batch, simulate_batch
    from bipedlab.sim.simulate import prepare

    cfg = load_config(w1_config(n, seed=7))
    builds = [cfg.spec(i).scenario.build() for i in range(n)]
    plants = [b[0] for b in builds]
    ctrls = [b[1] for b in builds]
    initial = [b[2]["initial"] for b in builds]
    kw = {k: v for k, v in builds[0][2].items() if k != "initial"}
    from bipedlab import _ccore

    # Without lanes on the default core; with lanes on numba's lane loop and, when the C core is
    # built, on C's (D40), in the same run: the core is chosen per call (BIPEDLAB_CORE).
    variants = [(False, None, "")]
    variants += [(True, "numba", ", lanes (numba)"), (True, "c", ", lanes (C)")] if _ccore.load() else [
        (True, None, ", lanes")]  # fmt: skip
    for lanes, core, tag in variants:
        if core is not None:
            os.environ[_ccore.ENV] = core
        simulate_batch(plants, ctrls, initial=initial, lanes=lanes, **kw)  # compile / load the cache
        for threads in range(1, numba.config.NUMBA_NUM_THREADS + 1):
            rates, kernel = [], []
            for _ in range(repeats):
                t0 = time.perf_counter()
                results = simulate_batch(plants, ctrls, initial=initial, threads=threads, lanes=lanes, **kw)
                rates.append(sum(r.duration for r in results) / (time.perf_counter() - t0))
                runs = [prepare(p, c, initial=x0, **kw) for p, c, x0 in zip(plants, ctrls, initial)]  # noqa: B905
                t0 = time.perf_counter()
                advance_batch(runs, threads=threads, lanes=lanes)
                wall = time.perf_counter() - t0
                kernel.append(sum(r.finish().duration for r in runs) / wall)
            print(f"simulate_batch of {n}, {threads} thread(s){tag}\t{np.median(rates):.4g}", flush=True)
            print(f"  its compiled call alone{tag}\t{np.median(kernel):.4g}", flush=True)
    os.environ.pop(_ccore.ENV, None)
    for chunk in (16, 64):
        end, marginal = sweep_rates(n, repeats, workers=0, chunk_size=chunk)
        name = f"sweep in-process, batched, chunks of {chunk}"
        print(f"{name}\t{end:.4g}\t{marginal:.4g}", flush=True)


def plant_child(seconds: float) -> None:
    """Print the lane plant's simulated s per wall s alone: ``rk4_record`` of 8 W1-like plants
    (the W1 gait's initial state, gravity-holding torques) in calls of one 2 ms sample, as the
    lane loop calls it, from a compiled loop (benchmarks/lanes.py), for ``seconds`` of wall
    time; the median of blocks of 1000 calls. No law, monitors, loop bookkeeping or Python."""
    from bipedlab.dynamics import lanes as LN
    from lanes import _record_calls

    L = LN.LANES
    builds = [load_config(w1_config(L, seed=7)).spec(i).scenario.build() for i in range(L)]
    plants = [b[0] for b in builds]
    x0 = np.array([np.concatenate(b[2]["initial"]) for b in builds])
    tau = np.array([np.linalg.lstsq(p.input_matrix, p.engine.gravity(x[:5]), rcond=None)[0]
                    for p, x in zip(plants, x0, strict=True)])  # fmt: skip
    g = LN.pack([p.engine.packed(0) for p in plants])
    n, k, steps, h, calls = g.n, g.k, 4, 5e-4, 1000
    g._set("x", x0, 2 * n)
    g._set("tau", tau, k)
    B = g.buffer.reshape(-1)
    o = g.layout
    X0 = B[o["x"] * L : (o["x"] + 2 * n) * L].copy()
    bufs = LN.record_buffers(n, steps)
    _record_calls(B, X0.copy(), h, 2, steps, n, k, *bufs)
    rates = []
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        X = X0.copy()  # every block from the same state: the robots stay near it
        t0 = time.perf_counter()
        _record_calls(B, X, h, calls, steps, n, k, *bufs)
        rates.append(L * calls * steps * h / (time.perf_counter() - t0))
    print(float(np.median(rates)))


def plant_ceiling(seconds: float = 4.0) -> tuple[float, float]:
    """(one process, every core at once) rates of :func:`plant_child`: the lane plant's own
    ceiling, which no sweep of these runs can pass on this machine."""
    cmd = [sys.executable, __file__, "--plant-child", str(seconds)]
    one = float(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) for _ in range(os.cpu_count() or 1)]
    return one, sum(float(p.communicate()[0]) for p in procs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100, help="N: sweeps of N and 2N runs")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--batched-child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--plant-child", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.plant_child is not None:
        plant_child(args.plant_child)
        return
    if args.batched_child:
        batched_child(args.runs, args.repeats)
        return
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
    for name, *rates in batched_rates(args.runs, args.repeats):
        print(f"  {name:<40}" + "".join(f"{r:>12}" for r in rates))
    one, every = plant_ceiling()
    print(f"  {'lane plant alone (rk4_record), 1 process':<40}{one:>12.4g}")
    print(f"  {f'lane plant alone, {os.cpu_count()} processes at once':<40}{every:>12.4g}   (the ceiling)")
    print("target: >= 1e4 simulated s per wall s on 2 cores (issue 8)")


if __name__ == "__main__":
    main()
