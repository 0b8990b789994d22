"""The descent -> climb transition steps (``mixed_staircase.CLIMB_TRANSITS``): random search, greedy cover.

    python benchmarks/climb_transit_steps.py [--draws 300] [--seed 1] [--descents ...] [--climbs ...]

The mirror of ``benchmarks/transit_steps.py``. For each (descent, climb, next) triple the biped walks
two stairs of the descent (the mixed plan, on the nominal model) and its post-impact state on the
lower tread is kept. Each random draw of ``climb_transit_step``'s parameters
(``mixed_staircase._CLIMB_TRANSIT_NAMES``, inside the box below) is walked from there onto the climb,
then the step after it: the next climb of the flight (the plan's own candidates: the design's
periodic step, re-anchored) or a descent (the climb -> descent ``TRANSITS``), under computed torque
(lambda = 150, exact model, mu = 0.66, every violation recorded). A draw covers a triple when the
transition is clean as the plan checks a step (no contact event, its foot 2 cm inside its tread, the
swing foot 1.5 mm clear of every edge) and the step after it has a clean candidate. The draws are then
chosen greedily, the one covering most uncovered triples first, and printed as the table's rows.
``mixed_staircase.CLIMB_TRANSITS``: ``--draws 400 --seed 1 --descents=-0.015,-0.018,-0.02,-0.024,-0.027,-0.03
--climbs 0.05,0.055,0.06,0.065,0.07`` (one row covered all 60 triples) and the three rows of a first
40-draw run; ``CLIMB_SECONDS`` (the climb after the first): ``--draws 300 --seed 2
--descents=-0.015,-0.02,-0.025,-0.03 --prefixes 'd,d,c|d,d,d,d,c'`` (two rows, 31 of 32 triples).
"""

import argparse
import time

import numpy as np

from _common import greedy_cover
from bipedlab import models
from bipedlab.control.computed_torque import ComputedTorque, torso_vertical_outputs
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.reference import StepReference
from bipedlab.gaits.tzafestas import stair_gait
from bipedlab.sim import simulate
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Staircase

MU, TREAD = 0.66, 0.362
#: step_time, swing_fraction, knee_fraction, torso_fraction, knee_lift, lift_fraction, dip, (descent
#: start - swing_fraction), (descent length), retract, knee_retract, match_fraction, lift
LO = np.array([0.40, 0.45, 0.25, 0.3, -0.1, 0.3, 0.05, 0.0, 0.15, 0.0, 0.0, 0.08, 0.0])
HI = np.array([0.75, 0.80, 0.90, 1.3, 0.5, 0.9, 0.50, 0.15, 0.50, 0.35, 0.25, 0.40, 4.0])


