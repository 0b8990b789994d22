"""Landing-point feedback for the in-motion stair climbs: each step's reach set from where the foot stands.

Tzafestas et al. (1996, §4.3) climb a staircase "provided [the biped] has the means to measure the
height difference h each time". The in-motion stair designs (:func:`~bipedlab.gaits.tzafestas.stair_gait`,
:mod:`bipedlab.gaits.stair_designs`) run on time: the swing foot lands when it meets the tread, so
where it lands is whatever the limit cycle's stride makes it, and the stride's error accumulates
along the flight (the foot's place on the tread, u, has multiplier exactly 1 in the step-to-step map,
docs/decisions.md D33). Here the robot also measures, at each impact, the new stance foot's place
on its tread (its distance from the riser behind it: the foothold's distance), and times the
step's fall (the swing hip's and knee's ``descent`` of :func:`~bipedlab.gaits.tzafestas.stair_gait`,
during which the foot meets the tread) so that the next landing returns to the design's offset u*:

    L(s(u)) = d + g (u* - u),    so that    u' = u + L - d = u* + (1 - g)(u - u*)

on the nominal model, with L(s) the stride of one step whose fall is moved by s (a fraction of the
step time) started from the design's limit cycle, d the tread and g the gain (1: deadbeat). The
fall's timing, not the touchdown posture's target (``reach``), is the handle: one step's stride
moves 0.03 mm per mm of reach (the foot meets the tread before or after the designed posture), but
6 mm per 0.01 of the step time by which the fall is delayed (tzafestas-small, 10 cm). L(s) is
measured by simulating one step per shift on the nominal model (:func:`stride_map`); s(u) is
tabulated on a grid of offsets (:class:`~bipedlab.gaits.reference.LandingFeedback`), one step table
per offset, which the compiled evaluator blends linearly at the measured u (``reference_eval_at``,
in C and numba alike), so the loop stays compiled and the controller (computed torque, sliding
mode) is unchanged.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import _validation as check

__all__ = ["LandingDesign", "landing_gait", "stride_map", "simulate_landing", "landing_offsets",
           "scenario_landing_gait", "REGION_45_LANDING", "OFF_TARGET"]

#: The staircase's first riser (m ahead of the starting stance foot), as ``Scenario``'s stairs and
#: :func:`~bipedlab.gaits.stair_designs.simulate_design`.
START = 0.2
#: g, the fraction of the landing error corrected per step: the state carries a shift's effect into
#: the next step's stride with the opposite sign (along a walk at 10 cm the landing error's ratio
#: from stair to stair is about 1 - 1.75 g), so g = 1 overshoots (a period-two oscillation that
#: grows at 7 cm) and 0.6 is near deadbeat.
GAIN = 0.6
#: Offsets of the grid tables around u* (m, each side) and their spacing (m).
SPAN, SPACING = 0.08, 0.01
#: Shifts of the fall sampled for the stride map (fraction of the step time, each side) and their number.
SHIFT_SPAN, SHIFT_SAMPLES = 0.15, 31
#: Steps walked on the nominal model to reach the design's limit cycle before the stride map.
CYCLE_STEPS = 10


#: The 45 % region with landing feedback (Tzafestas Table III, e_m = e_I = 0.45, lengths exact; the
#: sliding mode of :func:`~bipedlab.gaits.stair_envelope.simulate_case`): at each tabulated (model,
#: rise in cm, tread in mm) where :func:`landing_gait` plans, the corners on which it climbs 20 stairs
#: cleanly (measured 2026-12-23; tests/test_landing.py rechecks it both ways, ``-m slow``). Beside
#: :data:`~bipedlab.gaits.stair_envelope.REGION_45` (the timed designs): 0.06 m heavy, 0.07 m heavy
#: and the human-sized biped's 0.13 m light are new; tzafestas-human 0.12 m and tread 0.42 m are
#: refused (the closed loop does not climb 60 stairs on the nominal model); no torso corner.
REGION_45_LANDING: dict = {
    ("tzafestas-small", 5, 362): ("light",),
    ("tzafestas-small", 6, 362): ("heavy", "light"),
    ("tzafestas-small", 7, 362): ("heavy",),
    ("tzafestas-small", 8, 362): ("heavy",),
    ("tzafestas-small", 9, 362): ("heavy", "light"),
    ("tzafestas-small", 10, 362): ("heavy", "light"),
    ("tzafestas-small", 11, 362): ("heavy",),
    ("tzafestas-human", 13, 533): ("heavy", "light"),
    ("tzafestas-human", 14, 533): ("heavy", "light"),
    ("tzafestas-human", 15, 533): ("heavy",),
    ("tzafestas-human", 16, 533): ("heavy",),
    # tzafestas-human below 0.12 m (D70 (lowhuman), measured 2026-12-24): 0.03, 0.06 and 0.11 m refused (no
    # plan climbs 60 stairs on the nominal model); no torso corner.
    ("tzafestas-human", 1, 533): ("heavy", "light"),
    ("tzafestas-human", 2, 533): ("heavy",),
    ("tzafestas-human", 4, 533): ("heavy",),
    ("tzafestas-human", 5, 533): ("heavy", "light"),
    ("tzafestas-human", 7, 533): ("heavy", "light"),
    ("tzafestas-human", 8, 533): ("heavy", "light"),
    ("tzafestas-human", 9, 533): ("heavy",),
    ("tzafestas-human", 10, 533): ("heavy",),
}
#: The :data:`REGION_45_LANDING` keys whose exact model climbs 200 stairs cleanly under CT with landing
#: feedback but does not keep the foot within 1 cm of u* from the first steady step on: the largest offset
#: error (m) from that step on (D70 (lowhuman), measured 2026-12-24). 0.08-0.10 m overshoot in the second
#: step (within 3 mm of u* from step 10 on); at 0.01 m the offset settles 2 cm off u*.
OFF_TARGET: dict = {
    ("tzafestas-human", 1, 533): 0.0199,
    ("tzafestas-human", 8, 533): 0.0132,
    ("tzafestas-human", 9, 533): 0.0164,
    ("tzafestas-human", 10, 533): 0.0200,
}


@dataclass(frozen=True)
class LandingDesign:
    """What :func:`landing_gait` built.

    Attributes
    ----------
    target : float
        u* (m from the tread's back edge): where the nominal starting step lands.
    shifts, strides : ndarray
        The stride map: one step's stride (m) at each sampled shift of the fall (fraction of the
        step time), from the limit cycle.
    offsets, grid_shifts : ndarray
        The grid tables' offsets u (m) and the shift of the fall each is designed with.
    gain : float
        g of the law above.
    first_shift : float
        The shift of the first steady step's fall (its own table, step 1): the starting step ends
        off the limit cycle, and the nominal step from there lands short or long (by 1 cm at some
        rises); this shift lands it at u* on the nominal model.
    anchor : str
        Where the grid tables start: "design" (each at its designed touchdown's post-impact state,
        as ``stair_gait``) or "cycle" (re-anchored at the closed loop's post-impact state on the
        nominal model, with the start accelerations that make the reaction static).
    nominal_margin : float
        The kept plan's ``walk_margin`` over 60 stairs on the nominal model (computed torque): the
        anchor is the candidate with the larger one.
    target_from : str
        "start" (u* where the starting step lands), "first" (where the timed design's first steady
        step lands) or "given".
    """

    target: float
    shifts: np.ndarray
    strides: np.ndarray
    offsets: np.ndarray
    grid_shifts: np.ndarray
    gain: float
    first_shift: float = 0.0
    anchor: str = "design"
    nominal_margin: float = float("nan")
    target_from: str = "given"

    @property
    def sensitivity(self) -> float:
        """dL/ds at the design (m per unit of the step time; a least-squares slope within 0.03)."""
        near = np.abs(self.shifts) <= 0.0301
        return float(np.polyfit(self.shifts[near], self.strides[near], 1)[0])


def _plan(model, rise, tread, options, shift=0.0, post_impact=None):
    """The stair gait of ``options`` with its fall (the swing hip's and knee's ``descent``) moved by
    ``shift`` (a fraction of the step time; its start kept at or after the swing's end), its steady
    step started at ``post_impact`` when given (``stair_gait``'s re-anchoring)."""
    from . import stair_designs as SD
    from .tzafestas import STAIR_DESIGN, stair_gait

    opts = {**SD.model_options(model.name), **dict(options)}
    reach = opts.pop("reach", 0.0)
    if shift:
        d0, d1 = opts.get("descent", STAIR_DESIGN["descent"])
        sw = opts.get("swing_fraction", STAIR_DESIGN["swing_fraction"])
        opts["descent"] = (max(d0 + shift, sw), d1 + shift)
    return stair_gait(model, rise, tread=tread + reach, post_impact=post_impact, **opts)


def _ct(model, reference, outputs):
    from ..control import ComputedTorque
    from . import stair_designs as SD

    return ComputedTorque(model, reference, bandwidth=SD.BANDWIDTH, outputs=outputs)


def stride_map(model, rise, tread, options, *, start=START, span=SHIFT_SPAN, samples=SHIFT_SAMPLES):
    """((u0, u1), shifts, strides): nominal landing offsets and one step's stride at each shift of the fall.

    The design (``options``, :data:`~bipedlab.gaits.stair_designs.SEARCHED` with ``reach``) is
    walked :data:`CYCLE_STEPS` stairs on the nominal model under computed torque (lambda = 150,
    mu = 0.66), which brings it to its limit cycle; from the last post-impact state one step is
    simulated with the steady table whose fall is moved by each shift (``samples`` of them within
    ``span``). u0 and u1 are where the starting step and the first steady step land. Shifts whose
    step does not land one stair up,
    or lands with a contact violation or an inadmissible impact (Chevallereau et al. 2004,
    eq. (20)), are left out.
    """
    from ..sim import simulate
    from ..sim.simulate import InitialState
    from ..terrain import Staircase
    from . import stair_designs as SD
    from .reference import StepReference

    plan = _plan(model, rise, tread, options)
    terrain = Staircase(rises=(rise,) * (CYCLE_STEPS + 3), tread=tread, start=start)
    r = simulate(model, _ct(model, plan.reference, plan.outputs), initial=(plan.theta0, plan.dtheta0),
                 terrain=terrain, steps=CYCLE_STEPS, mu=SD.MU, contact="record")  # fmt: skip
    if len(r.impacts) < CYCLE_STEPS or not SD.clean(r, rise):
        raise ValueError(f"the design at rise {rise:g} m does not climb {CYCLE_STEPS} stairs cleanly on the "
                         f"nominal model: no limit cycle to measure the stride map from")  # fmt: skip
    target = (float((r.impacts[0].foot[0] - start) % tread), float((r.impacts[1].foot[0] - start) % tread))
    last = r.impacts[-1]
    th, dth = model.relabel(last.theta, last.dtheta_plus)
    stance = CYCLE_STEPS % 2  # the stance leg after CYCLE_STEPS exchanges
    init = InitialState(np.asarray(th), np.asarray(dth), stance, tuple(last.foot))
    shifts, strides = [], []
    for shift in np.linspace(-span, span, samples):
        try:
            table = _plan(model, rise, tread, options, float(shift)).reference.tables[1]
        except ValueError:  # the fall would start before the swing ends
            continue
        ct = _ct(model, StepReference((table,)), plan.outputs)
        one = simulate(model, ct, initial=init, terrain=terrain, steps=1, mu=SD.MU, contact="record")
        if not one.impacts or not SD.clean(one, rise):
            continue
        shifts.append(float(shift))
        strides.append(float(one.impacts[0].foot[0] - last.foot[0]))
    if len(shifts) < 3:
        raise ValueError(f"the stride map at rise {rise:g} m has {len(shifts)} usable shifts of the fall")
    return target, np.array(shifts), np.array(strides)


def _monotone(shifts, strides, shift0):
    """The run of samples around ``shift0`` along which the stride is strictly monotone."""
    j = int(np.argmin(np.abs(shifts - shift0)))
    s = np.sign(strides[min(j + 1, len(strides) - 1)] - strides[max(j - 1, 0)])
    lo = hi = j
    while lo > 0 and np.sign(strides[lo] - strides[lo - 1]) == s:
        lo -= 1
    while hi < len(strides) - 1 and np.sign(strides[hi + 1] - strides[hi]) == s:
        hi += 1
    return shifts[lo : hi + 1], strides[lo : hi + 1]


def landing_gait(model, rise, tread, options=None, *, start=START, gain=GAIN, span=SPAN, spacing=SPACING,
                 target=None, anchor="auto"):
    """The stair gait of ``options`` (default: the table's design) with landing-point feedback.

    Parameters
    ----------
    model : BipedModel
        The controller's nominal model.
    rise, tread : float
        The uniform staircase (m).
    options : dict, optional
        The design (:func:`~bipedlab.gaits.stair_designs.stair_design`'s options, ``reach`` included).
    start : float
        x of the first riser (m; the staircase's edges are the map the offset is measured on).
    gain : float
        g in (0, 2): the fraction of the landing error the step's own stride corrects (:data:`GAIN`).
    span, spacing : float
        The grid of offsets (m): u* +- span, every ``spacing``, clipped to the tread.
    target : float, optional
        u* (m); default: where the nominal starting step lands or where the timed design's first
        steady step lands, whichever plan keeps the larger margin on the nominal model.
    anchor : {"auto", "design", "cycle"}
        Where the grid tables start (:class:`LandingDesign`); "auto" walks both on the nominal model
        (60 stairs, computed torque) and keeps the one with the larger margin.

    Returns
    -------
    (GaitPlan, LandingDesign)
        The plan's reference has the starting step's table, then one steady table per grid offset
        (:class:`~bipedlab.gaits.reference.LandingFeedback`).
    """
    from . import stair_designs as SD

    h = check.positive("rise", rise)
    d = check.positive("tread", tread)
    opts = SD.stair_design(model.name, h, d) if options is None else dict(options)
    if SD.held_climb(opts):  # within 1 cm of level ground (D69 (lowsmall)): no in-motion landing to correct
        raise ValueError(f"landing feedback is for the in-motion climbs: rise {h:g} m is a held touchdown "
                         f"(below 0.01 m), which lands where it is designed")  # fmt: skip
    g = check.positive("gain", gain)
    if not g < 2.0:
        raise ValueError(f"gain must be in (0, 2) (|1 - gain| < 1: a contraction), got {gain!r}")
    key = tuple(sorted((k, float(v) if not isinstance(v, tuple) else v) for k, v in opts.items()))
    if anchor not in ("auto", "design", "cycle"):
        raise ValueError(f"anchor must be 'auto', 'design' or 'cycle', got {anchor!r}")
    return _landing(model, h, d, key, check.finite("start", start), g, check.positive("span", span),
                    check.positive("spacing", spacing),
                    None if target is None else check.finite("target", target), anchor)  # fmt: skip


@lru_cache(maxsize=64)
def _landing(model, rise, tread, key, start, gain, span, spacing, target, anchor):
    from .plan import GaitPlan
    from .reference import LandingFeedback, StepReference

    options = dict(key)
    landed, shifts, strides = stride_map(model, rise, tread, options, start=start)
    ss, Ls = _monotone(shifts, strides, 0.0)
    order = np.argsort(Ls)
    plan = _plan(model, rise, tread, options)
    candidates, margins = {}, {}
    # u*: where the starting step lands, or where the timed design's first steady step does (its
    # own landing, so the first steady step needs no correction); each grid started at its designed
    # touchdown's post-impact state or re-anchored at the closed loop's: the candidate with the
    # larger margin over 60 stairs on the nominal model is kept.
    targets = (("start", landed[0]), ("first", landed[1])) if target is None else (("given", target),)
    for which, u_star in targets:
        n_lo = int(np.floor(min(span, u_star) / spacing + 1e-9))
        n_hi = int(np.floor(min(span, tread - u_star) / spacing + 1e-9))
        offsets = u_star + spacing * np.arange(-n_lo, n_hi + 1)
        want = tread + gain * (u_star - offsets)
        # Beyond the sampled strides the shift stays at the sampled end (np.interp clamps): the
        # grid's end tables then correct what they can.
        grid_s = np.interp(want, Ls[order], ss[order])
        first = _first_step_shift(model, rise, tread, options, start, u_star, ss)
        head = [plan.reference.tables[0], _plan(model, rise, tread, options, first).reference.tables[1]]
        fb = LandingFeedback(first=2, n_grid=len(offsets), u_lo=float(offsets[0]), du=spacing, edge=start,
                             tread=tread, u_nominal=float(u_star))  # fmt: skip

        def build(post_impact, head=head, fb=fb, grid_s=grid_s):
            grid = [_plan(model, rise, tread, options, float(v), post_impact).reference.tables[1]
                    for v in grid_s]  # fmt: skip
            ref = StepReference(tuple(head + grid), landing=fb)
            return GaitPlan(ref, plan.theta0, plan.dtheta0, plan.outputs, 0.0)

        built = {}
        if anchor in ("design", "auto"):
            built["design"] = build(None)
        if anchor in ("cycle", "auto"):
            # The closed loop's own post-impact state on the nominal model (after CYCLE_STEPS of the
            # design-started grid): each grid table re-anchored there starts with no tracking error.
            walk = _walk(model, rise, tread, build(None), start, CYCLE_STEPS)
            if len(walk.impacts) >= CYCLE_STEPS:
                th, dth = model.relabel(walk.impacts[-1].theta, walk.impacts[-1].dtheta_plus)
                built["cycle"] = build((np.asarray(th), np.asarray(dth)))
        for kind, p in built.items():
            key_ = (which, kind)
            candidates[key_] = (p, LandingDesign(float(u_star), shifts, strides, offsets, grid_s, gain, first,
                                                 kind, 0.0, which))  # fmt: skip
            margins[key_] = _nominal_margin(model, rise, tread, p, start)
    if not margins:
        raise ValueError(f"no landing-feedback plan at rise {rise:g} m: the closed loop does not climb "
                         f"{CYCLE_STEPS} stairs on the nominal model")  # fmt: skip
    best = max(margins, key=margins.get)
    if not margins[best] > 0.0:
        raise ValueError(f"landing feedback at rise {rise:g} m, tread {tread:g} m: no plan climbs "
                         f"{_verify_steps()} stairs cleanly on the nominal model (best walk margin "
                         f"{margins[best]:.3f}); the timed design (stair_gait) has no landing "
                         f"feedback")  # fmt: skip
    p, d = candidates[best]
    return p, dataclasses.replace(d, nominal_margin=margins[best])


def _verify_steps():
    from . import stair_designs as SD

    return SD.VERIFY_STEPS


def _walk(model, rise, tread, plan, start, steps):
    from ..sim import simulate
    from ..terrain import Staircase
    from . import stair_designs as SD

    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=start)
    return simulate(model, _ct(model, plan.reference, plan.outputs), initial=(plan.theta0, plan.dtheta0),
                    terrain=terrain, steps=steps, mu=SD.MU, contact="record")  # fmt: skip


def _nominal_margin(model, rise, tread, plan, start):
    """The plan's :func:`~bipedlab.gaits.stair_designs.walk_margin`, VERIFY_STEPS stairs, nominal model."""
    from . import stair_designs as SD

    return float(SD.walk_margin(_walk(model, rise, tread, plan, start, SD.VERIFY_STEPS), rise, tread,
                                SD.VERIFY_STEPS))  # fmt: skip


def _first_step_shift(model, rise, tread, options, start, u_star, shifts):
    """The shift of the fall that lands the first steady step (after the starting step) at u*.

    Secant on the nominal model (computed torque, two steps a trial), inside the sampled shifts.
    """
    from ..sim import simulate
    from ..terrain import Staircase
    from . import stair_designs as SD
    from .reference import StepReference

    plan = _plan(model, rise, tread, options)
    terrain = Staircase(rises=(rise,) * 4, tread=tread, start=start)
    lo, hi = float(np.min(shifts)), float(np.max(shifts))

    def err(s):
        s = min(max(s, lo), hi)
        steady = _plan(model, rise, tread, options, s).reference.tables[1]
        ct = _ct(model, StepReference((plan.reference.tables[0], steady)), plan.outputs)
        r = simulate(model, ct, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=2, mu=SD.MU,
                     contact="record")  # fmt: skip
        if len(r.impacts) < 2:
            return None
        u = (r.impacts[1].foot[0] - start) % tread
        return float(u - u_star)

    a, ea = 0.0, err(0.0)
    if ea is None:
        return 0.0
    b = a - ea / 0.6  # about 0.6 m of stride per unit of the step time (tzafestas-small)
    for _ in range(8):
        b = min(max(b, lo), hi)
        eb = err(b)
        if eb is None or abs(eb) < 1e-5 or eb == ea:
            break
        a, ea, b = b, eb, b - eb * (b - a) / (eb - ea)
    return float(min(max(b, lo), hi)) if eb is not None and abs(eb) < abs(ea) + 1e-12 else float(a)


def simulate_landing(model, rise, tread, options=None, *, plant=None, smc=False, steps=20, mu=None, gain=None,
                     start=START, contact="record", blend=None):
    """Climb ``steps`` stairs with landing feedback, designed on ``model``, simulated on ``plant``.

    As :func:`~bipedlab.gaits.stair_envelope.simulate_case` (computed torque at lambda = 150, or
    ``smc``: the sliding mode with Table III's bounds), the reference from :func:`landing_gait`.
    Returns the :class:`~bipedlab.sim.result.Result`.
    """
    from ..control import ComputedTorque, SlidingMode
    from ..sim import simulate
    from ..terrain import Staircase
    from . import stair_designs as SD

    plan, _ = landing_gait(model, rise, tread, options, start=start, gain=GAIN if gain is None else gain)
    law = SlidingMode if smc else ComputedTorque
    ctrl = law(model, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs,
               blend=plan.blend if blend is None else blend)  # fmt: skip
    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=start)
    return simulate(model if plant is None else plant, ctrl, initial=(plan.theta0, plan.dtheta0),
                    terrain=terrain, steps=steps, mu=SD.MU if mu is None else mu,
                    contact=contact)  # fmt: skip


def scenario_landing_gait(model, rises, tread, options):
    """The ``tzafestas-stairs`` gait with ``landing_feedback`` (``bipedlab walk --landing-feedback``).

    A uniform flight up only (each grid is designed for one rise); ``options`` may hold ``gain``.
    """
    rises = tuple(rises)
    opts = dict(options)
    gain = check.positive("gait_options.gain", opts.pop("gain", GAIN))
    if opts:
        raise ValueError(f"landing feedback takes no gait options but gain, got {', '.join(sorted(opts))}")
    if len(set(rises)) != 1 or not rises[0] > 0.0:
        raise ValueError(f"landing feedback is for a uniform flight of stairs up: stair_height must be one "
                         f"positive rise, got {', '.join(f'{r:g}' for r in rises)}")  # fmt: skip
    return landing_gait(model, rises[0], tread, gain=gain)[0]


def landing_offsets(result, tread, start=START) -> np.ndarray:
    """u of every impact of ``result`` (m from its tread's back edge)."""
    return np.array([(i.foot[0] - start) % tread for i in result.impacts])
