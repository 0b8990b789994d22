"""A mixed plan's memo of its simulations and builds (docs/decisions.md D97 (refusefast),
bipedlab.gaits._mixed_budget): a retry that repeats what an earlier search of the same plan simulated or
built is handed the kept outcome, so every plan is the one made without the memo, bit for bit, and the
retries' budget counts only the steps simulated anew.

The comparisons are against the planner with the memo off (``_mixed_budget.MEMO = False``: every search
simulates and builds afresh, as before D97), not against stored numbers.
"""

import threading

import numpy as np
import pytest

from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused
from test_stair_designs import SMALL, TREAD

#: Planned by the deep retry after the plain search's refusal (tests/test_mixed_budget.py): ~0.3 s.
DEEP = (-0.02, -0.07, -0.02)
#: Planned by the transit retry (D83): ~0.7 s.
TRANSIT = (0.09, 0.09, -0.05, -0.05)


@pytest.fixture(autouse=True)
def _fresh():
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()
    yield
    MB.MEMO = True
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()


def _plan(rises, memo, **kw):
    MB.MEMO = memo
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()
    try:
        return MS.mixed_staircase_gait(SMALL, rises, TREAD, **kw), MB.LAST[0]
    finally:
        MB.MEMO = True


def _same_plan(a, b):
    assert len(a.reference.tables) == len(b.reference.tables)
    for x, y in zip(a.reference.tables, b.reference.tables, strict=True):
        assert np.array_equal(x.knots, y.knots) and np.array_equal(x.coefficients, y.coefficients)
    assert np.array_equal(a.theta0, b.theta0) and np.array_equal(a.dtheta0, b.dtheta0)


@pytest.mark.parametrize("rises", [DEEP, TRANSIT], ids=["deep", "transit"])
def test_the_memo_leaves_every_plan_as_it_was_and_counts_only_new_simulations(rises):
    fresh, b0 = _plan(rises, memo=False)
    kept, b1 = _plan(rises, memo=True)
    _same_plan(fresh, kept)  # bit for bit
    assert not b0.repeats and b0.rebuilt == 0  # the memo off: nothing recalled
    # each search made the same calls of its step closure: those simulated anew and those recalled
    assert set(b0.by) == set(b1.by)
    for search, n in b0.by.items():
        assert n == b1.by[search] + b1.repeats.get(search, 0), search
    retried = sum(v for k, v in b1.repeats.items() if k != "plain")
    assert retried > 0 and b1.spent == b0.spent - retried < b0.spent  # the budget counts the new ones
    assert b1.rebuilt > 0  # and the retries' candidates were built once


def test_a_kept_simulation_is_the_fresh_one_and_cannot_be_changed(monkeypatch):
    """The memo's premise: a one-step simulation is a function of what its key holds (the C core is
    deterministic), so the kept result is what simulating again gives; kept results are read-only."""
    import bipedlab.sim as sim

    real, calls, kept = sim.simulate, [], {}
    real_keep = MB.keep

    def recorded(model, controller, *, initial, steps, **kw):
        r = real(model, controller, initial=initial, steps=steps, **kw)
        if steps == 1:
            calls.append((model, controller, initial, kw, r))
        return r

    def keeping(key, outcome):  # the results the memo keeps, by identity (held: no id reused)
        kept.update((id(x), x) for x in outcome if hasattr(x, "impacts"))
        return real_keep(key, outcome)

    monkeypatch.setattr(sim, "simulate", recorded)
    monkeypatch.setattr(MB, "keep", keeping)
    _plan(DEEP, memo=True)
    monkeypatch.setattr(sim, "simulate", real)
    # The one-step simulations the memo kept (not every one-step run: a process's first plan also
    # simulates outside the memo, e.g. its starting push's search, and those stay writable as before;
    # the test read the first six of any kind and failed when it ran first in its process).
    calls = [c for c in calls if id(c[-1]) in kept][:6]
    assert len(calls) == 6
    for model, controller, initial, kw, r in calls:
        again = real(model, controller, initial=initial, steps=1, **kw)
        for name in ("t", "theta", "dtheta", "tau", "reaction"):
            assert np.array_equal(getattr(r, name), getattr(again, name), equal_nan=True), name
        assert [i.foot.tobytes() for i in r.impacts] == [i.foot.tobytes() for i in again.impacts]
        with pytest.raises(ValueError, match="read-only"):  # kept: frozen for every later search
            r.theta[0, 0] = 0.0
        with pytest.raises(ValueError, match="read-only"):
            r.impacts[0].dtheta_plus[0] = 0.0


