"""Where a refused random descent binds: the deep and joint retries' tries per step, from what states (D137).

    python benchmarks/deep_refusals.py --deepest=-0.06 --seeds 7 [--model tzafestas-small] [--tread 0.362]
           [--steps 50] [--retry-budget 30000]

Plans ``random_staircase(model, tread, steps, seed=..., sign=-1, deepest=...)`` cold, as
benchmarks/mixed_region.py does (the planner's own retry budget unless ``--retry-budget``: for learning what
a refusal needs, never a measured region's), with the deep tier (``_mixed_deep.deep_tried``) and the joint
search (``_mixed_pair.pair_tried``) wrapped to count, and prints: each search of the plan's chain and how far
it got (``print_reach``), the new simulated steps at which the deep retry turned joint
(``_mixed_pair.stalled``, D122), then per step where the deep tier ran more than three times or found no
clean draw: how many start states it was called from, the draws tried and clean, the stance rate before
the impact that left each state (the arrival) and the new stance leg's rate just after it (the relabelled
``dtheta_plus[0]``, D98 (deep05)'s predictor of a clean step after a deep stair), and the contact events
of the draws that failed (Chevallereau et al. 2004 eq. (20), (23) for an inadmissible impact); then the
splices of the joint search per step (how many, how many found a pair); last, over every call, the
fraction of the deep tier's draws that were clean, binned by the new stance leg's rate. An accepted plan
is walked (computed torque on the exact model, mu = 0.66) and checked on the trajectory by
tests/test_stair_designs._check_walk. Counts are deterministic; the CPU seconds printed are indicative. Since
D141 (descbrake) a step whose deep tier ran braking (a staircase of descents only, the stair after it deeper
than ``_mixed_deep.BRAKE_BELOW``) is marked; ``--bins`` sets the rates binned at.
"""

import argparse
import collections
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from _common import plan_cold, print_reach, print_walk, seeds  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import _mixed_budget as MB  # noqa: E402
from bipedlab.gaits import _mixed_deep as MD  # noqa: E402
from bipedlab.gaits import _mixed_pair as MP  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402

#: The new stance leg's post-impact rates (rad/s) the clean fractions are binned at (D98: below 7.0 most
#: landings of a deep stair left a clean step, above it few).
BINS = (6.0, 6.5, 7.0, 7.5, 8.0)


def failed(r, rises, k):
    """Why step k - 1's try ``r`` is not clean, in a few words (the plan's own check, ``_clean_margin``)."""
    if r is None:
        return "not simulated"
    bad = sorted({e.kind.name.lower() for e in r.events if e.kind.name in MS._VIOLATIONS})
    if bad:
        return "+".join(bad)
    if not r.impacts or abs(r.impacts[0].foot[1] - sum(rises[:k])) > 1e-6:
        return "not on its stair"
    return "an edge or a tread's end"


