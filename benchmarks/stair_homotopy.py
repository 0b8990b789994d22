"""How often a user's own five-link biped gets a stair design by continuation (gaits/stair_homotopy.py, D86).

    nice python benchmarks/stair_homotopy.py                       # the default sample (small)
    nice python benchmarks/stair_homotopy.py --random 2 --sizes 0.1,0.3 --rises 0.06,0.10,-0.03
    nice python benchmarks/stair_homotopy.py --single torso-mass-1.3 --rises 0.05,0.06,0.07
    nice python benchmarks/stair_homotopy.py --random 3 --single none --rises 0.06,0.10 --plain  # before D95

A seeded sample of bipeds: copies of tzafestas-small (tread 0.362 m) whose every segment's mass, length,
centre of mass and inertia is multiplied by a log-uniform factor within +-``size`` (the legs kept alike:
one factor per segment name), single-parameter changes (``--single``: torso mass x0.7 / x1.3, shank length
x0.9 / x1.1), and ``--human`` copies of tzafestas-human (tread 0.533 m) perturbed within +-10 %. Each
(biped, rise) is one user's call ``design_stairs(model, (rise,), tread)``: it prints found (the 60-stair
margin, the path along the way, the simulations) or refused (where it stalled and why), the CPU time, and
at the end a table of success rates by perturbation and rise. One search at a time; run it with ``nice``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections import defaultdict

import numpy as np

from bipedlab import models
from bipedlab.gaits import stair_homotopy as H

SMALL_TREAD, HUMAN_TREAD = 0.362, 0.533
SEGMENTS = ("shank", "thigh", "torso")
#: The single-parameter changes: name -> (perturbed's keyword, segment, factor).
SINGLES = {
    "torso-mass-0.7": ("mass", "torso", 0.7),
    "torso-mass-1.3": ("mass", "torso", 1.3),
    "shank-length-0.9": ("length", "shank", 0.9),
    "shank-length-1.1": ("length", "shank", 1.1),
}


def random_biped(base, size, rng, name):
    """``base`` with each segment's mass, length, com and inertia times exp(U(-log(1+size), log(1+size)))
    (the com kept on its link: at most 95 % of the perturbed length)."""
    span = math.log1p(size)
    f = {w: {s: float(math.exp(rng.uniform(-span, span))) for s in SEGMENTS}
         for w in ("mass", "length", "com", "inertia")}  # fmt: skip
    m = base.perturbed(**f)

    def on_link(s):
        return dataclasses.replace(s, com=min(s.com, 0.95 * s.length))

    legs = tuple(tuple(on_link(s) for s in leg) for leg in m.legs)
    return dataclasses.replace(m, name=name, legs=legs, torso=on_link(m.torso))


def single_biped(base, which):
    what, seg, factor = SINGLES[which]
    return dataclasses.replace(base.perturbed(**{what: {seg: factor}}), name=f"my-{which}")


def sample(args):
    """[(label, group, model, tread)]: the seeded bipeds of the run."""
    rng = np.random.default_rng(args.seed)
    small, human, out = models.get("tzafestas-small"), models.get("tzafestas-human"), []
    for size in args.sizes:
        for k in range(args.random):
            out.append((f"small±{size:.0%}#{k}", f"±{size:.0%}",
                        random_biped(small, size, rng, f"my-small-{size:.2f}-{k}"), SMALL_TREAD))  # fmt: skip
    for which in args.single:
        out.append((which, which, single_biped(small, which), SMALL_TREAD))
    for k in range(args.human):
        out.append((f"human±10%#{k}", "human ±10%", random_biped(human, 0.1, rng, f"my-human-{k}"),
                    HUMAN_TREAD))  # fmt: skip
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=86)
    ap.add_argument("--random", type=int, default=1, help="random bipeds per size")
    ap.add_argument("--sizes", default="0.1,0.2,0.3", help="comma-separated sizes (0.1: ±10 %%)")
    ap.add_argument("--single", default="torso-mass-1.3,shank-length-1.1",
                    help=f"comma-separated single changes, of {', '.join(SINGLES)} (or 'none')")
    ap.add_argument("--human", type=int, default=0, help="tzafestas-human copies (±10 %%, tread 0.533 m)")
    ap.add_argument("--rises", default="0.06,0.10,-0.03", help="comma-separated rises (m, whole cm)")
    ap.add_argument("--maxiter", type=int, default=H.MAXITER)
    ap.add_argument("--plain", action="store_true",
                    help="each point searched alone, as before D95 (no stride corrector, no freed timing)")
    a = ap.parse_args(argv)
    if a.plain:  # the search alone at every point: the code before the stride corrector, for comparison
        from bipedlab.gaits import stair_designs as SD

        def plain(point, h, d, x, steps, maxiter, need, log):
            y, m, n, _ = SD.search_design(point, h, d, x, steps=steps, maxiter=maxiter)
            return y, m, n

        H._search_point = plain
    a.sizes = [float(s) for s in a.sizes.split(",") if s]
    a.single = [] if a.single in ("", "none") else a.single.split(",")
    for s in a.single:
        if s not in SINGLES:
            ap.error(f"--single: unknown change {s!r}; one of {', '.join(SINGLES)}")
    rises = [float(r) for r in a.rises.split(",") if r]
    tally, cpu_all = defaultdict(lambda: [0, 0]), 0.0
    for label, group, model, tread in sample(a):
        for rise in rises:
            t0 = time.process_time()
            try:
                d = H.design_stairs(model, (rise,), tread, maxiter=a.maxiter)
            except ValueError as e:
                print(f"{label:22s} {rise:+.2f} m: not asked ({e})", flush=True)
                continue
            cpu = time.process_time() - t0
            cpu_all += cpu
            ok = bool(d.designs)
            tally[(group, rise)][0] += ok
            tally[(group, rise)][1] += 1
            if ok:
                x = d.designs[0]
                via = f", in rise from {x.from_rise:g} m" if x.from_rise is not None else ""
                print(f"{label:22s} {rise:+.2f} m: found, margin {x.margin:.3f}, path {x.path}{via}, "
                      f"{x.simulations} simulations, {cpu:.1f} s CPU", flush=True)
            else:
                print(f"{label:22s} {rise:+.2f} m: refused, {cpu:.1f} s CPU: {d.refused[rise]}", flush=True)
    groups = list(dict.fromkeys(g for g, _ in tally))
    print(f"\nsuccess (found / asked), {cpu_all:.0f} s CPU in all")
    print("| biped | " + " | ".join(f"{r:+.2f} m" for r in rises) + " |")
    print("|---|" + "---|" * len(rises))
    for g in groups:
        cells = [f"{tally[(g, r)][0]}/{tally[(g, r)][1]}" if (g, r) in tally else "-" for r in rises]
        print(f"| {g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
