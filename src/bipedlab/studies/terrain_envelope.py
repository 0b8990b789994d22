"""``terrain-envelope``: where a held-posture step of a Tzafestas biped can touch down admissibly.

For both Tzafestas bipeds, the region of (rise, tread) of uniform stairs up and down, and of
ramp slope, in which a touchdown posture exists whose impact is admissible with the planner's
margins (Chevallereau et al. 2004 eq. (20), (23), in the ground's frame; Tzafestas et al. 1996
§4.1 (iii) for the held posture, §4.3 (ii) for the vertical torso). With every output at
rest before the impact the impulse and the trailing foot's velocity are linear in the stance
rate, so this region is the posture's geometry alone: a *necessary* condition of every step
the planner (:mod:`bipedlab.planning`) designs, and the limit it names when it refuses. It is
computed at mu = 0.66 (the papers' walks), mu = 1 and mu = infinity.

Beside that region, the *walk-verified* one: the (rise, tread) of the in-motion stair designs
tabulated for each biped (:data:`bipedlab.gaits.stair_designs.STAIR_TABLE`), each walked 20
stairs under computed torque
on the exact model and under the sliding mode on Table III's four corners (e_m = e_I = 0.45,
:data:`bipedlab.gaits.stair_envelope.CORNERS`), every walk checked for admissible impacts and no
slip, lift-off, scuff or trip (:func:`walk_verified`). The rows say which corners walk at each
rise; the figure marks the designs. The same climbs with landing-point feedback
(:mod:`bipedlab.gaits.landing`: each step's fall timed from the foot's measured place on its tread)
are rows of their own (:func:`landing_rows`).
"""

from __future__ import annotations

import numpy as np

from .. import models
from ..planning import Margins, StepPlanner
from .base import StudyResult, register

PAPERS = "Tzafestas, Raibert & Tzafestas 1996 §4.3; Chevallereau, Formal'sky & Djoudi 2004 §V.C"
BIPEDS = ("tzafestas-small", "tzafestas-human")
MUS = (0.66, 1.0, None)


def _mu(mu):
    return "inf" if mu is None else f"{mu:g}"


def treads_for(model, quick):
    leg = sum(s.length for s in model.legs[0])
    base = 0.362 * leg / 0.634
    return [round(base, 3)] if quick else [round(base * f, 3) for f in (0.8, 0.9, 1.0, 1.1, 1.2)]


@register("terrain-envelope", "Stairs up/down, ramps: the admissible-touchdown region of both bipeds", PAPERS)
def envelope(quick=False, out=None, progress=None):
    res = StudyResult("terrain-envelope", "Where the Tzafestas bipeds touch down admissibly (stairs, ramps)")
    region = {}
    for name in BIPEDS:
        M = models.get(name)
        short = name.split("-")[1]
        for mu in MUS if not quick else (0.66, None):
            pl = StepPlanner(M, mu=mu)
            for d in treads_for(M, quick):
                down, up = pl.rise_limits(d)
                region[(name, _mu(mu), d)] = (down, up)
                res.add(f"max rise, {short}, mu = {_mu(mu)}, tread {d} m", None, up, "m",
                        "held touchdown, torso vertical, margins of Margins()")  # fmt: skip
                res.add(f"max descent, {short}, mu = {_mu(mu)}, tread {d} m", None, down, "m")
                if progress:
                    progress(f"{name} mu={_mu(mu)} tread={d}: [{down:.3f}, {up:.3f}]")
        pl = StepPlanner(M, mu=0.66)
        d = treads_for(M, True)[0]
        for s in (-0.10, -0.05, 0.05, 0.10):
            m, _ = pl.touchdown_margin(s * d, d, slope=s)
            res.add(f"slope {s:+.2f}: best touchdown margin, {short}, mu = 0.66", None, m, "",
                    ">= 0: an admissible held touchdown exists on the ramp")  # fmt: skip
    # The paper's case: 10 cm stairs, small biped, torso vertical (Tzafestas §4.3 (ii)).
    small = models.get("tzafestas-small")
    m, arg = StepPlanner(small, mu=0.66).touchdown_margin(0.10, 0.362)
    res.add("10 cm stairs, small, torso vertical: best touchdown margin (planner's margins)", None, m, "",
            f"at (lean, stance knee) = {arg}; >= 0: admissible with the margins")  # fmt: skip
    unit = StepPlanner(small, mu=0.66, margins=Margins(impulse=1.0, liftoff=1.0, descent=1.0))
    raw, arg = unit.touchdown_margin(0.10, 0.362)
    res.add("10 cm stairs, small, torso vertical: best raw touchdown margin", None, raw + 1.0, "",
            f"min(cone / (M L), lift-off / L, descent / L) per rad/s at {arg}; > 0: admissible")  # fmt: skip
    walked = walk_rows(res, quick, progress)
    for key, pts in walk_rows_down(res, quick, progress).items():
        walked.setdefault(key, []).extend(pts)
    landing_rows(res, quick, progress)
    ramps = slope_rows(res, quick, progress)
    res.settings.update(mus=[_mu(m) for m in MUS], margins=repr(Margins()), torso="vertical")
    res.notes.append(
        "Region = a necessary condition (impact admissibility of the held touchdown, geometry only). "
        "Walk-verified designs: 20-step climbs of the tabulated in-motion stair designs (interpolated "
        "rises between them in the full form), CT on the exact model and SMC on Table III's corners "
        "(e_m = e_I = 0.45), mu = 0.66."
    )
    if out is not None:
        _figure(region, out, res, walked)
        _slope_figure(ramps, out, res)
    return res