class Probe:
    """The wrappers' counts for one plan: the deep tier's per (search, step), the splices', the joins."""

    def __init__(self, bins=BINS):
        self.search, self.bins = None, tuple(bins)
        self.deep = collections.defaultdict(lambda: dict(calls=0, braked=0, tried=0, clean=0,
                                                         why=collections.Counter(),
                                                         arrival=[], rate=[]))
        self.splices = collections.defaultdict(lambda: [0, 0])
        self.by_rate = collections.defaultdict(lambda: [0, 0])
        self.joined = []

    def install(self):
        """Wrap the deep tier, the joint search, the stall test and the search (:meth:`remove` undoes it)."""
        self.saved = (MD.deep_tried, MP.pair_tried, MP.stalled, MS._mixed_search)
        deep_tried, pair_tried, stalled, search = self.saved

        def deep(model, rises, tread, j, th, dth, arrival, try_table, state=None, try_next=None, brake=False):
            out = deep_tried(model, rises, tread, j, th, dth, arrival, try_table, state, try_next, brake)
            d = self.deep[(self.search, j)]
            d["calls"] += 1
            d["braked"] += bool(brake and MD.brakes(rises, j))
            d["tried"] += len(out)
            d["arrival"].append(float(arrival))
            d["rate"].append(float(dth[0]))
            clean = sum(t[2] is not None for t in out)
            d["clean"] += clean
            d["why"].update(failed(t[1], rises, j + 1) for t in out if t[2] is None)
            b = self.by_rate[int(np.searchsorted(self.bins, float(dth[0])))]
            b[0] += len(out)
            b[1] += clean
            return out

        def pair(model, rises, tread, j, state, try_table, try_next, pairs):
            out = pair_tried(model, rises, tread, j, state, try_table, try_next, pairs)
            s = self.splices[(self.search, j)]
            s[0] += 1
            s[1] += len(out)
            return out

        def stall(since, n_stairs):
            out = stalled(since, n_stairs)
            if out and MB.current() is not None:
                self.joined.append(MB.current().spent)
            return out

        def searched(*args, **kw):
            self.search = "pair" if kw.get("pair") else "deep" if kw.get("deep") else "other"
            return search(*args, **kw)

        MD.deep_tried, MP.pair_tried, MP.stalled, MS._mixed_search = deep, pair, stall, searched

    def remove(self):
        MD.deep_tried, MP.pair_tried, MP.stalled, MS._mixed_search = self.saved

    def report(self, rises):
        if self.joined:
            print(f"    the deep retry turned joint at {self.joined[0]} new steps of the budget")
        for (search, j), d in sorted(self.deep.items(), key=lambda x: (x[0][0], x[0][1])):
            if d["clean"] and d["calls"] <= 3:
                continue
            why = ", ".join(f"{w} {n}" for w, n in d["why"].most_common(4))
            braked = f" ({d['braked']} braked, D141)" if d["braked"] else ""
            print(f"    {search} step {j} ({rises[j - 1]:g} -> {rises[j]:g} m): {d['calls']} states{braked}, "
                  f"{d['tried']} draws, {d['clean']} clean; arrival {min(d['arrival']):.2f}-"
                  f"{max(d['arrival']):.2f} rad/s, new stance {min(d['rate']):.2f}-{max(d['rate']):.2f} "
                  f"rad/s; failed: {why}")
        for (search, j), (n, found) in sorted(self.splices.items()):
            print(f"    {search} splice at step {j} ({rises[j]:g} -> {rises[j + 1]:g} m): {n}, {found} pairs")
        edges = ("", *(f"{b:g}" for b in self.bins), "")
        for i in sorted(self.by_rate):
            tried, clean = self.by_rate[i]
            lo, hi = edges[i] or "...", edges[i + 1] or "..."
            print(f"    new stance rate {lo}-{hi} rad/s: {clean} of {tried} deep draws clean")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--tread", type=float, default=0.362)
    ap.add_argument("--deepest", type=float, required=True, help="the deepest descent drawn (m)")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--bins", default=",".join(f"{b:g}" for b in BINS),
                    help="the new stance rates (rad/s, comma-separated) the clean fractions are binned at")
    a = ap.parse_args()
    bins = tuple(float(x) for x in a.bins.split(","))
    if list(bins) != sorted(bins):
        ap.error(f"--bins: the rates must increase, got {a.bins}")
    model = models.get(a.model)
    for seed in seeds(a.seeds):
        rises = MS.random_staircase(model.name, a.tread, a.steps, seed=seed, sign=-1, deepest=a.deepest)
        probe = Probe(bins)
        plan, refused, cpu, b = plan_cold(model, rises, a.tread, a.retry_budget, probe)
        outcome = "accepted" if refused is None else f"refused: {str(refused)[:220]}"
        print(f"{model.name} {a.tread:g} m, to {a.deepest:g} m, n={a.steps} seed {seed}: {outcome}; cpu "
              f"{cpu:.1f} s, new {b.spent}/{b.limit} {dict(b.by)}", flush=True)
        print_reach(b, len(rises))
        probe.report(rises)
        if plan is not None:
            print_walk(model, plan, rises, a.tread)


if __name__ == "__main__":
    main()
