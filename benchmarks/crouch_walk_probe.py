"""Does a crouched family over the whole descent range walk tzafestas-small's random descents (D170)?

    python benchmarks/crouch_walk_probe.py --rows [--rises=-0.01,...,-0.08] [--steps 20] [--slope 0.008]
    python benchmarks/crouch_walk_probe.py --plan --deepest=-0.06 --seeds 7,5,2,0 [--steps 50]
           [--retry-budget N] [--slope 0.008] [--pure]

The family: ``stair_designs.DEEP_DESCENTS``' -0.07 m row (D92 (crouch): the crouched start, the stance knee
0.8969 rad, the re-anchored steps paced by (omega / arrival) ^ 1.5365) with only its stance knee moved along
the periodic step's band, ``--slope`` rad per mm of rise (0.008, D85/D92: the -0.075 and -0.08 m rows are
that row so moved), at every rise -0.01 ... -0.08 m: k(h) = 0.8969 + slope * 1000 * (-0.07 - h).

``--rows``: per rise, the family's periodic step (``walking_cycle``: omega before the touchdown, the new stance
leg's rate after it, D98's predictor, the rate D137/D150/D168 name), its uniform flight of ``--steps`` stairs
from the crouched start (``stair_designs.simulate_design``: the plan a uniform flight walks, CT lambda = 150,
the exact model, mu = 0.66; ``walk_margin``, clean or its first violation), and its own step from its periodic
state with every rate scaled (``fast_descent_probe.SCALES``, the posture kept: the clean range in the new
stance rate, as D168 measured the table's rows).

``--plan``: ``random_staircase("tzafestas-small", 0.362, steps, seed=s, sign=-1, deepest=D)`` planned cold
(the planner's default budget unless ``--retry-budget``) with every descent's design taken from the family
(``mixed_staircase.stair_design`` wrapped at (small, 0.362 m) only; the re-anchored steps paced with the
family's gain (``mixed_staircase._paced`` wrapped); no junctions: one family), the planner's fallback tiers
(near, wide, deep, the joint retry) as they are; ``--pure`` also empties the near and wide tiers' table rows
(``_neighbour_steps`` and ``_wide_steps`` return no tables), so that every step tried but the deep tier's draws
is of the family. An accepted plan is walked and checked on the trajectory (tests/stair_checks.walk_plan,
tests/test_stair_designs._check_walk), as tests/test_mixed_*.py do. Printed per seed: accepted (walks clean or
how it fails) or refused (the step, the searches' reach), CPU seconds, new simulated steps, and the new stance
rates the plan's steps started from (median and the fastest, over the steps the search built). A probe, not
a test; CPU seconds indicative, counts deterministic.
"""

import argparse
import collections
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
sys.path.insert(0, os.path.dirname(__file__))

import numpy as np  # noqa: E402

from _common import plan_cold, seeds  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.gaits import stair_designs as SD  # noqa: E402
from deep_refusals import failed  # noqa: E402
from fast_descent_probe import SCALES, first_violation, one_step, paced_table  # noqa: E402
from mixed_region import searches  # noqa: E402

NAME, TREAD, MM = "tzafestas-small", 0.362, 362
BASE_RISE = -0.07  # m: the DEEP_DESCENTS row the family is made from (its branch end)
KNEE = SD.DESCENT_SEARCHED.index("stance_knee")
SLOPE = 0.008  # rad per mm of rise: the periodic step's band (D85), as D92 moved its -0.07 m row


