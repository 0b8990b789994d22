"""Random descents over more of the small biped's descent range: the "deep" tier of the mixed plan
(docs/decisions.md D81 (mixdeep), bipedlab.gaits._mixed_deep): where the plan of the tabulated shapes is
refused, the search again with a held descent step searched for the post-impact state.

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model,
mu = 0.66) by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23)
recomputed from the recorded impulse), the reaction inside the cone, no contact event, every foot on
its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import _mixed_deep as MD
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

KEY = ("tzafestas-small", 362)
#: The deepest random descent verified before D81 (D73): the tabled plan's.
OLD_DEEPEST = -0.04
#: The depth D81 verified its 50- and 100-step staircases at (deeper since D90 (deepjoint)).
D81_DEEPEST = -0.045
#: A 10-step uniform random descent over the whole range (-0.07 ... -0.01 m) that the tabled plan refuses
#: at step 2 (-0.011 -> -0.051 m) and the deep retry plans in ~1.2 s of CPU (quick). No 10-step staircase
#: drawn to -0.045 m at seeds 0-9 needs the retry (their first refusals come later).
QUICK_SEED = 8


def test_the_deep_draws_are_reproducible_and_inside_what_a_step_takes():
    rises = MS.random_staircase(KEY[0], TREAD, 12, seed=2, deepest=-0.07)
    a = list(MD.deep_options(5, rises))
    b = list(MD.deep_options(5, rises))
    assert a == b and len(a) == len(MD.DEEP_COVER) + MD.DEEP_DRAWS
    assert a != list(MD.deep_options(6, rises))  # seeded by the step and its rises
    x = np.array([[o[n] for n in MD.DEEP_NAMES] for o in a])
    assert np.all(x >= 0.0) and np.all(x[:, 6] <= 1.2)
    box = x[len(MD.DEEP_COVER) + 1::2]  # every other draw is uniform in the box
    assert np.all(box >= MD.DEEP_LO) and np.all(box <= MD.DEEP_HI)
    assert MD.haste(_Arrival(MD.DEEP_CALM - 0.1)) == 0.0
    assert MD.haste(_Arrival(MD.DEEP_CALM + 0.2)) == pytest.approx(0.2 * MD.DEEP_HASTE)
    assert MD.hasty(_Arrival(MD.DEEP_FASTEST + 0.01)) and not MD.hasty(_Arrival(MD.DEEP_FASTEST - 0.01))


class _Arrival:
    """A result whose one impact arrives at ``rate`` (rad/s)."""

    def __init__(self, rate):
        imp = type("Impact", (), {"dtheta_minus": np.array([rate, 0.0, 0.0, 0.0, 0.0])})
        self.impacts = (imp,)


def test_random_descents_are_drawn_down_to_the_new_depth():
    deepest = MS.RANDOM_DESCENT_DEEPEST[KEY]
    assert deepest < OLD_DEEPEST
    rises = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3))
    assert rises.min() >= deepest and rises.min() < deepest + 0.002 and rises.max() <= -0.01


def test_a_10_step_random_descent_over_the_whole_range_is_walked_by_the_deep_tier():
    """Refused by the tabulated shapes (a jump of 4 cm down: the foot comes down on the stance tread before
    its nose), planned by the retry with the searched step, and walked clean."""
    rises = MS.random_staircase(KEY[0], TREAD, 10, seed=QUICK_SEED, deepest=-0.07)
    assert min(rises) < MS.RANDOM_DESCENT_DEEPEST[KEY] and max(np.abs(np.diff(rises))) > 0.03
    MS._mixed_plan.cache_clear()
    try:
        with pytest.raises(PlanRefused, match="on the nominal model"):
            MS._mixed_tabled(SMALL, rises, TREAD)
        m = _check_walk(_mixed(rises), rises)
    finally:
        MS._mixed_plan.cache_clear()
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_the_d67_staircase_with_a_7_cm_middle_stair_now_walks():
    """(-0.02, -0.07, -0.02): refused at step 2 (D67, D73: the foot slipped onto -0.02 m after -0.07 m),
    planned by the deep retry since D81."""
    rises = (-0.02, -0.07, -0.02)
    MS._mixed_plan.cache_clear()
    try:
        with pytest.raises(PlanRefused, match=r"step 2 \(onto a rise of -0.02 m from one of -0.07 m\)"):
            MS._mixed_tabled(SMALL, rises, TREAD)
        _check_walk(_mixed(rises), rises)
    finally:
        MS._mixed_plan.cache_clear()


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_seeded_uniform_random_descents_of_50_steps_in_the_new_range_walk(seed):
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, deepest=D81_DEEPEST)  # D81's staircases
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_seeded_uniform_random_descents_of_100_steps_in_the_new_range_walk(seed):
    rises = MS.random_staircase(KEY[0], TREAD, 100, seed=seed, deepest=D81_DEEPEST)  # D81's staircases
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_seeded_random_walks_of_1_cm_down_to_the_deepest_row_walk(seed):
    """Over the whole tabulated range -0.07 ... -0.01 m; seed 7 was refused at step 29 before D81. The walks'
    default since D177 (``RANDOM_WALK_DESCENT_DEEPEST``)."""
    assert MS.RANDOM_WALK_DESCENT_DEEPEST[KEY] == -0.07
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, step=0.01)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_seeded_random_walks_of_1_cm_of_100_steps_down_to_the_deepest_row_walk(seed):
    """The walks' default (-0.07 m, D177) over 100 stairs: seeds 1 and 2 by the deep retry (D175)."""
    rises = MS.random_staircase(KEY[0], TREAD, 100, seed=seed, step=0.01)
    _check_walk(_mixed(rises), rises)


