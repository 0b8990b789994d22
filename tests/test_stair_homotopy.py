"""Stair designs for a biped of one's own (gaits/stair_homotopy.py): a catalogue design continued along
the straight line in the model's parameters, then walked by the stair gaits like a catalogue row.

Each walk is checked on its simulated trajectory (tests/stair_checks.py), not on the design's own flags.
"""

import dataclasses
import math

import numpy as np
import pytest

from bipedlab import models
from bipedlab.control.computed_torque import ComputedTorque
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_homotopy as H
from bipedlab.planning.planner import PlanRefused
from bipedlab.sim import simulate
from bipedlab.terrain import Staircase
from stair_checks import assert_clean_descent, assert_clean_flight

SMALL = models.get("tzafestas-small")
MU = 0.66


def heavy_torso(factor=1.3, name="my-biped"):
    """The small biped with its torso ``factor`` times heavier, under another name: a user's own biped."""
    return dataclasses.replace(SMALL.perturbed(mass={"torso": factor}), name=name)


def assert_descends(r, rise, tread, steps=20):
    """Going down, the table's standard (tests/stair_checks.py): every impact admissible, no contact event,
    each foot 1 cm on its tread, the stance tread's nose cleared by 5 mm; and every stair edge by the
    deep descents' bound, DEEP_CORNER_CLEARANCE (the catalogue's own -0.05 m row passes 1.49 mm from one
    as its foot lifts off, under the 1.5 mm the mixed plans ask of other steps)."""
    assert_clean_descent(r, rise, tread, steps)
    assert SD.corner_clearance(r, (rise,) * (steps + 2), tread) > MS.DEEP_CORNER_CLEARANCE


def walk(model, rise, tread, steps=20):
    plan = SD.staircase_gait(model, (rise,), tread)
    ct = ComputedTorque(model, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs, blend=plan.blend)
    stairs = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=0.2)
    return simulate(model, ct, initial=(plan.theta0, plan.dtheta0), terrain=stairs, steps=steps, mu=MU,
                    contact="record")  # fmt: skip


def test_the_path_runs_from_the_source_to_the_target_in_logarithm():
    target = dataclasses.replace(SMALL.perturbed(mass={"torso": 1.3}, length={"shank": 1.1}, com=0.9,
                                                 inertia=1.4), name="mine", gravity=9.7)  # fmt: skip
    ends = H.model_path(SMALL, target, 0.0), H.model_path(SMALL, target, 1.0)
    for end, ref in zip(ends, (SMALL, target), strict=True):
        for a, b in zip(end.links(), ref.links(), strict=True):
            assert (a.mass, a.length, a.com, a.inertia) == pytest.approx((b.mass, b.length, b.com, b.inertia))
        assert end.gravity == pytest.approx(ref.gravity)
    mid = H.model_path(SMALL, target, 0.5)
    assert mid.torso.mass == pytest.approx(math.sqrt(SMALL.torso.mass * target.torso.mass))
    shanks = SMALL.legs[0][0].length, target.legs[0][0].length
    assert mid.legs[0][0].length == pytest.approx(math.sqrt(shanks[0] * shanks[1]))
    for t in np.linspace(0.0, 1.0, 7):
        for s in H.model_path(SMALL, target, t).links():
            assert 0.0 <= s.com <= s.length
    # named for the stair gaits' fixed options: the source's, before the '~'
    assert mid.name.split("~")[0] == "tzafestas-small"


@pytest.mark.parametrize("cm, mm", [(10, 362), (5, 362), (12, 300), (-1, 362), (-4, 362), (-7, 362),
                                    (-6, 362), (11, 350), (-9, 533)])  # fmt: skip
def test_a_design_vector_is_its_table_row(cm, mm):
    """The search's vector read back from a design's options is the table row itself (rows of 10, 13 and
    17 values up; 8, 9 and 10 down, an 8-value row taking yield_fraction 0)."""
    name = "tzafestas-human" if mm == 533 else "tzafestas-small"
    row = SD.STAIR_TABLE[(name, cm, mm)][0]
    rise = cm / 100.0
    x = H._vector(SD._options(row, rise), rise)
    assert x == pytest.approx(tuple(SD._row(row, rise)))


