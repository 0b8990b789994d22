"""A mixed staircase either plans or is refused before the walk, naming the step and why (docs/decisions.md
D67 (mixedfix)): no raw error from deep inside the candidate search ("dtheta must be finite" from a cycle
search, D63; a posture, a touchdown or a simulation that fails from an unusual post-impact state).

The refusal is the planner's (:class:`bipedlab.planning.PlanRefused`, a ValueError: exit 2 on the command
line) and names the staircase, the step, the rises it joins and the tabulated range. Where the search
cannot reach a failing path from a real staircase (every short staircase of the sweep plans or is refused
today), the failure is injected into the candidate builder or the step simulation, the way an unusual
state makes it fail, and the plan must still plan or refuse in those words."""

import json

import pytest

from bipedlab import models
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.planning import PlanRefused

SMALL = models.get("tzafestas-small")
TREAD = 0.362
RANGE = "tzafestas-small at mu = 0.66 (climbs 0-0.11 m, descends 0 to -0.07 m at tread 0.362 m)"


@pytest.fixture(autouse=True)
def _fresh_plans():
    """Each test plans anew (the plans are cached by staircase; an injected failure must be reached)."""
    MS._mixed_plan.cache_clear()
    yield
    MS._mixed_plan.cache_clear()


def _refused(rises, tread=TREAD, model=SMALL):
    with pytest.raises(PlanRefused) as err:
        MS.mixed_staircase_gait(model, rises, tread)
    return str(err.value)


def test_the_reported_staircase_is_refused_naming_the_step():
    """``--stair-height=-0.03,-0.05,-0.03`` (D63's report: "dtheta must be finite" on main before it) was
    refused naming step 2 (D67); since D73 (the wide tier) it plans, and since D81 (the deep tier) so does
    the same shape with a 7 cm middle stair (tests/test_mixed_deep.py walks it), and since D83 the 10 cm
    climbs onto -0.05 m. A staircase still refused (a jump up by 10 cm from a 1 cm climb trips, D99; D83's
    7 cm climb onto -0.07 m walks since D115) is refused naming the step, the two rises it joins and the
    range."""
    assert len(MS.mixed_staircase_gait(SMALL, (-0.03, -0.05, -0.03), TREAD).reference.tables) == 3
    msg = _refused((0.01, 0.11, -0.02, -0.02))
    assert msg.startswith("mixed staircase 0.01, 0.11, -0.02, -0.02: step 1 (onto a rise of 0.11 m from one "
                          "of 0.01 m)")  # fmt: skip
    assert RANGE in msg and "must be finite" not in msg