def verified_slopes(name, quick):
    """The grades walked: every tabulated whole percent (quick: -5 % and +5 %)."""
    from ..planning import ramps as RP

    grades = RP.tabulated(name)
    return [g for g in grades if abs(abs(g) - 0.05) < 1e-9] if quick else grades


def slope_verified(name, slope, steps=20):
    """{case label: (clean, margin)} of the planner's ramp walk at ``slope`` (its tabulated settings):
    CT on the exact model and the sliding mode on Table III's corners, ``steps`` steps."""
    from ..planning import ramps as RP

    got = RP.case_margins(models.get(name), slope, RP.ramp_settings(name, slope), steps=steps)
    return {label: (bool(c), float(m)) for label, (m, c, _) in got.items()}


def slope_rows(res, quick, progress=None):
    """Rows of the walk-verified ramps: {name: [(slope, {case: clean})]}; the limit each side."""
    from ..planning import ramps as RP

    walked = {}
    for name in BIPEDS:
        short = name.split("-")[1]
        pts = []
        for s in verified_slopes(name, quick):
            got = slope_verified(name, s)
            pts.append((s, {k: c for k, (c, _) in got.items()}))
            if progress:
                progress(f"{name} slope {s:+.2f}: {got}")
            clean = ", ".join(k for k, (c, _) in got.items() if c) or "none"
            res.add(f"ramp {100 * s:+.0f} %, {short}: worst margin (CT exact, SMC corners)", None,
                    min(m for _, m in got.values()), "", f"20 steps; clean: {clean}")  # fmt: skip
        walked[name] = pts
        ct = [s for s, ok in pts if ok["CT exact"]]
        res.add(f"walk-verified slopes, CT exact, {short}", None, _span(ct, len(pts)), "",
                "20-step ramp walks of the tabulated designs (planning.ramps), mu = 0.66")  # fmt: skip
        for corner in [c for c in pts[0][1] if c != "CT exact"] if pts else []:
            ok = [s for s, v in pts if v[corner]]
            res.add(f"walk-verified slopes, {corner} 45 %, {short}", None, _list(ok, len(pts)), "",
                    "Table III's e_m = e_I = 0.45, SMC with its bounds")  # fmt: skip
        if name in RP.RAMP_LIMITS:
            (lo, why_lo), (hi, why_hi) = RP.RAMP_LIMITS[name]
            res.add(f"slope limits (refused beyond), {short}", None, f"{lo:+.2f} to {hi:+.2f}", "",
                    f"below: {why_lo}; above: {why_hi}")  # fmt: skip
    return walked


def _slope_figure(walked, out, res):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 2.8), constrained_layout=True, sharey=True)
    for ax, name in zip(axes, BIPEDS, strict=True):
        pts = walked.get(name, [])
        labels = list(pts[0][1]) if pts else []
        for j, label in enumerate(labels):
            for s, ok in pts:
                good = ok[label]
                ax.plot([100 * s], [j], "o" if good else "x", color="tab:green" if good else "tab:red")
        ax.set_yticks(range(len(labels)), labels)
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set(xlabel="slope (%)", title=f"{name} (o: 20 clean steps, x: not)")
    fig.savefig(out / "slope_envelope.png", dpi=90)
    res.figures.append(("slope_envelope.png", "Ramp grades walked 20 steps clean by the planner's tabulated "
                        "designs: CT on the exact model, SMC on Table III's 45 % corners"))  # fmt: skip
    plt.close(fig)


