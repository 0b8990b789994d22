"""What a researcher's trial of the Python API tripped on, mended at the boundary (docs/decisions.md
D167 (apitrial)).

Each test is one call of the trial that gave a traceback from inside, a message naming no field, a
silent success or a silent NaN, and checks what it says or does now. None walks more than two steps,
so each takes well under a second (the fixed point of the default gait, once, about 0.2 s).
"""

from __future__ import annotations

import copy
import importlib
import pickle

import numpy as np
import pytest

from bipedlab import Scenario, export, models, simulate, viz
from bipedlab.control import (
    AdaptiveInverseDynamics,
    ComputedTorque,
    Passive,
    SlidingMode,
    SlotineLi,
    TimeScaling,
)
from bipedlab.control.path_tracking import PathTracking
from bipedlab.terrain import Flat, HeightFunction
from bipedlab.terrain_registry import register_terrain, unregister_terrain

POSTURE = [0.0, 0.25, 0.25, 0.2]


@pytest.fixture(scope="module")
def small():
    return models.get("tzafestas-small")


@pytest.fixture(scope="module")
def walk2():
    return Scenario(steps=2).run()


# -- models are data ---------------------------------------------------------------------------------
def test_a_model_pickles_and_deep_copies_after_its_engine_is_built(small, walk2):
    """A model, once its engine was built (any dynamics call), held the compiled library and could not
    be pickled or deep-copied ("Can't pickle local object 'CDLL.__init__.<locals>._FuncPtr'"), nor
    could a Result, which holds its model."""
    small.mass_matrix(np.zeros(5))
    back = pickle.loads(pickle.dumps(small))
    assert back == small and "engine" not in back.__dict__
    assert np.array_equal(back.mass_matrix(np.full(5, 0.1)), small.mass_matrix(np.full(5, 0.1)))
    assert copy.deepcopy(small) == small
    again = pickle.loads(pickle.dumps(walk2))
    assert again.status == walk2.status and np.array_equal(again.theta, walk2.theta)


def test_a_state_that_is_not_numbers_is_named(small):
    """``forward_dynamics("abc", ...)`` said numpy's "could not convert string to float: 'abc'"."""
    with pytest.raises(ValueError, match=r"theta must be 5 numbers, got 'abc' \(could not convert"):
        small.forward_dynamics("abc", np.zeros(5), np.zeros(4))
    with pytest.raises(ValueError, match=r"reference must be 4 numbers, got 'abc'"):
        ComputedTorque(small, "abc", bandwidth=10.0)


@pytest.mark.parametrize("path, words", [
    (5, "a model file's path must be a str or a Path, got int 5"),
    (b"walker.toml", "got bytes b'walker.toml'"),
    ({"base": "tzafestas-small"}, r"\(a dict of fields: models.from_mapping\)"),
])  # fmt: skip
def test_a_model_files_path_of_another_type_is_named(path, words):
    """``models.load(5)`` was pathlib's "expected str, bytes or os.PathLike object, not int"."""
    with pytest.raises(ValueError, match=words):
        models.load(path)


def test_a_list_of_three_legs_is_said_by_its_length(small):
    """The refusal printed the whole list of legs (every segment's table, hundreds of characters)."""
    data = {**small.to_mapping(), "name": "three-legs"}
    data["legs"] = data["legs"] * 2
    with pytest.raises(ValueError, match=r"legs is a list of 4: must be a list of two legs") as err:
        models.from_mapping(data)
    assert len(str(err.value)) < 150


def test_export_needs_a_format_and_a_model(small):
    """``export(model, None)`` wrote URDF unasked; ``export(5)`` was an AttributeError from inside."""
    with pytest.raises(ValueError, match="export needs a format; known formats: mjcf, urdf"):
        export.export(small, None)
    with pytest.raises(ValueError, match="export takes a model name or a BipedModel, got int 5"):
        export.export(5)
    assert export.export(small, "urdf").startswith("<?xml")


