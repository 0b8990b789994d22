"""Does a crouched family over the whole descent range walk tzafestas-small's random descents (D170)?

    python benchmarks/crouch_walk_probe.py --rows [--rises=-0.01,...,-0.08] [--steps 20] [--band-only]
    python benchmarks/crouch_walk_probe.py --plan --deepest=-0.06 --seeds 0-9 [--steps 50]
           [--retry-budget N] [--band-only] [--table]
    python benchmarks/crouch_walk_probe.py --model tzafestas-human --tread 0.533 --rows --table
           --rises=-0.06,...,-0.11 (the table's rows' cycles, D174)

The family: ``stair_designs.CROUCHED_FAMILY`` (``crouched_design``: D92 (crouch)'s -0.07 m row with its stance
knee moved along the periodic step's band, 0.008 rad per mm of rise, from -0.06 m down; rows found by D92's
search above it). ``--band-only``: the band rows alone over the whole range (every 5 mm of -0.01 ... -0.08 m,
the -0.07 m row's stance knee k(h) = 0.8969 + 0.008 * 1000 * (-0.07 - h)), swapped into ``CROUCHED_FAMILY``
for the run: D170's first measurement.

``--rows``: per rise, the family's periodic step (``walking_cycle``: omega before the touchdown, the new
stance leg's rate after it, D98's predictor, the rate D137/D150/D168 name), its uniform flight of
``--steps`` stairs from the crouched start (``stair_designs.simulate_design``: CT lambda = 150, the exact
model, mu = 0.66;
``walk_margin``, clean or its first violation), and its own step from its periodic state with every rate
scaled by ``fast_descent_probe.SCALES`` (the posture kept: the clean range in the new stance rate, as D168
measured the table's rows).

``--plan``: ``random_staircase("tzafestas-small", 0.362, steps, seed=s, sign=-1, deepest=D,
family="crouched")`` (the same rises as without the family down to -0.07 m, the table's deepest row, below
which the table draws none) planned cold by ``mixed_staircase_gait(..., family="crouched")`` under the
planner's default budget unless ``--retry-budget`` (``--table``: the table's designs, as main plans it, for
the baseline). An accepted plan is walked and checked on the trajectory (tests/stair_checks.walk_plan,
tests/test_stair_designs._check_walk), as tests/test_mixed_*.py do. Printed per seed: accepted (walks clean
or how it fails) or refused (its words), CPU seconds, new simulated steps, each search's reach
(``mixed_region.searches``) and the new stance rates the steps the search built started from (median, the
fastest and where; of a refused plan, the start states of the last two steps it built, D174). ``--model`` /
``--tread`` (D174): another biped's family (``CROUCHED_FAMILY`` keyed by (model, tread)); ``--rows --table``:
the table's designs at those rises (``stair_design(..., bands=False)``, as a mixed plan looks them up) instead
of the family's; ``--plan --table --family-draws``: the table's designs on the family's draws (between its
shallowest row and ``--deepest``: the human's family starts at -0.015 m, the table's draws at -0.01 m). A
probe, not a test; CPU seconds indicative (2 shared cores), counts deterministic.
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
BASE_RISE = -0.07  # m: the DEEP_DESCENTS row the band rows are made from (its branch end)
KNEE = SD.DESCENT_SEARCHED.index("stance_knee")
SLOPE = 0.008  # rad per mm of rise: the periodic step's band (D85), as D92 moved its -0.07 m row


def _use(name, tread):
    """The biped and tread the probe runs at (module-wide, as the band rows and the plans read them)."""
    global NAME, TREAD, MM
    NAME, TREAD, MM = name, float(tread), int(round(float(tread) * 1000.0))


def band_row(h, slope=SLOPE):
    """The -0.07 m crouched row at rise ``h`` (m), its stance knee moved along the band."""
    x = np.asarray(SD.DEEP_DESCENTS[(NAME, MM)][BASE_RISE][0], float).copy()
    x[KNEE] += slope * 1000.0 * (BASE_RISE - h)
    return x


class BandOnly:
    """``CROUCHED_FAMILY`` at (small, 0.362 m) replaced by the band rows every 5 mm of -0.01 ... -0.08 m."""

    def __init__(self):
        self.kept = SD.CROUCHED_FAMILY[(NAME, MM)]

    def install(self):
        SD.CROUCHED_FAMILY[(NAME, MM)] = {round(float(h), 4): (tuple(band_row(h)), None)
                                          for h in np.arange(-0.01, -0.0801, -0.005)}

    def remove(self):
        SD.CROUCHED_FAMILY[(NAME, MM)] = self.kept


class Rates:
    """``_step_candidates`` wrapped: the new stance rate of every state a step of the plan started from."""

    def __init__(self, inner=None):
        self.inner, self.cands, self.rates = inner, MS._step_candidates, collections.defaultdict(list)

    def candidates(self, model, rises, tread, designs, k, r, state):
        out = self.cands(model, rises, tread, designs, k, r, state)
        self.rates[k].append(float(out[0].dtheta[0]))
        return out

    def install(self):
        if self.inner is not None:
            self.inner.install()
        MS._step_candidates = self.candidates

    def remove(self):
        MS._step_candidates = self.cands
        if self.inner is not None:
            self.inner.remove()


def rows(a, model):
    from bipedlab.control.computed_torque import torso_vertical_outputs
    from bipedlab.sim.simulate import InitialState

    what = "the table's designs" if a.table else "the crouched family"
    print(f"{what}{' (band rows only)' if a.band_only else ''}, {NAME} at {TREAD} m, "
          f"CT lambda = 150, exact model, mu = 0.66")
    for h in [float(v) for v in a.rises.split(",")]:
        try:
            o = (SD.stair_design(NAME, h, TREAD, bands=False) if a.table
                 else SD.crouched_design(NAME, h, TREAD))
        except ValueError as e:
            print(f" {h:+.4f} m: {e}", flush=True)
            continue
        try:
            c = MS._design_cycle(model, h, TREAD, {k: v for k, v in o.items() if k != SD.DESCENT_PACE})
        except ValueError:
            c = None
        t0 = time.process_time()
        head = f" {h:+.4f} m (knee {o.get('stance_knee', 0.0):.4f}): "
        if c is None:
            print(head + "no periodic step", flush=True)
            continue
        head += f"omega {c.omega:.3f}, new stance {float(c.dtheta_plus[0]):.3f} rad/s; "
        try:
            r = SD.simulate_design(model, h, TREAD, o, steps=a.steps)
            m, fv = SD.walk_margin(r, h, TREAD, a.steps), first_violation(r)
            walk = (f"{a.steps}-stair flight: {'clean' if SD.clean(r, h) else 'NOT clean'}, margin {m:.3f}, "
                    f"{len(r.impacts)} impacts" + ("" if fv is None else f", first {fv[0]} at {fv[1]:.2f} s"))
        except (ValueError, ArithmeticError) as e:
            walk = f"flight not built: {str(e)[:120]}"
        # its own step from its periodic state, every rate scaled (the clean range in the new stance rate)
        flight, outputs, gain = (h,) * 4, torso_vertical_outputs(model), o.get(SD.DESCENT_PACE, 1.0)
        rng = []
        for sc in SCALES:
            dth = sc * np.asarray(c.dtheta_plus)
            st = InitialState(np.asarray(c.theta_plus), dth, 0, (0.0, 0.0))
            try:
                t = paced_table(model, h, o, c.theta_plus, dth, sc * c.omega, c.omega, gain, tread=TREAD)
            except ValueError:
                rng.append(f"{float(dth[0]):.2f} none")
                continue
            r1, m1 = one_step(model, flight, TREAD, outputs, t, st, 1)
            fv = first_violation(r1)
            rng.append(f"{float(dth[0]):.2f} " + ("clean" if m1 is not None else fv[0] if fv
                                                  else failed(r1, flight, 1)))
        print(head + walk + f" ({time.process_time() - t0:.1f} s)", flush=True)
        print("     own step sped up (new stance rad/s): " + "; ".join(rng), flush=True)


def plan(a, model):
    from stair_checks import walk_plan
    from test_stair_designs import _check_walk

    family = None if a.table else "crouched"
    for s in seeds(a.seeds):
        if a.table and not a.family_draws:
            rises = MS.random_staircase(NAME, TREAD, a.steps, seed=s, sign=-1, deepest=a.deepest)
        else:
            rises = MS.random_staircase(NAME, TREAD, a.steps, seed=s, sign=-1, deepest=a.deepest,
                                        family="crouched")
        probe = Rates(BandOnly() if a.band_only else None)
        p, refused, cpu, b = plan_cold(model, rises, TREAD, a.retry_budget, probe, family)
        allr = [v for k in probe.rates for v in probe.rates[k]]
        fast = max(probe.rates, key=lambda k: max(probe.rates[k])) if probe.rates else None
        rates = (f"starts' new stance median {np.median(allr):.2f}, fastest {max(allr):.2f} (step {fast}, "
                 f"{rises[fast - 1]:.4f} -> {rises[fast]:.4f} m)" if allr else "no steps")
        head = (f"seed {s} to {a.deepest:g} m ({a.steps} stairs, {'table' if a.table else 'crouched'}"
                f"{', band rows only' if a.band_only else ''}): ")
        if refused is not None:
            print(head + f"REFUSED ({cpu:.1f} s, {b.spent} new): {str(refused)[:300]}", flush=True)
            for k in sorted(probe.rates)[-2:]:  # the steps it stopped at: their start states' new stance
                v = sorted(set(round(x, 3) for x in probe.rates[k]))
                print(f"    step {k} ({rises[k - 1]:.4f} -> {rises[k]:.4f} m): {len(v)} start states, new "
                      f"stance {v[0]:.2f}-{v[-1]:.2f} rad/s (median {np.median(v):.2f})", flush=True)
        else:
            try:
                m = _check_walk(walk_plan(model, p, rises, TREAD), rises, tread=TREAD, model=model)
                walk = "walks clean: " + ", ".join(f"{k} {float(v):.4f}" for k, v in m.items())
            except AssertionError as e:
                walk = f"walk FAILS: {str(e)[:200]}"
            print(head + f"accepted ({cpu:.1f} s, {b.spent} new); {walk}", flush=True)
        print(f"    searches: {' '.join(searches(b))}; {rates}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", action="store_true", help="the family's rows: rates, flights, clean ranges")
    ap.add_argument("--plan", action="store_true", help="random descents planned with the family and walked")
    ap.add_argument("--rises", default=",".join(f"{-0.01 - 0.0025 * i:g}" for i in range(29)))
    ap.add_argument("--steps", type=int, default=None, help="stairs (--rows: 20; --plan: 50)")
    ap.add_argument("--deepest", type=float, default=-0.06)
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--retry-budget", type=int, default=None)
    ap.add_argument("--band-only", action="store_true", help="the band rows alone, -0.01 ... -0.08 m")
    ap.add_argument("--table", action="store_true",
                    help="--plan with the table's designs (main's plan); --rows: the table's designs' cycles")
    ap.add_argument("--family-draws", action="store_true",
                    help="--plan --table: the family's draws (its shallowest row to --deepest), D174")
    ap.add_argument("--model", default=NAME, help="the biped (D174: tzafestas-human)")
    ap.add_argument("--tread", type=float, default=TREAD, help="its tread (m)")
    a = ap.parse_args()
    _use(a.model, a.tread)
    model = models.get(NAME)
    if a.rows:
        a.steps = a.steps or 20
        band = BandOnly() if a.band_only else None
        if band is not None:
            band.install()
        try:
            return rows(a, model)
        finally:
            if band is not None:
                band.remove()
    a.steps = a.steps or 50
    return plan(a, model)


if __name__ == "__main__":
    main()
