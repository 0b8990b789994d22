"""Stair designs for a biped of your own: a catalogue design continued to its parameters.

The stair tables of :mod:`bipedlab.gaits.stair_designs` hold designs searched for the two bipeds of
Tzafestas et al. (1996, Table I and its human-sized scaling). A researcher's own five-link biped
(a :class:`~bipedlab.models.BipedModel` with the same joints and other numbers) has no table, and a
catalogue design does not walk it: the small biped's 10 cm climb, on a copy whose torso is 30 %
heavier, lifts the trailing foot at its first impact (20-step margin -17.5). A search from that design
is a search from far away. This module continues the design instead (a homotopy in the model's
parameters, as the tables themselves were continued in rise and tread, docs/decisions.md D72): along
the straight line, in logarithm, from the source biped's masses, lengths, centres of mass and inertias
to the target's, each point's design searched (:func:`~bipedlab.gaits.stair_designs.search_design`,
Nelder-Mead on the walk's worst margin) from the point before. The step along the line adapts: it
halves where a point's best design falls below :data:`PATH_MARGIN` (the target's, below the table's
margin) and grows after each success, so a sensitive climb takes short steps where the design changes
fast. A climb's point that fails is searched again with its stride put back on the tread by the swing's
timing (:func:`stride_by_timing`) rather than by the reach alone, which makes the stance foot slip just
after the first impact (the friction term of the walk's margin binding at -0.000, D95 (homotopy2)); and
with the starting step's fall free too. Where the model's way stalls, the rise is reached in rise
instead, from another rise's design on the model (:func:`continue_in_rise`), and :func:`design_stairs`
mends the gaps between rows of separate searches by continuing one row to the other's rise.

A design found at the target is kept as the tables keep theirs: it must also walk
:data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS` stairs on the exact model under computed torque with
every impact admissible, no contact event and a positive worst margin. :func:`register_stair_designs`
then puts the rows into the table under the model's name, and every stair gait of bipedlab walks it:
:func:`~bipedlab.gaits.stair_designs.staircase_gait`, the interpolation between whole centimetres, the
terrain-envelope's checks. docs/planner.md, "Stairs for your own biped".
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import _validation as check
from ..models.files import _structure

__all__ = ["ContinuedDesign", "StairDesigns", "model_path", "continue_design", "design_stairs",
           "register_stair_designs", "continue_in_rise", "stride_by_timing", "binding_terms", "binding_words",
           "CATALOGUE_SOURCES"]  # fmt: skip

#: The designer's revision: raised whenever a change to this module can change what a design comes out as
#: (or whether it is refused), so that designs cached on disk (bipedlab.design_cache) are made again.
#: 1: D86/D87; 2: D95 (homotopy2), the stride corrector and the edge clearance.
REVISION = 2
#: The catalogue bipeds a design can be continued from (the ones with stair tables).
CATALOGUE_SOURCES = ("tzafestas-small", "tzafestas-human")
#: The first step along the line (a fraction of the way), the least before the continuation gives up,
#: and the growth after a success.
FIRST_STEP, LEAST_STEP, GROWTH = 0.25, 1.0 / 64.0, 1.5
#: Simulations of each point's search (Nelder-Mead, :func:`~bipedlab.gaits.stair_designs.search_design`).
MAXITER = 120
#: The margin a point on the way must reach to be stepped from (its design walks the scored steps with
#: room); only the target's design must reach the table's MIN_MARGIN (a narrow waist of the family on
#: the way is passed rather than stalled at).
PATH_MARGIN = 0.01
#: Climbs below LOW_CLIMB (m) are scored on LOW_CLIMB_STEPS steps, as the catalogue's own low rows were
#: (their start transient settles later; 8 steps let a design that trips at the tenth pass).
LOW_CLIMB, LOW_CLIMB_STEPS = 0.075, 12
#: Where the step along the way reaches LEAST_STEP and still fails, one last search of RESCUE_ITER times
#: the simulations from the last design before the continuation gives up (a stall near the end of the way
#: is often a search cut short, not a family ending).
RESCUE_ITER = 3
#: The rise step of :func:`continue_in_rise` (m): it starts at RISE_STEP, halves where a point fails,
#: grows back after a success, and gives up below LEAST_RISE_STEP.
RISE_STEP, LEAST_RISE_STEP = 0.005, 0.00125
#: A rise asked alone whose continuation in the model stalls is reached in rise from the nearest rises of
#: its sign (1 cm at a time, toward the middle of the family: MIDDLE) that continue, at most STONES of them.
MIDDLE, STONES = {1: 0.10, -1: -0.03}, 3
#: A design found at the target that does not walk VERIFY_STEPS stairs is searched once more, scored on
#: LONG_SCORE_STEPS steps (the later trip inside the score).
LONG_SCORE_STEPS = 20
#: A climb's search vector grows where a point fails (docs/decisions.md D95 (homotopy2)): a row of 10
#: values (the swing's timing frozen at :data:`~bipedlab.gaits.tzafestas.STAIR_DESIGN`'s) is searched again
#: with the swing's timing free (13 values, D64), one of 13 with the starting step's fall free too (17).
#: A 10-value design continued far from its biped stalls at a margin of -0.000: the stride is put back on
#: the tread by ``reach`` alone, and the new stance foot then slips just after the first impact (the
#: friction term of :func:`~bipedlab.gaits.stair_designs.walk_margin` binds); the fall's timing shortens
#: the stride without it. The freed search has FREED_ITER times the simulations (more dimensions).
FREED_LENGTHS, FREED_ITER = (13, 17), 3


def score_steps(rise):
    """The steps a design at ``rise`` is scored on: LOW_CLIMB_STEPS below LOW_CLIMB, else the tables' 8."""
    from . import stair_designs as SD

    return LOW_CLIMB_STEPS if 0.0 < rise < LOW_CLIMB else SD.SCORE_STEPS


