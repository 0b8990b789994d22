"""What a new user meets at the planners' and the command line's boundary (D124): ``random_staircase``'s
seeds as numpy takes them, counts that are not whole numbers, the step planner built on a biped it does
not design steps for, and the command line's odd values."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.gaits.mixed_staircase import random_staircase
from test_sweep_cli import GOOD as SWEEP

SMALL = "tzafestas-small"


def test_a_seed_is_what_numpys_default_rng_takes():
    """An int, a SeedSequence of it and a Generator seeded with it draw the same staircase (numpy's
    ``default_rng`` convention); a Generator is drawn from, so a second call on it draws the stream's
    next staircase, which a fresh generator of the same seed reproduces."""
    a = random_staircase(SMALL, 0.362, 8, seed=3)
    assert random_staircase(SMALL, 0.362, 8, seed=np.random.SeedSequence(3)) == a
    g = np.random.default_rng(3)
    first, second = random_staircase(SMALL, 0.362, 8, seed=g), random_staircase(SMALL, 0.362, 8, seed=g)
    assert first == a and second != first
    h = np.random.default_rng(3)
    assert (random_staircase(SMALL, 0.362, 8, seed=h), random_staircase(SMALL, 0.362, 8, seed=h)) == (
        first, second)
    # a list of whole numbers is the entropy a SeedSequence pools, as default_rng([run, repeat]) reads it
    assert random_staircase(SMALL, 0.362, 8, seed=[3, 1]) == random_staircase(
        SMALL, 0.362, 8, seed=np.random.default_rng([3, 1]))
    assert random_staircase(SMALL, 0.362, 8, seed=(3, 1)) == random_staircase(SMALL, 0.362, 8, seed=[3, 1])
    # the sign=0 draws (flights, and one random walk of both signs) take a generator likewise
    for kw in ({"sign": 0}, {"sign": 0, "flight": None}):
        assert random_staircase(SMALL, 0.362, 8, seed=np.random.default_rng(5), **kw) == random_staircase(
            SMALL, 0.362, 8, seed=5, **kw)


def test_seed_none_draws_fresh_rises_inside_the_same_range():
    """``seed=None`` is fresh entropy (numpy's meaning): two calls draw two staircases (40 rises each, at
    the millimetre over the 4.5 cm range, -0.055 ... -0.01 m since D122: a coincidence is out of reach),
    both inside the range a seeded call draws from; the rises returned are the staircase's record."""
    a = random_staircase(SMALL, 0.362, 40, seed=None)
    b = random_staircase(SMALL, 0.362, 40, seed=None)
    assert a != b
    seeded = [r for s in range(20) for r in random_staircase(SMALL, 0.362, 40, seed=s)]
    lo, hi = min(seeded), max(seeded)
    assert all(lo <= r <= hi for r in a + b), (lo, hi, min(a + b), max(a + b))


@pytest.mark.parametrize("bad, kind", [("a", TypeError), (1.5, TypeError), (3.0, TypeError),
                                       (True, TypeError), ([], TypeError), ([1, 2.0], TypeError),
                                       ([1, -2], ValueError), (-1, ValueError)])
def test_a_bad_seed_is_named_with_what_is_accepted(bad, kind):
    with pytest.raises(kind) as err:
        random_staircase(SMALL, 0.362, 5, seed=bad)
    words = str(err.value)
    assert words.startswith("seed must be a non-negative integer (or a non-empty list of them), a numpy "
                            "SeedSequence or Generator, or None")
    assert words.endswith(f"got {bad!r}"), words


def test_a_whole_float_count_is_refused_saying_int():
    """``n=50.0`` is refused, as numpy refuses a float size (``rng.uniform(0, 1, 50.0)``), with the int to
    pass; 2.5 is refused without that hint (no whole number to name)."""
    words = r"n must be an integer, got 50\.0 \(a float, even a whole one, is not a count, as for numpy's "
    with pytest.raises(TypeError, match=words + r"sizes: pass int\(n\) = 50\)"):
        random_staircase(SMALL, 0.362, 50.0)
    with pytest.raises(TypeError) as err:
        random_staircase(SMALL, 0.362, np.float64(2.5))
    assert str(err.value) == f"n must be an integer, got {np.float64(2.5)!r}"  # numpy 1.26's repr: 2.5
    with pytest.raises(TypeError, match="numpy's sizes"):
        rng = np.random.default_rng(0)
        random_staircase(SMALL, 0.362, 5, flight=np.float64(3.0), sign=0, seed=rng)


# -- the step planner and the planned walks on a biped they are not for (D124) ----------------------------

WALKER = "examples/models/my-walker.json"  # a three-link walker of one's own (no base: walks as nothing)
HEAVY = "examples/models/heavy-torso-small.toml"  # tzafestas-small with a 5 % heavier torso
# (that the step planner plans a model file walking as tzafestas-small for its own dynamics, and the plan
# walks: tests/test_slopes.py's test_a_model_file_walks_its_bases_ramp_settings_planned_for_itself)


