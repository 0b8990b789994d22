"""Sliding mode against computed torque on 10 cm stairs under uncertainty (Tzafestas abstract, §4.3).

The abstract: sliding mode is better "in all cases", stairs included; §4.3 runs the stairs
under computed torque only. These rows of ``tzafestas-stairs`` climb the small biped up 10 cm
stairs (the stair gait of :func:`bipedlab.gaits.tzafestas.stair_gait`, torso leaning) with the
nominal-model CT and the sliding mode (bounds at the level, Table III's e_l = 0.10, e_d = 0.20)
on the plants of ``tzafestas-uncertainty-sweep``: at each level its four corners and seeded
draws (:func:`bipedlab.studies.tzafestas_smc.random_plant`).
"""

from __future__ import annotations

import numpy as np

from .. import models
from ..gaits.tzafestas import stair_gait
from ..models.uncertainty import perturb
from ..scenario import DEFAULT_STAIR_TREAD, TZAFESTAS_STAIRS
from ..sim import simulate
from ..terrain import Stairs

RISE = 0.10


def climb_plant(plant, kind, levels, stairs, estimate_name="tzafestas-small"):
    """Climb ``stairs`` stairs with the controller ``kind`` (None: CT; "all": SMC) on ``plant``."""
    from .tzafestas_smc import controller

    est = models.get(estimate_name)
    opts = dict(TZAFESTAS_STAIRS[estimate_name])
    tread = opts.pop("tread", DEFAULT_STAIR_TREAD)
    plan = stair_gait(est, RISE, tread=tread, **opts)
    terrain = Stairs(rise=RISE, tread=tread, start=0.2, count=stairs + 2)
    ctrl = controller(kind, est, plan, levels)
    r = simulate(plant, ctrl, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=stairs, mu=0.66,
                 contact="record")  # fmt: skip
    return r


def stairs_rows(res, quick, progress=None):
    """Rows: per level, stairs climbed by CT and SMC on each plant, and the errors where both climb."""
    from .tzafestas_smc import LEVELS, PATTERNS, TABLE_III

    levels = (0.45,) if quick else LEVELS
    plants = [("heavy", None), ("random", 0)] if quick else [(p, None) for p in PATTERNS] + [
        ("random", s) for s in range(2)]  # fmt: skip
    n = 3 if quick else 10
    est = models.get("tzafestas-small")
    lost, worse, both_climb = 0, 0, 0
    for box_name, lengths in (("sweep's box", dict(e_l=TABLE_III["e_l"], e_d=TABLE_III["e_d"])),
                              ("masses and inertias only", dict(e_l=0.0, e_d=0.0))):  # fmt: skip
        a, b, c = _box_rows(res, est, levels, plants, n, box_name, lengths, progress)
        lost, worse, both_climb = lost + a, worse + b, both_climb + c
    res.add("stairs: plants CT climbs and SMC does not (all levels, both boxes)", 0, lost, "plants")
    res.add("stairs: plants both climb where SMC's error is not below CT's", 0, worse, "plants",
            f"of {both_climb}")  # fmt: skip
    return lost, worse


def _box_rows(res, est, levels, plants, n, box_name, lengths, progress):
    from .tzafestas import stairs_climbed
    from .tzafestas_smc import random_plant

    lost, worse, both_climb = 0, 0, 0
    for lv in levels:
        box = dict(lengths, e_m=lv, e_I=lv)
        out = {"CT": [], "SMC": []}
        errs = []
        for pattern, seed in plants:
            plant = perturb(est, **box, pattern=pattern) if seed is None else random_plant(est, box, seed)
            what = pattern if seed is None else f"draw {seed}"
            if callable(progress):
                progress(f"stairs, e = {lv:g}, {what}")
            got = {}
            for label, kind in (("CT", None), ("SMC", "all")):
                r = climb_plant(plant, kind, box, n)
                k = stairs_climbed(r, RISE)
                t_end = r.impacts[1].time if len(r.impacts) >= 2 else None
                got[label] = (k, r.average_tracking_error(t_max=t_end) if t_end else float("nan"))
                out[label].append(f"{what} {k}")
            if got["CT"][0] >= n and got["SMC"][0] < n:
                lost += 1
            if got["CT"][0] >= n and got["SMC"][0] >= n:
                both_climb += 1
                errs.append((got["CT"][1], got["SMC"][1]))
                worse += got["SMC"][1] >= got["CT"][1]
        res.add(f"stairs climbed of {n}, {box_name}, e = {lv:g}: CT; SMC (per plant)",
                "SMC better in all cases (abstract)",
                f"CT: {', '.join(out['CT'])}; SMC: {', '.join(out['SMC'])}", "stairs",
                f"small biped, 10 cm; e_l = {lengths['e_l']:g}, e_d = {lengths['e_d']:g}")  # fmt: skip
        if errs:
            e = np.array(errs)
            res.add(f"stairs, {box_name}, e = {lv:g}: CT / SMC error, first two steps, plants both climb",
                    "> 1",
                    f"{np.min(e[:, 0] / e[:, 1]):.3g} to {np.max(e[:, 0] / e[:, 1]):.3g}", "",
                    f"{len(errs)} plants; mean CT {e[:, 0].mean():.4g}, "
                    f"SMC {e[:, 1].mean():.4g} rad")  # fmt: skip
    return lost, worse, both_climb
