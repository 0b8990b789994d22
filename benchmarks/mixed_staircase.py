"""A seeded random mixed staircase walked by tzafestas-small, with every margin; the README's animation.

    python benchmarks/mixed_staircase.py [--steps 50] [--seed 0] [--sign -1] [--step M] [--flight 4]
           [--lowest M] [--rises 0.08,0.09,...] [--gif docs/img/mixed-staircase.gif]

Rises drawn inside the tabulated range of their sign (``mixed_staircase.random_staircase``), or
given; the plan (``mixed_staircase_gait``) is made before the walk, then the walk is simulated
(computed torque, lambda = 150, exact model, mu = 0.66, every violation recorded) and its worst
margins printed: the impulses' friction-cone margins (Chevallereau eq. (20)), the trailing foot's
lift-off velocity (eq. (23)), the support phases' friction and normal-force margins over the
weight, the swing foot's least height above the staircase, and the contact events.
"""

import argparse
import time

import numpy as np

from bipedlab import Scenario
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.terrain import Staircase

MU, TREAD = 0.66, 0.362


def margins(r, rises):
    imp = np.array([i.impulse for i in r.impacts])
    cone = np.minimum(imp[:, 0] + MU * imp[:, 1], -imp[:, 0] + MU * imp[:, 1])
    lift = np.array([i.trailing_foot_velocity[1] for i in r.impacts])
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    w = r.total_mass * r.gravity
    stairs = Staircase(rises=tuple(rises), tread=TREAD, start=0.2)
    gap = min(
        (r.foot[k] + r.model.swing_foot(r.theta[k], int(r.stance[k])))[1]
        - stairs.height((r.foot[k] + r.model.swing_foot(r.theta[k], int(r.stance[k])))[0])
        for k in range(len(r.t)) if r.step[k] < len(rises)
    )
    events = sorted({e.kind.name for e in r.events if e.kind.name != "TOUCHDOWN"})
    return dict(
        steps=r.n_steps, admissible=all(i.admissible for i in r.impacts),
        impulse_cone_Ns=float(cone.min()), liftoff_m_s=float(lift.min()),
        friction_over_weight=float(np.min(MU * fn[ok] - np.abs(ft[ok])) / w),
        normal_over_weight=float(np.min(fn[ok]) / w), least_swing_foot_height_m=float(gap),
        clearance_over_tread=SD.nose_clearance(r, TREAD) if all(x < 0 for x in rises) else None,
        events=events or "none",
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sign", type=int, default=-1,
                    help="-1: rises down (default), +1: up, 0: both, in flights (random_staircase)")
    ap.add_argument("--flight", type=int, default=4,
                    help="--sign 0: the longest flight (stairs); 0: one random walk over both signs")
    ap.add_argument("--step", type=float, default=None, help="a random walk of rises, each within this (m)")
    ap.add_argument("--lowest", type=float, default=None,
                    help="--sign 1: the lowest climb drawn (m) instead of RANDOM_CLIMB_LOWEST's (D82)")
    ap.add_argument("--rises", default=None,
                    help="comma-separated rises instead of random ones (--rises=-0.02,0.06 when the first is "
                         "negative)")
    ap.add_argument("--gif", default=None, help="write the walk's animation here (viz.animate)")
    a = ap.parse_args()
    if a.rises:
        rises = tuple(float(v) for v in a.rises.split(","))
    else:
        rises = MS.random_staircase("tzafestas-small", TREAD, a.steps, seed=a.seed, sign=a.sign, step=a.step,
                                    flight=a.flight or None, lowest=a.lowest)  # fmt: skip
    print("rises:", ", ".join(f"{r:g}" for r in rises))
    s = Scenario(model="tzafestas-small", terrain="stairs", stair_height=list(rises), steps=len(rises))
    t0 = time.perf_counter()
    try:
        s.gait_plan(cache=False)
    except ValueError as e:
        print(f"refused before the walk ({time.perf_counter() - t0:.1f} s): {e}")
        return
    plan = time.perf_counter() - t0
    per, cpu = 1e3 * np.array(MS.PLAN_STEP_TIMES), 1e3 * np.array(MS.PLAN_STEP_CPU)
    print(f"plan: {plan:.1f} s ({1e3 * plan / len(rises):.0f} ms a step on average; per step median "
          f"{np.median(per):.0f} ms, 90th percentile {np.percentile(per, 90):.0f} ms, "
          f"slowest {per.max():.0f} ms; CPU time median {np.median(cpu):.0f} ms, 90th percentile "
          f"{np.percentile(cpu, 90):.0f} ms)")
    r = s.run(contact="record")
    for k, v in margins(r, rises).items():
        print(f"  {k:28s} {v}")
    if a.gif:
        from bipedlab import viz

        viz.animate(r, a.gif, terrain=Staircase(rises=rises, tread=TREAD, start=0.2), dpi=60, fps=10)
        print("wrote", a.gif)


if __name__ == "__main__":
    main()
