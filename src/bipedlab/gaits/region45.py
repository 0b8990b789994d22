"""Which of Table III's 45 % corners a stair walk was verified on: the claims, looked up for one walk.

Tzafestas, Raibert & Tzafestas (1996) §4.4 (Table III) test the sliding-mode law on plants whose
masses and inertias are off by up to 45 %. bipedlab measured, for each stair design and controller,
on which of the four deterministic corners (``heavy``, ``light``, ``torso-heavy``, ``torso-light``;
:func:`bipedlab.models.perturb`) a 20-stair walk is clean, and keeps the answers as tables beside the
designs (:data:`~bipedlab.gaits.stair_envelope.REGION_45` and its neighbours, docs/planner.md "The
walk-verified envelope"). Those tables say which region each claim uses; this module reads them for
the walk a user asks for, so that a walk outside the verified region is said to be so before it runs,
together with the controller or design that does walk that corner there, where one does.
"""

from __future__ import annotations

from . import stair_envelope as SE

__all__ = ["DESIGNS", "verified_corners", "slope_corners", "corner_note"]

#: The design kinds with a 45 % claim: the timed reference under sliding mode (``smc``), the design
#: searched with the corners in its objective (``--robust-design``), the geometric path under path
#: tracking (``--controller path-tracking``), landing-point feedback (``--landing-feedback``).
DESIGNS = {
    "timed": "the timed design under sliding mode (--controller smc)",
    "robust": "the robust design (--controller smc --robust-design)",
    "path": "the geometric path under path tracking (--controller path-tracking)",
    "landing": "landing-point feedback (--controller smc --landing-feedback)",
}


def _tables(design):
    if design == "timed":
        return SE.REGION_45
    if design == "robust":
        return SE.REGION_45_ROBUST
    if design == "path":
        return SE.REGION_45_PATH
    if design == "landing":
        from .landing import REGION_45_LANDING

        return REGION_45_LANDING
    raise ValueError(f"design must be one of {', '.join(DESIGNS)}, got {design!r}")


def verified_corners(model_name: str, rise: float, tread: float, design: str = "timed"):
    """The corners on which ``design`` was verified to walk 20 stairs of ``rise`` at ``tread`` at 45 %.

    Parameters
    ----------
    model_name : str
        A catalogue biped (``"tzafestas-small"``, ``"tzafestas-human"``).
    rise, tread : float
        The uniform stair (m; a negative rise descends).
    design : str
        One of :data:`DESIGNS`.

    Returns
    -------
    tuple of str or None
        The corners measured clean (possibly empty: measured, none walks), or None where this
        (model, rise, tread) was not measured for ``design`` (the tables hold whole centimetres at the
        tabulated treads, the near-level rows and a sample of blended treads; the robust designs also the
        midpoints of :data:`~bipedlab.gaits.stair_envelope.ROBUST_INTERPOLATED`'s spans, walked on all
        four corners).
    """
    mm, cm = round(tread * 1000), round(rise * 100)
    if abs(rise - cm / 100) < 1e-9:
        found = _tables(design).get((model_name, cm, mm))
        if found is not None:
            return tuple(found)
    if design == "robust":  # an interpolated span's midpoint is where its five cases were walked (D146)
        for name, lo, hi, at in SE.ROBUST_INTERPOLATED:
            if (name, at) == (model_name, mm) and abs(tread * 1000.0 - mm) < 1e-6 \
                    and abs(rise * 100.0 - 0.5 * (lo + hi)) < 1e-7:
                return tuple(SE.CORNERS)
        return None
    if design != "timed":
        return None
    near = SE.REGION_45_NEAR.get((model_name, mm), {})
    for r, corners in near.items():
        if abs(r - rise) < 1e-9:
            return tuple(corners)
    if model_name == "tzafestas-small":  # REGION_45_TREADS samples the small biped's blended treads
        for (r, t), corners in SE.REGION_45_TREADS.items():
            if abs(r - rise) < 1e-9 and abs(t - tread) < 1e-9:
                return tuple(corners)
    return None


