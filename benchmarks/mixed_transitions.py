"""The change-of-sign grid of tzafestas-small at tread 0.362 m (D83 (mixtransit)): does each plan and walk?

    python benchmarks/mixed_transitions.py [--climbs 0.01-0.11] [--descents -0.07--0.01] [--order both]
           [--timeout 120] [--out grid.jsonl]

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
"""

import argparse
import json
import re
import resource

import numpy as np

from mixed_wide import run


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
    a = ap.parse_args()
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


if __name__ == "__main__":
    main()
