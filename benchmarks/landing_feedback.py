"""The stair climbs with landing-point feedback: the table of docs/planner.md "Landing-point feedback".

    python benchmarks/landing_feedback.py [--quick] [--stairs 200] [--atlas]

For each biped and tabulated tread, every tabulated rise and the midpoints between neighbours
(``--quick``: tzafestas-small at 0.362 m, whole centimetres): the feedback plan
(``gaits.landing.landing_gait``: u*, the grid's start, the nominal 60-stair margin, seconds), 20
stairs under the sliding mode at Table III's four corners (e_m = e_I = 0.45), ``--stairs`` on the
exact model under computed torque (lambda = 150, mu = 0.66), with the foot's place on its tread
after stair 20 relative to u*. ``--atlas``: the step-to-step map with feedback at each whole
centimetre (tzafestas-small): spectral radius, u's row multiplier, the offsets that climb.
"""

import argparse
import time

import numpy as np

from bipedlab import models
from bipedlab.gaits import landing as LD
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE


def rises_of(name, tread, quick):
    rises = SD.tabulated(name, tread)
    if quick:
        return rises
    mids = [round(0.5 * (a + b), 4) for a, b in zip(rises[:-1], rises[1:], strict=True) if b - a < 0.0101]
    return sorted(rises + mids)


def climbs(args):
    sets = [("tzafestas-small", 0.362)]
    if not args.quick:
        sets += [("tzafestas-human", 0.533), ("tzafestas-small", 0.42)]
    for name, tread in sets:
        M = models.get(name)
        for rise in rises_of(name, tread, args.quick):
            t0 = time.perf_counter()
            try:
                _, des = LD.landing_gait(M, rise, tread)
            except ValueError as e:
                print(f"{name} {tread} {rise:.3f}: refused ({e})", flush=True)
                continue
            built = time.perf_counter() - t0
            corners = []
            for label, plant, smc in SE.cases(M)[1:]:
                r = LD.simulate_landing(M, rise, tread, plant=plant, smc=smc, steps=20)
                if SD.clean(r, rise) and len(r.impacts) >= 20:
                    corners.append(label.split()[-1])
            r = LD.simulate_landing(M, rise, tread, steps=args.stairs)
            ok = SD.clean(r, rise) and len(r.impacts) >= args.stairs
            e = 1e3 * (LD.landing_offsets(r, tread)[20:] - des.target)
            spread = f"{e.min():+.2f} .. {e.max():+.2f} mm" if e.size else "-"
            print(f"{name} {tread} {rise:.3f}: u* {des.target:.4f} ({des.target_from}, {des.anchor}), "
                  f"nominal "
                  f"margin {des.nominal_margin:.3f}, {built:.1f} s; CT exact {args.stairs} stairs "
                  f"{'clean' if ok else f'NOT clean ({len(r.impacts)} steps)'}, u - u* after 20: {spread}; "
                  f"SMC 45 %: {', '.join(corners) or 'none'}", flush=True)  # fmt: skip


def atlas():
    from bipedlab.analysis.poincare import analyze
    from bipedlab.control import ComputedTorque
    from bipedlab.terrain import Stairs

    M = models.get("tzafestas-small")
    for rise in SD.tabulated(M.name, 0.362):
        plan, des = LD.landing_gait(M, rise, 0.362)
        ct = ComputedTorque(M, plan.reference, bandwidth=150.0, outputs=plan.outputs)
        res = analyze(plant=M, controller=ct, initial=(plan.theta0, plan.dtheta0), mu=0.66,
                      terrain=Stairs(rise=rise, tread=0.362, start=LD.START, count=21), control_period=0.002,
                      substep=0.0005, steps=(1e-4, 1e-5, 1e-6))  # fmt: skip
        t = res.extras["tread_offset"]
        print(f"{rise:.2f} m: {res.verdict}, spectral radius {res.spectral_radius:.3f}, "
              f"u row {t['multiplier']:.3f}, drift {1e3 * t['drift']:+.4f} mm/stair, "
              f"climbs from u in [{t['window'][0]:.3f}, {t['window'][1]:.3f}] m", flush=True)  # fmt: skip


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--stairs", type=int, default=200)
    ap.add_argument("--atlas", action="store_true")
    a = ap.parse_args()
    np.set_printoptions(precision=4)
    if a.atlas:
        atlas()
    else:
        climbs(a)