#: Where between two neighbouring tabulated treads the full form walks (fractions of the way): the
#: designs there are the two treads' blended (:func:`bipedlab.gaits.stair_designs.tread_design`, D72).
BETWEEN_TREADS = (0.25, 0.5, 0.75)


def verified_treads(name, sign, quick):
    """The treads walked for rises of ``sign``: every tabulated one and, in the full form, the
    :data:`BETWEEN_TREADS` points between neighbouring ones at which a range of rises is designed
    (rounded to the millimetre; none where :data:`~bipedlab.gaits.stair_designs.TREAD_LIMITS` says no
    blend walks, or outside a :data:`~bipedlab.gaits.stair_designs.TREAD_SPANS` span)."""
    from ..gaits import stair_designs as SD

    tab = sorted({k[2] / 1000.0 for k in SD.STAIR_TABLE if k[0] == name and k[1] * sign > 0})
    if quick:
        return tab
    pairs = zip(tab[:-1], tab[1:], strict=True)
    between = {round(a + f * (b - a), 3) for a, b in pairs for f in BETWEEN_TREADS}
    return sorted(tab + [t for t in between if SD.tread_range(name, t, sign)])


def designed_rises(name, tread, sign=1):
    """The rises of ``sign`` designed at ``tread`` (ascending): the tabulated ones, or at a tread between
    two rows every whole centimetre of :func:`~bipedlab.gaits.stair_designs.tread_range` (D72)."""
    from ..gaits import stair_designs as SD

    rises = SD.tabulated(name, tread, sign)
    if rises and sign < 0:  # a uniform flight's deeper rows, from a crouched start (D92 (crouch))
        rises = sorted(SD.deep_rises(name, tread) + rises)
    got = None if rises else SD.tread_range(name, tread, sign)
    if got:
        lo, hi = (round(v * 100.0) for v in got[:2])
        rises = [cm / 100.0 for cm in range(lo, hi + 1)]
    return rises


