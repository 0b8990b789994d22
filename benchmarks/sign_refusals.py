"""Where a refused flight of both signs binds: each search's simulations per step, from what states (D144).

    python benchmarks/sign_refusals.py --region=-0.05,-0.01,0.04,0.11 --steps 100 --seeds 0 [--near 55,90]
           [--model tzafestas-small] [--tread 0.362] [--retry-budget 30000] [--paths]

Plans ``random_staircase(model, tread, steps, seed=..., sign=0, region=...)`` cold, as
benchmarks/mixed_region.py does (the planner's own retry budget unless ``--retry-budget``: for learning what
a refusal needs, never a measured region's), with the plan's check of a simulated step
(``mixed_staircase._clean_margin``) and the transit retry's tiers (``_mixed_transit.posed_steps``,
``family_steps``, ``high_steps``, ``searched_steps``) wrapped to count, and prints each search of the
plan's chain and how far it got (``print_reach``), then, for the steps within ``--span`` of ``--near``
(default: the step the plain search's refusal names), per search: the new simulations of the step, how many
start states they came from (the stance rate each starts at), how many were clean, the clean ones' landing
rates (the stance rate just before the impact that ends them: what the next step starts from) and why the
others were not (the contact events, Chevallereau et al. 2004 eq. (13), (20); off the stair; an edge or a
tread's end), and the candidates each tier of the transit retry built there. A recalled simulation (the
plan's memo, D97) is not counted again. An accepted plan is walked (computed torque on the exact model,
mu = 0.66) and checked on the trajectory by tests/test_stair_designs._check_walk. Counts are deterministic;
the CPU seconds printed are indicative.

``--paths`` (D151 (humanflight)): at each climb -> descent step reported, also where the swing foot of
each simulation passes the stance tread (:func:`nose_path`): the first contact violation's phase of the
swing and place (over the riser behind, over the tread, past the nose), and the foot's least clearance over
the tread and over its nose corner, against the plan's corner clearance (``mixed_staircase``'s
``CORNER_CLEARANCE``).
"""

import argparse
import collections
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from _common import plan_cold, print_reach, print_walk, seeds  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import _mixed_budget as MB  # noqa: E402
from bipedlab.gaits import _mixed_transit as MT  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402


def failed(r, rises, k):
    """Why step k - 1's simulation ``r`` is not clean, in a few words (the plan's own check)."""
    bad = sorted({e.kind.name.lower() for e in r.events if e.kind.name in MS._VIOLATIONS})
    if bad:
        return "+".join(bad)
    if not r.impacts:
        return "no touchdown"
    if abs(r.impacts[0].foot[1] - sum(rises[:k])) > 1e-6:
        return "off its stair"
    return "an edge or a tread's end"


