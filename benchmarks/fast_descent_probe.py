"""Do the deep descents' designs land clean from a random descent's fast states (D168)?

    python benchmarks/fast_descent_probe.py --rates
    python benchmarks/fast_descent_probe.py --deepest=-0.06 --seed 7 --step 24,25 [--steps 50]
           [--retry-budget N] [--starts 8] [--next] [--draws 20]
    python benchmarks/fast_descent_probe.py --deepest=-0.06 --seed 7 --sweep 2-49 [--starts 8] [--next]
    python benchmarks/fast_descent_probe.py --deepest=-0.06 --seed 7 --tier [--tier-below 0]
           [--retry-budget N]

``--rates``: the periodic step (``walking_cycle``, the fixed point) of the small biped's uniform descent
designs at tread 0.362 m, the table's rows and the designs between them (``stair_design``, as a mixed plan
looks them up) and ``stair_designs.DEEP_DESCENTS``' (D92 (crouch)): the stance rate before its touchdown
(omega) and the new stance leg's rate just after it (the relabelled ``dtheta_plus[0]``, D98's predictor, the
rate D137/D150 name); each design's own step from its periodic state, checked as the plan checks a step (the
harness's check), and from that state with every rate scaled by :data:`SCALES` (the design's clean range).

Otherwise: plans ``random_staircase("tzafestas-small", 0.362, steps, seed=..., sign=-1, deepest=...)`` cold
(the planner's own retry budget unless ``--retry-budget``) with ``mixed_staircase._step_candidates`` wrapped
to record every distinct start state of each step ``--step`` (step j lands on ``rises[j]``), then from at most
``--starts`` of them (spread over the new stance rates) simulates one step as the plan's search does (its
computed-torque controller, mu, terrain and ``_clean_margin``) for each family:

* ``own``: the tables the plan's search built there (the stair's design, re-anchored and paced);
* ``deep<R>``: a ``DEEP_DESCENTS`` row (R = -0.07 (its branch end), -0.075, -0.08 m) with its foothold at the
  stair's own rise, paced as the uniform flight paces it (``paced_descent_step``: (omega / arrival) ^ its
  ``pace_gain``, omega the row's cycle at its own rise), at that pace times 0.85 / 1.15 too, and unpaced;
* ``table<R>``: a table row at a rise R deeper than the stair's (every tabulated rise -0.05 m or deeper),
  its foothold at the stair's own rise, paced by its own cycle at R (as D44's pacing), and unpaced.

Printed per family: built, clean, why the others are not (``deep_refusals.failed``), the clean landings' new
stance rate. With ``--next``, from each clean landing the step after it: the plan's own candidates there
(``_step_candidates``), the deep tier's cover and first ``--draws`` draws, and the ``deep<R>`` family: how
many landings leave a clean next step. ``--sweep LO-HI``: the same families over every descent after a
descent of steps LO ... HI (each family's clean tries by the start's new stance rate, their landing rate
against own's; with ``--next`` the step after a fast start's clean landing). ``--tier [--tier-below B]``: the
staircase planned with the ``deep<R>`` family added to the candidates of a step onto a stair below B (default
:data:`TIER_BELOW`) from a start faster than :data:`FAST` (a scratch tier, :class:`Tier`; not the planner's).
CPU seconds indicative; counts deterministic. A probe, not a test.
"""

import argparse
import collections
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
sys.path.insert(0, os.path.dirname(__file__))

import numpy as np  # noqa: E402

from _common import StepRecorder, one_step, plan_cold, start_key  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import _mixed_deep as MD  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.gaits import stair_designs as SD  # noqa: E402
from bipedlab.gaits.tzafestas import descent_step  # noqa: E402
from deep_refusals import failed  # noqa: E402

NAME, TREAD = "tzafestas-small", 0.362
PACES = (1.0, 0.85, 1.15)  # the uniform flight's pace, and that pace shortened / lengthened
FAST = 7.0  # rad/s: a start state this fast or faster is a fast one (D137's bins)
TIER_BELOW = -0.045  # m: the deep stairs (DEEP_BELOW)
SCALES = (0.9, 1.0, 1.04, 1.08, 1.12, 1.16, 1.2)  # the periodic state's rates scaled (--rates)


