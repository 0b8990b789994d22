"""The "deep" tier of a mixed staircase's plan: a descent step searched for the state the biped is in.

A random descent over the small biped's whole range (-0.07 ... -0.01 m, docs/decisions.md D81 (mixdeep))
jumps by several centimetres between stairs, up and down. After such a jump the tabulated shapes,
re-anchored at the post-impact state (:func:`~bipedlab.gaits.tzafestas.descent_step`), put the foot
down on the stance tread before its nose, scuff the nose or slip: they were designed for the periodic
step of their own rise. This tier searches the held descent step's own parameters for the actual
post-impact state instead: the swing knee's bend at touchdown, the step time, the swing's and the
stance knee's fractions of it, the swing knee's lift and its instant, the stance knee's bend at
touchdown and the instant it starts yielding (:data:`DEEP_NAMES`). The held touchdown posture is
the actual rise's (Tzafestas et al. 1996 §4.3: the height difference measured each step), the torso
vertical (§4.3 (ii)), and every candidate is simulated for the step from the state on the nominal
model and kept only if clean (the mixed plan's check: admissible impact, Chevallereau et al. 2004
eq. (20), (23), no contact event, the foot on its tread and clear of every edge).

The search is a seeded random search in the box :data:`DEEP_LO` ... :data:`DEEP_HI`, preceded by the
sets that covered the most measured refusals (:data:`DEEP_COVER`): it stops at :data:`DEEP_ENOUGH`
clean steps or after :data:`DEEP_DRAWS` draws. What the plan then ranks and backtracks over is the
mixed plan's (:func:`~bipedlab.gaits.mixed_staircase._mixed_search`); the tier is tried only in the
retry of a plan refused without it, so a plan that walked before is unchanged bit for bit. Since D141
(descbrake), in a staircase of descents only of a biped keyed in :data:`BRAKE_CALM` (tzafestas-human), the
deep and joint retries also brake before a deep stair (:func:`braking`, :func:`brakes`). Since D150
(placebrake), in a staircase of descents only deeper than its verified random descents (:data:`PLACE_BELOW`,
tzafestas-human), where no draw is clean the tier draws again with the foot put further along the tread
(:data:`PLACE_OFFSETS`, :func:`place_offsets`): a longer stride, Raibert's foot placement.
"""

from __future__ import annotations

import itertools

import numpy as np

#: What building a drawn step may raise from an unusual state (as the mixed plan's ``_FAILURES``, D67).
_FAILURES = (ValueError, ArithmeticError, np.linalg.LinAlgError)

#: The held descent step's parameters the tier searches (:func:`~bipedlab.gaits.tzafestas.descent_step`).
DEEP_NAMES = ("swing_knee", "step_time", "swing_fraction", "knee_fraction", "knee_lift", "lift_fraction",
              "stance_knee", "yield_fraction")
#: The box the random draws come from: the descent table's rows span swing knee 0.08-0.14 rad, step time
#: 0.35-0.48 s, knee fraction 0.5-0.8, stance knee 0-0.9 rad, yield 0-0.36; after a jump the clean steps
#: were slower (0.7-1.1 s, the knee yielding over the whole step; D81), hence the wider box.
DEEP_LO = (0.06, 0.35, 0.35, 0.5, 0.6, 0.3, 0.0, 0.0)
DEEP_HI = (0.3, 1.2, 0.7, 1.2, 1.6, 0.55, 1.1, 0.8)
#: Tried first: the draw of a 500-draw search in the box that was clean from the most (8 of 9) states
#: the tabled plan refused the uniform random descents over -0.07 ... -0.01 m at (seeds 0-9, D81).
DEEP_COVER = (
    (0.279, 1.005, 0.391, 0.893, 1.207, 0.52, 0.568, 0.49),
)
#: The tier stops at this many clean steps (the backtracking's alternatives) or this many random draws.
DEEP_ENOUGH, DEEP_DRAWS = 3, 60
#: The deep retry's budget (simulated steps a stair; the tabled search's is ``SIM_BUDGET``, 40): the
#: searched steps cost up to ``DEEP_DRAWS`` each.
DEEP_BUDGET = 150
#: Over consecutive deep stairs the biped gathers speed (arriving at 2.9 rad/s after -0.057 m against the
#: -0.06 m cycle's 2.27), and from a fast arrival no step is clean: the stance foot slips 2-30 ms after
#: the impact (400 draws, none clean; D81). So the deep retry ranks a clean step arriving faster than
#: ``DEEP_CALM`` (rad/s) lower, by ``DEEP_HASTE`` (of the support margin, in tenths of the weight) per
#: rad/s, and a deep step arriving faster than ``DEEP_FASTEST`` does not count as one of the tier's clean.
DEEP_CALM, DEEP_HASTE, DEEP_FASTEST = 2.2, 5.0, 2.5
#: Where the tier is tried: the (model, tread in mm) it was measured at; tzafestas-human at 0.533 m since
#: D116 (humanmix) (its random descents had no retry: a refused one was refused at once, 0 of the budget
#: spent), with the small biped's box and rates (its rows' shapes the local draws' centres).
#: D147 (tiers): tzafestas-small at 0.40 m and tzafestas-human at 0.60 m with ``WIDE_TIER`` (its comment:
#: what was measured; seeds 3 and 6 of the 0.40 m descents to -0.06 m and 5 and 9 of the 0.60 m ones to
#: -0.11 m plan by this retry). D157 (spantiers): the spans ``WIDE_TIER`` keys between rows, (model, lower,
#: upper tread in mm), every tread strictly inside (``mixed_staircase.tier_keyed``); its local draws' centres
#: there the blend's rows (``mixed_staircase.tier_rises``). At the sampled treads no plan of the spans'
#: descents was this retry's; at 0.402 m (small, near the span's end) seeds 1, 5 to -0.06 m were (1610, 1263).
DEEP_TIER = {("tzafestas-small", 362), ("tzafestas-human", 533), ("tzafestas-small", 400),
             ("tzafestas-human", 600),
             ("tzafestas-small", 400, 420), ("tzafestas-human", 533, 560), ("tzafestas-human", 560, 600)}