def nose_path(r, rises, tread, j, start=0.2):
    """Where step j's simulated swing foot ``r`` passes the stance tread of a climb -> descent (its height
    ``H = sum(rises[:j])``, from the riser behind at ``start + (j - 1) tread`` to the nose at ``start + j
    tread``), up to the impact that ends the step, or its end, or its first contact violation (after which a
    recorded run goes on from a state no plan keeps): a dict of

    * ``first``: (kind, phase, place, dx, dy) of the first contact violation (Chevallereau et al. 2004, eq.
      (13), (20)), or None: phase, the time since the step's start over the step's (to the impact or the
      end); place, where the swing foot is then ("behind": over the tread below, behind the riser; "tread":
      over the stance tread; "past": past its nose); dx, dy (m): the swing foot from the nose corner;
    * ``gap``: the least height (m) of the swing foot over the stance tread while above it (nan: never);
    * ``corner``: its least distance (m) to the nose corner;
    * ``at_nose``: (its height over the tread, the phase) as it crosses the nose's vertical (nan: never);
    * ``over``: whether the hip passes over the stance foot (the stance leg, shank and thigh at the absolute
      angles theta1, theta2 from the vertical, leaning forward), which a step onto the tread ahead needs."""
    import numpy as np

    foot = np.asarray(r.foot)[:, :2] + r.swing_foot_offsets()
    t = np.asarray(r.t)
    bad = [e for e in r.events if e.kind.name in MS._VIOLATIONS]
    stop = min([r.impacts[0].time] if r.impacts else [t[-1]])
    end = stop
    first = None
    if bad:
        e = min(bad, key=lambda e: e.time)
        stop = min(stop, e.time)
    H = float(sum(rises[:j]))
    back, nose = start + (j - 1) * tread, start + j * tread
    seen = t <= stop + 1e-12
    seen[0] = True
    over_tread = seen & (foot[:, 0] > back) & (foot[:, 0] < nose)
    gap = float(np.min(foot[over_tread, 1] - H)) if over_tread.any() else float("nan")
    corner = float(np.min(np.hypot(foot[seen, 0] - nose, foot[seen, 1] - H)))
    cross = np.flatnonzero(seen[1:] & (foot[:-1, 0] < nose) & (foot[1:, 0] >= nose))
    span = max(end - t[0], 1e-12)
    at_nose = ((float(foot[cross[0] + 1, 1] - H), float((t[cross[0] + 1] - t[0]) / span))
               if cross.size else (float("nan"), float("nan")))
    if bad:
        i = min(int(np.searchsorted(t, stop)), len(t) - 1)
        x = foot[i, 0]
        place = "behind" if x <= back else "tread" if x < nose else "past"
        first = (e.kind.name.lower(), float((stop - t[0]) / span), place, float(x - nose),
                 float(foot[i, 1] - H))
    (shank, thigh), _ = r.model.legs
    th = np.asarray(r.theta)[seen]
    hip = shank.length * np.sin(th[:, 0]) + thigh.length * np.sin(th[:, 1])
    return dict(first=first, gap=gap, corner=corner, at_nose=at_nose, over=bool(np.max(hip) > 0.0))


