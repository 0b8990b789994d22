"""Stair designs beyond the first table: walks under sliding mode at Table III's 45 %, a robust search.

:mod:`bipedlab.gaits.stair_designs` searches each rise's in-motion design on the exact model under
computed torque. Tzafestas et al. (1996, abstract and §4.4-4.5) claim sliding mode walks under
Table III's uncertainty (e_m = e_I = 0.45) where computed torque does not; this module walks the
designs on the four deterministic corners of that box (:data:`CORNERS`: every link heavy, every
link light, torso heavy and legs light, torso light and legs heavy,
:func:`bipedlab.models.uncertainty.perturb`) under the sliding mode whose bounds are Table III's,
and searches designs whose worst margin over the exact model *and* the corners is positive
(:func:`robust_margin`, :func:`search_robust`; no climb was found that walks the torso corners, so
the 45 % claim is the list :data:`REGION_45`, docs/decisions.md D34; descents that walk all four,
:data:`ROBUST_DESIGNS`, -0.01 to -0.05 m, the steady step's start loaded below -0.01 m, D49, D71;
under path tracking of the design's nominal motion the list is
:data:`REGION_45_PATH`, D54). :func:`corner_diagnosis` measures why a torso corner fails, against a law
with a perfect model (:data:`TORSO_FAILURES`, D49). It also holds the designs
searched for other treads and for ``tzafestas-human`` (:data:`EXTRA_DESIGNS`, merged into
:data:`~bipedlab.gaits.stair_designs.STAIR_TABLE`) and for held torso leans (:data:`LEAN_DESIGNS`).
"""

from __future__ import annotations

import math
import time

import numpy as np

#: Table III's mass and inertia level (Tzafestas et al. 1996): the corners' plants.
LEVEL = 0.45
#: The four deterministic corners of the box (patterns of :func:`~bipedlab.models.uncertainty.perturb`).
CORNERS = ("heavy", "light", "torso-heavy", "torso-light")

#: The stair gait's options other than the searched ones that a model keeps at other values than
#: :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN` (the small biped's): ``tzafestas-human``'s are
#: that design's time and rates scaled dynamically (:func:`froude_scaled`, leg ratio 0.933 / 0.634).
_R = 0.933 / 0.634
MODEL_OPTIONS: dict = {
    "tzafestas-human": dict(knee_rate=round(-2.6083 / math.sqrt(_R), 4),
                            start_time=round(0.3 * math.sqrt(_R), 4)),
}

#: Designs searched for other treads and models (same layout as ``STAIR_TABLE``): merged into it.
#: ``tzafestas-human`` at its natural tread (0.362 m scaled by the leg ratio, 0.533 m): seeded with
#: the small biped's 10 cm design scaled dynamically (:func:`froude_scaled`, rise 0.147 m), found
#: by :func:`search_robust` on the exact model alone (the failed-walk grading of :func:`graded_margin`;
#: ``walk_margin``'s is flat there), then continued 5 mm apart (:func:`continue_designs`, scored on
#: 8 steps for 0.12 and 0.15 m, 12 for the others); the stored margin is the 60-step one. 0.11 m
#: is found (60-step margin 0.30) but the rise between it and 0.12 m, interpolated, trips, so it
#: is left out; 0.10 and 0.17 m: no design (0.10: margin -1.6 from the 0.105 m design; 0.17: 0.305
#: on 12 steps but it trips within 60).
#: Since D70 (lowhuman): 0.01-0.11 m, continued from the 0.12 m row and searched to interpolate (the
#: block after this dict).
EXTRA_DESIGNS: dict = {
    ("tzafestas-human", 12, 533):
        ((0.2559, 0.3945, 1.3034, -3.1414, 0.3335, 0.1773, 0.7707, 0.8199, 0.6528, -0.0146), 0.3005),
    ("tzafestas-human", 13, 533):
        ((0.2362, 0.4435, 1.5324, -2.8347, 0.2503, 0.1908, 0.771, 0.8331, 0.7061, -0.0098), 0.297),
    ("tzafestas-human", 14, 533):
        ((0.2352, 0.523, 1.4966, -3.4189, 0.2458, 0.1763, 0.8106, 0.7955, 0.6685, -0.0029), 0.3003),
    ("tzafestas-human", 15, 533):
        ((0.2315, 0.5923, 1.4494, -3.778, 0.2086, 0.2353, 0.8087, 0.7546, 0.6364, -0.0016), 0.3012),
    ("tzafestas-human", 16, 533):
        ((0.2209, 0.6764, 1.2982, -3.6052, 0.1745, 0.2108, 0.8057, 0.7647, 0.6375, 0.0036), 0.3003),
    # tzafestas-human descents (DESCENT_SEARCHED: held touchdown one stair down, torso vertical):
    # continued 1 cm apart from LEVEL_DESIGN with its step time scaled dynamically (x sqrt(0.933 /
    # 0.634): 0.485 s), scored on 10 steps and 3 on the periodic step, 80 simulations a search
    # (search_table, seed (0, that design)); the stance knee is searched from the first rise on (it
    # bends 0.02 rad at -0.01 m, 0.70 at -0.08 m) and below -0.0205 m each steady step is
    # re-anchored and paced (anchored_descent, D44). The stored margin is the 60-step walk's (clean);
    # to -0.05 m the stride's own margin binds (held touchdowns land where designed, 1 - |stride
    # error| / 2 mm).
    ("tzafestas-human", -1, 533):
        ((0.058, 0.5082, 0.6681, 0.6281, 0.7374, 0.5731, 0.268, 0.0163), 0.9997),
    ("tzafestas-human", -2, 533):
        ((0.0996, 0.4269, 0.6886, 0.6893, 0.8617, 0.5706, 0.3087, 0.0927), 0.9997),
    ("tzafestas-human", -3, 533):
        ((0.1655, 0.4454, 0.5963, 0.6561, 0.7596, 0.5919, 0.2726, 0.1928), 0.9998),
    ("tzafestas-human", -4, 533):
        ((0.2073, 0.4239, 0.5634, 0.6878, 0.6864, 0.5572, 0.2893, 0.2507), 0.9999),
    ("tzafestas-human", -5, 533):
        ((0.2453, 0.4119, 0.5779, 0.6988, 0.6659, 0.5313, 0.2639, 0.2681), 0.9939),
    # -0.06 m and below: a second search_table from the first -0.06 m design (0.4561), 80 simulations
    # a rise; its -0.06 m design (0.6603) replaces it (the -0.07 m one continues from it).
    ("tzafestas-human", -6, 533):
        ((0.2948, 0.4373, 0.5695, 0.7534, 0.6902, 0.4976, 0.2937, 0.3568), 0.6603),
    ("tzafestas-human", -7, 533):
        ((0.2877, 0.4477, 0.5522, 0.7803, 0.6533, 0.5116, 0.2915, 0.5994), 0.5621),
    ("tzafestas-human", -8, 533):
        ((0.2893, 0.4541, 0.558, 0.8009, 0.7437, 0.43, 0.3169, 0.6976), 0.3553),
    # -0.09 to -0.11 m (D56 (deep)): rows of 10 values, the tenth the starting step's push (start_rate,
    # rad/s): at the validated push (starting_push, 0.91 rad/s) the starting step arrives at 2.3 rad/s
    # against the cycle's 1.9 and the first steady step scuffs the nose; pushed at 0.6 it walks. Each
    # from a scan of (stance knee, step time, push) where the periodic step exists, then search_design
    # scored on 20 steps (and 3 on the periodic step), 120-190 simulations a search: -0.09 m from
    # (k 0.84, T 0.50, push 0.6); -0.10 m via -0.095 m (margin 0.135, not tabulated) and a start at k
    # 0.90, T 0.515; -0.11 m from k 0.98, T 0.56, push 0.5 (two searches).
    ("tzafestas-human", -9, 533):
        ((0.2893, 0.49, 0.558, 0.8181, 1.025, 0.35, 0.6185, 0.81, 0.0, 0.6375), 0.1472),
    ("tzafestas-human", -10, 533):
        ((0.2893, 0.505, 0.558, 0.8383, 0.9562, 0.4203, 0.718, 0.9, 0.0, 0.6475), 0.3738),
    ("tzafestas-human", -11, 533):
        ((0.2893, 0.5524, 0.558, 0.842, 0.9937, 0.3793, 0.5859, 0.98, 0.0, 0.5375), 0.1608),
    # tzafestas-small at other treads: continuation in tread at 0.08 m from the 0.362 m design
    # (0.01 m apart, 300 simulations each), then in rise (5 mm apart would not help: 1 cm, 400
    # simulations, 8 steps scored), kept where the 60-step walk has a positive margin.
    # Tread 0.42 m: 0.09 m trips within 60 steps (gap, so 0.10 m, margin 0.052, is left out too),
    # 0.11 m and 0.05 m: no design.
    ("tzafestas-small", 6, 420):
        ((0.343, 0.4658, 1.3448, -2.1361, 0.4352, 0.1685, 1.3073, 0.6683, 0.4596, -0.019), 0.2985),
    ("tzafestas-small", 7, 420):
        ((0.3356, 0.5111, 1.2189, -2.3318, 0.434, 0.1835, 1.3159, 0.6586, 0.4623, -0.0195), 0.0278),
    ("tzafestas-small", 8, 420):
        ((0.3242, 0.5248, 1.2619, -1.7634, 0.5423, 0.1612, 1.2617, 0.6368, 0.4732, -0.0216), 0.2808),
}

# tzafestas-human climbs below 0.12 m (docs/decisions.md D70 (lowhuman)), SEARCHED's 10 values: the in-motion
# family continued downward from the 0.12 m row 5 mm apart (search_table seeded with it, 12 steps scored, 600
# simulations a rise: ``benchmarks/stair_designs.py --model tzafestas-human --tread 0.533 --seed-rise 0.12
# --rises 0.115,0.11,...,0.01 --score-steps 12``, 485 s) reaches 0.03 m, but its rows do not interpolate
# (the limit cycle's stride 2-6 mm off the tread between them, a slip at 0.1125 and 0.115 m): each row was
# then searched again from it, top down, on the worst of its own 12-step margin and its midpoint's towards
# the row above (``--climb-neighbour 0.12 --rises 0.11,0.10,...,0.03 --between 0.5``; 0.04 and 0.03 m
# scored on 20 steps, on 12 the 0.04 m row's 60-step margin was 0.004). Every row walks 60 stairs clean
# (margin >= MIN_MARGIN); every millimetre from 0.010 to 0.141 m walks 20 (margin >= 0). The torso lean
# falls with the rise (0.354 rad at 0.11 m, 0 at 0.02-0.03 m). 0.02 m: search_design from the 0.03 m row
# 2.5 mm apart (12 steps scored); 0.01 m (13 values, the swing's timing searched too, D64): from there to
# 0.0175 m, then continue_climb (20 steps scored, 400 simulations a rise) to 0.015 m and 1 mm apart,
# graded, to 0.01 m (with 10 values the stance foot slips ~10 ms after each impact at 0.015 m).
EXTRA_DESIGNS.update({
    ("tzafestas-human", 1, 533):
        ((0.345309, -0.001487, 0.887579, -0.347621, 0.304963, 0.143778, 0.626515, 0.904393, 0.888425,
          0.050934, 0.678013, 0.691901, 1.02007),
         0.4779),
    ("tzafestas-human", 2, 533):
        ((0.3444, 0.0, 0.8822, -0.2111, 0.221, 0.1496, 0.637, 0.8223, 0.9367, 0.0506), 0.7053),
    ("tzafestas-human", 3, 533):
        ((0.3413, 0.0, 0.9127, 0.7509, 0.2101, 0.1574, 0.6446, 0.9795, 0.9502, 0.0443), 0.3782),
    ("tzafestas-human", 4, 533):
        ((0.3412, 0.0169, 0.2943, 0.2652, 0.2847, 0.1442, 0.6381, 1.18, 0.9132, 0.0417), 0.3058),
    ("tzafestas-human", 5, 533):
        ((0.3266, 0.0713, 0.412, -0.7324, 0.5316, 0.1508, 0.6556, 0.9357, 0.8565, 0.0363), 0.3744),
    ("tzafestas-human", 6, 533):
        ((0.3232, 0.1039, 0.0179, -2.0593, 0.4375, 0.1521, 0.6501, 1.0196, 0.841, 0.0368), 0.3027),
    ("tzafestas-human", 7, 533):
        ((0.3157, 0.1617, 0.104, -2.1014, 0.4791, 0.1227, 0.6517, 0.7539, 0.7987, 0.0277), 0.5094),
    ("tzafestas-human", 8, 533):
        ((0.3072, 0.1868, 0.2043, -3.8101, 0.5567, 0.1401, 0.6889, 0.8028, 0.7663, 0.0232), 0.1156),
    ("tzafestas-human", 9, 533):
        ((0.3009, 0.2475, 0.0114, -2.2153, 0.4791, 0.132, 0.701, 0.5469, 0.7304, 0.0155), 0.3021),
    ("tzafestas-human", 10, 533):
        ((0.2826, 0.3128, 0.5256, -3.9867, 0.5243, 0.1482, 0.7464, 0.4864, 0.6816, 0.0009), 0.3622),
    ("tzafestas-human", 11, 533):
        ((0.2659, 0.3543, 0.9244, -4.699, 0.4342, 0.1699, 0.7683, 0.6688, 0.6629, -0.0073), 0.3033),
})

