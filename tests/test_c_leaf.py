"""The leaf C sources of the compiled core (src/bipedlab/_csrc) against their numba originals.

Each C function is a line-by-line port of a numba function (dynamics/kernels.py,
control/_laws.py, gaits/reference.py, terrain.py), with the same arithmetic in the same order.
The two agree to rounding, not bit for bit in general: numba compiles some kernels with FMA
contraction (``fastmath={"contract"}``: the integrator's derivative and the 5 x 5 block solve),
for the host CPU, while the C is compiled with ``-O3 -fno-math-errno`` for the baseline target
(no FMA on x86-64). So the tolerances below are rounding bounds, stated where they are used:

* ``ULPS`` (8 eps, relative to the sum of the magnitudes of the terms, :func:`_scale`) for
  the kernels that are sums of products (mass matrix, bias, forces, points, the regressor...):
  each output is a sum of <= 2n products, each rounded once or fused, a few ulps of the terms'
  magnitude at most. On x86-64 the non-contracted kernels agree bit for bit.
* 4 eps cond(D), relative to the solution's norm, for what goes through a factorization
  (accelerations, :func:`_solve_bound`): the first-order forward error of a solve whose
  inputs differ by rounding (measured at most 0.98 eps cond(D)). The impact map is bit for
  bit on the catalogue's models (numba does not contract it).
* The laws: CT and SMC read accelerations' worth of arithmetic (a mass matrix, a bias, the
  output maps, square roots and exponentials of the bounds): relative 1e-12 of the torque
  scale, which is ~1e4 x eps, still 1e-9 and more below any physical difference (a 1e-9 rad
  perturbation of the state moves the torques by ~1e-7 relative: tested).
"""

from __future__ import annotations

import ctypes
import platform
import re

import numpy as np
import pytest

import c_leaf
from bipedlab import models, terrain
from bipedlab.control import _laws as L
from bipedlab.dynamics import kernels as K
from bipedlab.dynamics.layout import HEADER, offsets
from bipedlab.gaits.reference import PiecewisePolynomial, StepReference, reference_eval

EPS = np.finfo(float).eps
ULPS = 8 * EPS
CATALOGUE = ("tzafestas-small", "tzafestas-human", "rabbit", "yang-kneeless", "compass-gait")


@pytest.fixture(scope="session")
def leaf(tmp_path_factory):
    if c_leaf.compiler() is None:
        pytest.skip("no C compiler (cc, gcc or clang) on the PATH: the C core cannot be built here")
    lib, _ = c_leaf.build(tmp_path_factory.mktemp("c_leaf"))
    return c_leaf.Leaf(lib)


def _scale(*terms):
    """Elementwise sum of |terms|: the magnitude a sum of these terms is rounded against."""
    return sum(np.abs(t) for t in terms)


def _close(c, ref, scale, rtol=ULPS):
    c, ref = np.asarray(c, float), np.asarray(ref, float)
    err = np.abs(c - ref)
    bound = rtol * (np.broadcast_to(scale, ref.shape) + np.finfo(float).tiny)
    assert np.all(err <= bound), f"max |C - numba| = {err.max():.3e}, bound {bound[err > bound].min():.3e}"


def _synthetic(rng, n, k):
    """A packed array of a physically consistent n-link tree with k inputs (not a catalogue
    size): random points, masses, inertias and frame signs; M = sum m A A^T + diag(I), so D is
    positive definite wherever the link vectors are independent (always: u_i' are unit)."""
    o = offsets(n, k)
    P = np.zeros(o["size"])
    A = np.abs(rng.normal(0.3, 0.1, size=(n + 2, n))) * (rng.random((n + 2, n)) < 0.7)
    m = rng.uniform(0.5, 5.0, n + 2)
    inertia = rng.uniform(0.01, 0.5, n)
    M = (A.T * m) @ A + np.diag(inertia)
    P[:4] = (n, 9.81, m.sum(), k)
    P[o["sx"] : o["sx"] + n] = rng.choice([-1.0, 1.0], n)
    P[o["sy"] : o["sy"] + n] = rng.choice([-1.0, 1.0], n)
    P[o["M"] : o["M"] + n * n] = M.ravel()
    P[o["mu"] : o["mu"] + n] = m @ A
    P[o["foot"] : o["foot"] + n] = rng.uniform(0.0, 0.5, n)
    P[o["hip"] : o["hip"] + n] = rng.uniform(0.0, 0.5, n)
    P[o["E"] : o["E"] + n * k] = rng.normal(size=n * k)
    P[o["R"] : o["R"] + n * n] = rng.normal(size=n * n)
    return P


def _plants():
    """(label, P): both stances of the catalogue's models and synthetic sizes (the generic
    copies: 4 links / 3 inputs, 5 / 3 (the block solve at a run-time size), 7 / 6)."""
    out = []
    for name in CATALOGUE:
        eng = models.get(name).engine
        out += [(f"{name}/{s}", eng.packed(s)) for s in (0, 1)]
    rng = np.random.default_rng(19)
    out += [(f"synthetic-{n}-{k}", _synthetic(rng, n, k)) for n, k in ((4, 3), (5, 3), (7, 6))]
    # The 5-link / 4-input copies (D41): without the biped's zero couplings (the full block
    # solve) and with them (the copy that leaves them out).
    full = _synthetic(rng, 5, 4)
    out += [("synthetic-5-4-coupled", full), ("synthetic-5-4-tree", _tree(full))]
    return out


