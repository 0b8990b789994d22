"""The planners' Python API at its boundary (D118): a bad argument of a function a researcher calls
directly is a ValueError or TypeError naming the argument and the value, raised before any work, not an
error from deep inside (numpy's, an IndexError, an AttributeError), a silent truncation or a NaN result."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits.mixed_staircase import mixed_staircase_gait, random_staircase
from bipedlab.planning import Foothold, StepPlanner, plan_terrain_walk, plan_walk
from bipedlab.planning.walk import plan_slope_walk

SMALL = models.get("tzafestas-small")
NAN, INF = math.nan, math.inf
PROFILE = np.array([[-0.3, 0.0], [0.7, 0.0]])


class _Level:
    """A terrain that is level up to ``until`` and undefined (NaN) beyond it."""

    def __init__(self, until):
        self.until = until

    def height(self, x):
        return np.where(np.asarray(x, dtype=float) <= self.until, 0.0, np.nan)

    def gradient(self, x):
        return np.where(np.asarray(x, dtype=float) <= self.until, 0.0, np.nan)


def _rs(*args, **kw):
    return lambda: random_staircase(*args, **kw)


def _design(*args, **kw):
    return lambda: StepPlanner(SMALL).design(*args, **kw)


CASES = {
    # random_staircase(model_name, tread, n, *, seed, sign, step, flight, deepest, region, lowest, highest)
    "rs n=0": (_rs("tzafestas-small", 0.362, 0), ValueError, "n must be a positive integer, got 0"),
    "rs n<0": (_rs("tzafestas-small", 0.362, -3), ValueError, "n must be a positive integer, got -3"),
    "rs n=2.5": (_rs("tzafestas-small", 0.362, 2.5), TypeError, "n must be an integer, got 2.5"),
    "rs tread 0": (_rs("tzafestas-small", 0.0, 5), ValueError,
        "tread must be a positive finite number, got 0.0"),
    "rs tread nan": (_rs("tzafestas-small", NAN, 5), ValueError,
        "tread must be a positive finite number, got nan"),
    "rs tread<0": (_rs("tzafestas-small", -0.362, 5), ValueError,
        "tread must be a positive finite number, got -0.362"),
    "rs seed str": (_rs("tzafestas-small", 0.362, 5, seed="a"), TypeError,
        "seed must be a non-negative integer"),
    "rs seed 1.5": (_rs("tzafestas-small", 0.362, 5, seed=1.5), TypeError, "got 1.5"),
    "rs seed<0": (_rs("tzafestas-small", 0.362, 5, seed=-1), ValueError,
        "seed must be a non-negative integer"),
    "rs model": (_rs("no-such-biped", 0.362, 5), ValueError,
        "model_name 'no-such-biped' is not a catalogue model"),
    "rs model int": (_rs(3, 0.362, 5), TypeError, "model_name must be a model's name (str), got 3"),
    "rs sign": (_rs("tzafestas-small", 0.362, 5, sign=2), ValueError, "sign must be -1 (down), +1 (up) or 0"),
    "rs step nan": (_rs("tzafestas-small", 0.362, 5, step=NAN), ValueError, "step must be a positive finite"),
    "rs flight 0": (_rs("tzafestas-small", 0.362, 5, sign=0, flight=0), ValueError,
                    "flight must be a positive integer, got 0"),
    "rs deepest nan": (_rs("tzafestas-small", 0.362, 5, deepest=NAN), ValueError,
                       "deepest must be a finite number, got nan"),
    "rs deepest>0": (_rs("tzafestas-small", 0.362, 5, deepest=0.05), ValueError,
        "deepest must be a negative rise"),
    "rs highest nan": (_rs("tzafestas-human", 0.533, 5, sign=1, highest=NAN), ValueError,
                       "highest must be a positive finite number, got nan"),
    "rs region": (_rs("tzafestas-small", 0.362, 5, sign=0, region=((-0.01, -0.05), (0.05, 0.07))), ValueError,
                  "region must be ((down lo, down hi), (up lo, up hi)), finite, each lo <= hi"),
    # mixed_staircase_gait(model, rises, tread)
    "ms empty": (lambda: mixed_staircase_gait(SMALL, (), 0.362), ValueError,
        "rises must hold at least one rise"),
    "ms nan": (lambda: mixed_staircase_gait(SMALL, (0.05, NAN), 0.362), ValueError,
               "stair_height[1] must be a finite number, got nan"),
    "ms inf": (lambda: mixed_staircase_gait(SMALL, (0.05, INF), 0.362), ValueError,
               "stair_height[1] must be a finite number, got inf"),
    "ms not numbers": (lambda: mixed_staircase_gait(SMALL, ("a", 0.05), 0.362), ValueError,
                       "stair_height[0] must be a finite number, got 'a'"),
    "ms text": (lambda: mixed_staircase_gait(SMALL, "0.05,0.06", 0.362), TypeError,
                "rises must be a sequence of rises (m, one per stair), got '0.05,0.06'"),
    "ms number": (lambda: mixed_staircase_gait(SMALL, 0.05, 0.362), TypeError, "rises must be a sequence"),
    "ms tread 0": (lambda: mixed_staircase_gait(SMALL, (0.05, 0.06), 0.0), ValueError,
                   "stair_tread must be a positive finite number, got 0.0"),
    "ms model name": (lambda: mixed_staircase_gait("tzafestas-small", (0.05, 0.06), 0.362), TypeError,
                      "model must be a BipedModel, got 'tzafestas-small'"),
    # plan_walk(model, *, rises, slope, tread, steps, mu)
    "pw steps 0": (lambda: plan_walk(SMALL, rises=0.05, steps=0), ValueError,
        "steps must be a positive integer, got 0"),
    "pw steps 2.5": (lambda: plan_walk(SMALL, rises=0.05, steps=2.5), TypeError,
        "steps must be an integer, got 2.5"),
    "pw steps str": (lambda: plan_walk(SMALL, rises=0.05, steps="3"), TypeError,
        "steps must be an integer, got '3'"),
    "pw rise nan": (lambda: plan_walk(SMALL, rises=NAN, steps=2), ValueError,
        "rises must be a finite number, got nan"),
    "pw rise 0": (lambda: plan_walk(SMALL, rises=0.0, steps=2), ValueError,
        "must be a nonzero finite number"),
    "pw rise 0-d nan": (lambda: plan_walk(SMALL, rises=np.array(NAN), steps=2), ValueError,
        "rises must be a finite number, got array(nan)"),  # a 0-d array is a number, not iterated (D119)
    "pw rise 0-d 0": (lambda: plan_walk(SMALL, rises=np.array(0.0), steps=2), ValueError,
        "must be a nonzero finite number"),
    "pw rises inf": (lambda: plan_walk(SMALL, rises=[0.05, INF], steps=2), ValueError,
                     "rises[1] must be a finite number, got inf"),
    "pw rises empty": (lambda: plan_walk(SMALL, rises=[], steps=2), ValueError,
        "rises must hold at least one rise"),
    "pw rises words": (lambda: plan_walk(SMALL, rises=["a"], steps=2), ValueError,
                       "rises[0] must be a finite number, got 'a'"),
    "pw rises text": (lambda: plan_walk(SMALL, rises="0.05", steps=2), TypeError,
                      "rises must be a number or a sequence of numbers"),
    "pw neither": (lambda: plan_walk(SMALL, steps=2), ValueError, "rises=None, slope=None"),
    "pw both": (lambda: plan_walk(SMALL, rises=0.05, slope=0.05, steps=2), ValueError,
        "rises=0.05, slope=0.05"),
    "pw tread 0": (lambda: plan_walk(SMALL, rises=0.05, tread=0.0, steps=2), ValueError,
                   "tread must be a positive finite number, got 0.0"),
    "pw slope nan": (lambda: plan_walk(SMALL, slope=NAN, steps=2), ValueError,
        "slope must be a finite number, got nan"),
    "pw model name": (lambda: plan_walk("tzafestas-small", rises=0.05, steps=2), TypeError,
                      "model must be a BipedModel"),
    "pw rabbit": (lambda: plan_walk(models.get("rabbit"), rises=0.05, steps=2), ValueError,
                  "is for the 5-link bipeds tzafestas-small and tzafestas-human (and model files walking as "
                  "them), whose settings and strides it is measured with, not 'rabbit'. What walks 'rabbit'"),
    # plan_slope_walk(model, slope, *, steps)
    "psw nan": (lambda: plan_slope_walk(SMALL, NAN, steps=2), ValueError,
        "slope must be a finite number, got nan"),
    "psw steps 0": (lambda: plan_slope_walk(SMALL, 0.03, steps=0), ValueError,
        "steps must be a positive integer"),
    "psw steps str": (lambda: plan_slope_walk(SMALL, 0.03, steps="x"), TypeError,
        "steps must be an integer, got 'x'"),
    "psw model name": (lambda: plan_slope_walk("tzafestas-small", 0.03), TypeError,
        "model must be a BipedModel"),
    # plan_terrain_walk(model, terrain, *, steps)
    "ptw steps 1.5": (lambda: plan_terrain_walk(SMALL, _Level(10.0), steps=1.5), TypeError,
                      "steps must be an integer, got 1.5"),
    "ptw nan start": (lambda: plan_terrain_walk(SMALL, _Level(-1.0), steps=2), ValueError,
                      "terrain.height(x) must be finite where the walk reads it, got nan at x = 0 m"),
    "ptw model name": (lambda: plan_terrain_walk("tzafestas-small", _Level(10.0)), TypeError,
                       "model must be a BipedModel"),
    # StepPlanner(model).design(rise, distance, *, slope, warm, torso, maxiter)
    "sp model name": (lambda: StepPlanner("tzafestas-small"), TypeError, "model must be a BipedModel"),
    "design rise nan": (_design(NAN, 0.362), ValueError, "rise must be a finite number, got nan"),
    "design rise inf": (_design(INF, 0.362), ValueError, "rise must be a finite number, got inf"),
    "design tread 0": (_design(0.05, 0.0), ValueError, "distance must be a positive finite number, got 0.0"),
    "design tread<0": (_design(0.05, -0.362), ValueError,
        "distance must be a positive finite number, got -0.362"),
    "design slope nan": (_design(0.0, 0.362, slope=NAN), ValueError,
        "slope must be a finite number, got nan"),
    "design torso nan": (_design(0.05, 0.362, torso=NAN), ValueError,
        "torso must be a finite number, got nan"),
    "design warm nan": (_design(0.05, 0.362, warm=[NAN] * 7), ValueError, "warm must be finite"),
    "design warm short": (_design(0.05, 0.362, warm=[0.1] * 3), ValueError, "warm must have shape (7,)"),
    "design maxiter": (_design(0.05, 0.362, maxiter=-1), ValueError,
        "maxiter must be an integer >= 0, got -1"),
    # Foothold(rise, distance, profile, slope_stance, slope_landing) and Foothold.from_terrain
    "fh rise nan": (lambda: Foothold(NAN, 0.362, PROFILE), ValueError,
        "Foothold rise must be a finite number, got nan"),
    "fh distance 0": (lambda: Foothold(0.05, 0.0, PROFILE), ValueError,
                      "Foothold distance must be a positive finite number, got 0.0"),
    "fh profile shape": (lambda: Foothold(0.05, 0.362, np.zeros(3)), ValueError, "got shape (3,)"),
    "fh profile nan": (lambda: Foothold(0.05, 0.362, np.array([[0.0, 0.0], [0.5, NAN]])), ValueError,
                       "Foothold profile must be finite; row 1 holds [0.5, nan]"),
    "fh slope nan": (lambda: Foothold(0.05, 0.362, PROFILE, NAN), ValueError,
                     "Foothold slope_stance must be a finite number, got nan"),
    "fh from nan": (lambda: Foothold.from_terrain(_Level(0.5), 0.0, 0.362), ValueError,
                    "terrain.height must be finite where the sensor reads it"),
    "fh from distance 0": (lambda: Foothold.from_terrain(_Level(9.0), 0.0, 0.0), ValueError,
                           "distance must be a positive finite number, got 0.0"),
    "fh from resolution 0": (lambda: Foothold.from_terrain(_Level(9.0), 0.0, 0.362, resolution=0), ValueError,
                             "resolution must be a positive finite number, got 0"),
}  # fmt: skip


@pytest.mark.parametrize("name", list(CASES))
def test_a_bad_argument_is_named_with_its_value(name):
    call, kind, words = CASES[name]
    with pytest.raises(kind) as err:
        call()
    assert type(err.value) is kind, err.value  # not a subclass (PlanRefused) from deeper inside
    assert words in str(err.value), str(err.value)


def test_a_terrain_undefined_ahead_is_refused_where_the_walk_reads_it():
    """Level ground up to x = 0.3 m, NaN beyond (a height function undefined there, inside the first
    stride): the planned walk is refused naming the terrain's method and the x read beyond it, not planned
    on NaN (whose comparisons are all false: a foothold "never met")."""
    words = r"terrain\.height\(x\) must be finite where the walk reads it, got nan at x = 0\.3\d* m"
    with pytest.raises(ValueError, match=words) as err:
        plan_terrain_walk(SMALL, _Level(0.3), steps=8)
    assert type(err.value) is ValueError


def test_good_arguments_pass_as_before():
    """The checks let what the planners took before through: numpy integers and floats, a tuple or a list."""
    a = random_staircase("tzafestas-small", np.float64(0.362), np.int64(6), seed=np.int64(3))
    assert a == random_staircase("tzafestas-small", 0.362, 6, seed=3)
    assert len(a) == 6 and all(isinstance(r, float) for r in a)
    fh = Foothold(np.float64(0.05), 0.362, PROFILE.tolist())
    assert fh.rise == 0.05 and fh.profile == PROFILE.tolist()  # kept as given, not converted


def test_solved_builds_the_state_key_once_on_a_miss(monkeypatch):
    """tzafestas._solved (D107's kept least-norm solutions) makes a state's key once whether the solution
    is kept or not, and its solution is the least-squares solve of the system it keeps."""
    from bipedlab.gaits import tzafestas as TZ

    calls = []
    real = TZ._state_key
    monkeypatch.setattr(TZ, "_state_key", lambda *a: calls.append(1) or real(*a))
    th = np.array([0.21, 0.18, 0.02, 0.55, 0.31])
    dth = np.array([-0.9, -0.4, 0.1, 1.2, -0.3])
    R = np.eye(5)
    TZ._ACCELS.clear()
    TZ._STATIC_SYSTEMS.clear()
    got = TZ._static_reaction_accels(SMALL, R, th, dth)  # a miss: the system built and solved
    assert len(calls) == 1
    f0, J = TZ._static_system(SMALL, R, th, dth)
    target = np.array([0.0, SMALL.total_mass * SMALL.gravity])
    assert got.tobytes() == np.linalg.lstsq(J, target - f0, rcond=None)[0].tobytes()
    again = TZ._static_reaction_accels(SMALL, R, th, dth)  # a hit
    assert len(calls) == 2 and again.tobytes() == got.tobytes()
