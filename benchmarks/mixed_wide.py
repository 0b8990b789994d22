"""Seeded random staircases over tzafestas-small's whole region, planned and walked, one line each (D73).

    python benchmarks/mixed_wide.py --sign -1 --deepest -0.07 --seeds 0-9 [--steps 50] [--step 0.01]
           [--mixed -0.07,-0.01,0.05,0.11] [--flight 4|0] [--timeout 300] [--rises a,b,c]

Draws ``random_staircase`` rises with its region overridden for the run (``--deepest``: the
descents' ``RANDOM_DESCENT_DEEPEST``; ``--mixed``: ``MIXED_REGION``'s down and up parts), plans each
staircase (``mixed_staircase_gait``, cold: the plan cache cleared) under a CPU-time limit, walks the
plan (computed torque, lambda = 150, exact model, mu = 0.66, every violation recorded) and checks the
walk as the tests do (every impact admissible and in the cone recomputed from the impulse, the
trailing foot lifting off, the reaction in the cone, every foot on its own tread 2 cm clear of its
ends, the swing foot above the staircase). Prints the plan's CPU time, its per-step median and 90th
percentile CPU time, and the outcome: walks (with the worst margins), refused (the reason), the
walk's first failure, or the time limit.
"""

import argparse
import resource
import signal
import time

import numpy as np

from _common import seeds
from bipedlab import Scenario
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.terrain import Staircase

MU, TREAD, KEY = 0.66, 0.362, ("tzafestas-small", 362)
VIOLATIONS = ("SLIP", "LIFTOFF", "SCUFF", "PENETRATION", "TRIP", "INADMISSIBLE_IMPACT")


def check(r, rises):
    """The first failure of the walk ``r`` on ``rises`` (as tests/test_stair_designs._check_walk checks),
    or None and the worst margins."""
    n = len(rises)
    if r.status.name != "COMPLETED_STEPS" or r.n_steps != n:
        return f"status {r.status.name} after {r.n_steps} steps", None
    heights = np.cumsum(rises)
    for j, i in enumerate(r.impacts[:n]):
        if abs(i.foot[1] - heights[j]) > 1e-9:
            return f"step {j} lands off its stair", None
    bad = [e for e in r.events if e.kind.name in VIOLATIONS]
    if bad:
        return f"{bad[0].kind.name} in step {bad[0].step}", None
    imp = np.array([i.impulse for i in r.impacts])
    cone = np.minimum(imp[:, 0] + MU * imp[:, 1], -imp[:, 0] + MU * imp[:, 1])
    lift = np.array([i.trailing_foot_velocity[1] for i in r.impacts])
    if not (np.all(imp[:, 1] > 0) and np.all(cone > 0) and np.all(lift > 0)
            and all(i.admissible for i in r.impacts)):  # fmt: skip
        return "an impact outside the cone or not lifting off", None
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    if not (np.all(fn[ok] > 0) and np.all(np.abs(ft[ok]) < MU * fn[ok])):
        return "the reaction leaves the cone", None
    edges = 0.2 + TREAD * np.arange(n)
    x = np.array([i.foot[0] for i in r.impacts[:n]])
    if not (np.all(x > edges + 0.02) and np.all(x < edges + TREAD - 0.02)):
        return "a foot within 2 cm of its tread's end", None
    stairs = Staircase(rises=tuple(rises), tread=TREAD, start=0.2)
    gap = min((r.foot[k] + r.model.swing_foot(r.theta[k], int(r.stance[k])))[1]
              - stairs.height((r.foot[k] + r.model.swing_foot(r.theta[k], int(r.stance[k])))[0])
              for k in range(0, len(r.t), 5) if r.step[k] < n)  # fmt: skip
    if gap < -1e-6:
        return f"the swing foot {gap * 1000:.2f} mm below the staircase", None
    w = r.total_mass * r.gravity
    return None, dict(cone=float(cone.min()), lift=float(lift.min()),
                      friction=float(np.min(MU * fn[ok] - np.abs(ft[ok])) / w),
                      normal=float(np.min(fn[ok]) / w))


class _Limit(Exception):
    pass


def _alarm(*_):
    raise _Limit


def run(rises, limit):
    """Plan (CPU-limited) and walk ``rises``: one line of text."""
    MS._mixed_plan.cache_clear()
    s = Scenario(model="tzafestas-small", terrain="stairs", stair_height=list(rises), steps=len(rises))
    c0 = time.process_time()
    signal.signal(signal.SIGVTALRM, _alarm)
    signal.setitimer(signal.ITIMER_VIRTUAL, limit)
    try:
        s.gait_plan(cache=False)
    except _Limit:
        return f"TIMEOUT after {limit:.0f} s CPU (reached step {len(MS.PLAN_STEP_CPU)})"
    except ValueError as e:
        return f"REFUSED ({time.process_time() - c0:.1f} s CPU): {e}"
    finally:
        signal.setitimer(signal.ITIMER_VIRTUAL, 0)
    plan = time.process_time() - c0
    cpu = 1e3 * np.array(MS.PLAN_STEP_CPU)
    head = (f"plan {plan:.1f} s CPU, per step median {np.median(cpu):.0f} ms, "
            f"p90 {np.percentile(cpu, 90):.0f} ms")  # fmt: skip
    why, m = check(s.run(contact="record"), rises)
    if why:
        return f"WALK FAILS ({head}): {why}"
    return (f"WALKS ({head}); cone {m['cone']:.3f} N s, lift-off {m['lift']:.4f} m/s, friction "
            f"{m['friction']:.4f}, normal {m['normal']:.3f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sign", type=int, default=-1)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--step", type=float, default=None)
    ap.add_argument("--flight", type=int, default=4, help="--sign 0: the longest flight; 0: one random walk")
    ap.add_argument("--deepest", type=float, default=None, help="RANDOM_DESCENT_DEEPEST for the run (m)")
    ap.add_argument("--mixed", default=None, help="MIXED_REGION for the run: down lo,hi,up lo,hi (m)")
    ap.add_argument("--timeout", type=float, default=300.0, help="CPU seconds a plan may take")
    ap.add_argument("--rises", default=None, help="one staircase, comma-separated (--rises=-0.02,...)")
    a = ap.parse_args()
    if a.deepest is not None:
        MS.RANDOM_DESCENT_DEEPEST[KEY] = a.deepest
    if a.mixed:
        v = [float(x) for x in a.mixed.split(",")]
        MS.MIXED_REGION[KEY] = ((v[0], v[1]), (v[2], v[3]))
    if a.rises:
        todo = [("given", tuple(float(x) for x in a.rises.split(",")))]
    else:
        todo = [(seed, MS.random_staircase(KEY[0], TREAD, a.steps, seed=seed, sign=a.sign, step=a.step,
                                           flight=a.flight or None)) for seed in seeds(a.seeds)]  # fmt: skip
    for seed, rises in todo:
        t0 = resource.getrusage(resource.RUSAGE_SELF).ru_utime
        line = run(rises, a.timeout)
        spent = resource.getrusage(resource.RUSAGE_SELF).ru_utime - t0
        print(f"seed {seed}: {line} [{spent:.0f} s]", flush=True)
        if line.startswith(("REFUSED", "WALK FAILS", "TIMEOUT")):
            print("   rises:", ", ".join(f"{r:g}" for r in rises), flush=True)


if __name__ == "__main__":
    main()