# -- controllers ------------------------------------------------------------------------------------
def test_a_controller_given_a_models_name_says_so(small):
    """``ComputedTorque("tzafestas-small", ...)`` was "'str' object has no attribute 'joints'"."""
    for build in (lambda: ComputedTorque("tzafestas-small", POSTURE, bandwidth=10.0),
                  lambda: SlidingMode("tzafestas-small", POSTURE),
                  lambda: Passive("tzafestas-small")):  # fmt: skip
        with pytest.raises(TypeError, match=r"must be a BipedModel, got 'tzafestas-small' "
                                            r"\(bipedlab.models.get\('tzafestas-small'\)"):  # fmt: skip
            build()


def test_gains_and_outputs_of_the_wrong_form_are_named(small):
    """``kp=[1, 2]`` for four joints was numpy's broadcast error; ``outputs="torso"`` "could not convert
    string to float"."""
    with pytest.raises(ValueError, match=r"kp must be a number or 4 numbers \(one per actuated joint\), "
                                         r"got \[1.0, 2.0\]"):  # fmt: skip
        ComputedTorque(small, POSTURE, kp=[1.0, 2.0], kd=1.0)
    with pytest.raises(ValueError, match=r"outputs must be an invertible \(5, 5\) matrix, got 'torso'"):
        ComputedTorque(small, POSTURE, bandwidth=10.0, outputs="torso")


@pytest.mark.parametrize("law", [AdaptiveInverseDynamics, SlotineLi])
@pytest.mark.parametrize("option, value, words", [
    ("gamma_inv", float("nan"), "gamma_inv must be non-negative and finite, got nan"),
    ("gamma_inv", -1.0, "gamma_inv must be non-negative and finite, got -1.0"),
    ("bounds", (1.5, 0.5), r"bounds must satisfy 0 < lo <= 1 <= hi \(finite\), got \(1.5, 0.5\)"),
    ("bounds", "ab", r"bounds must be a pair \(lo, hi\) of numbers, got 'ab'"),
])  # fmt: skip
def test_the_adaptive_laws_refuse_nan_gains_and_bad_bounds(law, option, value, words):
    """``controller_options = {gamma_inv = nan}`` walked Yang's biped to NONFINITE at its first sample
    (a NaN passed ``< 0``); SlotineLi checked neither its gains' sign nor its bounds."""
    with pytest.raises(ValueError, match=words):
        law(models.get("yang-kneeless"), [0.1, 0.1, 0.1], **{option: value})


def test_adaptive_kv_nan_is_refused():
    with pytest.raises(ValueError, match="kv must be positive and finite, got nan"):
        AdaptiveInverseDynamics(models.get("yang-kneeless"), [0.1, 0.1, 0.1], kv=float("nan"))
    with pytest.raises(ValueError, match="gamma_inv must be non-negative and finite, got nan"):
        Scenario(model="yang-kneeless", controller="adaptive",
                 controller_options={"gamma_inv": float("nan")}, steps=1).build()


def test_a_path_law_refuses_a_path_it_cannot_follow():
    """``TimeScaling(rabbit, None)`` was accepted (the first sample's AttributeError, inside the run);
    ``PathTracking`` given RABBIT's single path said "'PolynomialPath' object has no attribute 'step'"."""
    rabbit = models.get("rabbit")
    with pytest.raises(ValueError, match=r"path must be a joint path q_r\(s\) with q, dq and ddq .*NoneType"):
        TimeScaling(rabbit, None)
    path = Scenario(model="rabbit").gait_plan().path
    assert TimeScaling(rabbit, path).path is path
    with pytest.raises(ValueError, match=r"path must be a stepped path \(path.step\(k\).* PolynomialPath"):
        PathTracking(rabbit, path)


@pytest.mark.parametrize("value", ["150", True])
def test_a_scenarios_bandwidth_is_a_number(value):
    """``bandwidth="150"`` walked (float() read it) except under path-tracking ("unsupported operand
    type(s) for **"); ``bandwidth=True`` walked at lambda = 1."""
    with pytest.raises(ValueError, match=rf"bandwidth must be a positive number or 'auto', got {value!r}"):
        Scenario(bandwidth=value)
    assert Scenario(bandwidth=150).bandwidth == 150  # a number as given (the sweeps' hashes keep it)


