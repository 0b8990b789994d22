"""Search the ramp designs of bipedlab.planning.ramps (RAMP_DESIGNS) and walk-verify the slope envelope.

    python benchmarks/ramp_designs.py search --model tzafestas-small --slope 0.05 --out designs.json
    python benchmarks/ramp_designs.py envelope --model tzafestas-small --out designs.json
    python benchmarks/ramp_designs.py fill --model tzafestas-small --out designs.json

``search``: seeds (the level walking gait with torso leans 0-0.3 rad and two swing-knee lifts)
scored on CT exact and the four 45 % corners (20 steps), then Nelder-Mead from the best
(:func:`bipedlab.planning.ramps.search_ramp`). ``envelope``: continuation in whole percents outward
from the tabulated +-5 % designs to +-10 %: each grade first walks its neighbour's settings, and is
searched only where a case fails. Both append one JSON line per grade to ``--out`` (resumable: a
grade already there is skipped) with the settings, each case's margin and whether it walked clean.
CPU: an evaluation is one plan (~1-2 s) and five 20-step walks (~0.5 s). benchmarks/ramp_designs.jsonl
is the log that RAMP_DESIGNS was read from (2026-12-23; the best record per grade).
"""

import argparse
import json
import os
import time

import numpy as np

from bipedlab import models
from bipedlab.planning import ramps as RP


def _rank(rec):
    return (rec["clean"]["CT exact"], sum(rec["clean"].values()), min(rec["margins"].values()))


def _done(path):
    out = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                rec = json.loads(line)
                k = (rec["model"], rec["pct"])
                if k not in out or _rank(rec) >= _rank(out[k]):  # the best record per grade
                    out[k] = rec
    return out


def _record(path, model, pct, settings, how, dt, n):
    settings = {k: round(float(settings[k]), 5) for k in RP.SEARCHED}  # walked as tabulated
    got = RP.case_margins(model, pct / 100.0, settings, steps=20)
    rec = dict(model=model.name, pct=pct, settings=[settings[k] for k in RP.SEARCHED],
               margins={k: round(m, 4) for k, (m, _, _) in got.items()},
               clean={k: bool(c) for k, (_, c, _) in got.items()},
               binding={k: RP.binding(r, pct / 100.0) for k, (_, _, r) in got.items()},
               how=how, seconds=round(dt, 1),
               evaluations=n)  # fmt: skip
    with open(path, "a") as f:
        f.write(json.dumps(rec) + "\n")
    print(json.dumps(rec), flush=True)
    return rec


def _seeds(model, slope, warm=None):
    seeds = []
    if warm is not None:  # the neighbour's, its torso leaned a little more or less
        seeds += [dict(warm)] + [{**warm, "torso": warm["torso"] + d} for d in (0.05, 0.1, -0.05)]
    for tau in (0.0, 0.1, 0.2, 0.3):
        for lift, raise_, q_h, t in ((0.5, 0.0, 0.4, 0.24), (0.7, 0.0, 0.4, 0.24), (1.0, 0.1, 0.4, 0.24),
                                     (0.8, 0.0, 0.5, 0.3)):  # fmt: skip
            seeds.append({**RP.WALKING, "torso": tau, "knee_lift": lift, "hip_raise": raise_, "q_h": q_h,
                          "swing_time": t, "knee_time": t})  # fmt: skip
    scored = [(RP.objective(model, slope, RP.vector_of(s), steps=20)[0], s) for s in seeds]
    scored.sort(key=lambda v: -v[0])
    return scored


def search(model, pct, path, warm=None, maxiter=150):
    slope = pct / 100.0
    t = time.time()
    scored = _seeds(model, slope, warm)
    print(f"{model.name} {pct:+d} %: best seed {scored[0][0]:.3f}", flush=True)
    s, score, worst, n = RP.search_ramp(model, slope, scored[0][1], steps=20, maxiter=maxiter, log=print)
    if scored[0][0] > score:
        s = scored[0][1]
    return _record(path, model, pct, s, "search", time.time() - t, n + len(scored))


def envelope(model, path, lo=-10, hi=10, maxiter=60, search_corners=False):
    """Continue in whole percents from the +-5 % designs: out to ``hi`` and ``lo`` (stopping where
    CT exact fails after a search) and in to 0; a grade is searched only where its neighbour's
    settings fail CT exact (or, with ``search_corners``, walk fewer cases cleanly than the
    neighbour did: CPU allowing)."""
    done = _done(path)
    for start, last, stop in ((5, 0, False), (-5, -1, False), (5, hi, True), (-5, lo, True)):
        sign = 1 if last > start else -1
        warm = done.get((model.name, start))
        if warm is None:
            print(f"{model.name}: no {start:+d} % design yet", flush=True)
            continue
        for pct in range(start + sign, last + sign, sign):
            if (model.name, pct) in done:
                warm = done[(model.name, pct)]
                continue
            t = time.time()
            s = RP.settings_of(warm["settings"])
            rec = _record(path, model, pct, s, "neighbour", time.time() - t, 1)
            if not rec["clean"]["CT exact"] or (search_corners and sum(rec["clean"].values())
                                                 < sum(warm["clean"].values())):  # fmt: skip
                alt = search(model, pct, path, warm=s, maxiter=maxiter)
                if sum(alt["clean"].values()) >= sum(rec["clean"].values()):
                    rec = alt
            done[(model.name, pct)] = rec
            if stop and not rec["clean"]["CT exact"]:
                print(f"{model.name}: {pct:+d} % fails CT exact, stopping this side", flush=True)
                break
            warm = rec


def fill(model, path):
    """Where a grade's record walks fewer than all five cases, walk the other grades' settings there
    (and the +-5 % designs' blend at its place between them) and record each: the table keeps the
    best per grade. Cheap: one evaluation per candidate, no search."""
    done = _done(path)
    recs = {p: r for (m, p), r in done.items() if m == model.name}
    for pct in sorted(recs, key=abs):
        if all(recs[pct]["clean"].values()):
            continue
        cands = [p for p in recs if p != pct and abs(p - pct) <= 5 and all(recs[p]["clean"].values())]
        tried = []
        if 5 in recs and -5 in recs and -5 < pct < 5:
            w = (pct + 5) / 10.0
            x = (1 - w) * np.array(recs[-5]["settings"]) + w * np.array(recs[5]["settings"])
            tried.append(("blend of -5 and +5 %", RP.settings_of(x)))
        for p in sorted(cands, key=lambda p: abs(p - pct))[:3]:  # the nearest three (CPU)
            tried.append((f"from {p:+d} %", RP.settings_of(recs[p]["settings"])))
        for how, s in tried:
            t = time.time()
            rec = _record(path, model, pct, s, how, time.time() - t, 1)
            if all(rec["clean"].values()):
                break


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("search", "envelope", "fill"))
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--slope", type=float, default=0.05)
    ap.add_argument("--out", default="ramp_designs.json")
    ap.add_argument("--maxiter", type=int, default=150)
    a = ap.parse_args()
    M = models.get(a.model)
    if a.what == "search":
        pct = int(round(100 * a.slope))
        if (M.name, pct) in _done(a.out):
            print("done already")
            return
        search(M, pct, a.out, maxiter=a.maxiter)
    elif a.what == "fill":
        fill(M, a.out)
    else:
        envelope(M, a.out, maxiter=a.maxiter)
    np.set_printoptions(precision=4)


if __name__ == "__main__":
    main()