# tzafestas-small descents at other treads (DESCENT_SEARCHED): continuation in tread at -0.01 m
# from the 0.362 m row (search_design, 3 cm apart, 10 steps scored), then in rise 1 cm apart
# (search_table, 60 simulations a search; benchmarks/stair_designs.py --tread-path), kept where the
# 60-step walk is clean. Tread 0.42 m (via 0.39 m): -0.01 to -0.06 m, the stance knee 0.05-0.45 rad.
EXTRA_DESIGNS.update({
    ("tzafestas-small", -1, 420):
        ((0.0833, 0.5157, 0.5377, 0.6201, 0.4929, 0.7286, 0.5873, 0.0466), 0.3461),
    ("tzafestas-small", -2, 420):
        ((0.1061, 0.4803, 0.5388, 0.7479, 0.5105, 0.6975, 0.6353, 0.0612), 0.4244),
    ("tzafestas-small", -3, 420):
        ((0.1086, 0.4735, 0.4883, 0.816, 0.4847, 0.6776, 0.6796, 0.0839), 0.4849),
    ("tzafestas-small", -4, 420):
        ((0.1212, 0.4618, 0.4529, 0.8276, 0.5016, 0.6642, 0.7132, 0.1063), 0.5343),
    ("tzafestas-small", -5, 420):
        ((0.1298, 0.4435, 0.4059, 0.7471, 0.5285, 0.5714, 0.7381, 0.2105), 0.5353),
    # continued from the -0.05 m row (--tread 0.42 --seed-rise=-0.05, 93 simulations)
    ("tzafestas-small", -6, 420):
        ((0.1404, 0.4337, 0.3925, 0.77, 0.6132, 0.4947, 0.7904, 0.4538), 0.5686),
    # Tread 0.30 m (via 0.33 m): -0.01 m only.
    ("tzafestas-small", -1, 300):
        ((0.1265, 0.3344, 0.5674, 0.6953, 0.7898, 0.4793, 0.679, 0.045), 0.1522),
})

# tzafestas-small climbs at tread 0.35 m (docs/decisions.md D64 (tread30)): rows of 13 values, SEARCHED and
# the swing's timing (stair_designs.STRIDE_SEARCHED: swing_fraction, the fall's start and end). From the
# 0.362 m tread's 0.08 m row (the swing timing at STAIR_DESIGN's), search_design at each tread 5 mm apart
# (0.357, 0.352 m; 8 steps scored, 300 simulations), at 0.35 m on 12, then search_table at 0.35 m from it
# 5 mm apart (12 steps scored, 300 simulations a rise), kept where the 60-step walk has a positive margin.
# 0.045 m: no design (best -0.62 after restarts from every design found); 0.125 m not searched.
EXTRA_DESIGNS.update({
    ("tzafestas-small", 5, 350):
        ((0.2992, 0.3582, 1.1492, 1.5442, 0.3247, 0.164, 1.0641,
          0.6553, 0.5056, 0.0492, 0.7038, 0.7266, 0.9782),
         0.2457),
    ("tzafestas-small", 6, 350):
        ((0.2974, 0.3641, 0.9838, -1.052, 0.3256, 0.1602, 1.0864,
          0.6462, 0.5042, 0.0395, 0.7071, 0.7188, 0.9743),
         0.2618),
    ("tzafestas-small", 7, 350):
        ((0.2882, 0.3646, 0.9039, -2.665, 0.4502, 0.1622, 1.0749,
          0.6449, 0.5126, 0.0323, 0.6838, 0.7057, 0.9864),
         0.2627),
    ("tzafestas-small", 8, 350):
        ((0.2799, 0.4361, 0.9201, -2.9989, 0.5091, 0.1392, 1.1423,
          0.6192, 0.4768, 0.0237, 0.688, 0.6883, 0.9955),
         0.2706),
    ("tzafestas-small", 9, 350):
        ((0.2641, 0.4481, 0.5744, -2.6489, 0.528, 0.1676, 1.0846,
          0.6257, 0.4843, 0.0167, 0.6748, 0.701, 1.0144),
         0.2617),
    ("tzafestas-small", 10, 350):
        ((0.2482, 0.4798, 0.6186, -2.0641, 0.5306, 0.1831, 1.043,
          0.6901, 0.4883, 0.0115, 0.6272, 0.6835, 1.0143),
         0.2524),
    ("tzafestas-small", 11, 350):
        ((0.2348, 0.5036, 0.7707, -4.2204, 0.5628, 0.1613, 1.0068,
          0.7563, 0.5021, 0.0062, 0.6398, 0.6632, 1.0268),
         0.2426),
    ("tzafestas-small", 12, 350):
        ((0.2248, 0.5076, 0.719, -5.1402, 0.5743, 0.1901, 0.9429,
          0.8187, 0.5098, 0.0023, 0.6314, 0.6965, 1.0343),
         0.2277),
})

# tzafestas-small climbs at tread 0.30 m (D64 (tread30)): rows of 17 values (SEARCHED, the swing's timing,
# the starting step's fall; rounded to 6 decimals). From the 0.35 m row at 0.12 m continued in tread
# (continue_climb, 20 steps scored: 13 values to 0.3301 m, then 17, 1.2 then 0.6 mm apart) to 0.30 m, where
# that design walks 20 stairs but not 60 (SHORT_TREAD_EDGE); then Nelder-Mead scored on 60 steps, a failed
# walk graded by how far it got (graded_margin; 900 simulations, then continue_climb --graded, 300).
# 0.115 m: none from it (best -43.7: the walk fails by step 17 of 60); from the 0.125 m design (0.1225, 0.125
# walk 60) via 0.1175 m, 0.115 m walks, and from it 0.11 and 0.105 m (400 simulations a rise); 0.10 m: none
# (best -3.6), 0.13 m: none from the 0.125 m design (best -0.58).
EXTRA_DESIGNS.update({
    ("tzafestas-small", 11, 300):
        ((0.18849, 0.500734, 1.644285, -2.349314, 0.651345, 0.201017, 0.849112, 0.686977, 0.517143,
          0.033727, 0.657771, 0.712452, 1.030967, 0.935713, 1.372432, 0.232813, 0.203136),
         0.2773),
    ("tzafestas-small", 12, 300):
        ((0.188345, 0.499544, 1.593592, -2.421038, 0.639309, 0.214185, 0.890901, 0.68305, 0.52257,
          0.030944, 0.654316, 0.71114, 1.020295, 0.932085, 1.37052, 0.22637, 0.189101),
         0.2636),
})

# tzafestas-small descents at tread 0.40 m (docs/decisions.md D72 (treadgrid)): the 0.42 m rows continued
# in tread, each at its own rise (search_design from the 0.42 m row at tread 0.40 m, 10 steps scored and 3
# on the periodic step, 100-137 simulations, 9-52 s each), kept where the 60-step walk is clean (the stored
# margin). Between 0.362 and 0.42 m the two treads' rows blend only to -0.03 m (below it the 0.362 m rows
# are of another search, the stance knee bent 0.23-0.88 rad and from -0.05 m its yield delayed: the blend
# has no periodic step or the stance leg stops); these rows are of the 0.42 m family, so that 0.40-0.42 m
# blends to -0.06 m. The same continuation on to 0.39 m fails at -0.04 m (best -0.10) and to 0.38 m at
# -0.05 m (best -0.90).
EXTRA_DESIGNS.update({
    ("tzafestas-small", -1, 400):
        ((0.0833, 0.5157, 0.5377, 0.6654, 0.4929, 0.7286, 0.5873, 0.0513, 0.0), 0.3601),
    ("tzafestas-small", -2, 400):
        ((0.1323, 0.4803, 0.5388, 0.7479, 0.5105, 0.6975, 0.6353, 0.0612, 0.0), 0.3922),
    ("tzafestas-small", -3, 400):
        ((0.1386, 0.4735, 0.4883, 0.816, 0.4847, 0.6776, 0.6796, 0.0839, 0.0), 0.4263),
    ("tzafestas-small", -4, 400):
        ((0.1364, 0.4618, 0.4529, 0.7276, 0.5016, 0.6642, 0.7253, 0.1188, 0.0), 0.2748),
    ("tzafestas-small", -5, 400):
        ((0.1523, 0.4435, 0.4059, 0.7596, 0.5285, 0.5714, 0.7381, 0.4105, 0.0), 0.4942),
    ("tzafestas-small", -6, 400):
        ((0.1409, 0.4337, 0.4175, 0.7708, 0.6132, 0.5134, 0.7904, 0.5585, 0.0), 0.1872),
})

#: tzafestas-small: the in-motion family's edge in tread (D64 (tread30)), (rise, tread) -> a design of the
#: tread continuations (13 or 17 values). Rise 0.08 m, from the 0.362 m row 2.5 mm apart from 0.347 m, scored
#: on 20 steps: 0.347 m walks 20 stairs cleanly (margin 0.260); at 0.3445 m the best design (score 0.140
#: unrounded) slips just after its second impact once rounded to 4 decimals; at 0.342 m none walks (best
#: -0.08). Rise 0.12 m, from the 0.35 m row (continue_climb, 20 steps scored, 13 values to 0.3301 m, then
#: 17 with the starting step's fall, 1.2 then 0.6 mm apart): at 0.30 m it walks 20 stairs cleanly, but its
#: stride does not settle (0.308 m at step 5 to 0.275 m at step 49, where it slips): not 60 (scored on 60
#: steps with walk_margin's flat failure grade, 600 simulations find none; graded by how far the walk got,
#: the 0.12 m row at 0.30 m above).
SHORT_TREAD_EDGE: dict = {
    (0.08, 0.347): (0.2829, 0.4476, 0.6481, -3.1553, 0.3896, 0.1476, 1.1397,
                    0.5942, 0.4696, 0.0285, 0.6799, 0.7011, 0.9896),
    (0.08, 0.3445): (0.28, 0.4456, 0.5433, -2.51, 0.5236, 0.1359, 1.1073,
                     0.6535, 0.4796, 0.0335, 0.6789, 0.6792, 0.9823),
    (0.12, 0.30): (0.194331, 0.500112, 1.377241, -1.955385, 0.634049, 0.193819,
                   0.894678, 0.674564, 0.521399, 0.030943, 0.653638, 0.713561,
                   1.016885, 0.940869, 1.372557, 0.214243, 0.189001),
}

