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

Going down, the designs are of a second family (:func:`~bipedlab.gaits.tzafestas.descent_gait`:
the held touchdown one stair down, torso vertical, :data:`DESCENT_SEARCHED`), continued from level
ground, tabulated under negative rises; below -0.02 m with the stance knee bent at touchdown and
each steady step re-anchored and paced before the walk (:func:`anchored_descent`); strictly between
two tabulated descents of different searches, one end's row is replaced by a branch row continued
from the other's family (:data:`DESCENT_BRANCHES`, docs/decisions.md D63). A staircase of
differing rises is planned step by step on the nominal model before the walk
(:mod:`bipedlab.gaits.mixed_staircase`). Within 1 cm of level ground either way the designs are held
touchdowns (:data:`NEAR_LEVEL`, :func:`near_level_design`: a climb there is
:func:`~bipedlab.gaits.held_climb.held_climb_gait`), tabulated to the tenth of a millimetre
(docs/decisions.md D69 (lowsmall)).
"""

from __future__ import annotations

import math
import time
from functools import lru_cache

import numpy as np

from .. import _validation as check
from .tzafestas import _NO_CYCLE  # noqa: F401  (the missing cycles' cache, cleared by tests)

#: The parameters of :func:`~bipedlab.gaits.tzafestas.stair_gait` searched per rise; the others
#: keep their 10 cm values (:data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`).
#: ``reach`` (m) is added to the tread the touchdown posture is designed for (:func:`stair_posture`):
#: the foot lands in motion, when it meets the tread, not at the designed posture, so the stride
#: of the limit cycle differs from the designed one by an amount that grows with the rise.
SEARCHED = ("lean", "torso_lean", "stance_rate", "hip_rate", "dip", "retract", "start_rate",
            "knee_fraction", "step_time", "reach")
#: Initial simplex steps of the search, one per searched parameter (rad, rad/s, 1, s, m).
_STEPS = (0.02, 0.05, 0.15, 0.4, 0.03, 0.04, 0.1, 0.04, 0.02, 0.005)
#: A climb's row of 13 values searches the swing's timing too (docs/decisions.md D64 (tread30)): the
#: swing hip's rise (``swing_fraction`` of the step time) and the fall that brings the foot down
#: onto the tread (``descent`` = (start, end), fractions of the step time; the 10-value rows keep
#: :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`'s 0.6589 and (0.6822, 1.017)). An earlier fall meets the
#: tread sooner, a shorter stride: ``reach`` alone cannot shorten the in-motion stride to a 0.30 m
#: tread (the stance foot slips past ~0.02 m of it), the fall's timing can.
STRIDE_SEARCHED = ("swing_fraction", "descent_start", "descent_end")
_STRIDE_STEPS = (0.03, 0.03, 0.03)
#: A climb's row of 17 values searches the starting step's fall too (Fig. 8's step from the upright
#: posture: ``start_descent`` = (start, end) and its hip and knee overshoots, ``start_retract``,
#: ``start_knee_retract``): on the shortest treads its impact binds (the trailing foot grazes its tread).
START_SEARCHED = ("start_descent_start", "start_descent_end", "start_retract", "start_knee_retract")
_START_STEPS = (0.03, 0.03, 0.03, 0.03)
#: The parameters of :func:`~bipedlab.gaits.tzafestas.descent_gait` searched per rise going down
#: (held touchdown one stair down, torso vertical): the swing knee's bend at touchdown (the
#: stance leg's lean follows from the reach, :func:`~bipedlab.gaits.tzafestas.descent_lean`), step
#: time, the swing's and the stance knee's fractions of it, the swing knee's lift and its instant,
#: the starting posture's swing knee. A held touchdown lands where it is designed: no ``reach``.
#: ``stance_knee``: the stance knee's bend in the held posture (0 for the first designs, -0.01 and
#: -0.02 m; the deeper ones lower the hip over the step with it, docs/decisions.md D44).
#: ``yield_fraction``: of the step time, when that knee starts yielding (0: at the impact, as
#: every design to -0.04 m; the deeper ones wait until the swing foot is past the upper nose, D47).
#: A table row of 8 values is a design from before the delayed yield (``yield_fraction`` 0). A row
#: of 10 values carries its starting step's push too (``start_rate``, rad/s, :data:`DESCENT_PUSH`):
#: the designs below -0.08 m for ``tzafestas-human`` (docs/decisions.md D56), whose starting step from
#: the upright posture arrives too fast at the validated push (:func:`starting_push`) for the first
#: steady step to clear the nose; the others take that validated push.
DESCENT_SEARCHED = ("swing_knee", "step_time", "swing_fraction", "knee_fraction", "knee_lift",
                    "lift_fraction", "start_knee", "stance_knee", "yield_fraction")
#: The optional tenth value of a descent's row (and of its search vector, when the warm start has it).
DESCENT_PUSH = "start_rate"
#: The optional eleventh value (after the push): the starting posture's stance-knee bend (rad,
#: :func:`~bipedlab.gaits.tzafestas.crouched_posture`), a crouched start for the descents below -0.07 m
#: (docs/decisions.md D92 (crouch)); a row of 10 values or fewer starts upright (0).
DESCENT_CROUCH = "start_crouch"
#: The optional twelfth: the pacing's gain of the re-anchored steps (:func:`paced_descent_step`: the step
#: time times (omega / arrival rate) ** gain; 1 in a shorter row, as D44 paced them), D92 (crouch).
DESCENT_PACE = "pace_gain"
#: The options a descent's plan reads that are not :func:`~bipedlab.gaits.tzafestas.descent_gait`'s.
_PLAN_ONLY = (DESCENT_PACE,)
_DESCENT_STEPS = (0.03, 0.03, 0.05, 0.05, 0.1, 0.05, 0.05, 0.05, 0.05, 0.05)
#: The least swing-knee bend at touchdown a descent may be searched at (rad): a straight swing
#: leg is the edge of the reach, where the continuation to a deeper rise finds no posture.
_MIN_SWING_KNEE = 0.05
#: The level-ground walking design (tzafestas-small, tread 0.362 m) the descents are continued from:
#: :func:`~bipedlab.gaits.tzafestas.descent_gait` at a 1 mm rise walks with margin 0.19.
LEVEL_DESIGN = (0.20, 0.4, 0.6, 0.6, 0.7, 0.5, 0.2, 0.0)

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
    # Descents (DESCENT_SEARCHED): held touchdown one stair down, torso vertical, continued from
    # LEVEL_DESIGN 1 cm apart, scored on 10 steps and 3 on the periodic step, 200 simulations a search.
    ("tzafestas-small", -1, 362):
        ((0.0862, 0.3552, 0.5711, 0.5242, 0.8348, 0.4634, 0.441, 0.0), 0.3715),
    ("tzafestas-small", -2, 362):
        ((0.1121, 0.3577, 0.5562, 0.7267, 0.7735, 0.4587, 0.4803, 0.0), 0.3959),
    # The stance knee bent in the held posture (D44), walked re-anchored and paced (anchored_descent).
    # -0.04 m: from a start where the periodic step exists (stance knee 0.55, swing knee 0.10, step
    # time 0.45 s, knee lift 0.9 at 0.35 of the swing, start knee 0.7, docs/planner.md), Nelder-Mead
    # on the graded margin (graded_margin of the 10-step walk, then the nose clearance and 3 steps on
    # the periodic step), 60 simulations. -0.03 m: found by search_table from the -0.02 m entry (10
    # steps and 3 on the periodic step, 183 simulations). A -0.03 m design continued from -0.04 m
    # closes the gap between them (D47: 60 steps clean, margin 0.404; -0.035 m interpolated clean)
    # but replacing this row changes the mixed staircases of both signs D48 verified (seed 0's 50-step
    # flight is refused at step 33): it is the gap's branch row instead (DESCENT_BRANCHES, D63), used
    # only strictly between -0.04 and -0.03 m; likewise a -0.04 m one continued from -0.05 m.
    ("tzafestas-small", -3, 362):
        ((0.1063, 0.4179, 0.4335, 0.7859, 0.6666, 0.4195, 0.4831, 0.227), 0.1577),
    ("tzafestas-small", -4, 362):
        ((0.1232, 0.4423, 0.4023, 0.8081, 0.9141, 0.3519, 0.7229, 0.548), 0.4065),
    # -0.05 m and below (D47, descent3): the stance knee's yield delayed (yield_fraction, the ninth
    # value) until the swing foot is past the upper nose. -0.05 m: search_design from the -0.04 m entry
    # with the stance knee 0.7 and the yield at 0.3 of the step (10 steps and 3 on the periodic step,
    # 187 simulations); each deeper rise continued from the one above, 1 cm apart.
    ("tzafestas-small", -5, 362):
        ((0.084, 0.4224, 0.4391, 0.8321, 0.987, 0.3728, 0.8431, 0.6455, 0.3578), 0.4731),
    # -0.06 m: scored on 20 steps (on 10 the steady step's slip, from about step 15 on, is not seen):
    # a -0.055 m design from the -0.05 m one with step time 0.46 s and stance knee 0.72 (137
    # simulations, 60 steps clean, margin 0.480; not tabulated, whole centimetres only), then -0.06 m
    # from it with step time 0.44 s, stance knee 0.78, yield 0.4, swing knee 0.15 (137 simulations).
    ("tzafestas-small", -6, 362):
        ((0.1345, 0.4667, 0.4487, 0.7831, 1.1954, 0.3812, 0.9857, 0.7789, 0.3082), 0.4041),
    # -0.07 m (D56 (deep)): a row of 10 values, the tenth the starting step's push (start_rate, rad/s,
    # DESCENT_PUSH). From a scan of (stance knee, step time, push) where the periodic step exists
    # (-0.065 m: k 0.83, T 0.467, push 0.7 walks 20 steps clean, margin 0.226; -0.07 m: k 0.88,
    # T 0.475, push 0.65, margin -0.45), search_design scored on 20 steps and 3 on the periodic
    # step, 171 simulations; its steady step needs |F_t|/F_n up to 0.62 (mu = 0.66).
    ("tzafestas-small", -7, 362):
        ((0.1348, 0.4788, 0.4422, 0.7825, 1.2027, 0.3973, 1.1946, 0.8787, 0.3016, 0.6771), 0.1431),
}

# -- low stairs (docs/decisions.md D69 (lowsmall)): tzafestas-small at tread 0.362 m, |rise| < 0.05 m ------
# The in-motion climbs 0.01-0.04 m (rows of 17 values: SEARCHED, the swing's timing and the starting step's
# fall, D64), continued down from the 0.05 m row: 2.5 mm apart with the swing's timing searched (13 values,
# search_design, 12 steps scored) to 0.04 m (the branch row below), with the starting step's fall too (17) to
# 0.0375 m; then 1.25 mm apart scored on 20 steps (800 simulations a rise), where the torso lean falls from
# 0.30 to 0.04 rad at 0.03 m and to 0 (Tzafestas §4.3 (ii): vertical) from 0.0225 m on. The 0.04 m row is
# that low-lean family continued back up from 0.03 m (2.5 mm apart, 20 steps, 600 simulations a rise); the
# 0.01 m row, scored on 60 steps (climb_score(graded=True), 250 simulations), from the 20-step design (which
# slipped at step 53), then Nelder-Mead (150 simulations, half the simplex steps) on the worst of its own
# 60-step margin and the 20-step margins of its interpolations at 1/4, 1/2, 3/4 of the way to the 0.02 m
# row (before, those strode 2.2-2.4 mm off the tread). Rounded to 4 decimals (0.02, 0.03 m) or 6; the margin
# is the 60-step walk's.
STAIR_TABLE.update({
    ("tzafestas-small", 1, 362):
        ((0.314077, -0.001748, 1.528271, -3.324489, 1.324539, 0.146197, 0.821141, 1.264753, 0.627922, 0.00574,
          0.61697, 0.627021, 1.068529, 0.78448, 1.193198, 0.167183, 0.185748), 0.0827),
    ("tzafestas-small", 2, 362):
        ((0.3143, 0.0, 1.5938, -3.9776, 0.8169, 0.1571, 0.8272, 1.2157, 0.6295, 0.004, 0.5494, 0.6606, 1.0492,
          0.7995, 1.2068, 0.1733, 0.1674), 0.3288),
    ("tzafestas-small", 3, 362):
        ((0.3106, 0.0409, 1.2441, -5.6722, 0.7548, 0.1527, 0.91, 1.2739, 0.5947, 0.0057, 0.4957, 0.7864,
          1.0845, 0.7761, 1.1168, 0.1459, 0.1668), 0.311),
    ("tzafestas-small", 4, 362):
        ((0.298022, 0.048302, 0.673558, -4.541387, 0.785642, 0.151139, 0.848496, 1.370048, 0.595706, 0.002306,
          0.445783, 0.840903, 1.182737, 0.760725, 1.105773, 0.157116, 0.161261), 0.3003),
})

#: (model, tread in mm) -> why the descents stop where the table ends (the refusal's reason).
DESCENT_LIMIT: dict = {
    ("tzafestas-small", 362): "below 0.08 m down no design found walks (D92): continued from the 0.08 m row "
    "(a crouched start, its stance knee bent 0.13 rad, and the steps after it paced by (omega / arrival) ** "
    "1.5), at 0.085 m the best of ten searches walks 60 stairs, every impact admissible and its starting "
    "step inside the cone at mu = 0.66, but its steady step 4, still arriving slower than the periodic step, "
    "scuffs the upper tread's edge (0.2 mm deep), and its periodic step alone passes that edge 0.2 mm clear "
    "(most others slip in the starting step, |F_t|/F_n 0.70); at 0.09 m the periodic step itself scuffs "
    "that edge by 4.4 mm at every step (D85)",
    ("tzafestas-human", 533): "below 0.11 m down no design found walks: at 0.12 m, of 12 starts (stance "
    "knee 1.00-1.09 rad, step time 0.55-0.59 s, starting push 0.5 rad/s) the periodic step exists from "
    "1.03 rad on, needing |F_t|/F_n 0.32 at mu = 0.66; two 161-evaluation searches from the best reach a "
    "60-step walk with no contact event whose swing foot clears the stance tread's nose by 4.5 mm of the "
    "5 mm asked (margin -0.09; its walk needs |F_t|/F_n 0.60, D56)",
    ("tzafestas-small", 300): "at 0.02 m down no design found walks (the best of 93 simulations from the "
    "0.01 m design clears the stance tread's nose by 2.4 mm of the 5 mm asked and slips on the periodic step "
    "0.17 s after the impact; the 0.362 m tread's 0.02 m design continued in tread fails already at 0.33 m; "
    "continued 2.5 mm from the 0.01 m row with the periodic step and each event's size scored (250 "
    "simulations, D85), at 0.0125 m the best slips once in 60 steps and clears the nose by 4.2 mm)",
    ("tzafestas-small", 420): "at 0.07 m down no design found walks (searches from the 0.06 and 0.05 m "
    "designs, 93 simulations each: the best scuffs the stance tread at every steady step and slips on the "
    "periodic step 0.07 s after the impact)",
}
#: (model, tread in mm) -> why no climb is tabulated there (or why the climbs stop), measured: the
#: refusal's reason for a climb at that tread (docs/decisions.md D64 (tread30)).
CLIMB_LIMIT: dict = {
    ("tzafestas-small", 300): (
        "at tread 0.3 m 0.11-0.12 m climb (continued in tread from 0.35 m at 0.12 m, the swing's timing and"
        " the starting step's fall searched too, scored on 60 steps); 0.10 m and 0.13 m: none from their "
        "neighbours (the walks fail before 60 steps); at 0.08 m the tread continuation ends at 0.3445 m, "
        "where the stance foot slips just after the impact; a held touchdown (stride = tread) is admissible"
        " only with the swing knee bent 0.5 rad or less, and there every step arrives slower than it "
        "started (at 0.05 m by 0.55 rad/s at best, torso vertical): no periodic held climb (D64)"
    ),
}
#: (model, tread in mm) -> [(lower rise, upper rise, why)]: neighbouring tabulated descents whose
#: interpolation does not walk (designs of different searches) and that no :data:`DESCENT_BRANCHES` row
#: bridges, refused between them. None is left (D63 (gaps): tzafestas-small's two at tread 0.362 m,
#: -0.031 ... -0.039 m and -0.041 ... -0.049 m, are bridged by branch rows); a listed gap wins over a
#: branch (the refusal names its reason).
DESCENT_GAPS: dict = {
    # tzafestas-human at tread 0.50 m (D76 (humantread)): the -0.05 and -0.06 m rows walk 60 steps each,
    # but their interpolation has no touchdown (the stance leg stops before the swing foot meets the lower
    # tread: at -0.055 m the fall runs out at 4.2 s), found by the full terrain-envelope study.
    ("tzafestas-human", 500): ((-0.06, -0.05, "the design interpolated between the -0.05 and -0.06 m rows "
                                "has no touchdown (the stance leg stops before the swing foot meets the "
                                "lower tread, D76 (humantread))"),),
    # tzafestas-human at tread 0.47 m (D84 (humanmid)): the -0.01 and -0.02 m rows walk 60 steps each, their
    # interpolation at -0.015 and -0.0175 m slips in step 1 (-0.0125 and -0.019 m walk 20 stairs).
    ("tzafestas-human", 470): ((-0.02, -0.01, "the design interpolated between the -0.01 and -0.02 m rows "
                                "slips in step 1 at -0.015 and -0.0175 m (D84 (humanmid))"),),
}

# -- the gaps' branch rows (D63 (gaps)) -----------------------------------------------------------------
#: (model, tread in mm) -> {(lower rise, upper rise) in cm: {end's rise in cm: (row, margin)}}: designs
#: for one end of an interval between two tabulated descents of different searches, continued from the
#: other end's family, so that the two interpolate. A branch row is used only for the rises strictly
#: inside its interval (:func:`stair_design`): at the tabulated rises themselves, and for every other
#: interval, the table's rows are unchanged, so every plan made from them (the uniform descents, the
#: mixed and random staircases verified with them, D48, D55) is the same bit for bit. The margin is
#: the row's 60-step verification walk's (:func:`walk_margin`, clean), as the table's.
#:
#: tzafestas-small, tread 0.362 m:
#:
#: * -0.04 ... -0.03 m: the -0.03 m table row (stance knee 0.227 rad, continued from -0.02 m, D44) and
#:   the -0.04 m one (0.548 rad, from a start where the periodic step exists) interpolate to no periodic
#:   step (g(omega) > omega) at -0.0325 and -0.035 m, the stance leg stopping at -0.0375 m. The branch
#:   -0.03 m row is D47's: search_design continued from the -0.04 m row through -0.035 m (10 steps and 3
#:   on the periodic step, 133 simulations each; stance knee 0.452 rad).
#: * -0.05 ... -0.04 m: the -0.04 m row yields from the impact on, the -0.05 m one from 0.358 of the
#:   step (D47); halfway the periodic step slips. The branch -0.04 m row is the delayed-yield family
#:   continued up from the -0.05 m row through -0.045 m (search_design, 10 steps and 3 on the periodic
#:   step, 170 simulations each, 250 s: -0.045 m margin 0.431; -0.04 m: stance knee 0.574 rad, the
#:   yield from 0.535 of the step).
#: * -0.02 ... -0.01 m (D80 (band)): the table's rows interpolated walk clean but pass the stance tread's
#:   nose 0.84 mm clear at -0.015 m (5 mm asked): beyond -0.013 m no push lands the starting step on the
#:   cycle and the default 0.75 rad/s serves, above it the matched push (1.0-1.08 rad/s) hurries the fall.
#:   The branch -0.01 m row is the -0.02 m row continued up through -0.015 m (search_design, 20 steps and 3
#:   on the periodic step, 151 simulations each, 31 s), its starting push stored (the tenth value, D56):
#:   the default 0.75 rad/s, what the -0.02 m row validates, so that the push does not switch inside.
DESCENT_BRANCHES: dict = {
    ("tzafestas-small", 362): {
        (-2, -1): {-1: ((0.1346, 0.3727, 0.5562, 0.7267, 0.7985, 0.4712, 0.4803, 0.0125, 0.0, 0.75), 0.3174)},
        (-4, -3): {-3: ((0.12, 0.4087, 0.4939, 0.966, 0.8116, 0.4661, 0.8699, 0.4524), 0.4043)},
        (-5, -4): {-4: ((0.1837, 0.3927, 0.6716, 0.9514, 1.0523, 0.342, 0.7564, 0.5739, 0.5347), 0.3404)},
    },
}


#: (model, tread in mm) -> the :data:`DESCENT_BRANCHES` and :data:`CLIMB_BRANCHES` intervals whose branch row
#: continues the other end's own family (D80 (band)), not a design of another family: their ends are no
#: :func:`_junctions`, :func:`_wide_steps` does not offer the row as a shape and :func:`_junction_designs`
#: does not retry with it (so that every mixed plan whose design rises stay outside the interval is the same
#: as before it, bit for bit, and so is every refusal).
BAND_BRANCHES: dict = {("tzafestas-small", 362): {(-2, -1), (6, 7)}}


def branch_rows(model_name, lo, hi, tread) -> dict:
    """{rise (m): row} of the :data:`DESCENT_BRANCHES` (and :data:`CLIMB_BRANCHES`) rows for the rises
    strictly between the tabulated ``lo`` and ``hi`` (m) at ``tread``: the ends whose table row is replaced
    there ({} if none)."""
    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    span = (int(round(lo * 100.0)), int(round(hi * 100.0)))
    rows = {**DESCENT_BRANCHES.get((name, mm), {}).get(span, {}),
            **CLIMB_BRANCHES.get((name, mm), {}).get(span, {})}  # the climbs' (D69 (lowsmall))
    return {cm / 100.0: row for cm, (row, _) in rows.items()}


# -- low stairs (D69 (lowsmall)), continued: the climbs' branch row, the rises within 1 cm of level ground --
# 0.04 ... 0.05 m: the 0.05 m row (torso lean 0.35 rad) and the 0.04 m one (0.05 rad, the low-lean family)
# are of different searches; strictly between them the 0.04 m end is the 13-value design continued down
# from the 0.05 m row (2.5 mm apart, 12 steps scored, 613 simulations at 0.04 m; lean 0.32 rad), then
# Nelder-Mead (200 simulations) on the worst of its 60-step margin and its interpolations towards the 0.05 m
# row at 1/4, 1/2, 3/4 (20 steps each; before, their stride was 2.3 mm off the tread).
#: (model, tread in mm) -> {(lower cm, upper cm): {cm: (row, margin)}}: :data:`DESCENT_BRANCHES`' climbs.
#: 0.06 ... 0.07 m (D80 (band)): the table's rows interpolated stride 2.2 mm long at 0.065 m (2 mm allowed);
#: strictly between them the 0.07 m end is its table row re-searched (Nelder-Mead, 200 simulations, 74 s) on
#: the worst of its 20-step margin and its interpolations towards the 0.06 m row at 0.2, 0.35, 0.5, 0.65 and
#: 0.8 of the way (``--climb-neighbour 0.06``): 60-step margin 0.271, 0.263-0.269 at 0.0625-0.0675 m.
CLIMB_BRANCHES: dict = {
    ("tzafestas-small", 362): {
        (6, 7): {7: ((0.2806, 0.4263, 1.4068, -2.7858, 0.421, 0.1499, 1.159, 0.5594, 0.4669, 0.0118), 0.271)},
        (4, 5): {4: ((0.300825, 0.314735, 1.215405, -0.343638, 0.624707, 0.134129, 1.044768, 0.862217,
                      0.474676, 0.028385, 0.701979, 0.705776, 1.031434), 0.1202)},
    },
}

#: (model, tread in mm) -> {rise (m): (row, margin)}: the designs within 1 cm of level ground
#: (docs/decisions.md D69 (lowsmall)), all of the held-touchdown family (:data:`DESCENT_SEARCHED`; rows of
#: 9 values, the climbs' 10 with their push; torso vertical, Tzafestas et al. 1996 §4.1 (iii), §4.3 (ii)),
#: looked up by :func:`near_level_design` for 0 < |rise| < 0.01 m; from +-0.01 m on, :data:`STAIR_TABLE`.
#: Going down, continued from the -0.01 m table row towards level ground (search_design, 10 steps and 3 on
#: the periodic step scored, 200 simulations a rise): the periodic step needs a bent swing knee as the drop
#: vanishes (the -0.01 m row's 0.086 rad has none from -0.0025 m up). Going up, a held climb
#: (:func:`~bipedlab.gaits.held_climb.held_climb_gait`), from a grid at 0.005 m (swing knee 0.4-0.6, stance
#: knee 0-0.1, step time 0.4-0.5 s), then Nelder-Mead (20 steps scored, 200 simulations a rise): the
#: in-motion family, continued 1.25 mm apart below 0.01 m, walks 20 stairs but slips within 60 (steps 21-33).
#: The 0.01 m held row is an end only strictly below 0.01 m. The innermost row serves the rises between it
#: and level ground. The climbs store their starting push (:data:`DESCENT_PUSH`, 1.0 rad/s): below 1 mm no
#: push lands the starting step on the cycle, and the default 0.75 rad/s lifts the stance foot off in step 1
#: (0.9-1.0 rad/s walk from 0.01 mm to 2.5 mm). Margins: the 60-step walk's (:func:`walk_margin`, clean); the
#: held climbs' bind at the impact (the trailing foot lifts off at ~1 mm/s, Chevallereau et al. 2004,
#: eq. (20)).
NEAR_LEVEL: dict = {
    ("tzafestas-small", 362): {
        -0.0075: ((0.1012, 0.3627, 0.5711, 0.5242, 0.8348, 0.46965, 0.441, 0.00625, 0.0), 0.3246),
        -0.005: ((0.1012, 0.4827, 0.5711, 0.526544, 0.8348, 0.46965, 0.441, 0.053906, 0.0), 0.2865),
        -0.0025: ((0.2212, 0.4827, 0.5711, 0.576544, 0.8348, 0.46965, 0.441, 0.053906, 0.0), 0.198),
        -0.001: ((0.2212, 0.4827, 0.5711, 0.626348, 0.8348, 0.46965, 0.441, 0.054102, 0.0), 0.1848),
        0.001: ((0.4, 0.45, 0.60625, 0.617578, 0.775, 0.5, 0.4, 0.038672, 0.0, 1.0), 0.1069),
        0.0025: ((0.4, 0.45, 0.6, 0.617188, 0.7, 0.5, 0.4, 0.032813, 0.0, 1.0), 0.1042),
        0.005: ((0.4, 0.45, 0.6, 0.615234, 0.7, 0.5, 0.4, 0.034766, 0.0, 1.0), 0.095),
        0.0075: ((0.4, 0.45, 0.6, 0.664066, 0.7, 0.5, 0.4, 0.035934, 0.0, 1.0), 0.086),
        0.01: ((0.4, 0.45, 0.6, 0.712504, 0.7, 0.5, 0.4, 0.037496, 0.0, 1.0), 0.0768),
    },
    # tzafestas-human at tread 0.533 m (docs/decisions.md D77 (humannear)): the small biped's held-climb start
    # (D69's grid point at 0.005 m, unsearched) walks 60 stairs clean at every row of either sign, the
    # trailing foot's lift-off no longer binding (margins 0.27-0.40). Going down its -0.0099 m walk slips
    # within 60 stairs, so the held -0.01 m end is the small biped's -0.0025 m row with its push (60 stairs
    # at -0.01 m, margin 0.752), used only strictly inside (-0.01, 0); the human's own -0.01 m table row
    # (swing knee 0.058 rad) stops before touchdown at every rise from -0.009 m up.
    ("tzafestas-human", 533): {
        -0.01: ((0.2212, 0.4827, 0.5711, 0.576544, 0.8348, 0.46965, 0.441, 0.053906, 0.0, 1.0), 0.7521),
        -0.0075: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.4006),
        -0.005: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.3926),
        -0.0025: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.3736),
        -0.001: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.3621),
        0.001: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.3466),
        0.0025: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.3349),
        0.005: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.3151),
        0.0075: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.2949),
        0.01: ((0.4, 0.45, 0.6, 0.6, 0.7, 0.5, 0.4, 0.0, 0.0, 1.0), 0.2742),
    },
}
#: Below 1 cm the rises are tabulated to the tenth of a millimetre (:data:`NEAR_LEVEL`'s keys).
_NEAR = 0.01


def near_level_design(model_name, rise, tread):
    """The held-touchdown design for 0 < |``rise``| < 0.01 m (:data:`NEAR_LEVEL`), or None where none is held.

    Linear between the neighbouring rows of the rise's sign, the -0.01 m :data:`STAIR_TABLE` row the
    outer end going down (the same family), :data:`NEAR_LEVEL`'s 0.01 m row going up (the table's is in
    motion); between the innermost row and level ground, the innermost row. A rise at 1 cm or more is
    not looked up here, so every design there, and every plan made from it, is as before.
    """
    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    rows = NEAR_LEVEL.get((name, mm))
    if not rows or not 0.0 < abs(rise) < _NEAR - 1e-9:
        return None
    sign = 1.0 if rise > 0.0 else -1.0
    pts = {r: row for r, (row, _) in rows.items() if r * sign > 0.0}
    outer = _key(name, sign * _NEAR, tread)
    if sign < 0.0 and outer in STAIR_TABLE:
        pts.setdefault(-_NEAR, STAIR_TABLE[outer][0])
    if not pts:
        return None
    hs = sorted(pts, key=abs)
    if abs(rise) <= abs(hs[0]):
        return _options(pts[hs[0]], -1.0)
    if abs(rise) > abs(hs[-1]):
        return None
    k = next(i for i in range(1, len(hs)) if abs(rise) <= abs(hs[i]) + 1e-12)
    lo, hi = hs[k - 1], hs[k]
    return _options(_lerp(rise, lo, hi, _row(pts[lo], -1.0), _row(pts[hi], -1.0)), -1.0)


def near_level_rises(model_name, tread, sign=1):
    """The :data:`NEAR_LEVEL` rises (m, ascending) of ``sign`` within 1 cm of level ground (the 0.01 m
    held end, used only below it, left out): the rises the walk-verified envelope samples there."""
    rows = NEAR_LEVEL.get((model_name.split("~")[0], int(round(tread * 1000.0))), {})
    return sorted(r for r in rows if r * sign > 0.0 and abs(r) < _NEAR - 1e-9)


def held_climb(options) -> bool:
    """Whether a climb's ``options`` are held-touchdown ones (:data:`NEAR_LEVEL`) rather than in motion."""
    return "swing_knee" in dict(options)