def verified_rises(name, tread, quick):
    """The rises walked: every tabulated one and the midpoints between neighbours (quick: the middle one);
    at a tread between two rows, the whole centimetres of its blended range and their midpoints; the held
    rises within 1 cm of level ground too (D69 (lowsmall))."""
    from ..gaits import stair_designs as SD

    rises = designed_rises(name, tread)
    if quick:
        return [rises[len(rises) // 2]]
    rises = SD.near_level_rises(name, tread) + rises  # within 1 cm of level ground (D69 (lowsmall))
    mids = [round(0.5 * (a + b), 4) for a, b in zip(rises[:-1], rises[1:], strict=True)
            if b - a < 0.0101]  # not across a gap of the table (refused there)  # fmt: skip
    return [h for h in sorted(rises + mids) if _designed(name, h, tread)]  # not in a blend's hole (D72)


def walk_verified(name, rise, tread, steps=20):
    """{case label: clean} of the table's design for ``rise`` on the exact model (CT) and the corners (SMC).

    Clean (:func:`bipedlab.gaits.stair_designs.clean`): every one of ``steps`` touchdowns one stair
    up with an admissible impact, and no slip, lift-off, scuff, penetration or trip recorded.
    """
    from ..gaits import stair_designs as SD
    from ..gaits import stair_envelope as SE

    M = models.get(name)
    got = SE.case_margins(M, rise, tread, SD.stair_design(name, rise, tread), steps=steps)
    return {label: bool(c) for label, (_, c, _) in got.items()}


def _quick_treads(name, treads):
    """The quick form's tread: the model's own (0.362 m, 0.533 m for tzafestas-human) where it has climbs,
    not the shortest tabulated (the small biped's 0.35 m rows, D64 (tread30), sort first)."""
    from ..scenario import Scenario

    own = Scenario(model=name, terrain="stairs").stair_tread
    return [own] if any(abs(d - own) < 1e-9 for d in treads) else treads[:1]


def walk_rows(res, quick, progress=None):
    """Rows and points of the walk-verified region: {(name, tread): [(rise, {case: clean})]}."""
    from ..gaits import stair_designs as SD

    walked = {}
    for name in BIPEDS:
        treads = verified_treads(name, 1, quick)
        for d in _quick_treads(name, treads) if quick else treads:
            note = "20-step climbs of the tabulated designs (and midpoints)"
            if not SD.tabulated(name, d):
                note = "20-step climbs of the designs blended in tread (D72; and midpoints)"
            rises = verified_rises(name, d, quick)
            walked[(name, d)] = _walked_rows(res, name, d, rises, "up", progress, note)
    return walked


def _walked_rows(res, name, d, rises, way, progress, note):
    """Walk each rise (:func:`walk_verified`), add its CT-exact span and per-corner rows; the points."""
    short = name.split("-")[1]
    pts = []
    for h in rises:
        ok = walk_verified(name, h, d)
        pts.append((h, ok))
        if progress:
            progress(f"{name} tread {d} rise {h}: {ok}")
    ct = [h for h, ok in pts if ok["CT exact"]]
    res.add(f"walk-verified rises {way}, CT exact, {short}, tread {d} m", None, _span(ct, len(pts)), "m",
            note)
    for corner in [c for c in pts[0][1] if c != "CT exact"]:
        ok = [h for h, v in pts if v[corner]]
        res.add(f"walk-verified rises {way}, {corner} 45 %, {short}, tread {d} m", None,
                _list(ok, len(pts)), "m", "Table III's e_m = e_I = 0.45, SMC with its bounds")  # fmt: skip
    return pts


def walk_rows_down(res, quick, progress=None):
    """The descents' rows and points (:func:`walk_rows` going down): {(name, tread): [(rise, {case: clean})]}.

    The tabulated descents (held touchdown one stair down, docs/decisions.md D37, D44) and the
    midpoints between neighbours, 20 steps each, CT on the exact model and SMC on Table III's corners;
    quick: the deepest tabulated one.
    """
    from ..gaits import stair_designs as SD

    walked = {}
    for name in BIPEDS:
        for d in verified_treads(name, -1, quick):
            rises = designed_rises(name, d, -1)
            if quick:
                rises = rises[:1]
            else:
                rises = rises + SD.near_level_rises(name, d, -1)  # within 1 cm of level ground (D69)
                pairs = zip(rises[:-1], rises[1:], strict=True)
                mids = [round(0.5 * (a + b), 4) for a, b in pairs if b - a < 0.0101]
                rises = sorted(rises + [h for h in mids if _designed(name, h, d)])  # not across a gap
            kind = "tabulated" if SD.tabulated(name, d, -1) else "blended in tread (D72)"
            walked[(name, d)] = _walked_rows(res, name, d, rises, "down", progress,
                                             f"20-step descents of the {kind} held-touchdown designs "
                                             "(and midpoints)")
    return walked


def _designed(name, rise, tread):
    from ..gaits import stair_designs as SD

    try:
        SD.stair_design(name, rise, tread)
    except ValueError:
        return False
    return True


def landing_rows(res, quick, progress=None):
    """Rows of the same climbs with landing-point feedback (:mod:`bipedlab.gaits.landing`): the rises
    (tabulated, and the midpoints in the full form) on which each case climbs 20 stairs cleanly,
    CT on the exact model and SMC on Table III's corners; a rise whose feedback plan is refused
    (the closed loop does not climb 60 stairs on the nominal model) is counted, not walked."""
    from ..gaits import landing as LD
    from ..gaits import stair_designs as SD
    from ..gaits import stair_envelope as SE

    for name in BIPEDS:
        M = models.get(name)
        short = name.split("-")[1]
        treads = sorted({k[2] / 1000.0 for k in SD.STAIR_TABLE if k[0] == name and k[1] > 0})
        for d in _quick_treads(name, treads) if quick else treads:
            rises = verified_rises(name, d, quick)
            ok, refused = {label: [] for label, _, _ in SE.cases(M)}, []
            for h in rises:
                try:
                    LD.landing_gait(M, h, d)
                except ValueError:
                    refused.append(h)
                    continue
                for label, plant, smc in SE.cases(M):
                    r = LD.simulate_landing(M, h, d, plant=plant, smc=smc, steps=20)
                    if SD.clean(r, h) and len(r.impacts) >= 20:
                        ok[label].append(h)
                if progress:
                    progress(f"{name} tread {d} rise {h}, landing feedback: {[k for k in ok if h in ok[k]]}")
            note = "20-step climbs with landing feedback"
            if refused:
                note += f"; refused at {_list(refused, len(rises))}"
            for label, hs in ok.items():
                case = label if label == "CT exact" else f"{label} 45 %"
                res.add(f"landing feedback: rises up, {case}, {short}, tread {d} m", None,
                        _list(hs, len(rises)), "m", note)  # fmt: skip


def _span(rises, n):
    if not rises:
        return f"none of {n}"
    return f"{min(rises):.3g}-{max(rises):.3g} ({len(rises)} of {n})"


def _list(rises, n):
    return f"{', '.join(f'{h:.3g}' for h in rises) or 'none'} ({len(rises)} of {n})"


def walked_region(walked, name, sign):
    """The walk-verified region of ``name`` for rises of ``sign`` in (tread, rise): runs of consecutive
    walked treads, each a list of (tread, lowest, highest rise walked clean under CT on the exact model);
    a run ends at a tread where a rise of that sign was walked and none walks clean, and between two
    treads where none of that sign is designed halfway (a gap in tread, D72: 0.30-0.308 m going up). A
    tread where no rise of that sign was walked (one sampled for the other sign only) ends nothing."""
    from ..gaits import stair_designs as SD

    def designed(d):
        return bool(SD.tabulated(name, d, sign)) or SD.tread_range(name, d, sign) is not None

    runs, run = [], []
    for d in sorted({d for (n, d) in walked if n == name}):
        tried = [(h, ok) for h, ok in walked[(name, d)] if h * sign > 0]
        if not tried:
            continue
        hs = [h for h, ok in tried if ok["CT exact"]]
        if run and (not hs or not designed(round((run[-1][0] + d) / 2.0, 4))):
            runs, run = [*runs, run], []  # the region has a gap in tread here
        if hs:
            run.append((d, min(hs), max(hs)))
    return [*runs, run] if run else runs


def _figure(region, out, res, walked=None):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2), layout="constrained", sharey=False)
    for ax, name in zip(axes, BIPEDS, strict=True):
        lines = (("0.66", "-", "tab:brown"), ("1", "--", "tab:olive"), ("inf", ":", "tab:cyan"))
        for mu, style, colour in lines:
            pts = sorted((d, lo, hi) for (n, m, d), (lo, hi) in region.items() if n == name and m == mu)
            if not pts:
                continue
            d, lo, hi = (np.array(v) for v in zip(*pts, strict=True))
            label = f"held touchdown admissible, mu = {mu}"
            ax.plot(d, hi, style, marker="o", ms=3, color=colour, label=label)
            ax.plot(d, lo, style, marker="o", ms=3, color=colour)
            if mu == "0.66":  # the necessary condition's region, grey: the walked bands are drawn over it
                ax.fill_between(d, lo, hi, alpha=0.18, color="0.6", lw=0,
                                label="necessary-condition region, mu = 0.66")  # fmt: skip
        colours = ("0.45", "gold", "tab:red", "tab:purple", "k")  # by corners that walk, 0-4
        for (n, d), pts in (walked or {}).items():
            if n != name:
                continue
            for h, ok in pts:
                corners = sum(v for k, v in ok.items() if k != "CT exact")
                ax.plot([d], [h], "o" if ok["CT exact"] else "x", color=colours[corners], ms=3.5)
        for sign, colour in ((1, "tab:green"), (-1, "tab:blue")):
            way, labelled = "up" if sign > 0 else "down", False
            for run in walked_region(walked or {}, name, sign):
                # between two walked treads, only the rises both walk: the range is not linear in tread
                # (at 0.362 m every rise, just beside it only a few), so no wedge claims what was not walked
                for (d0, lo0, hi0), (d1, lo1, hi1) in zip(run[:-1], run[1:], strict=True):
                    lo, hi = max(lo0, lo1), min(hi0, hi1)
                    if hi < lo:
                        continue
                    label = None if labelled else f"walk-verified ({way}, CT exact)"
                    ax.fill_between([d0, d1], [lo, lo], [hi, hi], color=colour, alpha=0.35, lw=0, label=label)
                    labelled = True
        seen = {sum(v for k, v in ok.items() if k != "CT exact")
                for (n, _), pts in (walked or {}).items() if n == name for _, ok in pts}  # fmt: skip
        for c in sorted(seen):
            ax.plot([], [], "o", color=colours[c], ms=3.5,
                    label=f"walks 20 stairs (CT exact), SMC 45 %: {c} of 4 corners")  # fmt: skip
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set(xlabel="tread (m)", ylabel="rise (m; < 0 down)", title=f"{name}: the (rise, tread) envelope")
    # One legend under both panels (the panels share their entries), clear of the data.
    handles = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=3, fontsize=8)
    fig.savefig(out / "terrain_envelope.png", dpi=100)
    res.figures.append(("terrain_envelope.png", "Rise/tread region with an admissible held touchdown, torso "
                        "vertical (Chevallereau eq. (20), (23)); shaded: mu = 0.66; markers: tabulated "
                        "in-motion designs that walk 20 stairs"))  # fmt: skip
    plt.close(fig)
