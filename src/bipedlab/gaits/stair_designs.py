"""In-motion stair designs per rise: a table, its interpolation and the search that fills it.

The stair gait (:func:`bipedlab.gaits.tzafestas.stair_gait`) lands with the swing hip falling and
the foot arriving down and back, so that the impact is admissible (Chevallereau et al. 2004,
eq. (20); Tzafestas et al. 1996, §4.3 (iii)). Its defaults are one design, for 10 cm stairs. Here
a few of its parameters (:data:`SEARCHED`) are searched per rise, warm-started from the
neighbouring rise (continuation outward from 0.10 m), to maximise the worst margin of a short
simulation of the nominal model under computed torque (:func:`walk_margin`). The designs found
are stored in :data:`STAIR_TABLE`, keyed by (model, rise rounded to 1 cm, tread); between two
tabulated rises the parameters are interpolated linearly, outside the tabulated range a rise is
refused with the range named (:func:`stair_design`). ``benchmarks/stair_designs.py`` recomputes
the table (:func:`search_table`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import _validation as check

#: The parameters of :func:`~bipedlab.gaits.tzafestas.stair_gait` searched per rise; the others
#: keep their 10 cm values (:data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`).
#: ``reach`` (m) is added to the tread the touchdown posture is designed for (:func:`stair_posture`):
#: the foot lands in motion, when it meets the tread, not at the designed posture, so the stride
#: of the limit cycle differs from the designed one by an amount that grows with the rise.
SEARCHED = ("lean", "torso_lean", "stance_rate", "hip_rate", "dip", "retract", "start_rate",
            "knee_fraction", "step_time", "reach")
#: Initial simplex steps of the search, one per searched parameter (rad, rad/s, 1, s, m).
_STEPS = (0.02, 0.05, 0.15, 0.4, 0.03, 0.04, 0.1, 0.04, 0.02, 0.005)

#: What the table assumes: computed torque at this bandwidth on the exact model, this friction.
BANDWIDTH, MU = 150.0, 0.66
#: Steps of the simulation that scores a design (the starting step and three steady ones).
SCORE_STEPS = 8
#: Largest stride error on the limit cycle (m): the feet drift this much per stair.
STRIDE_TOLERANCE = 0.002
#: Steps of the walk a found design must also make to be tabulated.
VERIFY_STEPS = 60
#: A design is kept when its worst margin (:func:`walk_margin`) is at least this.
MIN_MARGIN = 0.05
#: Above this margin, a smaller torso lean is preferred to a larger margin (Tzafestas §4.3 (ii)
#: keeps the torso vertical; the least lean that works is the next best).
_ENOUGH = 0.3
_LEAN_WEIGHT = 0.1

#: (model, rise in cm, tread in mm) -> the searched parameters (:data:`SEARCHED` order, rounded
#: to 4 decimals) and the worst margin (:func:`walk_margin`) of their 60-step verification walk. Filled by
#: ``benchmarks/stair_designs.py`` (continuation 5 mm apart, 600 simulations a search): 0.05 and
#: 0.07-0.09 m scored on 8 steps; 0.11 m on 12 (``--score-steps 12``: on 8 the continuation does
#: not reach it); 0.06 m on 12 steps from the 0.07 m design (on 8 it slipped in the 60-step walk).
#: At 0.10 m the table keeps :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN` (margin 0.2305): the
#: search's 0.10 m design scores 0.2376 with 0.576 rad of lean instead of 0.58, but lifts the
#: trailing foot at 0.97 cm/s, below the 1 cm/s the 10 cm acceptance test asks. 0.04 and 0.12 m:
#: no design found (below MIN_MARGIN after every restart).
STAIR_TABLE: dict = {
    ("tzafestas-small", 5, 362):
        ((0.2892, 0.3527, 1.4506, -2.523, 0.5117, 0.1296, 1.0865, 0.6582, 0.4745, 0.0167), 0.1744),
    ("tzafestas-small", 6, 362):
        ((0.2817, 0.4006, 1.651, -2.7189, 0.4134, 0.1422, 1.1171, 0.5363, 0.4819, 0.0181), 0.1819),
    ("tzafestas-small", 7, 362):
        ((0.2819, 0.4244, 1.4257, -2.8928, 0.421, 0.1587, 1.1671, 0.5584, 0.4656, 0.0118), 0.074),
    ("tzafestas-small", 8, 362):
        ((0.2748, 0.4374, 1.1731, -2.8574, 0.4176, 0.1399, 1.1436, 0.5627, 0.4787, 0.0066), 0.1983),
    ("tzafestas-small", 9, 362):
        ((0.2613, 0.4386, 0.9053, -3.3779, 0.451, 0.1495, 1.0801, 0.5588, 0.5178, 0.0033), 0.2502),
    ("tzafestas-small", 10, 362):  # STAIR_DESIGN itself
        ((0.219, 0.58, 1.8737, -4.6044, 0.1747, 0.268, 1.0793, 0.6832, 0.518, 0.0), 0.2305),
    ("tzafestas-small", 11, 362):
        ((0.2007, 0.6038, 1.9453, -4.9439, 0.222, 0.2741, 1.0625, 0.6585, 0.5162, -0.015), 0.2197),
}


def _key(model_name, rise, tread):
    return (model_name.split("~")[0], int(round(rise * 100.0)), int(round(tread * 1000.0)))


def tabulated(model_name, tread):
    """The tabulated rises (m, ascending) for ``model_name`` at ``tread``."""
    name, _, mm = _key(model_name, 0.0, tread)
    return sorted(k[1] / 100.0 for k in STAIR_TABLE if k[0] == name and k[2] == mm)


def _range_words(model_name, tread):
    rises = tabulated(model_name, tread)
    base = model_name.split("~")[0]
    if not rises:
        none = f"no stair design is tabulated at tread {tread} m"
        return f"{base} at mu = {MU} ({none}){_elsewhere(base, tread, '; tabulated: ')}"
    climbs = f"climbs {rises[0]:.2f}-{rises[-1]:.2f} m at tread {tread} m"
    return f"{base} at mu = {MU} ({climbs}){_elsewhere(base, tread, '; also tabulated: ')}"


def _elsewhere(base, tread, lead):
    """``lead`` + 'tread T m: rises a-b m, ...' for the model's other treads, or ''."""
    mm = int(round(tread * 1000.0))
    others = sorted({k[2] for k in STAIR_TABLE if k[0] == base and k[2] != mm})
    words = []
    for t in others:
        r = sorted(k[1] / 100.0 for k in STAIR_TABLE if k[0] == base and k[2] == t)
        words.append(f"tread {t / 1000.0:g} m: rises {r[0]:.2f}-{r[-1]:.2f} m")
    return f"{lead}{', '.join(words)}" if words else ""