@dataclass(frozen=True)
class ContinuedDesign:
    """One rise's design continued to a model: the table row and how it was found.

    ``row``: the design's parameters in the table's layout (rounded to 4 decimals, as the tables);
    ``margin``: the worst margin of its :data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS`-stair walk;
    ``path``: the fractions of the way at which a design was found (the last is 1); ``from_rise``: where
    the continuation in the model stalled and the design was continued in rise on the model itself
    instead, the rise (m) of the design it started from (None otherwise).
    """

    model: str
    source: str
    rise: float
    tread: float
    row: tuple
    margin: float
    path: tuple
    simulations: int
    cpu_seconds: float
    from_rise: float | None = None

    @property
    def key(self):
        """The table's key: (model, rise in cm, tread in mm)."""
        from .stair_designs import _key

        return _key(self.model, self.rise, self.tread)


@dataclass(frozen=True)
class StairDesigns:
    """The designs :func:`design_stairs` found (``designs``), the rises it could not continue
    (``refused``: rise -> why, naming where along the way and what failed), and the intervals between two
    rows 1 cm apart whose interpolation does not walk (``gaps``: (lower, upper) -> why; the two rows come
    from different continuations, and the table refuses a rise strictly between them)."""

    model: str
    source: str
    tread: float
    designs: tuple = ()
    refused: dict = field(default_factory=dict)
    gaps: dict = field(default_factory=dict)

    @property
    def rows(self) -> dict:
        """The found designs as table rows: {(model, cm, mm): (row, margin)}."""
        return {d.key: (d.row, d.margin) for d in self.designs}


def _source_for(model, source):
    """The source biped: the one named, or the catalogue biped whose leg length is nearest in ratio."""
    from .. import models

    if source is not None:
        src = models.get(source) if isinstance(source, str) else source
        if src.name.split("~")[0] not in CATALOGUE_SOURCES:
            raise ValueError(f"source {src.name!r} has no stair table to continue from; one of "
                             f"{', '.join(CATALOGUE_SOURCES)}")  # fmt: skip
    else:
        cands = [models.get(n) for n in CATALOGUE_SOURCES]
        src = min(cands, key=lambda m: abs(math.log(m.leg_length / model.leg_length)))
    if _structure(src) != _structure(model):
        raise ValueError(f"model {model.name!r} is not a five-link biped of the source's kind "
                         f"({src.name}: legs {_structure(src)[0]}, torso, the same joints and swing frame); "
                         f"a stair design is continued only between bipeds of one structure")  # fmt: skip
    if model.name.split("~")[0] in CATALOGUE_SOURCES:
        raise ValueError(f"model {model.name!r} is a catalogue biped: its stair table exists "
                         f"(gaits/stair_designs.py); give your own model another name")  # fmt: skip
    return src


def model_path(source, target, t):
    """The biped a fraction ``t`` of the way from ``source`` to ``target``: every segment's mass, length,
    centre of mass and inertia, and gravity, interpolated in logarithm (p = p_s^(1-t) p_t^t).

    In logarithm a scale factor is walked evenly, every parameter stays positive, and the centre of mass
    stays on its link (com/length is interpolated the same way, between two ratios of at most 1). Named
    ``<source>~toward-<target>-<t>``: the stair gaits read the source's fixed options
    (:func:`~bipedlab.gaits.stair_designs.model_options`) by the name before the ``~``.
    """
    t = float(t)

    def mix(a, b):
        return float(a ** (1.0 - t) * b**t)

    def seg(s, g):
        length = mix(s.length, g.length)
        ratio = min(mix(s.com / s.length, g.com / g.length), 1.0) if s.com > 0 and g.com > 0 else 0.0
        com = ratio * length if ratio > 0 else (1.0 - t) * s.com + t * g.com
        return dataclasses.replace(g, mass=mix(s.mass, g.mass), length=length, com=com,
                                   inertia=mix(s.inertia, g.inertia))  # fmt: skip

    legs = tuple(tuple(seg(a, b) for a, b in zip(la, lb, strict=True))
                 for la, lb in zip(source.legs, target.legs, strict=True))  # fmt: skip
    return dataclasses.replace(target, name=f"{source.name}~toward-{target.name}-{t:.4f}", legs=legs,
                               torso=seg(source.torso, target.torso),
                               gravity=mix(source.gravity, target.gravity))  # fmt: skip


def _vector(options, rise):
    """A design's options as the search's vector (the table's layout): the inverse of the table's rows."""
    from . import stair_designs as SD

    o = dict(options)
    if rise < 0.0:
        x = [o.get(k, 0.0) for k in SD.DESCENT_SEARCHED]
        return tuple(x + ([o[SD.DESCENT_PUSH]] if o.get(SD.DESCENT_PUSH) is not None else []))
    x = [o[k] for k in SD.SEARCHED]
    if "descent" in o:  # the swing's timing (rows of 13 values, D64)
        x += [o["swing_fraction"], *o["descent"]]
    if "start_descent" in o:  # and the starting step's fall (17 values)
        x += [*o["start_descent"], o["start_retract"], o["start_knee_retract"]]
    return tuple(x)