def test_refusals_name_the_field_and_the_value():
    with pytest.raises(ValueError, match="not a five-link biped of the source's kind"):
        H.continue_design(dataclasses.replace(models.get("yang-kneeless"), name="mine"), 0.1, 0.362)
    with pytest.raises(ValueError, match="'tzafestas-small' is a catalogue biped"):
        H.continue_design(SMALL, 0.1, 0.362)
    with pytest.raises(ValueError, match="within 0.01 m of level ground"):
        H.continue_design(heavy_torso(), 0.005, 0.362)
    with pytest.raises(ValueError, match=r"rises\[1\] = 0.055: a table row is a whole centimetre"):
        H.design_stairs(heavy_torso(), (0.05, 0.055), 0.362)
    with pytest.raises(ValueError, match=r"rises\[0\] = 0: level ground is not a stair"):
        H.design_stairs(heavy_torso(), (0.0,), 0.362)
    with pytest.raises(ValueError, match="source 'rabbit' has no stair table"):
        H.continue_design(heavy_torso(), 0.1, 0.362, source="rabbit")
    with pytest.raises(ValueError, match="maxiter must be a positive integer, got 0"):
        H.continue_design(heavy_torso(), 0.1, 0.362, maxiter=0)
    with pytest.raises(ValueError, match="rise 0.2 m is beyond tzafestas-small"):
        H.continue_design(heavy_torso(), 0.2, 0.362)
    with pytest.raises(ValueError, match="design_stairs's result for model 'my-biped'"):
        H.register_stair_designs(heavy_torso(), {("my-biped", 10, 362): ((0.0,) * 10, 0.2)})


def test_the_nearest_source_is_by_leg_length():
    longer = dataclasses.replace(models.get("tzafestas-human").perturbed(mass=0.9), name="tall")
    assert H._source_for(longer, None).name == "tzafestas-human"
    assert H._source_for(heavy_torso(), None).name == "tzafestas-small"


@pytest.mark.usefixtures("restore_registries")
def test_a_heavier_torso_climbs_by_the_continued_design():
    """The small biped's 11 cm climb does not walk a copy whose torso is 30 % heavier; continued along the
    way it does, 20 stairs clean on the simulated trajectory, through the ordinary stair gait."""
    mine, rise, tread = heavy_torso(), 0.11, 0.362
    source_row = SD.STAIR_TABLE[("tzafestas-small", 11, 362)][0]
    r0 = SD.simulate_design(mine, rise, tread, SD._options(source_row, rise), steps=20)
    assert not SD.clean(r0, rise)  # the catalogue's design alone fails it: the continuation is the work
    d = H.continue_design(mine, rise, tread)
    assert d.path[-1] == 1.0 and d.margin > 0.0 and d.key == ("my-biped", 11, 362)
    designs = H.StairDesigns("my-biped", "tzafestas-small", tread, (d,))
    H.register_stair_designs(mine, designs)
    r = walk(mine, rise, tread)
    assert_clean_flight(r, rise, 20, tread, mine, MU)
    assert SD.walk_margin(r, rise, tread, 20) > 0.0


#: Measured (docs/guide/adding-a-model.md, "Stairs for your own biped"): the rises designed for the small
#: biped with a 30 % heavier torso at tread 0.362 m (D86; since D87 0.06 and 0.07 m are found too, 0.05 m
#: stalls: refused, naming where).
HEAVY_TORSO_WALKS = (0.08, 0.09, 0.10, 0.11, -0.01, -0.02, -0.03, -0.04, -0.05)