def stair_design(model_name, rise, tread) -> dict:
    """The stair gait's options for ``rise``: the table's entry, or the linear interpolation of two.

    Raises
    ------
    ValueError
        If ``rise`` is outside the tabulated range, or between two tabulated rises that are not
        1 cm apart (a gap where the search found no design), naming the range.
    """
    h = check.finite("stair_height", rise)
    d = check.positive("stair_tread", tread)
    rises = tabulated(model_name, d)
    eps = 1e-9
    if h < 0.0:
        raise ValueError(f"rise {h:g} m (stairs down) is beyond {_range_words(model_name, d)}: "
                         f"no in-motion descent design was found")  # fmt: skip
    if not rises or h < rises[0] - eps or h > rises[-1] + eps:
        raise ValueError(f"rise {h:g} m is beyond {_range_words(model_name, d)}")
    k = int(np.searchsorted(rises, h - eps))
    name = model_name.split("~")[0]
    hi = rises[k]
    if abs(hi - h) < eps or k == 0:
        return _options(STAIR_TABLE[_key(name, hi, d)][0])
    lo = rises[k - 1]
    if hi - lo > 0.0101:
        raise ValueError(f"rise {h:g} m falls in a gap of the designs ({lo:.2f} to {hi:.2f} m) of "
                         f"{_range_words(model_name, d)}")  # fmt: skip
    a = (h - lo) / (hi - lo)
    x_lo, x_hi = (np.asarray(STAIR_TABLE[_key(name, r, d)][0]) for r in (lo, hi))
    x = (1 - a) * x_lo + a * x_hi
    return _options(x)