def _rows(model_name, tread):
    """The shapes of the tabulated descents (each row, and the branch rows of D63) as vectors of
    :data:`DEEP_NAMES`: the centres of the tier's local draws."""
    from .mixed_staircase import tier_rises
    from .stair_designs import BAND_BRANCHES, DESCENT_BRANCHES, _options, stair_design

    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    band = BAND_BRANCHES.get((name, mm), set())
    shapes = [stair_design(model_name, r, tread, branches=False) for r in tier_rises(model_name, tread)]
    shapes += [_options(row, -1.0) for key, rows in DESCENT_BRANCHES.get((name, mm), {}).items()
               if key not in band for row, _ in rows.values()]  # fmt: skip
    return np.array([[o.get(n, 0.0) for n in DEEP_NAMES] for o in shapes])


#: The local draws' spread: each parameter of a tabulated row scaled by 1 + this times a standard normal
#: draw, the step time by a uniform draw of :data:`DEEP_PACES` (the tabulated shapes re-anchored walk
#: only paced, D44, and after a jump the clean steps were the slow ones, D81).
DEEP_SPREAD, DEEP_PACES = 0.12, (0.8, 2.0)


def deep_options(k, rises, model_name="tzafestas-small", tread=0.362):
    """The parameter sets the tier tries for step ``k`` of the staircase ``rises``, in order: the cover's,
    then :data:`DEEP_DRAWS` random draws seeded by the step and its two rises (a plan is reproducible),
    alternately about a tabulated row (:data:`DEEP_SPREAD`, :data:`DEEP_PACES`) and uniform in the box."""
    seed = (k, int(round(rises[k] * 1e4)), int(round(rises[k - 1] * 1e4)) if k else 0)
    rng = np.random.default_rng([abs(s) for s in seed])
    rows = _rows(model_name, tread)
    for x in DEEP_COVER:
        yield dict(zip(DEEP_NAMES, (float(v) for v in x), strict=True))
    for i in range(DEEP_DRAWS):
        yield drawn(rng, rows, i, DEEP_SPREAD, DEEP_PACES)


def drawn(rng, rows, i, spread, paces) -> dict:
    """Draw ``i`` of a held descent step's parameters from ``rng``: odd draws uniform in the box
    (:data:`DEEP_LO` ... :data:`DEEP_HI`), even ones about a tabulated row of ``rows`` (each value times
    1 + ``spread`` N(0, 1), the step time times U(``paces``)), the stance knee within what a posture takes."""
    if i % 2:
        x = rng.uniform(DEEP_LO, DEEP_HI)
    else:
        x = rows[rng.integers(len(rows))] * (1.0 + spread * rng.standard_normal(len(DEEP_NAMES)))
        x[1] *= rng.uniform(*paces)
        x = np.clip(x, 0.0, None)
        x[6] = min(x[6], 1.2)  # the stance knee within what a posture takes
    return dict(zip(DEEP_NAMES, (float(v) for v in x), strict=True))


