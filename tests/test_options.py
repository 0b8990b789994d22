"""The simulator's options, declared once (bipedlab.sim.options): the declaration is complete
(every keyword, every field of the packed options record O), documented in simulate's
numpydoc Parameters, the only keywords accepted, validated with errors naming the option,
packed into O where schema.OPTIONS places each field, and the grouped form ``options=
SimOptions(...)`` runs bit for bit as the keywords do."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import math
import pickle

import numpy as np
import pytest
from numpydoc.docscrape import FunctionDoc

from bipedlab import models
from bipedlab.control import ComputedTorque
from bipedlab.sim import _core as C
from bipedlab.sim import options as opts
from bipedlab.sim import schema as S
from bipedlab.sim.batch import simulate_batch
from bipedlab.sim.options import SimOptions
from bipedlab.terrain import Flat, Stairs

sim = importlib.import_module("bipedlab.sim.simulate")  # the module (the package exports the function)

MODEL = models.get("tzafestas-small")
X0 = (np.zeros(5), np.zeros(5))
#: The arguments of simulate that are not options.
NOT_OPTIONS = ("model", "controller", "initial", "options")


def _ct():
    return ComputedTorque(MODEL, [0.0, 0.0, 0.0, 0.0], bandwidth=50.0)


# -- the declaration ---------------------------------------------------------------------------
def test_every_option_is_declared_once_and_the_signatures_are_the_declarations():
    assert len(set(opts.NAMES)) == len(opts.NAMES)
    for func in (sim.simulate, sim.prepare):
        params = inspect.signature(func).parameters
        assert tuple(params) == ("model", "controller", "initial", *opts.NAMES, "options")
        for o in opts.OPTIONS:
            assert params[o.name].default is o.default or params[o.name].default == o.default
            assert params[o.name].kind is inspect.Parameter.KEYWORD_ONLY
    fields = dataclasses.fields(SimOptions)
    assert tuple(f.name for f in fields) == opts.NAMES
    assert {f.name: f.default for f in fields} == opts.DEFAULTS
    assert SimOptions.__dataclass_params__.frozen


def test_every_field_of_O_is_packed_by_one_option_or_named_as_not_an_option():
    packed = [f for o in opts.OPTIONS for f in o.packed]
    assert len(packed) == len(set(packed)), "a field of O packed by two options"
    declared = [f.name for f in S.OPTIONS.fields]
    assert set(packed) <= set(declared)
    assert set(packed) | set(opts.UNPACKED) == set(declared)
    assert set(opts.UNPACKED) == {"maxzeno", "torso", "direction", "accel"}
    for o in opts.OPTIONS:
        if o.encode is not None:
            assert o.packed, f"{o.name}: an encoding without fields"


def test_every_declared_option_is_documented_in_simulates_parameters():
    doc = FunctionDoc(sim.simulate)
    documented = {}
    for p in doc["Parameters"]:
        for name in p.name.split(","):
            documented[name.strip()] = (p.type, " ".join(p.desc))
    assert set(documented) == set(opts.NAMES) | set(NOT_OPTIONS)
    for o in opts.OPTIONS:
        type_, desc = documented[o.name]
        assert type_.startswith(o.type), o.name
        assert ("optional" in type_) if o.default is None else (repr(o.default) in type_), o.name
        assert o.doc.split()[0] in desc and len(desc) >= len(o.doc), o.name
        if o.unit:
            assert f"Unit: {o.unit}." in desc, o.name
    assert doc["Examples"], "the grouped form's example"
    assert "options=short" in "\n".join(doc["Examples"])
    # SimOptions documents the same fields.
    assert {p.name for p in FunctionDoc(SimOptions)["Parameters"]} == set(opts.NAMES)


def test_the_sweepable_options_are_declared_plain_options():
    from bipedlab.sweep.axes import SIMULATE_OPTIONS, check_target

    assert SIMULATE_OPTIONS == opts.SWEEPABLE
    assert set(SIMULATE_OPTIONS) < set(opts.NAMES)
    for name in SIMULATE_OPTIONS:
        assert check_target("axes[0]", f"simulate.{name}") == f"simulate.{name}"
    with pytest.raises(ValueError, match="unknown axis"):
        check_target("axes[0]", "simulate.arm_distance")  # declared, but not sweepable


# -- no undeclared keyword ---------------------------------------------------------------------
@pytest.mark.parametrize("call", ["simulate", "prepare"])
def test_an_undeclared_keyword_is_refused_naming_the_closest_option(call):
    func = getattr(sim, call)
    with pytest.raises(TypeError, match=rf"{call}\(\) got an unexpected keyword argument 'contorl_period' "
                       r"\(did you mean 'control_period'\?\)"):  # fmt: skip
        func(MODEL, _ct(), initial=X0, duration=0.01, exchange=None, contorl_period=0.001)
    with pytest.raises(TypeError, match="'zzz'"):
        func(MODEL, _ct(), initial=X0, duration=0.01, exchange=None, options={"zzz": 1})


def test_the_batch_and_the_return_map_refuse_an_undeclared_keyword_before_any_work():
    from bipedlab.analysis.section import ReturnMap

    with pytest.raises(TypeError, match="simulate_batch.*'substeps'.*did you mean 'substep'"):
        simulate_batch([MODEL], [_ct()], initial=X0, duration=0.01, exchange=None, substeps=1e-4)
    with pytest.raises(TypeError, match="ReturnMap.*'friction'"):
        ReturnMap(MODEL, _ct(), friction=0.5)


def test_options_must_be_a_record_or_a_mapping():
    with pytest.raises(ValueError, match="options must be a SimOptions"):
        sim.prepare(MODEL, _ct(), initial=X0, options=[("mu", 0.5)])


# -- validation: every validator names its option and the value --------------------------------
#: One bad value per declared option (python_loop apart: any truth value selects the path).
BAD = {
    "terrain": "flat", "steps": 0, "duration": -1.0, "control_period": 1e-9, "substep": -0.001,
    "method": "euler", "rtol": 0.0, "atol": "x", "exchange": "sometimes", "mu": -0.3, "contact": "ignore",
    "torque_limit": [1.0, 2.0], "torque_noise": -1.0, "measurement_noise": (1.0, 2.0, 3.0), "seed": -2,
    "fall_hip_height": math.nan, "fall_torso_angle": 0.0, "min_step_time": -1.0, "max_step_time": 0.0,
    "arm_distance": math.inf, "sensor_range": -0.5, "event_tolerance": 0.0, "max_wall_time": -1.0,
    "max_log_bytes": 1000,
}  # fmt: skip


def test_every_option_but_the_loop_switch_has_a_bad_value_here():
    assert set(BAD) == set(opts.NAMES) - {"python_loop"}
    assert all(o.check is not None for o in opts.OPTIONS if o.name != "python_loop")


@pytest.mark.parametrize("name", sorted(BAD))
@pytest.mark.parametrize("grouped", [False, True])
def test_a_bad_option_is_refused_naming_it_and_its_value(name, grouped):
    base = dict(duration=0.01, exchange=None) if name not in ("steps", "exchange") else dict(duration=0.01)
    bad = {name: BAD[name]}
    if name == "steps":
        base = dict(duration=None)
    kwargs = {"options": SimOptions(**{**base, **bad})} if grouped else {**base, **bad}
    with pytest.raises(ValueError) as err:
        sim.prepare(MODEL, _ct(), initial=X0, **kwargs)
    message = str(err.value)
    assert message.startswith(name), message
    assert repr(BAD[name]) in message, message


def test_the_checks_relating_options_and_their_order_around_the_start():
    sunk = (np.array([0.8, 0.8, 0, 0, 0]), np.zeros(5))
    with pytest.raises(ValueError, match=r"substep \(0.004 s\) must not exceed control_period"):
        sim.prepare(MODEL, _ct(), initial=X0, duration=0.01, substep=0.004)
    with pytest.raises(ValueError, match="give steps or duration"):
        sim.prepare(MODEL, _ct(), initial=X0)
    with pytest.raises(ValueError, match="steps needs support exchanges"):
        sim.prepare(MODEL, _ct(), initial=X0, steps=2, exchange=None)
    # The late options are checked after the initial state's position, the others before it.
    late = {o.name for o in opts.OPTIONS if o.late}
    assert late == {"rtol", "atol", "min_step_time", "max_step_time", "arm_distance", "event_tolerance"}
    for name in sorted(late):
        with pytest.raises(ValueError, match="below the terrain"):
            sim.prepare(MODEL, _ct(), initial=sunk, duration=0.01, **{name: BAD[name]})
    with pytest.raises(ValueError, match="^mu"):
        sim.prepare(MODEL, _ct(), initial=sunk, duration=0.01, mu=-1.0)


# -- packing ------------------------------------------------------------------------------------
def _expected_O(v: dict, n: int, accel: float) -> np.ndarray:
    """O written field by field at _core's offsets (which test_schema ties to schema.OPTIONS),
    from the option values by hand: an independent statement of the packing."""
    O = np.zeros(C.O_SIZE)
    O[C.O_DT], O[C.O_H] = v["control_period"], v["substep"]
    O[C.O_METHOD] = {"rk4": C.RK4, "adaptive": C.DOPRI5}[v["method"]]
    O[C.O_RTOL], O[C.O_ATOL] = v["rtol"], v["atol"]
    O[C.O_MU] = -1.0 if v["mu"] is None else v["mu"]
    O[C.O_HIPMIN] = v["hip"]
    O[C.O_TORSOMAX] = v["fall_torso_angle"]
    O[C.O_EXCHANGE], O[C.O_PERIOD] = v["ex"]
    O[C.O_STEPS] = -1.0 if v["steps"] is None else v["steps"]
    O[C.O_TEND] = math.inf if v["duration"] is None else v["duration"]
    O[C.O_ARMD], O[C.O_TTOL] = v["arm_distance"], v["event_tolerance"]
    O[C.O_MINSTEP], O[C.O_MAXSTEP] = v["min_step_time"], v["max_step_time"]
    O[C.O_SENSOR] = v["sensor"]
    O[C.O_MAXZENO] = 5.0
    O[C.O_CONTACT_STOP] = 1.0 if v["contact"] == "stop" else 0.0
    O[C.O_TORSO] = n // 2
    O[C.O_DIRECTION] = 1.0
    O[C.O_ACCEL] = accel
    return O


SETS = [
    {},
    dict(control_period=0.001, substep=0.00025, mu=None, contact="record", fall_hip_height=0.2, steps=3),
    dict(method="adaptive", rtol=1e-8, atol=1e-9, arm_distance=0.01, sensor_range=0.3, event_tolerance=1e-10,
         min_step_time=0.0, max_step_time=2.0, fall_torso_angle=0.7, duration=0.4),
    dict(exchange=sim.TimedExchange(0.35), steps=None, duration=0.5, terrain=Stairs(rise=0.05, tread=0.4)),
    dict(exchange=None, steps=None, duration=0.25, mu=0.0, arm_distance=-0.0, terrain=Flat(0.1)),
]  # fmt: skip


@pytest.mark.parametrize("given", SETS)
def test_O_holds_each_option_where_the_schema_places_it(given):
    v = {**opts.DEFAULTS, "steps": 4, **given}
    ex = v["exchange"]
    v["ex"] = (C.EX_TOUCHDOWN, 0.0) if ex == "touchdown" else (C.EX_NONE, 0.0) if ex is None else (C.EX_TIMED,
                                                                                                     ex.period)
    v["hip"] = 0.3 * MODEL.leg_length if v["fall_hip_height"] is None else v["fall_hip_height"]
    v["sensor"] = 0.5 * MODEL.leg_length if v["sensor_range"] is None else v["sensor_range"]
    kwargs = {k: v[k] for k in opts.NAMES if k in given or k == "steps"}
    for fresh in (True, False):  # validated afresh, and the shared set
        if fresh:
            sim._OPTIONS.clear()
        run = sim.prepare(MODEL, _ct(), initial=X0, **kwargs)
        assert run.O.tobytes() == _expected_O(v, MODEL.n_links, 0.0).tobytes()
        grouped = sim.prepare(MODEL, _ct(), initial=X0, options=SimOptions(**kwargs))
        assert grouped.O.tobytes() == run.O.tobytes()
        assert grouped.settings == run.settings
        assert np.signbit(run.O[C.O_ARMD]) == np.signbit(v["arm_distance"])  # -0.0 kept


def test_pack_fills_each_field_from_its_own_option_only():
    """Changing one option changes exactly the fields it is declared to pack."""
    base = dict(steps=4, duration=2.0)
    ref = sim.prepare(MODEL, _ct(), initial=X0, **base).O
    other = dict(control_period=0.001, substep=0.0001, method="adaptive", rtol=1e-9, atol=1e-11, mu=0.5,
                 contact="record", exchange=sim.TimedExchange(0.4), steps=5, duration=3.0,
                 fall_hip_height=0.1, fall_torso_angle=1.0, min_step_time=0.01, max_step_time=4.0,
                 arm_distance=0.02, sensor_range=0.1, event_tolerance=1e-11)  # fmt: skip
    offsets = S.OPTIONS.offsets()
    for name, value in other.items():
        got = sim.prepare(MODEL, _ct(), initial=X0, **{**base, name: value}).O
        changed = {f for f, at in offsets.items() if got[at] != ref[at]}
        assert changed == set(opts.BY_NAME[name].packed), (name, changed)


# -- the grouped form ---------------------------------------------------------------------------
def test_the_grouped_form_runs_bit_for_bit_as_the_keywords_and_keywords_override_it():
    kw = dict(duration=0.1, exchange=None, mu=0.66, control_period=0.001, substep=0.0005)
    a = sim.simulate(MODEL, _ct(), initial=X0, **kw)
    b = sim.simulate(MODEL, _ct(), initial=X0, options=SimOptions(**kw))
    c = sim.simulate(MODEL, _ct(), initial=X0, options=SimOptions(**{**kw, "mu": None, "duration": 0.3}),
                     mu=0.66, duration=0.1)  # fmt: skip
    d = sim.simulate(MODEL, _ct(), initial=X0, options=dict(kw))
    for r in (b, c, d):
        assert r.settings == a.settings
        for k in ("t", "theta", "dtheta", "tau"):
            assert getattr(r, k).tobytes() == getattr(a, k).tobytes()
    assert a.settings["mu"] == 0.66 and a.t[-1] == pytest.approx(0.1)


def test_a_record_is_frozen_picklable_and_replaced_by_dataclasses():
    o = SimOptions(mu=0.5, terrain=Stairs(rise=0.05, tread=0.4))
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.mu = 0.4
    assert pickle.loads(pickle.dumps(o)) == o
    assert dataclasses.replace(o, mu=None).mu is None and o.mu == 0.5


def test_the_batch_takes_the_grouped_form():
    kw = dict(duration=0.05, exchange=None)
    a = simulate_batch([MODEL, MODEL], [_ct(), _ct()], initial=X0, **kw)
    b = simulate_batch([MODEL, MODEL], [_ct(), _ct()], initial=X0, options=SimOptions(**kw))
    for ra, rb in zip(a, b, strict=True):
        assert ra.theta.tobytes() == rb.theta.tobytes()
    with pytest.raises(ValueError, match="python_loop is for simulate"):
        simulate_batch([MODEL], [_ct()], initial=X0, options=SimOptions(python_loop=True, **kw))


# -- Result.settings, from the declaration --------------------------------------------------------
def test_settings_record_every_option_and_only_the_declared_run_entries():
    """A run's settings name every option (one missing from the table's records fails here) and,
    besides, only the run's own entries (controller, model; log_stride once decimated)."""
    for kwargs in ({"steps": 2}, {"duration": 0.1, "exchange": None, "method": "adaptive", "seed": 3}):
        r = sim.prepare(MODEL, _ct(), initial=X0, **kwargs)
        assert set(r.settings) == set(opts.NAMES) | {"controller", "model"}
        assert set(r.settings) - set(opts.NAMES) <= set(opts.RUN_SETTINGS)
    for o in opts.OPTIONS:
        assert o.record in ("valid", "given") or callable(o.record), o.name


