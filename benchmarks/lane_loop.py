"""The lane loop's compiled time per W1-like run, and the share of it that is not the plant.

W1-like runs as ``benchmarks/sweep.py`` draws them (tzafestas-small, computed torque, lambda
= 150, 10 steps, 2 ms control, 0.5 ms RK4, a random plant of up to 30 % uncertainty). Each
round prepares ``--runs`` runs (not timed) and times one ``advance_batch(runs, threads=1,
lanes=True)`` call: the compiled lane loop alone. Then the plant alone: as many
``lanes.rk4_record`` calls (one sample of 4 substeps for 8 lanes each) as the loop made,
from a compiled loop, so that ``loop - plant`` is the loop's non-plant time (the law, the
measurement and log, the monitors' replay, the bookkeeping). Prints medians and the spread
(min-max) in ms per run. One thread.

    python benchmarks/lane_loop.py [--runs N] [--repeats R]
    python benchmarks/lane_loop.py --perf SECONDS   # loop for perf; writes /tmp/perf-PID.map

Under perf (this VM: no hardware counters)::

    perf record -e cpu-clock -F 4000 -o lanes.data python benchmarks/lane_loop.py --perf 20
    perf report -i lanes.data --no-children --sort sym
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bipedlab.dynamics import lanes as LN  # noqa: E402
from bipedlab.dynamics import lanes_codegen as LC  # noqa: E402
from bipedlab.sim.batch import advance_batch  # noqa: E402
from bipedlab.sim.simulate import prepare  # noqa: E402
from bipedlab.sweep import load_config  # noqa: E402
from sweep import w1_config  # noqa: E402


def w1_jobs(n: int, seed: int = 7):
    cfg = load_config(w1_config(n, seed=seed))
    builds = [cfg.spec(i).scenario.build() for i in range(n)]
    return [(p, c, kw) for p, c, kw in builds]


def prepared(jobs):
    return [prepare(p, c, **kw) for p, c, kw in jobs]


@njit(cache=True, nogil=True)
def _plant_only(B, Xl, x0, h, steps, n, k, calls, Rx, Ra, Rs, Rc, Rok, Wk):
    """``calls`` rk4_record calls of one sample, restarting from x0 each time (the loop loads
    a fresh state per sample too)."""
    L = LN.LANES
    for _ in range(calls):
        for i in range(2 * n * L):
            Xl[i] = x0[i]
        LN.rk4_record(B, Xl, h, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk)
    return Xl[0]


def plant_seconds(runs_done, calls: int) -> float:
    """Wall seconds of ``calls`` rk4_record calls on the lane buffer of the first 8 runs."""
    r0 = runs_done[0]
    n, k = r0.n, r0.n_in
    L = LN.LANES
    lay = LC.layout(n, k)
    prow = np.array(LC.used_parameters(n, k), dtype=np.int64)
    steps = int(round(r0.O[0] / r0.O[1]))
    B = np.zeros(lay["rows"] * L)
    x0 = np.zeros(2 * n * L)
    for q in range(L):
        r = runs_done[q % len(runs_done)]
        P = r.Ps[0]
        for row, p in enumerate(prow):
            B[row * L + q] = P[p]
        th = r.Lg[100, 8 : 8 + 2 * n]  # a mid-step state of the run's log, its torques
        for i in range(2 * n):
            x0[i * L + q] = th[i]
        for j in range(k):
            B[(lay["tau"] + j) * L + q] = r.Lg[100, 8 + 2 * n + j]
    Xl = np.zeros(2 * n * L)
    Rx, Ra, Rs, Rc, Rok, Wk = LN.record_buffers(n, steps)
    args = (B, Xl, x0, r0.O[1], steps, n, k)
    _plant_only(*args, 1, Rx, Ra, Rs, Rc, Rok, Wk)
    t0 = time.perf_counter()
    _plant_only(*args, calls, Rx, Ra, Rs, Rc, Rok, Wk)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--perf", type=float, default=0.0, help="loop this many seconds, then write the perf map")
    args = ap.parse_args()
    jobs = w1_jobs(args.runs)
    runs = prepared(jobs)
    advance_batch(runs, threads=1, lanes=True)  # compile / load the cache
    if args.perf > 0:
        t_end = time.perf_counter() + args.perf
        count = 0
        while time.perf_counter() < t_end:
            advance_batch(prepared(jobs), threads=1, lanes=True)
            count += 1
        import bipedlab
        from perf_map import write_map

        path, nsym = write_map(os.path.dirname(bipedlab.__file__))
        print(f"{count} batches of {args.runs}; wrote {path} ({nsym} JIT symbols)")
        return
    results = [r.finish() for r in runs]
    samples = sum(r.t.size for r in results)
    sim = sum(r.duration for r in results)
    # Samples whose plant ran in lanes: one rk4_record call per group and sample, at most.
    groups = -(-args.runs // LN.LANES)
    calls = groups * max(r.t.size for r in results)
    loop, plant = [], []
    for _ in range(args.repeats):
        rs = prepared(jobs)
        t0 = time.perf_counter()
        advance_batch(rs, threads=1, lanes=True)
        loop.append((time.perf_counter() - t0) / args.runs * 1e3)
        plant.append(plant_seconds(rs, calls) / args.runs * 1e3)
    loop, plant = np.array(loop), np.array(plant)
    other = loop - plant

    def fmt(v):
        return f"{np.median(v):6.3f} ms (spread {v.min():.3f}-{v.max():.3f})"

    per = samples / args.runs
    print(f"{args.runs} W1-like runs, {sim / args.runs:.3f} s simulated and {per:.0f} samples each, "
          f"one thread, {args.repeats} rounds")  # fmt: skip
    print(f"  lane loop, compiled call per run: {fmt(loop)}  ({sim / args.runs / np.median(loop) * 1e3:.0f}x "
          "real time)")  # fmt: skip
    print(f"  plant alone (rk4_record x {calls}):  {fmt(plant)}")
    print(f"  loop minus plant per run:        {fmt(other)}  "
          f"({np.median(other) * 1e6 / per:.0f} ns per sample)")  # fmt: skip


if __name__ == "__main__":
    main()