# -- terrain -----------------------------------------------------------------------------------------
def test_numpy_rises_are_a_list_and_text_is_refused_naming_the_form():
    """``stair_height=np.array([0.05, 0.06])`` was "must be a finite number, got array(...)";
    ``"0.05,0.06"`` the same words for text."""
    sc = Scenario(terrain="stairs", stair_height=np.array([0.05, 0.06]), steps=2)
    assert sc.stair_height == (0.05, 0.06)
    assert sc == Scenario(terrain="stairs", stair_height=[0.05, 0.06], steps=2)
    with pytest.raises(ValueError, match=r"got the text '0.05,0.06' \(a list in Python: \[0.05, 0.06\]"):
        Scenario(terrain="stairs", stair_height="0.05,0.06", steps=2)


@pytest.mark.parametrize("returned", [None, 0.0])
def test_a_terrain_factory_must_return_a_terrain(returned):
    """A factory that returned None walked level ground silently; one returning 0.0 was refused by the
    simulator ("terrain must be Flat, Stairs or HeightFunction")."""
    register_terrain("apitrial-bad", lambda values, scenario: returned, gaits=("tzafestas",))
    try:
        words = rf"terrain 'apitrial-bad': its factory returned {type(returned).__name__} {returned!r}, not a"
        with pytest.raises(ValueError, match=words):
            Scenario(terrain="apitrial-bad", steps=2).terrain_object()
    finally:
        unregister_terrain("apitrial-bad")
    register_terrain("apitrial-good", lambda values, scenario: Flat(0.1), gaits=("tzafestas",))
    try:
        assert Scenario(terrain="apitrial-good", steps=2).terrain_object() == Flat(0.1)
    finally:
        unregister_terrain("apitrial-good")


@pytest.mark.parametrize("function, words", [
    (lambda x: 1 / 0, r"terrain function raised ZeroDivisionError at x = -2: division by zero"),
    (lambda x: "a", r"terrain function returned 'a' at x = -2, not a height \(m\)"),
    (lambda x: np.zeros(3), r"terrain function returned shape \(3,\) for 22001 points x"),
])  # fmt: skip
def test_a_height_function_that_fails_is_named_with_the_x(function, words):
    """A function that raised gave its own traceback; one returning text "could not convert string to
    float"; one returning three heights numpy's broadcast error."""
    with pytest.raises(ValueError, match=words):
        HeightFunction(function)
    step = HeightFunction(lambda x: 0.05 if x > 0.3 else 0.0)  # scalar-only and discontinuous: fine
    assert (step.height(0.2), step.height(0.5)) == (0.0, 0.05)


# -- analysis ----------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def analysed():
    from bipedlab.analysis.poincare import analyze

    return analyze(Scenario(), steps=(1e-4,))


@pytest.mark.parametrize("option, value, words", [
    ("steps", (), r"steps \(the Jacobian's step-size study\) must be one or more positive finite numbers, "
                  r"got \(\)"),
    ("steps", (float("nan"),), r"got \(nan,\)"),
    ("steps", (-1e-4,), r"got \(-0.0001,\)"),
    ("warmup", -1, "warmup must be an integer >= 0, got -1"),
    ("newton_step", float("nan"), "newton_step must be a positive finite number, got nan"),
    ("tol", 0.0, "tol must be a positive finite number, got 0.0"),
    ("lead_in", 0, "lead_in must be a positive integer, got 0"),
    ("start", np.zeros(3), r"start \(a section point: theta1, .*\) must have shape \(10,\), got shape "
                           r"\(3,\)"),
    ("start", np.full(10, np.nan), r"start \(a section point: .*\) must be finite"),
])  # fmt: skip
def test_analyze_names_a_bad_argument(option, value, words):
    """``steps=()`` was numpy's "attempt to get argmin of an empty sequence", a NaN step "theta must be
    finite" from inside the simulator, ``warmup=-1`` and a negative step were taken, a start of the
    wrong length or NaN ended "no cycle found" with numpy's warnings."""
    from bipedlab.analysis.poincare import analyze

    kw = {"steps": (1e-4,), option: value}
    with pytest.raises(ValueError, match=words):
        analyze(Scenario(), **kw)


