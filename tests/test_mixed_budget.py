"""One budget over the retries of a refused mixed plan, in simulated steps (docs/decisions.md D89 (budget),
bipedlab.gaits._mixed_budget): every retry draws from it; spent, the plan is refused with the plain search's
refusal and a clause naming the budget; a plan that no retry's budget stops is the plan it was.

The walks are checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import re

import numpy as np
import pytest

from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

#: Refused by the plain search at step 2 (-0.07 -> -0.02 m, the foot slips), planned by the deep retry
#: (tests/test_mixed_deep.py): ~0.4 s of CPU.
DEEP = (-0.02, -0.07, -0.02)
NAME = "tzafestas-small"
FIRST = "mixed staircase -0.02, -0.07, -0.02: step 2 (onto a rise of -0.02 m from one of -0.07 m)"


@pytest.fixture(autouse=True)
def _fresh_plans():
    """Each test plans anew (a plan found is cached by staircase, whatever budget found it; what its retries
    needed is kept too, D97 (refusefast))."""
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()
    yield
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()


def _plan(rises, **kw):
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()
    return MS.mixed_staircase_gait(SMALL, rises, TREAD, **kw)


def _tables_equal(a, b):
    ts = np.linspace(0.0, 1.0, 41)
    assert len(a.reference.tables) == len(b.reference.tables)
    for x, y in zip(a.reference.tables, b.reference.tables, strict=True):
        assert x.duration == y.duration
        for t in ts * x.duration:
            for u, v in zip(x(t), y(t), strict=True):
                assert np.array_equal(np.asarray(u), np.asarray(v))


def test_the_retries_count_deterministically_and_a_budget_one_short_refuses_with_the_first_words():
    plan = _plan(DEEP)  # the default budget
    used = dict(MB.LAST[0].by)
    assert set(used) == {"plain", "deep"} and MB.LAST[0].spent == used["deep"] > 0
    again = _plan(DEEP, retry_budget=10**9)  # as before the budget: no limit
    assert dict(MB.LAST[0].by) == used  # the same count, planned twice
    _tables_equal(plan, again)  # and the same plan, bit for bit
    exact = _plan(DEEP, retry_budget=used["deep"])  # exactly what it needs: planned
    _tables_equal(plan, exact)
    with pytest.raises(PlanRefused) as err:
        _plan(DEEP, retry_budget=used["deep"] - 1)
    msg = str(err.value)
    with pytest.raises(PlanRefused) as plain:
        MS._mixed_search(SMALL, DEEP, TREAD, False)  # the plain search alone (no budget under way)
    assert msg.startswith(FIRST) and msg.startswith(str(plain.value) + "; ")  # its refusal, step and reason
    assert f"budget of {used['deep'] - 1} simulated steps (retry_budget)" in msg
    assert MB.LAST[0].spent == used["deep"]  # stopped at the step past the budget
    with pytest.raises(PlanRefused, match=r"budget of 0 simulated steps"):
        _plan(DEEP, retry_budget=0)


def test_the_climbs_retry_draws_from_the_same_budget():
    """A 1 cm walk of low climbs refused by the plain search and planned by the paced climbs' retry
    (tests/test_mixed_climbs.py, LOW_WALK): with a budget too small for that retry, refused with the
    plain search's words and the clause; the deep or transit retries never ran (one sign, climbs)."""
    rises = MS.random_staircase(NAME, TREAD, 10, seed=2, sign=1, step=0.01, lowest=0.01)
    with pytest.raises(PlanRefused) as err:
        _plan(rises, retry_budget=50)
    b = MB.LAST[0]
    assert set(b.by) <= {"plain", "junction", "paced", "stopped"} and b.spent == 51
    assert str(err.value) == f"{b.first}; its retries were stopped when they had spent their budget of 50 " \
        "simulated steps (retry_budget)"


def test_without_the_budget_clause_a_refusal_reads_as_before():
    """A staircase every retry refuses within the budget: the first refusal, no clause. (0.01, 0.11, -0.02,
    -0.02): a jump up by 10 cm from a 1 cm climb trips (D99), its retries refused after 96 new simulated steps
    of 4000 (~0.3 s of CPU). (0.07, 0.07, -0.07, -0.07) walks since D115 (deepmix), (-0.01, -0.01, 0.11,
    0.11), the grid's last refusal (~10 s), since D123 (gridlast)."""
    with pytest.raises(PlanRefused) as err:
        _plan((0.01, 0.11, -0.02, -0.02))
    assert "budget" not in str(err.value)
    assert str(err.value).startswith("mixed staircase 0.01, 0.11, -0.02, -0.02: step 1 (onto a rise of 0.11")
    assert 0 < MB.LAST[0].spent <= MB.LAST[0].limit == MB.limit_for(4)


@pytest.mark.parametrize("bad", [-1, 1.5, "100", True, float("nan"), float("inf")])
def test_a_bad_budget_is_refused_naming_the_field(bad):
    with pytest.raises(ValueError, match=r"retry_budget") as err:
        MS.mixed_staircase_gait(SMALL, DEEP, TREAD, retry_budget=bad)
    assert repr(bad) in str(err.value)
    assert not isinstance(err.value, PlanRefused)  # refused at the boundary, before any plan


