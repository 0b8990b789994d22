"""The Python around each run of a sweep, fifth round: shared option sets, a perturbed plant's
draws at once, a run spec's streams made directly. Each must give what the code it replaced
gave, bit for bit, and refuse what it refused with the same message."""

from __future__ import annotations

import dataclasses
import importlib

import numpy as np
import pytest

from bipedlab import Flat, Stairs, TimedExchange, models
from bipedlab import _validation as check
from bipedlab.models.description import BipedModel, Segment
from bipedlab.models.uncertainty import PATTERNS, _factor, perturb
from bipedlab.scenario import Scenario
from bipedlab.sweep import load_config
from bipedlab.sweep.runner import simulate_many

sim = importlib.import_module("bipedlab.sim.simulate")

MODEL = models.get("tzafestas-small")

def reference_perturb(
    model: BipedModel, e_m=0.0, e_I=None, e_l=0.0, e_d=0.0, *, pattern="heavy", seed=None
) -> BipedModel:
    """models.uncertainty.perturb before its factors were drawn at once (verbatim).
    """
    e_m = check.nonnegative("e_m", e_m)
    e_I = e_m if e_I is None else check.nonnegative("e_I", e_I)
    e_l = check.nonnegative("e_l", e_l)
    e_d = check.nonnegative("e_d", e_d)
    if pattern not in PATTERNS:
        raise ValueError(f"unknown uncertainty pattern {pattern!r}; known: {', '.join(PATTERNS)}")
    if pattern == "random" and seed is None:
        raise ValueError("pattern 'random' needs a seed")
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed))) if pattern == "random" else None

    def sign(is_torso):
        if pattern == "heavy":
            return 1.0
        if pattern == "light":
            return -1.0
        if pattern == "torso-heavy":
            return 1.0 if is_torso else -1.0
        if pattern == "torso-light":
            return -1.0 if is_torso else 1.0
        return rng.uniform(-1.0, 1.0)  # log-uniform factor

    def scale(seg: Segment, is_torso: bool) -> Segment:
        fm, fi, fl, fd = (_factor(lv, sign(is_torso)) for lv in (e_m, e_I, e_l, e_d))
        length = seg.length * fl
        com = min(seg.com * fd, length)
        return Segment(seg.name, seg.mass * fm, length, com, seg.inertia * fi)

    legs = tuple(tuple(scale(s, False) for s in leg) for leg in model.legs)
    torso = scale(model.torso, True)
    tag = f"~e{e_m:g}-{pattern}" + (f"-{seed}" if seed is not None and pattern == "random" else "")
    return dataclasses.replace(model, name=model.name.split("~")[0] + tag, legs=legs, torso=torso)


def _bits(model: BipedModel) -> list:
    """Every parameter of every segment as the bytes of its float (name, then the four)."""
    segs = [s for leg in model.legs for s in leg] + [model.torso]
    return [model.name] + [
        (s.name, *(np.float64(getattr(s, f)).tobytes() for f in ("mass", "length", "com", "inertia")))
        for s in segs
    ]


@pytest.mark.parametrize("name", models.names())
def test_perturb_is_bitwise_the_scalar_draws(name):
    base = models.get(name)
    rng = np.random.default_rng(models.names().index(name))
    for k in range(100):
        pattern = PATTERNS[k % len(PATTERNS)]
        levels = rng.uniform(0.0, 2.5, size=4).tolist()
        seed = int(rng.integers(2**62))
        new = perturb(base, *levels, pattern=pattern, seed=seed)
        assert _bits(new) == _bits(reference_perturb(base, *levels, pattern=pattern, seed=seed))
        assert new.legs[0][0].name == base.legs[0][0].name and new.joints is base.joints


def test_perturb_refuses_what_it_refused():
    for kw, message in [
        (dict(e_m=-0.1), "e_m"),
        (dict(e_m=0.1, pattern="random"), "needs a seed"),
        (dict(e_m=0.1, pattern="sideways"), "unknown uncertainty pattern"),
        (dict(e_m=1e308, pattern="heavy"), "positive finite"),  # an overflowing factor
    ]:
        for f in (perturb, reference_perturb):
            with pytest.raises(ValueError, match=message):
                f(MODEL, **kw)


# -- shared option sets ---------------------------------------------------------------------------


def _w1_jobs(count: int, seed: int = 7) -> list:
    from bipedlab.sweep.runner import prepare as prepare_spec

    cfg = load_config(
        {
            "sweep": {"seed": seed, "draws": count},
            "base": {"model": "tzafestas-small", "controller": "ct", "pattern": "random", "steps": 2},
            "axes": [{"name": "uncertainty", "uniform": [0.0, 0.3]}],
        }
    )
    return [prepare_spec(cfg.spec(i)) for i in range(count)]