def _tree(P):
    """P with the planar biped's zero couplings M_23 = M_24 = 0 (torso and swing leg side by side
    on the hip), and the diagonal raised to the absolute row sums, so that D = M o g (|g| <= 1,
    g_ii = 1) stays diagonally dominant, hence positive definite."""
    P = P.copy()
    o = offsets(5, 4)
    M = P[o["M"] : o["M"] + 25].reshape(5, 5)
    M[2, 3] = M[3, 2] = M[2, 4] = M[4, 2] = 0.0
    M += np.diag(np.abs(M).sum(axis=1))
    return P


PLANTS = _plants()
IDS = [p[0] for p in PLANTS]


def _state(rng, n, spread=1.2, rate=3.0):
    return rng.uniform(-spread, spread, n), rng.normal(0.0, rate, n)


def _mass(P, s, c):
    n = int(P[0])
    D = np.empty((n, n))
    K.mass_matrix_into(P, s, c, D)
    return D


# -- coverage of the port -------------------------------------------------------------------------


def test_every_called_kernel_has_a_c_port():
    """Every kernels.py function that sim/_core.py and control/_laws.py (K.name) or engine.py
    (self.K.name) call has a bl_ counterpart in kernels.h (a private _name: bl_name)."""
    src = c_leaf.CSRC.parents[1] / "bipedlab"
    used = set()
    for rel, pat in (("sim/_core.py", r"\bK\.(\w+)"), ("control/_laws.py", r"\bK\.(\w+)"),
                     ("dynamics/engine.py", r"self\.K\.(\w+)")):  # fmt: skip
        used |= set(re.findall(pat, (src / rel).read_text()))
    assert {"state_derivative_forced_into", "impact_into", "mass_matrix_into", "regressor_into"} <= used
    header = (c_leaf.CSRC / "kernels.h").read_text()
    numba_only = {"_stack_array", "_stack_vector"}  # numba's stack allocation: C has arrays
    missing = [u for u in sorted(used - numba_only) if not re.search(rf"\bbl_{u.lstrip('_')}\(", header)]
    assert not missing, f"no C port of {missing}"


def test_every_law_kind_is_dispatched():
    """The C dispatch names every kind _laws.py defines (EXTERNAL: the caller's torques, core.c),
    with the values of the header generated from _laws.py (laws.h includes it)."""
    header = (c_leaf.CSRC / "schema.h").read_text()
    assert '#include "schema.h"' in (c_leaf.CSRC / "laws.h").read_text()
    source = (c_leaf.CSRC / "laws.c").read_text() + (c_leaf.CSRC / "core.c").read_text()
    for name in ("PASSIVE", "PD", "COMPUTED_TORQUE", "EXTERNAL", "SLIDING_MODE"):
        assert re.search(rf"#define BL_{name} {getattr(L, name)}\b", header)
        assert re.search(rf"\bBL_{name}\b", source), f"BL_{name} not dispatched"


def test_prototypes_load(leaf):
    assert len(leaf.protos) > 50
    for name in leaf.protos:
        assert hasattr(leaf.lib, name)


# -- terrain ---------------------------------------------------------------------------------------


def _terrains():
    return [
        terrain.Flat(0.03),
        terrain.Stairs(rise=0.1, tread=0.3, start=0.2, count=4),
        terrain.Stairs(rise=0.07, tread=0.25, start=-0.1, count=3, direction="down"),
        terrain.Staircase(rises=(0.05, -0.08, 0.1), tread=0.3, start=0.1),
        terrain.Slope(slope=-0.2, start=0.4),
        terrain.HeightFunction(lambda x: 0.05 * np.sin(3 * x), x_min=-1.0, x_max=3.0, resolution=0.01),
    ]


@pytest.mark.parametrize("ter", _terrains(), ids=lambda t: type(t).__name__)
def test_terrain(leaf, ter):
    T = np.ascontiguousarray(ter.packed(), dtype=float)
    rng = np.random.default_rng(1)
    xs = np.concatenate([rng.uniform(-2.0, 4.0, 2000), [T[1], -1.0, 3.0, 0.2, 0.5, 1.1, 0.1 + 0.15, 0.8]])
    if T[0] in (terrain.STAIRS, terrain.STAIRCASE):  # the risers and the ties half a tread apart
        x0, tread = (T[1], T[3]) if T[0] == terrain.STAIRS else (T[1], T[2])
        xs = np.concatenate([xs, x0 + tread * np.arange(-1, 6), x0 + tread * (np.arange(-1, 6) + 0.5)])
    for x in xs:
        x = float(x)
        ref = terrain.terrain_height(T, x)
        _close(leaf.terrain_height(T, x), ref, _scale(ref, T[1:].max()))
        assert leaf.terrain_slope(T, x) == pytest.approx(terrain.terrain_slope(T, x), rel=ULPS, abs=1e-300)
        for tol in (1e-6, 0.01, 0.2):
            assert bool(leaf.riser_near(T, x, tol)) == terrain.riser_near(T, x, tol)


def test_terrain_by_hand(leaf):
    """Hand-checkable values: the 3rd tread of 0.1 m stairs is at 0.3 m, the ramp's height is
    slope (x - start), and a riser 1 mm away is near at 2 mm but not at 0.5 mm."""
    T = terrain.Stairs(rise=0.1, tread=0.3, start=0.2, count=4).packed()
    assert leaf.terrain_height(T, 0.2 + 2 * 0.3 + 0.1) == pytest.approx(0.3)
    assert leaf.terrain_height(T, 0.1) == 0.0
    assert leaf.terrain_height(T, 10.0) == pytest.approx(0.4)  # level after the last stair
    assert leaf.riser_near(T, 0.501, 0.002) and not leaf.riser_near(T, 0.501, 0.0005)
    S = terrain.Slope(slope=0.1, start=1.0).packed()
    assert leaf.terrain_height(S, 3.0) == pytest.approx(0.2) and leaf.terrain_slope(S, 3.0) == 0.1