def test_the_budget_from_a_config_file_on_the_command_line(tmp_path, capsys):
    from bipedlab import cli

    cfg = tmp_path / "walk.toml"
    text = 'model = "tzafestas-small"\nterrain = "stairs"\nstair_height = [-0.02, -0.07, -0.02]\nsteps = 3\n'
    cfg.write_text(text + "[gait_options]\nretry_budget = 10\n")
    assert cli.main(["walk", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert FIRST in err and "budget of 10 simulated steps (retry_budget)" in err and "Traceback" not in err
    cfg.write_text(text + "[gait_options]\nretry_budget = -3\n")
    assert cli.main(["walk", "--config", str(cfg)]) == 2
    assert "retry_budget must be >= 0 simulated steps, got -3" in capsys.readouterr().err


def test_the_default_budget_scales_with_the_stairs_and_is_capped():
    assert MB.limit_for(1) == MB.RETRY_LEAST
    assert MB.limit_for(50) == min(max(50 * MB.RETRY_PER_STAIR, MB.RETRY_LEAST), MB.RETRY_MOST)
    assert MB.limit_for(10**6) == MB.RETRY_MOST
    assert MB.limit_for(20) <= MB.limit_for(50) <= MB.limit_for(100)


def test_a_refusal_at_the_starting_step_runs_no_retry(monkeypatch):
    """The starting step has no clean candidate: every retry starts from the same starting design (their
    tiers begin at step 1), so none runs (before D89 the climbs' retries simulated it again)."""
    import bipedlab.sim as sim

    real = sim.simulate

    def simulate(model, controller, *, initial, steps, **kw):
        if steps == 1 and initial.foot[0] == 0.0:
            raise ValueError("dtheta must be finite")
        return real(model, controller, initial=initial, steps=steps, **kw)

    monkeypatch.setattr(sim, "simulate", simulate)
    with pytest.raises(PlanRefused, match=r"step 0 \(onto a rise of 0.08 m from one of 0 m\) has no step"):
        _plan((0.08, 0.05))
    assert MB.LAST[0].spent == 0 and MB.LAST[0].by == {"plain": 1}


def test_a_search_that_would_repeat_a_refused_one_step_for_step_is_not_run():
    """The rule of _mixed_budget.begin: an earlier search with the same tiers, refused, whose design rises and
    designs agree at every step it simulated and the one after, is what a later one would repeat."""
    rises = [0.05, 0.06, 0.07, 0.08]
    d = [{"step_time": 0.5 + 0.01 * j} for j in range(4)]
    plain = (False, False, False)
    with MB.budgeted(1000) as b:
        assert MB.begin("plain", plain, rises, d) is None
        MB.draw(1, 0)
        MB.draw(1, 1)  # it simulated steps 0 and 1 (built 2), then was refused
        refusal = MB.noted(PlanRefused("refused at step 1"))
        assert MB.begin("junction", plain, rises, [*d[:3], {"step_time": 9.0}]) is refusal  # differs past 2
        assert b.skipped == ["junction"]
        assert MB.begin("junction", plain, rises, [*d[:2], {"step_time": 9.0}, d[3]]) is None  # at step 2
        assert MB.begin("junction", plain, [*rises[:2], 0.065, 0.08], d) is None  # a design rise at step 2
        assert MB.begin("paced", (True, False, False), rises, d) is None  # another tier
    assert MB.current() is None  # the budget ends with its plan


# -- slow: the refusals measured before the budget, and the retries' plans ----------------------------


@pytest.mark.slow
def test_the_seed_8_climbs_from_15mm_are_refused_within_the_budget():
    """50 uniform climbs from 0.015 m at seed 8, refused with the budget spent (D136: step 15). Until D142
    (highriser) this was seed 7's from 0.01 m, which plans since: before D89 every retry in turn (the
    junction designs, the paced climbs, the stopped design rises) ran to its own bound, 26166 simulated steps
    and ~100 s of CPU; D89: a retry that would repeat one before it is not run, the others stop at the
    budget; D97 (refusefast): the paced retry re-simulates much of the plain search's, recalled from the
    plan's memo and not counted, so it ends its search inside the budget and the refusal is the plain
    search's own."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=8, sign=1, lowest=0.015)
    with pytest.raises(PlanRefused) as err:
        _plan(rises)
    b = MB.LAST[0]
    assert b.limit == MB.limit_for(50) and b.spent <= b.limit + len(rises)
    assert sum(b.by.values()) <= b.by["plain"] + b.limit + len(rises) < 26166 / 2
    assert sum(b.repeats.values()) > 0  # the memo recalled what the retries repeated
    first = str(b.first)
    assert str(err.value) == first or str(err.value).startswith(first + "; its retries were stopped")
    words = re.escape(MS._words(rises))
    assert re.match(rf"mixed staircase {words}: step \d+ \(onto a rise of", first)


@pytest.mark.slow
@pytest.mark.parametrize("rises", [
    MS.random_staircase(NAME, TREAD, 50, seed=2, sign=1, step=0.01, lowest=0.01),  # the paced climbs
    MS.random_staircase(NAME, TREAD, 50, seed=7, step=0.01, deepest=-0.07),  # the deep retry
    (0.09, 0.09, -0.05, -0.05),  # the transit retry
], ids=["paced-walk-seed2", "deep-walk-seed7", "transit"])
def test_the_retries_plans_are_found_within_the_budget_and_walk(rises):
    _plan(rises)
    b = MB.LAST[0]
    assert 0 < b.spent <= b.limit  # a retry planned it, within the budget
    _check_walk(_mixed(rises), rises)