def _fields(run) -> dict:
    """A prepared run's packed inputs and settings, arrays as (dtype, shape, bytes, writeable)."""
    out = {}
    for k in ("Ps", "T", "RL", "O", "limit", "X", "cp", "cs", "rp", "ext", "meas", "scratch"):
        a = getattr(run, k)
        out[k] = (a.dtype, a.shape, a.tobytes(), a.flags.writeable)
    for k in ("n", "n_in", "names", "kind", "shapes", "noisy_meas", "noisy_tau", "settings", "max_wall_time"):
        out[k] = getattr(run, k)
    m, t = run.noise(5)
    out["noise"] = (m.tobytes(), t.tobytes())
    return out


def test_a_shared_option_set_prepares_what_a_fresh_validation_prepares():
    jobs = _w1_jobs(6)
    extra = [
        dict(torque_limit=40.0, torque_noise=0.5, measurement_noise=0.001, contact="record"),
        dict(terrain=Stairs(rise=0.05, tread=0.4), arm_distance=0.01, mu=None),
        dict(exchange=TimedExchange(0.4), steps=None, duration=0.5, fall_hip_height=0.1),
    ]
    for more in [{}, *extra]:
        shared = []
        for plant, ctrl, kw in jobs:
            shared.append(_fields(sim.prepare(plant, ctrl, **{**kw, **more})))  # the set is kept
        for (plant, ctrl, kw), got in zip(jobs, shared, strict=True):
            sim._OPTIONS.clear()  # validated afresh
            assert got == _fields(sim.prepare(plant, ctrl, **{**kw, **more}))
    assert len(sim._OPTIONS) >= 1


def test_only_equal_plain_values_share_an_option_set():
    key = sim._options_key
    base = (None, 3, None, 0.002, 0.0005, "rk4", 1e-10, 1e-12, "touchdown", 0.66, "stop")
    assert key(5, 4, 0.8, base) == key(5, 4, 0.8, base)
    assert key(5, 4, 0.8, base) != key(5, 4, 0.8, (Flat(), *base[1:]))  # a default terrain apart
    assert key(5, 4, 0.8, (Flat(-0.0), *base[1:])) != key(5, 4, 0.8, (Flat(0.0), *base[1:]))
    assert key(5, 4, 0.8, base[:9] + (1, "stop")) != key(5, 4, 0.8, base[:9] + (1.0, "stop"))  # int, float
    assert key(5, 4, 0.8, base[:9] + (True, "stop")) != key(5, 4, 0.8, base[:9] + (1, "stop"))
    assert key(5, 4, 0.8, base + (-0.0,)) != key(5, 4, 0.8, base + (0.0,))  # the sign of a zero
    assert key(5, 4, 0.9, base) != key(5, 4, 0.8, base)  # the leg length sets default thresholds
    assert key(5, 4, 0.8, base + (np.array([1.0]),)) is None  # not plain: validated every time
    assert key(5, 4, 0.8, base + ([1.0, 2.0],)) is None
    assert key(5, 4, 0.8, base + (np.int64(3),)) is None


BAD = [
    (dict(substep=0.004), r"substep \(0.004 s\) must not exceed control_period"),
    (dict(contact="ignore"), "contact must be 'stop' or 'record'"),
    (dict(mu=-0.3), "mu must be a non-negative"),
    (dict(rtol=-1.0), "rtol must be a positive"),  # validated after the initial state's position
    (dict(event_tolerance=0.0), "event_tolerance"),
    (dict(torque_limit=0.0), "torque_limit must be positive"),
    (dict(exchange="sometimes"), "exchange must be"),
    (dict(terrain="flat"), "terrain must be"),
]


@pytest.mark.parametrize("bad, message", BAD)
def test_a_bad_option_is_refused_in_any_run_of_a_chunk(bad, message):
    """The runs of a chunk share one option set; a run whose options differ by one bad value
    gets that value's ValueError (as alone), wherever it stands, however often it repeats."""
    jobs = _w1_jobs(5)
    for where in (0, 2, 4):
        bad_ones = (where, 3)
        chunk = [(p, c, {**kw, **bad} if k in bad_ones else kw) for k, (p, c, kw) in enumerate(jobs)]
        out = simulate_many(chunk, metrics=True)
        for k, (res, _) in enumerate(out):
            if k in bad_ones:
                assert isinstance(res, ValueError), (k, res)
                assert res.args[0] == _refusal(*chunk[k])
                with pytest.raises(ValueError, match=message):
                    sim.prepare(chunk[k][0], chunk[k][1], **chunk[k][2])
            else:
                assert isinstance(res, dict) and res["steps"] == 2