#: The biped the braking is keyed for (D141 (descbrake)): tzafestas-human at its 0.533 m tread.
HUMAN_KEY = ("tzafestas-human", 533)


def _human():
    from bipedlab import models

    return models.get(HUMAN_KEY[0])


class _Landing:
    """A clean step's result whose one impact arrives at ``arrival`` and leaves the new stance leg turning at
    ``rate`` (rad/s; the relabelled ``dtheta_plus[0]``, as ``_mixed_deep.landing_rate`` reads it)."""

    def __init__(self, model, rate, arrival=2.0):
        dplus = np.array(model.relabel(np.zeros(5), np.full(5, 0.5))[1])
        dplus[0] = rate
        # the impact's own labelling: relabelling is its own inverse (the legs swapped back)
        back = np.array(model.relabel(np.zeros(5), dplus)[1])
        imp = type("Impact", (), {"dtheta_minus": np.array([arrival, 0.0, 0.0, 0.0, 0.0]),
                                  "theta": np.zeros(5), "dtheta_plus": back})
        self.impacts = (imp,)


def test_braking_is_gated_to_staircases_of_descents_only_of_the_keyed_biped():
    """D141 (descbrake): the braking deep and joint retries only where every rise is a descent, and only for
    the (model, tread) keyed in ``BRAKE_CALM`` (the human at 0.533 m; not the small biped, whose plans stay
    bit for bit); a stair brakes where the one after it is deeper than ``BRAKE_BELOW``."""
    down = (-0.02, -0.05, -0.03, -0.06, -0.02)
    assert set(MD.BRAKE_CALM) == {HUMAN_KEY}
    assert MD.braking(HUMAN_KEY[0], down, 0.533)
    assert not MD.braking(HUMAN_KEY[0], (*down, 0.05), 0.533)  # a climb: the both-signs retries unmoved
    assert not MD.braking(HUMAN_KEY[0], (-0.02, 0.0, -0.03), 0.533)  # a flat stair is no descent
    assert not MD.braking(HUMAN_KEY[0], down, 0.60)  # another tread: not measured
    assert not MD.braking(KEY[0], down, TREAD)  # the small biped: measured, not landed (D141)
    assert [j for j in range(len(down)) if MD.brakes(down, j)] == [0, 2]  # onto -0.05 and -0.06 m next