# -- reference --------------------------------------------------------------------------------------


def test_reference(leaf):
    rng = np.random.default_rng(2)
    for _ in range(20):
        nj = int(rng.integers(1, 6))
        tables = []
        for _ in range(int(rng.integers(1, 4))):
            m = int(rng.integers(1, 6))
            knots = np.cumsum(rng.uniform(0.05, 0.3, m + 1)) - 0.1
            deg = int(rng.integers(0, 6))
            tables.append(PiecewisePolynomial(knots, rng.normal(size=(m, nj, deg + 1))))
        rp = StepReference(tuple(tables)).packed()
        ts = np.concatenate([rng.uniform(-0.5, 2.0, 60), tables[0].knots, [tables[-1].knots[-1]]])
        for t in ts:
            for step in range(len(tables) + 2):
                ref = np.empty((3, nj))
                got = np.empty((3, nj))
                reference_eval(rp, float(t), step, ref[0], ref[1], ref[2])
                leaf.reference_eval(rp, float(t), step, got[0], got[1], got[2])
                # Horner's: each step rounds against (|v| + |c|) growing to the sum of |c_p tau^p|.
                _close(got, ref, 64 * (np.abs(ref) + np.abs(rp).max()) * max(1.0, abs(t)) ** 5)


def test_reference_by_hand(leaf):
    """q = 1 + 2 t + 3 t^2 on [0, 1]: q(0.5) = 2.75, dq = 5, ddq = 6; held after the end."""
    rp = StepReference((PiecewisePolynomial([0.0, 1.0], [[[1.0, 2.0, 3.0]]]),)).packed()
    q, dq, ddq = np.empty(1), np.empty(1), np.empty(1)
    leaf.reference_eval(rp, 0.5, 0, q, dq, ddq)
    assert (q[0], dq[0], ddq[0]) == (2.75, 5.0, 6.0)
    leaf.reference_eval(rp, 1.5, 3, q, dq, ddq)
    assert (q[0], dq[0], ddq[0]) == (6.0, 0.0, 0.0)


# -- kernels: the sums of products ------------------------------------------------------------


@pytest.mark.parametrize("label,P", PLANTS, ids=IDS)
def test_dynamics_terms(leaf, label, P):
    n, k = int(P[0]), int(P[3])
    o = offsets(n, k)
    rng = np.random.default_rng(hash(label) % 2**32)
    mag = np.abs(P[HEADER:]).max()
    for _ in range(200):
        th, dth = _state(rng, n)
        ddth = rng.normal(0, 10, n)
        s, c = np.sin(th), np.cos(th)
        sc, cc = np.empty(n), np.empty(n)
        leaf.trig_into(th, n, sc, cc)
        assert np.array_equal(sc, np.sin(th)) or np.allclose(sc, s, rtol=2 * EPS, atol=EPS)
        K.trig_into(th, s, c)
        _close(sc, s, 1.0, 2 * EPS)
        _close(cc, c, 1.0, 2 * EPS)

        D, Dc = np.empty((n, n)), np.full((n, n), np.nan)
        K.mass_matrix_into(P, s, c, D)
        leaf.mass_matrix_into(P, s, c, Dc, n)
        _close(Dc, D, mag)
        b, bc = np.empty(n), np.empty(n)
        K.bias_into(P, s, c, dth, b)
        leaf.bias_into(P, s, c, dth, bc)
        bscale = mag * (n * np.max(dth**2) + P[1])
        _close(bc, b, bscale)
        K.gravity_into(P, s, b)
        leaf.gravity_into(P, s, bc)
        _close(bc, b, mag * P[1])
        C, Cc = np.empty((n, n)), np.empty((n, n))
        K.coriolis_into(P, s, c, dth, C)
        leaf.coriolis_into(P, s, c, dth, Cc, n)
        _close(Cc, C, mag * np.abs(dth).max())

        Da, Dac = np.empty((n + 2, n + 2)), np.empty((n + 2, n + 2))
        K.flight_mass_matrix_into(P, s, c, Da)
        leaf.flight_mass_matrix_into(P, s, c, Dac, n + 2)
        _close(Dac, Da, mag)
        fb, fbc = np.empty(n + 2), np.empty(n + 2)
        K.flight_bias_into(P, s, c, dth, fb)
        leaf.flight_bias_into(P, s, c, dth, fbc)
        _close(fbc, fb, bscale)
        R, Rc = np.empty(2), np.empty(2)
        K.ground_reaction_into(P, s, c, dth, ddth, R)
        leaf.ground_reaction_into(P, s, c, dth, ddth, Rc)
        _close(Rc, R, mag * n * (np.abs(ddth).max() + np.max(dth**2) + P[1]))

        tau = rng.normal(0, 50, k)
        F, Fc = np.empty(2 * n), np.empty(2 * n)
        K.force_rows_into(P, tau, F)
        leaf.force_rows_into(P, tau, Fc)
        _close(Fc, F, mag * k * np.abs(tau).max())
        for row in (o["foot"], o["hip"]):
            pos, vel, pc, vc = np.empty(2), np.empty(2), np.empty(2), np.empty(2)
            K.point_into(P, row, s, c, dth, pos, vel)
            leaf.point_into(P, row, s, c, dth, pc, vc)
            _close(pc, pos, mag * n)
            _close(vc, vel, mag * n * np.abs(dth).max())
        q, qc = np.empty(n), np.empty(n)
        K.relative_into(P, th, q)
        leaf.relative_into(P, th, qc)
        _close(qc, q, mag * n * 1.2)
    # The swing foot from theta (the kernel computes its own sines).
    pos, vel = K.swing_foot(P, th, dth)
    pc, vc = np.empty(2), np.empty(2)
    leaf.swing_foot(P, th, dth, pc, vc)
    _close(pc, pos, mag * n)
    _close(vc, vel, mag * n * np.abs(dth).max())
    assert leaf.watched_offset if False else True  # static inline in the header: see below


