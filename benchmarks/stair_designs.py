"""Recompute the in-motion stair designs (bipedlab.gaits.stair_designs.STAIR_TABLE).

    python benchmarks/stair_designs.py [--model tzafestas-small] [--tread 0.362] [--rises 0.08,0.09]
           [--score-steps 8] [--maxiter 600] [--seed-rise R] [--descend]

The descents -0.01 and -0.02 m were made with ``--descend --score-steps 10 --maxiter 200`` (1 cm
apart from level ground), -0.03 m with ``--seed-rise=-0.02 --rises=-0.03 --score-steps 10
--maxiter 150`` (the stance knee searched too, D44, since replaced); -0.04 m by a Nelder-Mead on the
graded margin from a start where the periodic step exists (docs/planner.md "Descents"). D47
(descent3): -0.03 m by ``--seed-rise=-0.04 --rises=-0.035,-0.03 --score-steps 10 --maxiter 100``
(continued from -0.04 m, so that the two interpolate); -0.05 m by a call of ``search_design`` (10 steps,
maxiter 150; no option of this script) from the -0.04 m entry with its stance knee set to 0.7 and
the yield delayed to 0.3 of the step (``yield_fraction``, the ninth descent parameter); -0.06 m
likewise, scored on 20 steps, through -0.055 m (docs/planner.md). tzafestas-human's descents:
``--model tzafestas-human --tread 0.533 --descend --score-steps 10 --maxiter 80
--rises=-0.01,-0.02,-0.03,-0.04,-0.05,-0.06`` (LEVEL_DESIGN's step time scaled dynamically), then
``--seed-rise=-0.06 --rises=-0.06,-0.07,-0.08,-0.09`` (same options) from its first -0.06 m design.
The small biped's descents at other treads: ``--tread-path 0.39,0.42 --seed-rise=-0.01`` (a
continuation in tread at the seed rise from the 0.362 m row, then in rise at the last tread).
D56 (deep): the rows of 10 values (the tenth the starting push, ``DESCENT_PUSH``) by ``--warm`` (a
design of 9 or 10 values from a scan where the periodic step exists) ``--score-steps 20 --maxiter
120``, e.g. ``--model tzafestas-human --tread 0.533 --rises=-0.09 --warm=0.2893,0.5,0.558,0.8009,
0.95,0.35,0.5169,0.84,0,0.6``; where the midpoint towards the row above did not walk, again with
``--neighbour=-0.08 --between 0.25,0.5,0.75`` (the worst score of the design and the interpolated
ones at those fractions of the way to the neighbour's row; docs/decisions.md D56).
D63 (gaps): the branch rows (``DESCENT_BRANCHES``, used only strictly inside their interval): -0.03 m
is D47's -0.03 m design above; -0.04 m by two calls of ``search_design`` (10 steps scored, maxiter 133,
170 simulations each): at -0.045 m from the -0.05 m row, then at -0.04 m from that design rounded to 4
decimals (``--seed-rise=-0.05 --rises=-0.045,-0.04 --score-steps 10 --maxiter 133`` is the same
continuation, the design passed on unrounded). Paste such a row into ``DESCENT_BRANCHES``, not
``STAIR_TABLE``.

D64 (tread30), the short treads: the 0.35 m climbs by a tread path from the 0.362 m row at 0.08 m with
STAIR_DESIGN's swing timing appended (13 values; ``search_design`` at 0.357 and 0.352 m on 8 steps, 0.35 m
on 12, then ``search_table`` at 0.35 m); the 0.30 m climbs by ``--climb-treads`` (``continue_climb``:
Nelder-Mead on ``climb_score``, 20 steps scored) from the 0.35 m row at 0.12 m, e.g. ``--seed-rise 0.12
--warm <17 values> --climb-treads 0.3289,0.3277,...,0.30 --rises 0.12,0.115,... --score-steps 20
--maxiter 500`` (docs/planner.md "Shorter treads" gives the path taken).

D70 (lowhuman), the human's climbs below 0.12 m: ``--model tzafestas-human --tread 0.533 --seed-rise 0.12
--rises 0.115,0.11,...,0.01 --score-steps 12`` (to 0.03 m, rows that do not interpolate), then each row again
top down on the worst of its own margin and its midpoint's towards the row above (``--climb-neighbour 0.12
--rises 0.11,0.10,...,0.05 --between 0.5 --score-steps 12``; ``--climb-neighbour 0.05 --rises 0.04,0.03
--score-steps 20``); 0.02 m by ``search_design`` from the 0.03 m row via 0.025 and 0.0225 m; 0.01 m via
0.0175 m, then ``--climb-treads "" --seed-rise 0.0175 --warm <13 values> --rises 0.0175,0.016,0.015
--score-steps 20 --maxiter 400`` and ``--graded`` 1 mm apart from 0.015 m (docs/decisions.md D70).

D72 (treadgrid), rows for the treads between: ``--rows-from 0.42 --tread-path 0.40 --rises=-0.01,...,-0.06
--score-steps 10 --maxiter 100`` (each rise's row at 0.42 m continued in tread through the path by
``search_design``, each kept where its 60-step walk is clean: the 0.40 m descents), ``--rows-from 0.35
--tread-path 0.356,0.362 --rises 0.05,...,0.11 --score-steps 12 --maxiter 150 --branch`` (printed as
``TREAD_BRANCHES`` rows: the 0.35-0.362 m climbs' 0.362 m end).

D69 (lowsmall), the low stairs at tread 0.362 m: the in-motion climbs 0.0475-0.04 m by ``--seed-rise 0.05`` 's
row with the swing's timing appended, ``--warm <13 values> --rises 0.0475,0.045,0.0425,0.04 --score-steps 12
--maxiter 600`` (search_design chained), 0.0375 m with the starting step's fall appended (17 values), then
``--score-steps 20 --maxiter 800`` 1.25 mm apart to 0.01 m (and from 0.03 m back up to 0.04 m, the table's
low-lean row); the 0.01 m row by ``--seed-rise 0.01 --warm <17 values> --climb-treads= --rises 0.01
--score-steps 60 --maxiter 250 --graded`` (continue_climb). The near-level descents by ``--warm <the -0.01 m
row, 9 values> --rises=-0.0075,-0.005,-0.0025,-0.001 --score-steps 10 --maxiter 200``; the held climbs by
``--held --warm 0.4,0.45,0.6,0.6,0.7,0.5,0.4,0,0,1.0 --rises 0.005,0.0075,0.01`` (and 0.0025, 0.001 from the
same start; a grid at 0.005 m gave it), 20 steps scored, 200 simulations a rise. Paste those into
``NEAR_LEVEL``.

D85 (smalldeep), the small biped below -0.07 m at tread 0.362 m: ``--deep --seed-rise=-0.07
--rises=-0.075 --score-steps 20 --maxiter 600`` (the -0.07 m row continued: at each rise the stance knee
first moved to keep the periodic step's stance rate, then Nelder-Mead on the walk margin graded by each
event's size, the scored walk's and 3 steps on the periodic step's, designs rounded to 4 decimals);
``--cycle-only`` scores the periodic step alone (``--warm <10 values> --seed-rise=-0.075
--rises=-0.08,-0.085,-0.09``: how deep it walks; D85 gives the starts taken and what each search reached).

D92 (crouch), the rows below -0.07 m (``DEEP_DESCENTS``): ``--crouch --warm <10 values> --rises=R``
(``--warm``
a D85 design with its push): a scan of the crouch (the starting posture's stance-knee bend), the push and the
pacing's gain, then Nelder-Mead over the 12 values (``--maxiter`` evaluations from each of the best
``--starts``) on the worst of the 20-step walk and ``--cycle-steps`` on the periodic step; a walk that makes
its stairs scores its margin with each event's size (D85's) and the swing foot's clearance of the stairs'
edges (1.5 mm asked), one that does not by how many stairs it made; ``--warm`` with 12 values skips the scan.

Continuation from 0.10 m outward (1 cm apart by default); prints each design's margin, torso lean,
simulations and time, then the table as Python to paste into stair_designs.py.
"""