def test_the_deep_and_joint_retries_brake_in_descents_only_and_not_in_a_staircase_with_a_climb(monkeypatch):
    """``_mixed_retried`` (its searches stood in for: no simulation) asks the human's deep and joint searches
    to brake in a staircase of descents only and not where the staircase has a climb, nor the small
    biped's."""
    from bipedlab.gaits import _mixed_cross as MX
    from bipedlab.gaits import _mixed_transit as MT

    log = []

    def search(model, rises, tread, junction, **flags):
        log.append((flags.get("pair", False), flags.get("brake", False)))
        raise PlanRefused("step 3")

    def refused(*args):
        raise args[-1] if isinstance(args[-1], PlanRefused) else PlanRefused("own: step 3")

    monkeypatch.setattr(MS, "_mixed_search", search)
    monkeypatch.setattr(MX, "retry", refused)
    monkeypatch.setattr(MT, "own_retry", refused)
    first = PlanRefused("mixed staircase: step 3 (onto a rise of -0.03 m)")
    down = (-0.02, -0.05, -0.03, -0.06)
    human = _human()
    cases = ((human, 0.533, (*down, -0.02), True), (human, 0.533, (*down, 0.05), False),
             (SMALL, TREAD, (*down, -0.02), False))
    for model, tread, rises, brake in cases:
        log.clear()
        with pytest.raises(PlanRefused) as e:
            MS._mixed_retried(model, rises, tread, first)
        assert e.value is first and log == [(False, brake), (True, brake)], (model.name, rises, log)


def test_a_braked_step_ranks_its_clean_candidates_slowest_landing_first():
    """D141: onto a stair before a deep one the clean candidates go slowest new stance leg first (the support
    margin breaking ties), and a landing counts as calm at or below the model's ``BRAKE_CALM``."""
    human = _human()
    calm = MD.BRAKE_CALM[HUMAN_KEY]
    good = [("a", _Landing(human, 7.9), 3.0), ("b", _Landing(human, 6.4), 1.0),
            ("c", _Landing(human, 6.4), 2.0), ("d", _Landing(human, 7.1), 9.0)]
    assert [MD.landing_rate(human, t[1]) for t in good] == pytest.approx([7.9, 6.4, 6.4, 7.1])
    assert [t[0] for t in sorted(good, key=lambda t: MD.rank_key(human, t))] == ["c", "b", "d", "a"]
    assert MD.calm(human, 0.533, _Landing(human, calm - 0.01))
    assert not MD.calm(human, 0.533, _Landing(human, calm + 0.01))


def test_a_braked_deep_tier_draws_on_until_enough_land_calm(monkeypatch):
    """D141: the deep tier (its builds and simulations stood in for) stops at ``DEEP_ENOUGH`` clean draws;
    braking onto a stair before a deep one, only those that land calm count, so it draws on past the fast
    ones; where the next stair is shallow, or without braking, the fast ones count."""
    from bipedlab.gaits import tzafestas

    human = _human()
    monkeypatch.setattr(tzafestas, "descent_step", lambda model, rise, th, dth, tread, **opts: dict(opts))
    rates = iter(())

    def try_table(table):
        return table, _Landing(human, next(rates)), 1.0

    fast, slow = MD.BRAKE_CALM[HUMAN_KEY] + 0.5, MD.BRAKE_CALM[HUMAN_KEY] - 0.5
    deep_next, shallow_next = (-0.02, -0.05, -0.03, -0.06), (-0.02, -0.05, -0.03, -0.02)
    for rises, brake, n in ((deep_next, True, 8), (deep_next, False, 3), (shallow_next, True, 3)):
        rates = iter([fast] * 5 + [slow] * 60)
        tried = MD.deep_tried(human, rises, 0.533, 2, None, None, 2.0, try_table, brake=brake)
        assert len(tried) == n, (rises, brake, len(tried))


@pytest.mark.slow
def test_the_human_s_descents_to_8_5_cm_refused_without_braking_plan_with_it_and_walk(monkeypatch):
    """D141: tzafestas-human's 50 uniform descents to -0.085 m, seed 8 (refused at step 25 in D137, the
    retries' own bounds met): refused under the planner's budget with the braking off, planned with it (by
    the deep retry, 3891 new steps of the 7500) and walked clean, checked on the trajectory. D150's placing
    draws are off (with them seed 8 plans without braking too, 4824 new steps with it): braking alone."""
    monkeypatch.setattr(MD, "PLACE_BELOW", {})
    _plans_only_with(monkeypatch, MS.random_staircase(HUMAN_KEY[0], 0.533, 50, seed=8, deepest=-0.085),
                     "BRAKE_CALM")  # fmt: skip


