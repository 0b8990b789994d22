"""Recompute the in-motion stair designs (bipedlab.gaits.stair_designs.STAIR_TABLE).

    python benchmarks/stair_designs.py [--model tzafestas-small] [--tread 0.362] [--rises 0.08,0.09]
           [--score-steps 8] [--maxiter 600] [--seed-rise R] [--descend]

The descents -0.01 and -0.02 m were made with ``--descend --score-steps 10 --maxiter 200`` (1 cm
apart from level ground), -0.03 m with ``--seed-rise=-0.02 --rises=-0.03 --score-steps 10
--maxiter 150`` (the stance knee searched too, D44); -0.04 m by a Nelder-Mead on the graded margin
from a start where the periodic step exists (docs/planner.md "Descents"). tzafestas-human's
descents: ``--model tzafestas-human --tread 0.533 --descend --score-steps 10 --maxiter 80
--rises=-0.01,-0.02,-0.03,-0.04,-0.05,-0.06`` (LEVEL_DESIGN's step time scaled dynamically), then
``--seed-rise=-0.06 --rises=-0.06,-0.07,-0.08,-0.09`` (same options) from its first -0.06 m design.
The small biped's descents at other treads: ``--tread-path 0.39,0.42 --seed-rise=-0.01`` (a
continuation in tread at the seed rise from the 0.362 m row, then in rise at the last tread).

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
                    help="the descents: from level ground (LEVEL_DESIGN, its step time scaled dynamically "
                         "to the model's leg) down, 1 cm apart by default")
    ap.add_argument("--tread-path", default=None,
                    help="comma-separated treads (m): continue the seed-rise design of --tread through them "
                         "(search_design at each), then search --rises at the last one")
    a = ap.parse_args()
    rises = None if a.rises is None else [float(v) for v in a.rises.split(",")]
    t0 = time.perf_counter()
    seed = None
    if a.descend:
        from bipedlab.gaits.stair_designs import LEVEL_DESIGN

        leg = sum(s.length for s in models.get(a.model).legs[0])
        small = sum(s.length for s in models.get("tzafestas-small").legs[0])
        x = list(LEVEL_DESIGN)
        x[1] *= (leg / small) ** 0.5  # equal Froude number: times scale with sqrt(leg length)
        seed = (0.0, x)
        rises = rises or [round(-0.01 * k, 2) for k in range(1, 13)]
    elif a.tread_path is not None:
        if a.seed_rise is None:
            ap.error("--tread-path needs --seed-rise (the --tread row it continues from)")
        from bipedlab.gaits.stair_designs import STAIR_TABLE, _key, search_design

        x = list(STAIR_TABLE[_key(a.model, a.seed_rise, a.tread)][0])  # from --tread's row
        path = [float(v) for v in a.tread_path.split(",")]
        for d in path[:-1]:
            x, m, n, dt = search_design(models.get(a.model), a.seed_rise, d, x, steps=a.score_steps,
                                        maxiter=a.maxiter)  # fmt: skip
            print(f"tread {d:.3f} m, rise {a.seed_rise:+.3f} m: margin {m:.3f}, {n} simulations, {dt:.1f} s")
        a.tread = path[-1]
        seed = (a.seed_rise, x)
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