def _source_design(src, rise, tread):
    """The source's design at (rise, tread) as a vector; a descent with its starting push as its tenth
    value (the push is continued too: a row of 10 values interpolates with no lookup of the model)."""
    from . import stair_designs as SD

    opts = SD.stair_design(src.name, rise, tread)
    if rise > 0.0 and SD.held_climb(opts):
        raise ValueError(f"rise {rise:g} m is within {SD._NEAR:g} m of level ground, where {src.name}'s "
                         f"design is a held touchdown (NEAR_LEVEL): not continued")  # fmt: skip
    x = _vector(opts, rise)
    return tuple(SD._with_push(src.name, rise, tread, x)) if rise < 0.0 else x


def _freed(x, rise):
    """The climb vector ``x`` with the next group of the swing's timing free (:data:`FREED_LENGTHS`: 10 -> 13,
    13 -> 17 values, the new ones at the values a shorter row walks with, so the design is unchanged), or
    None where all are free already or ``rise`` is a descent (its rows have no such group)."""
    from . import stair_designs as SD

    longer = [n for n in FREED_LENGTHS if n > len(x)]
    if rise <= 0.0 or not longer:
        return None
    return SD._climb_row(np.asarray(x, float), longer[0])


def binding_terms(result, rise, tread, steps, mu=None) -> dict:
    """The terms of :func:`~bipedlab.gaits.stair_designs.walk_margin` one by one, each scaled as it is there:
    ``impulse`` (the impacts' cone margins, Chevallereau et al. 2004, eq. (20), / 10 N s), ``liftoff`` (the
    trailing foot's vertical velocity at each impact / 1 cm/s), ``friction`` (mu F_n - |F_t| over the
    support phases / 10 % of the weight), ``normal`` (F_n, likewise), ``stride`` (the limit cycle's stride
    within STRIDE_TOLERANCE of the tread, as a fraction), ``nose`` (going down) or ``corner`` (going up:
    the edges' clearance of :func:`climb_margin`), and ``events`` (the count of contact events the margin
    is docked 0.1 for). Which term is the least says what binds where a continuation stalls; for a walk
    that made its steps their least is :func:`climb_margin` (``walk_margin`` going down)."""
    from . import stair_designs as SD

    out = SD.margin_terms(result, rise, tread, SD.MU if mu is None else mu)
    if out is None:
        return {"steps made": 0}
    del out["steps made"]
    if rise > 0.0:
        c = SD.corner_clearance(result, (rise,) * (steps + 2), tread)
        out["corner"] = (c - CORNER_CLEARANCE) / CORNER_CLEARANCE
    return out


def _binding(model, rise, tread, x, steps):
    """The least term of the walk of design ``x`` (:func:`binding_terms`), as words for a refusal."""
    from . import stair_designs as SD

    try:
        r = SD.simulate_design(model, rise, tread, SD._options(x, rise), steps=steps)
    except ValueError as e:
        return f"no walk ({e})"
    return binding_words(r, rise, tread, steps)


def binding_words(result, rise, tread, steps) -> str:
    """What binds in a walk (:func:`binding_terms`), as words for a refusal: the least term and its value;
    before it, the contact events the margin is docked 0.1 for (kinds and first step) where there are any,
    and the steps made where the walk ends early (a margin below every term has one of these causes)."""
    from . import stair_designs as SD

    t = binding_terms(result, rise, tread, steps)
    if "steps made" in t:
        return f"no touchdown one stair of {rise:+g} m (the walk made {len(result.impacts)} impacts)"
    words = []
    made = sum(abs(i.step_height - rise) < 1e-6 for i in result.impacts)
    if made < steps or not result.status.success:
        words.append(f"the walk ends after {made} of {steps} stairs ({result.status.name.lower()})")
    n = t.pop("events", 0)
    if n:
        counted = SD._VIOLATIONS if rise < 0.0 else ("SCUFF", "PENETRATION", "TRIP")  # margin_terms' kinds
        bad = [e for e in result.events if e.kind.name in counted]
        kinds = ", ".join(dict.fromkeys(e.kind.name.lower() for e in bad)) or "contact"
        first = f", the first at step {bad[0].step + 1}" if bad else ""
        words.append(f"{n} contact event{'s' if n > 1 else ''} ({kinds}{first}; 0.1 off the margin each)")
    k = min(t, key=t.get)
    words.append(f"{k} {t[k]:.3f}" if not words else f"the least term {k} {t[k]:.3f}")
    return ", ".join(words)


#: The stride corrector (:func:`stride_by_timing`): stop within STRIDE_FIT (m) of the tread, after at most
#: TIMING_ITERS walks; the swing hip's rise ends at least TIMING_GAP (of the step time) before the fall.
STRIDE_FIT, TIMING_ITERS, TIMING_GAP = 2e-4, 6, 1e-3
#: The fall's end moves this much per unit of the corrector's parameter past the swing hip's room: the
#: stride shortens about 1.7 mm per 0.01 of ``swing_fraction`` and 8 mm per 0.01 of ``descent_end``
#: (tzafestas-small's 0.10 m climb, toward a +-20 % copy), so one unit moves the stride alike on both.
END_PER_UNIT = 0.2