def test_offsets_in_header_match_layout():
    """kernels.h's bl_relative_map_offset / bl_watched_offset are static inline (no symbol):
    their formula is the layout's, checked by compiling a probe against the header."""
    import subprocess
    import tempfile

    cc = c_leaf.compiler()
    if cc is None:
        pytest.skip("no C compiler on the PATH")
    probe = '#include "kernels.h"\n#include <stdio.h>\nint main(void){double P[4]={5,9.81,1,4};' \
            'bl_offsets o=bl_off(5);printf("%d %d %d %d %d %d %d %d %d\\n",o.sx,o.sy,o.M,o.mu,o.foot,' \
            'o.hip,o.E,bl_relative_map_offset(P),bl_watched_offset(P));return 0;}'  # fmt: skip
    with tempfile.TemporaryDirectory() as d:
        (src := f"{d}/probe.c") and open(src, "w").write(probe)
        subprocess.run([cc, "-I", str(c_leaf.CSRC), src, "-o", f"{d}/probe"], check=True)
        got = [int(v) for v in subprocess.run([f"{d}/probe"], capture_output=True, text=True).stdout.split()]
    o = offsets(5, 4)
    assert got == [o[k] for k in ("sx", "sy", "M", "mu", "foot", "hip", "E", "R", "mon")]


@pytest.mark.parametrize("label,P", PLANTS, ids=IDS)
def test_regressor(leaf, label, P):
    if not label.startswith(CATALOGUE):
        pytest.skip("the regressor's columns come from a catalogue model's engine")
    eng = models.get(label.split("/")[0]).engine
    n = int(P[0])
    rng = np.random.default_rng(7)
    for kind in ("symmetric", "rowwise"):
        cols = np.ascontiguousarray(eng.regressor_columns(kind), dtype=np.int64)
        for _ in range(50):
            th, dth = _state(rng, n)
            ddth = rng.normal(0, 10, n)
            s, c = np.sin(th), np.cos(th)
            Y, Yc = np.empty((n, len(cols))), np.full((n, len(cols)), np.nan)
            K.regressor_into(P, cols, s, c, dth, ddth, Y)
            leaf.regressor_into(P, cols, 3, len(cols), s, c, dth, ddth, Yc, len(cols))
            _close(Yc, Y, np.abs(ddth).max() + np.max(dth**2) + P[1])


def test_shift_trig(leaf):
    rng = np.random.default_rng(8)
    n = 7
    for _ in range(500):
        th0 = rng.uniform(-3, 3, n)
        kk = rng.normal(0, 2, n)
        a = float(rng.choice([2.5e-4, 1e-3, 0.02]))  # |a k| on both sides of SHIFT_MAX
        theta = th0 + a * kk
        s0, c0 = np.sin(th0), np.cos(th0)
        s, c, sc, cc = (np.empty(n) for _ in range(4))
        K.shift_trig_into(s0, c0, theta, kk, a, s, c)
        leaf.shift_trig_into(s0, c0, theta, n, kk, a, sc, cc)
        _close(sc, s, 1.0, 2 * EPS)
        _close(cc, c, 1.0, 2 * EPS)


# -- kernels: the solves -----------------------------------------------------------------------------


def _solve_bound(D, x):
    """4 eps cond(D) |x|: the first-order forward error of a solve whose inputs (D, the
    right-hand side) and steps differ by rounding. Measured: at most 0.98 eps cond(D) |x| over
    2000 random states of every plant here (C at -O3 against numba's FMA-contracted kernels)."""
    return 4 * EPS * np.linalg.cond(D) * np.abs(x).max()


@pytest.mark.parametrize("label,P", PLANTS, ids=IDS)
def test_state_derivatives(leaf, label, P):
    """The integrator's derivative (forced, with F = dx aliasing in the fused form), the
    trig-given and the sine-computing forms, forward dynamics and its generalized form."""
    n, k = int(P[0]), int(P[3])
    rng = np.random.default_rng(hash(label) % 2**31)
    local = (n, k) in ((5, 4), (3, 3))  # numba's constant-size copies: D, acc on the stack
    for _ in range(200):
        th, dth = _state(rng, n)
        x = np.concatenate([th, dth])
        tau = rng.normal(0, 30, k)
        s, c = np.sin(th), np.cos(th)
        D = _mass(P, s, c)
        F = np.empty(2 * n)
        K.force_rows_into(P, tau, F)
        ref = np.empty(2 * n)
        assert K.state_derivative_forced_into(P, x, s, c, F, ref, np.empty((n, n)), np.empty(n))
        bound = _solve_bound(D, ref[n:])

        for fn, arg in ((leaf.state_derivative_forced_into, F), (leaf.state_derivative_fused_into, tau),
                        (leaf.state_derivative_trig_into, tau)):  # fmt: skip
            out, Dw, accw = np.empty(2 * n), np.full((n, n), 7.0), np.full(n, 7.0)
            assert fn(P, x, s, c, arg, out, Dw, n, accw) == 1
            assert np.array_equal(out[:n], dth)
            assert np.abs(out[n:] - ref[n:]).max() <= bound
            if local:  # numba's constant-size copies leave the caller's scratch alone; so must C
                assert (Dw == 7.0).all() and (accw == 7.0).all()
        out, sw, cw = np.empty(2 * n), np.empty(n), np.empty(n)
        Dw, accw = np.full((n, n), 7.0), np.full(n, 7.0)
        assert leaf.state_derivative_into(P, x, tau, out, sw, cw, Dw, n, accw) == 1
        assert np.abs(out[n:] - ref[n:]).max() <= bound
        _close(sw, s, 1.0, 2 * EPS)
        # forward dynamics (numba: the same accelerations; D is the caller's workspace)
        acc, Dw = np.empty(n), np.empty((n, n))
        assert leaf.forward_dynamics_into(P, th, dth, tau, acc, sw, cw, Dw, n) == 1
        assert np.abs(acc - ref[n:]).max() <= bound
        fd = np.empty(n)
        leaf.forward_dynamics(P, th, dth, tau, fd)
        assert np.abs(fd - K.forward_dynamics(P, th, dth, tau)).max() <= bound
        # generalized forces: T = E tau reproduces the same accelerations
        gen, genc = np.empty(n), np.empty(n)
        assert K.forward_dynamics_generalized_into(P, th, dth, F[:n].copy(), gen, sw, cw, np.empty((n, n)))
        assert leaf.forward_dynamics_generalized_into(P, th, dth, F[:n].copy(), genc, sw, cw, Dw, n) == 1
        assert np.abs(genc - gen).max() <= bound
    # A NaN state fails the pivot test on both sides.
    x[0] = np.nan
    s[0] = c[0] = np.nan
    assert not K.state_derivative_forced_into(P, x, s, c, F, np.empty(2 * n), np.empty((n, n)), np.empty(n))
    assert leaf.state_derivative_forced_into(P, x, s, c, F, np.empty(2 * n), np.empty((n, n)), n,
                                             np.empty(n)) == 0  # fmt: skip


