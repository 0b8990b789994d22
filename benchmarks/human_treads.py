"""Continue tzafestas-human's 0.533 m stair rows in tread, or another tread's row in rise (D76 (humantread)).

    python benchmarks/human_treads.py --tread 0.50 --rises 0.10,0.09,0.08
    python benchmarks/human_treads.py --tread 0.50 --from-rise 0.08 --rises 0.07,0.06
    python benchmarks/human_treads.py --start-tread 0.50 --tread 0.533 --rises 0.10 --branch


The first continues each rise's 0.533 m row to ``--tread`` by ``search_design`` (10 steps scored, 150
simulations a tread), the tread step 4 mm, x1.5 after a step whose score is >= MIN_MARGIN (up to 8 mm),
halved after one that is not, given up below 1 mm. The second continues the row at ``--tread`` and
``--from-rise`` in rise, half a centimetre apart (200 simulations). Each design is walked 60 steps and
printed as an ``EXTRA_DESIGNS`` row where it is clean with margin >= MIN_MARGIN. ``--start-tread``
continues another tread's rows (D84 (humanmid)); ``--branch`` prints them as ``TREAD_BRANCHES`` rows
``{rise in cm: (row, margin)}``; ``--score-steps`` the steps scored (default 10).

D93 (humanedge): ``--adaptive STEP`` continues one row (``--from-rise`` at ``--tread``, or ``--start-tread``'s
row at the first rise) straight to each target of ``--rises`` in rise, or with ``--in-tread`` to ``--tread``,
by points STEP m apart at first, the step halved after a point scoring below MIN_MARGIN and x1.5 after one
above (at most 2 STEP), given up below STEP / 4; ``--maxiter`` simulations a point. The rows of D93:

    --tread 0.56 --from-rise 0.09 --rises 0.10 --values 17 --score-steps 12 --maxiter 300
        --adaptive 0.0025 --floor 8.33         (0.56 m climbs 0.10 m; 0.11 and 0.12 m from the 0.10 m design
                                               with --adaptive 0.005 --floor 8, by the same loop in a scratch
                                               driver)
    --tread 0.60 --from-rise=-0.04 --rises=-0.05,...,-0.11 --maxiter 200 --adaptive 0.005
                                               (0.60 m descents -0.05 ... -0.10 m; stalls at -0.106 m)
and its stalls: ``--tread 0.50 --from-rise=-0.06 --rises=-0.07 --push --adaptive 0.0025`` (-0.0606 m),
``--tread 0.47 --from-rise=-0.04 --rises=-0.05 --adaptive 0.005`` (-0.044 m), ``--in-tread --start-tread
0.56 --tread 0.60 --rises 0.10 --values 17 --score-steps 12 --maxiter 300 --adaptive 0.005`` (0.565 m; 0.06 m
with 0.004: 0.574 m), ``--in-tread --start-tread 0.50 --tread 0.47 --rises 0.08 ... --adaptive 0.004``
(0.482 m), ``--in-tread --tread 0.50 --rises=-0.09 --adaptive 0.004`` (0.529 m).
"""

import argparse
import time

import numpy as np

from bipedlab import models
from bipedlab.gaits import stair_designs as SD

HUMAN = "tzafestas-human"


def _verified(model, h, d, x, branch=False):
    x4 = tuple(round(float(v), 4) for v in x)
    r = SD.simulate_design(model, h, d, SD._options(x4, h), steps=SD.VERIFY_STEPS)
    m60 = SD.walk_margin(r, h, d, SD.VERIFY_STEPS)
    ok = SD.clean(r, h) and m60 >= SD.MIN_MARGIN
    print(f"rise {h:+.3f} m at {d} m: {SD.VERIFY_STEPS} steps margin {m60:.4f}, clean {SD.clean(r, h)}",
          flush=True)
    if ok:
        key = round(h * 100) if branch else SD._key(HUMAN, h, d)
        print(f"    {key!r}: ({x4!r}, {round(float(m60), 4)}),", flush=True)
    return ok


def in_tread(model, h, target, step0=0.004, start=0.533, steps=10, values=None):
    """The ``start`` m row at ``h`` continued to tread ``target`` (m): the design, or None where it stalls.
    ``values`` = 13 or 17: a climb's row padded with STAIR_DESIGN's swing timing (and starting fall) and those
    searched too (D64)."""
    x = np.array(SD._row(SD.STAIR_TABLE[SD._key(HUMAN, h, start)][0], h), float)
    if values and h > 0.0:
        x = SD._climb_row(x, values)
    d, step = start, step0
    while abs(d - target) > 1e-9:
        nd = round(d + np.sign(target - d) * min(step, abs(target - d)), 4)
        y, m, _, _ = SD.search_design(model, h, nd, x, steps=steps, maxiter=150)
        print(f"  rise {h:+.3f} m, tread {nd:.4f} m: score {m:.3f}", flush=True)
        if m >= SD.MIN_MARGIN:
            x, d, step = y, nd, min(step * 1.5, 0.008)
            continue
        step /= 2
        if step < 0.001:
            print(f"rise {h:+.3f} m: stalled at tread {d:.4f} m (to {nd:.4f} m: best {m:.3f})", flush=True)
            return None
    return x