import argparse
import time

from bipedlab import models
from bipedlab.gaits.stair_designs import search_table


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="tzafestas-small")
    ap.add_argument("--tread", type=float, default=0.362)
    ap.add_argument("--rises", default=None, help="comma-separated rises (m); default -0.10..0.20 by 0.005")
    ap.add_argument("--maxiter", type=int, default=600, help="simulations per search (default 600)")
    ap.add_argument("--score-steps", type=int, default=8, help="steps of the scoring walk (default 8)")
    ap.add_argument("--seed-rise", type=float, default=None,
                    help="continue from the table's design at this rise (to extend the table)")
    ap.add_argument("--descend", action="store_true",
                    help="the descents: from level ground (LEVEL_DESIGN, its step time scaled dynamically "
                         "to the model's leg) down, 1 cm apart by default")
    ap.add_argument("--tread-path", default=None,
                    help="comma-separated treads (m): continue the seed-rise design of --tread through them "
                         "(search_design at each), then search --rises at the last one")
    ap.add_argument("--warm", default=None,
                    help="comma-separated design to start from (a descent: 9 values, or 10 with its push)")
    ap.add_argument("--neighbour", type=float, default=None,
                    help="with --warm: also score the designs interpolated towards this tabulated rise's "
                         "row (--between), the worst of all")
    ap.add_argument("--between", default="0.5", help="fractions of the way to --neighbour (default 0.5)")
    ap.add_argument("--climb-treads", default=None,
                    help="comma-separated treads (m): continue the climb design --warm (10, 13 or 17 values; "
                         "or the --tread row at --seed-rise, STAIR_DESIGN's swing timing appended) through "
                         "them at --seed-rise with continue_climb, then --rises at the last (D64)")
    ap.add_argument("--graded", action="store_true",
                    help="with --climb-treads: a failed walk scored by graded_margin (how far it got)")
    ap.add_argument("--simplex-scale", type=float, default=1.0,
                    help="with --climb-treads: the simplex steps times this")
    ap.add_argument("--held", action="store_true",
                    help="with --warm (DESCENT_SEARCHED, 9 values or 10 with the push): held climbs "
                         "(held_climb_gait) through --rises, Nelder-Mead on the walk margin (D69)")
    ap.add_argument("--climb-neighbour", type=float, default=None,
                    help="climbs: re-search each of --rises (from its table row, or --warm for the first) "
                         "scoring the worst of the design and its interpolations (--between) towards the "
                         "row one step nearer this tabulated rise, the rows chained (D70 (lowhuman))")
    ap.add_argument("--rows-from", type=float, default=None,
                    help="with --tread-path and --rises: continue each rise's row at this tread through "
                         "the treads (search_design at each), rows at the last one where 60 steps are clean")
    ap.add_argument("--branch", action="store_true",
                    help="with --rows-from: print the rows as TREAD_BRANCHES' {rise in cm: (row, margin)}")
    ap.add_argument("--deep", action="store_true",
                    help="descents beyond the table (D85): continue --warm (or the row at --seed-rise) "
                         "through --rises, the stance knee kept on the periodic step's stance rate, "
                         "Nelder-Mead on the graded margin of the scored walk and the periodic step")
    ap.add_argument("--cycle-only", action="store_true", help="with --deep: score the periodic step alone")
    ap.add_argument("--crouch", action="store_true",
                    help="descents beyond the table from a crouched start (D92): --warm (10 values: scan the "
                         "crouch, the push and the pacing's gain; 12: from it) at each of --rises")
    ap.add_argument("--cycle-steps", type=int, default=20, help="with --crouch: steps on the periodic step")
    ap.add_argument("--starts", type=int, default=2, help="with --crouch: searches from the scan's best")
    a = ap.parse_args()
    if a.crouch:
        return _crouch_search(a)
    if a.deep:
        return _deep_search(a)
    if a.held:
        return _held_search(a)
    if a.climb_neighbour is not None:
        return _climb_between(a)
    if a.rows_from is not None:
        return _rows_in_tread(a)
    if a.climb_treads is not None:
        return _climb_path(a)
    if a.warm is not None:
        return _warm_search(a)
    rises = None if a.rises is None else [float(v) for v in a.rises.split(",")]
    t0 = time.perf_counter()
    seed = None
    if a.descend:
        from bipedlab.gaits.stair_designs import LEVEL_DESIGN

        leg = sum(s.length for s in models.get(a.model).legs[0])
        small = sum(s.length for s in models.get("tzafestas-small").legs[0])
        x = list(LEVEL_DESIGN)
        x[1] *= (leg / small) ** 0.5  # equal Froude number: times scale with sqrt(leg length)
        seed = (0.0, x)
        rises = rises or [round(-0.01 * k, 2) for k in range(1, 13)]
    elif a.tread_path is not None:
        if a.seed_rise is None:
            ap.error("--tread-path needs --seed-rise (the --tread row it continues from)")
        from bipedlab.gaits.stair_designs import STAIR_TABLE, _key, search_design

        x = list(STAIR_TABLE[_key(a.model, a.seed_rise, a.tread)][0])  # from --tread's row
        path = [float(v) for v in a.tread_path.split(",")]
        for d in path[:-1]:
            x, m, n, dt = search_design(models.get(a.model), a.seed_rise, d, x, steps=a.score_steps,
                                        maxiter=a.maxiter)  # fmt: skip
            print(f"tread {d:.3f} m, rise {a.seed_rise:+.3f} m: margin {m:.3f}, {n} simulations, {dt:.1f} s")
        a.tread = path[-1]
        seed = (a.seed_rise, x)
    elif a.seed_rise is not None:
        from bipedlab.gaits.stair_designs import STAIR_TABLE, _key

        seed = (a.seed_rise, STAIR_TABLE[_key(a.model, a.seed_rise, a.tread)][0])
    table = search_table(models.get(a.model), a.tread, rises=rises, maxiter=a.maxiter, steps=a.score_steps,
                         seed=seed, log=lambda s: print(s, flush=True))
    print(f"# {len(table)} designs in {time.perf_counter() - t0:.0f} s")
    print("STAIR_TABLE = {")
    for k in sorted(table, key=lambda k: k[1]):
        print(f"    {k!r}: {table[k]!r},")
    print("}")