#: The 45 % region (Tzafestas Table III, e_m = e_I = 0.45, lengths exact): at each tabulated
#: (model, rise, tread) of ``STAIR_TABLE``, the corners on which the design climbs 20 stairs cleanly
#: under the sliding mode (measured 2026-12-23, tests/test_stair_envelope.py rechecks it both ways).
#: No climb walks the torso-light corner and one the torso-heavy one (tzafestas-human at 0.05 m, D70
#: (lowhuman); why the others fail, per rise: :data:`TORSO_FAILURES`).
REGION_45: dict = {
    ("tzafestas-small", 5, 362): ("light",),
    ("tzafestas-small", 6, 362): ("light",),
    ("tzafestas-small", 7, 362): (),
    ("tzafestas-small", 8, 362): ("heavy",),
    ("tzafestas-small", 9, 362): ("heavy", "light"),
    ("tzafestas-small", 10, 362): ("heavy", "light"),
    ("tzafestas-small", 11, 362): ("heavy",),
    ("tzafestas-human", 12, 533): ("heavy",),
    ("tzafestas-human", 13, 533): ("heavy",),
    ("tzafestas-human", 14, 533): ("heavy", "light"),
    ("tzafestas-human", 15, 533): ("heavy",),
    ("tzafestas-human", 16, 533): ("heavy",),
    # tzafestas-human's climbs below 0.12 m (D70 (lowhuman), measured 2026-12-24): heavy at every one; light
    # at 0.06, 0.07, 0.10, 0.11 m (a slip in step 3-17 at the others); torso-light slips in step 1-2 to
    # 0.07 m, its first impact inadmissible above; torso-heavy slips in step 3-5 to 0.06 m, scuffs or lands
    # inadmissibly above, and walks at 0.05 m: the only climb of either biped on a torso corner.
    ("tzafestas-human", 1, 533): ("heavy",),
    ("tzafestas-human", 2, 533): ("heavy",),
    ("tzafestas-human", 3, 533): ("heavy",),
    ("tzafestas-human", 4, 533): ("heavy",),
    ("tzafestas-human", 5, 533): ("heavy", "torso-heavy"),
    ("tzafestas-human", 6, 533): ("heavy", "light"),
    ("tzafestas-human", 7, 533): ("heavy", "light"),
    ("tzafestas-human", 8, 533): ("heavy",),
    ("tzafestas-human", 9, 533): ("heavy",),
    ("tzafestas-human", 10, 533): ("heavy", "light"),
    ("tzafestas-human", 11, 533): ("heavy", "light"),
    ("tzafestas-small", 6, 420): ("heavy",),
    ("tzafestas-small", 7, 420): ("heavy",),
    ("tzafestas-small", 8, 420): ("heavy",),
    # Descents (held touchdown, torso vertical; measured 2026-12-23, D44, D47): the torso-light corner
    # slips at every rise with the table's designs (ROBUST_DESIGNS walk it at -0.01 ... -0.05 m, D71); the
    # torso-heavy one walks every tabulated descent. -0.05 and -0.06 m: the delayed yield (D47).
    ("tzafestas-small", -1, 362): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -2, 362): ("light", "torso-heavy"),
    ("tzafestas-small", -3, 362): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -4, 362): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -5, 362): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -6, 362): ("heavy", "light", "torso-heavy"),
    # -0.07 m (D56 (deep), measured 2026-12-24): torso-heavy no longer walks (nor torso-light).
    ("tzafestas-small", -7, 362): ("heavy", "light"),
    # tzafestas-human's descents (measured 2026-12-24, D50 (human)): heavy, light and torso-heavy walk
    # every tabulated rise; torso-light only -0.01 m (it slips within 0-5 steps at the others).
    ("tzafestas-human", -1, 533): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-human", -2, 533): ("heavy", "light", "torso-heavy"),
    ("tzafestas-human", -3, 533): ("heavy", "light", "torso-heavy"),
    ("tzafestas-human", -4, 533): ("heavy", "light", "torso-heavy"),
    ("tzafestas-human", -5, 533): ("heavy", "light", "torso-heavy"),
    ("tzafestas-human", -6, 533): ("heavy", "light", "torso-heavy"),
    ("tzafestas-human", -7, 533): ("heavy", "light", "torso-heavy"),
    ("tzafestas-human", -8, 533): ("heavy", "light", "torso-heavy"),
    # -0.09 to -0.11 m (D56 (deep), measured 2026-12-24, each row's stored starting push): two corners each.
    ("tzafestas-human", -9, 533): ("light", "torso-heavy"),
    ("tzafestas-human", -10, 533): ("heavy", "light"),
    ("tzafestas-human", -11, 533): ("heavy", "light"),
    # tzafestas-small's descents at other treads (measured 2026-12-24, D50 (human)): torso-light slips
    # at the first step at every one.
    ("tzafestas-small", -1, 420): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -2, 420): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -3, 420): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -4, 420): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -5, 420): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -6, 420): ("light", "torso-heavy"),  # heavy slips at step 6
    ("tzafestas-small", -1, 300): ("heavy", "torso-heavy"),  # light slips at step 1
    # tzafestas-small's climbs at tread 0.35 m (measured 2026-12-24, D64 (tread30)): no torso corner.
    ("tzafestas-small", 5, 350): (),
    ("tzafestas-small", 6, 350): ("light",),
    ("tzafestas-small", 7, 350): ("heavy", "light"),
    ("tzafestas-small", 8, 350): (),
    ("tzafestas-small", 9, 350): ("heavy",),
    ("tzafestas-small", 10, 350): ("heavy",),
    ("tzafestas-small", 11, 350): ("heavy", "light"),
    ("tzafestas-small", 12, 350): ("heavy",),
    ("tzafestas-small", 11, 300): (),
    ("tzafestas-small", 12, 300): ("heavy",),  # light slips in step 2, torso-heavy scuffs, torso-light slips
}
# tzafestas-small's low climbs at tread 0.362 m (D69 (lowsmall), measured 2026-12-24): heavy only at
# 0.02-0.04 m (at 0.01 m it slips in step 2); light slips in steps 1-18, torso-heavy's first impact is
# inadmissible, torso-light slips in steps 0-2.
REGION_45.update({("tzafestas-small", cm, 362): ("heavy",) for cm in (2, 3, 4)})
REGION_45[("tzafestas-small", 1, 362)] = ()
#: :data:`REGION_45` within 1 cm of level ground: {(model, tread in mm): {rise (m): corners}} at the
#: :data:`~bipedlab.gaits.stair_designs.NEAR_LEVEL` rows (held touchdowns, torso vertical; D69 (lowsmall),
#: measured 2026-12-24): the descents from -0.005 m walk all four corners (-0.0075 m: torso-light slips in
#: step 1), the held climbs all but torso-heavy (the swing foot scuffs in step 1), the first climbs that walk
#: a torso corner.
REGION_45_NEAR: dict = {
    ("tzafestas-small", 362): {
        -0.0075: ("heavy", "light", "torso-heavy"),
        -0.005: CORNERS, -0.0025: CORNERS, -0.001: CORNERS,
        0.001: ("heavy", "light", "torso-light"), 0.0025: ("heavy", "light", "torso-light"),
        0.005: ("heavy", "light", "torso-light"), 0.0075: ("heavy", "light", "torso-light"),
    },
    # tzafestas-human at tread 0.533 m (D77 (humannear), measured 2026-12-24): every row walks all four
    # corners (20 stairs clean, no slip, lift-off, scuff or inadmissible impact).
    ("tzafestas-human", 533): {
        r: CORNERS for r in (-0.0075, -0.005, -0.0025, -0.001, 0.001, 0.0025, 0.005, 0.0075)},
}

# tzafestas-small's descents at tread 0.40 m (D72 (treadgrid), measured 2026-12-24): torso-light slips in the
# first step (or before the first impact) at every one, heavy slips at step 10-11 at -0.04 and -0.06 m.
REGION_45.update({
    ("tzafestas-small", -1, 400): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -2, 400): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -3, 400): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -4, 400): ("light", "torso-heavy"),
    ("tzafestas-small", -5, 400): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -6, 400): ("light", "torso-heavy"),
})

#: The 45 % corners at a sample of untabulated treads (D72 (treadgrid)): (rise, tread) (m) -> the corners on
#: which the design blended in tread (:func:`~bipedlab.gaits.stair_designs.tread_design`) walks 20
#: stairs cleanly under the sliding mode of Table III's bounds (measured 2026-12-24;
#: tests/test_tread_grid.py -m slow rechecks it both ways; CT on the exact model walks at every one). As
#: at the tabulated treads: no climb walks a torso corner (torso-heavy scuffs in step 2, torso-light's
#: first impact is inadmissible or it slips in step 1), and torso-light slips in step 0-2 going down.
REGION_45_TREADS: dict = {
    (0.06, 0.39): ("heavy", "light"),
    (0.07, 0.39): ("heavy",),  # light scuffs in step 1
    (0.08, 0.39): ("heavy", "light"),
    (0.05, 0.356): ("heavy", "light"),
    (0.08, 0.356): ("heavy", "light"),
    (0.11, 0.356): ("heavy",),  # light slips at step 11
    (-0.01, 0.331): ("heavy", "light", "torso-heavy"),  # between 0.30 and 0.362 m (a branch row)
    (-0.01, 0.346): ("heavy", "light", "torso-heavy"),
    (-0.01, 0.39): ("heavy", "light", "torso-heavy"),
    (-0.02, 0.39): ("light", "torso-heavy"),  # heavy slips in step 1
    (-0.03, 0.39): ("heavy", "light", "torso-heavy"),
    (-0.04, 0.41): ("heavy", "light", "torso-heavy"),
    (-0.06, 0.41): ("light", "torso-heavy"),  # heavy slips at step 8
}

#: Designs searched with the four corners in the objective (:func:`search_robust` over :func:`cases`:
#: CT on the exact model and SMC on every corner, the worst graded margin), beside the table's
#: design at the same key (not merged into ``STAIR_TABLE``: the exact model's claims stay the
#: table's). ``(design, worst 20-step margin over the five cases)``; the design in the family's order
#: (:data:`~bipedlab.gaits.stair_designs.DESCENT_SEARCHED` down). -0.01 m: from the table's -0.01 m
#: design, 300 simulations of 10 steps on the five cases (83-95 s; its stance knee, 0.0008 rad, kept at
#: 0 as the table's shallow descents): the swing knee lands more bent
#: (0.129 rad, against 0.086) and lifts less (0.495, against 0.835), which cuts the peak horizontal
#: reaction by 30 % (torso-light corner, perfect law: 0.53 of the weight against 0.76; the friction it
#: needs 0.62 against 0.75, mu = 0.66); its 60-step CT walk on the exact model has margin 0.300,
#: its periodic step 0.347, the swing foot 6.5 mm over the nose. Not found with these parameters
#: (D49): -0.0125 m continued from it (worst -0.10, 300 simulations), -0.02 m from the table's design
#: or from this one (worst -0.35 and -10), -0.03 and -0.04 m from the table's (torso-light: 3 and 2
#: clean steps); with the start loaded (below) -0.02 to -0.05 m are found.
#:
#: Deeper (D71 (robustdown)): rows of 10 values, :data:`ROBUST_SEARCHED` (the tenth ``start_load``).
#: What binds on torso-light: each step's first sample after the impact. That corner's cycle is ~5 %
#: faster than the exact model's (stance rate 1.97 against 1.87 rad/s at -0.03 m), so it lands away
#: from the reference's start, and the sliding mode's correction in the first 2 ms unloads the foot
#: (F_n 0.35 of the weight, F_t 0.26: |F_t|/F_n 0.74 at mu = 0.66), growing step by step as the walk
#: converges to that cycle (a slip at step 7 of 20); the perfect law does not see it (0.35 there) and
#: fails later, mid-step. A step-start blend (0.01-0.08 s) leaves it (-0.28 on the grade below). The
#: handle that moves it: the start accelerations asked for a loaded start, (0, start_load M g) on the
#: nominal model instead of the static (0, M g) (:func:`~bipedlab.gaits.tzafestas.descent_gait`). And
#: the grade: :func:`graded_margin` is flat across such a slip (the step it falls in), so the searches
#: score :func:`recorded_margin` (the friction the recorded walk lacked), 20 stairs on the five cases.
#: -0.03 m: the table's -0.03 m branch row (DESCENT_BRANCHES, stance knee 0.45 rad) with start_load
#: 1.6 walks the five cases as it is (1.0: torso-light slips; 1.3: slips; 2.0: no step); -0.025 and
#: -0.02 m continued from it (:func:`continue_robust_descents`, 150 simulations a rise, ~95 s each;
#: -0.025 m worst 0.240, not tabulated: whole centimetres). -0.015 m from it: none (the bent-knee
#: posture has no periodic step there). -0.04 m: the delayed-yield -0.04 m branch row with start_load
#: 1.2, 300 simulations (worst 0.274). -0.05 m: continued from it via -0.045 m (200 + 200 + 300
#: simulations), a row of 11 values: its starting push stored (0.6 rad/s; rounded, the validated push
#: jumps to 0.75 and the light and torso-heavy corners' starting steps slip). The stored margin is the
#: worst 20-stair one over the five cases; every row walks 60 stairs on CT exact, clean (margins 0.309,
#: 0.317, 0.313, 0.251 for -0.02 ... -0.05 m). Not found: -0.035 m (the -0.03 and -0.04 m rows are
#: of two families), -0.055 m (from the -0.05 m row the stance leg stops before touchdown).
ROBUST_DESIGNS: dict = {
    ("tzafestas-small", -1, 362): ((0.1291, 0.3592, 0.5602, 0.5589, 0.4952, 0.5023, 0.4616, 0.0), 0.2393),
    ("tzafestas-small", -2, 362):
        ((0.135, 0.4087, 0.5064, 0.966, 0.8116, 0.4661, 0.8887, 0.4524, 0.0, 1.6875), 0.213),
    ("tzafestas-small", -3, 362):
        ((0.12, 0.4087, 0.4939, 0.966, 0.8116, 0.4661, 0.8699, 0.4524, 0.0, 1.6), 0.1785),
    ("tzafestas-small", -4, 362):
        ((0.1283, 0.4004, 0.587, 0.9133, 0.9874, 0.4899, 0.742, 0.5861, 0.5053, 1.3066), 0.274),
    ("tzafestas-small", -5, 362):
        ((0.1187, 0.3971, 0.6094, 0.9378, 1.0464, 0.4503, 0.7899, 0.6754, 0.4839, 1.3425, 0.6), 0.1782),
    # -0.06 m: from the table's -0.06 m row with start_load 1.3 (250 simulations: the search sat on
    # recorded_margin's former cap), then from its best with the push 0.6 stored, graded by the slip
    # events' own margins too (250 more; 60 stairs on CT exact 0.436).
    ("tzafestas-small", -6, 362):
        ((0.0766, 0.487, 0.481, 0.816, 1.165, 0.3822, 1.0199, 0.7903, 0.361, 1.2791, 0.6196), 0.301),
    # tzafestas-human (tread 0.533 m): the table's rows (EXTRA_DESIGNS) slip on torso-light within 0-5
    # steps and a load alone does not move them (start_load 1.2-1.6: -0.68 ... -1.7); a one-parameter
    # scan about the -0.02 m row does: the swing knee lifted less (knee_lift 0.10 rad lower) with the
    # swing 0.05 of the step longer (swing_fraction) walks all five cases at -0.02 and -0.03 m as is
    # (start unloaded: rows of 9 values; 60 stairs on CT exact 0.689 and 0.645).
    ("tzafestas-human", -2, 533):
        ((0.0996, 0.4269, 0.7386, 0.6893, 0.7617, 0.5706, 0.3087, 0.0927, 0.0), 0.5728),
    ("tzafestas-human", -3, 533):
        ((0.1655, 0.4454, 0.6463, 0.6561, 0.6596, 0.5919, 0.2726, 0.1928, 0.0), 0.582),
    # -0.04 m: that change alone still slips (torso-light, step 3); with start_load 1.3 searched
    # (search_robust, recorded_margin, 200 simulations) the swing knee lands 0.03 rad more bent.
    ("tzafestas-human", -4, 533):
        ((0.2373, 0.4239, 0.6134, 0.6878, 0.5864, 0.5572, 0.2893, 0.2507, 0.0, 1.3), 0.659),
    # -0.05 m: continued from it via -0.045 m (continue_robust_descents, 200 simulations a rise; -0.045 m
    # worst 0.398), the stance knee bent 0.09 rad more; thin (60 stairs on CT exact 0.186).
    ("tzafestas-human", -5, 533):
        ((0.2432, 0.4239, 0.6134, 0.6878, 0.5864, 0.5574, 0.2893, 0.3382, 0.0, 1.305), 0.0423),
}