def adaptive(model, start, target, x, step, *, steps=10, maxiter=200, floor=4.0):
    """Continue design ``x`` from (rise, tread) ``start`` to ``target`` along the segment (D93): points
    ``step`` (a fraction of the segment) apart at first, halved after a point scoring below MIN_MARGIN,
    x1.5 after one above (at most 2 ``step``), given up below ``step`` / ``floor``. Returns (x, the last point
    reached)."""
    (h0, d0), (h1, d1) = start, target
    s, ds, x = 0.0, step, np.asarray(x, float)
    while s < 1.0 - 1e-12:
        ns = min(1.0, s + ds)
        h, d = round(h0 + ns * (h1 - h0), 5), round(d0 + ns * (d1 - d0), 5)
        y, m, n, dt = SD.search_design(model, h, d, x, steps=steps, maxiter=maxiter)
        print(f"  ({h:+.5f} m, {d:.5f} m): score {m:.3f} ({n} simulations, {dt:.0f} s)", flush=True)
        if m >= SD.MIN_MARGIN:
            x, s, ds = y, ns, min(ds * 1.5, 2 * step)
            continue
        ds /= 2
        if ds < step / floor - 1e-12:
            print(f"  stalled at ({h0 + s * (h1 - h0):+.5f} m, {d0 + s * (d1 - d0):.5f} m)", flush=True)
            break
    return x, (h0 + s * (h1 - h0), d0 + s * (d1 - d0))


def _start_row(h, tread, values=None, push=False):
    x = np.array(SD._row(SD.STAIR_TABLE[SD._key(HUMAN, h, tread)][0], h), float)
    if values and h > 0.0:
        x = SD._climb_row(x, values)
    if push and h < 0.0 and len(x) == len(SD.DESCENT_SEARCHED):
        x = SD._with_push(HUMAN, h, tread, x)
    return x


def _blend_margin(model, h, d, steps):
    """walk_margin of the blend at (h, d) as planned (the branch rows in TREAD_BRANCHES, reach matched)."""
    try:
        o = SD.tread_blend(HUMAN, h, d)
        r = SD.simulate_design(model, h, d, o, steps=steps)
    except ValueError:
        return -10.0
    return SD.walk_margin(r, h, d, steps)


