"""What a mixed staircase's plan spends: its searches' simulated steps and CPU, refused or accepted (D89).

    python benchmarks/mixed_budget.py [--only NAME,...] [--budget N|none] [--out rows.jsonl] [--list]

A fixed set of staircases of tzafestas-small at tread 0.362 m, each planned (not walked) by
``mixed_staircase.mixed_staircase_gait``: the refusals measured before the retries' budget (the seed-7
uniform climbs from 0.01 m, a refused 4-stair change of sign of the grid, the grid's refusals of
tests/test_mixed_transitions.py, a refused 50-step flight of both signs) and accepted staircases that
need each retry (junction, transit, deep, paced, stopped; found in the tests of each retry). Printed per
staircase: accepted or refused (and the step named), the simulated steps of each search (the plain one
and each retry's, ``bipedlab.gaits._mixed_budget``), the CPU seconds, and the per-step CPU of the search
that planned (median, p90; ``mixed_staircase.PLAN_STEP_CPU``: each step's cost until first reached,
backtracking included), and under it a line per search run: its steps, its furthest step and the step
its refusal names (``_common.print_reach``, D124: a refusal's words name the plain search's step only).
``--budget none`` plans with no retries' budget (the planner before D89); ``--budget N`` with N simulated
steps; default: the planner's own (``_mixed_budget.limit_for``).
"""

import argparse
import json
import re
import time

import numpy as np

from _common import print_reach, search_reach
from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused

NAME, TREAD = "tzafestas-small", 0.362


def staircases():
    """(name, rises, what it is) of the benchmark: the refusals first, then the retries' accepted ones."""
    rs = MS.random_staircase
    return [
        ("climbs-1cm-seed7", rs(NAME, TREAD, 50, seed=7, sign=1, lowest=0.01),
         "refused until D142 (accepted since, by the jump retry): 50 uniform climbs from 0.01 m, seed 7"),
        ("climbs-1cm-seed8", rs(NAME, TREAD, 50, seed=8, sign=1, lowest=0.01),
         "50 uniform climbs from 0.01 m, seed 8 (refused before D99's jump retry)"),
        ("descents-0.06-seed7", rs(NAME, TREAD, 50, seed=7, deepest=-0.06),
         "refused: 50 uniform descents to -0.06 m, seed 7 (D137: with 30 000 steps too; the 50-stair "
         "refusal timed since D142 planned climbs-1cm-seed7)"),
        ("grid-0.07/-0.07", (0.07, 0.07, -0.07, -0.07), "refused: the grid's change of sign (D83)"),
        ("grid-0.01/-0.07", (0.01, 0.01, -0.07, -0.07), "refused: the grid (test_mixed_transitions)"),
        ("grid-0.04/-0.07", (0.04, 0.04, -0.07, -0.07), "refused: the grid (test_mixed_transitions)"),
        ("grid--0.01/0.11", (-0.01, -0.01, 0.11, 0.11), "refused: the grid, down then up"),
        ("flight-0.11-seed0", rs(NAME, TREAD, 50, seed=0, sign=0, region=((-0.04, -0.01), (0.05, 0.11))),
         "refused: a 50-step flight of both signs with climbs to 0.11 m, seed 0 (D83)"),
        ("flight--0.05-seed2", rs(NAME, TREAD, 50, seed=2, sign=0, region=((-0.05, -0.01), (0.05, 0.10))),
         "refused: a 50-step flight of both signs with descents to -0.05 m, seed 2 (D83)"),
        ("transit-0.09/-0.05", (0.09, 0.09, -0.05, -0.05), "accepted by the transit retry (D83)"),
        ("transit-0.11/-0.06", (0.11, 0.11, -0.06), "accepted by the transit retry (D83)"),
        ("transit--0.01/0.11", (-0.01, -0.01, 0.11), "accepted by the transit retry (D83)"),
        ("deep-3", (-0.02, -0.07, -0.02), "accepted by the deep retry (D81)"),
        ("deep-10-seed8", rs(NAME, TREAD, 10, seed=8, deepest=-0.07), "accepted by the deep retry (D81)"),
        ("deep-walk-seed7", rs(NAME, TREAD, 50, seed=7, step=0.01, deepest=-0.07),
         "accepted by the deep retry: 50-step 1 cm walk to -0.07 m, seed 7 (D81)"),
        ("paced-low-walk", rs(NAME, TREAD, 10, seed=2, sign=1, step=0.01, lowest=0.01),
         "accepted by the paced climbs (D82, tests/test_mixed_climbs.py LOW_WALK)"),
        ("paced-walk-seed2", rs(NAME, TREAD, 50, seed=2, sign=1, step=0.01, lowest=0.01),
         "accepted by the paced climbs: 50-step 1 cm walk from 0.01 m, seed 2 (D82)"),
        ("paced-drawn-seed1", rs(NAME, TREAD, 50, seed=1, sign=1, lowest=0.02),  # drawn so until D142
         "accepted by the paced climbs: 50 uniform climbs from 0.02 m, seed 1 (D82)"),
        ("paced-1cm-seed3", rs(NAME, TREAD, 50, seed=3, sign=1, lowest=0.01),
         "50 uniform climbs from 0.01 m, seed 3 (D82)"),
        ("stopped-walk-seed8", rs(NAME, TREAD, 50, seed=8, sign=1, step=0.01, lowest=0.02),
         "accepted by the stopped design rises (D82's addendum, STOPPED_WALK)"),
    ] + [  # pinned to D90's depth (D125): the default moved to -0.055 m in D122 and drew other staircases
        (f"deep-50-seed{s}", rs(NAME, TREAD, 50, seed=s, deepest=-0.0475), "50 uniform descents to -0.0475 m "
         "(D90's; D81 drew them to -0.045 m: 0, 3, 6 by the deep retry)") for s in (0, 3, 6)] + [
        (f"deep-100-seed{s}", rs(NAME, TREAD, 100, seed=s, deepest=-0.0475),
         "100 uniform descents to -0.0475 m (D90's; -0.045 m in D81)") for s in range(8)] + [
        # D97 (refusefast): the cross tier's turned grid rows (D91), the joint search's quick staircase (D90)
        # and the refusals of the joint retry measured in D90 (to -0.05 and -0.06 m)
        ("turned-0.07/-0.06", (0.07, 0.07, -0.06, -0.06), "accepted by the cross retry (D91)"),
        ("turned-0.02/-0.07", (0.02, 0.02, -0.07, -0.07), "accepted by the cross retry (D91)"),
        ("pair-8-seed5", rs(NAME, TREAD, 8, seed=5, deepest=-0.07),
         "accepted by the joint retry with retry_budget=3000 (D90, tests/test_mixed_pair.py)"),
        ("pair-100-0.05-seed2", rs(NAME, TREAD, 100, seed=2, deepest=-0.05),
         "refused: 100 uniform descents to -0.05 m, seed 2 (D90: the joint retry's budget spent)"),
        ("pair-100-0.05-seed7", rs(NAME, TREAD, 100, seed=7, deepest=-0.05),
         "refused: 100 uniform descents to -0.05 m, seed 7 (D90)"),
        ("pair-walk-0.05-seed7", rs(NAME, TREAD, 50, seed=7, step=0.01, deepest=-0.05),
         "refused: a 50-step 1 cm walk of descents to -0.05 m, seed 7 (D90)"),
        ("pair-50-0.06-seed0", rs(NAME, TREAD, 50, seed=0, deepest=-0.06),
         "refused: 50 uniform descents to -0.06 m, seed 0 (D90)"),
    ]


