"""The faster forms of a mixed plan's builds and keys (docs/decisions.md D107 (refusespeed)) give what the
forms they replaced gave, bit for bit, and their keys tell apart what those told apart.

The references here are the replaced forms themselves, written out (the per-piece Hermite solve, the
arrays' sum of a chain of ramps), not stored numbers; ``benchmarks/plan_bits.py`` compares whole plans.
"""

import numpy as np

from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import tzafestas as TZ
from bipedlab.gaits.reference import PiecewisePolynomial
from bipedlab.terrain import Staircase
from test_stair_designs import SMALL


def _hermite_per_piece(t, q, v, a):
    """The quintic Hermite coefficients as they were found before D107: one solve per piece."""
    C = np.zeros((t.size - 1, q.shape[1], 6))
    for i in range(t.size - 1):
        h = t[i + 1] - t[i]
        A = np.array([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                      [1, h, h**2, h**3, h**4, h**5], [0, 1, 2 * h, 3 * h**2, 4 * h**3, 5 * h**4],
                      [0, 0, 2, 6 * h, 12 * h**2, 20 * h**3]])  # fmt: skip
        C[i] = np.linalg.solve(A, np.stack([q[i], v[i], a[i], q[i + 1], v[i + 1], a[i + 1]])).T
    return C


def test_the_stacked_hermite_solve_gives_the_per_piece_coefficients_bit_for_bit():
    rng = np.random.default_rng(3)
    for _ in range(200):
        m = int(rng.integers(1, 10))
        t = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-3, 0.3, m))])
        q, v, a = (rng.normal(size=(m + 1, 4)) * rng.choice([1e-3, 1.0, 30.0]) for _ in range(3))
        got = PiecewisePolynomial.hermite(t, q, v, a).coefficients
        assert got.tobytes() == _hermite_per_piece(t, q, v, a).tobytes()


def test_a_chain_of_ramps_sums_as_the_arrays_did_bit_for_bit():
    rng = np.random.default_rng(4)
    for _ in range(200):
        z = rng.normal(size=4)
        ramps = (TZ._Ramp(z[0], z[1], 0.0, 0.3), TZ._Launch(z[1], z[2], 0.1, 0.4, *rng.normal(size=2)),
                 TZ._Match(rng.normal(), 0.2), TZ._StartAccel(rng.normal(), 0.2))  # fmt: skip
        chain = TZ._Chain(np.float64(z[3]), *ramps)
        for t in (0.0, 0.1, 0.2, 0.4, 0.5, float(rng.uniform(0.0, 0.5))):
            out = np.array([z[3], 0.0, 0.0])  # the form before D107
            for r in ramps:
                out += np.array(r(t)) - (r.z0, 0.0, 0.0)
            assert np.array(chain(t)).tobytes() == out.tobytes()


def test_the_kept_hash_keys_equal_models_equal_and_others_apart():
    import dataclasses

    twin = dataclasses.replace(SMALL)  # another object, equal by value
    assert twin is not SMALL and twin == SMALL
    assert MB._exact(twin) == MB._exact(SMALL) and hash(MB._exact(twin)) == hash(MB._exact(SMALL))
    other = dataclasses.replace(SMALL, name=SMALL.name + "~other")
    assert MB._exact(other) != MB._exact(SMALL)
    assert MB._exact((SMALL, 0.5, -0.0)) != MB._exact((SMALL, 0.5, 0.0))  # a zero's sign, as before
    assert MB._exact({"a": 1.0}) != MB._exact({"a": 1})


def test_a_staircases_options_are_shared_by_value_and_kept_apart_by_any_field():
    """The simulator's validated option sets are shared by staircases equal in every field (D107): one
    rise, its zero's sign, the tread or the start changed gives another set."""
    import importlib

    sim = importlib.import_module("bipedlab.sim.simulate")

    def key(terrain):
        given = {"terrain": terrain, "steps": 1, "contact": "record"}
        values = sim._opts.shared(sim._opts.resolve(None, given))
        return sim._options_key(5, 4, 0.8, values)

    base = Staircase(rises=(0.05, -0.02, 0.0), tread=0.362, start=0.2)
    assert key(Staircase(rises=(0.05, -0.02, 0.0), tread=0.362, start=0.2)) == key(base) is not None
    for other in (Staircase(rises=(0.05, -0.021, 0.0), tread=0.362, start=0.2),
                  Staircase(rises=(0.05, -0.02, -0.0), tread=0.362, start=0.2),
                  Staircase(rises=(0.05, -0.02, 0.0), tread=0.36, start=0.2),
                  Staircase(rises=(0.05, -0.02, 0.0), tread=0.362, start=0.25)):  # fmt: skip
        assert key(other) != key(base)


def test_the_kept_start_accelerations_are_the_fresh_solve_s_and_keyed_by_the_load_and_lift():
    """A state's least-norm start accelerations are kept by the state and the target (D107): each load (a
    descent's) and each lift (a transition's) gets the solve of its own target, bit for bit."""
    from bipedlab.control.computed_torque import torso_vertical_outputs

    R = torso_vertical_outputs(SMALL)
    th = np.array([0.2, 0.2, 0.0, 0.5, 0.1])
    dth = np.array([1.1, 0.9, 0.1, -0.4, 0.3])
    mg = SMALL.total_mass * SMALL.gravity
    TZ._ACCELS.clear()
    for load in (1.0, 1.1, 1.0):
        f0, J = TZ._static_system(SMALL, R, th, dth)
        fresh = np.linalg.lstsq(J, np.array([0.0, load * mg]) - f0, rcond=None)[0]
        assert TZ._static_reaction_accels(SMALL, R, th, dth, load).tobytes() == fresh.tobytes()
    for lift in (2.0, 0.5, 2.0):
        f0, J = TZ._lifting_system(SMALL, R, th, dth)
        fresh = np.linalg.lstsq(J, np.array([0.0, mg, lift]) - f0, rcond=None)[0]
        assert TZ._lifting_accels(SMALL, R, th, dth, lift).tobytes() == fresh.tobytes()
    got = TZ._static_reaction_accels(SMALL, R, th, dth)
    got[0] += 1.0  # the caller's own copy: the kept one unchanged
    assert TZ._static_reaction_accels(SMALL, R, th, dth)[0] == got[0] - 1.0
