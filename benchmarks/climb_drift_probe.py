"""Which candidates of one refused climb land clean from the states the plan's searches gave it (D165).

    python benchmarks/climb_drift_probe.py --lowest 0.01 --highest 0.15 --seed 8 --step 4
           [--steps 50] [--retry-budget 30000] [--starts 30] [--next]

Plans ``random_staircase("tzafestas-human", 0.533, steps, seed=..., sign=1, lowest=..., highest=...)`` cold
(the planner's own retry budget unless ``--retry-budget``: for learning what a refusal needs, never a
measured region's) with ``mixed_staircase._step_candidates`` wrapped to record every distinct start state
of step ``--step`` (onto ``rises[step]``) that the searches reached, with the tables the plan built there
(printed: where the stance foot stands on its tread, its stride to the foothold, the stance leg's rate).
Then, from at most ``--starts`` of them, one step is simulated as the plan's search simulates it (its
computed-torque controller, mu, terrain and ``_clean_margin``) for each family of candidates:

* ``own``: the tables the plan's search built there (the design re-anchored, the periodic step);
* ``paced``: the paced tier's grid (``_mixed_climbs.paced_climbs``) at one tread (+ the design's reach);
* ``paced@half``, ``paced@stride``: the same grid with the touchdown posture at the stride that makes up half
  of, or all of, the stance foot's shortfall from its foothold (the placing the climbs lack after a drift);
* ``high``: the high riser's climbs (``_mixed_climbs.high_riser_climbs``, D142) at the stride.

Printed per family: built, clean, why the others are not (``climb_refusals.why``), and the clean ones' landing
off the foothold (cm). With ``--next``, from each clean landing of each family, the step after it from the
plan's own candidates there (``_step_candidates``) and the paced grid: how many of those landings leave a
clean next step. CPU seconds indicative; counts deterministic.
"""

import argparse
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
sys.path.insert(0, os.path.dirname(__file__))

from _common import StepRecorder, one_step, plan_cold, start_key  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import _mixed_climbs as MC  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from climb_refusals import why  # noqa: E402

NAME, TREAD = "tzafestas-human", 0.533


class Recorder(StepRecorder):
    """Step j's start states, as the search builds its candidates (:class:`_common.StepRecorder`)."""

    def __init__(self, j):
        super().__init__()
        self.j, self.starts = j, {}

    def keep(self, k, out, designs):
        if k == self.j:
            kept = (out[0], out[1], out[2], dict(designs[k]), list(designs))
            self.starts.setdefault(start_key(out[0]), kept)


def families(model, rises, tread, j, nxt, tables, ctx, design):
    """The candidate families of step j from ``nxt`` (see the module's docstring): name -> tables."""
    from bipedlab.gaits.stair_designs import model_options

    th, dth = ctx[0], ctx[1]
    short = (j + 1) * tread - float(nxt.foot[0])  # the stride to the foothold
    out = {"own": list(tables), "paced": MC.paced_climbs(model, rises[j], tread, design, th, dth)}
    for label, stride in (("paced@half", tread + 0.5 * (short - tread)), ("paced@stride", short)):
        opts = {**model_options(model.name), **design}
        opts["reach"] = 0.0
        out[label] = MC._paced(model, rises[j], stride, opts, th, dth)
    try:
        out["high"] = MC.high_riser_climbs(model, rises[j], tread, design, th, dth, short)
    except MS._FAILURES:
        out["high"] = []
    return out, short


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lowest", type=float, required=True)
    ap.add_argument("--highest", type=float, required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--step", type=int, required=True, help="the refused step j (onto rises[j])")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--starts", type=int, default=30)
    ap.add_argument("--next", action="store_true", help="from each clean landing, the step after it")
    a = ap.parse_args()
    model = models.get(NAME)
    rises = MS.random_staircase(NAME, TREAD, a.steps, seed=a.seed, sign=1, lowest=a.lowest, highest=a.highest)
    j = a.step
    rec = Recorder(j)
    plan, refused, cpu, b = plan_cold(model, rises, TREAD, a.retry_budget, rec)
    print(f"seed {a.seed} {a.lowest:g} ... {a.highest:g}: {'accepted' if refused is None else 'refused'} "
          f"({cpu:.1f} s, {b.spent} new); step {j} {rises[j - 1]:.3f} -> {rises[j]:.3f} m (next "
          f"{rises[j + 1] if j + 1 < len(rises) else None}): {len(rec.starts)} distinct starts", flush=True)
    outputs = rec.first.outputs
    totals = collections.defaultdict(collections.Counter)
    starts_clean = collections.Counter()
    nexts = collections.Counter()
    shorts, rates, arrivals, on_tread = [], [], [], []
    for nxt, tables, ctx, design, designs in list(rec.starts.values())[: a.starts]:
        try:
            fam, short = families(model, rises, TREAD, j, nxt, tables, ctx, design)
        except MS._FAILURES as e:
            print("  families failed:", e)
            continue
        shorts.append(short)
        rates.append(float(nxt.dtheta[0]))  # the new stance leg's rate after the impact (D98's predictor)
        arrivals.append(float(ctx[2]))  # and just before it
        on_tread.append(float(nxt.foot[0]) - (0.2 + (j - 1) * TREAD))  # the stance foot from its riser (m)
        for name, tabs in fam.items():
            any_clean = False
            for table in tabs:
                r, m = one_step(model, rises, TREAD, outputs, table, nxt, j + 1)
                totals[name]["built"] += 1
                if r is None:
                    totals[name]["failed"] += 1
                    continue
                if m is None:
                    totals[name][why(r, rises, TREAD, j + 1) or "grace/margin"] += 1
                    continue
                any_clean = True
                totals[name]["clean"] += 1
                totals[name + " miss(cm)"][round(100 * (float(r.impacts[0].foot[0]) - (j + 1) * TREAD))] += 1
                if a.next and j + 1 < len(rises):
                    try:
                        n2, t2, c2, _, _ = MS._step_candidates(model, rises, TREAD, designs, j + 1, r, nxt)
                        t2 = list(t2) + MC.paced_climbs(model, rises[j + 1], TREAD, designs[j + 1], *c2[:2])
                        ok = any(one_step(model, rises, TREAD, outputs, t, n2, j + 2)[1] is not None
                                 for t in t2)  # fmt: skip
                    except MS._FAILURES:
                        ok = False
                    nexts[(name, ok)] += 1
            starts_clean[name] += any_clean
    n = min(len(rec.starts), a.starts)
    print(f"  {n} starts, stride to the foothold {min(shorts, default=0):.3f} ... "
          f"{max(shorts, default=0):.3f} m; the stance foot {min(on_tread, default=0):.3f} ... "
          f"{max(on_tread, default=0):.3f} m past its riser (its foothold {TREAD - 0.2:.3f}); stance rate "
          f"{min(rates, default=0):.2f} ... {max(rates, default=0):.2f} rad/s after the impact, "
          f"{min(arrivals, default=0):.2f} ... {max(arrivals, default=0):.2f} before it")
    for name in ("own", "paced", "paced@half", "paced@stride", "high"):
        print(f"  {name}: starts with a clean one {starts_clean[name]}/{n}; "
              f"{dict(totals[name].most_common())}")
        print(f"     clean landings off the foothold (cm): "
              f"{dict(sorted(totals[name + ' miss(cm)'].items()))}")
        if a.next:
            print(f"     the step after from those landings: clean {nexts[(name, True)]}, "
                  f"none {nexts[(name, False)]}")


if __name__ == "__main__":
    main()