def _timing(x, s):
    """The climb vector ``x`` (13 or more values) moved ``s`` along the corrector's path: ``swing_fraction``
    up by ``s`` until it meets the fall's start (less TIMING_GAP), then ``descent_end`` earlier by
    END_PER_UNIT per unit past it; ``s`` < 0 delays the swing hip's rise (a longer stride)."""
    from . import stair_designs as SD

    n = len(SD.SEARCHED)
    y = np.array(x, float)
    room = y[n + 1] - TIMING_GAP - y[n]
    y[n] += min(s, room)
    if s > room:
        y[n + 2] -= END_PER_UNIT * (s - room)
    return y


def stride_by_timing(model, rise, tread, x, steps, *, iters=TIMING_ITERS):
    """The climb design ``x`` with its limit cycle's stride put back on the tread by the swing's timing: a
    secant on :func:`_timing`'s parameter (the swing hip's rise earlier, then the fall's end earlier).

    Where a continuation stalls at a margin of -0.000, the search's own corrector (a secant on ``reach``,
    :func:`~bipedlab.gaits.stair_designs.search_design`) puts the stride on the tread by a longer reach,
    and the new stance foot slips just after the first impact: the friction term and the stride term
    of :func:`~bipedlab.gaits.stair_designs.walk_margin` trade against each other at a kink the simplex
    does not leave. The fall's timing shortens the stride with the stance foot's friction to spare
    (docs/decisions.md D64's observation, D95 (homotopy2)). ``x`` of 10 values is first given its swing's
    timing (:func:`_freed`). Returns (design, stride error in m or None where no walk made its steps,
    walks)."""
    from . import stair_designs as SD

    x = np.asarray(x, float)
    if len(x) < FREED_LENGTHS[0]:
        x = _freed(x, rise)
    walks = [0]

    def err(s):
        walks[0] += 1
        try:
            r = SD.simulate_design(model, rise, tread, SD._options(_timing(x, s), rise), steps=steps)
        except ValueError:
            return None
        imps = [i for i in r.impacts if abs(i.step_height - rise) < 1e-6][1:]
        return None if len(imps) < 3 else float(np.mean([i.step_length for i in imps[-3:]]) - tread)

    a, ea = 0.0, err(0.0)
    if ea is None or abs(ea) < STRIDE_FIT:
        return x, ea, walks[0]
    # the first step: the stride shortens about 0.17 m per unit (1.7 mm per 0.01 of swing_fraction)
    a, ea, b, eb, _ = SD.stride_secant(err, a, ea, a + ea / 0.17, iters=iters, fit=STRIDE_FIT)
    if eb is None or abs(eb) > abs(ea):
        return _timing(x, a), ea, walks[0]
    return _timing(x, b), eb, walks[0]


def _search_point(point, h, d, x, steps, maxiter, need, log):
    """One point's search from ``x``; where its best is below ``need`` and ``h`` is a climb, searched again
    from ``x`` with the stride put back on the tread by the swing's timing (:func:`stride_by_timing`,
    which frees it in a row of 10 values), and where that fails too, with the starting step's fall free
    as well (:func:`_freed`, FREED_ITER times as long); the best is kept. Returns (design, margin,
    simulations)."""

    y, m, n, _ = search_point(point, h, d, x, steps=steps, maxiter=maxiter)
    if m >= need or h <= 0.0:
        return y, m, n
    z, e, k = stride_by_timing(point, h, d, x, steps)
    y2, m2, k2, _ = search_point(point, h, d, z, steps=steps, maxiter=maxiter)
    n += k + k2
    tried = f"stride by timing ({'no walk' if e is None else f'{1000 * e:+.1f} mm'}) {m2:.3f}"
    if m2 < need and (w := _freed(z, h)) is not None:
        y3, m3, k3, _ = search_point(point, h, d, w, steps=steps, maxiter=FREED_ITER * maxiter)
        n += k3
        tried += f"; with {len(w)} free {m3:.3f}"
        if m3 > m2:
            y2, m2 = y3, m3
    if log is not None:
        log(f"{point.name}, rise {h:+.3f} m: {len(x)} values {m:.3f}; {tried}")
    return (y2, m2, n) if m2 > m else (y, m, n)


def _verified(target, h, d, x, maxiter, log, name, rescore=True):
    """The design ``x`` rounded as a table row and walked :data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS`
    stairs on ``target`` (:func:`_verify`); where that walk is not clean with a positive margin and
    ``rescore``, searched once more from itself scored on :data:`LONG_SCORE_STEPS` steps and walked again.
    Returns (row, margin, clean, the first walk's margin, the new search's score or None, simulations)."""
    from . import stair_designs as SD

    row = tuple(round(float(v), 4) for v in x)
    margin, ok = _verify(target, h, d, row)
    first, score, n = margin, None, 0
    if not (ok and margin > 0.0) and rescore:
        y, score, n, _ = search_point(target, h, d, x, steps=LONG_SCORE_STEPS, maxiter=maxiter)
        row = tuple(round(float(v), 4) for v in y)
        margin, ok = _verify(target, h, d, row)
        if log is not None:
            log(f"{name}, rise {h:+.3f} m: re-scored on {LONG_SCORE_STEPS} steps, "
                f"{SD.VERIFY_STEPS}-stair margin {first:.3f} -> {margin:.3f}")  # fmt: skip
    return row, margin, ok, first, score, n