def _options(x) -> dict:
    return {k: float(v) for k, v in zip(SEARCHED, x, strict=True)}


def staircase_gait(model, rises, tread, **overrides):
    """The stair gait for a flight of ``rises`` (one per stair), at the table's design for the rise.

    A uniform flight is :func:`~bipedlab.gaits.tzafestas.stair_gait` at :func:`stair_design`'s
    options; ``overrides`` replace them (a study's or a user's gait options).

    Raises
    ------
    ValueError
        If a rise is outside the tabulated range (naming the range), or the rises differ: a
        mixed staircase. Each design's reference starts from its own limit cycle's post-impact
        state; started instead from the neighbouring rise's (0.09/0.10 m alternating, or rising
        by 5 mm a stair), the stance foot slipped within 2 to 5 steps, so mixed flights are refused.
    """
    from .tzafestas import stair_gait

    rises = tuple(check.finite(f"rises[{k}]", r) for k, r in enumerate(rises))
    if len(set(rises)) > 1:
        raise ValueError(f"stair_height {', '.join(f'{r:g}' for r in rises)}: a mixed staircase has no "
                         f"in-motion stair design (each is designed for one rise; the transitions between "
                         f"them slip); {_range_words(model.name, tread)}, one rise per flight")  # fmt: skip
    opts = {**model_options(model.name), **stair_design(model.name, rises[0], tread), **overrides}
    return stair_gait(model, rises[0], tread=tread + opts.pop("reach", 0.0), **opts)


# -- the search -----------------------------------------------------------------------------------
def simulate_design(model, rise, tread, options, *, steps=SCORE_STEPS, mu=MU):
    """Climb (or descend) ``steps`` stairs of ``rise`` with the stair gait at ``options`` (CT, exact model).

    Returns the :class:`~bipedlab.sim.result.Result` (contact="record": every violation logged).
    """
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..terrain import Staircase
    from .tzafestas import stair_gait

    opts = {**model_options(model.name), **dict(options)}
    plan = stair_gait(model, rise, tread=tread + opts.pop("reach", 0.0), **opts)
    ct = ComputedTorque(model, plan.reference, bandwidth=BANDWIDTH, outputs=plan.outputs, blend=plan.blend)
    # The first riser 0.2 m ahead of the stance foot, as Scenario's stairs.
    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=0.2)
    return simulate(model, ct, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=steps, mu=mu,
                    contact="record")  # fmt: skip


_VIOLATIONS = ("SLIP", "LIFTOFF", "SCUFF", "PENETRATION", "INADMISSIBLE_IMPACT", "TRIP")