#: The family's rows shallower than the band (D170): ``benchmarks/stair_designs.py --crouch --warm <12 values>
#: --rises=R --maxiter 200 --starts 1`` (D92's search: Nelder-Mead on the worst of the 20-stair walk from the
#: crouched start and 20 steps on the periodic step), a continuation: -0.05 and -0.055 m from the band's rows
#: there, -0.045 and -0.04 m from the band's -0.045 m row, -0.035 m from the -0.04 m design, -0.0325 and -0.03 m from the -0.035 m one, -0.02 m from
#: D170's first -0.03 m design (from -0.04 m; no periodic step between it and -0.035 m, so replaced), -0.015 from -0.02, -0.0125 from -0.015,
#: -0.01 from -0.0125 (the -0.02 m design has no periodic step at -0.01 m); each 60-stair walk clean, margin
#: printed beside it (22-38 s a search on the 2 shared cores).
SEARCHED = {
    -0.055: ((0.0557, 0.5039, 0.4538, 0.8224, 1.3985, 0.403, 1.4548, 0.7512, 0.379, 0.5442, 0.0275, 2.147),
             0.4556),
    -0.05: ((0.1003, 0.5001, 0.4247, 0.8245, 1.2871, 0.3935, 1.4216, 0.7044, 0.3753, 0.5551, 0.1814, 1.6205),
            0.4160),
    -0.045: ((0.1255, 0.5537, 0.4721, 0.7488, 1.3524, 0.4339, 1.4008, 0.6453, 0.3515, 0.5694, 0.1062, 1.5858),
             0.3923),
    -0.04: ((0.1049, 0.4716, 0.4755, 0.8881, 1.3541, 0.4495, 1.4604, 0.5838, 0.3377, 0.5715, 0.1381, 1.6644),
            0.4142),
    -0.035: ((0.113, 0.4675, 0.4846, 0.9042, 1.3737, 0.4577, 1.4743, 0.5136, 0.3563, 0.5705, 0.1371, 1.7579),
             0.4045),
    -0.0325: ((0.0531, 0.4938, 0.4776, 0.9212, 1.469, 0.4211, 1.5064, 0.4962, 0.4635, 0.4787, 0.0153,
               2.0761), 0.4386),
    -0.03: ((0.0863, 0.4697, 0.4966, 0.9005, 1.4384, 0.4367, 1.5105, 0.4469, 0.436, 0.5526, 0.0425, 2.0839),
            0.4231),
    -0.02: ((0.0654, 0.4685, 0.5067, 0.9096, 1.1633, 0.4717, 1.4876, 0.3245, 0.4976, 0.5238, 0.0236, 1.7722),
            0.4022),
    -0.015: ((0.0664, 0.4717, 0.5175, 1.0074, 1.1825, 0.5208, 1.4379, 0.1746, 0.5652, 0.4992, 0.0148, 1.8773),
             0.3931),
    -0.0125: ((0.0503, 0.4723, 0.5244, 1.0499, 1.1718, 0.5322, 1.4251, 0.1515, 0.5535, 0.4773, 0.0092,
               2.1595), 0.3809),
    -0.01: ((0.0502, 0.476, 0.5288, 1.0311, 1.2234, 0.528, 1.4285, 0.1129, 0.5604, 0.4931, 0.0264, 2.3016),
            0.3617),
}
#: The shallowest rise (m) of the band rows (the -0.07 m row, its stance knee moved): the searched rows above.
BAND_FROM = -0.06


def band_row(h, slope=SLOPE):
    """The -0.07 m crouched row at rise ``h`` (m), its stance knee moved along the band."""
    x = np.asarray(SD.DEEP_DESCENTS[(NAME, MM)][BASE_RISE][0], float).copy()
    x[KNEE] += slope * 1000.0 * (BASE_RISE - h)
    return x


def family_rows(slope=SLOPE, band_from=BAND_FROM, searched=True):
    """{rise: row} of the family: the band rows every 5 mm from ``band_from`` to -0.08 m, and (``searched``)
    the searched rows shallower than it. Without ``searched``: the band rows alone, -0.01 ... -0.08 m."""
    top = band_from if searched else -0.01
    out = {round(h, 4): band_row(h, slope) for h in np.arange(top, -0.0801, -0.005)}
    if searched:
        out.update({h: np.asarray(x, float) for h, (x, _) in SEARCHED.items() if h > band_from + 1e-9})
    return out


def row(h, slope=SLOPE, band_from=BAND_FROM, searched=True):
    """The family's row at rise ``h`` (m): linear between its neighbouring rows (``family_rows``)."""
    rows = family_rows(slope, band_from, searched)
    hs = sorted(rows)  # ascending: the deepest first
    if not hs[0] - 1e-9 <= h <= hs[-1] + 1e-9:
        raise ValueError(f"rise {h:g} m is outside the crouched family ({hs[0]:g} to {hs[-1]:g} m)")
    k = min(int(np.searchsorted(hs, h - 1e-9)), len(hs) - 1)
    hi = hs[k]
    if abs(hi - h) < 1e-9 or k == 0:
        return rows[hi].copy()
    lo = hs[k - 1]
    a = (h - lo) / (hi - lo)
    return (1.0 - a) * rows[lo] + a * rows[hi]


