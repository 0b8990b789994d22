"""Continue tzafestas-human's 0.533 m stair rows in tread, or another tread's row in rise (D76 (humantread)).

    python benchmarks/human_treads.py --tread 0.50 --rises 0.10,0.09,0.08
    python benchmarks/human_treads.py --tread 0.50 --from-rise 0.08 --rises 0.07,0.06

The first continues each rise's 0.533 m row to ``--tread`` by ``search_design`` (10 steps scored, 150
simulations a tread), the tread step 4 mm, x1.5 after a step whose score is >= MIN_MARGIN (up to 8 mm),
halved after one that is not, given up below 1 mm. The second continues the row at ``--tread`` and
``--from-rise`` in rise, half a centimetre apart (200 simulations). Each design is walked 60 steps and
printed as an ``EXTRA_DESIGNS`` row where it is clean with margin >= MIN_MARGIN.
"""

import argparse
import time

import numpy as np

from bipedlab import models
from bipedlab.gaits import stair_designs as SD

HUMAN = "tzafestas-human"


def _verified(model, h, d, x):
    x4 = tuple(round(float(v), 4) for v in x)
    r = SD.simulate_design(model, h, d, SD._options(x4, h), steps=SD.VERIFY_STEPS)
    m60 = SD.walk_margin(r, h, d, SD.VERIFY_STEPS)
    ok = SD.clean(r, h) and m60 >= SD.MIN_MARGIN
    print(f"rise {h:+.3f} m at {d} m: {SD.VERIFY_STEPS} steps margin {m60:.4f}, clean {SD.clean(r, h)}",
          flush=True)
    if ok:
        print(f"    {SD._key(HUMAN, h, d)!r}: ({x4!r}, {round(float(m60), 4)}),", flush=True)
    return ok


def in_tread(model, h, target, step0=0.004):
    """The 0.533 m row at ``h`` continued to tread ``target`` (m): the design, or None where it stalls."""
    x = np.array(SD._row(SD.STAIR_TABLE[SD._key(HUMAN, h, 0.533)][0], h), float)
    d, step = 0.533, step0
    while abs(d - target) > 1e-9:
        nd = round(d + np.sign(target - d) * min(step, abs(target - d)), 4)
        y, m, _, _ = SD.search_design(model, h, nd, x, steps=10, maxiter=150)
        if m >= SD.MIN_MARGIN:
            x, d, step = y, nd, min(step * 1.5, 0.008)
            continue
        step /= 2
        if step < 0.001:
            print(f"rise {h:+.3f} m: stalled at tread {d:.4f} m (to {nd:.4f} m: best {m:.3f})", flush=True)
            return None
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tread", type=float, required=True)
    ap.add_argument("--rises", required=True, help="comma-separated rises (m)")
    ap.add_argument("--from-rise", type=float, default=None,
                    help="continue the row at --tread and this rise in rise instead (0.5 cm apart)")
    a = ap.parse_args()
    model, t0 = models.get(HUMAN), time.perf_counter()
    rises = [float(v) for v in a.rises.split(",")]
    if a.from_rise is None:
        for h in rises:
            x = in_tread(model, h, a.tread)
            if x is not None:
                _verified(model, h, a.tread, x)
    else:
        h = a.from_rise
        x = np.array(SD._row(SD.STAIR_TABLE[SD._key(HUMAN, h, a.tread)][0], h), float)
        for tgt in rises:
            for hh in (round((h + tgt) / 2, 4), tgt):
                y, m, _, _ = SD.search_design(model, hh, a.tread, x, steps=10, maxiter=200)
                print(f"  rise {hh:+.4f} m: score {m:.3f}", flush=True)
                if m < SD.MIN_MARGIN:
                    return print(f"rise {tgt:+.3f} m at {a.tread} m: failed")
                x = y
            h = tgt
            if not _verified(model, h, a.tread, x):
                break
    print(f"# {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
