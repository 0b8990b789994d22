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
# The torso's bound 0.9 rad, the swing hip's 1.0 and knee's 0.9 (0.6, 0.8, 0.7 until the climbs
# beyond +10 %, which reached them: the swing leg folds to reach the foothold up the ramp).
_HI = np.array([1.0, 0.9, 0.6, 0.6, 1.6, 0.75, 0.4, 0.9, 0.4, 0.5])
_STEPS = np.array([0.04, 0.04, 0.03, 0.03, 0.1, 0.05, 0.03, 0.04, 0.03, 0.05])

#: The level-ground walking gait's settings (scenario.TZAFESTAS_WALK), the searches' first seed.
WALKING = dict(q_h=0.40, q_k=0.30, swing_time=0.24, knee_time=0.24, knee_lift=0.7, lift_fraction=0.5,
               stance_knee=0.0, torso=0.0, hip_raise=0.0, start_knee=0.2)  # fmt: skip

#: (model, slope in whole percent) -> (settings in :data:`SEARCHED` order, the cases that walk
#: 20 steps clean: "CT exact" and the corners of :data:`~bipedlab.gaits.stair_envelope.CORNERS`
#: under the sliding mode). Found by benchmarks/ramp_designs.py (:func:`search_ramp`; the grades
#: beyond +-5 % by continuation); see docs/planner.md "Ramps".
RAMP_DESIGNS: dict = {
    ("tzafestas-small", -14): (
        (0.38725, 0.3196, 0.23693, 0.25329, 0.40682, 0.5779, 0.0, -0.02031, 0.08438, 0.36801),
        ("CT exact", "heavy", "light")),
    ("tzafestas-small", -13): (
        (0.38725, 0.3196, 0.23693, 0.25329, 0.40682, 0.5779, 0.0, -0.07031, 0.05438, 0.36801),
        ("CT exact", "heavy", "light")),
    ("tzafestas-small", -12): (
        (0.39591, 0.32756, 0.26535, 0.25782, 0.4665, 0.51525, 0.0, -0.00416, 0.01737, 0.32173),
        ("CT exact", "heavy", "light")),
    ("tzafestas-small", -11): (
        (0.37731, 0.3402, 0.27015, 0.27015, 0.46429, 0.5156, 0.0, -0.01967, 0.0, 0.242),
        ("CT exact", "heavy", "light")),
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
    ("tzafestas-small", 11): (
        (0.61966, 0.41566, 0.2643, 0.25054, 0.95245, 0.53651, 0.07495, 0.59404, 0.0, 0.07225),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 12): (
        (0.61966, 0.41566, 0.2643, 0.25054, 0.95245, 0.53651, 0.07495, 0.59404, 0.0, 0.07225),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 13): (
        (0.72264, 0.49052, 0.2692, 0.3374, 0.74108, 0.59507, 0.07658, 0.6, 0.01704, 0.05),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 14): (
        (0.76994, 0.58225, 0.26096, 0.33311, 0.76538, 0.5759, 0.09839, 0.6, 0.0121, 0.06848),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 15): (
        (0.8, 0.67951, 0.26809, 0.34701, 0.80068, 0.53021, 0.12752, 0.59726, 0.00066, 0.1173),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 16): (
        (0.8, 0.7, 0.28432, 0.36015, 0.8333, 0.50529, 0.15716, 0.66652, 0.01354, 0.15407),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 17): (
        (0.8236, 0.79826, 0.30659, 0.36103, 0.87733, 0.54221, 0.22929, 0.70738, 0.04213, 0.21225),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-small", 18): (
        (0.83549, 0.89836, 0.30044, 0.37085, 1.01739, 0.52471, 0.3372, 0.78413, 0.06409, 0.30457),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -18): (
        (0.41095, 0.37811, 0.24364, 0.27812, 0.70148, 0.71887, 0.0, -0.1, 0.06542, 0.37706),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -17): (
        (0.42021, 0.37182, 0.24725, 0.2694, 0.69344, 0.69428, 0.0, -0.03664, 0.06299, 0.35321),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -16): (
        (0.42141, 0.34772, 0.23797, 0.25655, 0.62104, 0.6149, 0.0, -0.01262, 0.07105, 0.31983),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -15): (
        (0.41764, 0.31754, 0.23153, 0.25689, 0.56788, 0.56153, 0.0, -0.04034, 0.07499, 0.29809),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -14): (
        (0.42326, 0.30827, 0.23536, 0.25692, 0.53851, 0.53837, 0.0, 0.00026, 0.07944, 0.28402),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -13): (
        (0.42326, 0.30827, 0.23536, 0.25692, 0.53851, 0.53837, 0.0, 0.00026, 0.07944, 0.28402),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -12): (
        (0.41503, 0.29438, 0.24253, 0.25989, 0.51732, 0.53511, 0.0, 0.00021, 0.06073, 0.29713),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", -11): (
        (0.4068, 0.28049, 0.2497, 0.26286, 0.49613, 0.53185, 0.0, 0.00016, 0.04202, 0.31024),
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
    ("tzafestas-human", 9): (
        (0.46726, 0.29177, 0.24424, 0.26546, 0.62349, 0.56457, 0.0, 0.33044, 0.06579, 0.21232),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 10): (
        (0.55004, 0.40904, 0.29531, 0.27806, 0.66137, 0.5518, 0.0, 0.30837, 0.05537, 0.27359),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 11): (
        (0.60872, 0.41649, 0.29167, 0.31406, 0.72594, 0.46522, 0.07003, 0.57165, 0.04689, 0.29331),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 12): (
        (0.69065, 0.58907, 0.34957, 0.30102, 0.87022, 0.41825, 0.16305, 0.86647, 0.0558, 0.25087),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 13): (
        (0.69065, 0.58907, 0.34957, 0.30102, 0.87022, 0.41825, 0.16305, 0.86647, 0.0558, 0.25087),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 14): (
        (0.75293, 0.67512, 0.34224, 0.29077, 0.80414, 0.41534, 0.21026, 0.87005, 0.0753, 0.27621),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 15): (
        (0.79579, 0.79232, 0.35739, 0.29908, 0.77929, 0.4066, 0.29084, 0.87839, 0.12764, 0.30141),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 16): (
        (0.79579, 0.79232, 0.35739, 0.29908, 0.77929, 0.4066, 0.29084, 0.87839, 0.12764, 0.30141),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 17): (
        (0.83399, 0.88542, 0.34174, 0.31754, 0.78871, 0.3942, 0.34276, 0.87119, 0.13765, 0.33097),
        ("CT exact", "heavy", "light", "torso-heavy")),
    ("tzafestas-human", 18): (
        (0.841, 0.88353, 0.35008, 0.32616, 0.80304, 0.3812, 0.34129, 0.9, 0.15053, 0.31427),
        ("CT exact", "heavy", "light", "torso-heavy")),
}  # fmt: skip

#: model -> ((lowest slope, its next grade's reason), (highest slope, its next grade's reason)):
#: the walk-verified range of :data:`RAMP_DESIGNS` (CT exact, 20 steps) and why the next whole
#: percent is not in it: what binds on the best settings found there (benchmarks/ramp_designs.py
#: ``limits``; the settings are :data:`RAMP_BEYOND`), and beside it the necessary condition of the
#: study ``terrain-envelope`` (the best held touchdown's margin at the grade, Chevallereau et al.
#: 2004 eq. (20), (23); >= 0 admissible): it holds far beyond every limit here, so what ends each
#: range is the family's step, not the impact's geometry (D75 (ramps) in docs/decisions.md).
RAMP_LIMITS: dict = {
    "tzafestas-small": (
        (-0.14, "at -15 % no setting found walks CT exact (174 searched by continuation from -14 %): the"
                " best periodic step misses the planner's trailing-foot margin (binding: trailing foot"
                " lift-off (eq. (23)), margin -0.03); the necessary condition holds there (best held"
                " touchdown margin +12.8); at -14 % the walk asks a friction ratio of 0.44 (mu = 0.66)"),
        (0.18, "at +19 % no setting found walks CT exact (104 searched from +18 %): no touchdown posture"
               " reaches the foothold (Tzafestas eq. (60), stance leg straight: cos phi = 1.004 with the"
               " swing knee at the search's bound q_k = 0.9 rad, the torso leaning 0.86 of 0.9 rad); the"
               " necessary condition holds there (best held touchdown margin +8.9); at +18 % the walk asks"
               " a friction ratio of 0.52 (the planner's 0.8 mu = 0.53): the search's bound ends it"),
    ),
    "tzafestas-human": (
        (-0.18, "at -19 % no setting found walks CT exact (174 searched from -18 %): the best periodic step"
                " unloads the stance foot to 0.28 of the weight in single support (binding: no lift-off"
                " in single support, margin -0.08; the planner keeps 0.3), the torso at the search's"
                " bound -0.1 rad; the necessary condition holds there (best held touchdown margin +13.5);"
                " at -18 % the walk asks a friction ratio of 0.50 (mu = 0.66)"),
        (0.18, "at +19 % no setting found walks CT exact (104 searched from +18 %): the best periodic step"
               " leaves the friction cone the planner keeps (binding: reaction in the friction cone,"
               " margin -0.47; |F_t| <= 0.8 mu F_n), the torso at the search's bound 0.9 rad; the"
               " necessary condition holds there (best held touchdown margin +9.5); at +18 % the walk"
               " asks a friction ratio of 0.55 (mu = 0.66)"),
    ),
}  # fmt: skip

#: (model, whole percent) -> the best settings found at the first grade outside each end of
#: :data:`RAMP_LIMITS` (the continuation's last search; :data:`SEARCHED` order): the settings whose
#: failure the limit's words describe (tests/test_slopes.py re-measures it).
RAMP_BEYOND: dict = {
    ("tzafestas-small", -15):
        (0.3844, 0.32313, 0.23244, 0.26229, 0.45961, 0.58028, 0.0004, 0.08962, 0.11036, 0.36565),
    ("tzafestas-small", 19):
        (0.84738, 0.9, 0.29429, 0.38067, 1.15745, 0.50721, 0.4, 0.86088, 0.08605, 0.39689),
    ("tzafestas-human", -19):
        (0.40581, 0.3798, 0.2417, 0.27366, 0.71016, 0.73311, 0.0, -0.1, 0.07208, 0.43155),
    ("tzafestas-human", 19):
        (0.91275, 0.9, 0.36513, 0.35462, 0.85431, 0.38791, 0.275, 0.9, 0.16699, 0.313),
}  # fmt: skip

#: Friction coefficient of the designs (the papers' walks).
MU = 0.66


def verified_words(planner) -> str:
    """"20 steps under CT on the exact model", where the ramp range was walk-verified (at :data:`MU`,
    whatever the walk's friction), and "; this walk's mu = ..." after it where the planner's mu differs:
    a refusal names the range at the mu it holds for (at --mu inf it said "at mu = inf", D113)."""
    other = "" if planner.mu == MU else f"; this walk's mu = {planner._mu_words()}"
    return f"20 steps under CT on the exact model{other}"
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


def friction_used(result, slope) -> float:
    """The largest friction ratio |F_t| / F_n that single support asks of the stance foot, in the
    ramp's frame, on the simulated walk (the walk slips where it exceeds mu; standing still on the
    ramp asks |slope|): inf where the normal force is not positive."""
    from .planner import _local

    ft, fn = _local(float(slope), result.reaction[:, 0], result.reaction[:, 1])
    ok = np.isfinite(fn)
    if not ok.any() or np.min(fn[ok]) <= 0.0:
        return math.inf
    return float(np.max(np.abs(ft[ok]) / fn[ok]))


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


def refusal(model, slope, settings, steps=20):
    """The planner's words where it refuses ``settings`` at ``slope`` (the periodic step, the
    starting step or a transition: :class:`~bipedlab.planning.planner.PlanRefused`, or the touchdown
    posture out of the leg's reach), or None where it plans the walk."""
    from .planner import PlanRefused
    from .walk import plan_slope_walk

    try:
        plan_slope_walk(model, slope, steps=steps + 2, mu=MU, **settings)
    except (PlanRefused, ValueError) as exc:
        return str(exc)
    return None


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
