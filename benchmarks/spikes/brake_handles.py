"""Spike (D150, placebrake): do foot placement or a backward torso lean brake a random descent's binding step?

    python benchmarks/spikes/brake_handles.py --deepest=-0.06 --seed 7 --step 25 [--model tzafestas-small]
           [--tread 0.362] [--states 8] [--draws 20] [--landings 6] [--next 12]

Plans ``random_staircase(model, tread, 50, seed=..., sign=-1, deepest=...)`` cold under the planner's own
budget (as benchmarks/deep_refusals.py), recording every state a step of the plan was tried from
(``mixed_staircase._step_candidates``). Then, with no plan under way (nothing drawn from a budget), for
the step before the binding one (``--step`` J, the rise index of the stair the refused step lands on;
deep_refusals' "step J"), from up to ``--states`` of the states step J - 1 was tried from: the deep tier's
cover and first ``--draws`` draws (``_mixed_deep.deep_options``), each built by ``descent_step`` with the
stride ``tread + offset`` (foot placement: Raibert; Tzafestas et al. 1996 §4.3's touchdown posture) and the
torso's target ``torso_lean`` (rad, < 0 back), simulated on the nominal model and checked as the plan
checks a step (``_clean_margin``). Printed per setting: the draws, the clean ones, their landing rate (the
new stance leg's rate after the impact, ``_mixed_deep.landing_rate``, D98's predictor), and after the
``--landings`` slowest clean landings of each state, step J's cover and first ``--next`` draws with the
plain handles (the offset kept: stride = tread): how many clean. Then the same handles on step J itself
from the states it was tried from. Counts deterministic; not a test, a probe.
"""

import argparse
import collections
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from bipedlab import models  # noqa: E402
from bipedlab.control.computed_torque import ComputedTorque  # noqa: E402
from bipedlab.gaits import _mixed_budget as MB  # noqa: E402
from bipedlab.gaits import _mixed_climbs as MC  # noqa: E402
from bipedlab.gaits import _mixed_deep as MD  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.gaits.reference import StepReference  # noqa: E402
from bipedlab.gaits.tzafestas import descent_step  # noqa: E402
from bipedlab.planning import PlanRefused  # noqa: E402
from bipedlab.sim import simulate  # noqa: E402
from bipedlab.sim.simulate import InitialState  # noqa: E402
from bipedlab.terrain import Staircase  # noqa: E402
from deep_refusals import failed  # noqa: E402

#: (offset m, torso lean rad): (a) the stride alone, (b) the lean alone, (c) both.
SETTINGS = ((0.0, 0.0), (-0.02, 0.0), (0.02, 0.0), (0.04, 0.0), (0.06, 0.0), (0.08, 0.0),
            (0.0, -0.05), (0.0, -0.10), (0.0, -0.15), (0.0, -0.25),
            (0.04, -0.10), (0.04, -0.25), (0.08, -0.10), (0.08, -0.25))  # fmt: skip


class Recorder:
    """The states each step of a plan was tried from, and the plan's tracked outputs."""

    def __init__(self):
        self.states, self.outputs = {}, None

    def install(self):
        self.saved = (MS._step_candidates, MS._gait)
        cands, gait = self.saved

        def step_candidates(model, rises, tread, designs, k, r, state):
            out = cands(model, rises, tread, designs, k, r, state)
            nxt, ctx = out[0], out[2]
            key = (np.asarray(nxt.theta).tobytes(), np.asarray(nxt.dtheta).tobytes())
            self.states.setdefault(k, {}).setdefault(key, (nxt, ctx))
            return out

        def g(*args, **kw):
            out = gait(*args, **kw)
            if self.outputs is None:
                self.outputs = out.outputs
            return out

        MS._step_candidates, MS._gait = step_candidates, g

    def remove(self):
        MS._step_candidates, MS._gait = self.saved


def simulator(model, rises, tread, outputs):
    terrain = Staircase(rises=rises, tread=tread, start=0.2)
    w = 0.1 * model.total_mass * model.gravity

    def sim(table, state, k):
        """Step k - 1 (landing on rises[k - 1]) from ``state``: (result, margin or None) or (None, None)."""
        try:
            ct = ComputedTorque(model, StepReference((table,)), bandwidth=MS.BANDWIDTH, outputs=outputs)
            r = simulate(model, ct, initial=state, terrain=terrain, steps=1, mu=MS.MU, contact="record")
            return r, MS._clean_margin(r, rises, tread, k, w)
        except MS._FAILURES:
            return None, None

    return sim