def _rows_in_tread(a):
    """Each rise's row at --rows-from continued through --tread-path (D72 (treadgrid)), one rise at a time."""
    import numpy as np

    from bipedlab.gaits import stair_designs as SD

    if a.tread_path is None or a.rises is None:
        raise SystemExit("--rows-from needs --tread-path and --rises")
    model = models.get(a.model)
    path = [float(v) for v in a.tread_path.split(",")]
    rows = {}
    for h in [float(v) for v in a.rises.split(",")]:
        x = np.array(SD._row(SD.STAIR_TABLE[SD._key(a.model, h, a.rows_from)][0], h), float)
        for d in path:
            x, m, n, dt = SD.search_design(model, h, d, x, steps=a.score_steps, maxiter=a.maxiter)
            print(f"rise {h:+.3f} m, tread {d:.3f} m: score {m:.4f}, {n} simulations, {dt:.1f} s", flush=True)
            if m < SD.MIN_MARGIN:
                break
        else:
            x4 = tuple(round(float(v), 4) for v in x)
            r = SD.simulate_design(model, h, path[-1], SD._options(x4, h), steps=SD.VERIFY_STEPS)
            m60 = SD.walk_margin(r, h, path[-1], SD.VERIFY_STEPS)
            print(f"    {SD.VERIFY_STEPS} steps: margin {m60:.4f}, clean {SD.clean(r, h)}")
            if SD.clean(r, h) and m60 > 0.0:
                rows[h] = (x4, round(float(m60), 4))
    for h, row in sorted(rows.items()):
        key = int(round(h * 100.0)) if a.branch else SD._key(a.model, h, path[-1])
        print(f"    {key!r}: {row!r},")


