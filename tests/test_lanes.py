"""Lane-vectorised plant kernels (bipedlab.dynamics.lanes) against the scalar engine."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bipedlab import models
from bipedlab.dynamics import kernels as K
from bipedlab.dynamics import lanes, lanes_codegen
from bipedlab.sim import _core

# numba's lane plant (the fallback of a build without a compiler; the C one: tests/test_c_lanes.py)
# and numba's rk4_step: with -n, on the numba group's worker, which compiles each once (D51).
pytestmark = pytest.mark.numba


def test_generated_module_is_the_generators_output():
    """The checked-in kernels cannot drift from their generator."""
    path = Path(lanes_codegen.__file__).with_name("_lanes_generated.py")
    assert path.read_text() == lanes_codegen.module_source()


def _plants(name, count=lanes.LANES, seed=0):
    m = models.get(name)
    rng = np.random.default_rng(seed)
    return [m.perturbed(mass=float(rng.uniform(0.6, 1.4)), inertia=float(rng.uniform(0.6, 1.4)),
                        com=float(rng.uniform(0.8, 1.2))) for _ in range(count)]  # fmt: skip


@pytest.mark.parametrize("name", ["tzafestas-small", "rabbit", "yang-kneeless"])
def test_lane_derivative_matches_the_scalar_kernel(name):
    plants = _plants(name)
    Ps = [p.engine.packed(0) for p in plants]
    n, k = plants[0].n_links, plants[0].n_inputs
    rng = np.random.default_rng(1)
    x = np.c_[rng.uniform(-0.6, 0.6, (len(Ps), n)), rng.uniform(-2, 2, (len(Ps), n))]
    tau = rng.uniform(-20, 20, (len(Ps), k))
    dx, ok = lanes.pack(Ps).derivative(x, tau)
    assert ok.all()
    for r, P in enumerate(Ps):
        ref = np.empty(2 * n)
        th = x[r, :n]
        K.state_derivative_fused_into(P, x[r], np.sin(th), np.cos(th), tau[r], ref, np.empty((n, n)),
                                      np.empty(n))  # fmt: skip
        assert np.allclose(dx[r], ref, rtol=1e-13, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("name", models.names())
def test_the_biped_zero_mass_entries_hold_for_every_layout(name):
    """The lane kernels leave out M_ij for the torso and swing-leg pairs (lanes_codegen.ZERO_PAIRS):
    exact zeros in every catalogue model, both stances, and plants perturbed segment by segment
    (the sweeps' plants); tests/test_dynamics_oracle.py finds them in Pinocchio's CRBA."""
    from bipedlab.models import uncertainty

    m = models.get(name)
    rng = np.random.default_rng(4)
    plants = [m] + [uncertainty.perturb(m, 1.5, pattern="random", seed=s) for s in range(5)]
    for p in plants:
        for stance in (0, 1):
            P = p.engine.packed(stance)
            assert lanes_codegen.tree_zeros_hold(P)
            D = np.empty((p.n_links, p.n_links))
            th = rng.uniform(-1.0, 1.0, p.n_links)
            K.mass_matrix_into(P, np.sin(th), np.cos(th), D)
            for i, j in lanes_codegen.ZERO_PAIRS[p.n_links]:
                assert D[i, j] == 0.0


def test_a_lane_with_a_singular_mass_matrix_is_flagged_alone():
    plants = _plants("tzafestas-small", 4)
    Ps = [p.engine.packed(0).copy() for p in plants]
    oM = lanes_codegen.HEADER + 2 * 5
    Ps[2][oM] = -1.0  # D_00 < 0: not positive definite
    x = np.zeros((4, 10))
    _, ok = lanes.pack(Ps).derivative(x, np.zeros((4, 4)))
    assert ok.tolist() == [True, True, False, True]


def test_lane_rk4_follows_the_simulators_rk4():
    """300 substeps of 0.5 ms, torques held: the lanes end where rk4_step ends, to rounding."""
    plants = _plants("tzafestas-small", 5, seed=3)
    Ps = [p.engine.packed(0) for p in plants]
    rng = np.random.default_rng(4)
    x0 = np.c_[rng.uniform(-0.1, 0.1, (5, 5)), rng.uniform(-0.5, 0.5, (5, 5))]
    x0[:, 1] += 0.15
    tau = rng.uniform(-3, 3, (5, 4))
    xl, ok = lanes.pack(Ps).rk4(x0, tau, 5e-4, 300)
    assert ok.all()
    n = 5
    for r, P in enumerate(Ps):
        x = x0[r].copy()
        xo, W = np.empty(10), np.empty((5, 10))
        s, c, D, acc = np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n)
        for _ in range(300):
            _core.rk4_step(P, x, tau[r], 5e-4, n, xo, W, s, c, D, acc, np.sin(x[:n]), np.cos(x[:n]))
            x = xo.copy()
        assert np.abs(xl[r] - x).max() <= 1e-11 * (1 + np.abs(x).max())


def test_recorded_substeps_are_the_lane_rk4s_and_their_accelerations():
    """rk4_record: its final state is LaneGroup.rk4's bit for bit; each recorded state is
    the state after that many substeps, with its sine and cosine; the recorded stage-1
    accelerations are the derivative at the recorded state; a lane whose mass matrix is not
    positive definite is flagged in the substep's ok row only for that lane."""
    plants = _plants("tzafestas-small", 6, seed=7)
    Ps = [p.engine.packed(0).copy() for p in plants]
    rng = np.random.default_rng(8)
    x0 = np.c_[rng.uniform(-0.1, 0.1, (6, 5)), rng.uniform(-0.5, 0.5, (6, 5))]
    x0[:, 1] += 0.15
    tau = rng.uniform(-3, 3, (6, 4))
    n, L, steps, h = 5, lanes.LANES, 4, 5e-4
    Rx, Ra, Rs, Rc, Rok = _record_flat(Ps, x0, tau, h, steps)
    Rx = Rx.reshape(steps + 1, 2 * n, L)
    assert (Rok == 1.0).all()
    for st in range(steps + 1):
        xs, _ = lanes.pack(Ps).rk4(x0, tau, h, st)
        assert np.array_equal(Rx[st, :, :6].T, xs)
        assert np.allclose(Rs.reshape(steps + 1, n, L)[st, :, :6].T, np.sin(xs[:, :n]), rtol=0, atol=4e-16)
        assert np.allclose(Rc.reshape(steps + 1, n, L)[st, :, :6].T, np.cos(xs[:, :n]), rtol=0, atol=4e-16)
        if st < steps:
            dx, _ = lanes.pack(Ps).derivative(xs, tau)
            acc = Ra.reshape(steps, n, L)[st, :, :6].T
            assert np.allclose(acc, dx[:, n:], rtol=1e-12, atol=1e-12 * np.abs(dx).max())
    Ps[4][lanes_codegen.HEADER + 2 * n] = -1.0  # D_00 < 0 for robot 4
    Rok = _record_flat(Ps, x0, tau, h, 1)[4]
    assert Rok[:6].tolist() == [1.0, 1.0, 1.0, 1.0, 0.0, 1.0]


def _record_flat(Ps, x0, tau, h, steps):
    """rk4_record of the 5-link robots Ps from x0 with tau held: its flat (Rx, Ra, Rs, Rc, Rok)."""
    n, k = 5, 4
    g = lanes.pack(Ps)
    g._set("x", x0, 2 * n)
    g._set("tau", tau, k)
    o = g.layout
    X = g.buffer[o["x"] : o["x"] + 2 * n].reshape(-1).copy()
    Rx, Ra, Rs, Rc, Rok, Wk = lanes.record_buffers(n, steps)
    lanes.rk4_record(g.buffer.reshape(-1), X, h, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk)
    return Rx, Ra, Rs, Rc, Rok


def _record(Ps, x0, tau, h, steps):
    """rk4_record of the robots Ps from x0: (Rx, Rs, Rc) as (steps + 1, rows, count) arrays."""
    n, L = 5, lanes.LANES
    Rx, _, Rs, Rc, _ = _record_flat(Ps, x0, tau, h, steps)
    c = len(Ps)
    return (Rx.reshape(steps + 1, 2 * n, L)[..., :c], Rs.reshape(steps + 1, n, L)[..., :c],
            Rc.reshape(steps + 1, n, L)[..., :c])  # fmt: skip


def test_chained_accepted_state_trigonometry_stays_within_ulps_of_libm():
    """rk4_record's sines and cosines of the accepted states come by angle addition from the
    previous substep's (d = x_new - x), re-anchored on sincos at each call and after MAX_CHAIN
    chained substeps. Bound: sincos's own 2 ulps plus an ulp per chained substep, both
    absolutely (in units of 2^-53, half an ulp of 1) and relatively where |sin| or |cos| >
    0.25 (measured over 9 substeps, rates to 20 rad/s: 2 half-ulps of 1, 3 ulps relative). A
    link whose step exceeds SHIFT_MAX (here 150 rad/s, 0.075 rad per substep) takes libm
    instead of a chained step."""
    plants = _plants("tzafestas-small", seed=12)
    Ps = [p.engine.packed(0) for p in plants]
    rng = np.random.default_rng(13)
    L, n, h, steps = lanes.LANES, 5, 5e-4, 2 * lanes.MAX_CHAIN + 1  # two chains and a re-anchor
    bound = lanes.MAX_CHAIN + 2
    worst, chained = 0.0, 0
    for _ in range(40):
        x0 = np.c_[rng.uniform(-3, 3, (L, n)), rng.uniform(-20, 20, (L, n))]
        x0[3, n + 2] = 150.0  # robot 3's link 2: beyond SHIFT_MAX, libm's every substep
        Rx, Rs, Rc = _record(Ps, x0, rng.uniform(-3, 3, (L, 4)), h, steps)
        th = Rx[:, :n]
        ds, dc = np.empty(th.size), np.empty(th.size)
        lanes.sincos_into(th.reshape(-1).copy(), ds, dc)  # each state's own sincos
        for got, f, direct in ((Rs, math.sin, ds), (Rc, math.cos, dc)):
            ref = np.vectorize(f)(th)
            err = np.abs(got - ref)
            assert err.max() <= bound * 2.0**-53
            big = np.abs(ref) > 0.25
            worst = max(worst, float((err[big] / np.spacing(np.abs(ref[big]))).max()))
            anchors = [0, lanes.MAX_CHAIN + 1]  # sincos there; libm where a chain would be
            assert np.array_equal(np.delete(got[:, 2, 3], anchors), np.delete(ref[:, 2, 3], anchors))
            chained += int((direct.reshape(th.shape) != got).sum())
    assert worst <= bound
    assert chained > 0  # the chain is in use: not the direct sincos of each state


def test_vectorised_sincos_is_within_two_ulps_of_libm():
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-4, 4, 50000), rng.uniform(-1e5, 1e5, 50000), [0.0, -0.0, math.pi / 4]])
    s, c = np.empty_like(x), np.empty_like(x)
    lanes.sincos_into(x, s, c)
    for got, want in ((s, np.sin(x)), (c, np.cos(x))):
        err = np.abs(got - want)
        assert err.max() <= 2.3e-16  # about an ulp of 1
        big = np.abs(want) > 1e-3
        assert (err[big] <= 2 * np.spacing(np.abs(want[big]))).all()