class Probe:
    """The wrappers' counts for one plan, per (search, step)."""

    def __init__(self, paths=False):
        self.paths = paths
        self.steps = collections.defaultdict(
            lambda: dict(sims=0, clean=0, states=set(), why=collections.Counter(), landing=[], paths=[]))
        self.tiers = collections.defaultdict(collections.Counter)

    def _search(self):
        b = MB.current()
        return "-" if b is None else b.search

    def install(self):
        self.saved = (MS._clean_margin, MT.posed_steps, MT.family_steps, MT.high_steps, MT.searched_steps)
        clean_margin = self.saved[0]

        def clean(r, rises, tread, k, w, grace=False):  # grace: D148's lift-off grace, passed through
            out = clean_margin(r, rises, tread, k, w, grace)
            d = self.steps[(self._search(), k - 1)]
            d["sims"] += 1
            d["states"].add(round(float(r.dtheta[0][0]), 4))
            if self.paths and k >= 2 and rises[k - 1] < 0.0 < rises[k - 2]:
                d["paths"].append((out is not None, nose_path(r, rises, tread, k - 1)))
            if out is None:
                d["why"][failed(r, rises, k)] += 1
            else:
                d["clean"] += 1
                d["landing"].append(float(r.impacts[0].dtheta_minus[0]))
            return out

        def counted(name, f):
            def g(model, rises, tread, *args, **kw):
                out = f(model, rises, tread, *args, **kw)
                # the step index: posed/searched take (designs, j, ...), family/high take (j, ...)
                j = args[1] if name in ("posed", "searched") else args[0]
                self.tiers[(self._search(), j)][name] += len(out)
                return out
            return g

        MS._clean_margin = clean
        MT.posed_steps = counted("posed", self.saved[1])
        MT.family_steps = counted("deep transits", self.saved[2])
        MT.high_steps = counted("high transits", self.saved[3])
        MT.searched_steps = counted("searched", self.saved[4])

    def remove(self):
        MS._clean_margin, MT.posed_steps, MT.family_steps, MT.high_steps, MT.searched_steps = self.saved

    def report(self, rises, lo, hi):
        for (search, j), d in sorted(self.steps.items(), key=lambda x: (x[0][1], x[0][0])):
            if not lo <= j <= hi:
                continue
            why = ", ".join(f"{w} {n}" for w, n in d["why"].most_common(4))
            st = sorted(d["states"])
            land = (f"; clean landing at {min(d['landing']):.2f}-{max(d['landing']):.2f} rad/s"
                    if d["landing"] else "")
            tiers = ", ".join(f"{t} {n}" for t, n in sorted(self.tiers.get((search, j), {}).items()))
            before = rises[j - 1] if j else 0.0
            print(f"    step {j} ({before:g} -> {rises[j]:g} m) {search}: {d['sims']} new sims "
                  f"from {len(st)} states ({st[0]:.2f}-{st[-1]:.2f} rad/s), {d['clean']} clean{land}; "
                  f"failed: {why}" + (f"; tiers built: {tiers}" if tiers else ""))
            if d["paths"]:
                self._report_paths(d["paths"])

    @staticmethod
    def _report_paths(paths):
        """The climb -> descent's swing-foot paths over the stance tread (:func:`nose_path`), summed up."""
        import numpy as np

        def q(v):
            v = np.asarray([x for x in v if np.isfinite(x)])
            if not v.size:
                return "-"
            return f"{np.min(v) * 1e3:.1f} / {np.median(v) * 1e3:.1f} / {np.max(v) * 1e3:.1f}"

        for ok in (True, False):
            rows = [p for ok_, p in paths if ok_ == ok]
            if not rows:
                continue
            over = sum(p["over"] for p in rows)
            print(f"      {'clean' if ok else 'not clean'} {len(rows)}, to the first violation (mm, min / "
                  f"median / max): height over the stance tread {q([p['gap'] for p in rows])}; distance to "
                  f"its nose corner {q([p['corner'] for p in rows])} (CORNER_CLEARANCE "
                  f"{MS.CORNER_CLEARANCE * 1e3:g}); "
                  f"height crossing the nose {q([p['at_nose'][0] for p in rows])}; the hip over the stance "
                  f"foot in {over}")
            hits = [p["first"] for p in rows if p["first"] is not None]
            if hits:
                where = collections.Counter((h[0], h[2], min(int(h[1] * 5), 4)) for h in hits)
                words = ", ".join(f"{k} (swing foot {pl}) at {f * 20}-{f * 20 + 20} % of the step {n}"
                                  for (k, pl, f), n in where.most_common(6))
                print(f"        first violation: {words}; the swing foot from the nose there (mm): dx "
                      f"{q([h[3] for h in hits])}, dy {q([h[4] for h in hits])}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--tread", type=float, default=0.362)
    ap.add_argument("--region", required=True, help="down lo,hi,up lo,hi (m): flights in it (--region=...)")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--near", default=None,
                    help="the steps to report about, comma-separated (default: the refused one)")
    ap.add_argument("--span", type=int, default=2, help="and the steps within this many of it")
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--paths", action="store_true",
                    help="at a climb -> descent, where each swing foot passes the stance tread's nose (D151)")
    a = ap.parse_args()
    model = models.get(a.model)
    v = [float(x) for x in a.region.split(",")]
    region = ((v[0], v[1]), (v[2], v[3]))
    for seed in seeds(a.seeds):
        rises = MS.random_staircase(model.name, a.tread, a.steps, seed=seed, sign=0, region=region)
        probe = Probe(a.paths)
        plan, refused, cpu, b = plan_cold(model, rises, a.tread, a.retry_budget, probe)
        outcome, near = "accepted" if refused is None else f"refused: {str(refused)[:220]}", a.near
        m = None if refused is None else re.search(r"step (\d+)", str(refused))
        if near is None and m:  # refused: the step its refusal names
            near = m.group(1)
        print(f"{model.name} {a.tread:g} m, {a.region} n={a.steps} seed {seed}: {outcome}; cpu "
              f"{cpu:.1f} s, new {b.spent}/{b.limit} {dict(b.by)}", flush=True)
        print_reach(b, len(rises))
        for at in [] if near is None else [int(x) for x in str(near).split(",")]:
            lo, hi = max(0, at - a.span), min(len(rises) - 1, at + a.span)
            print(f"    rises {lo}-{hi}: {rises[lo:hi + 1]}")
            probe.report(rises, lo, hi)
        if plan is not None:
            print_walk(model, plan, rises, a.tread)


if __name__ == "__main__":
    main()
