"""Climb -> deep descent transitions with their own touchdown posture: a random search and a cover (D115).

    python benchmarks/deep_transits.py [--draws 300] [--seed 1] [--climbs 0.06,...] [--descents=-0.05,...]
           [--prefixes 'c|c,c|-0.02,c'] [--local 8] [--save draws.npz] [--model NAME --tread M]
    python benchmarks/deep_transits.py --model tzafestas-human --tread 0.533 --then '--refused=RISES@J|...'
           [--states 6] [--up]

D109 (bothsigns): of the flights of both signs with descents below -0.05 m, six of eight refusals are a
change of sign from a climb of 0.06-0.10 m straight onto a descent of -0.05 m or deeper, where neither the
tabulated transitions (``mixed_staircase.TRANSITS``, ``LATE_TRANSITS``) at any descent design's touchdown
posture (D83's posed tier) nor their searched and paired variants (D83, D91) are clean. Those rows were
searched (``benchmarks/transit_steps.py``) onto -0.01 ... -0.04 m, each at the descent design's own posture.
Here a draw is the transition's 8 parameters (``mixed_staircase._TRANSIT_NAMES``) *and* its touchdown
posture (swing knee, stance knee: D83 found a straighter stance than the deep designs' lands the deep
stair), in the box below. For each (prefix, climb, descent) the mixed plan of the prefix (``c``: the climb)
is walked on the nominal model and the post-impact state on its top stair kept; a draw covers the pair
where its transition from that state is clean as the plan checks a step (``mixed_staircase._clean_margin``:
on its tread 2 cm clear of both ends, no contact event, the corner clearance) and so is one of the descent
candidates after it: the plan's own (``_step_candidates``) and every tabulated descent design's shape at
paces 1.0/1.2/1.4 (``_mixed_cross.next_tables``). The draws are then chosen greedily
(``_common.greedy_cover``) and printed as rows (``_mixed_transit.DEEP_TRANSITS``).

``--up`` (D123 (gridlast)): the mirror, descent -> high climb transitions (``tzafestas.climb_transit_step``)
with their own touchdown posture: a draw is the 13 parameters of ``mixed_staircase._CLIMB_TRANSIT_NAMES``
(``benchmarks/climb_transit_steps.py``'s box) and the climb's lean, torso lean and reach, walked from the
post-impact state on the lower tread after the descents ``--prefixes`` (``d``: the descent), and it covers
the (descent, climb) pair where it is clean and so is one of the candidates of the climb after it that the
plan tries before its second search (``_step_candidates`` and ``_neighbour_steps``, onto the same climb);
the cover's ties go to the draw with the largest worst impact margin (the cone's sides / 10 N s, the
trailing foot's lift-off / 1 cm/s) of the transition and the best climb after it, over its pairs.
From two -0.01 m descents the tabulated transitions onto 0.11 m that land clean leave the biped at 1.0 rad/s,
where every such candidate of the second 0.11 m climb trips (D123). Rows: ``_mixed_transit.HIGH_TRANSITS``.

``--model`` / ``--tread`` (D130 (humantransit)): the biped and tread (tzafestas-small at 0.362 m unless
given). ``--refused=RISES@J|...``: instead of the planned prefixes, the states a refused plan's searches
reach its step J (a climb -> descent; with ``--up`` a descent -> climb) from: the staircase RISES
(comma-separated, m) is planned (``mixed_staircase_gait``, its own budget) and every post-impact state the
plan's searches build step J's candidates from is kept (``--states`` of them at most, spread over their
arrival rates), each a pair of its own. ``--then``: a draw covers a pair only where one of the plan's own
candidates of the step after the descent (``_step_candidates``, ``_neighbour_steps``) is clean too, from
the state the clean descent leaves. D130: tzafestas-human's flights are refused where a climb -> descent
transition lands clean but the descent after it only slowed (the posed tier's paces), and from there no
descent -> climb transition touches down (``--up --refused``: none of 400 draws); the rows drawn with
``--then --refused`` at the climb -> descent are ``_mixed_transit.OWN_TRANSITS``.
"""