def test_the_key_is_exact():
    """Equal inputs (copies) give equal keys; a state one ulp off, the other sign of zero, another step
    index or another staircase give another."""
    from bipedlab.sim.simulate import InitialState

    plan = MS.mixed_staircase_gait(SMALL, (-0.02, -0.02), TREAD)
    table = plan.reference.tables[1]
    st = InitialState(np.array(plan.theta0), np.array(plan.dtheta0), 0, (0.0, 0.0))

    def key(t=table, s=st, k=2, rises=(-0.02, -0.02)):
        return MB.sim_key(SMALL, rises, TREAD, plan.outputs, t, s, k)

    copy = type(table)(np.array(table.knots), np.array(table.coefficients))
    assert key(copy, InitialState(st.theta.copy(), st.dtheta.copy(), 0, (0.0, 0.0))) == key()
    ulp = st.theta.copy()
    ulp[0] = np.nextafter(ulp[0], 1.0)
    assert key(s=InitialState(ulp, st.dtheta, 0, (0.0, 0.0))) != key()
    assert key(s=InitialState(st.theta, st.dtheta, 0, (-0.0, 0.0))) != key()
    assert key(s=InitialState(st.theta, st.dtheta, 1, (0.0, 0.0))) != key()
    assert key(k=1) != key() and key(rises=(-0.02, -0.021)) != key()
    assert MB._exact(True) != MB._exact(1) and MB._exact(0.5) != MB._exact(np.float32(0.5))


def test_a_cached_plan_is_refused_under_a_budget_that_could_not_have_found_it():
    """The count is deterministic: a plan whose retries spent S steps is found under any budget >= S and
    refused under a smaller one, with the words a fresh search under that budget gives."""
    plan, b = _plan(DEEP, memo=True)
    need = b.spent
    with pytest.raises(PlanRefused) as fresh:  # searched afresh one step short
        _plan(DEEP, memo=True, retry_budget=need - 1)
    MS._mixed_plan.cache_clear()
    MS.mixed_staircase_gait(SMALL, DEEP, TREAD, retry_budget=need)  # found and cached again
    with pytest.raises(PlanRefused) as cached:  # the cached plan, one step short: refused, not returned
        MS.mixed_staircase_gait(SMALL, DEEP, TREAD, retry_budget=need - 1)
    assert str(cached.value) == str(fresh.value)
    assert f"budget of {need - 1} simulated steps (retry_budget)" in str(cached.value)
    _same_plan(MS.mixed_staircase_gait(SMALL, DEEP, TREAD, retry_budget=need), plan)  # enough: the plan


def test_a_plan_inside_a_plan_has_its_own_record_and_counts_against_both():
    with MB.budgeted(10) as outer:
        MB.begin("deep", (False, False, True), [-0.02], [{}])
        MB.draw(4, 1)
        with MB.budgeted(None) as inner:
            assert MB.current() is inner and inner.parent is outer
            MB.begin("plain", (False, False, False), [0.05], [{}])
            MB.draw(3, 0)  # the inner plan's plain search: counted, draws nothing
            MB.begin("paced", (True, False, False), [0.05], [{}])
            MB.draw(5, 2)
            with pytest.raises(MB.BudgetSpent) as spent:  # the outer budget's, 4 + 5 + 2 > 10
                MB.draw(2, 3)
            assert spent.value.args[0] is outer
        assert MB.current() is outer
        assert outer.searches[-1]["search"] == "deep" and outer.searches[-1]["reach"] == 1  # its own record
        assert inner.reached == 0 and inner.start == {} and inner.spent == 7
        assert outer.spent == 11 and outer.by == {"deep": 4, "plain": 3, "paced": 7}
    assert MB.current() is None


def test_each_thread_has_its_own_plan_under_way():
    seen = []
    with MB.budgeted(5) as b:
        t = threading.Thread(target=lambda: seen.append(MB.current()))
        t.start()
        t.join()
        assert MB.current() is b
    assert seen == [None]