def test_settings_hold_each_option_as_recorded_before_the_table_generated_them():
    """The entries that Result.settings held when they were written by hand, for one run whose
    every option is given (and the defaults), against values computed here from the inputs."""
    ex = sim.TimedExchange(0.4)
    given = dict(terrain=Stairs(rise=0.05, tread=0.4), steps=3, duration=2.5, control_period=0.001,
                 substep=0.00025, method="adaptive", rtol=1e-9, atol=1e-11, exchange=ex, mu=None,
                 contact="record", torque_limit=40, torque_noise=[0.1, 0.2, 0.3, 0.4],
                 measurement_noise=(0.001, 0.01), seed=7, fall_hip_height=0.2, fall_torso_angle=1.0,
                 min_step_time=0.01, max_step_time=4.0, arm_distance=-0.0, sensor_range=0.3,
                 event_tolerance=1e-11, max_wall_time=60, python_loop=True, max_log_bytes=2**20)  # fmt: skip
    assert set(given) == set(opts.NAMES)
    for fresh in (True, False):
        if fresh:
            sim._OPTIONS.clear()
        s = sim.prepare(MODEL, _ct(), initial=X0, **given).settings
        assert s == {
            **given, "terrain": repr(given["terrain"]), "exchange": str(ex), "torque_limit": [40.0] * 4,
            "measurement_noise": [0.001, 0.01], "max_wall_time": 60.0,
            "controller": "ComputedTorque", "model": "tzafestas-small",
        }  # fmt: skip
        assert math.copysign(1.0, s["arm_distance"]) == -1.0
    d = sim.prepare(MODEL, _ct(), initial=X0, steps=2).settings
    leg = MODEL.leg_length
    assert d == {
        **opts.DEFAULTS, "terrain": "Flat(level=0.0)", "steps": 2, "exchange": "touchdown",
        "torque_noise": [0.0] * 4, "fall_hip_height": 0.3 * leg, "sensor_range": 0.5 * leg,
        "max_log_bytes": opts.MAX_LOG_BYTES, "controller": "ComputedTorque", "model": "tzafestas-small",
    }  # fmt: skip


def test_the_settings_doc_lists_every_option():
    doc = opts.settings_doc()
    assert all(f"``{name}``" in doc for name in (*opts.NAMES, *opts.RUN_SETTINGS))