def _verify(model, rise, tread, row):
    """The table's standard: the design walks VERIFY_STEPS stairs clean with a positive worst margin (a
    climb's by :func:`climb_margin`: every stair edge passed by :data:`CORNER_CLEARANCE` too)."""
    from . import stair_designs as SD

    r = SD.simulate_design(model, rise, tread, SD._options(row, rise), steps=SD.VERIFY_STEPS)
    return climb_margin(r, rise, tread, SD.VERIFY_STEPS), SD.clean(r, rise)


#: The least distance (m) a climb's swing foot may pass a stair's edge at: the mixed staircases'
#: :data:`~bipedlab.gaits.mixed_staircase.CORNER_CLEARANCE`, which the stair tests ask of every flight
#: (the same number, kept here so that importing bipedlab.gaits stays light; a test pins the two together).
#: :func:`~bipedlab.gaits.stair_designs.walk_margin` sees a foot that touches an edge (a trip event), not
#: one that grazes it: a +-20 % copy's 0.10 m design found by the search alone passed one 0.14 mm away
#: in its 20-stair walk (D95 (homotopy2)), the catalogue's own 0.10 m row 26 mm.
CORNER_CLEARANCE = 0.0015


def climb_margin(result, rise, tread, steps) -> float:
    """:func:`~bipedlab.gaits.stair_designs.walk_margin`, and for a climb that made its steps the least
    distance of the swing foot from a stair's edge (:func:`~bipedlab.gaits.stair_designs.corner_clearance`)
    as one more term, (clearance - CORNER_CLEARANCE) / CORNER_CLEARANCE (as the descents' nose)."""
    from . import stair_designs as SD

    m = SD.walk_margin(result, rise, tread, steps)
    if rise <= 0.0 or m <= -1.0:  # a descent's own terms; a walk that fell keeps its grading
        return m
    c = SD.corner_clearance(result, (rise,) * (steps + 2), tread)
    return min(m, (c - CORNER_CLEARANCE) / CORNER_CLEARANCE)


def search_point(model, rise, tread, warm, *, steps, maxiter):
    """:func:`~bipedlab.gaits.stair_designs.search_design` (the stride matched by a secant on ``reach``, a
    failing warm start replaced by its best coordinate neighbour, then Nelder-Mead), a climb's objective
    with the stair edges' clearance in it (:func:`climb_margin`). Returns (x, margin, evaluations, s)."""
    from . import stair_designs as SD

    margin = climb_margin if rise > 0.0 else None  # a descent: the table's own objective
    return SD.search_design(model, rise, tread, warm, steps=steps, maxiter=maxiter, margin=margin)


def continue_design(model, rise, tread, *, source=None, maxiter=MAXITER, log=None) -> ContinuedDesign:
    """Continue the source biped's stair design for (``rise``, ``tread``) to ``model``.

    Parameters
    ----------
    model : BipedModel
        Your five-link biped (Tzafestas et al. 1996's structure: point feet, knees, a torso; other
        numbers, another name).
    rise, tread : float
        The stair (m): up if ``rise`` > 0, down if < 0, at least 1 cm from level ground.
    source : str or BipedModel, optional
        The catalogue biped to continue from; default the one whose leg length is nearest.
    maxiter : int
        Simulations of each point's search.
    log : callable, optional
        Called with one line per point of the path.

    Returns
    -------
    ContinuedDesign

    Raises
    ------
    PlanRefused
        Where the continuation stalls (the step along the line halved below :data:`LEAST_STEP`, and a
        search :data:`RESCUE_ITER` times as long there fails too) or the found design, searched again on
        :data:`LONG_SCORE_STEPS` steps where it trips, does not walk
        :data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS` stairs clean, naming how far along the way it
        got and the best margin there.
    ValueError
        If the model is not of the source's structure, is a catalogue biped, or the source has no design
        at (rise, tread) (naming its range).
    """
    from ..planning.planner import PlanRefused
    from . import stair_designs as SD

    h = check.finite("stair_height", rise)
    d = check.positive("stair_tread", tread)
    if isinstance(maxiter, bool) or not isinstance(maxiter, int) or maxiter < 1:
        raise ValueError(f"maxiter must be a positive integer, got {maxiter!r}")
    src = _source_for(model, source)
    if abs(h) < SD._NEAR - 1e-9:
        raise ValueError(f"stair_height {h:g}: within {SD._NEAR:g} m of level ground the designs are held "
                         f"touchdowns (NEAR_LEVEL), which are not continued to another model")  # fmt: skip
    x = np.asarray(_source_design(src, h, d), float)
    steps_ = score_steps(h)
    t0, n = time.process_time(), 0
    t, step, path, best, best_at = 0.0, FIRST_STEP, [], -math.inf, None
    while t < 1.0 - 1e-12:
        u = min(1.0, t + step)
        point = model_path(src, model, u)
        # descents keep D86's rule (every point at the table's margin): they walk the line in 3 points
        need = SD.MIN_MARGIN if u >= 1.0 or h < 0.0 else PATH_MARGIN
        y, m, k = _search_point(point, h, d, x, steps_, maxiter, need, log)
        n += k
        if m < need and step / 2.0 < LEAST_STEP:  # the last try: a longer search, same point
            y, m, k, _ = search_point(point, h, d, x, steps=steps_, maxiter=RESCUE_ITER * maxiter)
            n += k
        if log is not None:
            log(f"{src.name} -> {model.name}, rise {h:+.3f} m: {100 * u:5.1f} % of the way, margin {m:.3f}"
                f"{'' if m >= need else f' (below {need}: step halved)'}")  # fmt: skip
        if m >= need:
            t, x, step = u, np.asarray(y, float), min(GROWTH * step, 1.0)
            path.append(round(t, 4))
            continue
        if m > best:
            best, best_at = m, (point, y)
        step /= 2.0
        if step < LEAST_STEP:
            binds = _binding(best_at[0], h, d, best_at[1], steps_)
            raise PlanRefused(f"rise {h:g} m at tread {d:g} m: {src.name}'s design continued toward "
                              f"{model.name} stalls {100 * t:.1f} % of the way (the next {200 * step:.2g} % "
                              f"finds no design with margin {need}, nor a search {RESCUE_ITER}x "
                              f"as long; best {best:.3f}, least term there: {binds}; "
                              f"{n} simulations)")  # fmt: skip
    # a climb that trips after the scored steps is scored on more (descents keep D86's rule)
    row, margin, ok, first, m, k = _verified(model_path(src, model, 1.0), h, d, x, maxiter, log, model.name,
                                             rescore=h > 0.0)  # fmt: skip
    n += k
    again = "" if m is None else f"; searched again on {LONG_SCORE_STEPS} steps: {margin:.3f}, {m:.3f} there"
    if not (ok and margin > 0.0):
        raise PlanRefused(f"rise {h:g} m at tread {d:g} m: {src.name}'s design continued to {model.name} "
                          f"does not walk {SD.VERIFY_STEPS} stairs clean (margin {first:.3f}"
                          f"{again})")  # fmt: skip
    return ContinuedDesign(model.name, src.name, h, d, row, round(float(margin), 4), tuple(path), n,
                           time.process_time() - t0)  # fmt: skip