import argparse
import time

import numpy as np

import climb_transit_steps as CT
from _common import greedy_cover, planned_prefixes
from bipedlab import models
from bipedlab.control.computed_torque import ComputedTorque
from bipedlab.gaits import _mixed_cross as MX
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.reference import StepReference
from bipedlab.gaits.tzafestas import climb_transit_step, transit_step
from bipedlab.sim import simulate
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Staircase

TREAD = 0.362
#: ``--up`` for tzafestas-human (D130): the box widened to its climbs' step times (0.68-0.86 s at 0.05-0.10
#: m), lean (0.28-0.33 rad) and reach (up to 0.036 m).
HUMAN_UP_STRETCH = {0: 1.1, 13: 0.42, 15: 0.05}  # index in the --up box: its upper end
#: The draws' box: transit_steps.py's (its step times --wide), then the touchdown's swing and stance knee.
LO = np.array([0.45, 0.45, 0.3, 0.6, 0.2, 0.4, -0.1, 0.0, 0.06, 0.0])
HI = np.array([0.95, 0.9, 1.0, 1.8, 0.6, 1.4, 0.45, 4.0, 0.3, 0.9])
#: ``--up``: climb_transit_steps.py's box, then the climb's lean, torso lean and reach (the tabulated climb
#: designs': lean 0.20-0.31 rad, torso lean 0-0.60 rad, reach -0.015-0.018 m).
UP_LO = np.concatenate([CT.LO, [0.18, 0.0, -0.025]])
UP_HI = np.concatenate([CT.HI, [0.34, 0.7, 0.025]])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--climbs", default="0.06,0.07,0.08,0.09,0.10")
    ap.add_argument("--descents", default="-0.05,-0.055,-0.06")
    ap.add_argument("--prefixes", default="c|c,c|-0.02,c",
                    help="the stairs before the descent, '|'-separated, c the climb")
    ap.add_argument("--local", type=int, default=0,
                    help="then this many draws about each draw that covers a pair (each value times "
                         "1 + 0.08 N(0, 1), in the box)")
    ap.add_argument("--save", default=None, help="write the draws and what they cover here (.npz)")
    ap.add_argument("--up", action="store_true", help="descent -> climb transitions instead (D123)")
    ap.add_argument("--model", default="tzafestas-small", help="the biped (a catalogue name; D130)")
    ap.add_argument("--tread", type=float, default=TREAD, help="the staircase's tread (m; D130)")
    ap.add_argument("--refused", default=None,
                    help="with --up: 'RISES@J|...', the states a refused plan reaches its step J from (D130)")
    ap.add_argument("--states", type=int, default=6, help="with --refused: the most states of a staircase")
    ap.add_argument("--then", action="store_true",
                    help="a draw covers a pair only where a candidate of the step after the descent is clean "
                         "too (the plan's own, from the clean descent's state; D130)")
    a = ap.parse_args()
    m = models.get(a.model)
    w = 0.1 * m.total_mass * m.gravity
    if a.up:
        return up(a, m, w)
    tread = a.tread

    # with --refused (D130): the states a refused plan reaches its climb -> descent J from
    pairs = [] if a.refused is None else [(*p[:4], p[4][1], p[5]) for p in refused_pairs(m, a.refused, tread,
                                                                                         a.states)]
    for pre, plan in planned_prefixes(m, a.climbs, a.prefixes, tread) if a.refused is None else ():
        for d in (float(v) for v in a.descents.split(",")):
            rises = (*pre, d, d, d)
            terrain, st = _after_prefix(m, plan, rises, len(pre), tread)
            designs = [SD.stair_design(m.name, x, tread, bands=False) for x in rises]
            pairs.append((rises, len(pre), terrain, st, designs, plan.outputs))

    def covers(x, p):
        rises, j, terrain, st, designs, outputs = p
        names = dict(zip(MS._TRANSIT_NAMES, (float(v) for v in x[:8]), strict=True))
        try:
            table = transit_step(m, rises[j], st.theta, st.dtheta, tread=tread, swing_knee=float(x[8]),
                                 stance_knee=float(x[9]), **names)
            r = _one_step(m, table, st, p)
        except MS._FAILURES:
            return False
        if MS._clean_margin(r, rises, tread, j + 1, w) is None:
            return False
        try:
            nxt, tables = MX.next_tables(m, rises, tread, designs, j + 1, r, st)
        except MS._FAILURES:
            return False
        if not a.then:
            return any(True for _ in _clean_after(m, tables, nxt, p, w, tread))
        for r2 in _clean_after(m, tables, nxt, p, w, tread):  # D130: and the step after it, from there
            try:
                nxt2, more, ctx, _, _ = MS._step_candidates(m, rises, tread, designs, j + 2, r2, nxt)
                more = more + MS._neighbour_steps(m, rises, tread, rises, designs, j + 2, *ctx)
            except MS._FAILURES:
                continue
            if any(True for _ in _clean_after(m, more, nxt2, p, w, tread, at=3)):
                return True
        return False

    rng = np.random.default_rng(a.seed)
    X = [np.round(LO + (HI - LO) * rng.random(len(LO)), 3) for _ in range(a.draws)]
    t0 = time.process_time()
    ok = np.array([[covers(x, p) for p in pairs] for x in X])
    if a.local:
        near = [np.round(np.clip(x * (1.0 + 0.08 * rng.standard_normal(len(x))), LO, HI), 3)
                for x, hit in zip(X, ok.any(axis=1), strict=True) if hit for _ in range(a.local)]
        X += near
        ok = np.vstack([ok, np.array([[covers(x, p) for p in pairs] for x in near]).reshape(-1, len(pairs))])
    print(f"{len(X)} draws x {len(pairs)} pairs in {time.process_time() - t0:.1f} s of CPU; "
          f"draws covering any pair: {int(ok.any(axis=1).sum())}")
    for i, p in enumerate(pairs):
        print(f"  prefix {p[0][:p[1]]} onto {p[0][p[1]]:g}: {int(ok[:, i].sum())} draws")
    covered = greedy_cover(X, ok)
    print("not covered:", [(p[0][:p[1]], p[0][p[1]]) for p, c in zip(pairs, covered, strict=True) if not c]
          or "none")
    if a.save:
        np.savez(a.save, X=np.array(X), ok=ok)


