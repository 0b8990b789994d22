"""simulate()'s per-call caches (D53): a changed input is never answered from a cache.

prepare() keeps the plant's packed arrays per engine and the initial state's points per
(engine, stance, angles); _result() builds the impacts as views of one copy of their rows.
Each test changes one input between two calls and checks the second run is the changed
input's: different from the first, and equal (bit for bit) to a run in a fresh process.
"""

from __future__ import annotations

import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bipedlab import Flat, models, simulate
from bipedlab.control import ComputedTorque

MODEL = models.get("tzafestas-small")
A, KNEE, RATE = 0.25, 0.2, 1.4
TH0 = np.array([-A, -A, 0.0, -A, -A - KNEE])
DTH0 = np.array([RATE, RATE, 0.0, 0.0, 0.0])
Q_REF = np.array([0.0, A, A, KNEE])
OPTS = dict(steps=3, duration=3.0, contact="record", mu=None)


def run(model, controller_model=None, kp=None):
    ct = ComputedTorque(controller_model or MODEL, Q_REF, bandwidth=25.0)
    if kp is not None:
        ct.kp[:] = kp
    return simulate(model, ct, initial=(TH0, DTH0), **OPTS)


FRESH = """
import pickle, sys
import numpy as np
sys.path.insert(0, {tests!r})
import test_sim_caches as T
model = T.MODEL.perturbed(mass=1.1)
r = T.run(model)
sys.stdout.buffer.write(pickle.dumps((r.t, r.theta, r.tau, [i.theta for i in r.impacts])))
"""


def test_a_changed_plant_is_not_answered_from_the_cache():
    first = run(MODEL)
    heavier = MODEL.perturbed(mass=1.1)  # a new model (the description is frozen), the same law
    second = run(heavier, controller_model=MODEL)
    assert first.theta.shape != second.theta.shape or not np.array_equal(first.theta, second.theta)
    # The heavier plant's run in this process (after the cached one) equals a fresh process's.
    here = run(heavier)
    out = subprocess.run(
        [sys.executable, "-c", FRESH.format(tests=str(Path(__file__).parent))],
        capture_output=True, check=True, timeout=300,
    )
    t, theta, tau, imp = pickle.loads(out.stdout)
    assert np.array_equal(here.t, t) and np.array_equal(here.theta, theta)
    assert np.array_equal(here.tau, tau, equal_nan=True)
    assert all(np.array_equal(i.theta, j) for i, j in zip(here.impacts, imp, strict=True))
    # And the first model again is the first run, bit for bit (its cached arrays untouched).
    again = run(MODEL)
    assert np.array_equal(again.theta, first.theta) and np.array_equal(again.t, first.t)


def test_a_controller_changed_in_place_is_the_changed_one():
    ct = ComputedTorque(MODEL, Q_REF, bandwidth=25.0)
    first = simulate(MODEL, ct, initial=(TH0, DTH0), **OPTS)
    ct.kp[:] = 0.5 * ct.kp  # mutated between the calls
    second = simulate(MODEL, ct, initial=(TH0, DTH0), **OPTS)
    fresh = run(MODEL, kp=ct.kp.copy())
    assert not np.array_equal(first.tau[:50], second.tau[:50])
    assert np.array_equal(second.theta, fresh.theta) and np.array_equal(second.tau, fresh.tau, equal_nan=True)


def test_initial_state_check_runs_on_each_new_state_and_terrain():
    ct = ComputedTorque(MODEL, Q_REF, bandwidth=25.0)
    ok = dict(initial=(TH0, DTH0), duration=0.01)
    simulate(MODEL, ct, **ok)
    # The stance thigh tipped so far that the swing foot is underground:
    # a different state, so checked (the ValueError names the point).
    low = TH0.copy()
    low[1] = -1.6
    with pytest.raises(ValueError, match="below the terrain"):
        simulate(MODEL, ct, initial=(low, DTH0), duration=0.01)
    # The first state again passes; in place, the same array object with new values is checked anew.
    simulate(MODEL, ct, **ok)
    th = TH0.copy()
    simulate(MODEL, ct, initial=(th, DTH0), duration=0.01)
    th[1] = -1.6
    with pytest.raises(ValueError, match="swing_foot is"):
        simulate(MODEL, ct, initial=(th, DTH0), duration=0.01)
    # The cached points with the foot placed below the ground's level: still checked.
    with pytest.raises(ValueError, match="below the terrain"):
        simulate(MODEL, ct, initial={"theta": TH0, "dtheta": DTH0, "foot": (0.0, -5.0)}, terrain=Flat(0.0),
                 duration=0.01)  # fmt: skip


def test_impacts_arrays_are_their_own_and_equal_their_rows():
    r = run(MODEL)
    assert len(r.impacts) >= 2
    a, b = r.impacts[0], r.impacts[1]
    before = b.theta.copy()
    a.theta[:] = 99.0  # one impact's array changed in place leaves every other field as it was
    assert np.array_equal(b.theta, before)
    assert not np.shares_memory(a.dtheta_plus, b.theta) and not np.shares_memory(a.theta, a.dtheta_minus)
    for imp in r.impacts:
        assert type(imp.time) is float and type(imp.step) is int and type(imp.admissible) is bool
        assert imp.theta.shape == (MODEL.n_links,) and imp.foot.shape == (2,)
        with pytest.raises(AttributeError):
            imp.time = 0.0  # still frozen
    ev = r.events[0]
    assert type(ev.time) is float and type(ev.kind).__name__ == "EventKind"