def test_sincos_falls_back_to_libm_beyond_its_range_and_for_nan():
    x = np.array([1e7, -3e9, np.nan, np.inf])
    s, c = np.empty(4), np.empty(4)
    lanes.sincos_into(x, s, c)
    with np.errstate(invalid="ignore"):
        assert np.array_equal(s, np.sin(x), equal_nan=True)
        assert np.array_equal(c, np.cos(x), equal_nan=True)


def test_lane_group_validates_its_input():
    small = models.get("tzafestas-small").engine.packed(0)
    yang = models.get("yang-kneeless").engine.packed(0)
    with pytest.raises(ValueError, match=f"1 to {lanes.LANES} robots"):
        lanes.pack([])
    with pytest.raises(ValueError, match=f"1 to {lanes.LANES} robots"):
        lanes.pack([small] * (lanes.LANES + 1))
    with pytest.raises(ValueError, match="same \\(links, inputs\\)"):
        lanes.pack([small, yang])
    coupled = small.copy()
    oM = lanes_codegen.HEADER + 2 * 5
    coupled[oM + 2 * 5 + 3] = 0.1  # torso coupled with the swing femur: not a biped's layout
    with pytest.raises(ValueError, match=r"packed\[1\].*zero mass-matrix"):
        lanes.pack([small, coupled])
    with pytest.raises(ValueError, match="P: the lane kernels assume"):
        lanes.forward_dynamics_many(coupled, np.zeros((1, 5)), np.zeros((1, 5)), np.zeros((1, 4)))
    g = lanes.pack([small, small])
    with pytest.raises(ValueError, match="x: expected shape \\(2, 10\\)"):
        g.derivative(np.zeros((3, 10)), np.zeros((2, 4)))
    with pytest.raises(ValueError, match="tau: every entry must be finite"):
        g.derivative(np.zeros((2, 10)), np.full((2, 4), np.nan))
    with pytest.raises(ValueError, match="h must be a positive number"):
        g.rk4(np.zeros((2, 10)), np.zeros((2, 4)), -1e-3, 2)
    with pytest.raises(ValueError, match="steps must be a non-negative integer"):
        g.rk4(np.zeros((2, 10)), np.zeros((2, 4)), 1e-3, 1.5)