def continue_in_rise(
    model, rise, tread, design: ContinuedDesign, *, maxiter=MAXITER, log=None
) -> ContinuedDesign:
    """Continue ``design`` (found for ``model`` at another rise of the same sign) to ``rise`` on ``model``
    itself, as the tables were continued in rise (:func:`~bipedlab.gaits.stair_designs.search_table`): the
    second route of :func:`design_stairs`, where the continuation in the model stalls. The rise step starts
    at :data:`RISE_STEP` (5 mm), halves where a point finds no design and grows back after a success.

    Raises
    ------
    PlanRefused
        Where the rise step halves below :data:`LEAST_RISE_STEP` with no design of the table's margin, or
        the design at ``rise`` does not walk :data:`~bipedlab.gaits.stair_designs.VERIFY_STEPS` stairs
        clean.
    """
    from ..planning.planner import PlanRefused
    from . import stair_designs as SD

    h = check.finite("stair_height", rise)
    if h * design.rise <= 0.0:
        raise ValueError(f"stair_height {h:g}: a climb's design is continued to climbs, a descent's to "
                         f"descents (got one from {design.rise:g} m)")  # fmt: skip
    src = _source_for(model, design.source)
    target = model_path(src, model, 1.0)
    x, t0, n = np.asarray(design.row, float), time.process_time(), 0
    r, step, sign = design.rise, RISE_STEP, 1.0 if h > design.rise else -1.0
    while abs(h - r) > 1e-9:  # the rise step adapts as the step along the way does
        u = round(r + sign * min(step, abs(h - r)), 5)
        y, m, k = _search_point(target, u, tread, x, score_steps(u), maxiter, SD.MIN_MARGIN, log)
        n += k
        if log is not None:
            log(f"{model.name}: rise {design.rise:+.3f} -> {u:+.4f} m, margin {m:.3f}")
        if m >= SD.MIN_MARGIN:
            r, x, step = u, np.asarray(y, float), min(GROWTH * step, RISE_STEP)
            continue
        step /= 2.0
        if step < LEAST_RISE_STEP - 1e-12:
            raise PlanRefused(f"rise {h:g} m at tread {tread:g} m: the {design.rise:g} m design of "
                              f"{model.name} continued in rise stalls at {r:.4f} m (the next "
                              f"{2000 * step:.2g} mm finds no design: best margin {m:.3f} of "
                              f"{SD.MIN_MARGIN})")  # fmt: skip
    row, margin, ok, first, _, k = _verified(target, h, tread, x, maxiter, log, model.name)
    n += k
    if not (ok and margin > 0.0):  # also after a search scored on more steps, once
        raise PlanRefused(f"rise {h:g} m at tread {tread:g} m: the {design.rise:g} m design of "
                          f"{model.name} continued in rise does not walk {SD.VERIFY_STEPS} stairs clean "
                          f"(margin {first:.3f}; searched again on {LONG_SCORE_STEPS} steps: "
                          f"{margin:.3f})")  # fmt: skip
    return ContinuedDesign(model.name, src.name, h, float(tread), row, round(float(margin), 4), (1.0,), n,
                           time.process_time() - t0, design.rise)  # fmt: skip


