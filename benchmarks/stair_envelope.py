"""Recompute the designs of bipedlab.gaits.stair_envelope (other treads, tzafestas-human, torso leans).

    python benchmarks/stair_envelope.py human              # Froude-scaled seed at 0.147 m, then 5 mm apart
    python benchmarks/stair_envelope.py tread --tread 0.42 # continuation in tread at 0.08 m, then in rise
    python benchmarks/stair_envelope.py lean               # 10 cm, torso lean held, 0.58 -> 0 by 0.01
    python benchmarks/stair_envelope.py corners            # every tabulated design on Table III's corners
    python benchmarks/stair_envelope.py robust-down        # descents robust to the 45 % corners (D71)
    python benchmarks/stair_envelope.py robust-down-human  # the same for tzafestas-human (D71)

Each prints what it found (margins, simulations, time) and, for the tables, the entries as Python.
CPU: a design is 300-500 simulations of 8-12 steps (5-25 s); the human continuation ~5 min.
"""

import argparse
import time

from bipedlab import models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE


def _print(table):
    for k in sorted(table, key=lambda k: k[1]):
        print(f"    {k!r}:\n        {table[k]!r},")


def human(a):
    small, big = models.get("tzafestas-small"), models.get("tzafestas-human")
    x = SE.froude_scaled(SD.STAIR_TABLE[SD._key(small.name, 0.10, 0.362)][0], small, big)
    x, m, n, dt = SE.search_robust(big, 0.147, 0.533, x, maxiter=500, which=SE.cases(big)[:1])
    print(f"seed 0.147 m: margin {m:.3f}, {n} simulations, {dt:.0f} s")
    rises = [round(0.15 + 0.005 * k, 3) for k in range(7)] + [round(0.145 - 0.005 * k, 3) for k in range(9)]
    _print(SE.continue_designs(big, 0.533, (0.147, x), rises, steps=12))


def tread(a):
    M = models.get("tzafestas-small")
    x = list(SD.STAIR_TABLE[SD._key(M.name, 0.08, 0.362)][0])
    step = 0.01 if a.tread > 0.362 else -0.005
    d = 0.362
    while abs(d - a.tread) > 1e-9:
        d = round(d + step, 4)
        x, m, n, dt = SE.search_robust(M, 0.08, d, x, maxiter=300, which=SE.cases(M)[:1], match=step < 0)
        print(f"tread {d}: margin {m:.3f}, {n} simulations, {dt:.0f} s")
        if m < SD.MIN_MARGIN:
            return
    _print(SE.continue_designs(M, a.tread, (0.08, x), [0.08, 0.09, 0.10, 0.11, 0.07, 0.06, 0.05]))


def lean(a):
    M = models.get("tzafestas-small")
    x = list(SD.STAIR_TABLE[SD._key(M.name, 0.10, 0.362)][0])
    for k in range(1, 59):
        tl = round(0.58 - 0.01 * k, 2)
        y, m, n, dt = SE.search_robust(M, 0.10, 0.362, x, maxiter=400, which=SE.cases(M)[:1],
                                       hold={"torso_lean": tl})  # fmt: skip
        r = SD.simulate_design(M, 0.10, 0.362, SD._options(y), steps=20)
        print(f"lean {tl}: margin {m:.3f} (20 steps {SD.walk_margin(r, 0.10, 0.362, 20):.3f}), {dt:.0f} s",
              [round(float(v), 4) for v in y])  # fmt: skip
        if m >= SD.MIN_MARGIN:
            x = list(y)


def corners(a):
    for name, mm in sorted({(k[0], k[2]) for k in SD.STAIR_TABLE}):
        for h in SD.tabulated(name, mm / 1000.0):
            got = SE.case_margins(models.get(name), h, mm / 1000.0, SD.stair_design(name, h, mm / 1000.0))
            print(name, mm, h, {k: ("walks" if c else "fails", round(m, 3)) for k, (m, c, _) in got.items()})


def robust_down(a):
    """D71 (robustdown): from the -0.03 m branch row of DESCENT_BRANCHES with the start loaded to 1.6
    weights (it walks all five cases as it is), continued 5 mm apart up to -0.015 m and down to -0.06 m,
    150 simulations of 20 stairs on the five cases a rise (recorded_margin)."""
    M = models.get("tzafestas-small")
    row = SD.DESCENT_BRANCHES[("tzafestas-small", 362)][(-4, -3)][-3][0]
    seed = [*SD._row(row, -0.03), 1.6]
    kept, m20, m60, _ = SE.verify_robust(M, -0.03, 0.362, seed)
    print(f"seed -0.03 m: kept {kept}, worst of five {m20:.3f}, 60 on CT exact {m60:.3f}")
    rises = [round(-0.015 - 0.005 * k, 3) for k in range(10)]
    table = SE.continue_robust_descents(M, 0.362, (-0.03, seed), rises)
    if kept:
        table[SD._key(M.name, -0.03, 0.362)] = (tuple(round(float(v), 4) for v in seed), round(m20, 4))
    _print(table)


def robust_down_human(a):
    """D71 (robustdown), tzafestas-human at tread 0.533 m: the table's -0.02 and -0.03 m rows with the swing
    knee lifted 0.10 rad less and the swing 0.05 of the step longer (verified as they are); -0.04 m that
    change with start_load 1.3, searched (200 simulations); then continued to -0.045 and -0.05 m."""
    M = models.get("tzafestas-human")
    table = {}
    for cm in (-2, -3, -4):
        x = list(SD._row(SD.STAIR_TABLE[("tzafestas-human", cm, 533)][0], cm / 100.0))
        x[2], x[4] = round(x[2] + 0.05, 4), round(x[4] - 0.10, 4)
        if cm == -4:
            x, worst, n, dt = SE.search_robust(M, -0.04, 0.533, x + [1.3], steps=20, maxiter=200,
                                               grade=SE.recorded_margin)  # fmt: skip
            x = [round(float(v), 4) for v in x]
            print(f"-0.04 m: search worst {worst:.3f}, {n} simulations, {dt:.0f} s")
        kept, m20, m60, _ = SE.verify_robust(M, cm / 100.0, 0.533, x)
        print(f"{cm / 100:g} m: kept {kept}, worst of five {m20:.3f}, 60 on CT exact {m60:.3f}")
        if kept:
            table[SD._key(M.name, cm / 100.0, 0.533)] = (tuple(x), round(m20, 4))
    seed = table.get(("tzafestas-human", -4, 533))
    if seed:
        more = SE.continue_robust_descents(M, 0.533, (-0.04, list(seed[0])), [-0.045, -0.05], maxiter=200)
        table.update(more)
    _print(table)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("human", "tread", "lean", "corners", "robust-down", "robust-down-human"))
    ap.add_argument("--tread", type=float, default=0.42)
    a = ap.parse_args()
    t0 = time.perf_counter()
    {"human": human, "tread": tread, "lean": lean, "corners": corners, "robust-down": robust_down,
     "robust-down-human": robust_down_human}[a.what](a)
    print(f"# {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
