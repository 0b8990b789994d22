"""Benchmark: what :func:`bipedlab.simulate`'s Ctrl-C handler costs a call (D164).

Run from the repository root::

    python benchmarks/interrupt_overhead.py             # --rounds 41 --number 20
    python benchmarks/interrupt_overhead.py --quick --json out.json

What is measured
----------------
``simulate`` puts its SIGINT handler in place for the run and takes it back after
(:mod:`bipedlab.sim._interrupt`: ``guard``/``release``, two ``sigaction`` calls), and its loop reads the
request between the compiled loop's calls. Each case is timed with the handler (as shipped) and without
(``_interrupt.guard`` replaced by ``lambda: 0``: the path of a run outside the main thread, the code
before D164 but for one ``if``), call by call in alternating order (``--rounds`` x ``--number`` calls
of each), so that a slow phase of a shared machine hits both alike: the medians of each, and the
median of the paired differences (each call with the handler less its neighbour without). Cases:
the default 20-step walk (computed torque in the compiled loop), a 1-step simulation (the planner's
size), the same step with the controller in Python (``python_loop=True``: the loop's request is read
at each of its ~230 samples), and ``guard()`` + ``release()`` alone.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time


def cases():
    """{name: zero-argument callable}: each one simulate() call."""
    from bipedlab import simulate
    from bipedlab.scenario import Scenario

    out = {}
    for name, steps, extra in (("walk 20 steps", 20, {}), ("1 step", 1, {}),
                               ("1 step, Python loop", 1, {"python_loop": True})):  # fmt: skip
        plant, ctrl, kw = Scenario(steps=steps).build()
        kw = {**kw, **extra}
        out[name] = lambda plant=plant, ctrl=ctrl, kw=kw: simulate(plant, ctrl, **kw)
    return out


def timed(fn, number: int) -> float:
    t0 = time.perf_counter()
    for _ in range(number):
        fn()
    return (time.perf_counter() - t0) / number


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=41)
    p.add_argument("--number", type=int, default=20)
    p.add_argument("--quick", action="store_true", help="--rounds 11 --number 5")
    p.add_argument("--json", help="write the numbers here")
    args = p.parse_args(argv)
    rounds, number = (11, 5) if args.quick else (args.rounds, args.number)

    from bipedlab.sim import _interrupt

    real = _interrupt.guard
    runs = cases()
    for fn in runs.values():  # warm: plans, caches, first-call costs
        fn()
    times: dict = {name: {"with": [], "without": []} for name in runs}
    for name, fn in runs.items():
        fn()  # the case's caches warm again after the other cases ran
        for k in range(rounds * number):
            # call by call, the two in alternating order: adjacent calls see the same machine
            for which in (("with", "without") if k % 2 == 0 else ("without", "with")):
                _interrupt.guard = real if which == "with" else (lambda: 0)
                try:
                    times[name][which].append(timed(fn, 1))
                finally:
                    _interrupt.guard = real
    pair = []
    for _ in range(rounds):
        pair.append(timed(lambda: _interrupt.release(_interrupt.guard()), 2000))
    rows = {}
    for name, t in times.items():
        w, wo = statistics.median(t["with"]), statistics.median(t["without"])
        paired = statistics.median(a - b for a, b in zip(t["with"], t["without"], strict=True))
        rows[name] = dict(with_us=w * 1e6, without_us=wo * 1e6, overhead_us=paired * 1e6,
                          overhead_pct=100 * paired / wo)  # fmt: skip
    rows["guard + release"] = dict(with_us=statistics.median(pair) * 1e6)
    print(f"{'case':<22} {'with (us)':>11} {'without (us)':>13} {'paired difference':>18}")
    for name, r in rows.items():
        if "without_us" in r:
            print(f"{name:<22} {r['with_us']:>11.1f} {r['without_us']:>13.1f} "
                  f"{r['overhead_us']:>+8.2f} us ({r['overhead_pct']:+.2f} %)")  # fmt: skip
        else:
            print(f"{name:<22} {r['with_us']:>11.2f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(rounds=rounds, number=number, rows=rows), fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
