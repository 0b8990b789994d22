"""Ramp designs: the held-posture walking family's settings searched per (biped, slope), walk-verified.

The ramp gait (:func:`bipedlab.planning.walk.plan_slope_walk`) is the planner's held-posture step
(Tzafestas et al. 1996 §4.1 (iii)) with the touchdown posture of eq. (60)-(61) carried onto the
ramp. One setting of the family does not walk every grade: going up, a symmetric held posture
loses more of the stance rate at each impact than the fall to the touchdown returns (the
step-to-step map g(omega) < omega at every rate, no fixed point, Chevallereau et al. 2004
eq. (22)); a forward torso lean moves the centre of mass ahead of the stance foot and the gravity
torque about it pays for the height. Going down, the margins of the simulated walk under the
sliding mode on Table III's corners bind (the torso-heavy corner's first impact).

So each (biped, slope in whole percent) has its own settings (:data:`RAMP_DESIGNS`), searched by
Nelder-Mead on the *simulated* walk's worst margin (:func:`ramp_margin`) over computed torque on
the exact model and the sliding mode on Table III's four corners (e_m = e_I = 0.45,
:data:`bipedlab.gaits.stair_envelope.CORNERS`), as the stair designs are
(:mod:`bipedlab.gaits.stair_envelope`), less a torso-lean penalty (the least lean that walks,
§4.3 (ii)). A ramp between two tabulated grades walks the settings interpolated; beyond the
table's range the planner refuses, naming the limit (:data:`RAMP_LIMITS`).
"""

from __future__ import annotations

import math

import numpy as np

#: The searched settings, in this order (keywords of :func:`~bipedlab.planning.walk.slope_design`).
SEARCHED = ("q_h", "q_k", "swing_time", "knee_time", "knee_lift", "lift_fraction", "stance_knee", "torso",
            "hip_raise", "start_knee")  # fmt: skip
_LO = np.array([0.2, 0.05, 0.18, 0.12, 0.2, 0.25, 0.0, -0.1, 0.0, 0.05])
_HI = np.array([0.8, 0.7, 0.6, 0.6, 1.6, 0.75, 0.4, 0.6, 0.4, 0.5])
_STEPS = np.array([0.04, 0.04, 0.03, 0.03, 0.1, 0.05, 0.03, 0.04, 0.03, 0.05])

#: The level-ground walking gait's settings (scenario.TZAFESTAS_WALK), the searches' first seed.
WALKING = dict(q_h=0.40, q_k=0.30, swing_time=0.24, knee_time=0.24, knee_lift=0.7, lift_fraction=0.5,
               stance_knee=0.0, torso=0.0, hip_raise=0.0, start_knee=0.2)  # fmt: skip