NO_KNEES = [("yang-kneeless", "What walks 'yang-kneeless': gait yang (flat)"),
            ("compass-gait", "gait passive-cycle (slope) under controller passive"),
            (WALKER, "'my-walker' walks as no catalogue biped: simulate it with a controller of your own")]


@pytest.mark.parametrize("name, walks", NO_KNEES)
def test_the_step_planner_refuses_a_biped_without_knees_naming_what_walks_it(name, walks, restore_registries):
    from bipedlab import models
    from bipedlab.planning import StepPlanner

    model = models.load(name) if name.endswith(".json") else models.get(name)
    with pytest.raises(ValueError) as err:
        StepPlanner(model)
    words = str(err.value)
    assert words.startswith("the step planner is for 5-link bipeds with knees and a torso"), words
    assert f"{model.name!r} has 3 links" in words and walks in words, words


def _my_rabbit():
    from bipedlab import models

    return models.from_mapping({"name": "my-rabbit", "base": "rabbit", "torso": {"mass": 21.0}})


@pytest.mark.parametrize("call", ["plan_walk", "plan_slope_walk", "plan_terrain_walk"])
def test_the_planned_walks_refuse_a_rabbit_of_ones_own_naming_its_base_and_its_gait(call, restore_registries):
    """A model of one's own walking as rabbit: refused before any work (the planned walks' settings and
    strides are the Tzafestas bipeds'), naming the model, its base, rabbit's own gait, and the step
    planner's periodic step (which designs rabbit's steps: the slow test below)."""
    from bipedlab.planning import plan_terrain_walk, plan_walk
    from bipedlab.planning.walk import plan_slope_walk
    from bipedlab.terrain import Slope

    model = _my_rabbit()
    f = {"plan_walk": lambda: plan_walk(model, rises=0.05, steps=2),
         "plan_slope_walk": lambda: plan_slope_walk(model, 0.02, steps=2),
         "plan_terrain_walk": lambda: plan_terrain_walk(model, Slope(0.0), steps=2)}[call]  # fmt: skip
    with pytest.raises(ValueError) as err:
        f()
    words = str(err.value)
    for part in ("is for the 5-link bipeds tzafestas-small and tzafestas-human (and model files walking as "
                 "them)",
                 "not 'my-rabbit' (walking as 'rabbit')",
                 "What walks 'my-rabbit', walking as rabbit: gait chevallereau-path (flat) under controller "
                 "time-scaling (bipedlab walk --model FILE; Scenario(model='my-rabbit'))",
                 "StepPlanner(model).design(rise, stride)"):  # fmt: skip
        assert part in words, words


@pytest.mark.parametrize("name", ["rabbit", HEAVY])
def test_a_biped_without_stair_rows_is_refused_the_mixed_planner_saying_how_to_make_them(name,
                                                                                          restore_registries):
    """Rabbit and a model file with no stair designs: the mixed staircase and the random staircase are
    refused as having no rows at any tread, naming how a biped of one's own gets them (before: "rise
    0.05 m is beyond rabbit", as if another rise would do)."""
    from bipedlab import models
    from bipedlab.gaits.mixed_staircase import mixed_staircase_gait

    model = models.load(name) if name.endswith(".toml") else models.get(name)
    for f, field in ((lambda: mixed_staircase_gait(model, (0.05, -0.02), 0.362), "model"),
                     (lambda: random_staircase(model.name, 0.362, 4), "model_name")):  # fmt: skip
        with pytest.raises(ValueError) as err:
            f()
        words = str(err.value)
        assert words.startswith(f"{field} {model.name!r}: a "), words
        none = f"none is tabulated for {model.name!r} at any tread (tabulated: tzafestas-human, tzafestas-"
        assert none + "small)" in words and "design_stairs and register_stair_designs" in words, words


