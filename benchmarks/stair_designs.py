"""Recompute the in-motion stair designs (bipedlab.gaits.stair_designs.STAIR_TABLE).

    python benchmarks/stair_designs.py [--model tzafestas-small] [--tread 0.362] [--rises 0.08,0.09]
           [--score-steps 8] [--maxiter 600] [--seed-rise R] [--descend]

The descents -0.01 and -0.02 m were made with ``--descend --score-steps 10 --maxiter 200`` (1 cm
apart from level ground), -0.03 m with ``--seed-rise=-0.02 --rises=-0.03 --score-steps 10
--maxiter 150`` (the stance knee searched too, D44, since replaced); -0.04 m by a Nelder-Mead on the
graded margin from a start where the periodic step exists (docs/planner.md "Descents"). D47
(descent3): -0.03 m by ``--seed-rise=-0.04 --rises=-0.035,-0.03 --score-steps 10 --maxiter 100``
(continued from -0.04 m, so that the two interpolate); -0.05 m by a call of ``search_design`` (10 steps,
maxiter 150; no option of this script) from the -0.04 m entry with its stance knee set to 0.7 and
the yield delayed to 0.3 of the step (``yield_fraction``, the ninth descent parameter).

Continuation from 0.10 m outward (1 cm apart by default); prints each design's margin, torso lean,
simulations and time, then the table as Python to paste into stair_designs.py.
"""

import argparse
import time

from bipedlab import models
from bipedlab.gaits.stair_designs import search_table


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--tread", type=float, default=0.362)
    ap.add_argument("--rises", default=None, help="comma-separated rises (m); default -0.10..0.20 by 0.005")
    ap.add_argument("--maxiter", type=int, default=600, help="simulations per search (default 600)")
    ap.add_argument("--score-steps", type=int, default=8, help="steps of the scoring walk (default 8)")
    ap.add_argument("--seed-rise", type=float, default=None,
                    help="continue from the table's design at this rise (to extend the table)")
    ap.add_argument("--descend", action="store_true",
                    help="the descents: from level ground (LEVEL_DESIGN) down, 1 cm apart by default")
    a = ap.parse_args()
    rises = None if a.rises is None else [float(v) for v in a.rises.split(",")]
    t0 = time.perf_counter()
    seed = None
    if a.descend:
        from bipedlab.gaits.stair_designs import LEVEL_DESIGN

        seed = (0.0, LEVEL_DESIGN)
        rises = rises or [round(-0.01 * k, 2) for k in range(1, 13)]
    elif a.seed_rise is not None:
        from bipedlab.gaits.stair_designs import STAIR_TABLE, _key

        seed = (a.seed_rise, STAIR_TABLE[_key(a.model, a.seed_rise, a.tread)][0])
    table = search_table(models.get(a.model), a.tread, rises=rises, maxiter=a.maxiter, steps=a.score_steps,
                         seed=seed, log=lambda s: print(s, flush=True))
    print(f"# {len(table)} designs in {time.perf_counter() - t0:.0f} s")
    print("STAIR_TABLE = {")
    for k in sorted(table, key=lambda k: k[1]):
        print(f"    {k!r}: {table[k]!r},")
    print("}")


if __name__ == "__main__":
    main()