def _climb_path(a):
    """continue_climb: Nelder-Mead on climb_score through --climb-treads, then --rises (the short treads)."""
    from bipedlab.gaits import stair_designs as SD
    from bipedlab.gaits.tzafestas import STAIR_DESIGN

    if a.seed_rise is None:
        raise SystemExit("--climb-treads needs --seed-rise (the rise the tread continuation is made at)")
    if a.warm is not None:
        x = [float(v) for v in a.warm.split(",")]
    else:
        x = [*SD.STAIR_TABLE[SD._key(a.model, a.seed_rise, a.tread)][0], STAIR_DESIGN["swing_fraction"],
             *STAIR_DESIGN["descent"]]  # fmt: skip
    treads = [float(v) for v in a.climb_treads.split(",") if v]
    rises = [] if a.rises is None else [float(v) for v in a.rises.split(",")]
    table = SD.continue_climb(models.get(a.model), x, rise=a.seed_rise, treads=treads, rises=rises,
                              tread=treads[-1] if treads else a.tread, steps=a.score_steps, maxiter=a.maxiter,
                              log=lambda s: print(s, flush=True), graded=a.graded,
                              scale=a.simplex_scale)  # fmt: skip
    for k in sorted(table):
        print(f"    {k!r}: {table[k]!r},")