def walk_margin(result, rise, tread, steps, mu=MU) -> float:
    """Worst margin of a simulated stair walk: positive only if every step is as designed.

    The smallest of: the impacts' Chevallereau eq. (20) margins (impulse cone margins / 10 N s,
    trailing-foot lift-off velocity / 1 cm/s); the support phases' friction and normal-force
    margins (mu F_n - |F_t| and F_n, / 10 % of the weight: with contact="record" the foot is held
    through a violation, so these stay defined, and negative, where it would slip or lift off);
    and the stride on the limit cycle (the mean of the last three steps, which must be the tread
    within :data:`STRIDE_TOLERANCE`, as a fraction of it). Each touchdown must be one stair of
    ``rise``; a scuff, penetration or trip event costs 0.1 each. A walk that ends before
    ``steps`` (a fall, a trip) scores -1 - (steps not made) + tanh(that margin) / 2.
    """
    imps = [i for i in result.impacts if abs(i.step_height - rise) < 1e-6]
    if not imps:
        return -1.0 - float(steps)
    m_imp = min(min(i.margins[0] / 10.0, i.margins[1] / 10.0, i.margins[2] * 100.0) for i in imps)
    ft, fn = result.reaction[:, 0], result.reaction[:, 1]
    ok = np.isfinite(fn)
    w = 0.1 * result.total_mass * result.gravity
    m_sup = float(min(np.min(mu * fn[ok] - np.abs(ft[ok])), np.min(fn[ok]))) / w
    # The limit cycle's stride must be the tread: a stride off by d drifts the feet d per stair
    # towards a riser or a nose, which a long flight trips on (a 8 mm shortfall trips in 23 steps).
    stride = np.mean([i.step_length for i in imps[-3:]])
    m_stride = (STRIDE_TOLERANCE - abs(stride - tread)) / STRIDE_TOLERANCE
    m = float(min(m_imp, m_sup, m_stride))
    others = sum(len(result.events_of(k)) for k in ("SCUFF", "PENETRATION", "TRIP"))
    if others:
        m = min(m, 0.0) - 0.1 * others
    short = steps - len(imps) + (len(result.impacts) - len(imps))
    if short or not result.status.success:  # graded by what was made, so a search can climb out
        return -1.0 - float(short) + 0.5 * math.tanh(m)
    return m


def clean(result, rise) -> bool:
    """Every step one stair of ``rise``, every impact admissible, no contact violation recorded."""
    heights = all(abs(i.step_height - rise) < 1e-6 and i.admissible for i in result.impacts)
    return result.status.success and heights and not any(result.events_of(k) for k in _VIOLATIONS)


def _score(model, rise, tread, x, steps):
    """The search's objective (maximised): the worst margin, capped, less a torso-lean penalty."""
    try:
        r = simulate_design(model, rise, tread, _options(x), steps=steps)
    except ValueError:  # no touchdown posture or a parameter out of its domain
        return -10.0, -10.0
    m = walk_margin(r, rise, tread, steps)
    return min(m, _ENOUGH) - _LEAN_WEIGHT * abs(x[1]) * (m > 0), m


def _match_stride(model, rise, tread, x, steps, n, iters=6):
    """Secant on ``reach`` until the limit cycle's stride is the tread (a new rise's first-order effect)."""
    def err(reach):
        n[0] += 1
        y = x.copy()
        y[-1] = reach
        try:
            r = simulate_design(model, rise, tread, _options(y), steps=steps)
        except ValueError:
            return None
        imps = [i for i in r.impacts if abs(i.step_height - rise) < 1e-6][1:]
        return None if not imps else float(np.mean([i.step_length for i in imps[-3:]]) - tread)

    a, ea = x[-1], err(x[-1])
    if ea is None:
        return x
    b = a + 1.5 * ea  # the stride shortens about 1.5 mm per mm of reach (tzafestas-small, 10 cm)
    for _ in range(iters):
        eb = err(b)
        if eb is None or abs(eb) < 2e-4 or eb == ea:
            break
        a, ea, b = b, eb, b - eb * (b - a) / (eb - ea)
    x = x.copy()
    x[-1] = b if eb is not None else a
    return x


def search_design(model, rise, tread, warm, *, steps=SCORE_STEPS, maxiter=300):
    """Nelder-Mead over :data:`SEARCHED` from ``warm``; returns (x, worst margin, evaluations, seconds)."""
    from scipy.optimize import minimize

    t0 = time.perf_counter()
    best = {"f": -np.inf, "x": np.asarray(warm, float), "m": -np.inf}
    n = [0]
    warm = _match_stride(model, rise, tread, np.array(warm, float), steps, n)

    def f(x):
        n[0] += 1
        s, m = _score(model, rise, tread, x, steps)
        if s > best["f"]:
            best.update(f=s, x=np.array(x), m=m)
        return -s

    simplex = [np.asarray(warm, float)] + [np.asarray(warm, float) + np.eye(len(warm))[i] * _STEPS[i]
                                           for i in range(len(warm))]  # fmt: skip
    minimize(f, warm, method="Nelder-Mead",
             options=dict(initial_simplex=np.array(simplex), maxfev=maxiter, xatol=1e-3, fatol=1e-3))
    return best["x"], best["m"], n[0], time.perf_counter() - t0


