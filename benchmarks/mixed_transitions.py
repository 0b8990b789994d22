"""The change-of-sign grid of tzafestas-small at tread 0.362 m (D83 (mixtransit)): does each plan and walk?

    python benchmarks/mixed_transitions.py [--climbs 0.01-0.11] [--descents -0.07--0.01] [--order both]
           [--timeout 120] [--out grid.jsonl]
    python benchmarks/mixed_transitions.py --flights 0-9 [--region -0.04,-0.01,0.05,0.11] [--steps 50]

For every whole centimetre c of climb (default 0.01 ... 0.11 m) and d of descent (-0.07 ... -0.01 m),
the staircases (c, c, d, d) (climb -> descent) and (d, d, c, c) (descent -> climb), 154 in all, each
planned cold by ``mixed_staircase_gait`` (the planner ``walk --terrain stairs`` uses) under a CPU-time
limit, walked (computed torque, lambda = 150, exact model, mu = 0.66, every violation recorded) and
checked as the tests check a walk (``mixed_wide.check``: every impact admissible and in the cone
recomputed from its impulse, the trailing foot lifting off, the reaction in the cone, each foot on its
own tread 2 cm clear of its ends, the swing foot above the staircase). Prints one line a staircase
(walks, with the worst margins; refused, with the planner's reason; the walk's first failure; the time
limit) and the two grids, climb -> descent and descent -> climb, as tables of W (walks) / R (refused) /
F (plans but the walk fails) / T (time limit). ``--out``: one JSON line a staircase.

``--flights``: instead, the seeded random staircases of both signs (``random_staircase(..., sign=0)``, 50
steps) at those seeds, drawn in ``--region`` (``MIXED_REGION``'s down and up parts for the run), each
planned, walked and checked as above (``mixed_wide.run``), with whether its plan needed the second search
(``_mixed_transit.retry``: the posed and searched tiers, D83) and how many searches it ran.
"""

import argparse
import json
import re
import resource

import numpy as np

from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from mixed_wide import KEY, TREAD, run, seeds


def centimetres(text):
    """'0.01-0.11' or '-0.07--0.01' or '0.05,0.07' -> the whole centimetres (m)."""
    if "," in text:
        return [float(v) for v in text.split(",")]
    m = re.fullmatch(r"(-?[0-9.]+)-(-?[0-9.]+)", text)
    if not m:
        return [float(text)]
    a, b = (int(round(float(v) * 100)) for v in m.groups())
    return [cm / 100.0 for cm in range(min(a, b), max(a, b) + 1)]


def reason(line):
    """The short reason of a refusal line: the step and what it would do."""
    m = re.search(r"(step \d+ \(onto a rise of [^)]*\)) (.*?)(?: on the nominal model|;|$)", line)
    return f"{m.group(1)} {m.group(2)}" if m else line[:160]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--climbs", default="0.01-0.11")
    ap.add_argument("--descents", default="-0.07--0.01")
    ap.add_argument("--order", choices=("both", "up-down", "down-up"), default="both")
    ap.add_argument("--timeout", type=float, default=120.0, help="CPU seconds a plan may take")
    ap.add_argument("--out", default=None)
    ap.add_argument("--flights", default=None, help="seeds (0-9): the random flights of both signs instead")
    ap.add_argument("--region", default=None, help="--flights: MIXED_REGION for the run, down lo,hi,up lo,hi")
    ap.add_argument("--steps", type=int, default=50)
    a = ap.parse_args()
    if a.flights:
        return flights(a)
    climbs, descents = centimetres(a.climbs), centimetres(a.descents)
    orders = {"both": ("up-down", "down-up"), "up-down": ("up-down",), "down-up": ("down-up",)}[a.order]
    grid = {}
    out = open(a.out, "w") if a.out else None  # noqa: SIM115 (written line by line as the grid runs)
    for order in orders:
        for c in climbs:
            for d in descents:
                rises = (c, c, d, d) if order == "up-down" else (d, d, c, c)
                t0 = resource.getrusage(resource.RUSAGE_SELF).ru_utime
                line = run(rises, a.timeout)
                spent = resource.getrusage(resource.RUSAGE_SELF).ru_utime - t0
                kind = line.split(" ")[0]
                grid[(order, c, d)] = {"WALKS": "W", "REFUSED": "R", "WALK": "F"}.get(kind, "T")
                print(f"{order} {', '.join(f'{r:g}' for r in rises)}: "
                      f"{line if kind == 'WALKS' else kind + ': ' + reason(line)} [{spent:.1f} s]",
                      flush=True)  # fmt: skip
                if out:
                    out.write(json.dumps(dict(order=order, rises=rises, outcome=grid[(order, c, d)],
                                              line=line, cpu=spent)) + "\n")  # fmt: skip
                    out.flush()
    for order in orders:
        print(f"\n{order}: rows climb (m), columns descent (m)")
        print("       " + " ".join(f"{d:6.2f}" for d in descents))
        for c in climbs:
            print(f"{c:6.2f} " + " ".join(f"{grid[(order, c, d)]:>6}" for d in descents))
        n = np.array([[grid[(order, c, d)] == "W" for d in descents] for c in climbs])
        print(f"walks: {int(n.sum())} of {n.size}")
    if out:
        out.close()


def flights(a):
    """The seeded flights of both signs (``--flights``): one line a seed, and the count that walk."""
    if a.region:
        v = [float(x) for x in a.region.split(",")]
        MS.MIXED_REGION[KEY] = ((v[0], v[1]), (v[2], v[3]))
    walked = 0
    for seed in seeds(a.flights):
        rises = MS.random_staircase(KEY[0], TREAD, a.steps, seed=seed, sign=0)
        MT.RETRIED.clear()
        t0 = resource.getrusage(resource.RUSAGE_SELF).ru_utime
        line = run(rises, a.timeout)
        spent = resource.getrusage(resource.RUSAGE_SELF).ru_utime - t0
        second = f"; second search {MT.RETRIED[-1][1]} after {MT.RETRIED[-1][2]}" if MT.RETRIED else ""
        walked += line.startswith("WALKS")
        print(f"seed {seed}: {line}{second} [{spent:.0f} s]", flush=True)
        if not line.startswith("WALKS"):
            print("   rises:", ", ".join(f"{r:g}" for r in rises), flush=True)
    print(f"region {MS.MIXED_REGION[KEY]}: {walked} of {len(seeds(a.flights))} walk")


if __name__ == "__main__":
    main()
