"""Where a mixed plan's deep and joint retries spend their simulated steps (D98 (deep05)).

    python benchmarks/mixed_joint.py N SEED DEEPEST [--budget N|none] [--alone PER_STAIR] [--step S]

Plans ``random_staircase("tzafestas-small", 0.362, N, seed=SEED, deepest=DEEPEST)`` (``--step``: a random
walk of that step) and prints each search of the plan's chain (plain, deep retry, cross, joint retry) as it
ends: planned or refused, the step its refusal names, its CPU seconds; then every splice of the joint
search (``bipedlab.gaits._mixed_pair.pair_tried``: the step, its three rises, how many of step k - 1's draws
were clean and their stance rates before the impact, how many of step k's candidates it simulated, the
pairs found, what it cost); then the budget's count by search (``bipedlab.gaits._mixed_budget``), the CPU
and the per-step CPU (median, p90) of the last search. ``--budget``: the retries' budget (default the
planner's, ``none``: unlimited). ``--alone PER_STAIR``: only the joint search
(``_mixed_search(..., deep=True, pair=True)``, as D90 measured it), its own bound (``DEEP_BUDGET``, 150
simulated steps a stair) replaced by PER_STAIR for this run, and the simulated steps by step index (the
twelve costliest).

Measured with it (D98): the uniform -0.05 m staircases the deep retry refuses spend the whole default
budget in the deep retry, so the joint retry never runs; unlimited, the joint search's own bound stops it.
"""

import argparse
import json
import time
from collections import Counter

import numpy as np

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_deep as MD
from bipedlab.gaits import _mixed_pair as MP
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused

NAME, TREAD = "tzafestas-small", 0.362


def _logged_splices(log):
    """``pair_tried`` wrapped: each splice appended to ``log`` (and printed) as it ends."""
    tried = MP.pair_tried

    def pair_tried(model, rises, tread, j, state, try_table, try_next, pairs):
        b = MB.current()
        s0 = b.spent if b is not None else 0
        rates, nexts = [], [0]

        def table(t):
            out = try_table(t)
            if out[2] is not None:
                rates.append(float(out[1].impacts[0].dtheta_minus[0]))
            return out

        def following(t, s):
            nexts[0] += 1
            return try_next(t, s)

        out = tried(model, rises, tread, j, state, table, following, pairs)
        e = dict(step=j, rises=[rises[j - 1], rises[j], rises[j + 1]], clean=len(rates),
                 rates=sorted(round(x, 2) for x in rates)[:8], next_simulated=nexts[0], pairs=len(out),
                 cost=(b.spent - s0) if b is not None else None)  # fmt: skip
        log.append(e)
        print("splice", json.dumps(e), flush=True)
        return out

    return pair_tried


def _recorded_searches(searched):
    """``_mixed_search`` wrapped: each search's flags, outcome and CPU appended to ``searched``."""
    search = MS._mixed_search

    def recorded(*args, **kw):
        names = ("junction", "paced", "posed", "deep", "stop", "cross", "pair")
        flags = {k: kw[k] for k in names if kw.get(k)}
        t = time.process_time()
        try:
            out = search(*args, **kw)
        except PlanRefused as e:
            words = str(e)
            step = words.split(": step ", 1)[1].split(" ", 1)[0] if ": step " in words else "?"
            searched.append(dict(flags=flags, outcome=f"refused at step {step}",
                                 cpu_s=round(time.process_time() - t, 1)))  # fmt: skip
            print("search", json.dumps(searched[-1]), flush=True)
            raise
        searched.append(dict(flags=flags, outcome="planned", cpu_s=round(time.process_time() - t, 1)))
        print("search", json.dumps(searched[-1]), flush=True)
        return out

    return recorded


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int)
    ap.add_argument("seed", type=int)
    ap.add_argument("deepest", type=float)
    ap.add_argument("--budget", default=None, help="the retries' budget (simulated steps), or none")
    ap.add_argument("--alone", type=int, default=None, help="the joint search alone, this bound a stair")
    ap.add_argument("--step", type=float, default=None, help="a random walk of this step (m)")
    a = ap.parse_args(argv)
    model = models.get(NAME)
    rises = MS.random_staircase(NAME, TREAD, a.n, seed=a.seed, deepest=a.deepest, step=a.step)
    splices, searched = [], []
    MP.pair_tried = _logged_splices(splices)
    MS._mixed_search = _recorded_searches(searched)
    MS._mixed_plan.cache_clear()
    by_step = Counter()
    cpu = time.process_time()
    if a.alone is not None:
        MD.DEEP_BUDGET = a.alone  # this run's bound on the joint search (read when it starts)
        draw = MB.draw

        def counted(n=1, step=None):
            by_step[step] += n
            return draw(n, step)

        MB.draw = counted
        with MB.budgeted(None) as b:
            try:
                MS._mixed_search(model, rises, TREAD, False, deep=True, pair=True)
                outcome = "planned"
            except PlanRefused as e:
                outcome = f"refused: {e}"
    else:
        budget = 10**12 if a.budget == "none" else None if a.budget is None else int(a.budget)
        try:
            MS.mixed_staircase_gait(model, rises, TREAD, retry_budget=budget)
            outcome = "planned"
        except PlanRefused as e:
            outcome = f"refused: {e}"
        b = MB.LAST[0]
    steps = np.asarray(MS.PLAN_STEP_CPU) * 1e3
    costliest = sorted(((k, v) for k, v in by_step.items() if k != a.n), key=lambda kv: -kv[1])[:12]
    row = dict(n=a.n, seed=a.seed, deepest=a.deepest, step=a.step, outcome=outcome[:300], by=b.by,
               retry_spent=b.spent, limit=b.limit, cpu_s=round(time.process_time() - cpu, 1),
               step_ms_median=round(float(np.median(steps)), 1) if steps.size else None,
               step_ms_p90=round(float(np.percentile(steps, 90)), 1) if steps.size else None,
               splices=len(splices), splice_cost=sum(e["cost"] or 0 for e in splices),
               splices_paired=sum(e["pairs"] > 0 for e in splices),
               costliest_steps=costliest)
    print("result", json.dumps(row), flush=True)  # fmt: skip
    return row


if __name__ == "__main__":
    main()