def _plans_only_with(monkeypatch, rises, name):
    """The human's staircase ``rises`` (tread 0.533 m) refused under the planner's budget with
    ``_mixed_deep``'s table ``name`` emptied, planned with it, and the plan walked clean, checked on the
    trajectory."""
    from stair_checks import walk_plan

    human = _human()
    MS._mixed_plan.cache_clear()
    try:
        with monkeypatch.context() as m:
            m.setattr(MD, name, {})
            with pytest.raises(PlanRefused):
                MS.mixed_staircase_gait(human, rises, 0.533)
        MS._mixed_plan.cache_clear()
        plan = MS.mixed_staircase_gait(human, rises, 0.533)
    finally:
        MS._mixed_plan.cache_clear()
    m = _check_walk(walk_plan(human, plan, rises, 0.533), rises, tread=0.533, model=human)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


# -- D150 (placebrake): the braking handles, foot placement and a torso lean ------------------------------
def _cycle_start(rise):
    """The descent design at ``rise``: its options (the starting step's push left out) and its cycle."""
    from bipedlab.gaits import stair_designs as SD
    from bipedlab.gaits.tzafestas import _cycle, _descent_posture

    opts = {k: v for k, v in SD.stair_design(KEY[0], rise, TREAD).items() if k != "start_rate"}
    qh, qk = _descent_posture(SMALL, rise, TREAD, opts["swing_knee"], opts["stance_knee"])
    c = _cycle(SMALL, opts["step_time"], qh, qk, opts["swing_fraction"], opts["knee_fraction"],
               opts["knee_lift"], opts["lift_fraction"], rise, opts["stance_knee"])  # fmt: skip
    return opts, c


def _held_foot(table, t, rise, stride, opts):
    """Where the swing foot is (from the stance foot) with the table's outputs at ``t`` and the stance leg at
    the held descent posture's angle for ``stride`` (the outputs leave the stance shank's angle free)."""
    from bipedlab.control.computed_torque import torso_vertical_outputs
    from bipedlab.gaits.tzafestas import descent_posture

    th, _, _ = descent_posture(SMALL, rise, stride, opts["swing_knee"], opts["stance_knee"])
    z = np.asarray(table(t)[0])
    return SMALL.engine.swing_foot(np.linalg.solve(torso_vertical_outputs(SMALL), [th[0], *z])), z


@pytest.mark.parametrize("offset, lean", [(0.0, 0.0), (0.04, 0.0), (0.0, -0.15), (0.06, -0.1)])
def test_a_descent_step_lands_its_held_touchdown_at_the_stride_with_the_torso_at_its_lean(offset, lean):
    """D150: ``descent_step`` with the stride ``tread + offset`` holds the touchdown posture that puts the
    swing foot at (tread + offset, rise) from the stance foot; with ``torso_lean`` the torso is at the lean
    from the torso's fraction of the step on (the swing fraction by default) and the swing hip's target moves
    with it, so the foot is where the vertical torso's would be."""
    from bipedlab.gaits.tzafestas import descent_step

    rise = -0.05
    opts, c = _cycle_start(rise)
    table = descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD + offset, torso_lean=lean,
                         **opts)
    T = opts["step_time"]
    foot, _ = _held_foot(table, T, rise, TREAD + offset, opts)  # every output held (the knee's fraction < 1)
    assert foot == pytest.approx([TREAD + offset, rise], abs=1e-9)
    for t in np.linspace(opts["swing_fraction"] * T, T, 5):
        assert table(t)[0][1] == pytest.approx(lean, abs=1e-12)  # the torso held at its lean
    assert table(0.0)[0][1] == pytest.approx(c.theta_plus[2], abs=1e-12)  # and it leaves where it was


def test_a_descent_step_without_a_lean_is_the_one_before_and_a_bad_lean_is_named():
    """D150: ``torso_lean=0`` (the default) is the vertical torso's step of Tzafestas et al. 1996 §4.3 (ii),
    bit for bit; a lean that is not a finite number raises naming the field and the value."""
    from bipedlab.gaits.tzafestas import descent_step

    rise = -0.04
    opts, c = _cycle_start(rise)
    plain = descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD, **opts)
    zero = descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD, torso_lean=0.0, **opts)
    for t in np.linspace(0.0, opts["step_time"], 9):
        assert np.array_equal(np.asarray(plain(t)[0]), np.asarray(zero(t)[0]))
        assert np.array_equal(np.asarray(plain(t)[1]), np.asarray(zero(t)[1]))
    for bad in (float("nan"), float("inf"), "back"):
        with pytest.raises(ValueError, match=f"torso_lean must be a finite number, got {bad!r}"):
            descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD, torso_lean=bad, **opts)