def plan(model, rises, budget):
    """Plan ``rises`` afresh: (row of the benchmark)."""
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MS.PLAN_STEP_CPU.clear()
    cpu, wall = time.process_time(), time.perf_counter()
    try:
        MS.mixed_staircase_gait(model, rises, TREAD, retry_budget=budget)
        outcome, words = "accepted", ""
    except PlanRefused as e:
        words = str(e)
        m = re.search(r"step (\d+)", words)
        outcome = f"refused at step {m.group(1) if m else '?'}" + (" (budget)" if "budget" in words else "")
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    b = MB.LAST[0]
    steps = np.asarray(MS.PLAN_STEP_CPU) * 1e3
    return dict(n=len(rises), outcome=outcome, sims=dict(b.by), retry_sims=b.spent, limit=b.limit,
                repeats=dict(getattr(b, "repeats", {})),  # D97's memo (none before it)
                cpu_s=round(cpu, 2), wall_s=round(wall, 2),
                step_ms_median=round(float(np.median(steps)), 1) if steps.size else None,
                step_ms_p90=round(float(np.percentile(steps, 90)), 1) if steps.size else None,
                refusal=words, searches=search_reach(b))  # fmt: skip


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help="comma-separated names (--list)")
    ap.add_argument("--budget", default=None, help="the retries' budget (simulated steps), or none")
    ap.add_argument("--out", default=None, help="append one JSON line per staircase here")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--no-memo", action="store_true", help="each search simulates afresh (before D97)")
    a = ap.parse_args(argv)
    cases = staircases()
    if a.list:
        for name, rises, what in cases:
            print(f"{name:20s} {len(rises):3d} stairs  {what}")
        return []
    if a.only:
        want = a.only.split(",")
        unknown = set(want) - {c[0] for c in cases}
        if unknown:
            raise SystemExit(f"--only: no staircase named {', '.join(sorted(unknown))} (--list)")
        cases = [c for c in cases if c[0] in want]
    budget = 10**12 if a.budget == "none" else None if a.budget is None else int(a.budget)
    MB.MEMO = not a.no_memo
    model = models.get(NAME)
    MS.mixed_staircase_gait(model, (0.05, 0.06), TREAD)  # warm: the C core, the first designs' cycles
    rows = []
    print(f"{'staircase':20s} {'n':>3s} {'outcome':26s} {'cpu s':>7s} {'step ms':>13s}  simulated steps")
    for name, rises, _ in cases:
        row = {"name": name, "budget": a.budget or "default", "memo": MB.MEMO, **plan(model, rises, budget)}
        rows.append(row)
        sims = " ".join(f"{k}={v}" for k, v in row["sims"].items())
        step = f"{row['step_ms_median']}/{row['step_ms_p90']}"
        print(f"{name:20s} {row['n']:3d} {row['outcome']:26s} {row['cpu_s']:7.2f} {step:>13s}  {sims} "
              f"(retries {row['retry_sims']}; repeats {sum(row['repeats'].values())}: "
              f"{' '.join(f'{k}={v}' for k, v in row['repeats'].items())})", flush=True)  # fmt: skip
        print_reach(MB.LAST[0], len(rises))
        if a.out:
            with open(a.out, "a") as f:
                f.write(json.dumps({**row, "rises": list(rises)}) + "\n")
    return rows


if __name__ == "__main__":
    main()