class Recorder(StepRecorder):
    """The named steps' start states, as the search builds their candidates (``_common.StepRecorder``)."""

    def __init__(self, steps):
        super().__init__()
        self.steps, self.starts = set(steps), collections.defaultdict(dict)

    def keep(self, k, out, designs):
        if k in self.steps:
            self.starts[k].setdefault(start_key(out[0]), (out[0], out[1], out[2], list(designs)))


def deep_rows():
    """``DEEP_DESCENTS``' rows at 0.362 m as option dicts (push and crouch dropped: a mid-staircase step)."""
    out = {}
    for rise, (row, _) in SD.DEEP_DESCENTS[(NAME, 362)].items():
        o = SD._options(row, rise)
        for k in ("start_rate", "start_crouch", "start_knee"):
            o.pop(k, None)
        out[rise] = o
    return out


def table_rows(shallowest=-0.05):
    """The table's descent rows at 0.362 m from ``shallowest`` down, as a mixed plan looks them up."""
    return {r: SD.stair_design(NAME, r, TREAD, bands=False) for r in SD.tabulated(NAME, TREAD, -1)
            if r <= shallowest + 1e-9}


def between(rises=(-0.045, -0.055, -0.065)):
    """The table's designs between its rows (interpolated, as a mixed plan looks them up)."""
    return {r: SD.stair_design(NAME, r, TREAD, bands=False) for r in rises}


def cycle_of(model, rise, options):
    """The design's periodic step at ``rise`` (``walking_cycle``) or None where it has none."""
    o = {k: v for k, v in options.items() if k != SD.DESCENT_PACE}
    try:
        return MS._design_cycle(model, rise, TREAD, o)
    except ValueError:
        return None


def paced_table(model, h, options, th, dth, arrival, omega, gain=1.0, scale=1.0, tread=TREAD):
    """``descent_step`` onto a stair of ``h`` with the design ``options``' posture, its time paced by
    (omega / arrival) ^ gain (clipped as ``paced_descent_step``) times ``scale``; omega None: unpaced;
    ``tread`` (m): the stairs' (another biped's, crouch_walk_probe.py --model)."""
    o = {k: v for k, v in options.items() if k != SD.DESCENT_PACE}
    pace = 1.0 if omega is None else float(np.clip(omega / max(arrival, 1e-3), 0.7, 1.4)) ** gain
    o["step_time"] = o["step_time"] * pace * scale
    return descent_step(model, h, th, dth, tread=tread, **o)


def families(model, h, th, dth, arrival):
    """Family name -> [tables] of one step onto a stair of ``h`` from (th, dth) (see the docstring)."""
    out = collections.defaultdict(list)
    for rise, o in deep_rows().items():
        c = cycle_of(model, rise, o)
        gain = o.get(SD.DESCENT_PACE, 1.0)
        for label, omega, scale in [(f"x{s:g}", None if c is None else c.omega, s) for s in PACES] + [
                ("unpaced", None, 1.0)]:
            try:
                out[f"deep{rise:g}"].append((label, paced_table(model, h, o, th, dth, arrival, omega, gain,
                                                                scale)))
            except ValueError:
                pass
    for rise, o in table_rows().items():
        if not rise < h - 1e-9:
            continue
        c = cycle_of(model, rise, o)
        for label, omega in (("paced", None if c is None else c.omega), ("unpaced", None)):
            try:
                out[f"table{rise:g}"].append((label, paced_table(model, h, o, th, dth, arrival, omega)))
            except ValueError:
                pass
    return out


