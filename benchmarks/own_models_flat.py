"""Which copies of the Tzafestas bipeds walk flat ground as a model file does (docs/decisions.md D94).

    nice python benchmarks/own_models_flat.py                 # the survey of D94 (~10 s of CPU)
    nice python benchmarks/own_models_flat.py --seeds 20 --steps 50

Each copy is registered as a file model is (``bipedlab.models.register``, walking as its base) and walked
through :class:`bipedlab.Scenario` (the command line's path): the base's ``tzafestas`` gait under computed
torque at lambda = 150. A copy *walks* when it completes the steps, every impact admissible, with no
contact event but touchdowns. The sample: every mass and inertia, every length and centre of mass,
everything, or the torso mass alone scaled by 0.8, 0.9, 1.1, 1.2 (and the small biped at 0.5-2); random
copies whose every parameter is multiplied by a log-uniform factor within +-10 % and +-20 %, one factor
per segment name (both legs alike) or one per segment of each leg (legs of two builds, which the
Tzafestas gaits refuse since D94: the refusal is counted as not walking).
"""

from __future__ import annotations

import argparse
import dataclasses
from collections import Counter

import numpy as np

from bipedlab import Scenario, models

FIELDS = ("mass", "inertia", "length", "com")


def walks(model, base, steps):
    """'walks', the status of a walk that does not, or 'refused: <reason>'."""
    models.register(model, base=base)
    try:
        r = Scenario(model=model.name, steps=steps).run()
    except ValueError as err:
        return "refused: " + str(err).split(";")[0][:70]
    clean = all(i.admissible for i in r.impacts) and all(e.kind.name == "TOUCHDOWN" for e in r.events)
    return "walks" if r.status.name == "COMPLETED_STEPS" and clean else r.status.name.lower()


def scaled(base, what, f):
    b = models.get(base)
    kw = {"all": dict(mass=f, inertia=f, length=f, com=f), "mass": dict(mass=f, inertia=f),
          "length": dict(length=f, com=f), "torso": dict(mass={"torso": f})}[what]  # fmt: skip
    return dataclasses.replace(b.perturbed(**kw), name=f"{base}-{what}-x{f:g}")


def random_copy(base, size, seed, alike):
    """Every parameter times a log-uniform factor within +-size; com kept on its link."""
    b, rng = models.get(base), np.random.default_rng(seed)
    keys = ["torso", "thigh", "shank"]
    if not alike:
        keys = ["torso", "leg0.thigh", "leg0.shank", "leg1.thigh", "leg1.shank"]
    kw = {f: {} for f in FIELDS}
    for key in keys:
        seg = b.torso if key == "torso" else b.legs[0][[s.name for s in b.legs[0]].index(key.split(".")[-1])]
        for f in FIELDS:
            kw[f][key] = float(np.exp(rng.uniform(-1.0, 1.0) * np.log1p(size)))
        kw["com"][key] = min(kw["com"][key], 0.999 * kw["length"][key] * seg.length / seg.com)
    legs = "alike" if alike else "apart"
    return dataclasses.replace(b.perturbed(**kw), name=f"{base}-rand{size:g}-{legs}-{seed}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=8, help="random copies per (base, size, legs)")
    p.add_argument("--steps", type=int, default=20)
    args = p.parse_args(argv)
    tally = Counter()
    for base in ("tzafestas-small", "tzafestas-human"):
        factors = (0.8, 0.9, 1.1, 1.2)
        if base == "tzafestas-small":
            factors = (0.5, 0.7, *factors, 1.5, 2.0)
        for what in ("all", "mass", "length", "torso"):
            for f in factors:
                m = scaled(base, what, f)
                out = walks(m, base, args.steps)
                tally[("scaled", base, "x0.8-1.2" if 0.8 <= f <= 1.2 else "beyond", out == "walks")] += 1
                print(f"{m.name:36s} {out}")
        for size in (0.1, 0.2):
            for alike in (True, False):
                for seed in range(args.seeds):
                    m = random_copy(base, size, seed, alike)
                    out = walks(m, base, args.steps)
                    legs = "alike" if alike else "apart"
                    tally[("random", base, f"+-{size:g} {legs}", out == "walks")] += 1
                    print(f"{m.name:36s} {out}")
    print("\nwalked / asked:")
    groups = sorted({k[:3] for k in tally})
    for g in groups:
        print(f"  {' '.join(g):48s} {tally[(*g, True)]} / {tally[(*g, True)] + tally[(*g, False)]}")


if __name__ == "__main__":
    main()