#: (model, slope in whole percent) -> (settings in :data:`SEARCHED` order, the cases that walk
#: 20 steps clean: "CT exact" and the corners of :data:`~bipedlab.gaits.stair_envelope.CORNERS`
#: under the sliding mode). Found by benchmarks/ramp_designs.py (:func:`search_ramp`; the grades
#: beyond +-5 % by continuation); see docs/planner.md "Ramps".
RAMP_DESIGNS: dict = {
    ("tzafestas-small", -10): (
        (0.37731, 0.3402, 0.27015, 0.27015, 0.46429, 0.5156, 0.0, -0.01967, 0.0, 0.242),
        ("CT exact", "heavy", "light")),
    ("tzafestas-small", -9): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", -8): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", -7): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", -6): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", -5): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", -4): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", -3): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", -2): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", -1): (
        (0.389, 0.30357, 0.24016, 0.24458, 0.53131, 0.51598, 0.02257, -0.04509, 0.0086, 0.21489),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 0): (
        (0.40184, 0.29648, 0.23787, 0.24388, 0.51285, 0.5057, 0.01128, 0.03881, 0.01247, 0.2087),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 1): (
        (0.40441, 0.29507, 0.23741, 0.24373, 0.50916, 0.50364, 0.00903, 0.05559, 0.01324, 0.20746),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 2): (
        (0.40698, 0.29365, 0.23695, 0.24359, 0.50547, 0.50158, 0.00677, 0.07237, 0.01401, 0.20622),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 3): (
        (0.40954, 0.29223, 0.2365, 0.24345, 0.50178, 0.49952, 0.00451, 0.08915, 0.01478, 0.20498),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 4): (
        (0.41211, 0.29082, 0.23604, 0.24331, 0.49809, 0.49747, 0.00226, 0.10593, 0.01556, 0.20374),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 5): (
        (0.41468, 0.2894, 0.23558, 0.24317, 0.4944, 0.49541, 0.0, 0.12271, 0.01633, 0.2025),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 6): (
        (0.40774, 0.34975, 0.23979, 0.21944, 0.55646, 0.52333, 0.0, 0.15872, 0.02738, 0.1794),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 7): (
        (0.47529, 0.33726, 0.28594, 0.3121, 0.79027, 0.54657, 0.00399, 0.28926, 0.0, 0.18909),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 8): (
        (0.47529, 0.33726, 0.28594, 0.3121, 0.79027, 0.54657, 0.00399, 0.28926, 0.0, 0.18909),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 9): (
        (0.47469, 0.35796, 0.28797, 0.31412, 0.79702, 0.54994, 0.00601, 0.33756, 0.00202, 0.19246),
        ("CT exact", "heavy", "light")),
    ("tzafestas-small", 10): (
        (0.51469, 0.35796, 0.28797, 0.31412, 0.79702, 0.54994, 0.00601, 0.33756, 0.00202, 0.19246),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -10): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -9): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -8): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -7): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -6): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -5): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", -4): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", -3): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", -2): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", -1): (
        (0.42245, 0.30745, 0.26056, 0.2442, 0.48759, 0.52298, 0.0, -0.03489, 0.01716, 0.20571),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 0): (
        (0.43712, 0.28031, 0.25471, 0.252, 0.54183, 0.50991, 0.00078, 0.08711, 0.01826, 0.17832),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 1): (
        (0.44005, 0.27488, 0.25353, 0.25356, 0.55268, 0.5073, 0.00094, 0.11152, 0.01847, 0.17284),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 2): (
        (0.44298, 0.26945, 0.25236, 0.25512, 0.56353, 0.50468, 0.0011, 0.13592, 0.01869, 0.16736),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 3): (
        (0.44591, 0.26403, 0.25119, 0.25668, 0.57437, 0.50207, 0.00126, 0.16032, 0.01891, 0.16189),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 4): (
        (0.44885, 0.2586, 0.25002, 0.25824, 0.58522, 0.49945, 0.00141, 0.18472, 0.01913, 0.15641),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 5): (
        (0.45178, 0.25317, 0.24885, 0.2598, 0.59607, 0.49684, 0.00157, 0.20912, 0.01935, 0.15093),
        ("CT exact", "heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-human", 6): (
        (0.44763, 0.27051, 0.24036, 0.27894, 0.54127, 0.52346, 0.0, 0.22556, 0.04113, 0.17121),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 7): (
        (0.451, 0.27723, 0.24788, 0.2745, 0.56633, 0.53599, 0.0, 0.25958, 0.04865, 0.18374),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 8): (
        (0.45913, 0.2845, 0.24606, 0.26998, 0.59491, 0.55028, 0.0, 0.29501, 0.05722, 0.19803),
        ("CT exact", "heavy", "light", "torso-heavy")),
}  # fmt: skip

#: model -> ((lowest slope, its next grade's reason), (highest slope, its next grade's reason)):
#: the walk-verified range of :data:`RAMP_DESIGNS` (CT exact, 20 steps) and why the next whole
#: percent is not in it ("not searched": the continuation stopped at +-10 %, issue 18's range).
RAMP_LIMITS: dict = {
    "tzafestas-small": (
        (-0.10, "not searched beyond -10 %"),
        (0.10, "not searched beyond +10 %"),
    ),
    "tzafestas-human": (
        (-0.10, "not searched beyond -10 %"),
        (0.08, "at +9 % no setting found walks CT exact (62 tried from the +8 % design): the periodic"
               " step exists, but no starting step from the upright posture reaches the first foothold"),
    ),
}  # fmt: skip

#: Friction coefficient of the designs (the papers' walks).
MU = 0.66
#: Least swing-foot height above the ramp through mid-swing (m) that the margin grades against.
CLEARANCE = 0.005


def settings_of(x) -> dict:
    return {k: float(v) for k, v in zip(SEARCHED, x, strict=True)}


def vector_of(settings) -> np.ndarray:
    return np.array([float({**WALKING, **settings}[k]) for k in SEARCHED])


def tabulated(name):
    """The whole-percent grades tabulated for ``name``, as slopes (sorted)."""
    return sorted(k[1] / 100.0 for k in RAMP_DESIGNS if k[0] == name)


def ramp_settings(name, slope):
    """The tabulated settings at ``slope``, interpolated linearly between whole percents; None
    outside the tabulated range (or where the two neighbours are not adjacent percents)."""
    pcts = sorted(k[1] for k in RAMP_DESIGNS if k[0] == name)
    if not pcts:
        return None
    x = 100.0 * float(slope)
    if x < pcts[0] - 1e-9 or x > pcts[-1] + 1e-9:
        return None
    lo = max(p for p in pcts if p <= x + 1e-9)
    hi = min(p for p in pcts if p >= x - 1e-9)
    if hi - lo > 1:
        return None
    a, b = np.array(RAMP_DESIGNS[(name, lo)][0]), np.array(RAMP_DESIGNS[(name, hi)][0])
    w = 0.0 if hi == lo else (x - lo) / (hi - lo)
    return settings_of((1.0 - w) * a + w * b)