def _spd(rng, n, cond):
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return (q * np.geomspace(1.0, 1.0 / cond, n)) @ q.T


def test_solvers(leaf):
    """LDL^T for several sizes, the 5 x 5 block solve on both of its paths (the Schur
    cofactors, and the LDL^T it falls back to for an ill-conditioned block), and their
    positive-definiteness verdicts."""
    rng = np.random.default_rng(9)
    paths = {1: 0, 0: 0}
    for cond in (1.0, 1e2, 1e4, 1e8):
        for n in (2, 3, 5, 7):
            for _ in range(50):
                A = _spd(rng, n, cond) * rng.uniform(0.1, 10)
                b = rng.normal(size=n)
                x, xc, Ac = b.copy(), b.copy(), A.copy()
                assert K.ldl_solve_into(A.copy(), x, n)
                assert leaf.ldl_solve_into(Ac, n, xc, n) == 1
                assert np.abs(xc - x).max() <= _solve_bound(A, x)
                if n == 5:
                    x5, xc5, Bc = b.copy(), b.copy(), A.copy()
                    r = leaf.schur5_solve(Bc.copy(), 5, b.copy())
                    paths[1 if r == 1 else 0] += 1
                    assert K.schur5_solve_into(A.copy(), x5)
                    assert leaf.schur5_solve_into(Bc, 5, xc5) == 1
                    # The closed-form cofactors are not backward stable: each side is within
                    # 20 eps cond(A) of LAPACK's (tests/test_block_solve.py), so within 40 of
                    # the other (a difference in the rounding of the cofactors, amplified).
                    assert np.abs(xc5 - x5).max() <= 10 * _solve_bound(A, x5)
    assert paths[1] > 50 and paths[0] > 20, paths  # both paths of the block solve were taken
    # Not positive definite: both refuse, numba and C, by either solver.
    A = _spd(rng, 5, 10.0)
    A[4, 4] = -1.0
    assert not K.ldl_solve_into(A.copy(), np.ones(5), 5)
    assert leaf.ldl_solve_into(A.copy(), 5, np.ones(5), 5) == 0
    assert not K.schur5_solve_into(A.copy(), np.ones(5))
    assert leaf.schur5_solve_into(A.copy(), 5, np.ones(5)) == 0
    assert leaf.schur5_solve(A.copy(), 5, np.ones(5)) == -1


def test_zero_coupling_derivative_falls_back_to_ldl(leaf):
    """The 5-link derivative that leaves out the zero couplings (D41) declines an ill-conditioned
    swing-leg block (det C below 1 % of its diagonal's product, as the full block solve does) and
    solves by LDL^T: the accelerations still numba's, to the solve's rounding bound."""
    P = _tree(_synthetic(np.random.default_rng(41), 5, 4))
    o = offsets(5, 4)
    M = P[o["M"] : o["M"] + 25].reshape(5, 5)
    M[3:, :2] = 0.01  # weak couplings of the swing leg to the stance leg
    M[:2, 3:] = 0.01
    M[3, 3] = M[4, 4] = 1.0
    M[3, 4] = M[4, 3] = 0.999  # the swing leg's 2 x 2 block nearly singular where g_34 = +-1
    rng = np.random.default_rng(42)
    declined = 0
    for _ in range(50):
        th, dth = _state(rng, 5)
        # g_34 = a c3 c4 + b s3 s4 (a, b the frame signs' products): +-1 at th4 = th3 (a = b), -th3
        a = P[o["sx"] + 3] * P[o["sx"] + 4]
        b = P[o["sy"] + 3] * P[o["sy"] + 4]
        th[4] = th[3] if a == b else -th[3]
        th[4] += rng.normal(0.0, 1e-3)
        x = np.concatenate([th, dth])
        s, c = np.sin(th), np.cos(th)
        D = _mass(P, s, c)
        C = D[2:, 2:]
        declined += np.linalg.det(C) < 1e-2 * np.prod(np.diag(C))
        F = np.empty(10)
        K.force_rows_into(P, rng.normal(0, 30, 4), F)
        ref, out = np.empty(10), np.empty(10)
        assert K.state_derivative_forced_into(P, x, s, c, F, ref, np.empty((5, 5)), np.empty(5))
        assert leaf.state_derivative_forced_into(P, x, s, c, F, out, np.empty((5, 5)), 5, np.empty(5)) == 1
        assert np.abs(out[5:] - ref[5:]).max() <= _solve_bound(D, ref[5:])
    assert declined >= 40, declined  # the fallback was what ran