def design_stairs(model, rises, tread, *, source=None, maxiter=MAXITER, log=None) -> StairDesigns:
    """Stair designs for ``model`` at ``rises`` (whole centimetres, so that the table interpolates between
    them): each continued from the source biped's (:func:`continue_design`); where that stalls, continued in
    rise on ``model`` from the nearest rise of its sign found so far (:func:`continue_in_rise`), until no
    more is found; a rise with none of its sign found, from a stepping stone (a rise nearer the middle of
    the family continued in the model, then in rise). The midpoint between two rows 1 cm apart is walked,
    and a gap between rows of separate searches mended where one row continued to the other's rise walks
    it. Returns the designs and, for each rise left, why (:class:`StairDesigns`)."""
    from ..planning.planner import PlanRefused

    src = _source_for(model, source)
    rises = tuple(check.finite(f"rises[{k}]", r) for k, r in enumerate(rises))
    if not rises:  # an empty table was returned, as if designed
        raise ValueError("rises must hold at least one rise (m, whole centimetres), got none")
    # Checked here, not by each rise's search: tread 0 was returned as a refusal of every rise
    # ("stair_tread must be a positive finite number, got 0.0; no stepping stone ...").
    tread = check.positive("tread", tread)
    for k, r in enumerate(rises):
        if abs(r) < 0.005:
            raise ValueError(f"rises[{k}] = {r:g}: level ground is not a stair (the table's rows start 1 cm "
                             f"from it)")  # fmt: skip
        if abs(r * 100.0 - round(r * 100.0)) > 1e-6:
            raise ValueError(f"rises[{k}] = {r:g}: a table row is a whole centimetre (the table interpolates "
                             f"between rows 1 cm apart)")  # fmt: skip
    found, refused = [], {}
    for r in rises:
        try:
            found.append(continue_design(model, r, tread, source=src, maxiter=maxiter, log=log))
        except PlanRefused as e:
            refused[r] = str(e)
        except ValueError as e:  # the source has no design there: nothing to continue (its range named)
            refused[r] = f"rise {r:g} m at tread {tread:g} m: {e}"

    def nearest(r):
        return sorted((d for d in found if d.rise * r > 0), key=lambda d: abs(d.rise - r))

    progress, tried = True, set()
    while refused and progress:  # the second route, from the nearest found rise of the same sign
        progress = False
        for r in sorted(refused, key=lambda r: min([abs(r - d.rise) for d in nearest(r)] or [1.0])):
            near = nearest(r)
            if not near or (near[0].rise, r) in tried:
                continue
            tried.add((near[0].rise, r))
            try:
                found.append(continue_in_rise(model, r, tread, near[0], maxiter=maxiter, log=log))
            except PlanRefused as e:
                refused[r] = f"{refused[r]}; {e}"
                continue
            del refused[r]
            progress = True
    for r in sorted(refused, key=abs):  # the third route: a rise asked with none of its sign found
        if any(d.rise * r > 0 for d in found):
            continue
        why = _by_stepping_stone(model, r, tread, src, rises, maxiter, log)
        if isinstance(why, ContinuedDesign):
            found.append(why)
            del refused[r]
        else:
            refused[r] = f"{refused[r]}; {why}"
    found.sort(key=lambda d: d.rise)
    designs = StairDesigns(model.name, src.name, float(tread), tuple(found), refused)
    designs = dataclasses.replace(designs, gaps=_unwalked_midpoints(model, src, designs, log))
    return _mend_gaps(model, src, designs, maxiter, log)


def _by_stepping_stone(model, rise, tread, src, asked, maxiter, log):
    """``rise`` reached in rise from a rise of its sign 1 cm, 2 cm ... nearer the middle of the family
    (:data:`MIDDLE`) whose continuation in the model succeeds, at most :data:`STONES` tried: the design, or
    why not (a sentence). The stone's own design is not kept (it was not asked for)."""
    from ..planning.planner import PlanRefused

    sign = 1 if rise > 0 else -1
    toward = 1.0 if MIDDLE[sign] > rise else -1.0
    tried = []
    for k in range(1, STONES + 1):
        stone = round(rise + toward * 0.01 * k, 2)
        if (stone - MIDDLE[sign]) * toward > 1e-9 or stone in asked:
            break  # past the middle, or asked itself (and so tried already)
        try:
            d = continue_design(model, stone, tread, source=src, maxiter=maxiter, log=log)
        except (PlanRefused, ValueError) as e:
            tried.append(f"{stone:g} m ({str(e).split(': ', 1)[-1].split(' (')[0]})")
            continue
        try:
            return continue_in_rise(model, rise, tread, d, maxiter=maxiter, log=log)
        except PlanRefused as e:
            return f"from the {stone:g} m design (continued in the model): {str(e).split(': ', 1)[-1]}"
    return ("no rise nearer the middle continues to serve as a stone: " + "; ".join(tried)) if tried else (
        "no stepping stone between it and the middle of the family")