def rates(model):
    print("periodic step of each design at its own rise (tzafestas-small, 0.362 m): omega before the "
          "touchdown, the new stance leg's rate after it (rad/s)")
    for label, rows in (("table", table_rows(-0.04) | between()), ("DEEP_DESCENTS", deep_rows())):
        for rise, o in sorted(rows.items(), reverse=True):
            c = cycle_of(model, rise, o)
            if c is None:
                print(f"  {label} {rise:g} m: no periodic step")
                continue
            print(f"  {label} {rise:g} m: omega {c.omega:.3f}, new stance {float(c.dtheta_plus[0]):.3f}, "
                  f"step {c.step_time:.3f} s, stance knee {o.get('stance_knee', 0.0):.3f} rad", flush=True)
    # the harness checked: each design's own step from its own periodic state, on a uniform flight of its
    # rise, as a family builds it (paced at x1) and as the plan checks a step: clean where the design walks
    from bipedlab.control.computed_torque import torso_vertical_outputs
    from bipedlab.sim.simulate import InitialState

    for label, rows in (("table", table_rows(-0.04) | between()), ("DEEP_DESCENTS", deep_rows())):
        for rise, o in sorted(rows.items(), reverse=True):
            c = cycle_of(model, rise, o)
            if c is None:
                continue
            flight = (rise,) * 4
            state = InitialState(np.asarray(c.theta_plus), np.asarray(c.dtheta_plus), 0, (0.0, 0.0))
            gain = o.get(SD.DESCENT_PACE, 1.0)
            table = paced_table(model, rise, o, c.theta_plus, c.dtheta_plus, c.omega, c.omega, gain)
            outputs = torso_vertical_outputs(model)  # a descent plan's outputs (torso vertical)
            r, m = one_step(model, flight, TREAD, outputs, table, state, 1)
            print(f"  self-check {label} {rise:g} m from its periodic state: "
                  + (f"clean, margin {m:.3g}" if m is not None else failed(r, flight, 1)), flush=True)
            # and from that state sped up (every rate times s, the posture kept): the design's clean range
            row = []
            for sc in SCALES:
                dth = sc * np.asarray(c.dtheta_plus)
                st = InitialState(np.asarray(c.theta_plus), dth, 0, (0.0, 0.0))
                t = paced_table(model, rise, o, c.theta_plus, dth, sc * c.omega, c.omega, gain)
                r, m = one_step(model, flight, TREAD, outputs, t, st, 1)
                first = first_violation(r)
                row.append(f"{float(dth[0]):.2f}: " + ("clean" if m is not None else failed(r, flight, 1)
                           + ("" if first is None else f" ({first[0]} at {1000 * first[1]:.0f} ms)")))
            print("     sped up, new stance (rad/s) -> " + "; ".join(row), flush=True)
    # the DEEP_DESCENTS rows' postures with the foothold at a random descent's rises
    for rise, o in sorted(deep_rows().items(), reverse=True):
        for h in (-0.045, -0.05, -0.055, -0.06):
            c = cycle_of(model, h, o)
            print(f"  DEEP_DESCENTS {rise:g} m row at {h:g} m: "
                  + ("no periodic step" if c is None else
                     f"omega {c.omega:.3f}, new stance {float(c.dtheta_plus[0]):.3f}"), flush=True)


def next_clean(model, rises, outputs, designs, j, r, state, n):
    """Whether the step after step j's landing ``r`` (from ``state``) has a clean candidate: the plan's own,
    the deep tier's cover and first ``n`` draws, the deep rows' family. (clean?, which family)."""
    if j + 1 >= len(rises) or rises[j + 1] >= 0.0:
        return None, "-"
    try:
        n2, tabs, ctx, _, _ = MS._step_candidates(model, rises, TREAD, designs, j + 1, r, state)
    except MS._FAILURES:
        return False, "-"
    th, dth, arrival = ctx
    for t in tabs:
        if one_step(model, rises, TREAD, outputs, t, n2, j + 2)[1] is not None:
            return True, "own"
    for name, ts in families(model, rises[j + 1], th, dth, arrival).items():
        if name.startswith("deep"):
            for _, t in ts:
                if one_step(model, rises, TREAD, outputs, t, n2, j + 2)[1] is not None:
                    return True, name
    for i, o in enumerate(MD.deep_options(j + 1, rises, NAME, TREAD)):
        if i >= len(MD.DEEP_COVER) + n:
            break
        try:
            t = descent_step(model, rises[j + 1], th, dth, tread=TREAD, **o)
        except MD._FAILURES:
            continue
        if one_step(model, rises, TREAD, outputs, t, n2, j + 2)[1] is not None:
            return True, "drawn"
    return False, "-"


def first_violation(r):
    """(kind, time from the step's start in s) of the try's first violation of the plan's check, or None."""
    bad = [e for e in r.events if e.kind.name in MS._VIOLATIONS] if r is not None else []
    if not bad:
        return None
    e = min(bad, key=lambda e: e.time)
    return e.kind.name.lower(), float(e.time) - float(r.t[0])


def pick(starts, n):
    """At most ``n`` of the recorded starts, spread over their new stance rates."""
    vals = sorted(starts.values(), key=lambda v: float(v[0].dtheta[0]))
    if len(vals) <= n:
        return vals
    return [vals[i] for i in np.linspace(0, len(vals) - 1, n).round().astype(int)]


