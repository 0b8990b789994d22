"""Seeded 50-step staircases of both signs drawn in a given region, planned with the memo and walked (D104).

    python benchmarks/mixed_region.py --region=-0.045,-0.01,0.05,0.11 [--seeds 0-9] [--steps 50]
           [--out rows.jsonl]
    python benchmarks/mixed_region.py --walk [--deepest -0.05] [--lowest 0.05] [--seeds 0-9] [--steps 50]
    python benchmarks/mixed_region.py --sign=-1 [--step 0.01] [--deepest -0.05] ...  (one sign, D116)
    python benchmarks/mixed_region.py --descents=-0.05 ...  (D115: the same as --sign=-1 --deepest=-0.05)
    python benchmarks/mixed_region.py --model tzafestas-human --tread 0.533 ...  (any of the above)
    python benchmarks/mixed_region.py --family crouched --region=... | --sign=-1 [--step 0.01] --deepest D
           (D175: drawn and planned in the crouched family, its descents the family's, its climbs the table's)

Each staircase is ``random_staircase(..., sign=0, region=...)`` (flights of 1-4 stairs) or, with ``--walk``,
``random_staircase(..., sign=0, flight=None, deepest=..., lowest=...)`` (one random walk of 1 cm over both
signs' ranges; ``--deepest`` / ``--lowest`` default to ``BOTH_SIGNS_DESCENT_DEEPEST`` /
``BOTH_SIGNS_CLIMB_LOWEST``, D109), or with ``--sign=-1`` / ``--sign=1`` ``random_staircase(..., sign=...,
step=..., deepest=..., lowest=...)`` (uniform draws of one sign, or with ``--step`` a random walk; unset,
the planner's own ``RANDOM_*`` constants), for ``--model`` at ``--tread`` (tzafestas-small at 0.362 m unless
given; D116 (humanmix) measured tzafestas-human at 0.533 m), planned cold by
``mixed_staircase.mixed_staircase_gait`` (the planner's own retry budget, D97's memo on), and an accepted
plan is walked (computed torque on the exact model, mu = 0.66, every contact event recorded) and checked on
the trajectory by tests/test_stair_designs._check_walk (tests/stair_checks.walk_plan), as
tests/test_mixed_cross.py's slow tests do. Printed per seed: accepted (walks, with the worst margins) or
refused (the step named), the plan's CPU seconds, the retries' new simulated steps against the budget and
the steps recalled from the memo, and each search run (D120: its name, its reach, the step it was refused
at), since the refusal's words name only the plain search's step, and an accepted plan's digest (D165: the
first 16 hex digits of the SHA-256 of its tables and initial state, as benchmarks/plan_bits.py digests them),
to tell a plan unchanged by a change from a new one.
"""

import argparse
import json
import os
import re
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from _common import print_reach, seeds  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import _mixed_budget as MB  # noqa: E402
from bipedlab.gaits import _mixed_climbs as MC  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.planning import PlanRefused  # noqa: E402
from stair_checks import walk_plan  # noqa: E402
from test_stair_designs import _check_walk  # noqa: E402


def _digest(*arrays):
    """SHA-256 of the arrays' dtypes, shapes and bytes (as benchmarks/plan_bits.py digests the tables)."""
    import hashlib

    import numpy as np

    h = hashlib.sha256()
    for a in arrays:
        a = np.asarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def searches(b):
    """Each search the plan ran, in order (``Budget.searches``): "name@reach[/x refused at step k][+its new
    steps]" (the new steps where the record has them, D120's planner), and the
    skipped ones: a refusal's words name the plain search's step only, so how far each retry got (D120)."""
    out = []
    for i, e in enumerate(b.searches):
        r = e["refusal"]
        m = re.search(r"step (\d+)", str(r)) if r is not None else None
        # its new steps: the budget drawn until the next search began (D120's record; the plain search: 0)
        new = "" if "drawn" not in e else (
            (b.searches[i + 1]["drawn"] if i + 1 < len(b.searches) else b.spent) - e["drawn"])
        out.append(f"{e['search']}@{e['reach']}" + (f"/x{m.group(1)}" if m else "")
                   + (f"+{new}" if new else ""))
    return out + [f"skipped {s}" for s in b.skipped]