def test_basin_and_the_gait_sensitivity_name_a_bad_argument(analysed):
    """A negative or NaN amplitude and ``random=-1`` were taken (a basin of nothing: fraction 0),
    ``gait_sensitivity(steps=0)`` was numpy's broadcast error."""
    from bipedlab.analysis.robustness import basin, gait_sensitivity

    pmap = analysed.return_map
    with pytest.raises(ValueError, match=r"amplitudes must be one or more positive finite numbers, "
                                         r"got \(nan,\)"):  # fmt: skip
        basin(pmap, analysed, amplitudes=(float("nan"),), random=0, steps=5)
    with pytest.raises(ValueError, match="random must be an integer >= 0, got -1"):
        basin(pmap, analysed, amplitudes=(0.01,), random=-1, steps=5)
    with pytest.raises(ValueError, match="steps must be a positive integer, got 0"):
        gait_sensitivity(pmap, analysed, steps=0)
    with pytest.raises(ValueError, match="step_down must be a nonzero finite number, got 0.0"):
        gait_sensitivity(pmap, analysed, step_down=0.0, steps=2)


# -- figures -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("fps, words", [
    (1e6, r"fps 1e\+06 is beyond what a GIF holds \(its frame delay is in hundredths of a second"),
    (float("inf"), "fps must be a positive finite number, got inf"),
    (True, "fps must be a positive finite number, got True"),
])  # fmt: skip
def test_an_animation_it_cannot_write_is_refused_before_drawing(walk2, tmp_path, fps, words):
    """``animate(..., fps=1e6)`` of a 2-step walk drew about a million frames for 455 s and ended in a
    MemoryError."""
    with pytest.raises(ValueError, match=words):
        walk2.animate(tmp_path / "walk.gif", fps=fps)
    assert not any(tmp_path.iterdir())


def test_an_animation_of_too_many_frames_is_refused(walk2, tmp_path, monkeypatch):
    anim = importlib.import_module("bipedlab.viz.animate")  # the module: viz.animate is its function
    monkeypatch.setattr(anim, "MAX_FRAMES", 10)  # the 2-step walk's 0.8 s at 15 fps is 12 frames
    with pytest.raises(ValueError, match=r"fps 15 over the walk's 0.79\d* s is about 11.9 frames, more than "
                                         r"the 10 an animation is drawn with"):  # fmt: skip
        walk2.animate(tmp_path / "walk.gif", fps=15)


def test_an_animation_makes_its_folder_and_checks_its_model(walk2, tmp_path):
    """A missing folder was Pillow's FileNotFoundError after every frame was drawn; another model's
    stick figure "theta must have shape (3,)" from twelve calls inside."""
    path = walk2.animate(tmp_path / "new" / "walk.gif", fps=5)
    assert path.stat().st_size > 1000
    with pytest.raises(ValueError, match=r"model 'compass-gait' has 3 links; the run's angles have 5"):
        walk2.animate(tmp_path / "other.gif", fps=5, model=models.get("compass-gait"))


def test_plot_refuses_what_is_not_a_result_and_a_zero_stick_interval(walk2):
    """``viz.plot(5)`` was an AttributeError from inside; ``plot_stick(every=0)`` a divide-by-zero
    warning and numpy's "Maximum allowed size exceeded"."""
    with pytest.raises(ValueError, match=r"plot draws a Result \(bipedlab.simulate's, Scenario.run's\), "
                                         r"got int"):  # fmt: skip
        viz.plot(5)
    with pytest.raises(ValueError, match="every must be a positive finite number of seconds, got 0"):
        viz.plot_stick(walk2, every=0)


def test_simulate_still_takes_a_scenarios_pieces(small):
    """The mends are at the boundary only: the built-in law on the posture gait walks as before."""
    from bipedlab.control.computed_torque import torso_vertical_outputs
    from bipedlab.gaits import posture_gait

    g = posture_gait()
    ct = ComputedTorque(small, g.reference, bandwidth=150.0, outputs=torso_vertical_outputs(small),
                        blend=0.15)
    r = simulate(small, ct, initial=(g.theta0, g.dtheta0), steps=2, mu=0.66)
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 2