def up_table(m, rise, state, x, tread=TREAD):
    """The descent -> climb transition of the ``--up`` draw ``x`` (in its box) onto ``rise`` from ``state``:
    its posture the draw's lean and torso lean, its tread lengthened by the draw's reach."""
    row = CT.to_row(x[:13])
    p = dict(zip(MS._CLIMB_TRANSIT_NAMES, row, strict=True))
    p["descent"] = (p.pop("descent_start"), p.pop("descent_end"))
    return climb_transit_step(m, rise, state.theta, state.dtheta, tread=tread + float(x[15]),
                              lean=float(x[13]), torso_lean=float(x[14]), **p)  # fmt: skip


def up_row(x):
    """The ``--up`` draw ``x`` as a ``_mixed_transit.HIGH_TRANSITS`` row: its 13 climb_transit_step
    parameters, then lean, torso lean, reach."""
    return (*CT.to_row(x[:13]), *(round(float(v), 3) for v in x[13:]))


def _after_prefix(m, plan, rises, n, tread=TREAD):
    """The staircase ``rises`` and the state just after the impact that ends its first ``n`` stairs, walked
    under computed torque on ``plan`` (the prefix's own mixed plan) from its start."""
    ct = ComputedTorque(m, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
    start = InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0))
    terrain = Staircase(rises=rises, tread=tread, start=0.2)
    imp = simulate(m, ct, initial=start, terrain=terrain, steps=n, mu=SD.MU, contact="record").impacts[-1]
    th, dth = m.relabel(imp.theta, imp.dtheta_plus)
    return terrain, InitialState(np.asarray(th), np.asarray(dth), n % 2, tuple(imp.foot))