def after(model, r, state):
    imp = r.impacts[0]
    th, dth = model.relabel(imp.theta, imp.dtheta_plus)
    return InitialState(np.asarray(th), np.asarray(dth), 1 - state.stance, tuple(imp.foot)), th, dth


def draws(j, rises, model, tread, n):
    out = list(MD.deep_options(j, rises, model.name, tread))
    return out[: len(MD.DEEP_COVER) + n]


def tried(model, rises, tread, j, th, dth, opts, offset, lean, sim, state, load=1.0):
    try:
        table = descent_step(model, rises[j], th, dth, tread=tread + offset, torso_lean=lean, start_load=load,
                             **opts)
    except MD._FAILURES:
        return None
    r, m = sim(table, state, j + 1)
    return None if r is None else (r, m)


def pick(states, n):
    vals = list(states.values())
    if len(vals) <= n:
        return vals
    return [vals[i] for i in np.linspace(0, len(vals) - 1, n).round().astype(int)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--tread", type=float, default=0.362)
    ap.add_argument("--deepest", type=float, required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--step", type=int, required=True, help="J: the rise index the binding step lands on")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--states", type=int, default=8)
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--landings", type=int, default=6)
    ap.add_argument("--next", type=int, default=12)
    ap.add_argument("--back", type=int, default=1, help="probe step J - back (and the step after it)")
    ap.add_argument("--direct", action="store_true", help="also the handles on step J itself")
    ap.add_argument("--hold", action="store_true", help="paired: the next step keeps the lean")
    ap.add_argument("--loads", default="", help="loaded starts (start_load, comma-separated): settings "
                    "(0, 0, load) after SETTINGS (not a braking handle: the reaction asked at the start)")
    ap.add_argument("--paired", default=None, help="steps lo-hi: the handles applied to the clean draws of "
                    "every descent after a descent there (paired: the same state and draw)")
    a = ap.parse_args()
    model = models.get(a.model)
    rises = MS.random_staircase(model.name, a.tread, a.steps, seed=a.seed, sign=-1, deepest=a.deepest)
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    rec = Recorder()
    rec.install()
    cpu = time.process_time()
    try:
        MS.mixed_staircase_gait(model, rises, a.tread)
        outcome = "accepted"
    except PlanRefused as e:
        outcome = f"refused: {str(e)[:160]}"
    finally:
        rec.remove()
    b = MB.LAST[0]
    J = a.step - a.back + 1  # the step after the probed one
    n0, n1 = len(rec.states.get(J - 1, {})), len(rec.states.get(J, {}))
    print(f"{model.name} {a.tread:g} m to {a.deepest:g} m seed {a.seed}: {outcome}; cpu "
          f"{time.process_time() - cpu:.1f} s, new {b.spent}; step J={J}: {rises[J - 2]:g} -> "
          f"{rises[J - 1]:g} -> {rises[J]:g} m; states tried from: J-1 {n0}, J {n1}", flush=True)
    sim = simulator(model, rises, a.tread, rec.outputs)
    settings = [(*x, 1.0) for x in SETTINGS] + [(0.0, 0.0, float(x)) for x in a.loads.split(",") if x]
    if a.paired:
        return paired(a, model, rises, rec, sim)
    before = pick(rec.states.get(J - 1, {}), a.states)
    nxt_opts = draws(J, rises, model, a.tread, a.next)
    lo, hi = (f(float(c[1][0]) for _, c in before) for f in (min, max))
    print(f"  step J-1 ({rises[J - 2]:g} -> {rises[J - 1]:g} m) from {len(before)} states (new stance "
          f"{lo:.2f}-{hi:.2f} rad/s), "
          f"{a.draws + len(MD.DEEP_COVER)} draws each; then step J ({rises[J]:g} m) {len(nxt_opts)} draws "
          f"after the {a.landings} slowest clean landings of each state")
    print("  offset  lean | J-1 built clean  landing rate (min/median) | J after: landings draws clean  "
          "landings left with a clean J  | cpu")
    for offset, lean, load in settings:
        c0 = time.process_time()
        built = clean = 0
        why = collections.Counter()
        rates, landed, nd, nc, ok = [], 0, 0, 0, 0
        for state, (th, dth, _) in before:
            good = []
            for opts in draws(J - 1, rises, model, a.tread, a.draws):
                t = tried(model, rises, a.tread, J - 1, th, dth, opts, offset, lean, sim, state, load)
                if t is None:
                    continue
                built += 1
                if t[1] is None:
                    why[failed(t[0], rises, J)] += 1
                else:
                    clean += 1
                    good.append((MD.landing_rate(model, t[0]), t[0]))
            good.sort(key=lambda x: x[0])
            rates += [g[0] for g in good]
            for _, r in good[: a.landings]:
                landed += 1
                s2, th2, dth2 = after(model, r, state)
                any_ok = False
                for opts in nxt_opts:
                    t = tried(model, rises, a.tread, J, th2, dth2, opts, 0.0, 0.0, sim, s2)
                    if t is None:
                        continue
                    nd += 1
                    if t[1] is not None:
                        nc += 1
                        any_ok = True
                ok += any_ok
        rr = f"{min(rates):.2f}/{np.median(rates):.2f}" if rates else "-"
        tag = "" if load == 1.0 else f" load {load:g}"
        print(f"  {offset:+.2f} {lean:+.2f}{tag} | {built:4d} {clean:4d}  {rr:>11} | {landed:3d} {nd:4d} "
              f"{nc:4d} "
              f"({100.0 * nc / max(nd, 1):4.1f} %)  {ok:3d} | {time.process_time() - c0:.1f} s | "
              + ", ".join(f"{w} {n}" for w, n in why.most_common(3)), flush=True)
    if a.direct:
        at = pick(rec.states.get(J, {}), a.states)
        print(f"  step J ({rises[J - 1]:g} -> {rises[J]:g} m) itself from {len(at)} states (new stance "
              f"{min(float(c[1][0]) for _, c in at):.2f}-{max(float(c[1][0]) for _, c in at):.2f} rad/s)")
        for offset, lean, load in settings:
            built = clean = 0
            for state, (th, dth, _) in at:
                for opts in draws(J, rises, model, a.tread, a.draws):
                    t = tried(model, rises, a.tread, J, th, dth, opts, offset, lean, sim, state, load)
                    if t is None:
                        continue
                    built += 1
                    clean += t[1] is not None
            tag = "" if load == 1.0 else f" load {load:g}"
            print(f"  {offset:+.2f} {lean:+.2f}{tag} | J: {built:4d} built, {clean:3d} clean", flush=True)


def paired(a, model, rises, rec, sim):
    """Each setting applied to the draws that are clean without it, from the states of steps lo ... hi:
    how many stay clean, the landing rate's change (paired), and the next step's clean fraction."""
    lo, hi = (int(x) for x in a.paired.split("-"))
    base = []  # (j, state, th, dth, opts, result)
    for j in range(max(lo, 2), hi + 1):
        if not (rises[j] < 0.0 and rises[j - 1] < 0.0):
            continue
        for state, (th, dth, _) in pick(rec.states.get(j, {}), a.states):
            for opts in draws(j, rises, model, a.tread, a.draws):
                t = tried(model, rises, a.tread, j, th, dth, opts, 0.0, 0.0, sim, state)
                if t is not None and t[1] is not None:
                    base.append((j, state, th, dth, opts, t[0]))
    print(f"  paired over steps {lo}-{hi}: {len(base)} clean (state, draw) pairs without a handle")
    print("  offset  lean | still clean | landing rate: base median, change median (q25/q75) | next step: "
          "landings, draws, clean")
    for offset, lean in SETTINGS:
        kept, d, nd, nc, landed, nr = 0, [], 0, 0, 0, []
        for j, state, th, dth, opts, r0 in base:
            t = tried(model, rises, a.tread, j, th, dth, opts, offset, lean, sim, state)
            if t is None or t[1] is None:
                continue
            kept += 1
            r = t[0]
            d.append(MD.landing_rate(model, r) - MD.landing_rate(model, r0))
            if j + 1 < len(rises) and rises[j + 1] < 0.0 and landed < a.landings * 10:
                landed += 1
                s2, th2, dth2 = after(model, r, state)
                for o2 in draws(j + 1, rises, model, a.tread, a.next):
                    t2 = tried(model, rises, a.tread, j + 1, th2, dth2, o2, 0.0, lean if a.hold else 0.0,
                               sim, s2)
                    if t2 is None:
                        continue
                    nd += 1
                    nc += t2[1] is not None
                    if t2[1] is not None:
                        nr.append(MD.landing_rate(model, t2[0]))
        med = np.median([MD.landing_rate(model, b[5]) for b in base]) if base else float("nan")
        q = np.percentile(d, [25, 50, 75]) if d else (np.nan,) * 3
        print(f"  {offset:+.2f} {lean:+.2f} | {kept:4d} of {len(base)} | {med:.2f}, {q[1]:+.3f} ({q[0]:+.3f}/"
              f"{q[2]:+.3f}) | {landed:3d} {nd:4d} {nc:4d} ({100.0 * nc / max(nd, 1):4.1f} %), their landing "
              f"{np.median(nr) if nr else float('nan'):.2f}", flush=True)


if __name__ == "__main__":
    main()