@pytest.mark.parametrize("label,P", PLANTS, ids=IDS)
def test_impact_map(leaf, label, P):
    n = int(P[0])
    rng = np.random.default_rng(11)
    N = 100
    TH = rng.uniform(-1.0, 1.0, (N, n))
    DTH = rng.normal(0, 2.0, (N, n))
    TH[3, 0] = np.nan  # a failed row: NaN on both sides
    ref = [np.empty((N, n)), np.empty((N, 2)), np.empty((N, 2))]
    got = [np.empty((N, n)), np.empty((N, 2)), np.empty((N, 2))]
    K.impact_batch(P, TH, DTH, *ref)
    leaf.impact_batch(P, TH, n, N, DTH, n, got[0], n, got[1], 2, got[2], 2)
    for g, r in zip(got, ref, strict=True):
        assert np.array_equal(np.isnan(g), np.isnan(r))
    assert np.isnan(got[0][3]).all()
    for i in range(N):
        if i == 3:
            continue
        th, dth = TH[i], DTH[i]
        s, c = np.sin(th), np.cos(th)
        Da = np.empty((n + 2, n + 2))
        K.flight_mass_matrix_into(P, s, c, Da)
        dtp, imp, vb, ok = K.impact(P, th, dth)
        assert ok
        # Bit for bit on the catalogue's models (numba's impact map is not contracted); 8 eps
        # cond(D_a) of the inputs' scale for the synthetic sizes (measured <= 1.6).
        bound = 8 * EPS * np.linalg.cond(Da)
        for g, r, scale in ((got[0][i], dtp, np.abs(dth).max()), (got[1][i], imp, np.abs(imp).max()),
                            (got[2][i], vb, np.abs(dth).max())):  # fmt: skip
            assert np.abs(g - r).max() <= bound * scale
        one = [np.empty(n), np.empty(2), np.empty(2)]
        assert leaf.impact(P, th, dth, *one) == 1
        assert all(np.array_equal(a, b[i]) for a, b in zip(one, got, strict=True))
        # The invariant the impact map promises: the new stance foot's velocity vanishes after it.
        pos, vel = K.swing_foot(P, th, one[0])
        assert np.abs(vel + one[2]).max() <= 1e-9 * (1 + np.abs(dth).max())


@pytest.mark.parametrize("label,P", PLANTS, ids=IDS)
def test_batches(leaf, label, P):
    n, k = int(P[0]), int(P[3])
    rng = np.random.default_rng(12)
    N = 64
    TH, DTH, TAU = rng.uniform(-1, 1, (N, n)), rng.normal(0, 2, (N, n)), rng.normal(0, 20, (N, k))
    TH[5, 1] = np.nan
    out, outc = np.empty((N, n)), np.empty((N, n))
    K.forward_dynamics_batch(P, TH, DTH, TAU, out)
    leaf.forward_dynamics_batch(P, TH, n, N, DTH, n, TAU, k, outc, n)
    assert np.isnan(outc[5]).all() and np.isnan(out[5]).all()
    ok = np.arange(N) != 5
    assert np.abs(outc[ok] - out[ok]).max() <= 64 * EPS * 1e3 * np.abs(out[ok]).max()
    Ms, Msc = np.empty((N, n, n)), np.empty((N, n, n))
    K.mass_matrix_batch(P, TH, Ms)
    leaf.mass_matrix_batch(P, TH, n, N, Msc)
    assert np.array_equal(np.isnan(Msc), np.isnan(Ms))
    _close(np.nan_to_num(Msc), np.nan_to_num(Ms), np.abs(P[HEADER:]).max())
    B, Bc = np.empty((N, n)), np.empty((N, n))
    K.bias_batch(P, TH, DTH, B)
    leaf.bias_batch(P, TH, n, N, DTH, n, Bc, n)
    _close(np.nan_to_num(Bc), np.nan_to_num(B), np.abs(P[HEADER:]).max() * (n * 9 * 4 + 10))


def test_comparisons_can_fail(leaf):
    """The tolerances are tight: a 1e-10 relative perturbation of one mass coefficient, or of
    one cosine, moves the C derivative outside them."""
    P = models.get("tzafestas-small").engine.packed(0)
    n = 5
    rng = np.random.default_rng(13)
    th, dth = _state(rng, n)
    x = np.concatenate([th, dth])
    s, c = np.sin(th), np.cos(th)
    F = np.empty(2 * n)
    K.force_rows_into(P, rng.normal(0, 30, 4), F)
    ref = np.empty(2 * n)
    K.state_derivative_forced_into(P, x, s, c, F, ref, np.empty((n, n)), np.empty(n))
    bound = _solve_bound(_mass(P, s, c), ref[n:])
    assert bound < 1e-8 * np.abs(ref[n:]).max()
    Q = P.copy()
    Q[offsets(5, 4)["M"] + 1] *= 1 + 1e-10
    out = np.empty(2 * n)
    leaf.state_derivative_forced_into(Q, x, s, c, F, out, np.empty((n, n)), n, np.empty(n))
    assert np.abs(out[n:] - ref[n:]).max() > bound
    c2 = c.copy()
    c2[2] *= 1 + 1e-10
    leaf.state_derivative_forced_into(P, x, s, c2, F, out, np.empty((n, n)), n, np.empty(n))
    assert np.abs(out[n:] - ref[n:]).max() > bound