def test_a_scenario_given_a_model_files_path_says_to_load_it():
    """``Scenario(model="examples/models/heavy-torso-small.toml")`` said only "unknown model"."""
    with pytest.raises(ValueError, match=r"unknown model 'my-biped.toml'; .*a model file is read with "
                                         r"bipedlab.models.load\('my-biped.toml'\)"):  # fmt: skip
        Scenario(model="my-biped.toml")
    with pytest.raises(ValueError, match=r"unknown model 'nao'; known: [^;]*$"):  # a name: no such hint
        Scenario(model="nao")


def test_design_stairs_refuses_no_rises_and_a_zero_tread_before_any_search(small):
    """``design_stairs(mine, [], ...)`` returned an empty table as if designed; ``tread=0`` a refusal of
    every rise, each saying "stair_tread must be a positive finite number" and "no stepping stone"."""
    import dataclasses

    from bipedlab.gaits import design_stairs

    mine = dataclasses.replace(small.perturbed(mass=1.1), name="apitrial-heavy")
    with pytest.raises(ValueError, match="rises must hold at least one rise"):
        design_stairs(mine, [], tread=0.362)
    with pytest.raises(ValueError, match="tread must be a positive finite number, got 0.0"):
        design_stairs(mine, [0.10], tread=0.0)


@pytest.mark.parametrize("field", ["steps", "seed"])
def test_a_scenarios_count_is_not_a_bool(field):
    """``Scenario(steps=True)`` walked one step, ``seed=True`` drew seed 1: a bool is an int to
    isinstance."""
    with pytest.raises(ValueError, match=rf"{field} must be a (positive|non-negative) integer, got True"):
        Scenario(**{field: True})
    assert getattr(Scenario(**{field: 1}), field) == 1


@pytest.mark.parametrize("field, value", [
    ("mu", True), ("mu", "0.5"), ("uncertainty", True), ("uncertainty", "0.1"), ("control_period", True),
    ("duration", "0.3"), ("stair_tread", True),
])  # fmt: skip
def test_a_scenarios_other_numbers_are_not_a_bool_or_text(field, value):
    """review16: ``Scenario(mu=True)`` walked at mu = 1, ``uncertainty=True`` at 100 %,
    ``control_period=True`` at 1 s and ``mu="0.5"`` at 0.5 (from_mapping refused each, in these words)."""
    kw = {"terrain": "stairs", "stair_height": 0.05} if field == "stair_tread" else {}
    with pytest.raises(ValueError, match=rf"^{field} must be a number, got {value!r}$"):
        Scenario(**{field: value}, **kw)
    with pytest.raises(ValueError, match=rf"^{field} must be a number, got {value!r}$"):
        Scenario.from_mapping({field: value, **kw})
    assert Scenario(mu=0.5, uncertainty=0.1, control_period=0.002).mu == 0.5  # numbers as before


@pytest.mark.parametrize("rise", [True, [0.05, True]])
def test_a_rise_is_not_a_bool(rise):
    """review16: ``stair_height=True`` was read as a 1 m rise ("more than twice the tread")."""
    with pytest.raises(ValueError, match=r"stair_height(\[1\])? must be a rise \(m\), got True"):
        Scenario(terrain="stairs", stair_height=rise, steps=2)


def test_a_result_with_no_samples_is_refused_by_the_figures_that_need_one(walk2, tmp_path):
    """A Result sliced to nothing (``dataclasses.replace`` of its series) was numpy's "zero-size array to
    reduction operation" in ``plot_stick`` and an IndexError in ``animate``; one sample still draws."""
    import dataclasses

    series = ("t", "theta", "dtheta", "tau", "reference", "reference_rate", "error", "internal", "stance",
              "step", "foot", "reaction")  # fmt: skip
    cut = {k: getattr(walk2, k)[:0] for k in series}
    empty = dataclasses.replace(walk2, **cut, events=[], impacts=[])
    with pytest.raises(ValueError, match="plot_stick draws a Result's samples, and this one has none"):
        viz.plot_stick(empty)
    with pytest.raises(ValueError, match="an animation draws a Result's samples, and this one has none"):
        empty.animate(tmp_path / "empty.gif")
    one = dataclasses.replace(walk2, **{k: getattr(walk2, k)[:1] for k in series}, events=[], impacts=[])
    assert viz.plot_stick(one) is not None and one.animate(tmp_path / "one.gif", fps=5).stat().st_size > 1000
