"""Seeded 50-step flights of both signs drawn in a given region, planned with the memo and walked (D104).

    python benchmarks/mixed_region.py --region=-0.045,-0.01,0.05,0.11 [--seeds 0-9] [--steps 50]
           [--out rows.jsonl]

Each staircase is ``random_staircase(..., sign=0, region=...)`` (tzafestas-small, tread 0.362 m), planned
cold by ``mixed_staircase.mixed_staircase_gait`` (the planner's own retry budget, D97's memo on), and an
accepted plan is walked (computed torque on the exact model, mu = 0.66, every contact event recorded) and
checked on the trajectory by tests/test_stair_designs._check_walk, as tests/test_mixed_cross.py's slow
tests do. Printed per seed: accepted (walks, with the worst margins) or refused (the step named), the plan's
CPU seconds, the retries' new simulated steps against the budget and the steps recalled from the memo.
"""

import argparse
import json
import os
import re
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from bipedlab.gaits import _mixed_budget as MB  # noqa: E402
from bipedlab.gaits import _mixed_climbs as MC  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.planning import PlanRefused  # noqa: E402
from test_mixed_cross import _walk  # noqa: E402
from test_stair_designs import SMALL, TREAD, _check_walk  # noqa: E402


def seeds(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def one(rises):
    """Plan ``rises`` cold and walk an accepted plan: a row."""
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    cpu = time.process_time()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)
        outcome, words = "accepted", ""
    except PlanRefused as e:
        plan, words = None, str(e)
        m = re.search(r"step (\d+)", words)
        outcome = f"refused at step {m.group(1) if m else '?'}" + (" (budget)" if "budget" in words else "")
    cpu = time.process_time() - cpu
    b = MB.LAST[0]
    row = dict(outcome=outcome, cpu_s=round(cpu, 1), new_retry=b.spent, limit=b.limit, sims=dict(b.by),
               recalled=sum(b.repeats.values()), refusal=words)
    if plan is not None:
        try:
            m = _check_walk(_walk(plan, rises), rises)
            row.update(walk="clean", margins={k: round(float(v), 4) for k, v in m.items()})
        except AssertionError as e:
            row.update(walk=f"FAILS: {str(e)[:200]}")
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--region", required=True, help="down lo,hi,up lo,hi (m): --region=...")
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    v = [float(x) for x in a.region.split(",")]
    region = ((v[0], v[1]), (v[2], v[3]))
    for seed in seeds(a.seeds):
        rises = MS.random_staircase(SMALL.name, TREAD, a.steps, seed=seed, sign=0, region=region)
        row = dict(region=region, steps=a.steps, seed=seed, **one(rises))
        print(f"{a.region} n={a.steps} seed {seed}: {row['outcome']} {row.get('walk', '')}"
              f" cpu {row['cpu_s']} s new {row['new_retry']}/{row['limit']} recalled {row['recalled']}"
              f" sims {row['sims']}"
              f" {row.get('margins', '')} {row['refusal'][:160]}", flush=True)
        if a.out:
            with open(a.out, "a") as f:
                f.write(json.dumps({**row, "rises": list(rises)}) + "\n")


if __name__ == "__main__":
    main()