def design(h, slope=SLOPE, band_from=BAND_FROM, searched=True):
    """The family's options at rise ``h`` (a dict, as ``stair_design`` returns one)."""
    return SD._options(row(h, slope, band_from, searched), h)


def walk_options(o):
    """A design's options as the uniform flight's gait reads them (the pace's gain kept: it paces)."""
    return dict(o)


def cycle(model, h, o):
    try:
        return MS._design_cycle(model, h, TREAD, {k: v for k, v in o.items() if k != SD.DESCENT_PACE})
    except ValueError:
        return None


def rows(a, model):
    from bipedlab.control.computed_torque import torso_vertical_outputs
    from bipedlab.sim.simulate import InitialState

    print(f"the crouched family (DEEP_DESCENTS' {BASE_RISE:g} m row, stance knee moved {a.slope:g} rad/mm), "
          f"tzafestas-small at {TREAD} m, CT lambda = 150, exact model, mu = 0.66")
    for h in [float(v) for v in a.rises.split(",")]:
        o = design(h, a.slope, a.band_from, not a.band_only)
        c = cycle(model, h, o)
        t0 = time.process_time()
        head = f" {h:+.4f} m (knee {o['stance_knee']:.4f}): "
        if c is None:
            print(head + "no periodic step", flush=True)
            continue
        head += f"omega {c.omega:.3f}, new stance {float(c.dtheta_plus[0]):.3f} rad/s; "
        try:
            r = SD.simulate_design(model, h, TREAD, walk_options(o), steps=a.steps)
            m = SD.walk_margin(r, h, TREAD, a.steps)
            ok = SD.clean(r, h)
            fv = first_violation(r)
            walk = (f"{a.steps}-stair flight: {'clean' if ok else 'NOT clean'}, margin {m:.3f}, "
                    f"{len(r.impacts)} impacts" + ("" if fv is None else
                                                  f", first {fv[0]} at {fv[1]:.2f} s (step "
                                                  f"{int(fv[1] // o['step_time']) if o else '?'})"))
        except (ValueError, ArithmeticError) as e:
            walk = f"flight not built: {str(e)[:120]}"
        # its own step from its periodic state, every rate scaled (the clean range in the new stance rate)
        flight = (h,) * 4
        outputs = torso_vertical_outputs(model)
        gain = o.get(SD.DESCENT_PACE, 1.0)
        rng = []
        for sc in SCALES:
            dth = sc * np.asarray(c.dtheta_plus)
            st = InitialState(np.asarray(c.theta_plus), dth, 0, (0.0, 0.0))
            try:
                t = paced_table(model, h, o, c.theta_plus, dth, sc * c.omega, c.omega, gain)
            except ValueError:
                rng.append(f"{float(dth[0]):.2f} none")
                continue
            r1, m1 = one_step(model, flight, TREAD, outputs, t, st, 1)
            fv = first_violation(r1)
            rng.append(f"{float(dth[0]):.2f} " + ("clean" if m1 is not None else
                                                  fv[0] if fv else failed(r1, flight, 1)))
        print(head + walk + f" ({time.process_time() - t0:.1f} s)", flush=True)
        print("     own step sped up (new stance rad/s): " + "; ".join(rng), flush=True)