def search_table(model, tread=0.362, *, rises=None, steps=SCORE_STEPS, maxiter=600, seed=None, log=print):
    """Continuation from 0.10 m outward over ``rises`` (default 5 mm apart): {key: (x, margin)}.

    ``seed`` = (rise, design): continue from that design instead (an entry of the table, to
    extend it); default (0.10, :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`). Each rise starts
    from the design of its neighbour towards the seed's rise; a direction stops at the first
    rise whose best design's margin is below :data:`MIN_MARGIN` (after further searches from each
    design found so far, nearest first). Whole centimetres are tabulated, if the design also walks
    :data:`VERIFY_STEPS` steps with every margin positive.
    """
    first = None
    from .tzafestas import STAIR_DESIGN

    if rises is None:
        rises = [round(0.005 * k, 3) for k in range(-20, 41)]  # continuation 5 mm apart
    h0, x10 = (0.10, [STAIR_DESIGN.get(k, 0.0) for k in SEARCHED]) if seed is None else seed
    x10 = list(x10)
    found = [(h0, x10)]  # (rise, design), for restarts
    up = sorted(r for r in rises if r >= h0)
    down = sorted((r for r in rises if r < h0), reverse=True)
    table = {}
    for branch in (up, down):
        warm = x10 if branch is up or first is None else first
        for rise in branch:
            if abs(rise) < 1e-9:
                continue  # level ground: not a stair
            x, m, n, dt = search_design(model, rise, tread, warm, steps=steps, maxiter=maxiter)
            log(f"rise {rise:+.3f} m: margin {m:.3f}, torso lean {x[1]:.3f} rad, {n} simulations, {dt:.1f} s")
            # Failing that, once more from each design found so far, nearest rise first.
            for h0, x0 in ([] if m >= MIN_MARGIN else sorted(found, key=lambda f: abs(f[0] - rise))):
                if x0 is warm:
                    continue
                y, my, n, dt = search_design(model, rise, tread, x0, steps=steps, maxiter=maxiter)
                log(f"    from the {h0:.3f} m design: margin {my:.3f}, {n} simulations, {dt:.1f} s")
                if my > m:
                    x, m = y, my
                if m >= MIN_MARGIN:
                    break
            if m < MIN_MARGIN:
                break
            if branch is up and rise == branch[0]:
                first = list(x)
            found.append((rise, list(x)))
            warm = found[-1][1]
            if abs(rise * 100.0 - round(rise * 100.0)) > 1e-6:
                continue  # a continuation point between two tabulated rises
            # Kept only if it also walks a long flight (the tests walk 20 steps), as tabulated.
            x4 = tuple(round(float(v), 4) for v in x)
            m_long = walk_margin(simulate_design(model, rise, tread, _options(x4), steps=VERIFY_STEPS),
                                 rise, tread, VERIFY_STEPS)  # fmt: skip
            log(f"    {VERIFY_STEPS} steps: margin {m_long:.3f}")
            if m_long > 0.0:
                table[_key(model.name, rise, tread)] = (x4, round(float(m_long), 4))
    return table


# -- designs beyond the first table (gaits/stair_envelope.py: other treads, tzafestas-human) -----------
def model_options(model_name) -> dict:
    """The stair gait's options that a model keeps fixed besides :data:`SEARCHED` (none by default)."""
    from .stair_envelope import MODEL_OPTIONS

    return dict(MODEL_OPTIONS.get(model_name.split("~")[0], {}))


from .stair_envelope import EXTRA_DESIGNS as _EXTRA  # noqa: E402

STAIR_TABLE.update(_EXTRA)