def to_row(u):
    """A draw in the box as a CLIMB_TRANSITS row (the descent window as two fractions)."""
    T, sw, kn, to, kl, lf, dip, g, ln, rt, krt, mf, lift = (float(v) for v in u)
    return tuple(round(v, 3) for v in (T, sw, kn, to, kl, lf, dip, sw + g, sw + g + ln, rt, krt, mf, lift))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--descents", default="-0.015,-0.02,-0.025,-0.03")
    ap.add_argument("--climbs", default="0.05,0.06,0.07")
    ap.add_argument("--after", default="up,down", help="the step after the climb: 'up' (next climb, +-1 cm), "
                    "'down' (-0.02 m)")
    ap.add_argument("--prefixes", default="d,d",
                    help="the stairs before the climb, '|'-separated: d the descent, c the climb less 5 mm "
                         "(e.g. 'd,d|d,d,c': the first climb after a descent, the second)")
    ap.add_argument("--second-too", action="store_true",
                    help="the next climb's candidates include mixed_staircase.CLIMB_SECONDS")
    ap.add_argument("--table", default=None, help="score this table of stair_designs instead of draws")
    a = ap.parse_args()
    m = models.get("tzafestas-small")
    R = torso_vertical_outputs(m)
    w = 0.1 * m.total_mass * m.gravity

    def run(table, state, rises, k):
        """Step k - 1 of ``rises`` from ``state``, checked as the mixed plan checks it: (result, margin)."""
        terrain = Staircase(rises=rises, tread=TREAD, start=0.2)
        ct = ComputedTorque(m, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=R)
        r = simulate(m, ct, initial=state, terrain=terrain, steps=1, mu=MU, contact="record")
        if not r.impacts or abs(r.impacts[0].foot[1] - sum(rises[:k])) > 1e-6:
            return r, None
        if any(e.kind.name in SD._VIOLATIONS for e in r.events):
            return r, None
        if SD.corner_clearance(r, rises, TREAD) < MS.CORNER_CLEARANCE:
            return r, None
        edge = 0.2 + (k - 1) * TREAD
        if not edge + MS.FOOTHOLD_MARGIN < r.impacts[0].foot[0] < edge + TREAD - MS.FOOTHOLD_MARGIN:
            return r, None
        fn, ft = r.reaction[:, 1], r.reaction[:, 0]
        ok = np.isfinite(fn)
        return r, float(min(np.min(MU * fn[ok] - np.abs(ft[ok])), np.min(fn[ok]))) / w

    def after(r, stance):
        imp = r.impacts[0]
        th, dth = m.relabel(imp.theta, imp.dtheta_plus)
        return InitialState(np.asarray(th), np.asarray(dth), 1 - stance, tuple(imp.foot)), th, dth

    triples = []
    for d in (float(v) for v in a.descents.split(",")):
        for c in (float(v) for v in a.climbs.split(",")):
            for pattern in a.prefixes.split("|"):
                # 'd': the descent, 'c': the climb itself less 5 mm (the flight's climb before it)
                pre = tuple(d if v == "d" else round(c - 0.005, 3) for v in pattern.split(","))
                try:
                    plan = MS._mixed_plan(m, pre, TREAD)
                except ValueError:  # the prefix itself is refused
                    continue
                nexts = []
                if "up" in a.after:
                    nexts += [round(c + e, 3) for e in (-0.01, 0.01) if 0.05 <= c + e <= 0.07]
                if "down" in a.after:
                    nexts.append(-0.02)
                for nx in nexts:
                    rises = (*pre, c, nx, nx, nx)
                    terrain = Staircase(rises=rises, tread=TREAD, start=0.2)
                    ct = ComputedTorque(m, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
                    r = simulate(m, ct, initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)),
                                 terrain=terrain, steps=len(pre), mu=MU, contact="record")  # fmt: skip
                    imp = r.impacts[-1]
                    th, dth = m.relabel(imp.theta, imp.dtheta_plus)
                    st = InitialState(np.asarray(th), np.asarray(dth), len(pre) % 2, tuple(imp.foot))
                    triples.append((rises, len(pre), st))

    def covers(x, triple):
        rises, n, st = triple
        c, nx = rises[n], rises[n + 1]
        design = SD.stair_design(m.name, c, TREAD)
        tables = MS._climb_transit_tables(m, c, TREAD, design, st.theta, st.dtheta, (tuple(x),))
        if not tables:
            return False
        r, margin = run(tables[0], st, rises, n + 1)
        if margin is None:
            return False
        st2, th, dth = after(r, st.stance)
        nd = SD.stair_design(m.name, nx, TREAD)
        if nx > 0.0:
            opts = {**SD.model_options(m.name), **nd}
            reach = opts.pop("reach", 0.0)
            anchored = stair_gait(m, nx, tread=TREAD + reach, post_impact=(th, dth), **opts)
            cands = [MS._periodic_table(m, nx, TREAD, tuple(sorted(nd.items()))),
                     anchored.reference.tables[1]]
            if a.second_too:
                cands += MS._climb_transit_tables(m, nx, TREAD, nd, th, dth, MS.CLIMB_SECONDS)
        else:
            cands = MS._transit_tables(m, nx, TREAD, nd, th, dth)
        return any(run(t, st2, rises, n + 2)[1] is not None for t in cands)

    if a.table:
        X = [np.array(x) for x in getattr(SD, a.table)]
    else:
        rng = np.random.default_rng(a.seed)
        X = [np.array(to_row(LO + (HI - LO) * rng.random(len(LO)))) for _ in range(a.draws)]
    t0 = time.perf_counter()
    ok = np.array([[covers(x, p) for p in triples] for x in X])
    print(f"{len(X)} draws x {len(triples)} triples in {time.perf_counter() - t0:.1f} s")
    covered = greedy_cover(X, ok)
    print("not covered:", [p[0][:p[1] + 2] for p, c in zip(triples, covered, strict=True) if not c] or "none")


if __name__ == "__main__":
    main()