def _warm_search(a):
    """One design per rise from --warm (Nelder-Mead on the table's score), verified on 60 steps."""
    import numpy as np
    from scipy.optimize import minimize

    from bipedlab.gaits import stair_designs as SD

    model = models.get(a.model)
    x0 = np.array([float(v) for v in a.warm.split(",")])
    for rise in [float(v) for v in a.rises.split(",")]:
        if a.neighbour is None:
            x, m, n, dt = SD.search_design(model, rise, a.tread, x0, steps=a.score_steps, maxiter=a.maxiter)
        else:
            t0 = time.perf_counter()
            xn = SD._with_push(a.model, a.neighbour, a.tread,
                               SD.STAIR_TABLE[SD._key(a.model, a.neighbour, a.tread)][0])
            fracs = [float(v) for v in a.between.split(",")]
            best = {"s": -np.inf, "x": x0}

            def f(x, xn=xn, fracs=fracs, rise=rise, best=best):
                s = SD._score(model, rise, a.tread, x, a.score_steps)[0]
                for fr in fracs if s > -5.0 else ():
                    y = (1 - fr) * x + fr * (xn if len(x) == len(xn) else xn[:len(x)])
                    h = rise + fr * (a.neighbour - rise)
                    s = min(s, SD._score(model, h, a.tread, y, a.score_steps)[0])
                if s > best["s"]:
                    best.update(s=s, x=np.array(x))
                return -s

            steps_ = np.array(SD._DESCENT_STEPS[:len(x0)])
            simplex = np.array([x0] + [x0 + np.eye(len(x0))[i] * steps_[i] for i in range(len(x0))])
            res = minimize(f, x0, method="Nelder-Mead",
                           options=dict(initial_simplex=simplex, maxfev=a.maxiter, xatol=1e-3, fatol=1e-3))
            x, m, n, dt = best["x"], best["s"], res.nfev, time.perf_counter() - t0
        x4 = tuple(round(float(v), 4) for v in x)
        r = SD.simulate_design(model, rise, a.tread, SD._options(x4, rise), steps=SD.VERIFY_STEPS)
        m60 = SD.walk_margin(r, rise, a.tread, SD.VERIFY_STEPS)
        print(f"rise {rise:+.3f} m: score {m:.3f}, {n} evaluations, {dt:.0f} s; {SD.VERIFY_STEPS} steps: "
              f"margin {m60:.4f}, clean {SD.clean(r, rise)}")
        print(f"    {SD._key(a.model, rise, a.tread)!r}: ({x4!r}, {round(float(m60), 4)}),")
        x0 = np.array(x4)


def _climb_between(a):
    """Climb rows that interpolate: each of --rises (in the order given) searched by Nelder-Mead on the worst
    of the table's score (``_score``, --score-steps) at its rise and at the designs interpolated towards its
    neighbour (--climb-neighbour's row for the first, then the row found before it) at --between; verified
    on 60 steps (margin >= MIN_MARGIN, clean) and at the interpolated rises on 20 (clean, margin > 0)."""
    import numpy as np
    from scipy.optimize import minimize

    from bipedlab.gaits import stair_designs as SD

    model = models.get(a.model)
    fracs = [float(v) for v in a.between.split(",")]
    h_n = a.climb_neighbour
    x_n = np.array(SD.STAIR_TABLE[SD._key(a.model, h_n, a.tread)][0], float)
    for j, rise in enumerate(float(v) for v in a.rises.split(",")):
        t0 = time.perf_counter()
        if j == 0 and a.warm is not None:
            x0 = np.array([float(v) for v in a.warm.split(",")])
        else:
            x0 = np.array(SD.STAIR_TABLE[SD._key(a.model, rise, a.tread)][0], float)
        best = {"s": -np.inf, "x": x0}

        def f(x, x_n=x_n, h_n=h_n, rise=rise, best=best):
            # the raw margins, capped (_score's lean penalty, applied to positive margins only, would make
            # a barrier at 0 that a worst-of search starting below it does not cross)
            s = min(SD._score(model, rise, a.tread, x, a.score_steps)[1], SD._ENOUGH)
            for fr in fracs if s > -5.0 else ():  # a failed walk too (else it outscores the others)
                s = min(s, SD._score(model, rise + fr * (h_n - rise), a.tread, (1 - fr) * x + fr * x_n,
                                     a.score_steps)[1])  # fmt: skip
            if s > best["s"]:
                best.update(s=s, x=np.array(x))
            return -s

        st = a.simplex_scale * np.array(SD._STEPS[:len(x0)])
        simplex = np.array([x0] + [x0 + np.eye(len(x0))[i] * st[i] for i in range(len(x0))])
        res = minimize(f, x0, method="Nelder-Mead",
                       options=dict(initial_simplex=simplex, maxfev=a.maxiter, xatol=1e-4, fatol=1e-4))
        x4 = tuple(round(float(v), 4) for v in best["x"])
        r = SD.simulate_design(model, rise, a.tread, SD._options(x4, rise), steps=SD.VERIFY_STEPS)
        m60 = SD.walk_margin(r, rise, a.tread, SD.VERIFY_STEPS)
        mids = []
        for fr in (0.25, 0.5, 0.75):
            h = rise + fr * (h_n - rise)
            y = (1 - fr) * np.array(x4) + fr * x_n
            rm = SD.simulate_design(model, h, a.tread, SD._options(y, h), steps=20)
            mids.append((round(h, 4), round(SD.walk_margin(rm, h, a.tread, 20), 3), SD.clean(rm, h)))
        print(f"rise {rise:+.3f} m (towards {h_n:.3f}): score {best['s']:.3f}, {res.nfev} evaluations, "
              f"{time.perf_counter() - t0:.0f} s; {SD.VERIFY_STEPS} steps: margin {m60:.4f}, clean "
              f"{SD.clean(r, rise)}; between {mids}", flush=True)  # fmt: skip
        print(f"    {SD._key(a.model, rise, a.tread)!r}: ({x4!r}, {round(float(m60), 4)}),", flush=True)
        if best["s"] <= 0.0:
            break
        h_n, x_n = rise, np.array(x4)