class Family:
    """The mixed planner's descent designs at (small, 0.362 m) taken from the crouched family (``--plan``)."""

    def __init__(self, slope=SLOPE, pure=False, above=None, band_from=BAND_FROM, searched=True):
        self.slope, self.pure, self.above = slope, pure, above
        self.band_from, self.searched = band_from, searched
        self.design, self.paced, self.junctions = MS.stair_design, MS._paced, MS._junctions
        self.near, self.wide, self.cands = MS._neighbour_steps, MS._wide_steps, MS._step_candidates
        self.rates = collections.defaultdict(list)  # step k -> new stance rates of the states it started from

    def stair_design(self, model_name, rise, tread, **kw):
        top = 0.0 if self.above is None else self.above + 1e-9  # --above: the table's rows above it
        if rise < top and model_name.split("~")[0] == NAME and int(round(tread * 1000)) == MM:
            return design(rise, self.slope, self.band_from, self.searched)
        return self.design(model_name, rise, tread, **kw)

    def paced_(self, model, rise, tread, options, theta_plus, dtheta_plus, arrival_rate):
        """``_paced`` with the family's gain (the uniform flight's ``paced_descent_step`` pace)."""
        from bipedlab.gaits.tzafestas import descent_step

        o = dict(options)
        gain = o.pop(SD.DESCENT_PACE, 1.0)
        omega = MS._design_cycle(model, rise, tread, o).omega
        pace = float(np.clip(omega / max(arrival_rate, 1e-3), 0.7, 1.4)) ** gain
        return descent_step(model, rise, theta_plus, dtheta_plus, tread=tread,
                            **{**o, "step_time": o["step_time"] * pace})

    def candidates(self, model, rises, tread, designs, k, r, state):
        out = self.cands(model, rises, tread, designs, k, r, state)
        self.rates[k].append(float(out[0].dtheta[0]))
        return out

    def install(self):
        MS.stair_design, MS._paced = self.stair_design, self.paced_
        if self.above is None:  # one family: no junctions (with --above the table's, above it)
            MS._junctions = lambda *a: ()
        MS._step_candidates = self.candidates
        if self.pure:
            MS._neighbour_steps = lambda *a, **k: []
            MS._wide_steps = lambda *a, **k: []

    def remove(self):
        MS.stair_design, MS._paced, MS._junctions = self.design, self.paced, self.junctions
        MS._step_candidates, MS._neighbour_steps, MS._wide_steps = self.cands, self.near, self.wide


def plan(a, model):
    from stair_checks import walk_plan
    from test_stair_designs import _check_walk

    for s in seeds(a.seeds):
        rises = MS.random_staircase(NAME, TREAD, a.steps, seed=s, sign=-1, deepest=a.deepest)
        fam = Family(a.slope, a.pure, a.above, a.band_from, not a.band_only)
        p, refused, cpu, b = plan_cold(model, rises, TREAD, a.retry_budget, fam)
        allr = [v for k in fam.rates for v in fam.rates[k]]
        fast = max(fam.rates, key=lambda k: max(fam.rates[k])) if fam.rates else None
        rates = (f"starts' new stance median {np.median(allr):.2f}, fastest {max(allr):.2f} (step {fast}, "
                 f"{rises[fast - 1]:.4f} -> {rises[fast]:.4f} m)" if allr else "no steps")
        head = (f"seed {s} to {a.deepest:g} m ({a.steps} stairs{', pure' if a.pure else ''}"
                f"{'' if a.above is None else f', family from {a.above:g} m'}): ")
        if refused is not None:
            words = str(refused)
            print(head + f"REFUSED ({cpu:.1f} s, {b.spent} new): {words[:260]}", flush=True)
        else:
            fam.install()  # the walk reads the plan's tables only; installed for symmetry of the lookups
            fam.remove()
            try:
                m = _check_walk(walk_plan(model, p, rises, TREAD), rises, tread=TREAD, model=model)
                walk = "walks clean: " + ", ".join(f"{k} {float(v):.4f}" for k, v in m.items())
            except AssertionError as e:
                walk = f"walk FAILS: {str(e)[:200]}"
            print(head + f"accepted ({cpu:.1f} s, {b.spent} new); {walk}", flush=True)
        print(f"    searches: {' '.join(searches(b))}; {rates}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", action="store_true")
    ap.add_argument("--plan", action="store_true")
    ap.add_argument("--rises", default="-0.01,-0.02,-0.03,-0.04,-0.045,-0.05,-0.055,-0.06,-0.065,-0.07,"
                    "-0.075,-0.08")
    ap.add_argument("--steps", type=int, default=None, help="stairs (rows: 20; plan: 50)")
    ap.add_argument("--slope", type=float, default=SLOPE)
    ap.add_argument("--deepest", type=float, default=-0.06)
    ap.add_argument("--seeds", default="7,5,2,0")
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--pure", action="store_true")
    ap.add_argument("--band-from", type=float, default=BAND_FROM, help="the band rows from this rise (m) down")
    ap.add_argument("--band-only", action="store_true", help="the band rows alone, -0.01 ... -0.08 m")
    ap.add_argument("--above", type=float, default=None,
                    help="the family only at rises at or below this (m); the table's rows above it")
    a = ap.parse_args()
    model = models.get(NAME)
    if a.rows:
        a.steps = a.steps or 20
        return rows(a, model)
    a.steps = a.steps or 50
    return plan(a, model)


if __name__ == "__main__":
    main()
