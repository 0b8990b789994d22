"""The Engine's calls on the C core (``_csrc/module.c``: METH_FASTCALL functions reading arrays
through the buffer protocol, D42): the same values, bit for bit, as the same kernels called
through ctypes (``Engine.K``); the arguments they decline (then validated in Python, with the
same errors as ever); and their codes.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import _ccore as CC
from bipedlab import models

pytestmark = pytest.mark.skipif(CC.load() is None, reason="the compiled core is not built")

MODEL = models.get("tzafestas-small")


@pytest.fixture(scope="module")
def eng():
    e = MODEL.engine
    if e._c is None:
        pytest.skip("the engine runs on numba (BIPEDLAB_CORE=numba)")
    return e


def _state(seed=0):
    rng = np.random.default_rng(seed)
    n, k = MODEL.n_links, MODEL.n_inputs
    return rng.uniform(-0.5, 0.5, n), rng.normal(0, 1.0, n), rng.normal(0, 5.0, k), rng.normal(0, 2.0, n)


def _trig(eng, th):
    s, c = np.empty(eng.n), np.empty(eng.n)
    eng.K.trig_into(th, s, c)  # the C trigonometry, through ctypes
    return s, c


@pytest.mark.parametrize("stance", [0, 1])
@pytest.mark.parametrize("seed", range(4))
def test_each_call_equals_the_ctypes_kernel_bit_for_bit(eng, stance, seed):
    th, dth, tau, ddth = _state(seed)
    K, P, n = eng.K, eng._P[stance], eng.n
    s, c = _trig(eng, th)

    def ref(fn, *args, shape):
        out = np.empty(shape)
        fn(P, *args, out)
        return out

    cases = {
        "mass_matrix": (eng.mass_matrix(th, stance), ref(K.mass_matrix_into, s, c, shape=(n, n))),
        "bias": (eng.bias(th, dth, stance), ref(K.bias_into, s, c, dth, shape=n)),
        "gravity": (eng.gravity(th, stance), ref(K.gravity_into, s, shape=n)),
        "coriolis": (eng.coriolis(th, dth, stance), ref(K.coriolis_into, s, c, dth, shape=(n, n))),
        "flight_mass_matrix": (eng.flight_mass_matrix(th, stance),
                               ref(K.flight_mass_matrix_into, s, c, shape=(n + 2, n + 2))),
        "flight_bias": (eng.flight_bias(th, dth, stance), ref(K.flight_bias_into, s, c, dth, shape=n + 2)),
        "ground_reaction": (eng.ground_reaction(th, dth, ddtheta=ddth, stance=stance),
                            ref(K.ground_reaction_into, s, c, dth, ddth, shape=2)),
    }  # fmt: skip
    ws = (np.empty(n), np.empty(n), np.empty((n, n)))
    fd = np.empty(n)
    assert K.forward_dynamics_into(P, th, dth, tau, fd, *ws)
    cases["forward_dynamics"] = (eng.forward_dynamics(th, dth, tau, stance), fd)
    force = eng.generalized_force(tau)
    fg = np.empty(n)
    assert K.forward_dynamics_generalized_into(P, th, dth, force, fg, *ws)
    cases["forward_dynamics_generalized"] = (eng.forward_dynamics_generalized(th, dth, force, stance), fg)
    for kind in ("symmetric", "rowwise"):
        cols = eng.regressor_columns(kind)
        Y = np.empty((n, cols.shape[0]))
        K.regressor_into(P, cols, s, c, dth, ddth, Y)
        cases[f"regressor {kind}"] = (eng.regressor(th, dth, ddth, kind, stance), Y)
    dtp, imp, vb, ok = K.impact(P, th, dth)
    got = eng.impact(th, dth, stance)
    cases["impact"] = (np.concatenate([got.dtheta, got.impulse, got.stance_foot_velocity]),
                       np.concatenate([dtp, imp, vb]))  # fmt: skip
    for name, (a, b) in cases.items():
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), name


def test_the_batches_equal_the_ctypes_kernels_bit_for_bit(eng):
    rng = np.random.default_rng(5)
    N, n, k = 17, eng.n, eng.n_inputs
    th, dth, tau = rng.uniform(-0.5, 0.5, (N, n)), rng.normal(size=(N, n)), rng.normal(size=(N, k))
    K, P = eng.K, eng._P[1]
    out = np.empty((N, n))
    K.forward_dynamics_batch(P, th, dth, tau, out)
    assert eng.forward_dynamics_batch(th, dth, tau, 1).tobytes() == out.tobytes()
    D = np.empty((N, n, n))
    K.mass_matrix_batch(P, th, D)
    assert eng.mass_matrix_batch(th, 1).tobytes() == D.tobytes()
    K.bias_batch(P, th, dth, out)
    assert eng.bias_batch(th, dth, 1).tobytes() == out.tobytes()
    ref = np.empty((N, n)), np.empty((N, 2)), np.empty((N, 2))
    K.impact_batch(P, th, dth, *ref)
    got = eng.impact_batch(th, dth, 1)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(got, ref, strict=True))


def test_declined_arguments_get_code_1_and_the_engine_validates_them(eng):
    c, Ps, n = eng._c, eng._P, eng.n
    th, dth, tau, _ = _state()
    good = (th, dth, tau, np.empty(n))
    assert c.forward_dynamics(Ps, 0, *good) == 0
    bad_theta = {
        "list": th.tolist(),
        "float32": th.astype(np.float32),
        "non-contiguous": np.repeat(th, 2)[::2],
        "wrong length": np.zeros(n + 1),
        "2-D": th[None, :],
        "big-endian": th.astype(">f8"),
        "NaN": np.where(np.arange(n) == 2, np.nan, th),
        "inf": np.full(n, np.inf),
    }
    for why, bad in bad_theta.items():
        assert c.forward_dynamics(Ps, 0, bad, dth, tau, np.empty(n)) == 1, why
    for why, stance in {"bool": True, "float": 1.0, "numpy int": np.int64(1), "2": 2, "-1": -1}.items():
        assert c.forward_dynamics(Ps, stance, *good) == 1, why
    ro = np.empty(n)
    ro.setflags(write=False)
    assert c.forward_dynamics(Ps, 0, th, dth, tau, ro) == 1  # a read-only output
    assert c.forward_dynamics((Ps[0],), 0, *good) == 1  # not the engine's pair
    assert c.mass_matrix(Ps, 0, th, np.empty(n)) == 1  # D must be (n, n)
    with pytest.raises(TypeError, match="takes 6 arguments"):
        c.forward_dynamics(Ps, 0, th)
    # The engine, given what the extension declines: the values of the validated path, the errors.
    fd = eng.forward_dynamics(th, dth, tau)
    np.testing.assert_array_equal(eng.forward_dynamics(th.tolist(), dth, tau), fd)
    th32 = th.astype(np.float32)
    np.testing.assert_array_equal(eng.mass_matrix(th32), eng.mass_matrix(th32.astype(float)))
    np.testing.assert_array_equal(eng.bias(th, dth, np.int64(1)), eng.bias(th, dth, 1))
    with pytest.raises(ValueError, match="theta must be finite"):
        eng.mass_matrix(bad_theta["NaN"])
    with pytest.raises(ValueError, match="dtheta must have shape"):
        eng.coriolis(th, np.zeros(n + 1))
    with pytest.raises(ValueError, match="stance must be 0 or 1"):
        eng.gravity(th, True)
    with pytest.raises(ValueError, match="tau must be finite"):
        eng.ground_reaction(th, dth, tau=np.full(eng.n_inputs, np.nan))
    with pytest.raises(ValueError, match="kind must be"):
        eng.regressor(th, dth, dth, kind="other")
    with pytest.raises(ValueError, match="same number of rows"):
        eng.forward_dynamics_batch(np.zeros((3, n)), np.zeros((2, n)), np.zeros((3, eng.n_inputs)))
    with pytest.raises(ValueError, match="row 1"):
        eng.bias_batch(np.vstack([th, th * np.nan]), np.zeros((2, n)))


def test_a_singular_mass_matrix_is_code_2_and_a_valueerror(eng):
    th, dth, tau, _ = _state()
    P = eng._P[0].copy()
    off = 4 + 2 * eng.n  # M, after the header and sx, sy (dynamics/layout.py)
    P[off : off + eng.n**2] = 0.0
    assert eng._c.forward_dynamics((P, P), 0, th, dth, tau, np.empty(eng.n)) == 2
    assert eng._c.forward_dynamics_generalized((P, P), 0, th, dth, dth, np.empty(eng.n)) == 2
    e = MODEL.engine.__class__(MODEL)
    e._P = (P, P)
    with pytest.raises(ValueError, match="mass matrix is singular"):
        e.forward_dynamics(th, dth, tau)