def test_the_placing_draws_are_gated_to_descents_only_deeper_than_the_verified_depth():
    """D150: the placing draws only in a staircase of descents only, at a keyed (model, tread), with a stair
    deeper than its ``PLACE_BELOW`` (the random descents verified before D150: their plans unchanged)."""
    assert set(MD.PLACE_BELOW) == {HUMAN_KEY} and all(d > 0 for d in MD.PLACE_OFFSETS)
    below = MD.PLACE_BELOW[HUMAN_KEY]
    assert below == MS.RANDOM_DESCENT_DEEPEST[HUMAN_KEY]  # the verified random descents: planned as before
    deep = (-0.02, below - 0.004, -0.03)
    assert MD.place_offsets(HUMAN_KEY[0], deep, 0.533) == MD.PLACE_OFFSETS
    assert MD.place_offsets(HUMAN_KEY[0], (-0.02, below, -0.03), 0.533) == ()  # at the verified depth: none
    assert MD.place_offsets(HUMAN_KEY[0], (*deep, 0.05), 0.533) == ()  # a climb: both-signs retries unmoved
    assert MD.place_offsets(HUMAN_KEY[0], deep, 0.60) == ()  # another tread: not measured
    assert MD.place_offsets(KEY[0], (-0.02, -0.07, -0.03), TREAD) == ()  # the small biped: not keyed


def test_the_deep_tier_places_the_foot_further_only_where_no_plain_draw_is_clean(monkeypatch):
    """D150: the deep tier (its builds and simulations stood in for) draws at the stride ``tread``; where
    none of those is clean and the staircase is gated, it draws again, the cover and ``PLACE_DRAWS`` draws at
    the first of ``PLACE_OFFSETS``, at the next only where none of those is clean either, stopping at
    ``DEEP_ENOUGH`` clean; a clean plain draw, or no gate, none."""
    from bipedlab.gaits import tzafestas

    human, tread = _human(), 0.533
    offsets = []  # each built step's stride less the tread

    def built(model, rise, th, dth, tread, **opts):
        offsets.append(round(tread - 0.533, 9))
        return tread

    monkeypatch.setattr(tzafestas, "descent_step", built)
    n_plain, n_place = len(MD.DEEP_COVER) + MD.DEEP_DRAWS, len(MD.DEEP_COVER) + MD.PLACE_DRAWS
    deep = (-0.02, -0.084, -0.085, -0.03)
    for rises, clean_from, want in (
            (deep, None, [0.0] * n_plain + [d for d in MD.PLACE_OFFSETS for _ in range(n_place)]),
            (deep, MD.PLACE_OFFSETS[0], [0.0] * n_plain + [MD.PLACE_OFFSETS[0]] * MD.DEEP_ENOUGH),
            ((-0.02, -0.07, -0.08, -0.03), None, [0.0] * n_plain),  # not gated: the verified depth
    ):
        offsets.clear()

        def try_table(stride, clean_from=clean_from):
            ok = clean_from is not None and stride - tread > clean_from - 1e-9
            return stride, _Arrival(2.0), 1.0 if ok else None

        MD.deep_tried(human, rises, tread, 2, None, None, 2.0, try_table)
        assert offsets == want, (rises, clean_from)
    offsets.clear()
    MD.deep_tried(human, deep, tread, 2, None, None, 2.0, lambda stride: (stride, _Arrival(2.0), 1.0))
    assert offsets == [0.0] * MD.DEEP_ENOUGH  # clean plain draws: no placing


@pytest.mark.slow
def test_the_human_s_descents_to_8_5_cm_seed_5_plan_with_the_placing_draws_and_walk(monkeypatch):
    """D150: tzafestas-human's 50 uniform descents to -0.085 m, seed 5 (refused at step 9 in D137 and D141,
    after two deep stairs in a row): refused under the planner's budget without the placing draws, planned
    with them (by the deep retry) and walked clean, checked on the trajectory."""
    rises = MS.random_staircase(HUMAN_KEY[0], 0.533, 50, seed=5, deepest=-0.085)
    assert min(rises) < MD.PLACE_BELOW[HUMAN_KEY]
    _plans_only_with(monkeypatch, rises, "PLACE_BELOW")