@pytest.mark.slow
def test_the_step_planner_designs_a_rabbit_step_that_walks():
    """Rabbit (Chevallereau et al. 2004), a 5-link biped of the planner's structure: its level step of
    0.40 m is designed (torso vertical) and, tracked by computed torque on the exact model from the
    design's own post-impact state, walks 10 steps, each impact admissible, each foothold 0.40 m on
    (D124; ~10 s). At 0.30 m no step is admissible (the planner says so)."""
    from bipedlab import models
    from bipedlab.control.computed_torque import ComputedTorque, torso_vertical_outputs
    from bipedlab.gaits.reference import StepReference
    from bipedlab.planning import PlanRefused, StepPlanner
    from bipedlab.sim import simulate
    from bipedlab.sim.simulate import InitialState
    from bipedlab.terrain import Slope

    rabbit = models.get("rabbit")
    planner = StepPlanner(rabbit)
    d = planner.design(0.0, 0.4, torso=0.0)
    assert d.feasible, (d.binding, d.score)
    ct = ComputedTorque(rabbit, StepReference((d.table,) * 10), bandwidth=150.0,
                        outputs=torso_vertical_outputs(rabbit))  # fmt: skip
    start = InitialState(d.theta_plus, d.dtheta_plus, 0, (0.0, 0.0))
    r = simulate(rabbit, ct, initial=start, terrain=Slope(0.0), steps=10, mu=0.66, contact="record")
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 10, r.message
    assert len(r.impacts) == 10 and all(i.admissible for i in r.impacts)
    assert all(e.kind.name == "TOUCHDOWN" for e in r.events), r.events
    feet = np.unique(np.round(r.foot[:, 0], 3))
    np.testing.assert_allclose(np.diff(feet), 0.4, atol=2e-3)
    with pytest.raises(PlanRefused, match="no admissible step for rise 0.000 m at tread 0.300 m on rabbit"):
        planner.design(0.0, 0.3, torso=0.0)


# -- the command line's odd values (D124) ---------------------------------------------------------------


@pytest.mark.parametrize("argv, dest, value", [
    (["walk", "--terrain", "stairs", "--stair-height", "-0.05,0.05"], "terrain__stair_height", (-0.05, 0.05)),
    (["walk", "--terrain", "stairs", "--stair-height", "-5e-2"], "terrain__stair_height", -0.05),
    (["walk", "--terrain", "slope", "--slope", "-5e-2"], "terrain__slope", -0.05),
    (["models", "tzafestas-small", "--state", "-0.1,0.2,0,0.3,-0.2"], "state", "-0.1,0.2,0,0.3,-0.2"),
])  # fmt: skip
def test_a_value_beginning_with_a_minus_and_a_digit_is_a_value(argv, dest, value):
    """argparse (Python < 3.13) reads only ``-0.05`` and ``-5`` as negative numbers: a rise list that starts
    with a descent, an exponent or a state list was taken for an option ("expected one argument")."""
    from bipedlab.cli import build_parser

    assert getattr(build_parser().parse_args(argv), dest) == value


@pytest.mark.parametrize("argv", [["walk", "--out", "", "--steps", "1", "--quiet"],
                                  ["walk", "--out", " ", "--steps", "1", "--quiet"],
                                  ["study", "tzafestas-stairs", "--quick", "--out", ""]])  # fmt: skip
def test_an_empty_out_is_refused_not_the_default(argv, tmp_path, monkeypatch, capsys):
    """``--out ""`` wrote the walk into out/walk (the empty string read as "not given", and ``Path("")`` is
    the working directory): refused, exit 2, nothing written."""
    from bipedlab.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert "--out must not be empty" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []




@pytest.mark.parametrize("argv, option", [
    (["sweep", "s.toml", "--out", "", "--workers", "0", "--no-progress"], "--out"),
    (["sweep", "--plot", "s.csv", "--figures", ""], "--figures"),
    (["analyze", "path", "--out", ""], "--out"),
    (["analyze", "gait", "--out", ""], "--out"),
])  # fmt: skip
def test_an_empty_out_is_refused_by_sweep_and_analyze_too(argv, option, tmp_path, monkeypatch, capsys):
    """D125: ``sweep --out ""`` wrote its results into the default ``s.parquet``, ``--figures ""`` into
    ``s-figures`` and ``analyze path/gait --out ""`` ran with no output (the empty string read as "not
    given", as the walk's was before D124): refused, exit 2, nothing written, before any work."""
    from bipedlab.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SWEEP)  # two short runs (test_sweep_cli.GOOD)
    assert main(argv) == 2
    assert f"{option} must not be empty" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_an_empty_output_file_is_refused():
    from bipedlab import _paths

    with pytest.raises(ValueError, match="--out must not be empty"):
        _paths.check_output_file("", "--out")


@pytest.mark.parametrize("flag, text", [("--stair-count", "2.5"), ("--bump-seed", "1.5")])
def test_a_whole_number_option_says_so(flag, text, capsys):
    """A terrain's integer option given a fraction: "expected a whole number", not int()'s own words."""
    from bipedlab.cli import build_parser

    with pytest.raises(SystemExit) as err:
        build_parser().parse_args(["walk", flag, text])
    assert err.value.code == 2
    words = capsys.readouterr().err
    assert f"argument {flag}: invalid value '{text}': expected a whole number" in words, words
    assert "int()" not in words


def test_a_zero_rise_points_to_level_ground(tmp_path, capsys):
    from bipedlab.cli import main

    code = main(["walk", "--terrain", "stairs", "--stair-height", "0", "--steps", "1", "--quiet",
                 "--out", str(tmp_path / "x")])  # fmt: skip
    words = capsys.readouterr().err
    assert code == 2 and "got 0.0 (level ground: terrain 'flat', --terrain flat)" in words, words