def _one_step(m, table, state, p):
    """One step of ``table`` from ``state`` on the pair ``p``'s staircase, under computed torque."""
    ct = ComputedTorque(m, StepReference((table,)), bandwidth=SD.BANDWIDTH, outputs=p[5])
    return simulate(m, ct, initial=state, terrain=p[2], steps=1, mu=SD.MU, contact="record")


def _clean_after(m, tables, nxt, p, w, tread=TREAD, at=2):
    """The runs of the candidates ``tables`` of a step after the pair ``p``'s transition (by default the one
    just after it; ``at`` = 3 the one after that, D130's ``--then``), from ``nxt``, that are clean
    (``mixed_staircase._clean_margin`` at stair j + ``at``), lazily: a caller wanting one stops at the
    first."""
    rises, j = p[0], p[1]
    for t in tables:
        try:
            r2 = _one_step(m, t, nxt, p)
        except MS._FAILURES:
            continue
        if MS._clean_margin(r2, rises, tread, j + at, w) is not None:
            yield r2


def up(a, m, w):
    """``--up``: the descent -> climb draws over the (descent, climb) pairs, and their greedy cover."""
    tread = a.tread
    lo, hi = UP_LO.copy(), UP_HI.copy()
    if m.name == "tzafestas-human":
        for i, v in HUMAN_UP_STRETCH.items():
            hi[i] = v
    pairs = [] if a.refused is None else refused_pairs(m, a.refused, tread, a.states)
    for d in (float(v) for v in a.descents.split(",")) if a.refused is None else ():
        for pattern in a.prefixes.split("|"):
            pre = tuple(d if v == "d" else float(v) for v in pattern.split(","))
            try:
                plan = MS._mixed_plan(m, pre, tread)
            except ValueError:  # the prefix itself is refused
                continue
            for c in (float(v) for v in a.climbs.split(",")):
                rises = (*pre, c, c, c)
                terrain, st = _after_prefix(m, plan, rises, len(pre), tread)
                dr = MS._design_rises(rises, MS._junctions(m.name, tread))
                designs = [SD.stair_design(m.name, x, tread, bands=False) for x in dr]
                pairs.append((rises, len(pre), terrain, st, (dr, designs), plan.outputs))

    def impact(r):  # the touchdown's worst margin: the impulse cone's sides / 10 N s, the lift-off / 1 cm/s
        i = r.impacts[0]
        return min(i.margins[0] / 10.0, i.margins[1] / 10.0, i.margins[2] * 100.0)

    def covers(x, p):
        """The worst impact margin of the transition and the best clean climb after it; -inf: not covered."""
        rises, j, terrain, st, (dr, designs), outputs = p
        try:
            r = _one_step(m, up_table(m, rises[j], st, x, tread), st, p)
        except MS._FAILURES:
            return -np.inf
        if MS._clean_margin(r, rises, tread, j + 1, w) is None:
            return -np.inf
        try:
            nxt, tables, ctx, _, _ = MS._step_candidates(m, rises, tread, designs, j + 1, r, st)
            tables = tables + MS._neighbour_steps(m, rises, tread, dr, designs, j + 1, *ctx)
        except MS._FAILURES:
            return -np.inf
        return min(impact(r), max((impact(r2) for r2 in _clean_after(m, tables, nxt, p, w, tread)),
                                  default=-np.inf))

    rng = np.random.default_rng(a.seed)
    X = [lo + (hi - lo) * rng.random(len(lo)) for _ in range(a.draws)]
    t0 = time.process_time()
    score = np.array([[covers(x, p) for p in pairs] for x in X]).reshape(-1, len(pairs))
    if a.local:
        hits = np.isfinite(score).any(axis=1)
        near = [np.clip(x * (1.0 + 0.08 * rng.standard_normal(len(x))), lo, hi)
                for x, hit in zip(X, hits, strict=True) if hit for _ in range(a.local)]
        X += near
        more = np.array([[covers(x, p) for p in pairs] for x in near]).reshape(-1, len(pairs))
        score = np.vstack([score, more])
    ok = np.isfinite(score)
    print(f"{len(X)} draws x {len(pairs)} pairs in {time.process_time() - t0:.1f} s of CPU; "
          f"draws covering any pair: {int(ok.any(axis=1).sum())}")
    for i, p in enumerate(pairs):
        print(f"  prefix {p[0][:p[1]]} onto {p[0][p[1]]:g}: {int(ok[:, i].sum())} draws")
    # the cover's ties to the draw whose worst impact margin over the pairs it covers is largest
    order = np.argsort([-np.min(s[np.isfinite(s)]) if np.isfinite(s).any() else np.inf for s in score],
                       kind="stable")
    X, ok, score = [X[i] for i in order], ok[order], score[order]
    rows = [up_row(x) for x in X]
    covered = greedy_cover(rows, ok)
    print("not covered:", [(p[0][:p[1]], p[0][p[1]]) for p, c in zip(pairs, covered, strict=True) if not c]
          or "none")
    if ok[0].any():  # (no draw covers any pair: no row to rank)
        print(f"the first row's worst impact margin over its pairs: {np.min(score[0][ok[0]]):.3f}")
    if a.save:
        np.savez(a.save, X=np.array(X), ok=ok, score=score)