@pytest.mark.slow
@pytest.mark.usefixtures("restore_registries")
def test_a_table_for_a_heavier_torso_walks_every_designed_rise():
    mine, tread = heavy_torso(), 0.362
    designs = H.design_stairs(mine, (0.05, 0.06, 0.07, *HEAVY_TORSO_WALKS), tread)
    assert {d.rise for d in designs.designs} >= set(HEAVY_TORSO_WALKS)
    for rise, why in designs.refused.items():
        assert f"rise {rise:g} m at tread 0.362 m" in why and "stalls" in why
    H.register_stair_designs(mine, designs)
    rows = [d.rise for d in designs.designs]
    pairs = [(a, b) for a, b in zip(rows[:-1], rows[1:], strict=True) if b - a < 0.0101 and a * b > 0.0]
    for rise in rows + [(a + b) / 2.0 for a, b in pairs if (a, b) not in designs.gaps]:
        r = walk(mine, rise, tread)  # each row, and between two rows 1 cm apart
        if rise > 0.0:
            assert_clean_flight(r, rise, 20, tread, mine, MU)
        else:
            assert_descends(r, rise, tread)
    for a, b in designs.gaps:
        with pytest.raises(ValueError, match="falls in a gap of the designs"):
            SD.staircase_gait(mine, ((a + b) / 2.0,), tread)

#: Three climb rows found for heavy_torso() (measured: docs/guide/adding-a-model.md): 0.09 m continued in rise
#: from the 0.08 m row, 0.10 and 0.11 m continued in the model from the small biped's rows.
HEAVY_TORSO_ROWS = {
    0.09: (0.2787, 0.4377, 0.6249, -4.3275, 0.4608, 0.1673, 1.1346, 0.581, 0.4706, 0.0193),
    0.10: (0.2497, 0.5211, 1.3697, 0.944, 0.1402, 0.2649, 1.1153, 0.7785, 0.5143, 0.0306),
    0.11: (0.2313, 0.5511, 1.6829, -3.6922, 0.1872, 0.2857, 1.129, 0.7344, 0.513, 0.0183),
}


@pytest.mark.usefixtures("restore_registries")
def test_rows_of_different_continuations_leave_a_gap_the_table_refuses():
    """0.09 m (continued in rise) and 0.10 m (continued in the model) interpolate to a design that trips at
    0.095 m: the interval is a gap, refused naming why; 0.10-0.11 m (one continuation) walks between."""
    mine, tread = heavy_torso(), 0.362
    rows = tuple(H.ContinuedDesign("my-biped", "tzafestas-small", h, tread, x, 0.2, (1.0,), 0, 0.0)
                 for h, x in HEAVY_TORSO_ROWS.items())  # fmt: skip
    designs = H.StairDesigns("my-biped", "tzafestas-small", tread, rows)
    gaps = H._unwalked_midpoints(mine, SMALL, designs, None)
    assert set(gaps) == {(0.09, 0.10)} and "each found by its own search" in gaps[(0.09, 0.10)]
    H.register_stair_designs(mine, dataclasses.replace(designs, gaps=gaps))
    with pytest.raises(ValueError, match=r"rise 0.095 m falls in a gap of the designs \(0.09 to 0.10 m\)"):
        SD.staircase_gait(mine, (0.095,), tread)
    assert_clean_flight(walk(mine, 0.105, tread), 0.105, 20, tread, mine, MU)


def test_a_stepping_stone_is_a_rise_between_the_asked_one_and_the_middle():
    """The third route reaches a lone rise from rises nearer the middle of its family, never past the middle
    nor one asked itself (tried already): with none such it says so, running no search."""
    mine = heavy_torso()
    why = H._by_stepping_stone(mine, 0.10, 0.362, SMALL, (0.10,), 10, None)
    assert why == "no stepping stone between it and the middle of the family"
    why = H._by_stepping_stone(mine, 0.06, 0.362, SMALL, (0.06, 0.07), 10, None)  # 0.07 asked: tried
    assert why == "no stepping stone between it and the middle of the family"
    assert H.score_steps(0.06) == H.LOW_CLIMB_STEPS and H.score_steps(0.08) == SD.SCORE_STEPS
    assert H.score_steps(-0.03) == SD.SCORE_STEPS


def random_copy(base, size, seed, name):
    """``base`` with every segment's mass, length, com and inertia times a log-uniform factor within
    +-``size`` (the legs alike), the com kept on its link: benchmarks/stair_homotopy.py's sample."""
    rng, span = np.random.default_rng(seed), math.log1p(size)
    f = {w: {s: float(math.exp(rng.uniform(-span, span))) for s in ("shank", "thigh", "torso")}
         for w in ("mass", "length", "com", "inertia")}  # fmt: skip
    m = base.perturbed(**f)

    def on_link(s):
        return dataclasses.replace(s, com=min(s.com, 0.95 * s.length))

    return dataclasses.replace(m, name=name, legs=tuple(tuple(on_link(s) for s in leg) for leg in m.legs),
                               torso=on_link(m.torso))  # fmt: skip