def _key(model_name, rise, tread):
    return (model_name.split("~")[0], int(round(rise * 100.0)), int(round(tread * 1000.0)))


def searched(rise):
    """The searched parameters of the design family for ``rise``: climbs in motion, descents held."""
    return SEARCHED if rise > 0.0 else DESCENT_SEARCHED


def tabulated(model_name, tread, sign=1):
    """The tabulated rises (m, ascending) for ``model_name`` at ``tread``, up (``sign`` > 0) or down."""
    name, _, mm = _key(model_name, 0.0, tread)
    return sorted(k[1] / 100.0 for k in STAIR_TABLE if k[0] == name and k[2] == mm and k[1] * sign > 0)


def _range_words(model_name, tread, deep=False):
    up, down = tabulated(model_name, tread), tabulated(model_name, tread, -1)
    if deep and down and deep_rises(model_name, tread):  # a uniform flight's: the crouched starts' too (D92)
        down = [min(deep_rises(model_name, tread)), *down]
    base = model_name.split("~")[0]
    blended = {s: tread_range(base, tread, s) for s in (1, -1) if not (up if s > 0 else down)}
    if not up and not down and not any(blended.values()):
        none = f"no stair design is tabulated at tread {tread} m"
        return f"{base} at mu = {MU} ({none}){_elsewhere(base, tread, '; tabulated: ')}"
    near = NEAR_LEVEL.get((base, int(round(tread * 1000.0))), {})
    parts = []
    for s, rises in ((1, up), (-1, down)):
        # within 1 cm of level ground held rows (D69 (lowsmall)): the range then starts at level ground
        inner = "0" if any(r * s > 0.0 for r in near) else None
        if rises:
            deepest = f"{rises[0]:g}" if deep else f"{rises[0]:.2f}"  # the crouched rows: to the millimetre
            parts.append(_span(inner or f"{rises[0]:.2f}", f"{rises[-1]:.2f}", True) if s > 0
                         else _span(inner or f"{rises[-1]:.2f}", deepest, False))  # fmt: skip
        elif blended.get(s):  # an untabulated tread between rows: the blend's range there (D72)
            lo, hi = blended[s][:2]
            rows = " and ".join(f"{t:g}" for t in tread_neighbours(base, tread, s))
            span = _span(f"{lo:.2f}", f"{hi:.2f}", True) if s > 0 else _span(f"{hi:.2f}", f"{lo:.2f}", False)
            parts.append(f"{span} (blended from treads {rows} m)")
    words = f"{', '.join(parts)} at tread {tread} m"
    lead = "; also tabulated: " if up or down else "; tabulated: "
    return f"{base} at mu = {MU} ({words}){_elsewhere(base, tread, lead)}"