def deep_tried(model, rises, tread, j, th, dth, arrival, try_table, state=None, try_next=None, brake=False):
    """Step j (a descent after a descent) searched from its post-impact state ``th, dth``: the tried
    candidates as ``try_table(table)`` returns them ((table, result, margin or None); result None: could
    not be simulated), drawn until :data:`DEEP_ENOUGH` are clean and arrive no faster than
    :data:`DEEP_FASTEST`. ``arrival``: the stance rate before the impact that left the state (the plan's
    context). Given ``state`` (step j's :class:`~bipedlab.sim.simulate.InitialState`) and ``try_next``
    (``try_next(table, state)``: step j + 1 simulated, (result, margin or None)), each clean step is
    also scored by the step after it (:func:`_leaves`): one that leaves no clean next step among the
    next rise's own design and :data:`LOOK_DRAWS` draws ranks after every one that does. With ``brake``
    (D141: a staircase of descents only, :func:`braking`) and the stair after step j deep
    (:func:`brakes`), a clean draw counts towards :data:`DEEP_ENOUGH` only where it lands calm
    (:func:`calm`)."""
    from .tzafestas import descent_step

    tried, clean = [], 0
    braked = brake and brakes(rises, j)
    # D150 (placebrake): where no draw is clean, the placing draws (the foot put further along the tread)
    placing = [(d, itertools.islice(deep_options(j, rises, model.name, tread), len(DEEP_COVER) + PLACE_DRAWS))
               for d in place_offsets(model.name, rises, tread)]
    for offset, options in [(0.0, deep_options(j, rises, model.name, tread)), *placing]:
        if offset and clean:
            break
        for opts in options:
            try:
                table = descent_step(model, rises[j], th, dth, tread=tread + offset, **opts)
            except _FAILURES:  # no held touchdown posture with these knees at this rise, a singular start
                continue
            t = try_table(table)
            if t[1] is None:
                continue
            if t[2] is not None and try_next is not None and not _leaves(model, rises, tread, j, t[1], state,
                                                                         try_next):
                t = (t[0], t[1], t[2] - DEAD_END)
            tried.append(t)
            clean += (t[2] is not None and t[2] > -DEAD_END / 2 and not hasty(t[1])
                      and not (braked and not calm(model, tread, t[1])))
            if clean >= DEEP_ENOUGH:
                break
    return tried


#: D150 (placebrake): the stride offsets (m, the foot put that much further along the lower tread than its
#: foothold: foot placement, Raibert's speed handle; Tzafestas et al. 1996 §4.3's touchdown posture) of the
#: placing draws, and their number (after the cover). Where no deep draw at the stride ``tread`` is clean,
#: the deep tier draws again at the first offset, and at the next only where that one found none clean
#: either (as measured; review11). A longer stride lands the new stance leg faster (+0.06-0.07 rad/s a cm,
#: paired draws) but the step after it slower (median 5.49 -> 5.24 rad/s at +0.04 m), its draws clean as
#: often (25 -> 27 %); from the 7-8 rad/s states of a refusal next to nothing is clean at any offset.
PLACE_OFFSETS, PLACE_DRAWS = (0.04, 0.06), 20
#: Where the placing draws are tried, by (model, tread in mm): in a staircase of descents only with a stair
#: deeper than this (m; the random descents verified before D150, so every plan of those is unchanged).
#: tzafestas-human at 0.533 m: its 50 uniform descents to -0.085 m plan at 9 of seeds 0-9 (8 with D141's
#: braking alone: seed 5 newly, by the deep retry, 2702 new steps of 7500; 7 refused at step 25, not the
#: budget), to -0.09 m at 6 (as before). Not the small biped (measured, D150): to -0.06 m 7 of 10 (seed 2
#: newly), but to -0.0575 m 4 (5 without: seeds 5 and 9 lost, 1 gained).
PLACE_BELOW = {("tzafestas-human", 533): -0.08}


def place_offsets(model_name, rises, tread):
    """The placing draws' offsets for ``rises`` (D150): :data:`PLACE_OFFSETS` in a staircase of descents
    only at a (model, tread) of :data:`PLACE_BELOW` with a stair deeper than its entry; else none."""
    below = PLACE_BELOW.get(_tier_key(model_name, tread))
    if below is None or not len(rises) or not all(r < 0.0 for r in rises) or not min(rises) < below - 1e-9:
        return ()
    return PLACE_OFFSETS


#: The draws of the next step a deep step's lookahead tries (:func:`_leaves`), and the rank (support
#: margin, tenths of the weight) a deep step leaving none loses.
LOOK_DRAWS, DEAD_END = 6, 100.0


def _leaves(model, rises, tread, j, r, state, try_next):
    """Whether step j's clean result ``r`` leaves a clean step j + 1: the next rise's own design
    re-anchored, else one of :data:`LOOK_DRAWS` of the tier's draws (True where no step j + 1 is a
    descent: the plan's own candidates decide)."""
    from ..sim.simulate import InitialState
    from .stair_designs import stair_design
    from .tzafestas import descent_step

    if j + 1 >= len(rises) or rises[j + 1] >= 0.0:
        return True
    imp = r.impacts[0]
    th, dth = model.relabel(imp.theta, imp.dtheta_plus)
    nxt = InitialState(np.asarray(th), np.asarray(dth), 1 - state.stance, tuple(imp.foot))
    try:
        own = [{k: v for k, v in stair_design(model.name, rises[j + 1], tread).items() if k != "start_rate"}]
    except ValueError:
        own = []
    draws = deep_options(j + 1, rises, model.name, tread)
    for opts in (*own, *(next(draws) for _ in range(LOOK_DRAWS))):
        try:
            table = descent_step(model, rises[j + 1], th, dth, tread=tread, **opts)
        except _FAILURES:  # as in deep_tried
            continue
        out = try_next(table, nxt)
        if out[1] is not None:
            return True
    return False