def _mend_gaps(model, src, designs, maxiter, log):
    """Each gap between two rows of separate searches, mended where one row continued in rise to the other
    rise walks the midpoint: the rows then come from one family. The row replaced is the lonelier one
    (with no other row 1 cm away) first; a replacement is kept only where it opens no gap of its own."""
    from ..planning.planner import PlanRefused

    for a, b in sorted(designs.gaps):
        by_rise = {d.rise: d for d in designs.designs}
        if a not in by_rise or b not in by_rise:
            continue

        def lonely(h, other, rows=tuple(by_rise)):
            return not any(abs(abs(x - h) - 0.01) < 1e-4 and x != other and x * h > 0 for x in rows)

        order = [(a, b), (b, a)] if lonely(b, a) or not lonely(a, b) else [(b, a), (a, b)]
        for keep, replace in order:
            try:
                new = continue_in_rise(model, replace, designs.tread, by_rise[keep], maxiter=maxiter, log=log)
            except PlanRefused:
                continue
            trial = dataclasses.replace(designs, designs=tuple(new if d.rise == replace else d
                                                               for d in designs.designs))  # fmt: skip
            gaps = _unwalked_midpoints(model, src, trial, log)
            if (a, b) not in gaps and set(gaps) <= set(designs.gaps):
                if log is not None:
                    log(f"{model.name}: the gap {a:g}-{b:g} m mended by the {keep:g} m row continued to "
                        f"{replace:g} m")
                designs = dataclasses.replace(trial, gaps=gaps)
                break
    return designs


#: Stairs walked at the midpoint between two rows 1 cm apart to accept their interpolation.
MIDPOINT_STEPS = 20


def _unwalked_midpoints(model, src, designs, log):
    """The intervals between two rows 1 cm apart whose midpoint, designed by the table's own interpolation
    (:func:`~bipedlab.gaits.stair_designs.stair_design`), does not walk :data:`MIDPOINT_STEPS` stairs clean
    on ``model``: two rows of separate searches may interpolate to a design of neither family (the
    catalogue's own case, D63 (gaps))."""
    from . import stair_designs as SD

    rises = [d.rise for d in designs.designs]
    pairs = [(a, b) for a, b in zip(rises[:-1], rises[1:], strict=True) if b - a < 0.0101 and a * b > 0.0]
    if not pairs:
        return {}
    target, gaps = model_path(src, model, 1.0), {}
    saved = {k: SD.STAIR_TABLE[k] for k in designs.rows if k in SD.STAIR_TABLE}
    SD.STAIR_TABLE.update(designs.rows)  # the lookup the walks will make, for the check's while
    try:
        for a, b in pairs:
            h = round((a + b) / 2.0, 4)
            try:
                options = SD.stair_design(model.name, h, designs.tread)
                r = SD.simulate_design(target, h, designs.tread, options, steps=MIDPOINT_STEPS)
            except ValueError as e:  # the interpolated design has no posture or no touchdown
                gaps[(a, b)] = f"the design interpolated at {h:g} m between the rows does not step ({e})"
                continue
            ok = SD.clean(r, h) and len(r.impacts) == MIDPOINT_STEPS
            if log is not None:
                log(f"{model.name}: {h:+.3f} m between the rows, {MIDPOINT_STEPS} stairs clean: {ok}")
            if not ok:
                kinds = sorted({e.kind.name.lower() for e in r.events if e.kind.name in SD._VIOLATIONS})
                gaps[(a, b)] = (f"the rows at {a:g} and {b:g} m, each found by its own search, interpolate "
                                f"at {h:g} m to a design that does not walk {MIDPOINT_STEPS} stairs clean "
                                f"({', '.join(kinds) or 'no contact event'}; {r.status.name.lower()} after "
                                f"{len(r.impacts)} steps)")
    finally:
        for k in designs.rows:
            SD.STAIR_TABLE.pop(k, None)
        SD.STAIR_TABLE.update(saved)
    return gaps


def register_stair_designs(model, designs: StairDesigns) -> None:
    """Put ``designs`` into the stair table under ``model``'s name, and give the model its source's fixed
    gait options: from then on every stair gait walks ``model`` at those rises (and between rows 1 cm
    apart), as it walks the catalogue bipeds; a rise inside one of ``designs.gaps`` is refused, naming why
    (:data:`~bipedlab.gaits.stair_designs.DESCENT_GAPS`, which holds the gaps of either sign)."""
    from . import stair_designs as SD
    from .stair_envelope import MODEL_OPTIONS

    if not isinstance(designs, StairDesigns) or designs.model != model.name:
        raise ValueError(f"designs must be design_stairs's result for model {model.name!r}, got "
                         f"{getattr(designs, 'model', designs)!r}")  # fmt: skip
    _source_for(model, designs.source)  # the same structure, not a catalogue name
    if designs.source in MODEL_OPTIONS:
        MODEL_OPTIONS[model.name] = dict(MODEL_OPTIONS[designs.source])
    SD.STAIR_TABLE.update(designs.rows)
    key = SD._key(model.name, 0.0, designs.tread)[::2]  # (model, tread in mm)
    old = [g for g in SD.DESCENT_GAPS.get(key, ()) if (g[0], g[1]) not in designs.gaps]
    # the table's listed gaps (either sign): a rise strictly inside one is refused with its reason
    SD.DESCENT_GAPS[key] = (*old, *((a, b, why) for (a, b), why in sorted(designs.gaps.items())))


def unregister_stair_designs(name: str) -> None:
    """Undo :func:`register_stair_designs` for model ``name``: its rows, its gaps (at every tread) and its
    gait options go (a model registered again under that name with other numbers, whose designs they were
    not)."""
    from . import stair_designs as SD
    from .stair_envelope import MODEL_OPTIONS

    for table in (SD.STAIR_TABLE, SD.DESCENT_GAPS):
        for key in [k for k in table if k[0] == name]:
            del table[key]
    MODEL_OPTIONS.pop(name, None)