def _span(first, last, up):
    """'climbs a-b m' / 'descends a to b m', or 'climbs a m' where the range is one rise."""
    if first == last:
        return f"{'climbs' if up else 'descends'} {first} m"
    return f"climbs {first}-{last} m" if up else f"descends {first} to {last} m"


def _elsewhere(base, tread, lead):
    """``lead`` + 'tread T m: climbs a-b m and descends c to d m; ...' for the model's other treads, or ''."""
    mm = int(round(tread * 1000.0))
    others = sorted({k[2] for k in STAIR_TABLE if k[0] == base and k[2] != mm})
    words = []
    for t in others:  # climbs and descents named apart (a range across level ground is not one)
        up = sorted(k[1] / 100.0 for k in STAIR_TABLE if k[0] == base and k[2] == t and k[1] > 0)
        down = sorted(k[1] / 100.0 for k in STAIR_TABLE if k[0] == base and k[2] == t and k[1] < 0)
        parts = ([_span(f"{up[0]:.2f}", f"{up[-1]:.2f}", True)] if up else []) + (
            [_span(f"{down[-1]:.2f}", f"{down[0]:.2f}", False)] if down else [])
        words.append(f"tread {t / 1000.0:g} m: {' and '.join(parts)}")
    return f"{lead}{'; '.join(words)}" if words else ""


def stair_design(model_name, rise, tread, *, branches=True, bands=True) -> dict:
    """The stair gait's options for ``rise``: the table's entry, or the linear interpolation of two.

    Positive rises are :func:`~bipedlab.gaits.tzafestas.stair_gait`'s options (:data:`SEARCHED`),
    negative ones :func:`~bipedlab.gaits.tzafestas.descent_gait`'s (:data:`DESCENT_SEARCHED`); a
    plan's cost is this lookup. Strictly between two tabulated descents of different searches, an
    end's row is its :data:`DESCENT_BRANCHES` row, continued from the other end's family (D63 (gaps));
    ``branches=False``: the table's rows there too (a mixed plan's neighbouring shapes, as before the
    branches: a rise strictly inside such an interval then raises, as it did). Within 1 cm of level
    ground, :func:`near_level_design` (held touchdowns of either sign, D69 (lowsmall)), where it holds rows.
    Inside a :data:`BAND_BRANCHES` interval (D80 (band)) ``bands=False`` or ``branches=False``: the table's
    rows interpolated, as before its branch row (what the mixed staircases plan with, their plans verified).

    Raises
    ------
    ValueError
        If ``rise`` is outside the tabulated range of its sign, or between two tabulated rises that
        are not 1 cm apart (a gap where the search found no design) or listed in
        :data:`DESCENT_GAPS`, naming the range and, going down, the reason (:data:`DESCENT_LIMIT`).
    """
    h = check.finite("stair_height", rise)
    d = check.positive("stair_tread", tread)
    near = near_level_design(model_name, h, d)  # 0 < |rise| < 1 cm (D69 (lowsmall))
    if near is not None:
        return near
    sign = 1 if h > 0.0 else -1
    rises = tabulated(model_name, d, sign)
    eps = 1e-9
    name = model_name.split("~")[0]
    if not rises and tread_range(name, d, sign):  # an untabulated tread between two rows (D72)
        return tread_design(model_name, h, d, branches=branches)
    uniform = branches and bands
    if sign < 0 and rises and h < rises[0] - eps and uniform:  # below the table: a crouched start (D92)
        deep = deep_design(model_name, h, d)
        if deep is not None:
            return deep
    if not rises or h < rises[0] - eps or h > rises[-1] + eps:
        why = ""
        deep_end = min(deep_rises(name, d), default=None)
        if sign < 0 and rises and deep_end is not None and h >= deep_end - eps and not uniform:
            why = (f": below {rises[0]:.2f} m only a uniform flight descends (its starting step from a "
                   f"crouched posture, to {deep_end:g} m, D92 (crouch)); a mixed staircase's steps start "
                   f"from the step before, whose designs end at {rises[0]:.2f} m")
        elif sign < 0 and rises and h < rises[0] - eps and (name, round(d * 1000)) in DESCENT_LIMIT:
            why = f": {DESCENT_LIMIT[(name, round(d * 1000))]}"
        elif sign > 0 and (name, round(d * 1000)) in CLIMB_LIMIT:
            why = f": {CLIMB_LIMIT[(name, round(d * 1000))]}"
        elif sign < 0 and rises and h > rises[-1] + eps:
            why = ": no design between level ground and the shallowest descent"
        elif not rises:
            why = _unwalked_between(name, d, sign)
        words = _range_words(model_name, d, deep=uniform)  # a uniform flight: its crouched descents too
        raise ValueError(f"rise {h:g} m{' (stairs down)' if sign < 0 else ''} is beyond {words}{why}")
    k = int(np.searchsorted(rises, h - eps))
    hi = rises[k]
    if abs(hi - h) < eps or k == 0:
        return _options(STAIR_TABLE[_key(name, hi, d)][0], h)
    lo = rises[k - 1]
    for a, b, why in DESCENT_GAPS.get((name, round(d * 1000)), ()):
        if abs(a - lo) < eps and abs(b - hi) < eps:
            raise ValueError(f"rise {h:g} m falls in a gap of the designs ({lo:.2f} to {hi:.2f} m) of "
                             f"{_range_words(model_name, d)}: {why}")  # fmt: skip
    if hi - lo > 0.0101:
        raise ValueError(f"rise {h:g} m falls in a gap of the designs ({lo:.2f} to {hi:.2f} m) of "
                         f"{_range_words(model_name, d)}")  # fmt: skip
    rows = {r: STAIR_TABLE[_key(name, r, d)][0] for r in (lo, hi)}
    bridge = branch_rows(name, lo, hi, d)
    span = (int(round(lo * 100.0)), int(round(hi * 100.0)))
    if span in BAND_BRANCHES.get((name, round(d * 1000)), set()) and not (branches and bands):
        bridge = {}  # one family (D80 (band)): the table's rows, as the mixed plans had them
    if bridge and not branches:
        raise ValueError(f"rise {h:g} m falls between two kinds of {'climb' if h > 0 else 'descent'} design "
                         f"({lo:.2f} to {hi:.2f} m), "
                         f"bridged by a branch row only (branches=False): "
                         f"{_range_words(model_name, d)}")  # fmt: skip
    rows.update(bridge)  # strictly inside the interval: the end continued from the other's family
    x_lo, x_hi = (_row(rows[r], h) for r in (lo, hi))
    if len(x_lo) != len(x_hi) and h > 0.0:  # a climb row of 10 or 13 values beside a longer one (D64)
        x_lo, x_hi = (_climb_row(x, max(len(x_lo), len(x_hi))) for x in (x_lo, x_hi))
    elif len(x_lo) != len(x_hi):  # one neighbour stores its push (D56), the other takes its validated one
        x_lo, x_hi = (_with_push(name, r, d, x) for r, x in ((lo, x_lo), (hi, x_hi)))
    return _options(_lerp(h, lo, hi, x_lo, x_hi), h)


def _lerp(rise, lo, hi, x_lo, x_hi):
    """The design row at ``rise`` linear between the rows ``x_lo`` at ``lo`` and ``x_hi`` at ``hi`` (m): how
    every family of designs is interpolated in rise (the table, its crouched rows, the crouched family)."""
    a = (rise - lo) / (hi - lo)
    return (1.0 - a) * x_lo + a * x_hi


# -- below the table's deepest descent: a crouched start (docs/decisions.md D92 (crouch)) ------------------
#: (model, tread in mm) -> {rise (m): (row, margin)}: descents deeper than :data:`STAIR_TABLE`'s deepest at
#: that tread (rows of 12 values: :data:`DESCENT_SEARCHED`, the push :data:`DESCENT_PUSH`, the starting
#: posture's crouch :data:`DESCENT_CROUCH` and the pacing's gain :data:`DESCENT_PACE`). Looked up by
#: :func:`deep_design` for uniform flights only (:func:`stair_design` with ``branches`` and ``bands``):
#: a mixed staircase's steps are planned from the step before, and its plans (and :func:`tabulated`, which
#: they read) are unchanged. A row at the table's deepest rise is the upper end of the first interval
#: strictly inside it only (a branch row, as :data:`DESCENT_BRANCHES`'): at that rise itself the table's row
#: walks, as before. The margin is the row's 60-step verification walk's (:func:`walk_margin`, clean).
#:
#: tzafestas-small, tread 0.362 m (docs/decisions.md D92 (crouch)): D85's designs (continued from the -0.07 m
#: row, the stance knee kept on the periodic step's stance rate) failed on the way onto the periodic step: the
#: starting step from standing arrives at 1.7 rad/s (the cycle's 2.3), the biped then slows over the vertical
#: more than in proportion, and the first steady step paced in proportion (D44) comes down on the upper
#: tread's edge or on its own tread. Paced by the ratio to the power ~1.5 (``pace_gain``) it walks from
#: arrivals of 1.6-1.8 rad/s; the crouch (0.13 rad) keeps the starting step's stance foot loaded (1.5 N
#: upright at -0.08 m). The -0.08 m row: ``benchmarks/stair_designs.py --crouch`` from D85's -0.08 m design
#: with the push 0.55 rad/s, the crouch 0.15 rad and the gain 1.5 (Nelder-Mead, 400 evaluations, ~190 s).
#: The others are that design with only its stance knee moved with the periodic step's band (0.008 rad per mm
#: of rise, D85): -0.075 m (k 0.9369) and the -0.07 m branch end (k 0.8969), so that the rows interpolate
#: (D85's -0.075 m design and the table's -0.07 m row have no periodic step between them: g(omega) > omega).
DEEP_DESCENTS: dict = {
    ("tzafestas-small", 362): {
        -0.07: ((0.1379, 0.4924, 0.4639, 0.8169, 1.3347, 0.4223, 1.4084, 0.8969, 0.3254, 0.5481, 0.1257,
                 1.5365), 0.3565),
        -0.075: ((0.1379, 0.4924, 0.4639, 0.8169, 1.3347, 0.4223, 1.4084, 0.9369, 0.3254, 0.5481, 0.1257,
                  1.5365), 0.3595),
        -0.08: ((0.1379, 0.4924, 0.4639, 0.8169, 1.3347, 0.4223, 1.4084, 0.9769, 0.3254, 0.5481, 0.1257,
                 1.5365), 0.3382),
    },
}


def deep_rises(model_name, tread):
    """The :data:`DEEP_DESCENTS` rises (m, ascending) at ``tread`` below the table's deepest descent there ([]
    where none): the rises a uniform flight descends to beyond :func:`tabulated`'s."""
    rows = DEEP_DESCENTS.get((model_name.split("~")[0], int(round(tread * 1000.0))), {})
    down = tabulated(model_name, tread, -1)
    return sorted(r for r in rows if down and r < down[0] - 1e-9)


def _deep_row(model_name, rise, tread, x):
    """A descent row as the 12 values of a crouched row: its push validated where it stores none
    (:func:`_with_push`), an upright start (crouch 0) at the steady step's pace (1) where it has neither."""
    x = _with_push(model_name, rise, tread, x)
    return np.concatenate([x, (0.0, 1.0)[len(x) - len(DESCENT_SEARCHED) - 1:]])


def deep_design(model_name, rise, tread):
    """The crouched-start design for ``rise`` between the table's deepest descent and the deepest
    :data:`DEEP_DESCENTS` row at ``tread`` (linear between neighbouring rows, the table's deepest row the
    upper end), or None outside that span (docs/decisions.md D92 (crouch))."""
    name, mm = model_name.split("~")[0], int(round(tread * 1000.0))
    rows = DEEP_DESCENTS.get((name, mm))
    down = tabulated(name, tread, -1)
    if not rows or not down or not min(rows) - 1e-9 <= rise < down[0] - 1e-9:
        return None
    # the table's deepest row the upper end, or its branch row here (strictly inside the first interval)
    pts = {down[0]: STAIR_TABLE[_key(name, down[0], tread)][0], **{r: row for r, (row, _) in rows.items()}}
    hs = sorted(pts)  # ascending: the deepest first
    k = next(i for i in range(1, len(hs)) if rise <= hs[i] + 1e-12)
    lo, hi = hs[k - 1], hs[k]
    if abs(rise - lo) < 1e-9:
        return _options(pts[lo], rise)
    x_lo, x_hi = (_deep_row(name, r, tread, pts[r]) for r in (lo, hi))
    return _options(_lerp(rise, lo, hi, x_lo, x_hi), rise)