def _held_search(a):
    """Held climbs (held_climb_gait, NEAR_LEVEL's rows): Nelder-Mead on the walk margin, chained."""
    import numpy as np
    from scipy.optimize import minimize

    from bipedlab.gaits import stair_designs as SD

    model = models.get(a.model)
    x = np.array([float(v) for v in a.warm.split(",")])

    def score(h, y, steps):
        if y[0] < 0.05 or y[7] < 0.0 or y[8] < 0.0:  # a straight swing knee, a bent-back stance knee
            return -10.0
        try:
            r = SD.simulate_design(model, h, a.tread, SD._options(y, -1.0), steps=steps)
        except (ValueError, ArithmeticError):
            return -10.0
        return min(SD.walk_margin(r, h, a.tread, steps), 1.0)

    for h in [float(v) for v in a.rises.split(",")]:
        t0, best = time.perf_counter(), {"s": score(h, x, a.score_steps), "x": x.copy()}

        def f(y, h=h, best=best):
            s = score(h, y, a.score_steps)
            if s > best["s"]:
                best.update(s=s, x=np.array(y))
            return -s

        st = np.array(SD._DESCENT_STEPS[:len(x)])
        simplex = np.array([x] + [x + np.eye(len(x))[i] * st[i] for i in range(len(x))])
        opts = dict(initial_simplex=simplex, maxfev=a.maxiter, xatol=1e-3, fatol=1e-3)
        minimize(f, x, method="Nelder-Mead", options=opts)
        x = best["x"]
        x6 = tuple(round(float(v), 6) for v in x)
        r = SD.simulate_design(model, h, a.tread, SD._options(x6, -1.0), steps=SD.VERIFY_STEPS)
        m60 = SD.walk_margin(r, h, a.tread, SD.VERIFY_STEPS)
        print(f"rise {h:+.4f} m: score {best['s']:.3f}, {time.perf_counter() - t0:.0f} s; {SD.VERIFY_STEPS} "
              f"steps: margin {m60:.4f}, clean {SD.clean(r, h)}")
        print(f"    {h!r}: ({x6!r}, {round(float(m60), 4)}),")
        if best["s"] < SD.MIN_MARGIN:
            break


def _deep_score(model, rise, tread, x, steps, sim=None):
    """:func:`~bipedlab.gaits.stair_designs.walk_margin` with its event penalty graded by each event's size
    (a scuff by its depth per 5 mm, a slip or lift-off by its force per tenth of the weight), so that a
    search sees a 1 mm scuff become a 0.5 mm one (the table's score counts 0.1 an event: a plateau); a walk
    cut short, or a design without a periodic step, scores below -5."""
    import numpy as np

    from bipedlab.gaits import stair_designs as SD

    x = np.round(np.asarray(x, float), 4)  # the table's rounding: the optimum is a row
    if x[0] < SD._MIN_SWING_KNEE or x[7] < 0.0 or x[8] < 0.0:
        return -30.0
    try:
        r = (sim or SD.simulate_design)(model, rise, tread, SD._options(x, rise), steps=steps)
    except (ValueError, ArithmeticError):
        return -30.0
    m = SD.walk_margin(r, rise, tread, steps)
    off = any(abs(i.step_height - rise) > 1e-6 for i in r.impacts)
    if len(r.impacts) < steps or not r.status.success or off:
        return m - 5.0
    events = [e for k in SD._VIOLATIONS for e in r.events_of(k)]
    if not events:
        return min(m, 1.0)
    w = 0.1 * r.total_mass * r.gravity
    pen = 0.0
    for e in events:
        if e.kind.name in ("SCUFF", "PENETRATION"):
            pen += 0.02 + 0.05 * abs(e.value) / SD.NOSE_CLEARANCE
        elif e.kind.name in ("SLIP", "LIFTOFF"):
            pen += 0.02 + 0.05 * min(abs(e.value) / w, 20.0)
        else:
            pen += 0.3
    return min(m + 0.1 * len(events), 0.0) - pen