def haste(result):
    """The deep retry's penalty on a clean step ``result`` that arrives fast (:data:`DEEP_CALM`)."""
    return DEEP_HASTE * max(0.0, float(result.impacts[0].dtheta_minus[0]) - DEEP_CALM)


def hasty(result):
    """Whether a clean step ``result`` arrives faster than :data:`DEEP_FASTEST`: in the deep retry, a step
    whose clean candidates all do also gets the deep tier (a slower one, to brake)."""
    return float(result.impacts[0].dtheta_minus[0]) > DEEP_FASTEST


#: D141 (descbrake), after D138 (brake): in a staircase of descents only (:func:`braking`), the deep and joint
#: retries brake onto a stair whose next is deeper than ``BRAKE_BELOW`` (m; ``DEEP_BELOW``'s -0.045): that
#: step's clean candidates are ranked by the new stance leg's rate after their landing, slowest first
#: (:func:`rank_key`), and where every one lands faster than the model's :data:`BRAKE_CALM` the deep tier is
#: drawn too, its draws counting as clean only below it. The refused steps D137 probed came after one or
#: two deep stairs from a state whose new stance leg turned at 7-8 rad/s, where next to no held descent
#: step is clean.
BRAKE_BELOW = -0.045
#: The new stance leg's rate (rad/s) a braked landing is calm below, by (model, tread in mm): where the deep
#: tier's draws from the state a landing leaves stop being clean. Keyed for tzafestas-human at 0.533 m only:
#: 7.0 (D141's bins, -0.085 m seeds 5 and 7: clean 1.4-2.1 % of the draws from 6.5-7 rad/s, none of 13 453
#: from 7-7.75; D137's seed 1 at -0.09 m had 1.0 % at 7-7.5, none above); its 50 uniform descents to
#: -0.085 m plan at 8 of seeds 0-9 with it (seed 8 newly, by the deep retry, 3891 new steps of 7500), 7
#: without; every plan of its verified ranges (-0.08 m uniform at 50 and 100 stairs, 1 cm walks to -0.06 m)
#: is the plain search's, so unmoved. Not the small biped (362): at 7.0 rad/s (its bins: clean 3.6-4.3 %
#: below 7, 0.3-0.5 % at 7-8, none above) -0.06 m plans at 8 of 10 (0 and 2 newly; 5 and 7 refused), but
#: -0.0575 m at 4 (5 on main) and the verified -0.055 m at 9: seed 8 refused, its braked deep retry sent
#: back to step 34 by the whole-plan walk, then the budget spent (D141).
BRAKE_CALM = {("tzafestas-human", 533): 7.0}


def landing_rate(model, result):
    """The new stance leg's rate (rad/s) just after the impact that ends ``result``: the relabelled
    ``dtheta_plus[0]`` (D98 (deep05)'s predictor of a clean step after a deep stair)."""
    imp = result.impacts[0]
    return float(model.relabel(imp.theta, imp.dtheta_plus)[1][0])


def _tier_key(model_name, tread):
    return model_name.split("~")[0], int(round(tread * 1000.0))


def braking(model_name, rises, tread):
    """Whether the deep and joint retries of ``rises`` brake (D141): a staircase of descents only (every
    rise below zero) at a (model, tread in mm) of :data:`BRAKE_CALM`. A staircase with a climb keeps those
    retries as they were, so the both-signs retries that share its budget (D120, D127, D135) are unmoved."""
    return _tier_key(model_name, tread) in BRAKE_CALM and len(rises) > 0 and all(r < 0.0 for r in rises)


def brakes(rises, j):
    """Whether a braking retry brakes step j's landing: the stair after it deeper than :data:`BRAKE_BELOW`."""
    return j + 1 < len(rises) and rises[j + 1] < BRAKE_BELOW


def calm(model, tread, result):
    """Whether the clean step ``result`` lands calm: the new stance leg slower than :data:`BRAKE_CALM`."""
    return landing_rate(model, result) <= BRAKE_CALM[_tier_key(model.name, tread)]


def rank_key(model, t):
    """A braked step's rank for its clean candidate ``t`` ((table, result, margin)): the slowest landing
    first, the support margin breaking ties."""
    return landing_rate(model, t[1]), -t[2]