# -- a crouched family over the whole descent range (docs/decisions.md D170 (crouchwalk)) ------------------
#: (model, tread in mm) -> {rise (m): (row, margin)}: a second family of descent designs, opt-in for the mixed
#: planner (``mixed_staircase_gait(..., family="crouched")``), never read by :func:`stair_design`: rows of 12
#: values as :data:`DEEP_DESCENTS`' (the crouched start, the stance knee bent in the held posture, the
#: re-anchored steps paced by (omega / arrival) ** ``pace_gain``), interpolated linearly in rise between
#: neighbouring rows by :func:`crouched_design`. The margin: the row's 60-stair uniform walk (clean).
#:
#: tzafestas-small, tread 0.362 m: from -0.06 m down the D92 (crouch) -0.07 m row with only its stance knee
#: moved along the periodic step's band, 0.008 rad per mm of rise (so -0.07, -0.075 and -0.08 m are
#: :data:`DEEP_DESCENTS`' rows); above it rows found by D92's search (``benchmarks/stair_designs.py --crouch
#: --warm <12 values> --rises=R --maxiter 200 --starts 1``), a continuation: -0.055 and -0.05 m from the band
#: rows at their rises, -0.045 and -0.04 m from the band row at -0.045 m, -0.035 m from the -0.04 m design,
#: -0.0325 and -0.03 m from the -0.035 m one, -0.02 m from a -0.03 m design continued from -0.04 m (between
#: which and -0.035 m no periodic step existed), then -0.015, -0.0125 and -0.01 m each from the one before.
#: Every 1.25 mm of -0.01 ... -0.08 m the family has a periodic step and walks 20 stairs clean (margins
#: >= 0.345); its cycles' new stance rates are 3.8-6.8 rad/s, below the table's rows' at every rise from
#: -0.045 m (D168: 6.5-7.1).
CROUCHED_FAMILY: dict = {
    ("tzafestas-small", 362): {
        -0.01: ((0.0502, 0.476, 0.5288, 1.0311, 1.2234, 0.528, 1.4285, 0.1129, 0.5604, 0.4931, 0.0264,
                 2.3016), 0.3617),
        -0.0125: ((0.0503, 0.4723, 0.5244, 1.0499, 1.1718, 0.5322, 1.4251, 0.1515, 0.5535, 0.4773, 0.0092,
                   2.1595), 0.3809),
        -0.015: ((0.0664, 0.4717, 0.5175, 1.0074, 1.1825, 0.5208, 1.4379, 0.1746, 0.5652, 0.4992, 0.0148,
                  1.8773), 0.3931),
        -0.02: ((0.0654, 0.4685, 0.5067, 0.9096, 1.1633, 0.4717, 1.4876, 0.3245, 0.4976, 0.5238, 0.0236,
                 1.7722), 0.4022),
        -0.03: ((0.0863, 0.4697, 0.4966, 0.9005, 1.4384, 0.4367, 1.5105, 0.4469, 0.436, 0.5526, 0.0425,
                 2.0839), 0.4231),
        -0.0325: ((0.0531, 0.4938, 0.4776, 0.9212, 1.469, 0.4211, 1.5064, 0.4962, 0.4635, 0.4787, 0.0153,
                   2.0761), 0.4386),
        -0.035: ((0.113, 0.4675, 0.4846, 0.9042, 1.3737, 0.4577, 1.4743, 0.5136, 0.3563, 0.5705, 0.1371,
                  1.7579), 0.4045),
        -0.04: ((0.1049, 0.4716, 0.4755, 0.8881, 1.3541, 0.4495, 1.4604, 0.5838, 0.3377, 0.5715, 0.1381,
                 1.6644), 0.4142),
        -0.045: ((0.1255, 0.5537, 0.4721, 0.7488, 1.3524, 0.4339, 1.4008, 0.6453, 0.3515, 0.5694, 0.1062,
                  1.5858), 0.3923),
        -0.05: ((0.1003, 0.5001, 0.4247, 0.8245, 1.2871, 0.3935, 1.4216, 0.7044, 0.3753, 0.5551, 0.1814,
                 1.6205), 0.4160),
        -0.055: ((0.0557, 0.5039, 0.4538, 0.8224, 1.3985, 0.403, 1.4548, 0.7512, 0.379, 0.5442, 0.0275,
                  2.147), 0.4556),
        -0.06: ((0.1379, 0.4924, 0.4639, 0.8169, 1.3347, 0.4223, 1.4084, 0.8169, 0.3254, 0.5481, 0.1257,
                 1.5365), 0.3491),
        -0.065: ((0.1379, 0.4924, 0.4639, 0.8169, 1.3347, 0.4223, 1.4084, 0.8569, 0.3254, 0.5481, 0.1257,
                  1.5365), 0.3531),
        **DEEP_DESCENTS[("tzafestas-small", 362)],  # -0.07, -0.075, -0.08 m
    },
}
#: tzafestas-human, tread 0.533 m (docs/decisions.md D174 (humancrouch)): one crouched branch over
#: -0.015 ... -0.11 m, every row found by D92's search (``benchmarks/stair_designs.py --model tzafestas-human
#: --tread 0.533 --crouch --warm <12 values> --rises=R --maxiter 150 --starts 1``), a continuation: -0.085 ...
#: -0.11 m from the table's -0.10 m row (-0.09 m with its stance knee moved 0.004 rad per mm, then 5 mm apart
#: up and down, each from the one before, its stance knee moved 0.004 rad per mm; -0.11 m not moved), -0.075
#: and -0.08 m likewise; -0.07 ... -0.045 m 5 mm apart, each from the secant through the two rows below it;
#: -0.0425 m from -0.045 m, -0.04 m from the secant, then 2.5 mm apart each from the row before, halved to
#: 1.25 mm where a step found none (-0.03375, -0.02375, -0.02125, -0.01875, -0.01625 m). Above -0.015 m none
#: was found (-0.01375 m walks with margin 0.045; -0.0131 and -0.0125 m not). Every 1.25 mm a periodic step
#: whose new stance leg turns at 2.90-5.84 rad/s (the table's 5.6-7.1 at -0.04 ... -0.11 m) and 20 stairs
#: clean from the crouched start, margins >= 0.053; the second value is the row's 60-stair margin.
CROUCHED_FAMILY[("tzafestas-human", 533)] = {
    -0.015: ((0.547, 0.5767, 0.7561, 1.1101, 1.7279, 0.6762, 0.7833, 0.6738, 0.0, 0.575, 0.6334, 2.5904),
             0.0556),
    -0.01625: ((0.5395, 0.5768, 0.7561, 1.1101, 1.6529, 0.6762, 0.7833, 0.6738, 0.0, 0.575, 0.6334, 2.5903),
               0.0542),
    -0.0175: ((0.532, 0.5769, 0.7561, 1.0976, 1.6029, 0.6762, 0.7833, 0.6738, 0.0, 0.575, 0.6334, 2.5902),
              0.0530),
    -0.01875: ((0.5245, 0.577, 0.7561, 1.0976, 1.5279, 0.6762, 0.7833, 0.6738, 0.0, 0.575, 0.6334, 2.5901),
               0.0535),
    -0.02: ((0.517, 0.5771, 0.7561, 1.0976, 1.4529, 0.6762, 0.7833, 0.6738, 0.0, 0.575, 0.6334, 2.59),
            0.0563),
    -0.02125: ((0.5095, 0.5772, 0.7561, 1.0851, 1.4029, 0.6762, 0.7833, 0.6738, 0.0, 0.575, 0.6334, 2.5899),
               0.0588),
    -0.0225: ((0.5058, 0.5773, 0.7561, 1.0851, 1.3779, 0.6699, 0.7583, 0.6738, 0.0, 0.575, 0.6334, 2.5898),
              0.0973),
    -0.02375: ((0.4983, 0.5773, 0.7565, 1.0848, 1.3283, 0.6698, 0.7457, 0.6738, 0.0, 0.5751, 0.6334, 2.5893),
               0.1057),
    -0.025: ((0.4908, 0.5773, 0.7569, 1.0845, 1.3037, 0.6697, 0.7206, 0.6738, 0.0, 0.5752, 0.6334, 2.5888),
             0.1202),
    -0.0275: ((0.4833, 0.5773, 0.7573, 1.0842, 1.2541, 0.6571, 0.7205, 0.6738, 0.0, 0.5753, 0.6334, 2.5883),
              0.1652),
    -0.03: ((0.4683, 0.5773, 0.7577, 1.0839, 1.2545, 0.632, 0.7204, 0.6738, 0.0, 0.5754, 0.6334, 2.5878),
            0.2001),
    -0.0325: ((0.4457, 0.5762, 0.747, 1.0838, 1.2543, 0.6319, 0.7204, 0.6739, 0.0, 0.5757, 0.6335, 2.5879),
              0.1795),
    -0.03375: ((0.4307, 0.5744, 0.7251, 1.0838, 1.2542, 0.6319, 0.7204, 0.6741, 0.0, 0.5757, 0.6334, 2.5878),
               0.1108),
    -0.035: ((0.4193, 0.5706, 0.7, 1.0836, 1.2543, 0.6318, 0.7205, 0.6747, 0.0, 0.5755, 0.6336, 2.5878),
             0.0667),
    -0.0375: ((0.4117, 0.5705, 0.675, 1.0835, 1.2544, 0.6316, 0.7205, 0.6752, 0.0, 0.5755, 0.6086, 2.5876),
              0.2972),
    -0.04: ((0.4118, 0.5592, 0.675, 1.0779, 1.2537, 0.6316, 0.7205, 0.6758, 0.0, 0.5747, 0.5586, 2.5872),
            0.3084),
    -0.0425: ((0.412, 0.5329, 0.675, 1.0627, 1.253, 0.6315, 0.7203, 0.677, 0.0, 0.5708, 0.5586, 2.4864),
              0.3185),
    -0.045: ((0.4121, 0.5066, 0.675, 1.057, 1.2523, 0.6315, 0.7202, 0.6777, 0.0, 0.5701, 0.5584, 2.4861),
             0.1485),
    -0.05: ((0.3931, 0.5063, 0.6044, 1.0241, 1.1525, 0.5646, 0.7197, 0.6937, 0.0, 0.5706, 0.4572, 2.3145),
            0.1161),
    -0.055: ((0.3741, 0.506, 0.5595, 0.9959, 1.0545, 0.5165, 0.7192, 0.7097, 0.0, 0.5711, 0.356, 2.1429),
             0.3720),
    -0.06: ((0.3546, 0.5057, 0.5586, 0.9675, 0.9572, 0.4687, 0.7188, 0.7318, 0.0, 0.5716, 0.2552, 1.9711),
            0.3617),
    -0.065: ((0.3349, 0.5054, 0.5585, 0.9392, 0.9569, 0.4212, 0.7185, 0.7543, 0.0, 0.5722, 0.1545, 1.7995),
             0.2296),
    -0.07: ((0.3152, 0.5052, 0.5584, 0.9138, 0.9567, 0.4209, 0.7183, 0.7762, 0.0, 0.5728, 0.0538, 1.6282),
            0.4256),
    -0.075: ((0.2956, 0.505, 0.5583, 0.9137, 0.9566, 0.4207, 0.7182, 0.7974, 0.0, 0.5732, 0.0032, 1.4572),
             0.6016),
    -0.08: ((0.2889, 0.505, 0.5582, 0.9134, 0.9566, 0.4206, 0.7182, 0.8181, 0.0, 0.5734, 0.0029, 1.3009),
            0.6313),
    -0.085: ((0.2891, 0.505, 0.558, 0.8883, 0.9562, 0.4203, 0.718, 0.84, 0.0, 0.5483, 0.0032, 1.3002),
             0.6259),
    -0.09: ((0.2892, 0.505, 0.558, 0.8633, 0.9562, 0.4203, 0.718, 0.86, 0.0, 0.5234, 0.0032, 1.3001), 0.6145),
    -0.095: ((0.2891, 0.505, 0.558, 0.8633, 0.9562, 0.4203, 0.718, 0.88, 0.0, 0.5733, 0.0032, 1.3002),
             0.6488),
    -0.1: ((0.289, 0.505, 0.558, 0.8821, 0.9562, 0.4203, 0.718, 0.925, 0.0, 0.5733, 0.0032, 1.3249), 0.6548),
    -0.105: ((0.2889, 0.505, 0.558, 0.8821, 0.9562, 0.4203, 0.718, 0.945, 0.0, 0.5733, 0.0032, 1.5246),
             0.6700),
    -0.11: ((0.2889, 0.505, 0.5643, 0.8821, 0.9563, 0.4203, 0.718, 0.9729, 0.0, 0.5733, 0.0033, 1.5368),
            0.6681),
}


def crouched_rises(model_name, tread):
    """The :data:`CROUCHED_FAMILY` rows' rises (m, ascending: the deepest first) at ``tread`` ([]: none)."""
    return sorted(CROUCHED_FAMILY.get((model_name.split("~")[0], int(round(tread * 1000.0))), {}))


def crouched_design(model_name, rise, tread) -> dict:
    """The crouched family's options at ``rise`` (m) and ``tread`` (m): its row there, or the linear
    interpolation of its two neighbouring rows (docs/decisions.md D170 (crouchwalk)).

    Raises
    ------
    ValueError
        If the family has no rows for ``model_name`` at ``tread``, or ``rise`` is outside its rows' range,
        naming the rise and the range.
    """
    h = check.finite("stair_height", rise)
    d = check.positive("stair_tread", tread)
    name, mm = model_name.split("~")[0], int(round(d * 1000.0))
    rows = CROUCHED_FAMILY.get((name, mm))
    if not rows or abs(d - mm / 1000.0) > 1e-9:
        where = ", ".join(f"{m} at {t / 1000:g} m" for m, t in CROUCHED_FAMILY) or "none"
        raise ValueError(f"the crouched family has no designs for {name} at tread {d:g} m (it has: {where})")
    hs = sorted(rows)
    if not hs[0] - 1e-9 <= h <= hs[-1] + 1e-9:
        raise ValueError(f"rise {h:g} m is outside the crouched family of {name} at tread {d:g} m "
                         f"({hs[0]:g} to {hs[-1]:g} m)" + _table_words(model_name, h, d, hs[-1]))
    k = min(int(np.searchsorted(hs, h - 1e-9)), len(hs) - 1)
    hi = hs[k]
    if abs(hi - h) < 1e-9 or k == 0:
        return _options(rows[hi][0], h)
    lo = hs[k - 1]
    return _options(_lerp(h, lo, hi, np.asarray(rows[lo][0], float), np.asarray(rows[hi][0], float)), h)


def _table_words(model_name, h, tread, shallowest) -> str:
    """review20: the words after :func:`crouched_design`'s refusal of a descent shallower than the family's
    rows where the stair table has a design for it (the human's -0.01 ... -0.015 m, D174: none of the family
    found there), so that the refusal says how to plan it; '' elsewhere."""
    if not shallowest < h < 0.0:
        return ""
    try:
        stair_design(model_name, h, tread, bands=False)
    except ValueError:
        return ""
    return f"; the stair table's designs have {h:g} m: plan it without the family"


def _climb_row(x, n):
    """A climb row padded to ``n`` values with :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`'s swing timing
    and starting fall (what a shorter row walks with), so that rows of 10, 13 and 17 values interpolate."""
    from .tzafestas import STAIR_DESIGN as S

    full = (S["swing_fraction"], *S["descent"], *S["start_descent"], S["start_retract"],
            S["start_knee_retract"])
    return np.concatenate([x, full[len(x) - len(SEARCHED):n - len(SEARCHED)]])


def _with_push(model_name, rise, tread, x):
    """A descent's row with its starting push (:data:`DESCENT_PUSH`) as the tenth value: its own, or the
    one :func:`starting_push` validates for it on the nominal model (a row that stores none), so that
    the push interpolates between a row that stores it and one that does not (docs/decisions.md D56)."""
    from .. import models

    x = _row(x, rise)
    if len(x) > len(DESCENT_SEARCHED):
        return x
    items = tuple(sorted(_options(x, rise).items()))
    return np.append(x, starting_push(models.get(model_name), rise, tread, items))


def _row(x, rise=1.0):
    """A table row as an array of :func:`searched`'s length: a descent's row of 8 values (a design from
    before the delayed yield, D47) takes ``yield_fraction`` = 0; one of 10 keeps its starting push
    (:data:`DESCENT_PUSH`) as the tenth value."""
    x = np.asarray(x, float)
    n = len(searched(rise))
    if rise < 0.0 and len(x) == n - 1:
        x = np.append(x, 0.0)
    return x


def _options(x, rise=1.0) -> dict:
    x = _row(x, rise)
    names = searched(rise)
    if rise < 0.0 and len(x) > len(names):  # the starting push (D56), a crouched start and its pacing (D92)
        names = (*names, DESCENT_PUSH, DESCENT_CROUCH, DESCENT_PACE)[:len(x)]
    if rise > 0.0 and len(x) > len(names):  # the swing's timing too, and the starting step's fall (D64)
        names = (*names, *STRIDE_SEARCHED, *START_SEARCHED)[:len(x)]
    o = {k: float(v) for k, v in zip(names, x, strict=True)}
    for pair in ("descent", "start_descent"):
        if f"{pair}_start" in o:
            o[pair] = (o.pop(f"{pair}_start"), o.pop(f"{pair}_end"))
    return o


