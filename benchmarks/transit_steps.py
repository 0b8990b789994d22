"""The climb -> descent transition steps (``mixed_staircase.TRANSITS``): a random search and a greedy cover.

    python benchmarks/transit_steps.py [--draws 400] [--seed 1] [--wide] [--climbs 0.05,...] [--descents ...]

For each (climb, descent) pair the biped climbs two stairs of the climb (the mixed plan, on the
nominal model) and its post-impact state on the top stair is kept. Each random draw of
``transit_step``'s parameters (``mixed_staircase._TRANSIT_NAMES``, inside the box below; ``--wide``:
step times to 0.95 s) is walked from there, and then the descent step after it (the plan's own
candidates: the design's periodic step, re-anchored, paced), under computed torque (lambda = 150,
exact model, mu = 0.66, every violation recorded). A draw covers a pair when both steps are clean.
The draws are then chosen greedily, the one covering most uncovered pairs first, and printed as the
table's rows. ``mixed_staircase.TRANSITS`` came from seeds 1 and 2 (``--wide``), 400 draws each, on
0.05-0.11 m x -0.01 to -0.04 m, then the draws that covered a pair re-scored on 11 x 6 pairs at the
millimetre (``--climbs 0.05,0.057,0.06,0.068,0.07,0.08,0.084,0.09,0.095,0.10,0.11
--descents -0.01,-0.014,-0.02,-0.026,-0.03,-0.04``).
D55's rows after short climb flights: ``--draws 300 --seed 3 --climbs 0.05,0.06,0.07
--descents=-0.015,-0.02,-0.025,-0.03 --prefixes 'c|c,c|-0.02,c|-0.02,-0.02,c'``
(five rows, 46 of 48 pairs) and after the starting climb ``--draws 800 --seed 11 --wide --climbs
0.06,0.07,0.08 --descents=-0.015,-0.017,-0.02 --prefixes c`` (one row, 9 of 9); from 0.10-0.11 m
climbs (``--draws 600 --seed 7 --wide --climbs 0.10,0.11 --prefixes 'c,c|c,c,c'``) none of 16 pairs.
"""

import argparse
import time

import numpy as np

from _common import greedy_cover, planned_prefixes
from bipedlab import models
from bipedlab.control.computed_torque import ComputedTorque, torso_vertical_outputs
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.reference import StepReference
from bipedlab.gaits.tzafestas import descent_step
from bipedlab.sim import simulate
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Staircase

MU, TREAD = 0.66, 0.362
LO = np.array([0.35, 0.45, 0.3, 0.6, 0.2, 0.4, -0.1, 0.0])
HI = np.array([0.70, 0.9, 1.0, 1.8, 0.6, 1.4, 0.45, 4.0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=400)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--wide", action="store_true", help="step times 0.45-0.95 s")
    ap.add_argument("--climbs", default="0.05,0.06,0.07,0.08,0.09,0.10,0.11")
    ap.add_argument("--descents", default="-0.01,-0.02,-0.03,-0.04")
    ap.add_argument("--prefixes", default="c,c",
                    help="the stairs before the descent, '|'-separated, c the climb (e.g. 'c|c,c|-0.02,c')")
    ap.add_argument("--save", default=None, help="write the draws and what they cover here (.npz)")
    ap.add_argument("--table", action="store_true", help="score mixed_staircase.TRANSITS instead of draws")
    ap.add_argument("--alone", action="store_true",
                    help="a draw covers a pair when the transition alone is clean (the descent after it "
                         "left to the plan's fallback candidates; D73)")
    a = ap.parse_args()
    m = models.get("tzafestas-small")
    R = torso_vertical_outputs(m)
    w = 0.1 * m.total_mass * m.gravity

    def run(table, state, terrain, height):
        ct = ComputedTorque(m, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=R)
        r = simulate(m, ct, initial=state, terrain=terrain, steps=1, mu=MU, contact="record")
        if (not r.impacts or abs(r.impacts[0].foot[1] - height) > 1e-6
                or any(e.kind.name in SD._VIOLATIONS for e in r.events)):  # fmt: skip
            return r, None
        fn, ft = r.reaction[:, 1], r.reaction[:, 0]
        ok = np.isfinite(fn)
        return r, float(min(np.min(MU * fn[ok] - np.abs(ft[ok])), np.min(fn[ok]))) / w

    pairs = []
    for pre, plan in planned_prefixes(m, a.climbs, a.prefixes, TREAD):
        for d in (float(v) for v in a.descents.split(",")):
            terrain = Staircase(rises=(*pre, d, d, d), tread=TREAD, start=0.2)
            ct = ComputedTorque(m, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
            start = InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0))
            r = simulate(m, ct, initial=start, terrain=terrain, steps=len(pre), mu=MU, contact="record")
            imp = r.impacts[-1]
            th, dth = m.relabel(imp.theta, imp.dtheta_plus)
            st = InitialState(np.asarray(th), np.asarray(dth), len(pre) % 2, tuple(imp.foot))
            pairs.append((pre, d, terrain, st))

    def covers(x, pair):
        pre, d, terrain, st = pair
        top = sum(pre)
        design = SD.stair_design(m.name, d, TREAD)
        tables = MS._transit_tables(m, d, TREAD, design, st.theta, st.dtheta, (tuple(x),))
        if not tables:
            return False
        r, margin = run(tables[0], st, terrain, top + d)
        if margin is None:
            return False
        if a.alone:
            return True
        imp = r.impacts[0]
        th, dth = m.relabel(imp.theta, imp.dtheta_plus)
        st2 = InitialState(np.asarray(th), np.asarray(dth), 1 - st.stance, tuple(imp.foot))
        cands = [MS._periodic_table(m, d, TREAD, tuple(sorted(design.items()))),
                 descent_step(m, d, th, dth, tread=TREAD, **design)]
        try:
            cands.append(SD.paced_descent_step(m, d, TREAD, design, th, dth, float(imp.dtheta_minus[0])))
        except ValueError:
            pass
        return any(run(t, st2, terrain, top + 2 * d)[1] is not None for t in cands)

    if a.table:
        X = [np.array(x) for x in MS.TRANSITS]
    else:
        rng = np.random.default_rng(a.seed)
        lo, hi = LO.copy(), HI.copy()
        if a.wide:
            lo[0], hi[0] = 0.45, 0.95
        X = [np.round(lo + (hi - lo) * rng.random(len(lo)), 3) for _ in range(a.draws)]
    t0 = time.perf_counter()
    ok = np.array([[covers(x, p) for p in pairs] for x in X])
    print(f"{len(X)} draws x {len(pairs)} pairs in {time.perf_counter() - t0:.1f} s")
    covered = greedy_cover(X, ok)
    print("not covered:", [(p[0], p[1]) for p, c in zip(pairs, covered, strict=True) if not c] or "none")
    if a.save:
        np.savez(a.save, X=np.array(X), ok=ok)


if __name__ == "__main__":
    main()
