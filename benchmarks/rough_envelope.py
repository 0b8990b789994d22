"""The planned walk's envelope over sinusoidal ground and seeded random profiles (D74 (rough)).

    python benchmarks/rough_envelope.py --model tzafestas-small --out rough.jsonl
    python benchmarks/rough_envelope.py --model tzafestas-small --amps 0.01 --waves 1 --corners --out r.jsonl
    python benchmarks/rough_envelope.py --model tzafestas-small --seeds 1 2 3 --out r.jsonl

For each (amplitude A, wavelength L) of :func:`bipedlab.planning.terrain_walk.bumps` (or each seed
of :func:`~bipedlab.planning.terrain_walk.random_profile`): the plan of 22 steps
(:func:`~bipedlab.planning.terrain_walk.plan_terrain_walk`; a refusal is recorded with its
message), then a 20-step walk under computed torque on the exact model (and with ``--corners``
the sliding mode on Table III's four 45 % corners), judged on the simulated trajectory: every
impact admissible (the simulator's margins, in the local normal's frame), no slip, lift-off,
scuff, penetration or trip (:func:`bipedlab.planning.ramps.clean`), and the swing foot's least
height above the profile through each step's middle 70 % (:func:`~bipedlab.planning.ramps.swing_clearance`).
``--forced``: where a step's transition misses a margin, the plan keeping it
(``strict=False``) is walked too, to see how conservative the refusal is. One JSON line per case
to ``--out``.
"""

import argparse
import json
import math
import time

from bipedlab import models
from bipedlab.gaits.stair_envelope import CORNERS, corner_plant
from bipedlab.planning import PlanRefused
from bipedlab.planning import ramps as RP
from bipedlab.planning import terrain_walk as TW


def judge(model, wp, terrain, plant=None, smc=False, steps=20):
    r = RP.simulate_plan(model, wp, plant=plant, smc=smc, steps=steps)
    imps = list(r.impacts)
    return {
        "clean": bool(RP.clean(r, steps)) and RP.swing_clearance(r, terrain) > 0.0,
        "steps": int(r.n_steps),
        "admissible": bool(r.all_impacts_admissible()),
        "min_impact_margin": float(min(min(i.margins) for i in imps)) if imps else None,
        "events": {k: len(r.events_of(k)) for k in ("slip", "liftoff", "scuff", "penetration", "trip")},
        "clearance_mm": 1e3 * RP.swing_clearance(r, terrain),
    }


def case(model, terrain, label, corners, steps=20, forced=False):
    t0 = time.time()
    rec = dict(label)
    try:
        wp = TW.plan_terrain_walk(model, terrain, steps=steps + 2)
    except PlanRefused as err:
        rec.update(planned=False, refused=str(err), plan_s=time.time() - t0)
        if forced:  # the refused steps kept (strict=False) and walked: how conservative it is
            try:
                wp = TW.plan_terrain_walk(model, terrain, steps=steps + 2, strict=False)
                rec["forced CT exact"] = judge(model, wp, terrain, steps=steps)
            except PlanRefused as err2:
                rec["forced"] = str(err2)
        return rec
    rec.update(planned=True, plan_s=time.time() - t0, grades=[round(g, 4) for g in wp.grades],
               max_grade=max(abs(g) for g in wp.grades))  # fmt: skip
    rec["CT exact"] = judge(model, wp, terrain, steps=steps)
    if corners:
        for p in CORNERS:
            rec[f"SMC {p}"] = judge(model, wp, terrain, corner_plant(model, p), True, steps)
    return rec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--amps", type=float, nargs="*", default=[0.01, 0.02, 0.03, 0.04, 0.05])
    ap.add_argument("--waves", type=float, nargs="*", default=[0.5, 1.0, 1.5, 2.0, 3.0])
    ap.add_argument("--seeds", type=int, nargs="*", default=None)
    ap.add_argument("--seed-amp", type=float, default=0.02)
    ap.add_argument("--seed-wave", type=float, default=1.5)
    ap.add_argument("--corners", action="store_true")
    ap.add_argument("--forced", action="store_true", help="walk a refused transition's plan anyway")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    M = models.get(a.model)
    if a.seeds is not None:
        todo = [(dict(model=a.model, seed=s, A=a.seed_amp, L=a.seed_wave),
                 TW.random_profile(s, a.seed_amp, a.seed_wave)) for s in a.seeds]  # fmt: skip
    else:
        todo = [(dict(model=a.model, A=A, L=L, steepest=2 * math.pi * A / L), TW.bumps(A, L, 0.5))
                for A in a.amps for L in a.waves]  # fmt: skip
    with open(a.out, "a") as fh:
        for label, terrain in todo:
            rec = case(M, terrain, label, a.corners, forced=a.forced)
            fh.write(json.dumps(rec) + "\n")
            fh.flush()
            print({k: v for k, v in rec.items() if k not in ("grades",)}, flush=True)


if __name__ == "__main__":
    main()