# -- treads between the tabulated ones (docs/decisions.md D72 (treadgrid)) ------------------------------
#: (model, lower tread, upper tread in mm, sign) -> ((shallowest, steepest) rise (m) or None, why): where
#: the blend of two neighbouring treads' rows was walked and failed (docs/decisions.md D72 (treadgrid)),
#: the rises of that sign designed strictly between the two treads: the verified range (None: none), and
#: ``why`` it is narrower than the rises both treads have (what the blend did beyond it).
TREAD_LIMITS: dict = {
    ("tzafestas-small", 362, 400, -1): (
        (-0.01, -0.03), "below -0.03 m the 0.362 m rows are of another search (the stance knee bent "
        "0.23-0.88 rad, from -0.05 m its yield delayed) than the 0.40 m ones, and the blend has no periodic "
        "step or its stance leg stops before the touchdown (-0.035 m at 0.37-0.39 m)"),
    ("tzafestas-human", 500, 533, -1): (
        (-0.01, -0.05), "at -0.06 m the blend of the two treads' rows has no periodic step or the stance leg "
        "reaches its touchdown angle before the reference holds the touchdown posture (0.505-0.525 m, D76 "
        "(humantread))"),
}
#: (model, lower tread, upper tread in mm, sign) -> ((first, last) tread (m), why): where the blend was
#: walked at fine treads and fails near one end of the interval, the treads strictly between the two rows
#: at which rises of that sign are designed (from ``first`` to ``last`` inclusive; an end equal to a row's
#: tread: up to that row), and ``why`` none is outside them (docs/decisions.md D72 addendum (tread3035)).
#: Inside the span the rises are :func:`tread_range`'s (its :data:`TREAD_LIMITS` cut, if any).
#:
#: tzafestas-small, climbs between 0.30 and 0.35 m (0.11-0.12 m, the 0.30 m tread's rows): every 1 mm of
#: tread 0.301-0.31 m and 5 mm on to 0.349 m at 0.11, 0.115 and 0.12 m, 60 steps each on the simulated
#: trajectory (the reach matched, D84 (humanmid)): from 0.308 m each walks, margins 0.12-0.27 but for
#: the :data:`TREAD_HOLES` band at 0.12 m near 0.32 m.
TREAD_SPANS: dict = {
    ("tzafestas-small", 300, 350, 1): (
        (0.308, 0.35), "at 0.301-0.305 m the blend of the 0.11-0.12 m climbs strides 0.9-4.6 mm short and "
        "slips or trips within 25-53 steps; at 0.306-0.307 m it walks 60 stairs, its stride drifting 1.4-4.8 "
        "mm short (0.11 m at 0.307 m: 2.3 mm, margin -0.13); from 0.308 m it walks (D72 addendum "
        "(tread3035))"),
}
#: (model, lower tread, upper tread in mm, sign) -> [(rise a, rise b, tread a, tread b, why)]: the rises
#: strictly between ``a`` and ``b`` at the treads strictly between ``tread a`` and ``tread b`` (m) are
#: refused (D72): there the blend was walked and fails, though the band's edges walk.
TREAD_HOLES: dict = {
    ("tzafestas-small", 362, 400, -1): [(
        -0.02, -0.01, 0.395, 0.40, "strictly between -0.01 and -0.02 m the blend passes the stance tread's "
        "nose 4.87 mm clear (5 mm asked) at -0.013 m, 0.398 m (at 0.362-0.395 m, with the 0.362 m end's "
        "branch row, D80 (band), every rise walks to the table's margins)")],
    ("tzafestas-small", 400, 420, -1): [(
        -0.02, -0.01, 0.40, 0.42, "strictly between -0.01 and -0.02 m the blend passes the stance tread's "
        "nose 4.85 mm clear at -0.015 m, 0.41 m (5 mm asked)")],
    ("tzafestas-small", 300, 350, 1): [(
        0.117, 0.125, 0.317, 0.322, "above 0.117 m, to the 0.12 m end, at treads 0.318-0.3212 m the blend "
        "walks 60 stairs with its stride up to 2.13 mm long (2 mm allowed: 0.119-0.12 m; 0.12 m at 0.32 m "
        "2.06 mm, margin -0.03, D84 (humanmid); 0.118 m there 2.00 mm, margin 0.001); 0.117 m there and "
        "0.12 m at 0.317 and 0.322 m walk (D72 addendum (tread3035))")],
    ("tzafestas-small", 362, 420, 1): [(
        0.0595, 0.0725, 0.362, 0.365, "at treads 0.362-0.365 m the 0.06-0.065 m blends slip in step 2 (0.062 "
        "m at 0.364 m, 0.063 and 0.065 m at 0.363 m, the 0.362 m end's 0.06-0.07 m branch row included, D80 "
        "(band); from 0.3648 m on every rise walks)")],
}
#: (model, lower tread, upper tread in mm, sign) -> {end's tread in mm: {rise in cm: (row, margin)}}: the
#: rows one end of an interval between two treads takes instead of its table rows, continued in tread from
#: the other end's, so that the two ends are of one search and blend (D72; as :data:`DESCENT_BRANCHES` in
#: rise, D63). Used only strictly between the two treads: at the end's tread itself its table rows, and
#: every plan made from them, are unchanged. The margin is the row's 60-step walk's (clean).
#:
#: tzafestas-small, climbs between 0.35 and 0.362 m: the 0.35 m rows (13 values, D64) and the 0.362 m ones
#: (10 values, continued in rise from 0.10 m) blend only at 0.075-0.09 m (at 0.05-0.07 m the stance foot
#: slips in step 1-2, at 0.095-0.11 m the walk trips or slips before 60 steps). The 0.362 m end is the
#: 0.35 m rows continued in tread at each rise (search_design at 0.356 m, then 0.362 m, 12 steps scored,
#: 150 simulations, 3-7 s each; 0.08 m at 0.362 m from the mean of the 0.07 and 0.09 m branch rows, 204
#: simulations: from 0.356 m it found none, best -0.10).
#:
#: Descents between 0.30 and 0.362 m (-0.01 m, the 0.30 m tread's only row): the two treads' rows blend to a
#: walk with no contact event that passes the stance tread's nose 1.2-4.8 mm clear at 0.33-0.35 m (5 mm
#: asked). The 0.362 m end is the 0.30 m row continued in tread (search_design at 0.315, 0.33, 0.345,
#: 0.355 and 0.362 m, 10 steps and 3 on the periodic step, 101-137 simulations, 15-22 s each; 60-step
#: margins 0.293, 0.289, 0.300, 0.307, 0.311; the 0.362 m row continued the other way grazes the nose
#: already at 0.345 m, 4.0 mm, margin -0.20).
#:
#: tzafestas-human, climbs between 0.50 and 0.533 m (D84 (humanmid)): the 0.50 m rows (the 0.533 m ones
#: continued in tread, D76) and the 0.533 m rows blend, their reach matched, to a walk whose stance foot
#: slips in step 2 at 34 of 66 sampled pairs (0.505-0.53 m). The 0.533 m end is the 0.50 m rows continued
#: in tread (search_design, 12 steps scored: 0.08 m at 0.51, 0.52, 0.533 m; 0.09-0.12 m 4-8 mm apart),
#: then searched again (0.05-0.07 m: from the 0.533 m table row, 0.05-0.06 m with the swing's timing and
#: the starting step's fall appended, 17 values) on the worst of its own 12-step walk and of the
#: interval's blends a quarter, half and three quarters of the way (benchmarks/human_treads.py
#: ``blend_branch``, Nelder-Mead, 200 evaluations, 30-170 s a rise; the 0.05-0.07 and 0.09 m blends with
#: their reach matched as planned, the others with the blend's own).
TREAD_BRANCHES: dict = {
    ("tzafestas-human", 500, 533, 1): {533: {
        5: ((0.3268, 0.0688, 0.4049, -0.7468, 0.5352, 0.1523, 0.6624, 0.9361, 0.8569, 0.037,
             0.6536, 0.6846, 1.0219, 0.8403, 1.3005, 0.1099, 0.129), 0.3045),
        6: ((0.3232, 0.1036, 0.0292, -2.11, 0.4422, 0.1517, 0.6496, 1.0229, 0.8421, 0.0369,
             0.6607, 0.693, 1.0173, 0.8392, 1.3073, 0.1106, 0.1314), 0.3057),
        7: ((0.3132, 0.1486, 0.023, -2.0023, 0.5656, 0.1317, 0.66, 0.6852, 0.8068, 0.0226), 0.3075),
        8: ((0.305, 0.2029, 0.3265, -0.2011, 0.6503, 0.127, 0.6706, 1.0846, 0.7776, 0.0299), 0.4831),
        9: ((0.2848, 0.2217, 0.0007, -5.002, 0.6222, 0.1232, 0.6737, 0.6524, 0.6994, -0.0221), 0.324),
        10: ((0.2782, 0.282, 0.2318, 6.1078, 0.7501, 0.1417, 0.726, 0.7116, 0.7092, 0.0009), 0.2233),
        11: ((0.2699, 0.3335, 0.5184, -4.786, 0.4532, 0.1589, 0.7323, 0.7365, 0.6711, -0.0084), 0.3319),
        12: ((0.2492, 0.3702, 0.9961, -0.4714, 0.3912, 0.1696, 0.7568, 1.0389, 0.671, -0.0192), 0.1802),
    }},
    ("tzafestas-small", 300, 362, -1): {362: {
        -1: ((0.1415, 0.3344, 0.6674, 0.8953, 0.7898, 0.4793, 0.7228, 0.0596, 0.0), 0.311),
    }},
    ("tzafestas-small", 350, 362, 1): {362: {
        5: ((0.3048, 0.3441, 1.2065, 1.6324, 0.334, 0.1696, 1.0818,
             0.6476, 0.5035, 0.0337, 0.708, 0.7218, 0.9819), 0.2598),
        6: ((0.3008, 0.353, 1.0329, -1.0111, 0.3182, 0.1495, 1.1006,
             0.6909, 0.5032, 0.0216, 0.7103, 0.7121, 0.9744), 0.2724),
        7: ((0.2886, 0.3638, 0.9047, -2.5937, 0.4617, 0.163, 1.0743,
             0.6532, 0.5118, 0.0145, 0.6824, 0.6984, 0.9877), 0.2694),
        8: ((0.2752, 0.4115, 0.8532, -2.6041, 0.4945, 0.1512, 1.1005,
             0.6691, 0.4991, 0.0075, 0.6766, 0.6939, 1.0021), 0.2691),
        9: ((0.2587, 0.4566, 0.7326, -2.6259, 0.5287, 0.1602, 1.0901,
             0.6545, 0.4907, 0.0011, 0.6631, 0.6992, 1.0221), 0.2624),
        10: ((0.2447, 0.4776, 0.946, -1.9085, 0.5389, 0.1801, 1.064,
             0.6807, 0.4938, -0.0059, 0.6267, 0.6791, 1.0215), 0.2517),
        11: ((0.2317, 0.5135, 0.7455, -4.5364, 0.565, 0.1519, 1.0454,
             0.7849, 0.5101, -0.0073, 0.6284, 0.6734, 1.0295), 0.2496),
    }},
}


#: The small biped's climbs at tread 0.42 m end where the rows do (docs/decisions.md D50 (human)): the
#: refusal's reason at that tread and at the treads blended from it.
CLIMB_LIMIT[("tzafestas-small", 420)] = (
    "at tread 0.42 m 0.06-0.08 m climb (continued in tread at 0.08 m from 0.362 m, then in rise 1 cm apart, "
    "400 simulations a rise): the 0.09 m design trips within 60 steps (with the swing's timing searched too, "
    "from the 0.08 m row, 0.085 m walks 60 stairs and 0.09 m none, best -0.10, a scuff: D64), at 0.05 and "
    "0.11 m none was found")


#: The human-sized biped's rows at treads 0.50 and 0.56 m end where their searches did (D76 (humantread), D84
#: (humanmid)): the refusal's reason there and at the treads blended from them.
CLIMB_LIMIT[("tzafestas-human", 560)] = (
    "at tread 0.56 m 0.05-0.12 m climb (0.05-0.09 m the 0.533 m rows continued in tread; 0.10-0.12 m the "
    "0.09 m row continued in rise, the swing's timing and the starting step's fall searched too, D93); above "
    "0.12 m not searched (at 0.12 m the trailing foot lifts off at 1.8 mm/s, margin 0.17, D93); below 0.05 m "
    "not searched (D76, D84)")
CLIMB_LIMIT[("tzafestas-human", 500)] = (
    "at tread 0.5 m 0.05-0.12 m climb (0.07-0.12 m the 0.533 m rows continued in tread, 0.05-0.06 m the "
    "0.07 m row continued in rise); below 0.05 m and above 0.12 m not searched (D76, D84)")
DESCENT_LIMIT[("tzafestas-human", 500)] = (
    "below 0.06 m down no design found walks at tread 0.5 m, and what binds is friction (D93): the -0.06 m "
    "row needs |F_t|/F_n 0.57 of mu = 0.66; continued in rise with its starting push searched too it stalls "
    "at -0.0606 m, the best walk slipping at |F_t|/F_n 0.65; at mu = 1 the same search reaches -0.065 m, "
    "whose design needs 0.92 (it slips at mu = 0.66); the 0.533 m rows continued in tread stall at "
    "0.519-0.531 m (-0.07, -0.08 m, D76, D84) and at 0.529 m (-0.09 m: a slip, |F_t|/F_n 0.71, D93)")
CLIMB_LIMIT[("tzafestas-human", 470)] = (
    "at tread 0.47 m no climb was found, and what binds is friction (D93): the 0.50 m row at 0.08 m continued"
    " in tread with the swing's timing and the starting step's fall searched too (17 values, 12 steps scored)"
    " stalls at 0.482 m, its best walks at 0.479-0.481 m slipping at |F_t|/F_n 0.66-0.71 of mu = 0.66 with "
    "the stride 1-3 mm long; D84's continuations at 0.08-0.10 m stalled at 0.486-0.498 m")
DESCENT_LIMIT[("tzafestas-human", 470)] = (
    "below 0.04 m down no design found walks at tread 0.47 m, and what binds is friction, with the nose "
    "(D93): the -0.04 m row needs |F_t|/F_n 0.51 of mu = 0.66; continued in rise it stalls at -0.044 m, the "
    "best walks at -0.046 and -0.047 m slipping at |F_t|/F_n 0.69-0.75, their swing foot 4.7-5.0 mm over the "
    "stance tread's nose (5 mm asked); the 0.50 m row at 0.05 m continued in tread stalls at 0.483 m (D84)")
CLIMB_LIMIT[("tzafestas-human", 600)] = (
    "at tread 0.6 m no climb was found (D93): the 0.56 m rows continued in tread (the swing's timing and the "
    "starting step's fall searched too, 12 steps scored) stall at 0.565 m at 0.10 m, where the trailing foot "
    "no longer lifts off at the impact (Chevallereau et al. 2004, eq. (20)), and at 0.574 m at 0.06 m, where "
    "the stance foot unloads and slips after the impact")
DESCENT_LIMIT[("tzafestas-human", 600)] = (
    "below 0.11 m down not searched at tread 0.6 m: the 0.56 m rows that its -0.09 ... -0.11 m rows are "
    "continued from end at 0.11 m (D93); the other family there, the -0.04 m row continued in rise, stalls at"
    " -0.106 m, where its best walk's stance foot slips (|F_t|/F_n 0.67 at mu = 0.66) and its swing foot "
    "clears the stance tread's nose by 4.7 mm of the 5 mm asked (D93)")
DESCENT_LIMIT[("tzafestas-human", 560)] = (
    "below 0.11 m down not searched at tread 0.56 m: the 0.533 m rows it is continued from end at 0.11 m "
    "(D84)")