# -- laws -----------------------------------------------------------------------------------------


def _run_law(leaf, kind, cp, cs, rp, meas, n, n_in):
    """One sample of the numba law and the C law on copies of the same internal state:
    (numba's (tau, qd, dqd, e, cs), C's)."""
    out = []
    for impl in ("numba", "c"):
        tau, qd, dqd, e = (np.full(n_in, np.nan) for _ in range(4))
        wk = np.full(L.workspace_size(n, n_in), np.nan)
        st = cs.copy()
        if impl == "numba":
            L.control_law(kind, cp, st, rp, meas, n, tau, qd, dqd, e, wk)
        else:
            leaf.control_law(kind, cp, cp.size, st, rp, meas, n, tau, qd, dqd, e, wk)
        out.append((tau, qd, dqd, e, st))
    return out


def test_pd_by_hand(leaf):
    """tau_j = -(K_P e_j + K_D de_j) with e = q - q_d (Tzafestas §4.2), by hand."""
    from bipedlab.control import JointPD

    mdl = models.get("tzafestas-small")
    target = np.array([0.1, -0.2, 0.3, -0.4])
    ctrl = JointPD(mdl, target, kp=[100, 200, 300, 400], kd=[1, 2, 3, 4])
    kind, cp, cs, rp = ctrl.compiled()
    n = 5
    th = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    dth = np.array([0.5, -0.1, 0.2, 0.3, 0.4])
    q, dq = mdl.engine.to_relative(th, dth)
    meas = np.concatenate([[0.1, 0.05, 0, 0, 0, 0, 0], th, dth, q, dq, np.zeros(n)])
    tau, qd, dqd, e, _ = _run_law(leaf, kind, cp, cs, rp, meas, n, 4)[1]
    idx = cp[1:5].astype(int)
    assert np.allclose(tau, -(np.array([100, 200, 300, 400]) * (q[idx] - target) + np.arange(1, 5) * dq[idx]),
                       rtol=1e-14)  # fmt: skip
    assert np.array_equal(qd, target) and np.array_equal(dqd, np.zeros(4))
    # Passive: all zero.
    tau, qd, dqd, e, _ = _run_law(leaf, L.PASSIVE, cp, cs, rp, meas, n, 4)[1]
    assert not np.any(tau) and not np.any(e)


def _walk_rows(controller, steps=2, **options):
    """Measurement arrays of the samples of a short real walk (tzafestas-small, the posture gait)
    with the given controller, and the controller. Local PD at the walk's 2 ms sampling does not
    walk (it needs ~2e-5 s, docs/reproductions/tzafestas.md): its rows are the first 40 ms at
    2e-5 s."""
    from bipedlab.scenario import Scenario

    pd = controller == "pd"
    sc = Scenario(
        controller=controller,
        steps=steps,
        duration=0.04 if pd else None,
        control_period=2e-5 if pd else 0.002,
        controller_options=options,
    )
    plant, ctrl, kwargs = sc.build()
    from bipedlab.sim import simulate

    r = simulate(plant, ctrl, **kwargs)
    assert r.n_steps >= 1 or pd, r.message
    n = plant.n_links
    eng = plant.engine
    starts = {}
    rows = []
    for i in range(r.t.size - 1):
        step = int(r.step[i])
        t0 = starts.setdefault(step, r.t[i])
        th, dth = r.theta[i], r.dtheta[i]
        q, dq = eng.to_relative(th, dth)
        ddth = (r.dtheta[i + 1] - dth) / max(r.t[i + 1] - r.t[i], 1e-9)
        head = [r.t[i], r.t[i] - t0, step, r.stance[i], 0.0, r.foot[i, 0], r.foot[i, 1]]
        rows.append(np.concatenate([head, th, dth, q, dq, ddth]))
    return rows, ctrl, n