#: (size, seed, rise) of the slow sample: random copies of the small biped within +-size.
SAMPLE = [(0.2, 1, 0.10), (0.2, 1, -0.03), (0.3, 2, 0.09), (0.1, 3, 0.06)]


@pytest.mark.slow
@pytest.mark.usefixtures("restore_registries")
@pytest.mark.parametrize("size, seed, rise", SAMPLE)
def test_a_sampled_biped_walks_its_design_or_the_refusal_names_the_stall(size, seed, rise):
    """A user's biped from the benchmark's sample: each rise asked is designed, and walks 20 stairs clean on
    the simulated trajectory through the ordinary stair gait, or is refused naming where it stalled."""
    mine, tread = random_copy(SMALL, size, seed, f"mine-{seed}"), 0.362
    designs = H.design_stairs(mine, (rise,), tread)
    if not designs.designs:
        why = designs.refused[rise]
        assert why.startswith(f"rise {rise:g} m at tread 0.362 m")
        assert "stalls" in why or "does not walk 60 stairs clean" in why
        return
    assert designs.designs[0].margin > 0.0 and not designs.refused
    H.register_stair_designs(mine, designs)
    r = walk(mine, rise, tread)
    if rise > 0.0:
        assert_clean_flight(r, rise, 20, tread, mine, MU)
    else:
        assert_descends(r, rise, tread)


@pytest.mark.slow
@pytest.mark.usefixtures("restore_registries")
def test_a_gap_between_separate_searches_is_mended_from_one_family():
    """The 0.09 m row (continued in rise) and the 0.10 m row (in the model) trip between them; the 0.09 m
    row, the lonelier, replaced by the 0.10 m row continued in rise to 0.09 m, the rows are one family and
    0.095 m walks 20 stairs clean on the simulated trajectory."""
    mine, tread = heavy_torso(), 0.362
    rows = tuple(H.ContinuedDesign("my-biped", "tzafestas-small", h, tread, x, 0.2, (1.0,), 0, 0.0)
                 for h, x in HEAVY_TORSO_ROWS.items())  # fmt: skip
    designs = H.StairDesigns("my-biped", "tzafestas-small", tread, rows)
    designs = dataclasses.replace(designs, gaps=H._unwalked_midpoints(mine, SMALL, designs, None))
    assert set(designs.gaps) == {(0.09, 0.10)}
    mended = H._mend_gaps(mine, SMALL, designs, H.MAXITER, None)
    assert not mended.gaps
    new = {d.rise: d for d in mended.designs}[0.09]
    assert new.from_rise == 0.10 and new.margin > 0.0 and new.row != HEAVY_TORSO_ROWS[0.09]
    H.register_stair_designs(mine, mended)
    for rise in (0.09, 0.095):
        assert_clean_flight(walk(mine, rise, tread), rise, 20, tread, mine, MU)


def _stride_error(model, rise, tread, x, steps=8):
    """The limit cycle's stride less the tread (m), recomputed from a fresh walk's impacts (the last three
    steps of ``steps``, as walk_margin reads it)."""
    r = SD.simulate_design(model, rise, tread, SD._options(x, rise), steps=steps)
    imps = [i for i in r.impacts if abs(i.step_height - rise) < 1e-6]
    assert len(imps) == steps
    return float(np.mean([i.step_length for i in imps[-3:]])) - tread, r


def test_the_timing_path_moves_the_swing_hip_then_the_fall_and_keeps_their_order():
    n = len(SD.SEARCHED)
    x = H._freed(np.array(SD.STAIR_TABLE[("tzafestas-small", 10, 362)][0]), 0.10)
    assert len(x) == 13 and H._freed(x, 0.10).shape == (17,) and H._freed(x, -0.03) is None
    assert H._freed(H._freed(x, 0.10), 0.10) is None
    room = x[n + 1] - H.TIMING_GAP - x[n]
    for s in (-0.05, 0.0, 0.5 * room, room, room + 0.01, room + 0.1):
        y = H._timing(x, s)
        assert np.array_equal(y[:n], x[:n]) and y[n + 1] == x[n + 1]  # reach and the rest untouched
        assert y[n] <= y[n + 1] - H.TIMING_GAP + 1e-12  # the hip's rise ends before the fall
        assert y[n] == pytest.approx(x[n] + min(s, room))
        assert y[n + 2] == pytest.approx(x[n + 2] - H.END_PER_UNIT * max(s - room, 0.0))