def tread_neighbours(model_name, tread, sign=1):
    """(lower, upper) tabulated treads (m) with rows of ``sign`` either side of ``tread``, or None.

    A tread is tabulated when it rounds to a tabulated millimetre (:func:`tabulated`); one strictly
    between two such treads of the same biped and sign is blended from them (:func:`tread_design`).
    """
    name, _, mm = _key(model_name, 0.0, tread)
    treads = sorted({k[2] for k in STAIR_TABLE if k[0] == name and k[1] * sign > 0})
    if mm in treads:
        return None
    below, above = [t for t in treads if t < mm], [t for t in treads if t > mm]
    return (below[-1] / 1000.0, above[0] / 1000.0) if below and above else None


def tread_range(model_name, tread, sign=1):
    """(lower, upper, why lower, why upper): the rises (m) of ``sign`` designed at an untabulated
    ``tread`` between two rows, and why each end is where it is; None if ``tread`` is not between two
    treads with rows of ``sign``.

    The range is where both neighbouring treads have rows (a blend needs both), cut where a blend was
    walked and failed (:data:`TREAD_LIMITS`); None too at a tread outside the interval's verified
    :data:`TREAD_SPANS`.
    """
    pair = tread_neighbours(model_name, tread, sign)
    if pair is None:
        return None
    name = model_name.split("~")[0]
    if _outside_span(name, tread, pair, sign):
        return None
    limits = DESCENT_LIMIT if sign < 0 else CLIMB_LIMIT

    def end(pick, word):  # the binding neighbour(s) of one end, |rise| picked by ``pick``
        r = [pick(tabulated(name, t, sign), key=abs) for t in pair]
        v = (max if pick is min else min)(r, key=abs)
        at = [t for t, x in zip(pair, r, strict=True) if abs(x - v) < 1e-9]
        why = f"the rows at tread {' and '.join(f'{t:g}' for t in at)} m {word} at {v:.2f} m"
        if word == "start" and sign < 0:
            return v, f"{why}: no design between level ground and the shallowest descent"
        return v, why + "".join(f" ({limits[(name, round(t * 1000))]})" for t in at
                                if (name, round(t * 1000)) in limits)  # fmt: skip

    (shallow, why_near), (steep, why_far) = end(min, "start"), end(max, "end")
    cut = TREAD_LIMITS.get((name, round(pair[0] * 1000), round(pair[1] * 1000), sign))
    if cut is not None:
        walked, why = cut
        if walked is None:
            return None
        walked = sorted(walked, key=abs)  # (shallowest, steepest)
        if abs(walked[0] - shallow) > 1e-9:
            shallow, why_near = walked[0], why
        if abs(walked[1] - steep) > 1e-9:
            steep, why_far = walked[1], why
    return (shallow, steep, why_near, why_far) if sign > 0 else (steep, shallow, why_far, why_near)


def _outside_span(name, tread, pair, sign):
    """The :data:`TREAD_SPANS` entry ((first, last), why) of the interval ``pair`` if ``tread`` is outside
    its verified treads, else None."""
    span = TREAD_SPANS.get((name, round(pair[0] * 1000), round(pair[1] * 1000), sign))
    if span is None:
        return None
    (first, last), _ = span
    return span if tread < first - 1e-9 or tread > last + 1e-9 else None


def _unwalked_between(name, tread, sign):
    """Why no rise of ``sign`` is designed at ``tread`` between two rows (:data:`TREAD_LIMITS`,
    :data:`TREAD_SPANS`), or ''."""
    pair = tread_neighbours(name, tread, sign)
    way = "climb" if sign > 0 else "descent"
    if not pair:
        return _no_neighbour(name, tread, sign, way)
    span = _outside_span(name, tread, pair, sign)
    if span is not None:
        (first, last), why = span
        walks = (f"from {first:g} m" if first > pair[0] + 1e-9 else f"from the {pair[0]:g} m row") + (
            f" to {last:g} m" if last < pair[1] - 1e-9 else f" to the {pair[1]:g} m row")
        return (f"; no {way} is designed at tread {tread:g} m: between treads {pair[0]:g} and {pair[1]:g} m "
                f"the blend walks {walks} only: {why}")
    cut = TREAD_LIMITS.get((name, round(pair[0] * 1000), round(pair[1] * 1000), sign))
    if not cut or cut[0] is not None:
        return ""
    return f"; no {way} is designed strictly between treads {pair[0]:g} and {pair[1]:g} m: {cut[1]}"


def _no_neighbour(name, tread, sign, way):
    """Why no rise of ``sign`` is designed at an untabulated ``tread`` between two tabulated treads of which
    one has no rows of that sign (no blend): that tread's :data:`CLIMB_LIMIT` / :data:`DESCENT_LIMIT`, or ''
    (D93 (humanedge): the human's climbs at 0.56-0.60 m and 0.47-0.50 m)."""
    mm = int(round(tread * 1000.0))
    treads = sorted({k[2] for k in STAIR_TABLE if k[0] == name})
    below, above = [t for t in treads if t < mm], [t for t in treads if t > mm]
    if not below or not above:
        return ""
    limits = CLIMB_LIMIT if sign > 0 else DESCENT_LIMIT
    ends = [t for t in (below[-1], above[0]) if not tabulated(name, t / 1000.0, sign) and (name, t) in limits]
    if not ends:
        return ""
    why = "; ".join(limits[(name, t)] for t in ends)
    return (f"; no {way} is designed at tread {tread:g} m: between treads {below[-1] / 1000.0:g} and "
            f"{above[0] / 1000.0:g} m only one has {way}s to blend: {why}")


def tread_design(model_name, rise, tread, *, branches=True) -> dict:
    """The design at an untabulated ``tread`` between two tabulated ones (:func:`tread_blend`), inside the
    range walked there.

    Raises
    ------
    ValueError
        If ``rise`` is outside :func:`tread_range` at ``tread`` (naming that range and why it ends), or
        inside a :data:`TREAD_HOLES` band (naming what the blend did there).
    """
    h, d = float(rise), float(tread)
    sign = 1 if h > 0.0 else -1
    name = model_name.split("~")[0]
    lo_d, hi_d = tread_neighbours(name, d, sign)
    lo, hi, why_lo, why_hi = tread_range(name, d, sign)
    if h < lo - 1e-9 or h > hi + 1e-9:
        raise ValueError(f"rise {h:g} m{' (stairs down)' if sign < 0 else ''} is beyond "
                         f"{_range_words(model_name, d)}: {why_lo if h < lo else why_hi}")  # fmt: skip
    for a, b, t_a, t_b, why in TREAD_HOLES.get((name, round(lo_d * 1000), round(hi_d * 1000), sign), ()):
        if min(a, b) + 1e-9 < h < max(a, b) - 1e-9 and t_a + 1e-9 < d < t_b - 1e-9:
            raise ValueError(f"rise {h:g} m{' (stairs down)' if sign < 0 else ''} falls in a gap of the "
                             f"designs blended at tread {d:g} m ({_range_words(model_name, d)}): {why}")
    return tread_blend(name, h, d, branches=branches)


def tread_blend(model_name, rise, tread, *, branches=True, match=True) -> dict:
    """The two neighbouring treads' designs at ``rise`` blended linearly in the tread (no range check).

    Each neighbouring tread's design at ``rise`` is :func:`stair_design`'s there (itself linear in the
    rise between rows 1 cm apart), or, strictly inside an interval with :data:`TREAD_BRANCHES`, that end's
    branch rows interpolated in rise: so the result is bilinear in (rise, tread) over the four rows around
    (rise, tread), linear in tread at a tabulated rise. The two ends are of one family (climbs in motion,
    descents held); a value one end lacks is what it walks with: a climb's swing timing and starting fall
    :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`'s (as :func:`_climb_row` pads), a descent's starting
    push the one :func:`starting_push` validates for it (as :func:`_with_push`; where neither end stores
    a push, the blend stores none and its own is validated at ``tread`` when it is walked). A climb's
    ``reach`` is then matched to the tread (:func:`matched_reach`; ``match=False``: the blend's own).
    Whether the blend walks is measured, not implied: docs/decisions.md D72 (treadgrid),
    :data:`TREAD_LIMITS`, :data:`TREAD_HOLES`.
    """
    h, d = float(rise), float(tread)
    sign = 1 if h > 0.0 else -1
    name = model_name.split("~")[0]
    lo_d, hi_d = tread_neighbours(name, d, sign)
    a = (d - lo_d) / (hi_d - lo_d)
    bridge = TREAD_BRANCHES.get((name, round(lo_d * 1000), round(hi_d * 1000), sign), {})
    ends = [_branch_design(bridge[round(t * 1000)], h) if round(t * 1000) in bridge
            else stair_design(name, h, t, branches=branches) for t in (lo_d, hi_d)]  # fmt: skip
    if sign > 0:
        from .tzafestas import STAIR_DESIGN

        fills = [dict(STAIR_DESIGN)] * 2
    elif any(DESCENT_PUSH in o for o in ends):  # one end stores its push (D56), the other its validated one
        from .. import models

        m = models.get(name)
        fills = [{DESCENT_PUSH: starting_push(m, h, t, tuple(sorted(o.items())))} if DESCENT_PUSH not in o
                 else {} for t, o in zip((lo_d, hi_d), ends, strict=True)]  # fmt: skip
    else:  # neither stores one: the blend's own push is validated at its tread, as a row's (_gait)
        fills = [{}, {}]
    out = {}
    for k in dict.fromkeys([*ends[0], *ends[1]]):
        u, v = (o[k] if k in o else f[k] for o, f in zip(ends, fills, strict=True))
        if isinstance(u, tuple):
            out[k] = tuple(float((1 - a) * p + a * q) for p, q in zip(u, v, strict=True))
        else:
            out[k] = float((1 - a) * u + a * v)
    if sign > 0 and match:  # the in-motion stride is not linear in the blend: ``reach`` matched to the tread
        out["reach"] = matched_reach(name, h, d, tuple(sorted(out.items())))
    return out


def _branch_design(rows, rise):
    """The design at ``rise`` from :data:`TREAD_BRANCHES` rows {rise in cm: (row, margin)}: the row, or the
    linear interpolation of the two whole centimetres around it (rows padded to one length as the table's)."""
    cms = sorted(rows)
    cm = rise * 100.0
    lo = max((c for c in cms if c <= cm + 1e-6), default=None)
    hi = min((c for c in cms if c >= cm - 1e-6), default=None)
    if lo is None or hi is None or hi - lo > 1:
        raise ValueError(f"rise {rise:g} m is outside the tread branch rows ({cms[0] / 100:g} to "
                         f"{cms[-1] / 100:g} m, 1 cm apart)")  # fmt: skip
    x_lo, x_hi = (_row(rows[c][0], rise) for c in (lo, hi))
    n = max(len(x_lo), len(x_hi))
    if rise > 0.0:
        x_lo, x_hi = _climb_row(x_lo, n), _climb_row(x_hi, n)
    w = 0.0 if hi == lo else (cm - lo) / (hi - lo)
    return _options((1 - w) * x_lo + w * x_hi, rise)


#: Steps of the nominal walk whose last :data:`STRIDE_MEAN` strides :func:`matched_reach` matches to
#: the tread (an even count: a blended climb's stride alternates long and short by a few mm).
MATCH_STEPS, STRIDE_MEAN = 12, 4
#: Halvings of a secant step of :func:`matched_reach` whose walk fails before it gives up (D84 (humanmid)).
MATCH_BACKTRACKS = 4


@lru_cache(maxsize=512)
def matched_reach(model_name, rise, tread, items) -> float:
    """``reach`` (m) of the climb design ``items`` for which its limit cycle's stride is ``tread``.

    A blend of two treads' climbs lands in motion where the foot meets the tread, not at the designed
    posture, and its stride is off the tread by up to 6.5 mm (tzafestas-small, 0.06 m at 0.37 m): a
    long flight drifts the feet that much per stair onto a riser or a nose. As the table's own search
    does for a new rise (:func:`_match_stride`), a secant on ``reach`` on the nominal model under
    computed torque (:func:`simulate_design`, :data:`MATCH_STEPS` steps, the mean of the last
    :data:`STRIDE_MEAN` strides) brings it within 0.2 mm, in 2-4 walks (~0.1 s; cached). A blend whose
    stride is within the table's :data:`STRIDE_TOLERANCE` keeps its ``reach`` (the rows themselves are
    off by up to that: between 0.35 and 0.362 m, where the stance foot's margin against slipping in
    step 2 is thin, matched exactly the 0.05-0.06 m blends slip there, as they are they walk). The first
    secant step is sized for the small biped (1.5 mm of reach per mm of stride; its stride moves 1.0-1.2 mm
    per mm of reach); the human-sized biped's moves 5-8 mm, so that step overshoots into a walk that fails:
    a step whose walk fails is halved back towards the last reach that walked, up to
    :data:`MATCH_BACKTRACKS` times (D84 (humanmid); before, the matching stopped there and kept a stride
    7.6 mm long, tzafestas-human 0.10 m at 0.515 m). If the blend's own walk fails, its ``reach`` is kept
    (and the walk it plans fails its verification).
    """
    from .. import models

    model, o = models.get(model_name), dict(items)

    def err(reach):
        try:
            r = simulate_design(model, rise, tread, {**o, "reach": reach}, steps=MATCH_STEPS)
        except ValueError:
            return None
        imps = [i for i in r.impacts if abs(i.step_height - rise) < 1e-6]
        if len(imps) < MATCH_STEPS or not r.status.success:
            return None
        return float(np.mean([i.step_length for i in imps[-STRIDE_MEAN:]]) - tread)

    a = o["reach"]
    ea = err(a)
    if ea is None or abs(ea) <= STRIDE_TOLERANCE:  # within the table's own tolerance: the blend as it is
        return a
    # the first step as _match_stride's (sized for the small biped); a step that overshoots into a walk
    # that fails (the human's stride moves 5-8 mm per mm of reach, D84 (humanmid)) is halved back
    *_, best = stride_secant(err, a, ea, a + 1.5 * ea, iters=6, fit=2e-4, backtracks=MATCH_BACKTRACKS)
    return float(best[1])


def stride_secant(err, a, ea, b, *, iters, fit, backtracks=0):
    """The secant that puts a design's stride on the tread, shared by its three correctors.

    ``err(s)`` is the stride's error (m) at the parameter ``s`` (None where the walk fails), ``ea`` its
    value at ``a`` and ``b`` the first trial. Up to ``iters`` walks: each stops the search when its
    error is within ``fit``, equals the last (no slope) or is None (a failed walk, first halved back
    towards ``a`` up to ``backtracks`` times); else the next trial is the secant's root. Used by
    :func:`_match_stride` and :func:`matched_reach` (on ``reach``) and
    :func:`bipedlab.gaits.stair_homotopy.stride_by_timing` (on the swing's timing).

    Returns
    -------
    (a, ea, b, eb, best)
        The last two trials (``b`` the last tried, or after ``iters`` walks the secant's untried next
        one, ``eb`` None where no walk was made or the last failed) and ``best``, the (abs(error),
        parameter) of the smallest error met, ``a`` included.
    """
    best = (abs(ea), a)
    eb = None
    for _ in range(iters):
        eb = err(b)
        for _ in range(backtracks):
            if eb is not None:
                break
            b = 0.5 * (a + b)
            eb = err(b)
        if eb is None:
            break
        best = min(best, (abs(eb), b))
        if abs(eb) < fit or eb == ea:
            break
        a, ea, b = b, eb, b - eb * (b - a) / (eb - ea)
    return a, ea, b, eb, best


#: Descents deeper than this (m) are planned step by step before the walk (D44): each steady step
#: re-anchored at the post-impact state the step before leaves on the nominal model
#: (:func:`anchored_descent`). The starting step lands off the periodic one and, at -0.04 m, the
#: periodic step started from there scuffs the nose; re-anchored, each step starts where the
#: biped is, and the steps converge to the periodic one.
ANCHORED_BELOW = -0.0205
#: Steps planned re-anchored; the periodic step (:func:`~bipedlab.gaits.tzafestas.descent_gait`'s
#: steady one) serves every later step.
ANCHOR_STEPS = 20