def test_a_build_is_kept_for_its_plan_only_and_read_only():
    """A candidate step built twice with equal arguments inside one plan is built once (its arrays shared
    and read-only, each caller its own table object); a build that failed fails again with the same words;
    outside a plan (or in the next plan) it is built afresh, and equal to the kept one."""
    from bipedlab.gaits import tzafestas as TZ

    plan = MS.mixed_staircase_gait(SMALL, (-0.02, -0.02), TREAD)
    th, dth = np.array(plan.theta0), np.array(plan.dtheta0)
    with MB.budgeted(None) as b:
        a = TZ.descent_step(SMALL, -0.02, th, dth, tread=TREAD)
        again = TZ.descent_step(SMALL, -0.02, th.copy(), dth.copy(), tread=TREAD)
        assert b.rebuilt == 1 and len(b.builds) == 1  # built once: the same arrays, a new object (an
        assert again is not a and again.coefficients is a.coefficients  # identity may tell candidates apart)
        assert TZ.descent_step(SMALL, -0.02, th, dth, tread=TREAD, step_time=0.41) is not a  # another key
        with pytest.raises(ValueError, match="read-only"):
            a.coefficients[0, 0, 0] = 1.0
        with pytest.raises(ValueError) as e1:
            TZ.descent_step(SMALL, -0.02, th, dth, tread=TREAD, swing_knee=-1.0)
        with pytest.raises(ValueError) as e2:
            TZ.descent_step(SMALL, -0.02, th, dth, tread=TREAD, swing_knee=-1.0)
        assert str(e1.value) == str(e2.value) and b.rebuilt == 2
    fresh = TZ.descent_step(SMALL, -0.02, th, dth, tread=TREAD)  # no plan under way: built afresh
    assert fresh is not a and fresh.coefficients.flags.writeable
    assert np.array_equal(fresh.knots, a.knots) and np.array_equal(fresh.coefficients, a.coefficients)


def test_the_memo_is_freed_when_its_plan_ends(monkeypatch):
    """A plan's memo (up to MEMO_BYTES of results, and every build) lives only while its plan is under way:
    once the plan ends no kept simulation is reachable (its weak reference dies), only the counts stay; the
    staircase's record of what the retries needed keeps the first refusal's words, not the exception."""
    import gc
    import weakref

    kept_results = []
    real = MB.Budget.keep

    def keep(self, key, outcome):
        kept_results.extend(weakref.ref(x) for x in outcome if hasattr(x, "impacts"))
        return real(self, key, outcome)

    monkeypatch.setattr(MB.Budget, "keep", keep)
    _plan(DEEP, memo=True)
    b = MB.LAST[0]
    assert kept_results and b.spent > 0 and b.rebuilt > 0 and sum(b.repeats.values()) > 0  # the counts stay
    assert not b.memo and b.memo_bytes == 0 and not b.builds
    gc.collect()
    assert [r for r in kept_results if r() is not None] == []
    (needed,) = MB._NEEDED.values()
    assert needed == (b.spent, str(b.first)) and isinstance(needed[1], str)


def test_a_kept_failure_is_raised_again_without_the_frames_it_was_raised_through():
    """A build that failed is kept without its traceback (which holds every frame it was raised through,
    and grew with each raise again), and raised again to each caller with only the frames above it."""
    from bipedlab.gaits import tzafestas as TZ

    plan = MS.mixed_staircase_gait(SMALL, (-0.02, -0.02), TREAD)
    th, dth = np.array(plan.theta0), np.array(plan.dtheta0)

    def depth(tb):
        n = 0
        while tb is not None:
            n, tb = n + 1, tb.tb_next
        return n

    depths, words = [], set()
    with MB.budgeted(None) as b:
        for _ in range(3):
            with pytest.raises(ValueError) as e:
                TZ.descent_step(SMALL, -0.02, th, dth, tread=TREAD, swing_knee=-1.0)
            depths.append(depth(e.value.__traceback__))
            words.add(str(e.value))
        ((ok, kept),) = b.builds.values()
        assert not ok and kept.__traceback__ is not None  # the last raise's own frames only, until the next
    assert len(set(depths)) == 1 and len(words) == 1 and b.rebuilt == 2