def refused_pairs(m, spec, tread, most):
    """``--refused`` (D130): for each 'RISES@J' of ``spec`` ('|'-separated), the staircase planned by
    ``mixed_staircase_gait`` and the post-impact states its searches built step J's candidates from
    (``mixed_staircase._step_candidates`` watched), at most ``most`` of them spread over their arrival
    rates; each a pair (rises, J, terrain, state, (design rises, designs), outputs) as ``up`` takes them."""
    from bipedlab.planning import PlanRefused

    pairs = []
    for part in spec.split("|"):
        text, _, at = part.partition("@")
        rises, j = tuple(float(v) for v in text.split(",")), int(at)
        seen = {}
        inner = MS._step_candidates

        def watched(model, rs, tr, designs, k, r, state, rises=rises, j=j, seen=seen, inner=inner):
            out = inner(model, rs, tr, designs, k, r, state)
            if k == j and rs == rises:
                nxt = out[0]
                key = (nxt.theta.tobytes(), nxt.dtheta.tobytes())
                seen.setdefault(key, (float(r.impacts[0].dtheta_minus[0]), nxt))
            return out

        MS._step_candidates = watched
        try:
            MS._mixed_plan.cache_clear()
            MS.mixed_staircase_gait(m, rises, tread)
            print(f"  {text[:40]}...@{j}: planned (no refusal to learn from)")
        except PlanRefused as e:
            print(f"  {text[:40]}...@{j}: refused, {str(e)[:90]}")
        finally:
            MS._step_candidates = inner
        states = sorted(seen.values(), key=lambda s: s[0])
        pick = states if len(states) <= most else [states[round(i * (len(states) - 1) / (most - 1))]
                                                  for i in range(most)]
        span = f"{states[0][0]:.2f}-{states[-1][0]:.2f}" if states else "-"
        print(f"    {len(states)} states reach step {j}, arriving at {span} rad/s; kept {len(pick)}")
        terrain = Staircase(rises=rises, tread=tread, start=0.2)
        dr = MS._design_rises(rises, MS._junctions(m.name, tread))
        designs = [SD.stair_design(m.name, x, tread, bands=False) for x in dr]
        outputs = MS._gait(m, rises[0], tread, designs[0], 1).outputs
        pairs += [(rises, j, terrain, st, (dr, designs), outputs) for _, st in pick]
    return pairs


if __name__ == "__main__":
    main()