#: (model, lower rise, upper rise in cm, tread in mm) of neighbouring :data:`ROBUST_DESIGNS` rows whose
#: linear interpolation walks all five cases at the midpoint (20 stairs, measured): :func:`robust_design`
#: interpolates strictly between them (every value, the starting push too) and refuses between any others.
#: Measured 2026-12-24, tzafestas-small: -0.025 m (worst 0.155, torso-light) and -0.045 m (0.236,
#: torso-heavy) walk; -0.015 m, between D49's straight-stance row and the bent-knee -0.02 m one, does not
#: (torso-light slips in step 1), nor -0.035 m (the -0.03 and -0.04 m rows are of two families: every
#: case fails), and -0.055 m has no periodic step.
ROBUST_INTERPOLATED: frozenset = frozenset({
    ("tzafestas-small", -3, -2, 362),
    ("tzafestas-small", -5, -4, 362),
    ("tzafestas-human", -3, -2, 533),  # -0.025 m: all five clean, worst 0.603
    ("tzafestas-human", -4, -3, 533),  # -0.035 m: worst 0.719
    ("tzafestas-human", -5, -4, 533),  # -0.045 m: worst 0.367
})

#: The corners each :data:`ROBUST_DESIGNS` entry walks 20 stairs cleanly under SMC at 45 % (measured
#: 2026-12-23 and, the rows below -0.01 m, 2026-12-24; tests/test_corners.py and
#: tests/test_robust_descents.py recheck them both ways).
REGION_45_ROBUST: dict = {
    ("tzafestas-small", -1, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", -2, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", -3, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", -4, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", -5, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", -6, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-human", -2, 533): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-human", -3, 533): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-human", -4, 533): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-human", -5, 533): ("heavy", "light", "torso-heavy", "torso-light"),
}