def test_a_state_s_linear_system_is_kept_by_the_model_s_value():
    """The tzafestas caches of a state's affine map (the static reaction, the lifting step) key the model by
    value and keep it: a model of another gravity at the same state gets its own map, the one computed
    afresh, and an equal model's copy the same."""
    import dataclasses

    from bipedlab.gaits import tzafestas as TZ

    plan = MS.mixed_staircase_gait(SMALL, (-0.02, -0.02), TREAD)
    th, dth = np.array(plan.theta0), np.array(plan.dtheta0)
    R = np.eye(len(th))
    other = dataclasses.replace(SMALL, gravity=9.0)
    for cache, compute, accels in ((TZ._STATIC_SYSTEMS, TZ._static_system, TZ._static_reaction_accels),
                                   (TZ._LIFTING_SYSTEMS, TZ._lifting_system, TZ._lifting_accels)):
        a, b = accels(SMALL, R, th, dth), accels(other, R, th, dth)
        assert not np.array_equal(a, b)
        assert any(k[0].x is other for k in cache)  # the key keeps the model (its id is never reused)
        for model in (SMALL, other, dataclasses.replace(other)):
            got = TZ._kept_system(cache, compute, model, R, th, dth)
            for x, y in zip(got, compute(model, R, th, dth), strict=True):
                assert np.array_equal(x, y)
        cache.clear()
        TZ._ACCELS.clear()  # and the solutions kept (D107)
        np.testing.assert_array_equal(accels(other, R, th, dth), b)  # computed again: the same


# -- slow: the costliest refusal measured and the retried plan that spends most -----------------------


@pytest.mark.slow
def test_a_100_step_refusal_stops_within_its_budget_of_new_simulations():
    """100 uniform descents to -0.05 m at seed 2 (D90: refused, the joint retry's budget spent, ~75 s of
    CPU): the retries simulate at most the budget anew (a step past it), whatever they recall, and the
    refusal is the plain search's with the clause."""
    rises = MS.random_staircase("tzafestas-small", TREAD, 100, seed=2, deepest=-0.05)
    with pytest.raises(PlanRefused) as err:
        _plan(rises, memo=True)
    b = MB.LAST[0]
    assert b.limit == MB.limit_for(100) and b.spent <= b.limit + len(rises)
    assert sum(v for k, v in b.by.items() if k != "plain") == b.spent  # only the new ones counted
    assert sum(b.repeats.values()) > 0
    assert str(err.value).startswith(str(b.first))


@pytest.mark.slow
def test_the_retried_plan_that_spends_most_is_found_under_the_default_budget_and_walks():
    """50 uniform descents at seed 6 (the deep retry, D81/D90): of the retried plans measured for D97 the
    one that spends most anew a stair (docs/decisions.md D97); planned under the default budget, it walks
    clean on the trajectory (test_stair_designs._check_walk)."""
    from test_stair_designs import _check_walk, _mixed

    rises = MS.random_staircase("tzafestas-small", TREAD, 50, seed=6, deepest=-0.0475)  # D97's staircase
    _plan(rises, memo=True)
    b = MB.LAST[0]
    assert 0 < b.spent <= b.limit == MB.limit_for(50)
    assert 3 * b.limit >= 4 * b.spent  # the budget leaves a third more than it spends (D89's rule)
    _check_walk(_mixed(rises), rises)


def test_the_retries_logs_keep_only_their_latest_entries():
    """The retries' module logs (for the benchmarks) are bounded: a sweep's worker plans thousands of
    staircases, and a list appended at every retried plan grew without end."""
    from collections import deque

    from bipedlab.gaits import _mixed_cross as MX
    from bipedlab.gaits import _mixed_jump as MJ
    from bipedlab.gaits import _mixed_transit as MT

    logs = {"RETRIED": MT.RETRIED, "CROSSED": MX.CROSSED, "cross SEARCHED": MX.SEARCHED,
            "NEXT_FOUND": MX.NEXT_FOUND, "JUMPED": MJ.JUMPED, "jump SEARCHED": MJ.SEARCHED}  # fmt: skip
    for name, log in logs.items():
        assert isinstance(log, deque) and log.maxlen == MT.LOG_LENGTH, name


# -- D128 (keptspeed): the memo's keys, copies and freezes made cheaper; the searched tier's tries kept --


def _d97_key(x):
    """The build key of D97-D121 (``_mixed_budget._exact`` before D128, written out here as the reference):
    each float by its hex, each value tagged by its type's name, a dict's entries sorted."""
    t = type(x)
    if isinstance(x, np.ndarray):
        return ("array", x.dtype.str, x.shape, x.tobytes())
    if isinstance(x, (float, np.floating)):
        return (t.__name__, float(x).hex())
    if isinstance(x, (tuple, list)):
        return (t.__name__, tuple(_d97_key(v) for v in x))
    if isinstance(x, dict):
        return ("dict", tuple(sorted((k, _d97_key(v)) for k, v in x.items())))
    return (t.__name__, x)