def test_the_reported_staircase_on_the_command_line_exits_2(capsys):
    from bipedlab import cli

    rc = cli.main(["walk", "--terrain", "stairs", "--stair-height=0.01,0.11,-0.02,-0.02", "--steps", "4"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "step 1 (onto a rise of 0.11 m" in err and "Traceback" not in err and "must be finite" not in err
    # the uniform range it names is wider than where mixed staircases were verified: that region too
    (_, _), (up_lo, up_hi) = MS.MIXED_REGION[("tzafestas-small", 362)]
    assert "both signs are verified at random over" in err
    assert f"{up_lo:g}-{up_hi:g} m up (MIXED_REGION" in err


def _failing_simulate(monkeypatch, fails):
    """bipedlab.sim.simulate raising as a non-finite post-impact state makes it (InitialState's boundary
    check) for the one-step simulations that ``fails(initial)`` picks; the rest as they are."""
    import bipedlab.sim as sim

    real = sim.simulate

    def simulate(model, controller, *, initial, steps, **kw):
        if steps == 1 and fails(initial):
            raise ValueError("dtheta must be finite")
        return real(model, controller, initial=initial, steps=steps, **kw)

    monkeypatch.setattr(sim, "simulate", simulate)


def test_no_simulable_candidate_is_refused_naming_the_step(monkeypatch):
    """Every candidate of step 1 fails to simulate: refused at step 1, the error named, not raised raw."""
    _failing_simulate(monkeypatch, lambda s: s.foot[0] > 0.0)  # every step after the starting one
    msg = _refused((-0.01, -0.02))
    assert msg.startswith("mixed staircase -0.01, -0.02: step 1 (onto a rise of -0.02 m from one of -0.01 m) "
                          "has no step to try")  # fmt: skip
    assert "ValueError: dtheta must be finite" in msg and RANGE in msg


def test_a_failing_starting_step_is_refused_at_step_0(monkeypatch):
    _failing_simulate(monkeypatch, lambda s: s.foot[0] == 0.0)
    msg = _refused((0.08, 0.05))
    assert msg.startswith("mixed staircase 0.08, 0.05: step 0 (onto a rise of 0.08 m from one of 0 m) has no "
                          "step to try")  # fmt: skip


@pytest.mark.parametrize("builder", ["descent_step", "stair_gait"])
def test_a_failing_candidate_builder_skips_the_candidate(monkeypatch, builder):
    """The re-anchored step of the stair's own design raising (no posture from this state; on the code
    before D67 the error left the plan raw): the plan goes on with the other candidates and plans, or
    refuses naming step 1."""
    import sys

    from bipedlab.gaits import tzafestas

    rises = (-0.02, -0.03) if builder == "descent_step" else (0.08, 0.07)
    real, failed = getattr(tzafestas, builder), []

    def failing(*a, **kw):
        if sys._getframe(1).f_code.co_name == "_step_candidates":  # the own design's re-anchored step
            failed.append(1)
            raise ValueError("no touchdown posture")
        return real(*a, **kw)

    monkeypatch.setattr(tzafestas, builder, failing)
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)
    except PlanRefused as err:
        assert str(err).startswith(f"mixed staircase {rises[0]:g}, {rises[1]:g}: step 1")
    else:
        assert len(plan.reference.tables) == len(rises)
    assert failed  # the failure was reached


@pytest.mark.slow
@pytest.mark.parametrize("quick", [True, False])
def test_the_sweep_of_short_staircases_plans_or_refuses(quick, tmp_path):
    """The seeded sweep of D67 (benchmarks/mixed_refusals.py): short staircases (2-4 stairs) over both
    bipeds' tabulated rises of both signs, their midpoints and just outside the ranges; every one plans or
    is refused in the planner's words (never another error)."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).parents[1] / "benchmarks" / "mixed_refusals.py"
    spec = importlib.util.spec_from_file_location("mixed_refusals", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    out = tmp_path / "sweep.jsonl"
    counts = bench.main(["--seed", "1", "--per-model", "6" if quick else "150", "--out", str(out)])
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert rows and counts["raw"] == 0, [r for r in rows if r["kind"] == "raw"]
    assert counts["plans"] > 0 and counts["refused"] > 0


def test_a_missing_design_cycle_is_searched_once(monkeypatch):
    """A design cycle that does not exist is searched once (D67): the cycle cache keeps no failures, and
    a 4-stair plan at tread 0.42 m asked the same missing cycle for 40 s of CPU."""
    from bipedlab.gaits import tzafestas

    calls = []

    def no_cycle(*key):
        calls.append(key)
        raise ValueError("g(omega) > omega: no periodic step")

    monkeypatch.setattr(tzafestas, "_cycle_found", no_cycle)
    SD._NO_CYCLE.clear()
    opts = SD.stair_design("tzafestas-small", -0.02, TREAD)
    for _ in range(3):
        with pytest.raises(ValueError, match="no periodic step"):
            MS._design_cycle(SMALL, -0.02, TREAD, opts)
    assert len(calls) == 1
    SD._NO_CYCLE.clear()


@pytest.mark.slow
def test_the_slow_staircase_at_tread_042_plans_in_seconds():
    """(-0.03, 0.065, -0.015, -0.045) at tread 0.42 m: 39.9 s of CPU before D67 (the missing cycle asked
    again and again), about 3.5 s now, and it plans."""
    import time

    t = time.process_time()
    plan = MS.mixed_staircase_gait(SMALL, (-0.03, 0.065, -0.015, -0.045), 0.42)
    assert len(plan.reference.tables) == 4 and time.process_time() - t < 30.0


def test_a_climb_neighbour_without_a_design_is_skipped(monkeypatch):
    """A climb's neighbouring shapes (the step before's design rise, halfway to it, the rows about its own)
    where one has no design (an own biped's rows designed more than 1 cm apart, D102) are skipped: the
    others are still returned, as a descent's neighbours are, instead of the ValueError refusing the plan."""
    model = SMALL
    rises, tread = (0.06, 0.08), TREAD
    design_rises = MS._design_rises(rises, MS._junctions(model.name, tread))
    designs = [MS.stair_design(model.name, r, tread, bands=False) for r in design_rises]
    gait = MS._gait(model, rises[1], tread, designs[1], 1)
    th, dth = gait.theta0, gait.dtheta0  # a plausible post-impact state: the design gait's start
    full = MS._neighbour_steps(model, rises, tread, design_rises, designs, 1, th, dth, 1.5)
    real, halfway = MS.stair_design, round(0.5 * (design_rises[0] + design_rises[1]), 3)
    assert halfway not in MS.tabulated(model.name, tread)  # a shape of its own, no table row

    def missing_halfway(name, rise, *a, **kw):
        if abs(rise - halfway) < 1e-9:
            raise ValueError(f"rise {halfway} m falls in a gap of the designs")
        return real(name, rise, *a, **kw)

    monkeypatch.setattr(MS, "stair_design", missing_halfway)
    fewer = MS._neighbour_steps(model, rises, tread, design_rises, designs, 1, th, dth, 1.5)
    assert 0 < len(fewer) < len(full)