@pytest.mark.parametrize("name", ["tzafestas-small", "yang-kneeless"])
def test_forward_dynamics_many_matches_the_row_wise_kernel(name):
    model = models.get(name)
    P = model.engine.packed(0)
    n, k = model.n_links, model.n_inputs
    rng = np.random.default_rng(6)
    N = 3 * lanes.LANES + 5  # full lane groups and a tail
    th, dth, tau = rng.uniform(-1, 1, (N, n)), rng.uniform(-3, 3, (N, n)), rng.uniform(-10, 10, (N, k))
    ref = np.empty((N, n))
    K.forward_dynamics_batch(P, th, dth, tau, ref)
    got = lanes.forward_dynamics_many(P, th, dth, tau)
    assert np.allclose(got, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    bad = P.copy()
    bad[lanes_codegen.HEADER + 2 * n] = -1.0  # D_00 < 0 everywhere: every row NaN
    assert np.isnan(lanes.forward_dynamics_many(bad, th, dth, tau)).all()
    with pytest.raises(ValueError, match="tau: expected shape"):
        lanes.forward_dynamics_many(P, th, dth, tau[:, :1])


@pytest.mark.parametrize("n, k", lanes_codegen.SIZES)
def test_compiled_row_offsets_are_the_layouts(n, k):
    """lanes._rows restates lanes_codegen.layout as constants for LLVM: they must agree."""
    o = lanes_codegen.layout(n, k)
    assert lanes._rows(n, k) == (o["x"], o["s"], o["c"], o["dx"], o["ok"], o["rows"])