def _gait(model, rise, tread, options, steps=ANCHOR_STEPS):
    """The family's gait for ``rise`` at ``options`` (a design's parameters, others overridden)."""
    from .tzafestas import descent_gait, stair_gait

    if rise < 0.0 and dict(options).get("start_rate") is None:
        items = tuple(sorted((k, v) for k, v in dict(options).items() if k != "start_rate"))
        options = {**dict(options), "start_rate": starting_push(model, rise, tread, items)}
    if rise < ANCHORED_BELOW:
        items = tuple(sorted(dict(options).items()))
        return anchored_descent(model, rise, tread, items, min(steps, ANCHOR_STEPS))
    if rise < 0.0:
        return descent_gait(model, rise, tread=tread, **_gait_options(options))
    if held_climb(options):  # a climb within 1 cm of level ground (NEAR_LEVEL, D69 (lowsmall))
        from .held_climb import held_climb_gait

        return held_climb_gait(model, rise, tread=tread, **dict(options))
    opts = {**model_options(model.name), **dict(options)}
    return stair_gait(model, rise, tread=tread + opts.pop("reach", 0.0), **opts)


def _gait_options(options) -> dict:
    """A descent design's options without those its plan alone reads (:data:`_PLAN_ONLY`): the gait's."""
    return {k: v for k, v in dict(options).items() if k not in _PLAN_ONLY}


def _default_push(model):
    """Fig. 8's per-leg-length push (rad/s), as :func:`~bipedlab.gaits.tzafestas._start` gives it."""
    leg = sum(s.length for s in model.legs[0])
    return 0.75 * math.sqrt(leg / 0.634)


def starting_step_landing(model, rise, tread, options, start_rate):
    """The starting step (Fig. 8) of the descent design ``options`` pushed at ``start_rate``, walked on
    the nominal model (computed torque, :data:`BANDWIDTH`, :data:`MU`): (lands, margin).

    ``lands``: the swing foot touches down one stair down, on its tread 2 cm clear of the riser and
    of the next nose, with no contact violation (slip, lift-off, scuff, penetration, trip) and an
    admissible impact (Chevallereau et al. 2004 eq. (20), (23): impulse upward, inside the cone,
    trailing foot lifting off). ``margin``: the impact's worst cone margin (N s / 10) and the
    trailing foot's lift-off velocity (/ 1 cm/s), the smaller (negative when it does not land).
    """
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..sim.simulate import InitialState
    from ..terrain import Staircase
    from .reference import StepReference
    from .tzafestas import descent_gait

    plan = descent_gait(model, rise, tread=tread, **{**_gait_options(options), "start_rate": start_rate})
    ct = ComputedTorque(model, StepReference(plan.reference.tables[:1]), bandwidth=BANDWIDTH,
                        outputs=plan.outputs)  # fmt: skip
    terrain = Staircase(rises=(rise,) * 3, tread=tread, start=0.2)
    r = simulate(model, ct, initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)), terrain=terrain,
                 steps=1, mu=MU, contact="record")  # fmt: skip
    if not r.impacts:
        return False, -1.0
    imp = r.impacts[0]
    cone = min(imp.impulse[0] + MU * imp.impulse[1], -imp.impulse[0] + MU * imp.impulse[1], imp.impulse[1])
    margin = min(cone / 10.0, imp.trailing_foot_velocity[1] / 0.01)
    x, y = imp.foot
    lands = (abs(y - rise) < 1e-6 and 0.2 + 0.02 < x < 0.2 + tread - 0.02 and imp.admissible
             and not any(e.kind.name in _VIOLATIONS for e in r.events))  # fmt: skip
    return lands, (margin if lands else min(margin, -1e-3))


#: Pushes tried, after the matched one and the default, for a starting step that lands (rad/s).
_PUSHES = (0.6, 0.65, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1)


@lru_cache(maxsize=256)
def starting_push(model, rise, tread, options):
    """The push (start rate, rad/s) of a descent's starting step (Tzafestas et al. 1996 Fig. 8),
    validated on the nominal model (:func:`starting_step_landing`).

    First the rate whose starting step ends on the periodic cycle (the design's own,
    :func:`~bipedlab.gaits.tzafestas.descent_gait` with no ``start_rate``); where that step does not
    land one stair down admissibly, the default push, then :data:`_PUSHES`; the first that lands.
    Why (docs/decisions.md D44, descfix): the matched push grows with the depth (0.83 rad/s at
    -0.010 m, 1.26 at -0.017 m; beyond -0.017 m none exists and the default 0.75 served), and at
    -0.016 and -0.017 m the biped then falls forward faster than the time-indexed swing moves the
    foot: it comes down on the upper tread 1 cm before the nose, the trailing foot pushed into the
    ground (an inadmissible impact). Where no push lands, the matched one is returned (the walk
    then fails on its first step and a mixed plan refuses it, naming the step). ``options``: the
    design's items without ``start_rate`` (a tuple: cached).
    """
    from .tzafestas import descent_gait

    matched = float(descent_gait(model, rise, tread=tread, **_gait_options(options)).dtheta0[0])
    seen = []
    for w in (matched, _default_push(model), *_PUSHES):
        if any(abs(w - v) < 1e-9 for v in seen):
            continue
        seen.append(w)
        if starting_step_landing(model, rise, tread, options, w)[0]:
            return w
    return matched


@lru_cache(maxsize=64)
def anchored_descent(model, rise, tread, options, steps=ANCHOR_STEPS):
    """A uniform descent planned step by step: the starting step, then ``steps`` - 1 steady steps each
    re-anchored at the post-impact state the one before leaves, then the periodic step.

    Each steady step is :func:`~bipedlab.gaits.tzafestas.descent_step` (the design's shape and held
    touchdown posture) started at that state, found by simulating the step before under computed
    torque on the nominal model (which tracks a reference that starts at its state exactly: the
    exactly tracked motion, Chevallereau et al. 2004 §III; docs/decisions.md D28, D37, D44). A held
    touchdown leaves the same posture at every step, so the re-anchored steps differ from the
    periodic one only by the stance rate, and converge to it. ``options``: the design's items
    (a tuple, so the plan is cached). A step that does not land one stair down ends the plan there
    (the rest is the periodic step; the walk then fails, which is what the score sees).
    """
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..sim.simulate import InitialState
    from ..terrain import Staircase
    from .plan import GaitPlan
    from .reference import StepReference
    from .tzafestas import descent_gait

    o = dict(options)
    plan = descent_gait(model, rise, tread=tread, **_gait_options(o))
    start, periodic = plan.reference.tables
    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=0.2)
    tables = [start]
    state = InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0))
    for k in range(1, steps):
        ct = ComputedTorque(model, StepReference((tables[-1],)), bandwidth=BANDWIDTH, outputs=plan.outputs)
        r = simulate(model, ct, initial=state, terrain=terrain, steps=1, mu=MU, contact="record")
        if not r.impacts or abs(r.impacts[0].foot[1] - k * rise) > 1e-6:
            break
        imp = r.impacts[0]
        th, dth = model.relabel(imp.theta, imp.dtheta_plus)
        tables.append(paced_descent_step(model, rise, tread, o, th, dth, float(imp.dtheta_minus[0])))
        state = InitialState(np.asarray(th), np.asarray(dth), 1 - state.stance, tuple(imp.foot))
    return GaitPlan(StepReference((*tables, periodic)), plan.theta0, plan.dtheta0, plan.outputs, 0.0)


def paced_descent_step(model, rise, tread, options, theta_plus, dtheta_plus, arrival_rate):
    """:func:`~bipedlab.gaits.tzafestas.descent_step` from a post-impact state, its time paced.

    The reference is indexed by time and the body's progress by the stance rate: a biped arriving
    (stance rate ``arrival_rate`` just before the impact) slower than the periodic step's gets a
    step as much slower (faster, faster; the ratio clipped to 0.7-1.4), so that the swing foot keeps
    its place relative to the body over the nose (unpaced, the clearance moves ~8 mm per 0.16 rad/s
    at -0.04 m, D44): a first-order, per-step version of a stance-angle indexed swing. A design's
    ``pace_gain`` (:data:`DESCENT_PACE`, the rows below -0.07 m, D92 (crouch)) raises the ratio to that power:
    below -0.07 m a biped arriving at 1.7 rad/s from its starting step (the cycle's 2.3) slows over the
    vertical more than in proportion, and the swing paced in proportion lands on its own tread.
    """
    from .tzafestas import _cycle, _descent_posture, descent_step

    o = options
    ks = o.get("stance_knee", 0.0)
    qh, qk = _descent_posture(model, rise, tread, o["swing_knee"], ks)
    omega = _cycle(model, o["step_time"], qh, qk, o["swing_fraction"], o["knee_fraction"], o["knee_lift"],
                   o["lift_fraction"], rise, ks, o.get("yield_fraction", 0.0),
                   o.get("start_load", 1.0)).omega  # fmt: skip
    paced = paced_options(o, omega, arrival_rate)
    return descent_step(model, rise, theta_plus, dtheta_plus, tread=tread, **paced)


def paced_options(options, omega, arrival_rate) -> dict:
    """The descent design ``options`` with its ``step_time`` paced for a biped arriving at ``arrival_rate``
    (rad/s) onto a step whose periodic cycle arrives at ``omega``: times (omega / arrival) clipped to 0.7-1.4,
    raised to the design's :data:`DESCENT_PACE` gain where it has one (D44, D92); the gain itself removed.
    :func:`paced_descent_step`'s rule, shared with the mixed planner's paced steps."""
    o = dict(options)
    pace = float(np.clip(omega / max(arrival_rate, 1e-3), 0.7, 1.4))
    gain = o.pop(DESCENT_PACE, 1.0)
    if gain != 1.0:  # a crouched row's (D92): a slow arrival stalls over the vertical unless paced more
        pace = pace ** check.positive(DESCENT_PACE, gain)
    return {**o, "step_time": o["step_time"] * pace}


def staircase_gait(model, rises, tread, **overrides):
    """The stair gait for a flight of ``rises`` (one per stair), at the table's design for the rise.

    A uniform flight up is :func:`~bipedlab.gaits.tzafestas.stair_gait` at :func:`stair_design`'s
    options, down :func:`~bipedlab.gaits.tzafestas.descent_gait`; ``overrides`` replace them (a
    study's or a user's gait options). A mixed flight is :func:`mixed_staircase_gait`.

    Raises
    ------
    ValueError
        If a rise is outside the tabulated range (naming the range and the limit).
    """
    rises = tuple(check.finite(f"rises[{k}]", r) for k, r in enumerate(rises))
    if len(set(rises)) > 1:
        from .mixed_staircase import mixed_staircase_gait

        return mixed_staircase_gait(model, rises, tread, **overrides)
    opts = {**stair_design(model.name, rises[0], tread), **overrides}
    from ..planning.planner import PlanRefused

    try:
        return _gait(model, rises[0], tread, opts)
    except (ValueError, ArithmeticError) as err:  # a design that exists but does not step from its start
        raise PlanRefused(f"rise {rises[0]:g} m at tread {tread:g} m: the design for it does not walk from "
                          f"its starting step ({err}); {_range_words(model.name, tread)}") from None


# -- the search -----------------------------------------------------------------------------------
def simulate_design(model, rise, tread, options, *, steps=SCORE_STEPS, mu=MU):
    """Climb (or descend) ``steps`` stairs of ``rise``, the family's gait at ``options`` (CT, exact model).

    Returns the :class:`~bipedlab.sim.result.Result` (contact="record": every violation logged).
    """
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..terrain import Staircase

    plan = _gait(model, rise, tread, options, steps)
    ct = ComputedTorque(model, plan.reference, bandwidth=BANDWIDTH, outputs=plan.outputs, blend=plan.blend)
    # The first riser 0.2 m ahead of the stance foot, as Scenario's stairs.
    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=0.2)
    return simulate(model, ct, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=steps, mu=mu,
                    contact="record")  # fmt: skip

#: Steps of the walk started on a descent's periodic step that its score also walks.
CYCLE_STEPS = 3


def simulate_cycle(model, rise, tread, options, *, steps=CYCLE_STEPS, mu=MU):
    """A descent started on its periodic step (post-impact state of the cycle, the stance foot on the
    first tread): the walk the starting step converges to, which the score's short walk reaches
    only in part (the starting step lands off the cycle when no push lands on it)."""
    from ..control.computed_torque import ComputedTorque
    from ..sim import simulate
    from ..sim.simulate import InitialState
    from ..terrain import Staircase
    from .reference import StepReference
    from .tzafestas import _cycle, _descent_posture, descent_step

    o = dict(options)
    ks = o.get("stance_knee", 0.0)
    qh, qk = _descent_posture(model, rise, tread, o["swing_knee"], ks)
    T = o["step_time"]
    c = _cycle(model, T, qh, qk, o["swing_fraction"], o["knee_fraction"], o["knee_lift"], o["lift_fraction"],
               rise, ks, o.get("yield_fraction", 0.0), o.get("start_load", 1.0))  # fmt: skip
    table = descent_step(model, rise, c.theta_plus, c.dtheta_plus, tread=tread, **o)
    ct = ComputedTorque(model, StepReference((table,)), bandwidth=BANDWIDTH, outputs=_outputs(model))
    terrain = Staircase(rises=(rise,) * (steps + 3), tread=tread, start=0.2)
    init = InitialState(c.theta_plus, c.dtheta_plus, 0, (tread, rise))
    return simulate(model, ct, initial=init, terrain=terrain, steps=steps, mu=mu, contact="record")


def _outputs(model):
    from ..control.computed_torque import torso_vertical_outputs

    return torso_vertical_outputs(model)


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
    terms = margin_terms(result, rise, tread, mu)
    if terms is None:
        return -1.0 - float(steps)
    m = float(min(v for k, v in terms.items() if k not in ("events", "steps made")))
    if terms["events"]:
        m = min(m, 0.0) - 0.1 * terms["events"]
    made = terms["steps made"]
    short = steps - made + (len(result.impacts) - made)
    if short or not result.status.success:  # graded by what was made, so a search can climb out
        return -1.0 - float(short) + 0.5 * math.tanh(m)
    return m


def margin_terms(result, rise, tread, mu=MU) -> dict | None:
    """:func:`walk_margin`'s terms one by one, each scaled as it is there, or None where no touchdown is one
    stair of ``rise``: ``impulse`` (the impacts' cone margins, Chevallereau et al. 2004, eq. (20), / 10 N s),
    ``liftoff`` (the trailing foot's vertical velocity at each impact, eq. (23), / 1 cm/s), ``friction``
    (mu F_n - |F_t| over the support phases / 10 % of the weight), ``normal`` (F_n, likewise), ``stride``
    (the limit cycle's stride within :data:`STRIDE_TOLERANCE` of the tread, as a fraction), ``nose`` (going
    down), ``events`` (the contact events the margin is docked 0.1 for) and ``steps made`` (the touchdowns
    one stair of ``rise``)."""
    imps = [i for i in result.impacts if abs(i.step_height - rise) < 1e-6]
    if not imps:
        return None
    ft, fn = result.reaction[:, 0], result.reaction[:, 1]
    ok = np.isfinite(fn)
    w = 0.1 * result.total_mass * result.gravity
    # The limit cycle's stride must be the tread: a stride off by d drifts the feet d per stair
    # towards a riser or a nose, which a long flight trips on (a 8 mm shortfall trips in 23 steps).
    stride = np.mean([i.step_length for i in imps[-3:]])
    terms = {"impulse": min(min(i.margins[0] / 10.0, i.margins[1] / 10.0) for i in imps),
             "liftoff": min(i.margins[2] * 100.0 for i in imps),
             "friction": float(np.min(mu * fn[ok] - np.abs(ft[ok]))) / w,
             "normal": float(np.min(fn[ok])) / w,
             "stride": float((STRIDE_TOLERANCE - abs(stride - tread)) / STRIDE_TOLERANCE)}  # fmt: skip
    kinds = ("SCUFF", "PENETRATION", "TRIP")
    if rise < 0.0:  # going down, the swing foot passes over the stance tread and its nose
        terms["nose"] = (nose_clearance(result, tread) - NOSE_CLEARANCE) / NOSE_CLEARANCE
        # and a slip or lift-off the reaction's samples miss (0.5 ms after an impact, where the
        # sampled reaction is undefined) still counts (a -0.03 m design found without this slipped
        # there at its first impact and was tabulated on a positive margin).
        kinds += ("SLIP", "LIFTOFF", "INADMISSIBLE_IMPACT")
    terms["events"] = sum(len(result.events_of(k)) for k in kinds)
    terms["steps made"] = len(imps)
    return terms