def test_the_build_keys_are_equal_exactly_where_d97_s_were():
    """Every pair of a set of awkward arguments (signed zeros, NaNs, one ulp apart, 1 / 1.0 / True, numpy
    scalars, arrays of other dtypes and shapes, tuples and lists, dicts in another order, nested) has equal
    keys exactly where the hex-per-float keys of D97 were equal."""
    nan = float("nan")
    a = np.array([0.5, -0.0])
    values = [0.5, np.nextafter(0.5, 1.0), 0.0, -0.0, nan, -nan, float("inf"), 1, 1.0, True,
              np.float64(0.5), np.float64(0.0), np.float64(-0.0), np.float32(0.5), None, "a", a, a.copy(),
              np.array([0.5, 0.0]), a.astype(np.float32), a.reshape(2, 1), (0.5, 1.0), [0.5, 1.0],
              (0.5, -0.0), (0.5, (1.0, a)),
              {"x": 0.5, "y": (0.0, 1.0)}, {"y": (0.0, 1.0), "x": 0.5}, {"x": 0.5, "y": (-0.0, 1.0)},
              {"x": np.float64(0.5), "y": (0.0, 1.0)}, {"x": 1, "y": (0.0, 1.0)}]  # fmt: skip
    for i, u in enumerate(values):
        for j, v in enumerate(values):
            assert (MB._exact(u) == MB._exact(v)) == (_d97_key(u) == _d97_key(v)), (i, j)
            if MB._exact(u) == MB._exact(v):
                assert hash(MB._exact(u)) == hash(MB._exact(v))
    assert MB._exact((SMALL, 0.5)) == MB._exact((SMALL, 0.5)) != MB._exact((SMALL, 0.25))


def test_a_kept_build_s_copy_is_copy_copy_s_and_its_freeze_reaches_every_array():
    """``_fresh`` copies each gaits dataclass as ``copy.copy`` would (its fields' objects, its arrays
    shared), a class that customises its copy by its own ``__copy__``; ``_freeze`` makes every array it
    reaches read-only, and leaves anything that is not a gait's (a model) alone."""
    import copy as copy_module
    import dataclasses

    plan = MS.mixed_staircase_gait(SMALL, (-0.02, -0.02), TREAD)
    with MB.budgeted(None):
        from bipedlab.gaits import tzafestas as TZ

        g = TZ.stair_gait(SMALL, 0.05, tread=TREAD)
    y = MB._fresh(g)
    assert y is not g and y.reference is not g.reference
    assert all(a is not b for a, b in zip(y.reference.tables, g.reference.tables, strict=True))
    gaits = "bipedlab.gaits"
    for new, old in [(y, g), (y.reference, g.reference), *zip(y.reference.tables, g.reference.tables,
                                                               strict=True)]:  # fmt: skip
        ref = copy_module.copy(old)
        assert type(new) is type(old) and new.__dict__.keys() == ref.__dict__.keys()
        for k, v in ref.__dict__.items():  # the same objects, but for the gaits' own, copied in turn
            w = new.__dict__[k]
            if type(v).__module__.startswith(gaits):
                assert w is not v and type(w) is type(v), k
            elif isinstance(v, tuple):
                assert len(w) == len(v) and all(p is q or type(q).__module__.startswith(gaits) and p is not q
                                                for p, q in zip(w, v, strict=True)), k  # fmt: skip
            else:
                assert w is v, k
    assert y.reference.tables[1].coefficients is g.reference.tables[1].coefficients
    copied = []

    @dataclasses.dataclass(frozen=True)
    class Custom:
        def __copy__(self):
            copied.append(self)
            return Custom()

    Custom.__module__ = "bipedlab.gaits.test"  # a gait's class that copies itself its own way
    c = Custom()
    assert MB._fresh(c) is not c and copied == [c]
    fresh = MS.mixed_staircase_gait(SMALL, (-0.02, -0.03), TREAD)  # no plan under way: writeable arrays
    table = type(plan.reference.tables[1])(np.array(fresh.reference.tables[1].knots),
                                           np.array(fresh.reference.tables[1].coefficients))
    shared = np.zeros(3)
    model_array = np.ones(2)

    class Model:  # not a gait's: left as it is
        x = model_array

    MB._freeze((table, [shared, (shared,)], Model()), set())
    assert not table.knots.flags.writeable and not table.coefficients.flags.writeable
    assert not shared.flags.writeable and model_array.flags.writeable


