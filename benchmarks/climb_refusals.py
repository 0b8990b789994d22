"""Where a refused staircase of random climbs binds: each step's tries, why they fail, their starts (D152).

    python benchmarks/climb_refusals.py --model tzafestas-human --tread 0.533 --lowest 0.02 --highest 0.15
           --seeds 5 [--steps 50] [--retry-budget 30000] [--around 3]

Plans ``random_staircase(model, tread, steps, seed=..., sign=1, lowest=..., highest=...)`` cold, as
benchmarks/mixed_region.py does (the planner's own retry budget unless ``--retry-budget``: for learning what
a refusal needs, never a measured region's), with the plan's check of a simulated step
(``mixed_staircase._clean_margin``) wrapped to tally, per step, every newly simulated try: clean, or why
not, in the plan's own terms: no touchdown (and the contact event that ended it: a trip on the riser, the
foot scuffing, ...), a touchdown on another stair (behind: it fell back; ahead: it overshot), a contact
event (Chevallereau et al. 2004 eq. (20), (23) for an inadmissible impact; slip), the swing foot too close
to a nose, or the foot off its foothold (short of the riser's margin, past the tread's end). Printed: the
searches of the plan's chain and how far each got (``print_reach``), then for the furthest step any search
reached and ``--around`` steps before it: the tries, the distinct start states, how far each start's
stance foot was short of its foothold (one tread behind the stair's), and the tally. An accepted plan is
walked (computed torque on the exact model, mu = 0.66) and checked on the trajectory by
tests/test_stair_designs._check_walk. Counts are deterministic (recalled simulations are not re-tallied);
the CPU seconds printed are indicative.
"""

import argparse
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from _common import plan_cold, print_reach, print_walk, seeds  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.gaits.stair_designs import corner_clearance  # noqa: E402


def why(r, rises, tread, k):
    """Why step k - 1's simulated try ``r`` is not clean (None where it is), in the plan's terms
    (``_clean_margin``'s checks in its order)."""
    height = sum(rises[:k])
    if not r.impacts:
        kinds = sorted({e.kind.name.lower() for e in r.events if e.kind.name in MS._VIOLATIONS})
        return "no touchdown" + (f" ({'+'.join(kinds)})" if kinds else "")
    y = float(r.impacts[0].foot[1])
    if abs(y - height) > 1e-6:
        return "on a stair behind" if y < height else "on a stair ahead"
    kinds = sorted({e.kind.name.lower() for e in r.events if e.kind.name in MS._VIOLATIONS})
    if kinds:
        return "+".join(kinds)
    deep = min(rises[k - 1], rises[k - 2] if k > 1 else 0.0) < MS.DEEP_BELOW
    if corner_clearance(r, rises, tread) < (MS.DEEP_CORNER_CLEARANCE if deep else MS.CORNER_CLEARANCE):
        return "corner"
    edge = 0.2 + (k - 1) * tread
    x = float(r.impacts[0].foot[0])
    if x <= edge + MS.FOOTHOLD_MARGIN:
        return "short of its foothold"
    if x >= edge + tread - MS.FOOTHOLD_MARGIN:
        return "past its tread"
    return None


class Tally:
    """``_clean_margin`` wrapped: per step k, the outcome of each try and the start states."""

    def __init__(self):
        self.outcomes = collections.defaultdict(collections.Counter)
        self.starts = collections.defaultdict(dict)
        self.inner = MS._clean_margin

    def __call__(self, r, rises, tread, k, w, grace=False):
        m = self.inner(r, rises, tread, k, w, grace)
        reason = "clean" if m is not None else (why(r, rises, tread, k) or "not clean (grace or margin)")
        self.outcomes[k][reason] += 1
        foot = float(r.foot[0][0]) if len(r.foot) else float("nan")
        key = (round(foot, 4), round(float(r.dtheta[0][0]), 3)) if len(r.dtheta) else (round(foot, 4), 0.0)
        self.starts[k][key] = foot
        return m

    def install(self):
        MS._clean_margin = self

    def remove(self):
        MS._clean_margin = self.inner


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="tzafestas-human")
    ap.add_argument("--tread", type=float, default=0.533)
    ap.add_argument("--lowest", type=float, required=True)
    ap.add_argument("--highest", type=float, required=True)
    ap.add_argument("--seeds", default="5")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--around", type=int, default=3, help="steps before the furthest reached to print")
    a = ap.parse_args()
    model = models.get(a.model)
    for seed in seeds(a.seeds):
        rises = MS.random_staircase(model.name, a.tread, a.steps, seed=seed, sign=1, lowest=a.lowest,
                                    highest=a.highest)  # fmt: skip
        tally = Tally()
        plan, refused, cpu, b = plan_cold(model, rises, a.tread, a.retry_budget, tally)
        outcome = "accepted" if refused is None else f"refused: {str(refused)[:160]}"
        print(f"seed {seed} {a.lowest:g} ... {a.highest:g} n={a.steps}: {outcome} cpu "
              f"{cpu:.1f} s new {b.spent}/{b.limit} sims {dict(b.by)}", flush=True)
        print_reach(b, len(rises))
        far = max(tally.outcomes)
        for k in range(max(2, far - a.around), far + 1):
            j = k - 1  # the step onto rises[j]
            short = [k * a.tread - x for x in tally.starts[k].values()]  # foothold's x minus the stance foot
            print(f"  step {j} ({rises[j - 1]:.3f} -> {rises[j]:.3f} m, {rises[j] - rises[j - 1]:+.3f}): "
                  f"{sum(tally.outcomes[k].values())} tries from {len(tally.starts[k])} starts, stride to "
                  f"the foothold {min(short, default=0):.3f} ... {max(short, default=0):.3f} m: "
                  f"{dict(tally.outcomes[k].most_common())}", flush=True)
        if plan is not None:
            print_walk(model, plan, rises, a.tread)


if __name__ == "__main__":
    main()