@pytest.mark.parametrize("controller", ["ct", "pd", "smc"])
def test_laws_on_a_walk(leaf, controller):
    """The C law and the numba law fed the same measurements, sample after sample, each
    carrying its own internal state (the blend's captured errors, the sliding-mode integral,
    boundary layer and amplitudes): torques, references, errors and internal state agree."""
    rows, ctrl, n = _walk_rows(controller)
    kind, cp, cs0, rp = ctrl.compiled()
    ctrl.reset()
    cs0 = ctrl._cs.copy()
    n_in = int(cp[0])
    cs_nb, cs_c = cs0.copy(), cs0.copy()
    for meas in rows:
        tau, qd, _, e, cs_nb = _run_law(leaf, kind, cp, cs_nb, rp, meas, n, n_in)[0]
        tau_c, qd_c, _, e_c, cs_c = _run_law(leaf, kind, cp, cs_c, rp, meas, n, n_in)[1]
        scale = np.abs(tau).max() + 1.0
        assert np.abs(tau_c - tau).max() <= 1e-12 * scale
        _close(qd_c, qd, np.abs(qd) + 1.0, 1e-13)
        _close(e_c, e, np.abs(qd) + 1.0, 1e-13)
        assert np.all(np.abs(cs_c - cs_nb) <= 1e-11 * (np.abs(cs_nb) + 1.0))
    assert len(rows) > 100
    # A physical perturbation (1e-9 rad of one link) moves the torques far beyond the tolerance.
    meas = rows[len(rows) // 2].copy()
    base = _run_law(leaf, kind, cp, cs_c, rp, meas, n, n_in)[1][0]
    meas[L.M_THETA + 3] += 1e-9
    moved = _run_law(leaf, kind, cp, cs_c, rp, meas, n, n_in)[1][0]
    assert np.abs(moved - base).max() > 1e-12 * (np.abs(base).max() + 1.0)


def test_law_building_blocks(leaf):
    """The blend weights at hand-checkable points (h0(0) = 1, h1'(0) = 1, all vanish at T_b),
    and control_on_impact leaves the state alone."""
    h = np.empty(6)
    leaf.blend_weights(0.0, 0.1, h)
    assert np.array_equal(h, [1.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    leaf.blend_weights(0.1, 0.1, h)
    assert np.allclose(h, 0.0, atol=1e-12)
    for t in (0.013, 0.05, 0.077):
        leaf.blend_weights(t, 0.1, h)
        assert np.array_equal(h, L._blend_weights.py_func(t, 0.1))
    cs = np.arange(5.0)
    leaf.control_on_impact(L.SLIDING_MODE, np.zeros(3), cs)
    assert np.array_equal(cs, np.arange(5.0))


def test_ctypes_types():
    """The helper maps the headers' scalar types to ctypes (a guard on the test helper)."""
    protos = c_leaf.prototypes()
    ret, args = protos["bl_terrain_height"]
    assert ret is ctypes.c_double and args == [ctypes.c_void_p, ctypes.c_double]
    assert protos["bl_ldl_solve_into"][1] == [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_int]


@pytest.fixture(scope="module")
def windowed_smc_rows():
    """A walk's measurements under sliding mode with a narrow integral window (fraction 0.02:
    this walk keeps |s_i| / Phi_i below ~0.04, so §4.5's 0.2 would never leave it)."""
    return _walk_rows("smc", integral_fraction=0.02)


@pytest.mark.parametrize("reset", [0, 1])
@pytest.mark.parametrize("outside", [0, 1, 2])
def test_sliding_mode_integral_readings(leaf, windowed_smc_rows, reset, outside):
    """cp's optional [reset, outside] entries (issue 20 item 2): every reading against numba's
    where its _laws.py has them, and in any case, each reading changes the C law's internal
    state against the default (the window and the second step are crossed)."""
    rows, ctrl, n = windowed_smc_rows
    kind, cp0, _, rp = ctrl.compiled()
    ctrl.reset()
    cs0 = ctrl._cs.copy()
    n_in = int(cp0[0])
    size, nb = int(cp0[1 + 3 * n_in]), 2 * n * n + 2 * n
    base = 1 + 3 * n_in + 1 + 3 * n * n + 4 + 2 * size + 2 * nb  # where the readings go
    cp = np.concatenate([cp0[:base], [reset, outside]])
    has_numba = hasattr(L, "SMC_RESET_NEVER")
    cs_nb, cs_c, cs_def = cs0.copy(), cs0.copy(), cs0.copy()
    diverged = False
    outside_seen = False
    for meas in rows:
        if has_numba:
            tau, *_, cs_nb = _run_law(leaf, kind, cp, cs_nb, rp, meas, n, n_in)[0]
        tau_c, *_, cs_c = _run_law(leaf, kind, cp, cs_c, rp, meas, n, n_in)[1]
        cs_def = _run_law(leaf, kind, cp0[:base], cs_def, rp, meas, n, n_in)[1][4]
        if has_numba:
            assert np.abs(tau_c - tau).max() <= 1e-12 * (np.abs(tau).max() + 1.0)
            assert np.all(np.abs(cs_c - cs_nb) <= 1e-11 * (np.abs(cs_nb) + 1.0))
        outside_seen |= bool(np.any(cs_c[2 + 11 * n_in : 2 + 12 * n_in] == 0.0))  # the "active" flags
        diverged |= not np.array_equal(cs_c, cs_def)
    assert outside_seen
    assert diverged == ((reset, outside) != (0, 0))


@pytest.mark.skipif(
    platform.machine().lower() not in ("x86_64", "amd64"),
    reason="checked bit for bit on x86-64 only, whose baseline has no FMA for a compiler to contract into",
)
@pytest.mark.parametrize("label,P", PLANTS[:10:2], ids=IDS[:10:2])
def test_bit_for_bit_where_numba_does_not_contract(leaf, label, P):
    """The port's claim, same operations in the same order, checked exactly: where numba does
    not contract multiply-adds (every kernel but the integrator's derivative and the block
    solve) and the C is compiled for x86-64's baseline (no FMA), the results are identical."""
    n = int(P[0])
    rng = np.random.default_rng(21)
    for _ in range(100):
        th, dth = _state(rng, n)
        ddth = rng.normal(0, 10, n)
        s, c = np.sin(th), np.cos(th)
        pairs = []
        for fn, args, shape in (
            ("mass_matrix_into", (s, c), (n, n)),
            ("bias_into", (s, c, dth), (n,)),
            ("coriolis_into", (s, c, dth), (n, n)),
            ("flight_mass_matrix_into", (s, c), (n + 2, n + 2)),
            ("flight_bias_into", (s, c, dth), (n + 2,)),
            ("ground_reaction_into", (s, c, dth, ddth), (2,)),
        ):
            ref, got = np.empty(shape), np.empty(shape)
            getattr(K, fn)(P, *args, ref)
            getattr(leaf, fn)(P, *args, got, *((shape[1],) if len(shape) == 2 else ()))
            pairs.append((fn, got, ref))
        dtp, imp, vb, _ = K.impact(P, th, dth)
        one = [np.empty(n), np.empty(2), np.empty(2)]
        leaf.impact(P, th, dth, *one)
        pairs += [("impact", a, b) for a, b in zip(one, (dtp, imp, vb), strict=True)]
        for fn, got, ref in pairs:
            assert np.array_equal(got, ref), fn