def _refusal(plant, ctrl, kw) -> str:
    sim._OPTIONS.clear()
    try:
        sim.prepare(plant, ctrl, **kw)
    except ValueError as err:
        return err.args[0]
    raise AssertionError("not refused")


def test_the_first_of_several_bad_inputs_is_reported_as_before():
    """The initial state's position is checked between the two halves of the options, as it
    always was: a run with an impossible start and a bad rtol reports the start, one with a
    bad substep reports the substep, whether its other options are shared or not."""
    (plant, ctrl, kw), = _w1_jobs(1)
    sunk = (np.array([0.8, 0.8, 0, 0, 0]), np.zeros(5))
    for fresh in (True, False):
        if fresh:
            sim._OPTIONS.clear()
        sim.prepare(plant, ctrl, **kw)  # a good run keeps its set
        with pytest.raises(ValueError, match="swing_foot is .* below the terrain"):
            sim.prepare(plant, ctrl, **{**kw, "initial": sunk, "rtol": -1.0})
        with pytest.raises(ValueError, match="swing_foot is .* below the terrain"):
            sim.prepare(plant, ctrl, **{**kw, "initial": sunk})  # its set shared, its start not
        with pytest.raises(ValueError, match="substep"):
            sim.prepare(plant, ctrl, **{**kw, "initial": sunk, "substep": 0.004})
        with pytest.raises(ValueError, match="initial theta"):
            sim.prepare(plant, ctrl, **{**kw, "initial": (np.zeros(4), np.zeros(5)), "substep": 0.004})


class _Scalar(Flat):
    """A terrain with its own scalar ``height``: 0 at the stance foot (x = 0), ``wall`` beyond."""

    wall = 0.0

    def height(self, x):
        assert np.ndim(x) == 0, "a subclass's height gets one point a call"
        return 0.0 if x == 0.0 else self.wall


class _Wall(_Scalar):
    wall = 1.0


def test_a_subclassed_terrain_height_is_asked_one_point_a_time():
    """A terrain class with its own ``height`` gets scalars, as it always did (the built-in
    terrains' vectorised ``height`` is asked once for all points); the first point below it,
    in the engine's order, is named."""
    (plant, ctrl, kw), = _w1_jobs(1)
    run = sim.prepare(plant, ctrl, **dict(kw, terrain=_Scalar()))
    assert run.X[sim.C.X_FY] == 0.0
    # the check as it was written point by point (Engine.points, one height per point)
    wall, theta = _Wall(), kw["initial"][0]
    depths = {
        name: 0.0 + p[1] - wall.height(0.0 + p[0])
        for name, p in plant.engine.points(theta).items()
        if not (name.startswith("com") or name == "stance_foot")
    }
    first = next((name, -d) for name, d in depths.items() if d < -1e-9)
    with pytest.raises(ValueError, match=rf"the {first[0]} is {first[1]:.4g} m below the terrain"):
        sim.prepare(plant, ctrl, **dict(kw, terrain=wall))


# -- scenarios and specs --------------------------------------------------------------------------


def test_scenario_to_dict_is_asdict():
    for s in (
        Scenario(),
        Scenario(controller_options={"gains": [1.0, [2.0]], "e_m": 0.45}, gait_options={"rate": 1.3}),
        Scenario(seed=3, uncertainty=0.2, pattern="random", duration=1.5, mu=None),
    ):
        d = s.to_dict()
        assert d == dataclasses.asdict(s) and list(d) == list(dataclasses.asdict(s))
        assert d["controller_options"] is not s.controller_options
    s = Scenario(controller_options={"gains": [1.0, [2.0]]})
    s.to_dict()["controller_options"]["gains"][1].append(9.0)  # a deep copy, as asdict's
    assert s.controller_options["gains"] == [1.0, [2.0]]


def test_spec_streams_are_the_spawned_children():
    cfg = load_config(
        {"sweep": {"seed": 11, "draws": 7}, "base": {"pattern": "random", "steps": 2},
         "axes": [{"name": "uncertainty", "uniform": [0.0, 0.3]}]}
    )  # fmt: skip
    for i in range(cfg.n_runs):
        axes_stream, seed_stream = np.random.SeedSequence(11, spawn_key=(i,)).spawn(2)
        rng = np.random.Generator(np.random.PCG64(axes_stream))
        spec = cfg.spec(i)
        assert spec.settings["uncertainty"] == float(rng.uniform(0.0, 0.3))
        assert spec.seed == int(seed_stream.generate_state(1, np.uint64)[0] >> np.uint64(1))
    assert cfg.n_runs == 7 and cfg.grid_shape == ()