def test_the_stride_corrector_puts_the_stride_back_on_the_tread_by_the_timing_alone():
    """The small biped's 0.10 m design with its swing hip's rise 0.04 of the step later (a stride ~4 mm
    long, over STRIDE_TOLERANCE): the corrector brings the stride within STRIDE_FIT of the tread, checked
    on a fresh walk, moving only the swing's timing, and the walk's least term is not the stride."""
    rise, tread, n = 0.10, 0.362, len(SD.SEARCHED)
    x = H._freed(np.array(SD.STAIR_TABLE[("tzafestas-small", 10, 362)][0]), rise)
    x[n] -= 0.04
    before, _ = _stride_error(SMALL, rise, tread, x)
    assert abs(before) > SD.STRIDE_TOLERANCE
    y, e, walks = H.stride_by_timing(SMALL, rise, tread, x, 8)
    after, r = _stride_error(SMALL, rise, tread, y)
    assert abs(after) < H.STRIDE_FIT and after == pytest.approx(e, abs=1e-9) and walks <= H.TIMING_ITERS + 1
    assert np.array_equal(y[:n], x[:n]) and y[n] <= y[n + 1] - H.TIMING_GAP + 1e-12
    terms = H.binding_terms(r, rise, tread, 8)
    assert terms["stride"] > 0.8 and terms["friction"] > 0.0 and terms["events"] == 0
    # the terms are walk_margin's and the edges' clearance: their least is the climb's margin
    least = min(v for k, v in terms.items() if k != "events")
    assert least == pytest.approx(H.climb_margin(r, rise, tread, 8))
    assert least == pytest.approx(min(SD.walk_margin(r, rise, tread, 8), terms["corner"]))
    corner = SD.corner_clearance(r, (rise,) * 10, tread)
    assert terms["corner"] == pytest.approx(corner / H.CORNER_CLEARANCE - 1.0) and corner > 0.0


def benchmark_copy(size, draw, seed=86):
    """The ``draw``-th random copy of the small biped in benchmarks/stair_homotopy.py's default sample
    (seed 86, one copy per size of 0.1, 0.2, 0.3 in turn): ``size`` its bound, the draws before it taken."""
    rng = np.random.default_rng(seed)
    for s in (0.1, 0.2, 0.3)[:draw]:
        rng.uniform(-math.log1p(s), math.log1p(s), 12)  # a copy's 12 factors (4 kinds x 3 segments)
    span = math.log1p(size)
    f = {w: {s: float(math.exp(rng.uniform(-span, span))) for s in ("shank", "thigh", "torso")}
         for w in ("mass", "length", "com", "inertia")}  # fmt: skip
    m = SMALL.perturbed(**f)

    def on_link(s):
        return dataclasses.replace(s, com=min(s.com, 0.95 * s.length))

    return dataclasses.replace(m, name=f"my-small-{size:.2f}-0", torso=on_link(m.torso),
                               legs=tuple(tuple(on_link(s) for s in leg) for leg in m.legs))  # fmt: skip