class Tier:
    """``_step_candidates`` wrapped (a scratch tier, ``--tier``): in a staircase of descents only, a step onto
    a stair deeper than ``below`` (:data:`TIER_BELOW`) from a state whose new stance leg turns faster than
    :data:`FAST` also gets the ``deep<R>`` family's tables, after the plan's own."""

    def __init__(self, below=None):
        self.inner, self.added = MS._step_candidates, 0
        self.below = TIER_BELOW if below is None else below

    def candidates(self, model, rises, tread, designs, k, r, state):
        out = self.inner(model, rises, tread, designs, k, r, state)
        nxt, tables, ctx = out[0], out[1], out[2]
        if max(rises) < 0.0 and rises[k] < self.below and float(nxt.dtheta[0]) > FAST:
            extra = [t for name, ts in families(model, rises[k], *ctx).items() if name.startswith("deep")
                     for _, t in ts]
            self.added += 1
            return (nxt, list(tables) + extra, *out[2:])
        return out

    def install(self):
        MS._step_candidates = self.candidates

    def remove(self):
        MS._step_candidates = self.inner


def sweep(a, model, rises, rec, outputs, steps):
    """Over ``steps``, from ``--starts`` states of each: per family the tries, the clean ones, and per state
    where own and the family are both clean, the family's slowest clean landing less own's (rad/s)."""
    tot = collections.defaultdict(collections.Counter)
    diff, rate = collections.defaultdict(list), collections.defaultdict(list)
    by_start = collections.defaultdict(collections.Counter)  # family -> start-rate bin -> clean states
    fast = collections.defaultdict(list)  # family -> (step, start rate, landing, next clean?, by what)
    for j in steps:
        for nxt, tables, ctx, designs in pick(rec.starts[j], a.starts):
            th, dth, arrival = ctx
            fam = {"own": [("own", t) for t in tables], **families(model, rises[j], th, dth, arrival)}
            slowest = {}
            for name, tabs in fam.items():
                for _, table in tabs:
                    r, m = one_step(model, rises, TREAD, outputs, table, nxt, j + 1)
                    tot[name]["built"] += 1
                    if m is not None:
                        tot[name]["clean"] += 1
                        v = MD.landing_rate(model, r)
                        rate[name].append(v)
                        slowest[name] = min(slowest.get(name, np.inf), v)
                        if a.next and float(dth[0]) >= FAST:  # a fast state's clean landing: the step after
                            ok, by = next_clean(model, rises, outputs, designs, j, r, nxt, a.draws)
                            fast[name].append((j, round(float(dth[0]), 2), round(v, 2), ok, by))
                b = f"{np.floor(2.0 * float(dth[0])) / 2.0:.1f}"
                by_start[name][(b, name in slowest)] += 1
            for name, v in slowest.items():
                if name != "own" and "own" in slowest:
                    diff[name].append(v - slowest["own"])
    print(f" sweep over {len(steps)} steps ({steps[0]}-{steps[-1]}), at most {a.starts} starts each")
    for name, t in tot.items():
        rr, d = rate[name], diff[name]
        bins = sorted({b for b, _ in by_start[name]})
        cov = ", ".join(f"{b}: {by_start[name][(b, True)]}/"
                        f"{by_start[name][(b, True)] + by_start[name][(b, False)]}" for b in bins)
        print(f"  {name}: {t['clean']} clean of {t['built']}"
              + (f"; landings {np.median(rr):.2f} median" if rr else "")
              + (f"; slowest landing less own's, where both clean: median {np.median(d):+.2f} "
                 f"({len(d)} states, {sum(x < 0 for x in d)} slower)" if d else "")
              + f"; states with a clean try by new stance bin: {cov}", flush=True)
        if fast[name]:
            print(f"     clean from a state at {FAST:g} rad/s or more (step, start, landing, next clean, "
                  f"by): {fast[name]}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rates", action="store_true", help="only the designs' periodic rates")
    ap.add_argument("--deepest", type=float)
    ap.add_argument("--seed", type=int)
    ap.add_argument("--step", default="", help="steps j (onto rises[j]), comma-separated")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--starts", type=int, default=8)
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--next", action="store_true", help="from each clean landing, the step after it")
    ap.add_argument("--tier", action="store_true", help="plan with the scratch tier (Tier) instead")
    ap.add_argument("--tier-below", type=float, default=None, help="the tier's stairs (m; TIER_BELOW)")
    ap.add_argument("--sweep", default=None, help="steps lo-hi: every descent after a descent there, from "
                    "--starts of its states, each family's clean tries and landing rate against own's")
    a = ap.parse_args()
    model = models.get(NAME)
    if a.rates:
        return rates(model)
    rises = MS.random_staircase(NAME, TREAD, a.steps, seed=a.seed, sign=-1, deepest=a.deepest)
    steps = [int(s) for s in a.step.split(",") if s]
    if a.tier:
        tier = Tier(a.tier_below)
        plan, refused, cpu, b = plan_cold(model, rises, TREAD, a.retry_budget, tier)
        word = "accepted" if refused is None else "refused"
        print(f"seed {a.seed} to {a.deepest:g} m with the scratch tier below {tier.below:g} m: {word}"
              f" ({cpu:.1f} s, {b.spent} new, the tier's tables offered at {tier.added} starts)"
              + ("" if refused is None else f": ... {str(refused)[-260:]}"), flush=True)
        return plan
    if a.sweep:
        lo, hi = (int(x) for x in a.sweep.split("-"))
        steps = [j for j in range(max(lo, 2), hi + 1) if rises[j] < 0.0 and rises[j - 1] < 0.0]
    rec = Recorder(steps)
    plan, refused, cpu, b = plan_cold(model, rises, TREAD, a.retry_budget, rec)
    print(f"seed {a.seed} to {a.deepest:g} m: {'accepted' if refused is None else 'refused'} ({cpu:.1f} s, "
          f"{b.spent} new)" + ("" if refused is None else f": {str(refused)[:200]}"), flush=True)
    outputs = rec.first.outputs
    if a.sweep:
        return sweep(a, model, rises, rec, outputs, steps)
    for j in steps:
        starts = pick(rec.starts[j], a.starts)
        c0 = time.process_time()
        new = [float(s[0].dtheta[0]) for s in starts]
        arr = [float(s[2][2]) for s in starts]
        print(f" step {j}: {rises[j - 2]:.4f} -> {rises[j - 1]:.4f} -> {rises[j]:.4f} m (next "
              f"{rises[j + 1] if j + 1 < len(rises) else None}); {len(rec.starts[j])} distinct starts, "
              f"{len(starts)} probed: new stance {min(new, default=0):.2f}-{max(new, default=0):.2f}, "
              f"arrival {min(arr, default=0):.2f}-{max(arr, default=0):.2f} rad/s", flush=True)
        totals = collections.defaultdict(collections.Counter)
        landed = collections.defaultdict(list)
        nexts = collections.defaultdict(collections.Counter)
        firsts, times = collections.defaultdict(collections.Counter), collections.defaultdict(list)
        for nxt, tables, ctx, designs in starts:
            th, dth, arrival = ctx
            fam = {"own": [("own", t) for t in tables], **families(model, rises[j], th, dth, arrival)}
            for name, tabs in fam.items():
                for label, table in tabs:
                    r, m = one_step(model, rises, TREAD, outputs, table, nxt, j + 1)
                    tot = totals[name]
                    tot["built"] += 1
                    if m is None:
                        tot[failed(r, rises, j + 1)] += 1
                        first = first_violation(r)
                        if first is not None:
                            firsts[name][first[0]] += 1
                            times[name].append(first[1])
                        continue
                    tot["clean"] += 1
                    tot[f"clean {label}"] += 1
                    landed[name].append(MD.landing_rate(model, r))
                    if a.next:
                        ok, by = next_clean(model, rises, outputs, designs, j, r, nxt, a.draws)
                        nexts[name][f"{ok} {by}"] += 1
        for name, tot in totals.items():
            rr = landed[name]
            print(f"  {name}: {dict(tot.most_common())}" + (
                f"; landing new stance {min(rr):.2f}-{max(rr):.2f} (median {np.median(rr):.2f})" if rr
                else "")
                + (f"; next step: {dict(nexts[name])}" if a.next and rr else ""), flush=True)
            if times[name]:
                ts = 1000.0 * np.asarray(times[name])
                print(f"     first violation: {dict(firsts[name].most_common())} at "
                      f"{ts.min():.0f}-{ts.max():.0f} ms (median {np.median(ts):.0f}) after the step's start",
                      flush=True)
        print(f"  ({time.process_time() - c0:.1f} s)", flush=True)


if __name__ == "__main__":
    main()