#: The 45 % region under path tracking (D54 (pathclimb)): at each key, the corners on which the
#: path-tracked step (:func:`bipedlab.gaits.stair_path.design_path`, its :data:`~bipedlab.gaits.
#: stair_path.PATH_SETTINGS`) climbs or descends 20 stairs cleanly under
#: :class:`~bipedlab.control.path_tracking.PathTracking`'s sliding-mode feedback computed with the nominal
#: model (measured 2026-12-24, tests/test_path_tracking.py -m slow rechecks it both ways; the exact model
#: under its computed-torque feedback walks at every key). This is the claim "sliding mode at 45 % with a
#: geometric reference"; :data:`REGION_45` is the timed reference's under :class:`~bipedlab.control.
#: SlidingMode`. tzafestas-human walks all four at every tabulated climb (0.01-0.16 m, tread 0.533 m).
#: Not walked (the small biped): torso-heavy at 0.05 and 0.07 m (a slip or lift-off in step 1: the steps
#: speed up 20 %; computed torque with the corner's own model fails the same way; D79 (pathheavy): nor
#: with other smoothing, gains, timing or a path of a plant moved toward torso-heavy), at 0.01-0.04 m
#: (D79: the first impact inadmissible), torso-light at 0.01, 0.03 and 0.04 m,
#: heavy at 0.05 and -0.01 m (the law's: the perfect law walks them), torso-light going down (a slip in
#: step 1; the perfect law too).
REGION_45_PATH: dict = {
    ("tzafestas-small", 5, 362): ("light", "torso-light"),
    ("tzafestas-small", 6, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", 7, 362): ("heavy", "light", "torso-light"),
    ("tzafestas-small", 8, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", 9, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", 10, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    ("tzafestas-small", 11, 362): ("heavy", "light", "torso-heavy", "torso-light"),
    **{("tzafestas-human", cm, 533): CORNERS for cm in range(12, 17)},
    # and 0.01-0.11 m (D70 (lowhuman), measured 2026-12-24, PATH_SETTINGS' redirection of the first touchdown)
    **{("tzafestas-human", cm, 533): CORNERS for cm in range(1, 12)},
    # the small biped's low climbs (D79 (pathheavy), measured 2026-12-24, PATH_SETTINGS): torso-heavy's first
    # impact inadmissible at 0.01-0.04 m (the trailing foot pushed down, no redirection lifts it);
    # torso-light slips in step 2 at 0.01 m, in step 0-1 at 0.03-0.04 m
    ("tzafestas-small", 1, 362): ("heavy", "light"),
    ("tzafestas-small", 2, 362): ("heavy", "light", "torso-light"),
    ("tzafestas-small", 3, 362): ("heavy", "light"),
    ("tzafestas-small", 4, 362): ("heavy", "light"),
    ("tzafestas-small", -1, 362): ("light", "torso-heavy"),
    ("tzafestas-small", -2, 362): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -3, 362): ("heavy", "light", "torso-heavy"),
    ("tzafestas-small", -4, 362): ("heavy", "light", "torso-heavy"),
}

#: Why each tabulated design fails a torso corner it does not walk (``REGION_45``): the first violation
#: under SMC at 45 % as (kind, step), measured with :func:`corner_diagnosis` (2026-12-23). At every
#: one, computed torque with the corner's own model (a perfect law) fails too (D49), so none is the
#: law's. Torso-light climbs: the first impact inadmissible at 0.07-0.11 m (the stance leg 0.02-0.03
#: rad further over than on the exact model at touchdown, the trailing foot pushed down at
#: 0.5-1.1 cm/s), a slip just after it at 0.05 and 0.06 m. Torso-heavy climbs: a scuff in step 1-2
#: (the first stride 0.9-1.7 cm short of the exact model's, the next ones 5-8 cm long: the steps
#: speed up) or, at 0.10 and 0.11 m, a slip 0.07 s after the
#: first impact (the normal force falls to 0.3 % of the weight). Descents, torso-light: a slip (the
#: friction the tracked motion needs on that plant: mu = 0.68-0.75 against 0.66, or the normal force
#: below zero at -0.02 m).
TORSO_FAILURES: dict = {
    ("tzafestas-small", 5, 362): {"torso-heavy": ("SCUFF", 2), "torso-light": ("SLIP", 1)},
    ("tzafestas-small", 6, 362): {"torso-heavy": ("SCUFF", 2), "torso-light": ("SLIP", 1)},
    ("tzafestas-small", 7, 362): {"torso-heavy": ("SCUFF", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-small", 8, 362): {"torso-heavy": ("SCUFF", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-small", 9, 362): {"torso-heavy": ("SCUFF", 2), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-small", 10, 362): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-small", 11, 362): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-small", -1, 362): {"torso-light": ("SLIP", 1)},
    ("tzafestas-small", -2, 362): {"torso-light": ("SLIP", 1)},
    ("tzafestas-small", -3, 362): {"torso-light": ("SLIP", 3)},
    ("tzafestas-small", -4, 362): {"torso-light": ("SLIP", 0)},
    ("tzafestas-small", -5, 362): {"torso-light": ("SLIP", 0)},  # the delayed yield (D47)
    ("tzafestas-small", -6, 362): {"torso-light": ("SLIP", 0)},
    # The human-sized biped and the small one at tread 0.42 m fail the same two ways: torso-light's
    # first impact inadmissible (the trailing foot pushed down at 0.6-1.4 cm/s), torso-heavy's slip
    # in step 1 (human; the normal force below 1 % of the weight or negative at 0.12-0.15 m) or its
    # second impact inadmissible (0.42 m).
    ("tzafestas-human", 12, 533): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-human", 13, 533): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-human", 14, 533): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-human", 15, 533): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-human", 16, 533): {"torso-heavy": ("SLIP", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    # The human's climbs below 0.12 m (D70 (lowhuman), measured 2026-12-24; the perfect law fails each too):
    # torso-light slips in step 1-2 to 0.07 m, its first impact inadmissible above; torso-heavy slips in
    # step 3-5 to 0.06 m (walks at 0.05 m), lands inadmissibly at 0.07 m, scuffs above.
    **{("tzafestas-human", cm, 533): {"torso-heavy": ("SLIP", 3), "torso-light": ("SLIP", 1)}
       for cm in (1, 2, 3)},
    ("tzafestas-human", 4, 533): {"torso-heavy": ("SLIP", 3), "torso-light": ("SLIP", 2)},
    ("tzafestas-human", 5, 533): {"torso-light": ("SLIP", 2)},
    ("tzafestas-human", 6, 533): {"torso-heavy": ("SLIP", 5), "torso-light": ("SLIP", 2)},
    ("tzafestas-human", 7, 533): {"torso-heavy": ("INADMISSIBLE_IMPACT", 9), "torso-light": ("SLIP", 2)},
    **{("tzafestas-human", cm, 533): {"torso-heavy": ("SCUFF", s), "torso-light": ("INADMISSIBLE_IMPACT", 1)}
       for cm, s in ((8, 4), (9, 3), (10, 2), (11, 2))},
    ("tzafestas-small", 6, 420): {"torso-heavy": ("SCUFF", 1), "torso-light": ("INADMISSIBLE_IMPACT", 1)},
    ("tzafestas-small", 7, 420): {"torso-heavy": ("INADMISSIBLE_IMPACT", 2),
                                  "torso-light": ("INADMISSIBLE_IMPACT", 1)},  # fmt: skip
    ("tzafestas-small", 8, 420): {"torso-heavy": ("INADMISSIBLE_IMPACT", 2),
                                  "torso-light": ("INADMISSIBLE_IMPACT", 1)},  # fmt: skip
}


#: A robust descent row's parameters: the descents' (:data:`~bipedlab.gaits.stair_designs.DESCENT_SEARCHED`),
#: then ``start_load`` (:func:`~bipedlab.gaits.tzafestas.descent_gait`: the ground reaction each steady
#: step's start accelerations ask, in weights; 1, static, where the row stops before it) and
#: ``start_rate`` (the starting step's push; where the row stops before it, the push
#: :func:`~bipedlab.gaits.stair_designs.starting_push` validates on the nominal model). D71 (robustdown).
#: (The descents' names written out: stair_designs imports this module.)
ROBUST_SEARCHED = ("swing_knee", "step_time", "swing_fraction", "knee_fraction", "knee_lift", "lift_fraction",
                   "start_knee", "stance_knee", "yield_fraction", "start_load", "start_rate")
_ROBUST_STEPS = (0.03, 0.03, 0.05, 0.05, 0.1, 0.05, 0.05, 0.05, 0.05, 0.1, 0.05)


def robust_options(x) -> dict:
    """A robust descent row (:data:`ROBUST_SEARCHED` order; 8 values: ``yield_fraction`` 0, D47) as
    :func:`~bipedlab.gaits.tzafestas.descent_gait`'s options."""
    from . import stair_designs as SD

    x = np.asarray(x, float)
    if len(x) == len(SD.DESCENT_SEARCHED) - 1:
        x = np.append(x, 0.0)
    if not len(SD.DESCENT_SEARCHED) <= len(x) <= len(ROBUST_SEARCHED):
        raise ValueError(f"a robust descent row has {len(SD.DESCENT_SEARCHED) - 1} to {len(ROBUST_SEARCHED)} "
                         f"values, got {len(x)}")  # fmt: skip
    return {k: float(v) for k, v in zip(ROBUST_SEARCHED, x, strict=False)}


def robust_design(model_name, rise, tread) -> dict:
    """The :data:`ROBUST_DESIGNS` entry at (model, rise, tread) as the family's options; strictly between
    two entries 1 cm apart that :data:`ROBUST_INTERPOLATED` lists, their linear interpolation (as
    :func:`~bipedlab.gaits.stair_designs.stair_design` interpolates the table's rows).

    Raises
    ------
    ValueError
        Anywhere else, naming the rise, the tread and the tabulated entries (and the interpolated spans).
    """
    from . import stair_designs as SD

    name = model_name.split("~")[0]
    key = SD._key(name, rise, tread)
    mm = key[2]
    whole = abs(rise * 100.0 - key[1]) < 1e-6 and abs(tread * 1000.0 - mm) < 1e-6
    if key in ROBUST_DESIGNS and whole:
        return robust_options(ROBUST_DESIGNS[key][0])
    lo, hi = math.floor(rise * 100.0 + 1e-9), math.ceil(rise * 100.0 - 1e-9)
    if (name, lo, hi, mm) in ROBUST_INTERPOLATED and abs(tread * 1000.0 - mm) < 1e-6:
        a = rise * 100.0 - lo
        rows = [_robust_row(name, c, mm) for c in (lo, hi)]
        return robust_options((1.0 - a) * rows[0] + a * rows[1])
    raise ValueError(f"no design robust to the 45 % corners at {name} rise {rise:g} m, tread {tread:g} m; "
                     f"tabulated: {_robust_words(name, mm)}")  # fmt: skip


def _robust_words(name, mm):
    """'M at tread T m: -0.01, -0.02 m; ...' for every model and tread of :data:`ROBUST_DESIGNS`, and the
    spans :data:`ROBUST_INTERPOLATED` lists at ``name``'s tread ``mm``."""
    spans = [f"{b / 100:g} to {a / 100:g} m" for n, a, b, t in sorted(ROBUST_INTERPOLATED, reverse=True)
             if (n, t) == (name, mm)]  # fmt: skip
    parts = []
    for n, t in sorted({(k[0], k[2]) for k in ROBUST_DESIGNS}, key=lambda g: (g[0] != name, g)):  # own first
        cms = sorted((k[1] for k in ROBUST_DESIGNS if (k[0], k[2]) == (n, t)), reverse=True)
        part = f"{n} at tread {t / 1000:g} m: {', '.join(f'{c / 100:g}' for c in cms)} m"
        if (n, t) == (name, mm) and spans:  # the spans follow their own rows, not the last biped's (D146)
            part += f" (interpolated between: {', '.join(spans)})"
        parts.append(part)
    return "; ".join(parts)


def _robust_row(name, cm, mm):
    """The :data:`ROBUST_DESIGNS` row at (name, cm, mm) at full length (:data:`ROBUST_SEARCHED`): a missing
    ``yield_fraction`` 0, ``start_load`` 1 and starting push the one validated for the row on the nominal
    model (:func:`~bipedlab.gaits.stair_designs.starting_push`), what a shorter row walks with, so that
    rows of 8, 10 and 11 values interpolate (the push too: a rounded row's validated push can jump)."""
    from .. import models
    from . import stair_designs as SD

    own = robust_options(ROBUST_DESIGNS[(name, cm, mm)][0])
    o = {"yield_fraction": 0.0, "start_load": 1.0, **own}
    if "start_rate" not in o:
        items = tuple(sorted(own.items()))
        o["start_rate"] = SD.starting_push(models.get(name), cm / 100.0, mm / 1000.0, items)
    return np.array([o[k] for k in ROBUST_SEARCHED])


def robust_staircase_gait(model, rises, tread):
    """The stair gait for a uniform flight at its :data:`ROBUST_DESIGNS` design (the CLI's
    ``--robust-design``, the gait option ``robust_design``): what :func:`simulate_case` walks.

    The same family and plan as the table's design at that rise (a held descent, re-anchored and
    paced below :data:`~bipedlab.gaits.stair_designs.ANCHORED_BELOW`), at the design searched with
    the 45 % corners in the objective. Rows of 8 to 10 values take the starting push validated for them
    on the nominal model (:func:`~bipedlab.gaits.stair_designs.starting_push`, through ``_gait``); a row
    of 11 stores its own.

    Raises
    ------
    ValueError
        For a list of differing rises, or a rise with no robust design (naming the rise, the tread and
        the tabulated entries).
    """
    from .. import _validation as check
    from . import stair_designs as SD

    rises = tuple(check.finite(f"stair_height[{k}]", r) for k, r in enumerate(rises))
    if len(set(rises)) > 1:
        raise ValueError(f"the robust designs are for a uniform flight of stairs: got stair_height "
                         f"{', '.join(f'{r:g}' for r in rises[:6])}{', ...' if len(rises) > 6 else ''}")
    opts = robust_design(model.name, rises[0], check.positive("stair_tread", tread))
    return SD._gait(model, rises[0], tread, opts)


#: tzafestas-small, 10 cm stairs, tread 0.362 m: torso lean (rad, held, not searched) -> the design
#: found with it (continuation in lean from 0.58 toward 0, 0.01 rad apart, :func:`search_robust`
#: on the exact model with ``hold={"torso_lean": lean}``): Tzafestas §4.3 (ii) keeps the torso
#: vertical; these are the least lean that climbs and the vertical torso's best attempt.
#: Measured: 0.58 down to 0.36 rad (scored on 8 steps) every lean found a design (20-step margins
#: 0.13-0.26; 0.52, 0.50 and 0.40 below zero or unclean); 0.36 rad walks 60 stairs, margin 0.239
#: (the trailing foot's lift-off velocity, 2.5 mm/s, binds). Continued from 0.36 by 5 mm, scored
#: on 12 steps: 0.335 rad walks 60 stairs, margin 0.092 (0.35: 0.238; 0.34: slips by step 60);
#: 0.33-0.315 rad score positive on 12 steps but fail within 60, 0.31 rad not even that. At 0 the
#: first impact is inadmissible: the trailing foot is pushed down at 2.3 cm/s (Chevallereau
#: eq. (20)), as the held-touchdown scan of ``terrain-envelope`` also finds for a vertical torso.
LEAN_DESIGNS: dict = {
    0.36: (0.2311, 0.36, 1.1606, -5.178, 0.6752, 0.1617, 0.8714, 0.7922, 0.6611, -0.006),
    0.335: (0.2272, 0.335, 1.213, -4.3255, 0.6631, 0.1593, 0.829, 0.8812, 0.7215, -0.0071),
    0.0: (0.2392, 0.0, 1.0578, -4.7376, 0.7036, 0.1966, 0.6114, 0.8344, 0.6897, -0.0082),
}


def corner_plant(model, pattern):
    """``model`` perturbed at Table III's e_m = e_I = 0.45 with ``pattern`` (lengths exact)."""
    from ..models.uncertainty import perturb

    return perturb(model, LEVEL, pattern=pattern)


def simulate_case(model, rise, tread, options, *, plant=None, smc=False, steps=20, mu=None, estimate=None):
    """Climb ``steps`` stairs with the stair gait at ``options``, designed on ``model``.

    ``plant`` (default ``model``) is what is simulated; ``smc``: the sliding mode with Table III's
    bounds (:class:`~bipedlab.control.SlidingMode` defaults: e_m = e_I = 0.45, e_l = 0.10,
    e_d = 0.20, eta = 30, lambda = 150) instead of computed torque (lambda = 150). contact="record".
    ``estimate``: the model the law computes with (default ``model``, the nominal one; the plant
    itself gives computed torque with a perfect model, the ideal law of :func:`corner_diagnosis`).
    A negative ``rise`` walks down with the descents' gait (:func:`simulate_descent_case`), as does a held
    climb's design (within 1 cm of level ground, :func:`~bipedlab.gaits.stair_designs.near_level_design`).
    """
    from .stair_designs import held_climb

    if rise < 0.0 or held_climb(options):
        return simulate_descent_case(model, rise, tread, options, plant=plant, smc=smc, steps=steps, mu=mu,
                                     estimate=estimate)  # fmt: skip
    from . import stair_designs as SD
    from .tzafestas import stair_gait

    opts = {**SD.model_options(model.name), **dict(options)}
    plan = stair_gait(model, rise, tread=tread + opts.pop("reach", 0.0), **opts)
    return _walk_plan(model, plan, rise, tread, plant, smc, steps, mu, estimate)


def simulate_descent_case(model, rise, tread, options, *, plant=None, smc=False, steps=20, mu=None,
                          estimate=None):  # fmt: skip
    """:func:`simulate_case` going down: :func:`~bipedlab.gaits.tzafestas.descent_gait` at ``options``
    (:data:`~bipedlab.gaits.stair_designs.DESCENT_SEARCHED`), designed on ``model``, simulated on
    ``plant``, under the sliding mode of Table III's bounds (``smc``) or computed torque."""
    from . import stair_designs as SD

    plan = SD._gait(model, rise, tread, options)
    return _walk_plan(model, plan, rise, tread, plant, smc, steps, mu, estimate)


def _walk_plan(model, plan, rise, tread, plant, smc, steps, mu, estimate=None):
    """``plan`` (designed on ``model``) walked up or down a uniform flight on ``plant``, every violation
    recorded: the sliding mode of Table III's bounds (``smc``) or computed torque, computed with
    ``estimate`` (default ``model``)."""
    from ..control import ComputedTorque, SlidingMode
    from ..sim import simulate
    from ..terrain import Staircase
    from . import stair_designs as SD

    law = SlidingMode if smc else ComputedTorque
    ctrl = law(model if estimate is None else estimate, plan.reference, bandwidth=SD.BANDWIDTH,
               outputs=plan.outputs, blend=plan.blend)  # fmt: skip
    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=0.2)
    return simulate(model if plant is None else plant, ctrl, initial=(plan.theta0, plan.dtheta0),
                    terrain=terrain, steps=steps, mu=SD.MU if mu is None else mu,
                    contact="record")  # fmt: skip


def cases(model):
    """(label, plant, smc) of the robust objective: CT on the exact model, SMC on each corner."""
    return [("CT exact", model, False)] + [(f"SMC {p}", corner_plant(model, p), True) for p in CORNERS]


def case_margins(model, rise, tread, options, *, steps=20, which=None, grade=None):
    """{label: (walk margin, clean, result)} of ``options`` on each of :func:`cases` (or ``which``);
    ``grade`` (default :func:`graded_margin`): the margin of a walk, (result, rise, tread, steps)."""
    from . import stair_designs as SD

    grade = grade or graded_margin
    out = {}
    for label, plant, smc in which or cases(model):
        r = simulate_case(model, rise, tread, options, plant=plant, smc=smc, steps=steps)
        out[label] = (grade(r, rise, tread, steps), SD.clean(r, rise), r)
    return out


def graded_margin(result, rise, tread, steps) -> float:
    """``walk_margin`` (:mod:`~bipedlab.gaits.stair_designs`) of a clean walk; else graded by how far it got.

    A walk with a violation (slip, lift-off, scuff, trip, inadmissible impact) scores
    -1 - (steps not made cleanly) + 0.4 (fraction of the step made before the first violation)
    + 0.1 tanh(m / 5), m the violation's worst value (N over a tenth of the weight, or its margin):
    unlike the saturated grading of ``walk_margin``, this still tells a search that the first
    violation comes later or is smaller (the corners' plants violate one or two steps in).
    """
    from . import stair_designs as SD

    m = SD.walk_margin(result, rise, tread, steps)
    if SD.clean(result, rise) and len(result.impacts) >= steps:
        return m  # every step made cleanly: the margins (the stride's included) grade it already
    bad = sorted((e for k in SD._VIOLATIONS for e in result.events_of(k)), key=lambda e: e.time)
    t_v = bad[0].time if bad else float(result.t[-1])
    starts = [0.0] + [i.time for i in result.impacts]
    k = sum(1 for i in result.impacts if i.time < t_v - 1e-9 and abs(i.step_height - rise) < 1e-6)
    t0 = max(t for t in starts if t < t_v - 1e-9) if t_v > 1e-9 else 0.0  # the step it happened in
    later = [t for t in starts if t > t0 + 1e-9]
    period = (later[0] - t0) if later else 0.5
    frac = min(max((t_v - t0) / max(period, 1e-3), 0.0), 1.0)
    w = 0.1 * result.total_mass * result.gravity
    v = 0.0
    if bad and bad[0].kind.name in ("SLIP", "LIFTOFF"):
        v = bad[0].value / w
    elif bad and bad[0].kind.name == "INADMISSIBLE_IMPACT":
        imp = min((i for i in result.impacts if abs(i.time - t_v) < 1e-6), key=lambda i: i.time, default=None)
        v = 0.0 if imp is None else min(imp.margins[0] / 10.0, imp.margins[1] / 10.0, imp.margins[2] * 100.0)
    return -1.0 - float(steps - k) + 0.4 * frac + 0.1 * math.tanh(v / 5.0)


#: Violations a recorded walk carries on through (contact="record" holds the foot), which
#: :func:`recorded_margin` grades by the reaction's own margins rather than by the step they fall in.
_GRADED_ON = ("SLIP", "LIFTOFF")


def recorded_margin(result, rise, tread, steps) -> float:
    """:func:`graded_margin`, but a walk that slips or lifts off and still makes every step graded by how far.

    With ``contact="record"`` the simulated foot is held through a slip or a lift-off, so a walk that
    violates only those two still makes its ``steps`` stairs, and its support margins (mu F_n - |F_t|
    and F_n over a tenth of the weight, :func:`~bipedlab.gaits.stair_designs.walk_margin`) stay defined:
    negative by how much friction or pull it lacked. That is a continuous grade where
    :func:`graded_margin`'s (steps made cleanly) is flat: the torso-light corner going down slips a few
    steps in, at the same step for every nearby design (docs/decisions.md D71). Such a walk scores the
    least of those margins, of its slip and lift-off events' own margins (the events the reaction's
    samples miss, right after an impact) and 0, less 0.05 (negative: the walk is not clean); every
    other walk scores :func:`graded_margin`'s.
    """
    from . import stair_designs as SD

    bad = {e.kind.name for k in SD._VIOLATIONS for e in result.events_of(k)}
    made = [i for i in result.impacts if abs(i.step_height - rise) < 1e-6 and i.admissible]
    if not bad or not bad <= set(_GRADED_ON) or len(made) < steps or len(result.impacts) != len(made):
        return graded_margin(result, rise, tread, steps)
    ft, fn = result.reaction[:, 0], result.reaction[:, 1]
    ok = np.isfinite(fn)
    w = 0.1 * result.total_mass * result.gravity
    m_sup = float(min(np.min(SD.MU * fn[ok] - np.abs(ft[ok])), np.min(fn[ok]))) / w
    # an event the reaction's samples miss (within 0.5 ms of an impact) by its own margin (N, negative)
    m_ev = min(float(e.value) for k in _GRADED_ON for e in result.events_of(k)) / w
    return min(m_sup, m_ev, 0.0) - 0.05


def robust_margin(model, rise, tread, options, *, steps=8, which=None) -> float:
    """Worst :func:`~bipedlab.gaits.stair_designs.walk_margin` over the exact model and the corners."""
    return min(m for m, _, _ in case_margins(model, rise, tread, options, steps=steps, which=which).values())


def search_robust(model, rise, tread, warm, *, steps=8, maxiter=400, which=None, cap=None, hold=None,
                  match=False, log=None, grade=None):
    """Nelder-Mead over :data:`~bipedlab.gaits.stair_designs.SEARCHED` maximising the worst margin.

    The objective is the worst walk margin (:func:`graded_margin`) over ``which`` (default
    :func:`cases`: CT exact, SMC on each corner), plus a twentieth of their mean (each capped at the
    stair search's 0.3) so that the cases not yet the worst still pull, less the stair search's
    torso-lean penalty once the worst margin is positive. ``cap`` replaces that 0.3 (a larger cap
    keeps pushing the margins up: room for the uncertainty). ``hold``: {parameter name: value}
    kept fixed (the torso lean, for the vertical-torso search of Tzafestas §4.3 (ii)). ``match``:
    first the stair search's secant on ``reach`` (the stride matched to the tread, on the exact
    model), as a continuation in tread needs.
    A negative ``rise`` searches the descents' :data:`~bipedlab.gaits.stair_designs.DESCENT_SEARCHED`
    (``warm`` in that order; no lean to penalise, the swing knee kept at or above
    ``_MIN_SWING_KNEE`` and the stance knee non-negative), the exact case's margin also bounded by
    the swing foot's clearance over the stance tread's nose (``nose_clearance``, as the descents'
    own search).
    ``grade``: each walk's margin (default :func:`graded_margin`; :func:`recorded_margin` grades a walk
    that only slips by the friction it lacked, D71). A ``warm`` descent row longer than
    :data:`~bipedlab.gaits.stair_designs.DESCENT_SEARCHED` is a robust row (:data:`ROBUST_SEARCHED`): its
    start's load and, in an eleventh value, its starting step's push are searched too.
    Returns (x, worst margin, evaluations, seconds).
    """
    from scipy.optimize import minimize

    from . import stair_designs as SD

    down = rise < 0.0
    names, widths = (SD.DESCENT_SEARCHED, SD._DESCENT_STEPS) if down else (SD.SEARCHED, SD._STEPS)
    which = which or cases(model)
    t0 = time.perf_counter()
    x0 = (SD._row(warm, rise) if down else np.asarray(warm, float)).copy()  # 8 values down: yield 0 (D47)
    if down and len(x0) > len(names):  # a robust row: the start's load, then its push, searched too (D71)
        names, widths = ROBUST_SEARCHED[:len(x0)], _ROBUST_STEPS
    for k, v in (hold or {}).items():
        x0[names.index(k)] = v
    free = [i for i, k in enumerate(names) if k not in (hold or {})]
    n = [0]
    if match and not down:
        x0 = SD._match_stride(model, rise, tread, x0, steps, n)
    best = {"f": -np.inf, "x": x0.copy(), "m": -np.inf}

    def full(y):
        x = x0.copy()
        x[free] = y
        return x

    def options(x):
        return robust_options(x) if down else SD._options(x)

    def f(y):
        n[0] += 1
        x = full(y)
        if down and (x[0] < SD._MIN_SWING_KNEE or min(x[7:9]) < 0.0 or min(x[9:], default=1.0) <= 0.0):
            return 10.0  # a straight swing leg, a hyperextended stance knee, an early yield, no load or push
        try:
            got = case_margins(model, rise, tread, options(x), steps=steps, which=which, grade=grade)
        except ValueError:  # no touchdown posture, or a parameter out of its domain
            return 10.0
        ms = [m for m, _, _ in got.values()]
        if down and "CT exact" in got:
            k = list(got).index("CT exact")
            ms[k] = min(ms[k], (SD.nose_clearance(got["CT exact"][2], tread) - SD.NOSE_CLEARANCE)
                        / SD.NOSE_CLEARANCE)  # fmt: skip
        worst, top = min(ms), SD._ENOUGH if cap is None else cap
        s = min(worst, top) + 0.05 * float(np.mean(np.minimum(ms, top)))
        if not down:
            s -= SD._LEAN_WEIGHT * abs(x[1]) * (worst > 0)
        if s > best["f"]:
            best.update(f=s, x=x, m=worst)
            if log:
                log(f"    {n[0]}: worst {worst:.3f} ({', '.join(f'{v:.2f}' for v in ms)})")
        return -s

    y0 = x0[free]
    simplex = [y0] + [y0 + np.eye(len(y0))[j] * widths[i] for j, i in enumerate(free)]
    tol = 1e-4 if down else 1e-3
    minimize(f, y0, method="Nelder-Mead",
             options=dict(initial_simplex=np.array(simplex), maxfev=maxiter, xatol=tol, fatol=tol))
    return best["x"], best["m"], n[0], time.perf_counter() - t0


def froude_scaled(x, small, large):
    """A design of ``small`` scaled dynamically to ``large`` (equal Froude number, Alexander 1989).

    With the leg-length ratio r = L_large / L_small: times times sqrt(r), rates divided by it,
    lengths (``reach``) times r, angles and fractions unchanged.
    """
    from . import stair_designs as SD

    r = sum(s.length for s in large.legs[0]) / sum(s.length for s in small.legs[0])
    k = math.sqrt(r)
    o = SD._options(x)
    for name in ("stance_rate", "hip_rate", "start_rate"):
        o[name] /= k
    o["step_time"] *= k
    o["reach"] *= r
    return [o[name] for name in SD.SEARCHED]


def continue_designs(model, tread, seed, rises, *, which=None, steps=8, maxiter=400, log=print):
    """Continuation of :func:`search_robust` from ``seed`` = (rise, design) over ``rises`` (each side).

    Rises above the seed's are searched upward, those below downward, each from the last design
    found; a direction stops at the first rise whose worst margin is below
    :data:`~bipedlab.gaits.stair_designs.MIN_MARGIN`. ``which`` (default: CT on the exact model
    alone) are the cases scored (:func:`cases` for the robust table). Whole centimetres are kept
    if the design, rounded to 4 decimals, walks
    :data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS` steps on the exact model under CT with a
    positive margin and, for a robust search, 20 steps on every case of ``which`` cleanly.
    Returns {key: (design, margin)}: the 60-step CT margin, or for a robust search the worst
    20-step margin over ``which``.
    """
    from . import stair_designs as SD

    which = which or [("CT exact", model, False)]
    h0, x0 = seed
    table = {}
    for branch in (sorted(r for r in rises if r > h0 - 1e-9), sorted((r for r in rises if r < h0 - 1e-9),
                                                                       reverse=True)):  # fmt: skip
        warm = list(x0)
        for rise in branch:
            x, m, n, dt = search_robust(model, rise, tread, warm, steps=steps, maxiter=maxiter, which=which)
            log(f"rise {rise:+.3f} m: margin {m:.3f}, torso lean {x[1]:.3f} rad, {n} simulations, {dt:.1f} s")
            if m < SD.MIN_MARGIN:
                break
            warm = list(x)
            if abs(rise * 100.0 - round(rise * 100.0)) > 1e-6:
                continue
            x4 = tuple(round(float(v), 4) for v in x)
            r = SD.simulate_design(model, rise, tread, SD._options(x4), steps=SD.VERIFY_STEPS)
            m_long = SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS)
            if len(which) > 1:
                got = case_margins(model, rise, tread, SD._options(x4), steps=20, which=which)
                ok = all(c for _, c, _ in got.values())
                m_keep = min(v for v, _, _ in got.values())
            else:
                ok, m_keep = SD.clean(r, rise), m_long
            log(f"    {SD.VERIFY_STEPS} steps: margin {m_long:.3f}; kept: {ok and m_long > 0.0}")
            if ok and m_long > 0.0:
                table[SD._key(model.name, rise, tread)] = (x4, round(float(m_keep), 4))
    return table


