"""The animation of the default walk: CPU seconds of ``viz.animate`` against its budget.

``bipedlab walk`` (README Quick start) writes ``walk.gif`` of the default 20-step walk; the
issue that asked for it gave the animation a budget of 10 s. This measures it (CPU time of
the process, median and minimum of ``--repeats`` renders) and the GIF's size (budget 2 MB),
instead of a timed test: on the shared 2-core machines a timed test fails under other jobs'
load (it read 11.3 s at load 2.9 and passed at 1.8, 2026-12-18).

    python benchmarks/animate.py [--repeats R]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from bipedlab import viz
from bipedlab.scenario import Scenario

BUDGET_S = 10.0
BUDGET_BYTES = 2_000_000


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    result = Scenario().run()
    cpu = []
    with tempfile.TemporaryDirectory() as d:
        gif = Path(d) / "walk.gif"
        for _ in range(args.repeats):
            t0 = time.process_time()
            viz.animate(result, gif)
            cpu.append(time.process_time() - t0)
        size = gif.stat().st_size
    med = float(np.median(cpu))
    print(f"default walk: {result.n_steps} steps, {result.t[-1]:.2f} s simulated")
    print(
        f"viz.animate CPU: median {med:.2f} s, min {min(cpu):.2f} s over {args.repeats} "
        f"(budget {BUDGET_S:.0f} s)"
    )
    print(f"walk.gif: {size / 1e6:.2f} MB (budget {BUDGET_BYTES / 1e6:.0f} MB)")
    ok = med < BUDGET_S and size < BUDGET_BYTES
    print("PASS" if ok else "FAIL")


if __name__ == "__main__":
    main()
