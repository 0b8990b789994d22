"""tzafestas-small's random descents (tread 0.362 m) under the sliding mode on Table III's corners (D173).

Issue 18 asks the envelope to hold under the sliding mode at Table III's uncertainty (e_m = e_I = 0.45,
e_l = 0.10, e_d = 0.20, eta = 30, lambda = 150: ``SlidingMode``'s defaults) on its four deterministic corners
(``stair_envelope.CORNERS``: heavy, light, torso-heavy, torso-light; ``stair_envelope.corner_plant``). Each
staircase is drawn (``random_staircase(..., sign=-1)``, crouched family by default, ``--table`` for the
table's draws and designs) and planned once, cold, as the CT plans are made (``mixed_staircase_gait``, the
design on the exact model, the default budget). The one plan is then walked five times: computed torque on
the exact model (the plan's own check), and the sliding mode on each corner's plant, the law computing
with the nominal model (as ``bipedlab walk --controller smc --uncertainty 0.45 --pattern P`` and
``stair_envelope._walk_plan`` do). Each walk is judged on its trajectory by tests' ``_check_walk`` (every
touchdown on its stair and tread, every impact admissible, the reaction inside the cone at mu = 0.66, the
swing foot above the staircase, no contact event): clean with its thinnest margins (impulse cone N s,
trailing-foot lift-off m/s, friction and normal force over the weight), or the step of its first violation
and what it was, with where that step ranks among the CT-exact walk's steps by their least friction margin.
CPU on the shared cores: indicative; the counts are deterministic.

``--uniform R1,R2``: uniform flights of those rises instead, planned and walked the same way (the family's
own cycle on the corners, beside the table's ``REGION_45``).

    PYTHONPATH=src python benchmarks/crouch_corners.py --seeds 0-9 --deepest -0.06
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from _common import plan_cold, seeds  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.gaits import stair_designs as SD  # noqa: E402
from bipedlab.gaits import stair_envelope as SE  # noqa: E402

NAME, TREAD, MU = "tzafestas-small", 0.362, 0.66


def walk(model, plan, rises, plant=None, smc=False):
    """``plan`` (designed on ``model``) walked down ``rises`` on ``plant`` (default ``model``): the sliding
    mode with Table III's bounds (``smc``) or computed torque, both at the table's bandwidth, computing
    with the nominal ``model``; every contact event recorded."""
    from bipedlab.control import ComputedTorque, SlidingMode
    from bipedlab.sim import simulate
    from bipedlab.sim.simulate import InitialState
    from bipedlab.terrain import Staircase

    law = SlidingMode if smc else ComputedTorque
    ctrl = law(model, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
    return simulate(model if plant is None else plant, ctrl,
                    initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)),
                    terrain=Staircase(rises=tuple(rises), tread=TREAD, start=0.2), steps=len(rises), mu=MU,
                    contact="record")  # fmt: skip


def step_friction(r, steps):
    """Each step's least friction margin (mu F_n - |F_t|) over the weight in the walk ``r`` (inf: none
    recorded)."""
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    margin = np.full(len(fn), np.inf)
    margin[ok] = (MU * fn[ok] - np.abs(ft[ok])) / (r.total_mass * r.gravity)
    return np.array([margin[r.step == k].min(initial=np.inf) for k in range(steps)])


def judge(model, r, rises, ct_friction=None):
    """("clean", margins) or ("fails", words): the walk ``r`` checked on its trajectory (``_check_walk``);
    ``ct_friction``: the CT-exact walk's :func:`step_friction`, to say where the first violating step ranks
    in it (the plan's thinnest steps first)."""
    from test_stair_designs import _check_walk

    try:
        return "clean", _check_walk(r, rises, mu=MU, tread=TREAD, model=model)
    except AssertionError as e:
        bad = sorted((e for e in r.events if e.kind.name in MS._VIOLATIONS), key=lambda e: e.time)
        if bad:
            first = bad[0]
            kinds = sorted({b.kind.name.lower() for b in bad if b.step == first.step})
            rank = ""
            if ct_friction is not None and first.step < len(ct_friction):
                k = int(np.sum(ct_friction < ct_friction[first.step])) + 1
                rank = (f"; that step's CT-exact friction margin {ct_friction[first.step]:.4f}, "
                        f"rank {k} of {len(ct_friction)}, thinnest first")
            return "fails", (f"step {first.step} ({rises[first.step]:+.4f} m): {'+'.join(kinds)} "
                             f"(value {first.value:.3g}); {len(bad)} events, {r.n_steps} steps made, "
                             f"{r.status.name}{rank}")
        return "fails", f"{r.n_steps} steps made, {r.status.name}; check: {str(e)[:160]}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--deepest", type=float, default=None,
                    help="the draws' deepest rise (default: the family's, random_staircase's own)")
    ap.add_argument("--steps", type=int, default=50, help="stairs")
    ap.add_argument("--table", action="store_true", help="the table's draws and designs (no family)")
    ap.add_argument("--corners", default=",".join(SE.CORNERS))
    ap.add_argument("--uniform", default=None,
                    help="comma-separated rises (m): uniform flights of --steps stairs instead of the draws")
    a = ap.parse_args()
    model = models.get(NAME)
    corners = [c for c in a.corners.split(",") if c]
    bad = [c for c in corners if c not in SE.CORNERS]
    if bad:
        ap.error(f"--corners {','.join(bad)}: not a corner of {', '.join(SE.CORNERS)}")
    plants = {c: SE.corner_plant(model, c) for c in corners}
    family = None if a.table else "crouched"
    extra = {} if a.deepest is None else dict(deepest=a.deepest)
    if family is not None:
        extra["family"] = family
    counts = {c: 0 for c in ["CT exact", *corners]}
    planned = 0
    if a.uniform is not None:
        runs = [(f"uniform {float(h):+.4f} m", (float(h),) * a.steps) for h in a.uniform.split(",")]
    else:
        runs = [(f"seed {s}", MS.random_staircase(NAME, TREAD, a.steps, seed=s, sign=-1, **extra))
                for s in seeds(a.seeds)]
    for name, rises in runs:
        head = f"{name} ({a.steps} stairs to {min(rises):+.4f} m, {family or 'table'})"
        p, refused, cpu, b = plan_cold(model, rises, TREAD, None, None, family)
        if refused is not None:
            print(f"{head}: REFUSED ({cpu:.1f} s, {b.spent} new): {str(refused)[:200]}", flush=True)
            continue
        planned += 1
        print(f"{head}: planned ({cpu:.1f} s CPU)", flush=True)
        ct_friction = None
        for label, plant, smc in [("CT exact", None, False)] + [(f"{c}", plants[c], True) for c in corners]:
            t0 = time.process_time()
            r = walk(model, p, rises, plant, smc)
            verdict, what = judge(model, r, rises, ct_friction)
            if plant is None:
                ct_friction = step_friction(r, len(rises))
                print("    CT exact's thinnest friction margins a step: "
                      + ", ".join(f"{ct_friction[k]:.4f} (step {k})" for k in np.argsort(ct_friction)[:4]),
                      flush=True)
            if verdict == "clean":
                counts[label] += 1
                what = ", ".join(f"{k} {float(v):.4f}" for k, v in what.items())
            print(f"    {label:12s} {verdict}: {what} ({time.process_time() - t0:.1f} s)", flush=True)
    print(f"planned {planned}; clean: " + ", ".join(f"{k} {v}" for k, v in counts.items()), flush=True)


if __name__ == "__main__":
    main()