def test_a_kept_try_is_drawn_as_ever_and_a_resumed_retry_s_is_a_repeat(monkeypatch):
    """The searched tier's tries (D128): kept in the plan; a kept try is counted as the simplex counts a
    try (a step of the budget: the count of a plan that never stopped as before), except once the stopped
    retries are resumed (D120), where it is a repeat; the memo of tries is bounded (TRIES_KEPT)."""
    monkeypatch.setattr(MB, "TRIES_KEPT", 2)
    with MB.budgeted(100) as b:
        b.search = "transit"
        assert MB.tried("a") is None and b.spent == 1  # not tried: drawn
        MB.keep_try("a", (0.5, True))
        assert MB.tried("a") == (0.5, True) and b.spent == 2 and not b.repeats  # kept: drawn still
        b.resumed = True
        assert MB.tried("a") == (0.5, True) and b.spent == 2 and b.repeats == {"transit": 1}
        assert MB.tried("b") is None and b.spent == 3
        MB.keep_try("b", (-1.5, False))
        MB.keep_try("c", (0.1, False))  # past TRIES_KEPT: the memo of tries starts afresh
        assert set(b.tries) == {"c"} and b.tries_recalled == 2
    assert b.tries == {}  # freed with its plan


def test_the_searched_tier_s_kept_tries_find_what_its_fresh_ones_found(monkeypatch):
    """The searched tier (D83) run twice from one state inside one plan: the second run's tries are all
    kept ones (no simulation), drawn from the budget as the first run's were, and it returns the same
    clean transitions, bit for bit; resumed (D120), they draw nothing."""
    import bipedlab.sim as sim
    from bipedlab.gaits import _mixed_transit as MT
    from bipedlab.gaits import stair_designs as SD
    from test_mixed_transitions import _state_on_top

    rises = (0.11, 0.11, -0.06, -0.06)  # test_mixed_transitions: no posed transition is clean here
    state, outputs = _state_on_top(rises[:2])
    designs = [SD.stair_design(SMALL.name, r, TREAD, bands=False) for r in rises]
    real, runs = sim.simulate, [0]

    def counted(*a, **kw):
        runs[0] += 1
        return real(*a, **kw)

    monkeypatch.setattr(sim, "simulate", counted)

    def search():
        MT._searches[0] = 0
        MT._step_searches.clear()
        found = MT.searched_steps(SMALL, rises, TREAD, designs, 2, state.theta, state.dtheta, 0.0, state,
                                  outputs)  # fmt: skip
        return [(t.knots.tobytes(), t.coefficients.tobytes()) for t in found]

    with MB.budgeted(None) as b:
        b.search = "transit"
        first, n, sims = search(), b.spent, runs[0]  # n tries, each drawn (those whose build failed too)
        again = b.tries_recalled  # the simplex's own repeats of a vertex: kept, and drawn
        assert first and 0 < sims <= n - again and not b.repeats
        assert search() == first and runs[0] == sims  # no simulation: every try kept
        assert b.spent == 2 * n and b.tries_recalled == again + n and not b.repeats  # each drawn, as ever
        b.resumed = True
        assert search() == first and runs[0] == sims and b.spent == 2 * n and b.repeats == {"transit": n}


def test_only_the_resumed_retries_count_their_kept_tries_as_repeats():
    """D131 (review8): ``_resumed`` marks the plan's budget as resuming only while the stopped retries run;
    the sign-joint retry that follows a refused resume (D127) draws its kept tries from the budget, as
    :meth:`~bipedlab.gaits._mixed_budget.Budget.tried` documents for any retry not resumed."""
    first = PlanRefused("the plain search's refusal")
    seen = []

    def stopped_retry():
        seen.append(MB.current().resumed)
        raise PlanRefused("the resumed retry's refusal")

    with MB.budgeted(100) as b:
        b.stopped.append((3, 0, "transit", (stopped_retry, (0, {}))))
        with pytest.raises(PlanRefused) as got:
            MS._resumed(first)
        assert got.value is first and seen == [True]  # resuming while the stopped retry ran
        assert b.resumed is False
        b.search = "signjoint"
        MB.keep_try("a", (0.5, True))
        assert MB.tried("a") == (0.5, True) and b.spent == 1 and not b.repeats  # drawn, not a repeat