def slope_corners(model_name: str, slope: float):
    """The corners on which the ramp gait was verified to walk 20 steps of ``slope`` at 45 % under sliding
    mode (:data:`bipedlab.planning.ramps.RAMP_DESIGNS`, measured at whole percents), or None where ``slope``
    is not a whole percent tabulated (a grade between two is walked with their settings blended, not
    measured on the corners)."""
    from ..planning import ramps

    pct = round(100.0 * float(slope))
    if abs(100.0 * float(slope) - pct) > 1e-6 or (model_name, pct) not in ramps.RAMP_DESIGNS:
        return None
    return tuple(c for c in ramps.walks_on(model_name, slope) if c in SE.CORNERS)


def _slope_note(scenario) -> str | None:
    from ..terrain_registry import values

    slope = values(scenario).get("slope")
    if slope is None:
        return None
    where = f"{scenario.model} on a {100.0 * slope:g} % ramp"
    if scenario.controller != "smc":
        return (f"note: the ramps' 45 % claims are made for sliding mode (--controller smc), not "
                f"{scenario.controller!r} ({where})")  # fmt: skip
    corners = slope_corners(scenario.model, slope)
    if corners is None:
        return f"note: the ramp gait was not measured at 45 % for {where} (measured at whole percents)"
    if scenario.pattern in corners:
        return (f"note: inside the verified 45 % region: the ramp gait under sliding mode walks "
                f"{scenario.pattern}, {where}")  # fmt: skip
    return (f"note: outside the verified 45 % region: for {where}, the ramp gait under sliding mode walks "
            f"{', '.join(corners) if corners else 'no corner'}, not {scenario.pattern}")  # fmt: skip


def _design_of(scenario):
    """The design kind a scenario's stair walk uses, or None where no 45 % claim is made for its law."""
    opts = scenario.gait_options or {}
    if scenario.controller == "path-tracking":
        return "path"
    if scenario.controller != "smc":
        return None
    if opts.get("robust_design"):
        return "robust"
    if opts.get("landing_feedback"):
        return "landing"
    return "timed"


def corner_note(scenario) -> str | None:
    """One sentence on where a perturbed uniform stair walk stands against the 45 % claims, or None.

    None for walks the claims do not cover the question of: the exact model, terrain other than
    stairs, a staircase of several rises. Otherwise it says whether the walk's corner was verified at
    this rise, for its design, and which other designs walk that corner there.
    """
    rise = scenario.stair_height
    if scenario.uncertainty == 0.0 or scenario.terrain not in ("stairs", "slope"):
        return None
    if scenario.terrain == "stairs" and isinstance(rise, tuple):
        return None
    where = (f"{scenario.model} on {rise:g} m stairs at tread {scenario.stair_tread:g} m"
             if scenario.terrain == "stairs" else f"{scenario.model} on its ramp")
    if abs(scenario.uncertainty - 0.45) > 1e-12 or scenario.pattern not in SE.CORNERS:
        return (f"note: the 45 % claims are measured at uncertainty 0.45 on the four corners "
                f"({', '.join(SE.CORNERS)}); uncertainty {scenario.uncertainty:g} pattern "
                f"{scenario.pattern!r} is not a measured case ({where})")  # fmt: skip
    if scenario.terrain == "slope":
        return _slope_note(scenario)
    design = _design_of(scenario)
    tread = scenario.stair_tread
    others = [d for d in DESIGNS if d != design
              and scenario.pattern in (verified_corners(scenario.model, rise, tread, d) or ())]
    also = ""
    if others:
        also = f"; {scenario.pattern} is verified here with {' and '.join(DESIGNS[d] for d in others)}"
    if design is None:
        return (f"note: the 45 % claims are made for sliding mode and path tracking, not for controller "
                f"{scenario.controller!r} ({where}){also}")  # fmt: skip
    corners = verified_corners(scenario.model, rise, tread, design)
    if corners is None:
        return f"note: {DESIGNS[design]} was not measured at 45 % for {where}{also}"
    if scenario.pattern in corners:
        return f"note: inside the verified 45 % region: {DESIGNS[design]} walks {scenario.pattern}, {where}"
    return (f"note: outside the verified 45 % region: for {where}, {DESIGNS[design]} walks "
            f"{', '.join(corners) if corners else 'no corner'}, not {scenario.pattern}{also}")  # fmt: skip