def _deep_search(a):
    """The descents beyond the table (D85 (smalldeep)), one rise at a time from the design before."""
    import numpy as np

    from bipedlab.gaits import stair_designs as SD
    from bipedlab.gaits.tzafestas import _cycle, _descent_posture

    model = models.get(a.model)
    h0 = a.seed_rise
    if h0 is None:  # the predictor keeps the stance rate of the design at the rise it was made for
        raise SystemExit("--deep needs --seed-rise: the rise of --warm's design (or of the table's row)")
    x = (np.array([float(v) for v in a.warm.split(",")]) if a.warm is not None
         else SD._with_push(a.model, h0, a.tread, SD.STAIR_TABLE[SD._key(a.model, h0, a.tread)][0]))

    def omega(h, y):
        o = SD._options(y, h)
        try:
            qh, qk = _descent_posture(model, h, a.tread, o["swing_knee"], o["stance_knee"])
            return _cycle(model, o["step_time"], qh, qk, o["swing_fraction"], o["knee_fraction"],
                          o["knee_lift"], o["lift_fraction"], h, o["stance_knee"], o["yield_fraction"],
                          1.0).omega  # fmt: skip
        except (ValueError, ArithmeticError):
            return None

    def score(h, y):
        s = _deep_score(model, h, a.tread, y, 3, SD.simulate_cycle)
        if not a.cycle_only and s > -5.0:
            s = min(s, _deep_score(model, h, a.tread, y, a.score_steps))
        return s

    w0 = omega(h0, x)
    for h in [float(v) for v in a.rises.split(",")]:
        t0 = time.perf_counter()
        # The periodic step exists in a band of stance knee ~0.1 rad wide that moves ~0.008 rad per mm of
        # rise: the predictor keeps the stance rate (omega) of the design before.
        cands = []
        for k in np.arange(x[7] - 0.05, x[7] + 0.2, 0.01):
            y = x.copy()
            y[7] = k
            w = omega(h, y)
            if w is not None:
                cands.append((abs(w - w0), y))
        if not cands:
            print(f"rise {h:+.4f} m: no periodic step within 0.2 rad of stance knee {x[7]:.3f}")
            break
        y0 = min(cands, key=lambda c: c[0])[1]
        best = _maximised(lambda y, h=h: score(h, y), y0, SD._DESCENT_STEPS[:len(y0)], a.maxiter, 1e-4)
        x4 = np.round(best["x"], 4)
        cyc = SD.simulate_cycle(model, h, a.tread, SD._options(x4, h))
        fn, ft = cyc.reaction[:, 1], cyc.reaction[:, 0]
        ok = np.isfinite(fn) & (fn > 0.0)
        m_cyc, ratio = SD.walk_margin(cyc, h, a.tread, SD.CYCLE_STEPS), np.max(np.abs(ft[ok]) / fn[ok])
        print(f"rise {h:+.4f} m: score {best['s']:.3f}, {time.perf_counter() - t0:.0f} s; periodic step: "
              f"margin {m_cyc:.3f}, |F_t|/F_n {ratio:.3f}, F_n min {fn[ok].min():.1f} N", flush=True)
        if not a.cycle_only:
            r = SD.simulate_design(model, h, a.tread, SD._options(x4, h), steps=SD.VERIFY_STEPS)
            m60 = SD.walk_margin(r, h, a.tread, SD.VERIFY_STEPS)
            print(f"    {SD.VERIFY_STEPS} steps: margin {m60:.4f}, clean {SD.clean(r, h)}")
        print(f"    {tuple(float(v) for v in x4)!r}", flush=True)
        if best["s"] <= 0.0 and a.cycle_only:
            break
        x, h0, w0 = x4, h, omega(h, x4)


def _maximised(score, y0, steps, maxfev, tol):
    """Nelder-Mead maximising ``score(y)`` from ``y0``, the initial simplex ``y0`` moved by ``steps`` along
    each axis: {"s": the best score seen, "x": its design} (the best seen, not the simplex's last point)."""
    import numpy as np
    from scipy.optimize import minimize

    y0 = np.asarray(y0, float)
    best = {"s": score(y0), "x": y0}

    def f(y):
        s = score(y)
        if s > best["s"]:
            best.update(s=s, x=np.array(y))
        return -s

    st = np.asarray(steps, float)
    simplex = np.array([y0] + [y0 + np.eye(len(y0))[i] * st[i] for i in range(len(y0))])
    minimize(f, y0, method="Nelder-Mead", options=dict(initial_simplex=simplex, maxfev=maxfev, xatol=tol,
                                                        fatol=tol))  # fmt: skip
    return best


