"""Benchmark: what a ``max_wall_time`` that is never reached costs a compiled run (D169, review17).

Run from the repository root::

    python benchmarks/wall_check_overhead.py              # --calls 150
    python benchmarks/wall_check_overhead.py --quick --chunks 4096,512 --json out.json

What is measured
----------------
Under ``max_wall_time`` a built-in law's loop is lent a prefix of the log
(``bipedlab.sim.simulate.WALL_CHECK_SAMPLES`` samples) so that it returns and the clock is read; a
limit never reached leaves the run bit for bit as it was, and costs those returns. Each case is timed
without a limit and with ``max_wall_time=1e6`` (and, with ``--chunks``, at other prefix lengths), call
by call in alternating order, so that a slow phase of a shared machine hits each alike: the medians,
and the median of the paired differences (each call with the limit less its neighbour without).
Cases: the default 20-step walk (~5100 samples: one prefix return) and a 60 s walk (~30 100 samples).
"""

from __future__ import annotations

import argparse
import importlib
import json
import statistics
import sys
import time


def cases() -> dict:
    """{name: (plant, controller, options)}: each one simulate() call."""
    from bipedlab.scenario import Scenario

    walk = Scenario().build()
    plant, ctrl, kw = Scenario(steps=1).build()
    return {"walk 20 steps": walk, "duration 60 s": (plant, ctrl, {**kw, "steps": None, "duration": 60.0})}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--calls", type=int, default=150, help="calls of each variant, interleaved")
    p.add_argument("--quick", action="store_true", help="--calls 30")
    p.add_argument("--chunks", default="4096", help="prefix lengths to time with the limit (comma list)")
    p.add_argument("--json", help="write the numbers here")
    args = p.parse_args(argv)
    calls = 30 if args.quick else args.calls
    chunks = [int(c) for c in args.chunks.split(",")]

    from bipedlab import simulate

    S = importlib.import_module("bipedlab.sim.simulate")  # the module, not the function
    shipped = S.WALL_CHECK_SAMPLES
    variants = {"no limit": (None, shipped), **{f"limit, {c}": (1e6, c) for c in chunks}}
    rows: dict = {}
    try:
        for name, (plant, ctrl, kw) in cases().items():
            n = simulate(plant, ctrl, **kw).t.size  # warm: plans, caches, first-call costs
            times: dict = {v: [] for v in variants}
            for k in range(calls):
                for v in (list(variants) if k % 2 == 0 else list(reversed(variants))):
                    limit, S.WALL_CHECK_SAMPLES = variants[v]
                    t0 = time.perf_counter()
                    simulate(plant, ctrl, **kw, max_wall_time=limit)
                    times[v].append(time.perf_counter() - t0)
            base = times["no limit"]
            for v, t in times.items():
                paired = statistics.median(a - b for a, b in zip(t, base, strict=True))
                mid = statistics.median(base)
                rows[f"{name} | {v}"] = dict(samples=n, median_ms=statistics.median(t) * 1e3,
                                             paired_us=paired * 1e6, paired_pct=100 * paired / mid)
    finally:
        S.WALL_CHECK_SAMPLES = shipped
    print(f"{'case | variant':<36} {'samples':>8} {'median (ms)':>12} {'paired difference':>22}")
    for name, r in rows.items():
        print(f"{name:<36} {r['samples']:>8} {r['median_ms']:>12.3f} {r['paired_us']:>+10.1f} us "
              f"({r['paired_pct']:+.2f} %)")  # fmt: skip
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(calls=calls, rows=rows), fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