def walks_on(name, slope):
    """The cases (``"CT exact"`` and corner names) measured to walk the whole percent nearest
    ``slope`` cleanly (:data:`RAMP_DESIGNS`); () where untabulated."""
    entry = RAMP_DESIGNS.get((name, int(round(100.0 * float(slope)))))
    return () if entry is None else tuple(entry[1])


def swing_clearance(result, terrain):
    """Least swing-foot height (m) above ``terrain`` through each step's middle 70 % (the feet's
    contacts excluded), on the simulated trajectory; +inf if no step has 10 samples."""
    foot = np.asarray(result.foot)[:, :2] + result.swing_foot_offsets()
    gap = np.asarray(terrain.height(foot[:, 0]), dtype=float)
    gap = foot[:, 1] - gap
    step = np.asarray(result.step)
    keep = np.zeros(len(foot), dtype=bool)
    for k in range(result.n_steps):
        rows = np.flatnonzero(step == k)
        if rows.size >= 10:
            keep[rows[0] + int(0.15 * rows.size) : rows[-1] - int(0.15 * rows.size)] = True
    return float(np.min(gap[keep])) if keep.any() else math.inf


_VIOLATIONS = ("slip", "liftoff", "scuff", "penetration", "trip")


def clean(result, steps) -> bool:
    """``steps`` touchdowns, every impact admissible, no slip, lift-off, scuff, penetration or trip."""
    made = bool(result.status.success) and result.n_steps >= steps and len(result.impacts) >= steps
    return made and result.all_impacts_admissible() and not any(result.events_of(k) for k in _VIOLATIONS)


def ramp_terms(result, slope, mu=MU) -> dict:
    """The terms of :func:`ramp_margin` by name (each >= 0 met), on the simulated walk."""
    from ..terrain import Slope
    from .planner import _local

    imps = list(result.impacts)
    out = {}
    if imps:
        out["impact cone (eq. (20))"] = min(min(i.margins[0], i.margins[1]) for i in imps) / 10.0
        out["trailing-foot lift-off (eq. (23))"] = min(i.margins[2] for i in imps) * 100.0
    ft, fn = _local(float(slope), result.reaction[:, 0], result.reaction[:, 1])
    ok = np.isfinite(fn)
    w = 0.1 * result.total_mass * result.gravity
    out["friction in support"] = float(np.min(mu * fn[ok] - np.abs(ft[ok]))) / w if ok.any() else -1.0
    out["no lift-off in support"] = float(np.min(fn[ok])) / w if ok.any() else -1.0
    out["swing-foot clearance"] = swing_clearance(result, Slope(float(slope))) / CLEARANCE - 1.0
    return out


def ramp_margin(result, slope, steps, mu=MU) -> float:
    """Worst margin of a simulated ramp walk: positive only if every step is clean.

    The smallest of (:func:`ramp_terms`): the impacts' Chevallereau eq. (20), (23) margins in the
    ramp's frame (impulse cone margins / 10 N s, trailing-foot lift-off velocity / 1 cm/s); single
    support's friction and normal-force margins in the ramp's frame (mu F_n - |F_t| and F_n, / 10 %
    of the weight; contact="record" keeps them defined, and negative, through a violation); the
    swing foot's height above the ramp through mid-swing over :data:`CLEARANCE`, less one. A slip,
    lift-off, scuff, penetration or trip event recorded makes it <= 0 and costs 0.1 each; a walk
    short of ``steps`` scores -1 - (steps not made) + tanh(margin) / 2.
    """
    if not result.impacts:
        return -1.0 - float(steps)
    m = float(min(ramp_terms(result, slope, mu).values()))
    # The monitors' own verdicts too: a slip flagged between logged samples (the human biped's
    # +6 % on the torso-light corner: two slips while the logged reaction kept 0.14 of margin).
    others = sum(len(result.events_of(k)) for k in _VIOLATIONS)
    if others:
        m = min(m, 0.0) - 0.1 * others
    short = steps - len(result.impacts)
    if short > 0 or not result.status.success:
        return -1.0 - float(max(short, 0)) + 0.5 * math.tanh(m)
    return m


def binding(result, slope, mu=MU) -> str:
    """The term of :func:`ramp_terms` that binds (its name and value), or the walk's end."""
    if result is None:
        return "the planner refuses the settings"
    terms = ramp_terms(result, slope, mu)
    k = min(terms, key=terms.get)
    return f"{k} {terms[k]:+.2f}"