#: Least clearance of the swing foot over the stance tread going down (m, :func:`nose_clearance`):
#: a design that grazes it lands short once its speed drifts (the descents' searches found designs
#: whose 10-step walk was clean and whose 18th step landed on its own tread).
NOSE_CLEARANCE = 0.005


def nose_clearance(result, tread, start=0.2, window=0.02):
    """Least clearance (m) of the swing foot over the stance tread going down: its height above that
    tread while ahead of the lift-off and behind the tread's nose (the front edge of a staircase
    whose first riser is at ``start``), and its distance from the nose's corner once past it
    (within ``window``); negative inside the stair. The contact monitors see a foot that touches;
    this sees one that grazes (a design with 0.5 mm to spare landed on its own tread once its speed
    drifted by 0.5 %)."""
    rel = result.swing_foot_offsets()
    stance_x = result.foot[:, 0]
    nose = np.where(stance_x < start, start, start + np.ceil((stance_x - start) / tread + 1e-9) * tread)
    dx, dy = stance_x + rel[:, 0] - nose, rel[:, 1]  # the stance foot stands on the tread
    over = (rel[:, 0] > -0.5 * tread) & (dx <= 0.0)
    past = (dx > 0.0) & (dx < window)
    gaps = np.concatenate([dy[over], np.hypot(dx[past], dy[past])])
    return float(np.min(gaps)) if gaps.size else 0.0


def corner_clearance(result, rises, tread, start=0.2):
    """Least distance (m) from the swing foot to an edge of the staircase of ``rises`` (first riser at
    ``start``) over a simulated walk: the corners at the top of each riser, (start + i tread,
    max(H_i, H_i+1)). The contact monitors see a foot that touches a riser (a trip); this sees one
    that passes closer than the next walk's numerical differences."""
    rel = result.swing_foot_offsets()
    foot = np.asarray(result.foot)[:, :2] + rel
    h = np.concatenate([[0.0], np.cumsum(rises)])
    cx = start + tread * np.arange(len(rises))
    cy = np.maximum(h[:-1], h[1:])
    d = np.hypot(foot[:, :1] - cx[None, :], foot[:, 1:2] - cy[None, :])
    return float(d.min()) if d.size else math.inf


def clean(result, rise) -> bool:
    """Every step one stair of ``rise``, every impact admissible, no contact violation recorded."""
    heights = all(abs(i.step_height - rise) < 1e-6 and i.admissible for i in result.impacts)
    return result.status.success and heights and not any(result.events_of(k) for k in _VIOLATIONS)


def _score(model, rise, tread, x, steps, margin=None):
    """The search's objective (maximised): the worst margin, capped, less a torso-lean penalty. ``margin``:
    the scored walk's margin in place of :func:`walk_margin` (a user biped's climb with the stair edges'
    clearance in it, ``stair_homotopy.climb_margin``)."""
    if rise < 0.0 and (x[0] < _MIN_SWING_KNEE or (len(x) > 7 and x[7] < 0.0) or (len(x) > 8 and x[8] < 0.0)):
        # a straight swing leg (the edge of the reach), a hyperextended stance knee, a yield before the impact
        return -10.0, -10.0
    try:
        r = simulate_design(model, rise, tread, _options(x, rise), steps=steps)
    except ValueError:  # no touchdown posture or a parameter out of its domain
        return -10.0, -10.0
    m = (walk_margin if margin is None else margin)(r, rise, tread, steps)
    if rise < 0.0:  # the descents keep the torso vertical: no lean to trade, the margin is all
        if m > 0.0:  # and the periodic step itself, where the walk converges (~15 steps)
            cyc = simulate_cycle(model, rise, tread, _options(x, rise))
            m = min(m, walk_margin(cyc, rise, tread, CYCLE_STEPS))
        return min(m, 1.0), m
    return min(m, _ENOUGH) - _LEAN_WEIGHT * abs(x[1]) * (m > 0), m


def _match_stride(model, rise, tread, x, steps, n, iters=6):
    """Secant on ``reach`` until the limit cycle's stride is the tread (a new rise's first-order effect)."""
    i_reach = SEARCHED.index("reach")

    def err(reach):
        n[0] += 1
        y = x.copy()
        y[i_reach] = reach
        try:
            r = simulate_design(model, rise, tread, _options(y), steps=steps)
        except ValueError:
            return None
        imps = [i for i in r.impacts if abs(i.step_height - rise) < 1e-6][1:]
        return None if not imps else float(np.mean([i.step_length for i in imps[-3:]]) - tread)

    a, ea = x[i_reach], err(x[i_reach])
    if ea is None:
        return x
    # the first step: the stride shortens about 1.5 mm per mm of reach (tzafestas-small, 10 cm)
    a, ea, b, eb, _ = stride_secant(err, a, ea, a + 1.5 * ea, iters=iters, fit=2e-4)
    x = x.copy()
    x[i_reach] = b if eb is not None else a
    return x


def _rescue(model, rise, tread, x, steps, steps_, n):
    """A warm start that fails its walk is replaced by the best of its coordinate neighbours.

    A failed walk scores on a plateau (its margin saturates: the simplex does not move); one
    parameter moved by 2 or 4 simplex steps either way often walks (going down, a starting step
    whose swing foot touched the level ground before the first nose, cured by its knee lift).
    """
    best, fx = x, _score(model, rise, tread, x, steps)[0]
    n[0] += 1
    if fx >= 0.0:
        return x
    for i in range(len(x)):
        for k in (2.0, -2.0, 4.0, -4.0):
            y = x.copy()
            y[i] += k * steps_[i]
            n[0] += 1
            fy = _score(model, rise, tread, y, steps)[0]
            if fy > fx:
                best, fx = y, fy
    return best


def search_design(model, rise, tread, warm, *, steps=SCORE_STEPS, maxiter=300, margin=None):
    """Nelder-Mead over :func:`searched` from ``warm``; returns (x, worst margin, evaluations, seconds).

    Climbs first match the stride by a secant on ``reach``; descents land where designed. ``margin``: the
    objective's margin of the scored walk in place of :func:`walk_margin` (:func:`_score`; the warm start's
    rescue keeps the table's), e.g. a user biped's climb with the stair edges' clearance in it
    (``stair_homotopy.climb_margin``).
    """
    from scipy.optimize import minimize

    t0 = time.perf_counter()
    if rise < 0.0:
        warm = _row(warm, rise)  # a design from before the delayed yield: yield_fraction 0
    best = {"f": -np.inf, "x": np.asarray(warm, float), "m": -np.inf}
    n = [0]
    if rise > 0.0:
        warm = _match_stride(model, rise, tread, np.array(warm, float), steps, n)
    steps_ = (_STEPS + _STRIDE_STEPS + _START_STEPS if rise > 0.0 else _DESCENT_STEPS)[:len(warm)]
    warm = _rescue(model, rise, tread, np.asarray(warm, float), steps, steps_, n)

    def f(x):
        n[0] += 1
        s, m = _score(model, rise, tread, x, steps, margin)
        if s > best["f"]:
            best.update(f=s, x=np.array(x), m=m)
        return -s

    simplex = [np.asarray(warm, float)] + [np.asarray(warm, float) + np.eye(len(warm))[i] * steps_[i]
                                           for i in range(len(warm))]  # fmt: skip
    minimize(f, warm, method="Nelder-Mead",
             options=dict(initial_simplex=np.array(simplex), maxfev=maxiter, xatol=1e-3, fatol=1e-3))
    return best["x"], best["m"], n[0], time.perf_counter() - t0


def search_table(model, tread=0.362, *, rises=None, steps=SCORE_STEPS, maxiter=600, seed=None, log=print):
    """Continuation from 0.10 m outward over ``rises`` (default 5 mm apart): {key: (x, margin)}.

    ``seed`` = (rise, design): continue from that design instead (an entry of the table, to
    extend it); default (0.10, :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`); (0.0,
    :data:`LEVEL_DESIGN`) continues the descents from level ground (rises of the seed's sign only).
    Each rise starts from the design of its neighbour towards the seed's rise; a direction stops at
    the first rise whose best design's margin is below :data:`MIN_MARGIN` (after further searches from each
    design found so far, nearest first). Whole centimetres are tabulated, if the design also walks
    :data:`VERIFY_STEPS` steps with every margin positive.
    """
    first = None
    from .tzafestas import STAIR_DESIGN

    h0, x10 = (0.10, [STAIR_DESIGN.get(k, 0.0) for k in SEARCHED]) if seed is None else seed
    if rises is None:  # continuation 5 mm apart
        rises = [round(0.005 * k, 3) for k in (range(1, 41) if h0 > 0.0 else range(-30, 0))]
    # A family continues within its sign: the climbs' designs (SEARCHED) are not descents'
    # (DESCENT_SEARCHED, continued from LEVEL_DESIGN at rise 0).
    rises = [r for r in rises if (r > 0.0) == (h0 > 0.0) and r != 0.0]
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
            what = f"torso lean {x[1]:.3f} rad" if rise > 0.0 else f"swing knee {x[0]:.3f} rad"
            log(f"rise {rise:+.3f} m: margin {m:.3f}, {what}, {n} simulations, {dt:.1f} s")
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
            r_long = simulate_design(model, rise, tread, _options(x4, rise), steps=VERIFY_STEPS)
            m_long = walk_margin(r_long, rise, tread, VERIFY_STEPS)
            log(f"    {VERIFY_STEPS} steps: margin {m_long:.3f}, design {x4}")
            if m_long > 0.0 and (rise > 0.0 or clean(r_long, rise)):
                table[_key(model.name, rise, tread)] = (x4, round(float(m_long), 4))
    return table


# -- designs beyond the first table (gaits/stair_envelope.py: other treads, tzafestas-human) -----------
def model_options(model_name) -> dict:
    """The stair gait's options that a model keeps fixed besides :data:`SEARCHED` (none by default)."""
    from .stair_envelope import MODEL_OPTIONS

    return dict(MODEL_OPTIONS.get(model_name.split("~")[0], {}))


from .stair_envelope import EXTRA_DESIGNS as _EXTRA  # noqa: E402

STAIR_TABLE.update(_EXTRA)


# -- short treads (docs/decisions.md D64 (tread30)): the swing's timing and the starting step's fall -------
def climb_score(model, rise, tread, x, steps=20, graded=False) -> float:
    """A climb's objective for the short-tread continuations: :func:`walk_margin` capped at 0.3, less
    0.1 per rad of torso lean; a walk that makes every step and whose only violations are scuffs is
    graded by the deepest one (-0.1 a scuff + 100 x its depth in m, negative), so that a search sees a
    graze grow shallower (on the shortest treads the starting step's trailing foot grazes its tread).
    ``graded``: a walk that is not clean scores :func:`~bipedlab.gaits.stair_envelope.graded_margin`
    instead (by how far it got: at 0.30 m the 60-step walks fail late, as the stride drifts) and the
    lean is not traded."""
    try:
        r = simulate_design(model, rise, tread, _options(tuple(x), rise), steps=steps)
    except ValueError:  # no touchdown posture or a parameter out of its domain
        return -100.0 if graded else -10.0
    m = walk_margin(r, rise, tread, steps)
    if graded:
        from .stair_envelope import graded_margin

        whole = clean(r, rise) and len(r.impacts) >= steps
        return min(m, _ENOUGH) if whole else graded_margin(r, rise, tread, steps)
    kinds = {k for k in _VIOLATIONS if r.events_of(k)}
    if kinds and kinds <= {"SCUFF"} and len(r.impacts) >= steps:
        scuffs = r.events_of("SCUFF")
        return -0.1 * len(scuffs) + 100.0 * min(e.value for e in scuffs)
    return min(m, _ENOUGH) - _LEAN_WEIGHT * abs(x[1]) * (m > 0)


def _climb_search(model, rise, tread, x, steps, maxiter, graded=False, scale=1.0):
    from scipy.optimize import minimize

    best = {"f": -np.inf, "x": np.asarray(x, float)}

    def f(y):
        s = climb_score(model, rise, tread, y, steps, graded)
        if s > best["f"]:
            best.update(f=s, x=np.array(y))
        return -s

    x = np.asarray(x, float)
    st = scale * np.array((_STEPS + _STRIDE_STEPS + _START_STEPS)[:len(x)])
    simplex = np.array([x] + [x + np.eye(len(x))[i] * st[i] for i in range(len(x))])
    tol = (1e-5, 1e-6) if graded else (1e-4, 1e-5)
    minimize(f, x, method="Nelder-Mead", options=dict(initial_simplex=simplex, maxfev=maxiter, xatol=tol[0],
                                                      fatol=tol[1]))  # fmt: skip
    return tuple(round(float(v), 6) for v in best["x"]), float(best["f"])


def continue_climb(model, x, *, rise, treads=(), rises=(), tread=None, steps=20, maxiter=500, log=print,
                   graded=False, scale=1.0):
    """Continue a climb design (10, 13 or 17 values) in tread at ``rise``, then in rise at the last tread.

    Each point: Nelder-Mead on :func:`climb_score` (``steps`` scored, ``maxiter`` simulations) from the
    point before; a tread continuation stops at the first tread whose design does not walk ``steps``
    stairs cleanly, a rise continuation at the first rise whose score is not positive. Whole centimetres
    whose design walks :data:`VERIFY_STEPS` stairs cleanly with a positive margin are returned as table
    rows {key: (design, 60-step margin)} (docs/decisions.md D64 (tread30)). Designs are rounded to 6
    decimals, not the table's usual 4: at 0.312 m rounding to 4 moved the steady stride by 3 mm.
    """
    t0 = time.perf_counter()
    d = tread
    for d in treads:
        y, s = _climb_search(model, rise, d, x, steps, maxiter, graded, scale)
        r = simulate_design(model, rise, d, _options(y, rise), steps=steps)
        ok = clean(r, rise) and len(r.impacts) >= steps
        log(f"tread {d:.4f} m, rise {rise:+.3f} m: score {s:.3f}, {steps} steps clean {ok} "
            f"[{time.perf_counter() - t0:.0f} s]\n    {y}")  # fmt: skip
        if not ok:
            return {}
        x = y
    table = {}
    for h in rises:
        y, s = _climb_search(model, h, d, x, steps, maxiter, graded, scale)
        r = simulate_design(model, h, d, _options(y, h), steps=VERIFY_STEPS)
        m, ok = walk_margin(r, h, d, VERIFY_STEPS), clean(r, h)
        log(f"tread {d:.4f} m, rise {h:+.3f} m: score {s:.3f}, {VERIFY_STEPS} steps margin {m:.4f} clean "
            f"{ok} [{time.perf_counter() - t0:.0f} s]\n    {y}")  # fmt: skip
        if s <= 0.0:
            break
        x = y
        if abs(h * 100.0 - round(h * 100.0)) < 1e-6 and m > 0.0 and ok:
            table[_key(model.name, h, d)] = (y, round(float(m), 4))
    return table