def _crouch_score(model, rise, tread, y, steps, cycle_steps=20):
    """The crouched searches' score (D92): a walk that makes its ``steps`` stairs scores
    :func:`~bipedlab.gaits.stair_designs.walk_margin` with each event's penalty graded by its size (D85's,
    :func:`_deep_score`) less 0.3, clean ones (its least distance to a stair's edge - 1.5 mm) / 5 mm; one that
    does not, -2 - 3 (stairs not made) / ``steps`` - tanh(the events' size up to the first bad stair) / 2, so
    that a search sees a walk get further; ``cycle_steps`` on the periodic step scored so first (below 0:
    that score - 5)."""
    import math

    import numpy as np

    from bipedlab.gaits import stair_designs as SD

    y = np.round(np.asarray(y, float), 4)
    if y[0] < SD._MIN_SWING_KNEE or min(y[7], y[8], y[10]) < 0.0 or y[9] <= 0.0 or y[11] <= 0.0:
        return -30.0

    def graded(r, n):
        m = SD.walk_margin(r, rise, tread, n)
        w = 0.1 * r.total_mass * r.gravity
        bad = [k for k, i in enumerate(r.impacts) if abs(i.step_height - rise) > 1e-6 or not i.admissible]
        events = [e for k in SD._VIOLATIONS for e in r.events_of(k)]

        def pen(e):
            if e.kind.name in ("SCUFF", "PENETRATION"):
                return 0.02 + 0.05 * abs(e.value) / SD.NOSE_CLEARANCE
            if e.kind.name in ("SLIP", "LIFTOFF"):
                return 0.02 + 0.05 * min(abs(e.value) / w, 20.0)
            return 0.3

        if len(r.impacts) >= n and r.status.success and not bad:
            if events:  # below every clean walk (whose edge term is above -0.3)
                return min(m + 0.1 * len(events), 0.0) - sum(map(pen, events)) - 0.3
            edge = SD.corner_clearance(r, (rise,) * (n + 3), tread)
            return min(m, 1.0, (edge - 0.0015) / 0.005)
        first = min(bad + [len(r.impacts)])
        return -2.0 - 3.0 * (n - first) / n - 0.5 * math.tanh(sum(pen(e) for e in events if e.step <= first))

    o = SD._options(y, rise)
    try:
        s = graded(SD.simulate_cycle(model, rise, tread, o, steps=cycle_steps), cycle_steps)
        if s < 0.0:
            return s - 5.0
        return min(s, graded(SD.simulate_design(model, rise, tread, o, steps=steps), steps))
    except (ValueError, ArithmeticError):
        return -30.0


def _crouch_search(a):
    """Crouched starts below the table (D92 (crouch)): at each of ``--rises``, from ``--warm``."""
    import itertools
    import json

    import numpy as np

    from bipedlab.gaits import stair_designs as SD

    model = models.get(a.model)
    warm = np.array([float(v) for v in a.warm.split(",")])
    steps = a.score_steps if a.score_steps != 8 else 20  # the deep descents are scored on 20 (D47)
    simplex_steps = np.array([*SD._DESCENT_STEPS, 0.1, 0.2])

    def score(h, y):
        return _crouch_score(model, h, a.tread, y, steps, a.cycle_steps)

    for h in [float(v) for v in a.rises.split(",")]:
        t0 = time.perf_counter()
        if len(warm) == 12:
            starts = [warm]
        else:  # scan the start: crouch (rad), push (rad/s), the pacing's gain
            scan = []
            for c, w, g in itertools.product((0.0, 0.1, 0.15, 0.2), (0.5, 0.55, 0.6), (1.3, 1.5)):
                y = np.append(warm[:10], [c, g])
                y[9] = w
                scan.append((score(h, y), y))
            scan.sort(key=lambda e: -e[0])
            starts = [y for _, y in scan[:a.starts]]
            print(f"rise {h:+.4f} m: scan best {scan[0][0]:.3f}", flush=True)
        for y0 in starts:
            best = _maximised(lambda y, h=h: score(h, y), y0, simplex_steps[:12], a.maxiter, 1e-5)
            x4 = np.round(best["x"], 4)
            r = SD.simulate_design(model, h, a.tread, SD._options(x4, h), steps=SD.VERIFY_STEPS)
            m60 = SD.walk_margin(r, h, a.tread, SD.VERIFY_STEPS)
            print(f"rise {h:+.4f} m: score {best['s']:.4f}, {time.perf_counter() - t0:.0f} s; "
                  f"{SD.VERIFY_STEPS} steps: margin {m60:.4f}, clean {SD.clean(r, h)}", flush=True)
            print(f"    {json.dumps(x4.tolist())}", flush=True)


if __name__ == "__main__":
    main()