def cases(model):
    """(label, plant, smc) walked: CT on the exact model, the sliding mode on Table III's corners."""
    from ..gaits.stair_envelope import CORNERS, corner_plant

    return [("CT exact", model, False)] + [(f"SMC {p}", corner_plant(model, p), True) for p in CORNERS]


def simulate_plan(model, wp, *, plant=None, smc=False, steps=20, mu=MU):
    """Walk the planned ramp walk ``wp`` (designed on ``model``) on ``plant``: computed torque, or
    the sliding mode with Table III's bounds (``smc``), bandwidth 150, contact="record"."""
    from ..control import ComputedTorque, SlidingMode
    from ..sim import simulate

    law = SlidingMode if smc else ComputedTorque
    ctrl = law(model, wp.reference, bandwidth=150.0, outputs=wp.outputs)
    return simulate(model if plant is None else plant, ctrl, initial=(wp.theta0, wp.dtheta0),
                    terrain=wp.terrain, steps=steps, mu=mu, contact="record")  # fmt: skip


def case_margins(model, slope, settings, *, steps=20, which=None):
    """{label: (ramp margin, clean, result)} of ``settings`` on each of :func:`cases` (or ``which``);
    a plan the planner refuses gives every case -2 - steps (and result None)."""
    from .planner import PlanRefused
    from .walk import plan_slope_walk

    which = which or cases(model)
    try:
        wp = plan_slope_walk(model, slope, steps=steps + 2, mu=MU, **settings)
    except (PlanRefused, ValueError):
        return {label: (refused_grade(model, slope, settings, steps), False, None) for label, _, _ in which}
    out = {}
    for label, plant, smc in which:
        try:
            r = simulate_plan(model, wp, plant=plant, smc=smc, steps=steps)
        except ValueError:  # an impossible start (the bent swing foot below a steep ramp)
            out[label] = (-2.0 - steps, False, None)
            continue
        out[label] = (ramp_margin(r, slope, steps), clean(r, steps), r)
    return out


def refused_grade(model, slope, settings, steps):
    """Below every walk's score, graded by the periodic step's design (its margin, or how close
    its step-to-step map came to a fixed point) so that a search can climb out of a refusal."""
    from .planner import PlanRefused, planner_for
    from .walk import slope_design

    opts = {k: v for k, v in {**WALKING, **settings}.items() if k != "start_knee"}
    try:
        g = slope_design(planner_for(model, MU), slope, grade=True, **opts)
    except (PlanRefused, ValueError):
        g = -6.0
    if g >= 0.0:  # the periodic step is fine: the starting step or a transition refused
        g = 0.0
    return -2.0 - float(steps) + 0.2 * math.atan(g)


#: The objective's cap on each case's margin and the torso lean's price (per rad, once positive).
_CAP = 1.0
_LEAN_WEIGHT = 0.1


def objective(model, slope, x, *, steps=12, which=None):
    """The search's score (maximised): the worst case's margin (capped) plus a twentieth of their
    mean, less the torso lean's price once the worst is positive; and the worst margin itself."""
    x = np.clip(np.asarray(x, dtype=float), _LO, _HI)
    got = case_margins(model, slope, settings_of(x), steps=steps, which=which)
    ms = [min(m, _CAP) for m, _, _ in got.values()]
    worst = min(ms)
    score = worst + np.mean(ms) / 20.0 - _LEAN_WEIGHT * abs(x[SEARCHED.index("torso")]) * (worst > 0)
    return float(score), float(worst)


def search_ramp(model, slope, warm=None, *, steps=12, maxiter=150, which=None, log=None):
    """Nelder-Mead over :data:`SEARCHED` maximising :func:`objective` from ``warm`` (settings or
    vector; default :data:`WALKING`). Returns (settings, score, worst margin, evaluations)."""
    from scipy.optimize import minimize

    x0 = vector_of(WALKING if warm is None else (warm if isinstance(warm, dict) else settings_of(warm)))
    best = [None, -np.inf, -np.inf]
    n = [0]

    def f(x):
        n[0] += 1
        s, w = objective(model, slope, x, steps=steps, which=which)
        if s > best[1]:
            best[:] = [np.clip(x, _LO, _HI), s, w]
            if log:
                log(f"{model.name} slope {slope:+.3f} eval {n[0]}: score {s:.3f} worst {w:.3f} "
                    f"x {np.round(best[0], 4).tolist()}")  # fmt: skip
        return -s

    simplex = np.vstack([x0] + [np.clip(x0 + e * _STEPS, _LO, _HI) for e in np.eye(len(x0))])
    opts = dict(maxiter=maxiter, maxfev=maxiter, xatol=1e-3, fatol=1e-4, initial_simplex=simplex)
    minimize(f, x0, method="Nelder-Mead", options=opts)
    return settings_of(best[0]), best[1], best[2], n[0]
