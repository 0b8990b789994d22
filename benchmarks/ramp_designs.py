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

Beyond +-10 % (2026-12-24, D75 (ramps) in docs/decisions.md): ``envelope --lo -25 --hi 25 --sides
up|down [--retry]`` continues outward from the last logged grade until one fails after a search;
a failing neighbour is followed by the secant (the last two grades extrapolated) before the
search, which scores CT exact alone there; a grade is taken only where CT exact walks clean with a
positive margin. ``limits`` prints what binds at each end (the refusal or binding term, the
friction ratio the end's walk asks, and ``terrain-envelope``'s necessary condition at both).

    python benchmarks/ramp_designs.py envelope --model tzafestas-human --out benchmarks/ramp_designs.jsonl \
        --lo -25 --hi 25 --maxiter 150 --retry --sides up
    python benchmarks/ramp_designs.py limits --model tzafestas-human --out benchmarks/ramp_designs.jsonl
"""

import argparse
import json
import os
import time

import numpy as np

from bipedlab import models
from bipedlab.planning import ramps as RP


def _walks(rec):
    """CT exact clean with its margin positive (a clean walk at a negative margin, e.g. the swing
    foot 4.9 mm above the ramp of the 5 mm graded, is not the table's standard)."""
    return rec["clean"]["CT exact"] and rec["margins"]["CT exact"] > 0.0


def _rank(rec):
    return (_walks(rec), sum(rec["clean"].values()), min(rec["margins"].values()))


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


def _record(path, model, pct, settings, how, t0, n):
    settings = {k: round(float(settings[k]), 5) for k in RP.SEARCHED}  # walked as tabulated
    got = RP.case_margins(model, pct / 100.0, settings, steps=20)
    rec = dict(model=model.name, pct=pct, settings=[settings[k] for k in RP.SEARCHED],
               margins={k: round(m, 4) for k, (m, _, _) in got.items()},
               clean={k: bool(c) for k, (_, c, _) in got.items()},
               binding={k: RP.binding(r, pct / 100.0) for k, (_, _, r) in got.items()},
               refused=RP.refusal(model, pct / 100.0, settings), how=how, seconds=round(time.time() - t0, 1),
               evaluations=n)  # fmt: skip
    with open(path, "a") as f:
        f.write(json.dumps(rec) + "\n")
    print(json.dumps(rec), flush=True)
    return rec


def _seeds(model, slope, warm=None, which=None):
    seeds = []
    if warm is not None:  # the neighbour's, its torso leaned a little more or less
        seeds += [dict(warm)] + [{**warm, "torso": warm["torso"] + d} for d in (0.05, 0.1, -0.05)]
        # Going up, the swing leg shortened (the swing thigh raised with the knee: at +11 % the
        # +10 % design's touchdown is out of reach, Tzafestas eq. (60) has cos phi > 1); going
        # down, more knee at the start (the bent swing foot above the ramp behind).
        if slope > 0:
            seeds += [{**warm, "q_h": warm["q_h"] + a, "q_k": warm["q_k"] + b}
                      for a, b in ((0.04, 0.1), (0.085, 0.09), (0.085, 0.19), (0.135, 0.19))]  # fmt: skip
        else:
            seeds += [{**warm, "start_knee": warm["start_knee"] + d} for d in (0.05, 0.1)]
            seeds += [{**warm, "q_h": warm["q_h"] + d} for d in (-0.03, 0.03)]
    for tau in (0.0, 0.1, 0.2, 0.3):
        for lift, raise_, q_h, t in ((0.5, 0.0, 0.4, 0.24), (0.7, 0.0, 0.4, 0.24), (1.0, 0.1, 0.4, 0.24),
                                     (0.8, 0.0, 0.5, 0.3)):  # fmt: skip
            seeds.append({**RP.WALKING, "torso": tau, "knee_lift": lift, "hip_raise": raise_, "q_h": q_h,
                          "swing_time": t, "knee_time": t})  # fmt: skip
    scored = [(RP.objective(model, slope, RP.vector_of(s), steps=20, which=which)[0], s) for s in seeds]
    scored.sort(key=lambda v: -v[0])
    return scored


def search(model, pct, path, warm=None, maxiter=150, ct_only=False):
    """Seeds, then Nelder-Mead from the best; ``ct_only``: scored on CT exact alone (the grades
    beyond +-10 %, where the corners' failures would hide the exact model's margin)."""
    slope = pct / 100.0
    t = time.time()
    which = RP.cases(model)[:1] if ct_only else None
    scored = _seeds(model, slope, warm, which)
    print(f"{model.name} {pct:+d} %: best seed {scored[0][0]:.3f}", flush=True)
    s, score, worst, n = RP.search_ramp(model, slope, scored[0][1], steps=20, maxiter=maxiter, log=print,
                                        which=which)  # fmt: skip
    if scored[0][0] > score:
        s = scored[0][1]
    return _record(path, model, pct, s, "search", t, n + len(scored))


def envelope(model, path, lo=-10, hi=10, maxiter=60, search_corners=False, sides=("up", "down"),
             retry=False):
    """Continue in whole percents from the +-5 % designs: out to ``hi`` and ``lo`` (stopping where
    CT exact fails after a search) and in to 0; a grade is searched only where its neighbour's
    settings fail CT exact (or, with ``search_corners``, walk fewer cases cleanly than the
    neighbour did: CPU allowing). ``sides``: which of the outward legs to run ("up", "down"); a
    grade already logged is stepped over, so a rerun with a wider ``lo``/``hi`` continues from the
    last one (2026-12-24: beyond +-10 %); ``retry``: search again a logged grade that does not walk."""
    done = _done(path)
    legs = [(5, 0, False), (-5, -1, False)]
    legs += [(5, hi, True)] * ("up" in sides) + [(-5, lo, True)] * ("down" in sides)
    for start, last, stop in legs:
        sign = 1 if last > start else -1
        warm = done.get((model.name, start))
        if warm is None:
            print(f"{model.name}: no {start:+d} % design yet", flush=True)
            continue
        before = None  # the grade before warm's: the secant's other end
        for pct in range(start + sign, last + sign, sign):
            if (model.name, pct) in done and not (retry and not _walks(done[(model.name, pct)])):
                before, warm = warm, done[(model.name, pct)]
                if stop and not _walks(warm):
                    break  # logged as the end of this side already
                continue
            t = time.time()
            s = RP.settings_of(warm["settings"])
            rec = _record(path, model, pct, s, "neighbour", t, 1)
            if not _walks(rec) and before is not None and _walks(before):
                # The secant predictor: the settings extrapolated from the last two grades (the
                # human biped's +9 %, where 62 searched settings were refused, walks so).
                x = 2.0 * np.array(warm["settings"]) - np.array(before["settings"])
                alt = _record(path, model, pct, RP.settings_of(np.clip(x, RP._LO, RP._HI)), "secant",
                              time.time(), 1)  # fmt: skip
                if _rank(alt) >= _rank(rec):
                    rec, s = alt, RP.settings_of(alt["settings"])
            if not _walks(rec) or (search_corners and sum(rec["clean"].values())
                                                 < sum(warm["clean"].values())):  # fmt: skip
                alt = search(model, pct, path, warm=s, maxiter=maxiter, ct_only=abs(pct) > 10)
                if _rank(alt) >= _rank(rec):
                    rec = alt
            done[(model.name, pct)] = rec
            if stop and not _walks(rec):
                print(f"{model.name}: {pct:+d} % fails CT exact, stopping this side", flush=True)
                break
            before, warm = warm, rec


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
            rec = _record(path, model, pct, s, how, t, 1)
            if all(rec["clean"].values()):
                break


def limits(model, path):
    """What binds at each end of the walk-verified range: on the last grade that walks, CT exact's
    binding term and the friction ratio its stance foot uses (of mu); on the first that does not,
    the best record's refusal or binding term; at both, the necessary condition of
    ``terrain-envelope`` (the best held touchdown's margin, Chevallereau eq. (20), (23): at the
    default tread with the torso vertical, and at the design's own stride and lean)."""
    from bipedlab.planning.planner import planner_for
    from bipedlab.planning.walk import default_tread, slope_design

    done = _done(path)
    recs = {p: r for (m, p), r in done.items() if m == model.name}
    pl = planner_for(model, RP.MU)
    d = default_tread(model)
    out = []
    for sign in (-1, 1):
        last = 0
        while (last + sign) in recs and _walks(recs[last + sign]):
            last += sign
        row = dict(model=model.name, side="down" if sign < 0 else "up", last=last)
        for key, pct in (("walks", last), ("fails", last + sign)):
            slope = pct / 100.0
            neces, _ = pl.touchdown_margin(slope * d, d, slope=slope)
            info = dict(pct=pct, necessary_default_tread=round(neces, 3))
            rec = recs.get(pct)
            if rec is not None:
                st = RP.settings_of(rec["settings"])
                opts = {k: v for k, v in st.items() if k != "start_knee"}
                try:
                    _, stride = slope_design(pl, slope, **opts)
                except ValueError as exc:  # PlanRefused too: its stride from the words' posture
                    stride = None
                    info["periodic"] = str(exc)
                if stride is not None:
                    own, _ = pl.touchdown_margin(slope * stride, stride, slope=slope, torso=st["torso"])
                    info.update(stride=round(stride, 4), necessary_own=round(own, 3))
                got = RP.case_margins(model, slope, st, steps=20, which=RP.cases(model)[:1])
                m, c, r = got["CT exact"]
                info.update(how=rec["how"], evaluations=rec["evaluations"], margin=round(m, 4), clean=c,
                            binding=RP.binding(r, slope), refused=rec.get("refused"),
                            walks=[k for k, v in rec["clean"].items() if v], torso=st["torso"])  # fmt: skip
                if r is not None:
                    info["friction_used"] = round(RP.friction_used(r, slope), 4)
            row[key] = info
        out.append(row)
        print(json.dumps(row), flush=True)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("search", "envelope", "fill", "limits"))
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--slope", type=float, default=0.05)
    ap.add_argument("--out", default="ramp_designs.json")
    ap.add_argument("--maxiter", type=int, default=150)
    ap.add_argument("--lo", type=int, default=-10, help="envelope: the lowest grade (whole percent)")
    ap.add_argument("--hi", type=int, default=10, help="envelope: the highest grade (whole percent)")
    ap.add_argument("--retry", action="store_true", help="envelope: search again a grade logged as failing")
    ap.add_argument("--sides", default="up,down", help="envelope: the outward legs, up and/or down")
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
    elif a.what == "limits":
        limits(M, a.out)
    else:
        envelope(M, a.out, lo=a.lo, hi=a.hi, maxiter=a.maxiter, sides=tuple(a.sides.split(",")),
                 retry=a.retry)
    np.set_printoptions(precision=4)


if __name__ == "__main__":
    main()