@pytest.mark.slow
@pytest.mark.usefixtures("restore_registries")
def test_a_20_percent_copy_climbs_10_cm_where_the_plain_search_stalls_on_friction(monkeypatch):
    """The +-20 % copy of the benchmark's sample (D87: refused, stalls at 84.4 % with best margin -0.000) at
    0.10 m: with the stride corrector (D95 (homotopy2)) its design is found and walks 20 stairs clean on
    the simulated trajectory through the ordinary stair gait; with each point searched as before (the
    search alone), it stalls, and the refusal names the friction term as the one that binds."""
    mine, rise, tread = benchmark_copy(0.2, 1), 0.10, 0.362
    assert mine.torso.mass != SMALL.torso.mass
    designs = H.design_stairs(mine, (rise,), tread)
    assert not designs.refused and designs.designs[0].margin > 0.0 and len(designs.designs[0].row) >= 13
    H.register_stair_designs(mine, designs)
    assert_clean_flight(walk(mine, rise, tread), rise, 20, tread, mine, MU)

    def plain(point, h, d, x, steps, maxiter, need, log):
        y, m, n, _ = SD.search_design(point, h, d, x, steps=steps, maxiter=maxiter)
        return y, m, n

    monkeypatch.setattr(H, "_search_point", plain)
    with pytest.raises(PlanRefused, match=r"stalls .* least term there: friction -0\.0"):
        H.continue_design(mine, rise, tread)


def test_the_edge_clearance_is_the_mixed_plans_and_the_stair_tests():
    """One clearance of a stair edge for every climb: the homotopy's copy is the mixed planner's number."""
    assert H.CORNER_CLEARANCE == MS.CORNER_CLEARANCE


def test_registering_a_name_again_drops_every_design_registered_under_it(restore_registries):
    """A model file edited and read again under its name: the rows, gaps and gait options designed for the
    old numbers go with it, so no stale gap refuses a rise of the new biped."""
    from bipedlab.gaits.stair_envelope import MODEL_OPTIONS

    a = models.from_mapping({"name": "regapped", "base": "tzafestas-small", "torso": {"mass": 15.0}})
    SD.STAIR_TABLE[("regapped", -3, 362)] = SD.STAIR_TABLE[("tzafestas-small", -3, 362)]
    SD.DESCENT_GAPS[("regapped", 362)] = ((-0.04, -0.03, "a gap of the old numbers"),)
    MODEL_OPTIONS["regapped"] = dict(MODEL_OPTIONS.get("tzafestas-small", {}))
    models.from_mapping({"name": "regapped", "base": "tzafestas-small", "torso": {"mass": 15.0}})  # the same
    assert ("regapped", -3, 362) in SD.STAIR_TABLE and ("regapped", 362) in SD.DESCENT_GAPS
    models.from_mapping({"name": "regapped", "base": "tzafestas-small", "torso": {"mass": 16.0}})  # changed
    assert a.torso.mass == 15.0 and models.get("regapped").torso.mass == 16.0
    assert not any(k[0] == "regapped" for k in (*SD.STAIR_TABLE, *SD.DESCENT_GAPS))
    assert "regapped" not in MODEL_OPTIONS


def test_a_refusal_names_the_contact_events_or_the_early_end_where_they_bind():
    """A margin docked for contact events, or graded for a walk that ended early, is not the least term of
    binding_terms: the refusal's words name that cause first (D102 (ownbiped2): a refusal read 'best -0.100,
    least term there: impulse 0.157', the 0.1 a contact event cost left unsaid). The catalogue's 0.10 m row:
    on its own biped the words are the least term alone; on copies with a heavier torso it trips."""
    options = SD.stair_design("tzafestas-small", 0.10, 0.362)
    clean = SD.simulate_design(SMALL, 0.10, 0.362, options, steps=8)
    terms = H.binding_terms(clean, 0.10, 0.362, 8)
    k = min((t for t in terms if t != "events"), key=terms.get)
    assert terms["events"] == 0 and H.binding_words(clean, 0.10, 0.362, 8) == f"{k} {terms[k]:.3f}"
    assert H.climb_margin(clean, 0.10, 0.362, 8) == pytest.approx(terms[k])
    r = SD.simulate_design(heavy_torso(1.15), 0.10, 0.362, options, steps=8)
    terms, words = H.binding_terms(r, 0.10, 0.362, 8), H.binding_words(r, 0.10, 0.362, 8)
    assert H.climb_margin(r, 0.10, 0.362, 8) < -1.0  # graded by the stairs made, not by a term
    made = sum(abs(i.step_height - 0.10) < 1e-6 for i in r.impacts)
    assert made < 8 and words.startswith(f"the walk ends after {made} of 8 stairs")
    n = terms["events"]
    assert n >= 1 and f"{n} contact event" in words and "trip" in words and "the least term" in words