def blend_branch(model, h, warm, rows, key, *, fractions=(0.25, 0.5, 0.75), neighbour=None, steps=12,
                 maxiter=200):
    """The branch row at the upper tread of ``key`` = (model, lo mm, hi mm, sign) for rise ``h``, searched
    (Nelder-Mead from ``warm``) on the worst margin of its own walk at the upper tread and of the blends
    with the lower tread's row at ``fractions`` of the interval (and, with ``neighbour`` a rise whose
    branch row is in ``rows``, of the blends at the rise halfway to it): so that the interval blends.
    ``rows`` {rise in cm: (row, margin)} are the branch rows found so far. Returns (x, worst margin)."""
    from scipy.optimize import minimize

    lo, hi = key[1] / 1000.0, key[2] / 1000.0
    cm, best = round(h * 100), {"f": -np.inf, "x": np.asarray(warm, float), "m": -np.inf}
    points = [(h, lo + f * (hi - lo)) for f in fractions]
    if neighbour is not None:
        points += [(round(0.5 * (h + neighbour), 4), lo + f * (hi - lo)) for f in fractions]

    def f(x):
        SD.TREAD_BRANCHES[key] = {key[2]: {**rows, cm: (tuple(x), 0.0)}}
        try:
            r = SD.simulate_design(model, h, hi, SD._options(x, h), steps=steps)
            m = SD.walk_margin(r, h, hi, steps)
        except ValueError:
            m = -10.0
        for hh, d in points:
            m = min(m, _blend_margin(model, hh, d, steps))
        s = min(m, SD._ENOUGH) - SD._LEAN_WEIGHT * abs(x[1]) * (m > 0)
        if s > best["f"]:
            best.update(f=s, x=np.array(x), m=m)
        return -s

    x0 = np.asarray(warm, float)
    steps_ = (SD._STEPS + SD._STRIDE_STEPS + SD._START_STEPS)[:len(x0)]
    simplex = [x0] + [x0 + np.eye(len(x0))[i] * steps_[i] for i in range(len(x0))]
    minimize(f, x0, method="Nelder-Mead",
             options=dict(initial_simplex=np.array(simplex), maxfev=maxiter, xatol=1e-3, fatol=1e-3))
    SD.TREAD_BRANCHES[key] = {key[2]: {**rows, cm: (tuple(best["x"]), 0.0)}}
    return best["x"], best["m"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tread", type=float, required=True)
    ap.add_argument("--rises", required=True, help="comma-separated rises (m)")
    ap.add_argument("--from-rise", type=float, default=None,
                    help="continue the row at --tread and this rise in rise instead (0.5 cm apart)")
    ap.add_argument("--start-tread", type=float, default=0.533, help="the tread whose rows are continued")
    ap.add_argument("--score-steps", type=int, default=10, help="steps scored by search_design")
    ap.add_argument("--values", type=int, default=None, choices=(13, 17),
                    help="climbs: search the swing's timing too (13) and the starting step's fall (17)")
    ap.add_argument("--branch", action="store_true",
                    help="print TREAD_BRANCHES rows {rise in cm: (row, margin)}")
    ap.add_argument("--blend-branch", action="store_true",
                    help="search the branch rows at --tread (the interval's upper tread; --start-tread the "
                         "lower) again on the interval's blends (blend_branch; warm: the stored branch row, "
                         "else the table's)")
    ap.add_argument("--adaptive", type=float, default=None,
                    help="D93: the adaptive continuation, its first step (m; see the docstring)")
    ap.add_argument("--in-tread", action="store_true",
                    help="with --adaptive: in tread, --start-tread to --tread")
    ap.add_argument("--floor", type=float, default=4.0,
                    help="with --adaptive: given up below the first step / this (default 4)")
    ap.add_argument("--maxiter", type=int, default=200, help="with --adaptive: simulations a point")
    ap.add_argument("--push", action="store_true",
                    help="with --adaptive, a descent: the starting push appended and searched (D56)")
    a = ap.parse_args()
    model, t0 = models.get(HUMAN), time.perf_counter()
    rises = [float(v) for v in a.rises.split(",")]
    if a.adaptive is not None:
        for h in rises if a.in_tread else [None]:
            if a.in_tread:
                x = _start_row(h, a.start_tread, a.values, a.push)
                x, (_, d) = adaptive(model, (h, a.start_tread), (h, a.tread), x,
                                     a.adaptive / abs(a.tread - a.start_tread), steps=a.score_steps,
                                     maxiter=a.maxiter, floor=a.floor)
                if abs(d - a.tread) < 1e-9:
                    _verified(model, h, a.tread, x)
                continue
            h0 = a.from_rise
            x = _start_row(h0, a.tread, a.values, a.push)
            for tgt in rises:
                x, (h, _) = adaptive(model, (h0, a.tread), (tgt, a.tread), x, a.adaptive / abs(tgt - h0),
                                     steps=a.score_steps, maxiter=a.maxiter, floor=a.floor)
                if abs(h - tgt) > 1e-9 or not _verified(model, tgt, a.tread, x):
                    break
                h0 = tgt
    elif a.blend_branch:
        if a.tread <= a.start_tread:
            ap.error("--blend-branch: --tread must be the interval's upper tread, above --start-tread")
        key = (HUMAN, round(a.start_tread * 1000), round(a.tread * 1000), 1)
        rows = dict(SD.TREAD_BRANCHES.get(key, {}).get(round(a.tread * 1000), {}))
        for h in rises:
            cm = round(h * 100)
            warm = rows[cm][0] if cm in rows else SD.STAIR_TABLE[SD._key(HUMAN, h, a.tread)][0]
            others = {c: v for c, v in rows.items() if c != cm}
            x, m = blend_branch(model, h, SD._row(warm, h), others, key, steps=a.score_steps)
            print(f"rise {h:+.3f} m: score {m:.3f}", flush=True)
            if m >= SD.MIN_MARGIN and _verified(model, h, a.tread, x, branch=True):
                rows[cm] = (tuple(round(float(v), 4) for v in x), 0.0)
    elif a.from_rise is None:
        for h in rises:
            x = in_tread(model, h, a.tread, start=a.start_tread, steps=a.score_steps, values=a.values)
            if x is not None:
                _verified(model, h, a.tread, x, a.branch)
    else:
        h = a.from_rise
        x = np.array(SD._row(SD.STAIR_TABLE[SD._key(HUMAN, h, a.tread)][0], h), float)
        if a.values and h > 0.0:
            x = SD._climb_row(x, a.values)
        for tgt in rises:
            for hh in (round((h + tgt) / 2, 4), tgt):
                y, m, _, _ = SD.search_design(model, hh, a.tread, x, steps=a.score_steps, maxiter=200)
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