def verify_robust(model, rise, tread, x, *, steps=20):
    """A robust descent row ``x`` (:data:`ROBUST_SEARCHED` order) checked as :data:`ROBUST_DESIGNS` asks:
    ``steps`` stairs clean on every one of :func:`cases` (CT exact, SMC on each 45 % corner) and
    :data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS` on the exact model under CT,
    clean with a positive margin. Returns (kept, worst ``steps``-stair margin over the five, the long
    walk's margin, {label: (margin, clean)})."""
    from . import stair_designs as SD

    o = robust_options(x)
    got = case_margins(model, rise, tread, o, steps=steps)
    n = SD.VERIFY_STEPS
    r = simulate_case(model, rise, tread, o, steps=n)
    m_long = SD.walk_margin(r, rise, tread, n)
    kept = all(c for _, c, _ in got.values()) and SD.clean(r, rise) and m_long > 0.0
    return kept, min(v for v, _, _ in got.values()), m_long, {k: (v, c) for k, (v, c, _) in got.items()}


def continue_robust_descents(model, tread, seed, rises, *, steps=20, maxiter=150, log=print):
    """Continuation of :func:`search_robust` over descents from ``seed`` = (rise, robust row), each rise
    from the last design found (shallower rises upward, deeper downward), scored by
    :func:`recorded_margin` on ``steps`` stairs of the five :func:`cases`; a direction stops at the
    first rise whose worst margin is negative. Whole centimetres are kept where :func:`verify_robust`
    passes on the row rounded to 4 decimals. Returns {key: (row, worst 20-stair margin)} (D71)."""
    from . import stair_designs as SD

    h0, x0 = seed
    table = {}
    for branch in (sorted(r for r in rises if r > h0 + 1e-9), sorted((r for r in rises if r < h0 - 1e-9),
                                                                       reverse=True)):  # fmt: skip
        warm = list(x0)
        for rise in branch:
            x, worst, n, dt = search_robust(model, rise, tread, warm, steps=steps, maxiter=maxiter,
                                            grade=recorded_margin)  # fmt: skip
            x4 = tuple(round(float(v), 4) for v in x)
            log(f"rise {rise:+.4f} m: worst {worst:.3f}, {n} simulations, {dt:.0f} s: {list(x4)}")
            if worst < 0.0:
                break
            warm = list(x)
            if abs(rise * 100.0 - round(rise * 100.0)) > 1e-6:
                continue
            kept, m20, m60, _ = verify_robust(model, rise, tread, x4)
            log(f"    20 stairs: worst of five {m20:.3f}; {SD.VERIFY_STEPS} on CT exact: {m60:.3f}; "
                f"kept {kept}")
            if kept:
                table[SD._key(model.name, rise, tread)] = (x4, round(float(m20), 4))
    return table