def one(rises, retry_budget=None, model=None, tread=0.362, family=None):
    """Plan ``rises`` cold for ``model`` (None: tzafestas-small) at ``tread`` (m; the retries' budget
    ``retry_budget`` simulated steps, None: the planner's own; ``family`` the plan's descent family, D175)
    and walk an accepted plan: a row."""
    model = models.get("tzafestas-small") if model is None else model
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    cpu = time.process_time()
    try:
        plan = MS.mixed_staircase_gait(model, rises, tread, retry_budget=retry_budget, family=family)
        outcome, words = "accepted", ""
    except PlanRefused as e:
        plan, words = None, str(e)
        m = re.search(r"step (\d+)", words)
        outcome = f"refused at step {m.group(1) if m else '?'}" + (" (budget)" if "budget" in words else "")
    cpu = time.process_time() - cpu
    b = MB.LAST[0]
    row = dict(outcome=outcome, cpu_s=round(cpu, 1), new_retry=b.spent, limit=b.limit, sims=dict(b.by),
               recalled=sum(b.repeats.values()), refusal=words, searches=searches(b))
    if plan is not None:  # D165: the plan's tables' digest, to tell a plan unchanged from a new one
        row.update(digest=_digest(*(a for t in plan.reference.tables for a in (t.knots, t.coefficients)),
                                  plan.theta0, plan.dtheta0)[:16])
        try:
            m = _check_walk(walk_plan(model, plan, rises, tread), rises, tread=tread, model=model)
            row.update(walk="clean", margins={k: round(float(v), 4) for k, v in m.items()})
        except AssertionError as e:
            row.update(walk=f"FAILS: {str(e)[:200]}")
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--region", default=None, help="down lo,hi,up lo,hi (m): flights in it (--region=...)")
    ap.add_argument("--walk", action="store_true", help="one random walk of both signs (flight=None)")
    ap.add_argument("--sign", type=int, choices=(-1, 1), default=None,
                    help="rises of one sign (--sign=-1: descents), uniform or with --step a random walk")
    ap.add_argument("--step", type=float, default=None, help="with --sign: a random walk of this step (m)")
    ap.add_argument("--descents", type=float, default=None,
                    help="uniform random descents down to this rise (m; D115): --sign=-1 --deepest=D")
    ap.add_argument("--deepest", type=float, default=None,
                    help="with --walk or --sign: the deepest descent (m)")
    ap.add_argument("--lowest", type=float, default=None, help="with --walk or --sign: the lowest climb (m)")
    ap.add_argument("--highest", type=float, default=None,
                    help="with --walk or --sign: the highest climb (m)")
    ap.add_argument("--model", default="tzafestas-small", help="the biped (a catalogue name)")
    ap.add_argument("--tread", type=float, default=0.362, help="the staircase's tread (m)")
    ap.add_argument("--family", default=None, choices=MS.FAMILIES,
                    help="draw and plan in this descent family (D175): with --region (flights) or --sign=-1")
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--out", default=None)
    ap.add_argument("--reach", action="store_true",
                    help="under each seed, a line per search: its steps, its furthest step, the step "
                         "its refusal names (D124)")
    ap.add_argument("--retry-budget", type=int, default=None,
                    help="the retries' budget (simulated steps) instead of the planner's own: for learning "
                         "what a refusal needs, never a measured region's")
    ap.add_argument("--tiers", action="store_true",
                    help="a probe (D143): the wide tier and the deep retry keyed at this (model, tread) "
                         "too (WIDE_TIER, DEEP_TIER; for tzafestas-small JOIN_TIER too), as at 0.362 / 0.533 "
                         "m, or between two rows over their span (D157: (model, lower, upper mm), "
                         "mixed_staircase.tier_keyed): what turning them on there would plan, never a "
                         "measured region's")
    ap.add_argument("--span", default=None,
                    help="lo,hi (m): a probe (D154): key this range for --sign's kind in VERIFIED_SPANS "
                         "at the pair of tabulated treads around --tread, in this process, and draw by "
                         "default: what keying it would draw there")
    a = ap.parse_args()
    if a.tiers:  # D143: in this process only; the planner keys them at 0.362 / 0.533 m
        from bipedlab.gaits import _mixed_deep, _mixed_pair
        from bipedlab.gaits import stair_designs as SD

        tier = (models.get(a.model).name, int(round(a.tread * 1000)))
        pair = SD.tread_neighbours(tier[0], a.tread, -1)  # D157: between two rows, the span's entry
        if pair is not None and not SD.tabulated(tier[0], a.tread, -1):
            tier = (tier[0], *(int(round(t * 1000)) for t in pair))
        for keyed in (MS.WIDE_TIER, _mixed_deep.DEEP_TIER):
            keyed.add(tier)
        if tier[0] == "tzafestas-small":  # the deep retry's splice where it stalls (D122): the small's only
            _mixed_pair.JOIN_TIER.add(tier)
    if a.descents is not None:  # D115's spelling of uniform descents to a depth
        if a.sign is not None or a.deepest is not None:
            ap.error("--descents=D is --sign=-1 --deepest=D: give one spelling")
        a.sign, a.deepest = -1, a.descents
    if a.walk + (a.region is not None) + (a.sign is not None) != 1:
        ap.error("give one of --region (flights), --walk (one random walk of both signs) or --sign")
    model = models.get(a.model)
    key = (model.name, int(round(a.tread * 1000)))
    if a.span is not None:  # D154: in this process only, the candidate span entry
        if a.sign is None:
            ap.error("--span keys one sign's kind: give --sign")
        from bipedlab.gaits import stair_designs as SD

        pair = SD.tread_neighbours(model.name, a.tread, a.sign)
        if pair is None:
            ap.error(f"--tread {a.tread} is not between two tabulated treads going {a.sign:+d}")
        entry = MS.VERIFIED_SPANS.setdefault((model.name, *(int(round(t * 1000)) for t in pair)), {})
        entry[MS._draw_kind(a.sign, a.step, 4)] = tuple(float(x) for x in a.span.split(","))
    if a.walk:
        deepest = MS.BOTH_SIGNS_DESCENT_DEEPEST.get(key) if a.deepest is None else a.deepest
        lowest = MS.BOTH_SIGNS_CLIMB_LOWEST.get(key) if a.lowest is None else a.lowest
        region = dict(deepest=deepest, lowest=lowest, highest=a.highest)
        if "walk of both signs" not in MS.VERIFIED_DRAWS.get(key, ()):  # D143: no verified default here
            (dlo, _), (ulo, uhi) = (MS._drawn_range(model.name, a.tread, s, deepest, lowest, a.highest)
                                    for s in (-1, 1))  # the table's range, as drawn before D143
            region.update(deepest=dlo, lowest=ulo, highest=uhi)
        label = f"walk {deepest}/{lowest}/{a.highest}"
    elif a.sign is not None:
        region = dict(sign=a.sign, step=a.step, deepest=a.deepest, lowest=a.lowest, highest=a.highest)
        lo, hi = MS._drawn_range(model.name, a.tread, a.sign, a.deepest, a.lowest, a.highest)
        if a.sign < 0 and a.step is not None and a.deepest is None:  # the random walks' own depth
            lo, hi = MS._drawn_range(model.name, a.tread, -1, MS.RANDOM_WALK_DESCENT_DEEPEST.get(key))
        label = f"sign {a.sign:+d} {lo:g} ... {hi:g}" + (f" walk {a.step:g}" if a.step else "")
        kind = MS._draw_kind(a.sign, a.step, 4)
        span = MS._span(model.name, a.tread, kind)  # D154: between two rows, the span's default
        if span is not None and a.deepest is None and a.lowest is None and a.highest is None:
            lo, hi = max(lo, span[1][0]), min(hi, span[1][1])
            label = f"sign {a.sign:+d} {lo:g} ... {hi:g} (span)" + (f" walk {a.step:g}" if a.step else "")
        elif kind not in MS.VERIFIED_DRAWS.get(key, ()):  # D143: unverified here,
            region.update(deepest=lo) if a.sign < 0 else region.update(lowest=lo, highest=hi)  # given
    else:
        v = [float(x) for x in a.region.split(",")]
        region, label = ((v[0], v[1]), (v[2], v[3])), a.region
    fam = {} if a.family is None else {"family": a.family}
    if a.family is not None and (a.walk or a.sign == 1):
        ap.error("--family draws --region's flights or --sign=-1's descents")
    if a.family is not None and a.sign is not None:  # the family's own draw (its range, not the table's)
        region = dict(sign=-1, step=a.step, deepest=a.deepest)
        label = f"{a.family} sign -1 to {a.deepest}" + (f" walk {a.step:g}" if a.step else "")
    for seed in seeds(a.seeds):
        if a.walk:
            rises = MS.random_staircase(model.name, a.tread, a.steps, seed=seed, sign=0, flight=None,
                                        **region)
        elif a.sign is not None:
            rises = MS.random_staircase(model.name, a.tread, a.steps, seed=seed, **region, **fam)
        else:
            rises = MS.random_staircase(model.name, a.tread, a.steps, seed=seed, sign=0, region=region, **fam)
        changes = sum(1 for x, y in zip(rises, rises[1:], strict=False) if (x > 0) != (y > 0))
        row = dict(model=model.name, tread=a.tread, region=region, steps=a.steps, seed=seed, changes=changes,
                   deepest_drawn=min(rises),
                   lowest_climb=min([r for r in rises if r > 0], default=None),
                   family=a.family, **one(rises, a.retry_budget, model, a.tread, a.family))
        print(f"{label} n={a.steps} seed {seed} ({changes} changes, {min(rises):g} ... {max(rises):g}):"
              f" {row['outcome']} {row.get('walk', '')}"
              f" cpu {row['cpu_s']} s new {row['new_retry']}/{row['limit']} recalled {row['recalled']}"
              f" sims {row['sims']} searches {' '.join(row['searches'])}"
              f" {row.get('margins', '')} {row.get('digest', '')} {row['refusal'][:160]}", flush=True)
        if a.reach:  # how far each search got (a refusal's words name the plain search's step only)
            print_reach(MB.LAST[0], len(rises))
        if a.out:
            with open(a.out, "a") as f:
                f.write(json.dumps({**row, "rises": list(rises)}) + "\n")


if __name__ == "__main__":
    main()