# -- why the torso corners fail (docs/decisions.md D49 (corners)) ---------------------------------------
def first_violation(result):
    """(kind, step, time) of the walk's first recorded violation (slip, lift-off, scuff, penetration,
    trip, inadmissible impact), or None for a clean walk."""
    from . import stair_designs as SD

    bad = sorted((e for k in SD._VIOLATIONS for e in result.events_of(k)), key=lambda e: e.time)
    return None if not bad else (bad[0].kind.name, int(bad[0].step), float(bad[0].time))


def corner_diagnosis(model, rise, tread, pattern, options=None, *, steps=20):
    """Why ``options`` (default: the tabulated design) fails on the 45 % corner ``pattern``, measured.

    Walks the design on the corner's plant twice: under the sliding mode of Table III's bounds
    computed with the nominal model (the claim's law), and under computed torque computed with the
    plant itself (a law with a perfect model: tracking exact to integration). If the second fails
    as the first (same kind, same step), no law tracking the same reference can walk that corner:
    the failure is the reference's on that plant, not the law's gain or boundary layer. Returned
    (dict): ``smc``, ``ideal`` (:func:`first_violation` of each), ``same`` (same kind and step),
    ``exact`` (the first violation on the exact model under CT, None if it walks), and per law the
    first impact (``stride``, stance-leg angle ``theta1``, the trailing foot's lift-off velocity
    ``liftoff`` in m/s: Chevallereau et al. 2004, eq. (20)) beside the exact model's
    (``exact_impact``); ``smc_error``: the largest tracking error (rad) before the first violation;
    ``smc_surface``: the largest \\|s_i\\|/Phi_i there (> 1: outside the boundary layer, Tzafestas et
    al. 1996, eq. (42)); ``ideal_mu``: the friction the ideal walk needs before its first violation
    (max \\|F_t\\|/F_n where F_n > 0), ``ideal_normal``: its least F_n over the weight.
    """
    from . import stair_designs as SD

    opts = dict(SD.stair_design(model.name, rise, tread) if options is None else options)
    plant = corner_plant(model, pattern)
    smc = simulate_case(model, rise, tread, opts, plant=plant, smc=True, steps=steps)
    ideal = simulate_case(model, rise, tread, opts, plant=plant, smc=False, steps=steps, estimate=plant)
    exact = simulate_case(model, rise, tread, opts, steps=steps)

    def impact(r):
        if not r.impacts:
            return None
        i = r.impacts[0]
        return dict(stride=float(i.step_length), theta1=float(i.theta[0]), liftoff=float(i.margins[2]))

    def before(r):
        v = first_violation(r)
        return r.t <= (v[2] if v else np.inf)

    out = dict(smc=first_violation(smc), ideal=first_violation(ideal), exact=first_violation(exact),
               smc_impact=impact(smc), ideal_impact=impact(ideal), exact_impact=impact(exact))  # fmt: skip
    a, b = out["smc"], out["ideal"]
    out["same"] = (a is None) == (b is None) and (a is None or a[:2] == b[:2])
    sel = before(smc)
    out["smc_error"] = float(np.nanmax(np.abs(smc.error[sel])))
    names = list(smc.internal_names)
    si = [j for j, n in enumerate(names) if n.startswith("surface")]
    pi = [j for j, n in enumerate(names) if n.startswith("boundary_layer")]
    if si and len(si) == len(pi):
        ratio = np.abs(smc.internal[sel][:, si]) / np.maximum(smc.internal[sel][:, pi], 1e-12)
        out["smc_surface"] = float(np.nanmax(ratio))
    else:  # pragma: no cover - the law's internal layout changed
        out["smc_surface"] = float("nan")
    sel = before(ideal)
    ft, fn = ideal.reaction[sel, 0], ideal.reaction[sel, 1]
    ok = np.isfinite(fn) & (fn > 0.0)
    out["ideal_mu"] = float(np.max(np.abs(ft[ok]) / fn[ok])) if ok.any() else float("inf")
    w = ideal.total_mass * ideal.gravity
    fin = np.isfinite(fn)
    out["ideal_normal"] = float(np.min(fn[fin]) / w) if fin.any() else float("nan")
    return out


#: tzafestas-human at treads 0.50 and 0.56 m (D76 (humantread), measured 2026-12-24, CT lambda = 150 on the
#: exact model, mu = 0.66): each rise's 0.533 m row continued in tread by search_design (10 steps scored, 150
#: simulations a tread, the tread step 4 mm grown by 1.5 up to 8 mm while the score is >= MIN_MARGIN, halved
#: otherwise, given up below 1 mm; 0.07 m at 0.50 m in rise from the 0.08 m row there, via 0.075 m; 0.11 m
#: at 0.50 m in one step from 0.533 m, the continued one walking 60 stairs at margin -0.077). Kept where the
#: 60-step walk is clean with margin >= MIN_MARGIN (the stored one). Not found: 0.05-0.06 m at 0.50 m
#: (0.06 m stalls at 0.5075 m, best -2.5, and from 0.07 m at 0.50 m best -0.16; 0.05 m walks 60 stairs
#: at 0.50 m, margin 0.086, but is left out: 0.06 m between is not found), 0.10-0.12 m at 0.56 m (stall at
#: 0.551, 0.547, 0.544 m, best -0.4 to -0.6; 0.10 m from the 0.09 m row there: best -0.16), -0.07 and -0.08 m
#: at 0.50 m (stall at 0.519 and 0.531 m, best -0.07, -0.10).
EXTRA_DESIGNS.update({
    ('tzafestas-human', -8, 560):
        ((0.2896, 0.4903, 0.5581, 0.8025, 0.7468, 0.469, 0.4639, 0.6976, 0.0), 0.877),
    ('tzafestas-human', -7, 560):
        ((0.2882, 0.4871, 0.5522, 0.7905, 0.6533, 0.5116, 0.4165, 0.601, 0.0), 0.9014),
    ('tzafestas-human', -6, 560):
        ((0.2948, 0.4411, 0.5695, 0.8469, 0.6902, 0.4976, 0.2937, 0.3615, 0.0), 0.8864),
    ('tzafestas-human', -6, 500):
        ((0.2646, 0.4228, 0.5754, 0.8104, 0.741, 0.4992, 0.3187, 0.5664, 0.0), 0.3274),
    ('tzafestas-human', -5, 500):
        ((0.2641, 0.4128, 0.5782, 0.7465, 0.666, 0.5438, 0.2639, 0.3135, 0.0), 0.2844),
    ('tzafestas-human', -4, 500):
        ((0.2336, 0.4535, 0.564, 0.7232, 0.6864, 0.5885, 0.2893, 0.2757, 0.0), 0.9036),
    ('tzafestas-human', -3, 500):
        ((0.203, 0.4454, 0.5963, 0.7436, 0.7596, 0.5919, 0.2726, 0.2553, 0.0), 0.9569),
    ('tzafestas-human', -2, 500):
        ((0.1446, 0.4381, 0.6886, 0.7018, 0.9555, 0.5706, 0.3337, 0.1646, 0.0), 0.9997),
    ('tzafestas-human', -1, 500):
        ((0.0955, 0.5084, 0.6778, 0.6281, 0.9218, 0.5924, 0.274, 0.0762, 0.0), 0.9996),
    ('tzafestas-human', 7, 500):
        ((0.2986, 0.1873, 0.3327, 0.9, 0.6917, 0.1482, 0.692, 1.0216, 0.7699, 0.0617), 0.5531),
    ('tzafestas-human', 8, 500):
        ((0.2989, 0.1933, 0.1828, -0.6436, 0.6871, 0.1441, 0.697, 0.9946, 0.7684, 0.0582), 0.2049),
    ('tzafestas-human', 9, 500):
        ((0.2943, 0.2429, 0.0161, -5.153, 0.5705, 0.1342, 0.7028, 0.6588, 0.7478, 0.0518), 0.3039),
    ('tzafestas-human', 10, 500):
        ((0.2795, 0.3066, 0.2944, 5.5452, 0.7387, 0.1368, 0.7522, 0.6628, 0.687, 0.043), 0.2884),
    ('tzafestas-human', 11, 500):
        ((0.2666, 0.3527, 0.3856, -4.6743, 0.4353, 0.168, 0.7649, 0.6907, 0.6637, 0.0352), 0.3159),
    ('tzafestas-human', 12, 500):
        ((0.2551, 0.3783, 0.568, -0.6191, 0.3685, 0.1806, 0.7485, 0.995, 0.6592, 0.0289), 0.2251),
    ('tzafestas-human', -5, 560):
        ((0.2472, 0.4476, 0.6527, 0.6988, 0.7659, 0.5438, 0.2639, 0.2681, 0.0), 1.0),
    ('tzafestas-human', -4, 560):
        ((0.2073, 0.4259, 0.5759, 0.7025, 0.6864, 0.572, 0.3393, 0.3551, 0.0), 1.0),
    ('tzafestas-human', -3, 560):
        ((0.1655, 0.4454, 0.5963, 0.6561, 0.7596, 0.595, 0.3413, 0.3334, 0.0), 0.9999),
    ('tzafestas-human', -2, 560):
        ((0.0996, 0.4419, 0.7261, 0.7143, 0.8744, 0.5832, 0.3087, 0.2362, 0.0), 0.9999),
    ('tzafestas-human', -1, 560):
        ((0.118, 0.5082, 0.6806, 0.7892, 0.8123, 0.5731, 0.268, 0.0552, 0.0), 0.9721),
    ('tzafestas-human', 5, 560):
        ((0.328, 0.0761, 0.4872, -0.9139, 0.5835, 0.1455, 0.6643, 0.8607, 0.8597, 0.0056), 0.3108),
    ('tzafestas-human', 6, 560):
        ((0.3198, 0.1115, 0.3974, 3.2129, 0.463, 0.144, 0.66, 0.995, 0.8463, 0.002), 0.3073),
    ('tzafestas-human', 7, 560):
        ((0.3125, 0.1606, 0.1179, -4.2296, 0.5761, 0.1227, 0.6475, 0.828, 0.8068, -0.007), 0.1656),
    ('tzafestas-human', 8, 560):
        ((0.3018, 0.2052, 0.5118, -2.1773, 0.52, 0.1315, 0.694, 0.8501, 0.767, -0.0131), 0.2995),
    ('tzafestas-human', 9, 560):
        ((0.3004, 0.2571, 0.0449, -2.1393, 0.5054, 0.1209, 0.6903, 0.5848, 0.7345, -0.0173), 0.3064),
})

# Their 45 % corners (D76, 20 stairs under SMC at Table III's bounds): descents heavy, light, torso-heavy at
# each, torso-light at -0.01 m only (a slip in step 0-8 below); climbs heavy at each, light at 0.07-0.10 m
# (0.50 m) and 0.05, 0.09 m (0.56 m), no torso corner (an inadmissible impact, a slip or a scuff in step 1-3).
REGION_45.update({
    ('tzafestas-human', -8, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -7, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -6, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -6, 500): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -5, 500): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -4, 500): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -3, 500): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -2, 500): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -1, 500): ('heavy', 'light', 'torso-heavy', 'torso-light'),
    ('tzafestas-human', 7, 500): ('heavy', 'light'),
    ('tzafestas-human', 8, 500): ('heavy', 'light'),
    ('tzafestas-human', 9, 500): ('heavy', 'light'),
    ('tzafestas-human', 10, 500): ('heavy', 'light'),
    ('tzafestas-human', 11, 500): ('heavy',),
    ('tzafestas-human', 12, 500): ('heavy',),
    ('tzafestas-human', -5, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -4, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -3, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -2, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -1, 560): ('heavy', 'light', 'torso-heavy', 'torso-light'),
    ('tzafestas-human', 5, 560): ('heavy', 'light'),
    ('tzafestas-human', 6, 560): ('heavy',),
    ('tzafestas-human', 7, 560): ('heavy',),
    ('tzafestas-human', 8, 560): ('heavy',),
    ('tzafestas-human', 9, 560): ('heavy', 'light'),
})

#: tzafestas-human, more rows at treads 0.50 and 0.56 m (D84 (humanmid), measured 2026-12-24, CT lambda = 150
#: on the exact model, mu = 0.66), each kept where its 60-step walk is clean with margin >= MIN_MARGIN (the
#: stored one). Climbs at 0.50 m: the 0.07 m row continued in rise (search_design, 12 steps scored, 250
#: simulations a rise, 2.5 mm apart) with the swing's timing appended (13 values) to 0.06 m (0.0525 m then
#: slips in step 1, best -0.27), then from the 0.06 m row with the starting step's fall appended too (17
#: values, 300 simulations, 0.0575, 0.055, 0.0535, 0.052, 0.051, 0.05 m) to 0.05 m; the rows between walk 60
#: stairs every 2.5 mm (margins 0.45-0.68; D76's 0.05 m row, from 0.533 m in tread, does not interpolate
#: with the 0.06 m one: a slip in step 17-22). Descents at 0.56 m: each rise's 0.533 m row continued in tread
#: as D76's (10 steps scored, 150 simulations a tread, 0.537, 0.543, 0.551, 0.559, 0.56 m; 50-110 s a rise
#: at load 6 on 2 cores). Their 45 % corners (20 stairs, SMC at Table III's bounds): the climbs heavy only
#: (light slips in step 1-2, the torso corners in step 1-2); the descents heavy and light; torso-heavy at
#: -0.09 m (a slip in step 8 at -0.10 m, step 4 at -0.11 m); torso-light at -0.11 m only (a slip in step 0
#: at -0.09 m, step 11 at -0.10 m). Descents at 0.47 m, -0.01 to -0.04 m: the 0.50 m rows continued in
#: tread the same way (0.496, 0.49, 0.482, 0.474, 0.47 m; 60-150 s a rise), corners heavy, light and
#: torso-heavy (torso-light slips in step 0); -0.05 m stalls at 0.483 m (best -0.02); no climb at 0.47 m:
#: the 0.50 m rows continued in tread stall at 0.486-0.498 m (0.08-0.10 m, best -0.14 to -0.25; with the
#: swing's timing searched too, 0.08 and 0.10 m stall at 0.492 and 0.489 m). Descents at 0.60 m, -0.01 to
#: -0.04 m: the 0.56 m rows continued in tread (0.564, 0.57, 0.578, 0.586, 0.594, 0.60 m; 75-110 s a rise),
#: corners heavy and light, torso-heavy but at -0.02 m; no climb searched at 0.60 m.
EXTRA_DESIGNS.update({
    ('tzafestas-human', 5, 500):
        ((0.3064, 0.1295, 0.3722, 6.5753, 0.7478, 0.1577, 0.6864, 1.0593, 0.7811, 0.0678, 0.64, 0.7047,
          1.0302, 0.7663, 1.2773, 0.1095, 0.1281), 0.4498),
    ('tzafestas-human', 6, 500):
        ((0.2997, 0.1751, 0.3096, 7.2902, 0.6821, 0.1507, 0.6774, 1.0137, 0.7702, 0.0643, 0.6637, 0.7,
          1.0194), 0.6458),
    ('tzafestas-human', -1, 470):
        ((0.1105, 0.5084, 0.6966, 0.6593, 1.0718, 0.6166, 0.274, 0.1012, 0.0), 0.9386),
    ('tzafestas-human', -2, 470):
        ((0.1755, 0.4381, 0.6886, 0.7682, 0.9993, 0.5706, 0.3376, 0.2333, 0.0), 0.8945),
    ('tzafestas-human', -3, 470):
        ((0.218, 0.4601, 0.5963, 0.8221, 0.7596, 0.5919, 0.2726, 0.3803, 0.0), 0.8109),
    ('tzafestas-human', -4, 470):
        ((0.2186, 0.4535, 0.564, 0.8291, 0.6871, 0.5885, 0.2893, 0.4819, 0.0), 0.5581),
    ('tzafestas-human', -1, 600):
        ((0.238, 0.5082, 0.6806, 0.8877, 0.6123, 0.7731, 0.268, 0.0567, 0.0), 0.7322),
    ('tzafestas-human', -2, 600):
        ((0.0996, 0.4752, 0.773, 0.7268, 0.912, 0.6707, 0.3649, 0.2588, 0.0), 0.9999),
    ('tzafestas-human', -3, 600):
        ((0.1655, 0.4604, 0.5963, 0.7811, 0.7596, 0.6044, 0.421, 0.3521, 0.0), 1.0),
    ('tzafestas-human', -4, 600):
        ((0.24, 0.4995, 0.5877, 0.7025, 0.9084, 0.572, 0.3393, 0.3552, 0.0), 1.0),
    ('tzafestas-human', -9, 560):
        ((0.2968, 0.49, 0.558, 0.8697, 1.0297, 0.3551, 0.6748, 0.81, 0.0, 0.7375), 0.7757),
    ('tzafestas-human', -10, 560):
        ((0.2923, 0.5205, 0.5582, 0.8758, 0.9562, 0.4203, 0.893, 0.9, 0.0, 0.6477), 0.729),
    ('tzafestas-human', -11, 560):
        ((0.2893, 0.5899, 0.558, 0.8889, 0.9937, 0.3793, 0.9265, 0.98, 0.0, 0.5375), 0.6662),
})
REGION_45.update({
    ('tzafestas-human', 5, 500): ('heavy',),
    ('tzafestas-human', 6, 500): ('heavy',),
    ('tzafestas-human', -1, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -2, 600): ('heavy', 'light'),
    ('tzafestas-human', -3, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -4, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -1, 470): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -2, 470): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -3, 470): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -4, 470): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -9, 560): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -10, 560): ('heavy', 'light'),
    ('tzafestas-human', -11, 560): ('heavy', 'light', 'torso-light'),
})

#: tzafestas-human, climbs 0.10-0.12 m at tread 0.56 m (D93 (humanedge), measured 2026-12-24, CT lambda = 150
#: on the exact model, mu = 0.66): the 0.09 m row there continued in rise with the swing's timing and the
#: starting step's fall appended (17 values, as D64; search_design, 12 steps scored, 300 simulations a point,
#: the rise step 2.5 mm (to 0.10 m) or 5 mm (on) at first, adaptive: halved after a point scoring below
#: MIN_MARGIN, x1.5 after one above, given up below an eighth; benchmarks/human_treads.py --adaptive), each
#: kept where its 60-step walk is clean with margin >= MIN_MARGIN (the stored one).
#: D84 stopped at 0.0975-0.10 m with 300 fewer simulations a point and 2.5-5 mm steps; here 0.10 m came via
#: 0.0925, 0.0963, 0.0988 m, 0.11 m via 0.1025, 0.1063, 0.1091 m, 0.12 m via 0.1125, 0.1163-0.1196 m. The
#: margin binds at the trailing foot's lift-off (Chevallereau et al. 2004, eq. (20)): 2.8-3.0 mm/s at 0.10
#: and 0.11 m, 1.8 mm/s at 0.12 m (margin 0.17).
EXTRA_DESIGNS.update({
    ('tzafestas-human', 10, 560):
        ((0.2996, 0.2765, 0.1195, -4.3265, 0.5103, 0.1221, 0.6719, 0.5881, 0.7383, -0.0177, 0.622, 0.78,
          1.0173, 0.9775, 1.2923, 0.1056, 0.131), 0.2759),
    ('tzafestas-human', 11, 560):
        ((0.2955, 0.3104, 0.1632, -4.0306, 0.5046, 0.1252, 0.647, 0.6435, 0.7351, -0.0139, 0.6449, 0.7915,
          1.0226, 1.0117, 1.3404, 0.1023, 0.1243), 0.2963),
    ('tzafestas-human', 12, 560):
        ((0.2882, 0.3328, 0.1294, -6.5347, 0.5048, 0.1153, 0.6023, 0.6998, 0.7381, -0.019, 0.5714, 0.7951,
          1.0168, 1.0833, 1.3782, 0.0935, 0.1144), 0.1708),
})
# Their 45 % corners (D93, 20 stairs under SMC at Table III's bounds): 0.10 and 0.11 m heavy (light slips at
# step 4 and 8), 0.12 m light (heavy slips in step 0); torso-heavy: an inadmissible impact in step 1, then
# slips and scuffs; torso-light: the first impact inadmissible.
REGION_45.update({
    ('tzafestas-human', 10, 560): ('heavy',),
    ('tzafestas-human', 11, 560): ('heavy',),
    ('tzafestas-human', 12, 560): ('light',),
})

#: tzafestas-human, descents -0.05 ... -0.08 m at tread 0.60 m (D93 (humanedge), measured 2026-12-24, CT
#: lambda = 150 on the exact model, mu = 0.66): the -0.04 m row there continued in rise (search_design, 10
#: steps and 3 on the periodic step scored, 200 simulations a point, 5 mm apart at first, adaptive as above,
#: given up below a quarter; 20-75 s a point at load 7; below -0.10 m it stalls at -0.106 m),
#: each kept where its 60-step walk is clean with margin >= MIN_MARGIN (the stored one).
EXTRA_DESIGNS.update({
    ('tzafestas-human', -5, 600):
        ((0.2545, 0.5145, 0.6006, 0.7025, 0.9844, 0.572, 0.3393, 0.3552, 0.0), 0.9999),
    ('tzafestas-human', -6, 600):
        ((0.2638, 0.5295, 0.6201, 0.7025, 1.063, 0.572, 0.3393, 0.3558, 0.0), 0.9998),
    ('tzafestas-human', -7, 600):
        ((0.2976, 0.5295, 0.6261, 0.7033, 1.0635, 0.572, 0.3393, 0.387, 0.0), 0.9881),
    ('tzafestas-human', -8, 600):
        ((0.3276, 0.5295, 0.6276, 0.708, 1.0635, 0.572, 0.3393, 0.4183, 0.0), 0.9318),
    # -0.09 m and below: the 0.56 m rows (the 0.533 m deep family, their starting push stored, D56, D84)
    # continued in tread (search_design, 10 steps and 3 on the periodic step, 150 simulations a point, 5 mm
    # apart at first: 0.565, 0.5725, 0.5825, 0.5925, 0.60 m), so that the 0.56-0.60 m blend is of one search
    # there. The -0.04 m row continued in rise also reached -0.09 and -0.10 m (margins 0.814, 0.448) but its
    # rows and the 0.56 m ones blend to no periodic step at 0.57-0.59 m; it stalls at -0.106 m.
    ('tzafestas-human', -9, 600):
        ((0.2968, 0.52, 0.558, 0.9322, 1.0297, 0.3676, 0.7678, 0.81, 0.0, 0.7695), 0.7953),
    ('tzafestas-human', -10, 600):
        ((0.2923, 0.5355, 0.5582, 0.9508, 0.9562, 0.4203, 1.018, 0.9, 0.0, 0.5633), 0.755),
    ('tzafestas-human', -11, 600):
        ((0.2893, 0.6161, 0.558, 0.8889, 0.9937, 0.3793, 0.979, 0.98, 0.0, 0.4708), 0.7078),
})
# Their 45 % corners (D93, 20 stairs, SMC at Table III's bounds): heavy and light at each; torso-heavy at
# -0.05 ... -0.09 m (a slip in step 4-6 at -0.10, -0.11 m); torso-light at -0.10 and -0.11 m (a slip in step
# 0-6 above).
REGION_45.update({
    ('tzafestas-human', -5, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -6, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -7, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -8, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -9, 600): ('heavy', 'light', 'torso-heavy'),
    ('tzafestas-human', -10, 600): ('heavy', 'light', 'torso-light'),
    ('tzafestas-human', -11, 600): ('heavy', 'light', 'torso-light'),
})
