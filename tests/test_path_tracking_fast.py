"""The path law's fast box gain against the plain per-model evaluation (docs/decisions.md D65 (pathfast)).

The reference here is the construction as D59 wrote it: one engine D(q), h(q, q_dot) and one 5x5 solve
per model of the box, looped in Python; the fast gain (``PathTracking.box_gain``, ``StackedDynamics``)
evaluates all models in one numpy pass. Every comparison is per model and per term, so a model left out
of the stack, or a term of D or h (the inertia's off-diagonal, the Coriolis sums, gravity), fails it.
"""

import dataclasses

import numpy as np
import pytest

from bipedlab import models
from bipedlab.control._box_gain import StackedDynamics
from bipedlab.control.path_tracking import PathTracking, box_vertices
from bipedlab.gaits import stair_path as P
from test_path_tracking import _hand_path

RTOL = 1e-12


@pytest.fixture(scope="module")
def small():
    return models.get("tzafestas-small")


@pytest.fixture(scope="module")
def vertex_engines(small):
    return [v.engine for v in box_vertices(small)]


def _states(n, seed=1):
    rng = np.random.default_rng(seed)
    return [(rng.normal(0.0, 0.8, 5), rng.normal(0.0, 3.0, 5), i % 2) for i in range(n)]


def _close(x, y, scale):
    return np.max(np.abs(np.asarray(x) - np.asarray(y))) <= RTOL * scale


def test_the_stacked_dynamics_are_every_models_own_d_and_h(small, vertex_engines):
    """Each of the 20 models' D and h + G from the stack against its engine's (the compiled kernels) at
    random states of both stances, each term separately visible: at rest h is gravity alone, with the
    rates it carries the Coriolis sums; D's off-diagonal entries are exercised by states far from zero."""
    stack = StackedDynamics(vertex_engines)
    assert stack.count == 20
    for th, dth, stance in _states(8):
        D, h = stack.evaluate(th, dth, stance)
        _, h0 = stack.evaluate(th, np.zeros(5), stance)
        assert D.shape == (20, 5, 5) and h.shape == (20, 5)
        for v, eng in enumerate(vertex_engines):
            Dv = eng.mass_matrix(th, stance)
            assert _close(D[v], Dv, np.max(np.abs(Dv)))
            hv, gv = eng.bias(th, dth, stance), eng.gravity(th, stance)
            assert _close(h[v], hv, np.max(np.abs(hv)))
            assert _close(h0[v], gv, np.max(np.abs(gv)))
    # the models differ (a stack of copies of one model would pass a single comparison)
    D, _ = stack.evaluate(*_states(1)[0])
    assert np.min(np.abs(D[1:] - D[:1]).max(axis=(1, 2))) > 1e-3
    # one structure only: another gravity or another size is refused
    for other in (dataclasses.replace(small, gravity=1.62), models.get("compass-gait")):
        with pytest.raises(ValueError, match="one structure"):
            StackedDynamics([vertex_engines[0], other.engine])
    with pytest.raises(ValueError, match="at least one"):
        StackedDynamics([])


def _plain_box_gain(c, engines, theta, dtheta, stance, D, h, dqr, a, sigma, den):
    """D59's box gain as written there: a loop over the models' engines (the reference)."""
    wD = c._w @ D
    P_ = np.eye(5) - np.outer(dqr, wD) / den
    c0 = P_ @ a - dqr * float(c._w @ h) / den
    rhs0 = D @ c0 + h
    A, G = [], []
    for eng in engines:
        Dv, hv = eng.mass_matrix(theta, stance), eng.bias(theta, dtheta, stance)
        X = np.linalg.solve(Dv, np.column_stack([rhs0 - hv, D @ P_]))
        A.append(X[:, 0] - c0)
        G.append(X[:, 1:] - P_)
    A, G = np.array(A), np.array(G)
    if c.layer == "balanced":
        k = np.minimum(np.max(np.abs(A) + np.abs(G) @ (c.lam * np.abs(sigma)), axis=0) + c.eta, c.k_max)
        phi = k / c.lam
    else:
        Gbar = np.max(np.abs(G * np.clip(sigma / c.phi, -1.0, 1.0)), axis=0)
        if np.max(np.abs(np.linalg.eigvals(Gbar))) < 1.0:
            k = np.linalg.solve(np.eye(5) - Gbar, np.max(np.abs(A), axis=0) + c.eta)
        else:
            k = np.full(5, c.k_max)
        k, phi = np.minimum(k, c.k_max), np.full(5, c.phi)
    f = k * np.clip(sigma / phi, -1.0, 1.0)
    outside = np.abs(sigma) >= phi
    left = np.max(np.abs(A + G @ f), axis=0) + c.eta - k
    residual = max(float(np.max(left[outside])), 0.0) if np.any(outside) else 0.0
    return A, G, k, phi, residual


def test_the_fast_box_gain_is_the_per_model_loops(small, vertex_engines):
    """k, Phi, the residual and every model's A_v, G_v of ``box_gain`` against the per-model loop, at
    states off a hand-made path, in and out of the layer (sigma scaled up to 30x), both stances, both
    layers: the same numbers to 1e-12 relative; and the states reach both branches (some angles outside
    the layer, a positive residual under the fixed layer)."""
    path = _hand_path()
    p = path.step(0)
    rng = np.random.default_rng(7)
    seen_outside = seen_residual = 0
    for layer, phi in (("balanced", 1.0), ("fixed", 0.3)):
        c = PathTracking(small, path, law="sliding-mode", gain="box", layer=layer, phi=phi)
        for i in range(6):
            s, sdot, stance, scale = 0.1 + 0.15 * i, 2.0 + 0.1 * i, i % 2, (1.0, 30.0)[i % 2]
            th = p.q(s) + scale * rng.normal(0, 5e-4, 5)
            dth = p.dq(s) * sdot + scale * rng.normal(0, 0.01, 5)
            D, h = small.engine.mass_matrix(th, stance), small.engine.bias(th, dth, stance)
            de, e = p.dq(s) * sdot - dth, p.q(s) - th
            a, sigma = p.ddq(s) * sdot**2 + c.lam * de, de + c.lam * e
            den = float(c._w @ D @ p.dq(s))
            A0, G0, k0, phi0, res0 = _plain_box_gain(c, vertex_engines, th, dth, stance, D, h, p.dq(s), a,
                                                     sigma, den)  # fmt: skip
            A, G = c.box_errors(th, dth, stance, D, h, p.dq(s), a, den)
            assert A.shape == A0.shape == (20, 5) and G.shape == G0.shape == (20, 5, 5)
            for v in range(20):
                assert _close(A[v], A0[v], np.max(np.abs(A0[v])))
                assert _close(G[v], G0[v], np.max(np.abs(G0[v])))
            k, phi_, res = c.box_gain(th, dth, stance, D, h, p.dq(s), a, sigma, den)
            assert _close(k, k0, np.max(k0)) and _close(phi_, phi0, np.max(phi0))
            assert abs(res - res0) <= RTOL * np.max(k0)
            seen_outside += int(np.any(np.abs(sigma) >= phi0))
            seen_residual += int(res0 > 0.0)
    assert seen_outside >= 2 and seen_residual >= 1


def test_the_path_jet_is_q_dq_ddq(small):
    """``jet(s)`` (one small product per sample) against the spline's own q, dq, ddq: a least-squares and
    an interpolating step path, bumped and sloped ones, at knots, between them and beyond [0, 1]."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(5)
    s_k = np.linspace(0.0, 1.0, 12)
    theta = np.cumsum(rng.normal(0, 0.1, (12, 5)), axis=0)
    lsq = P.StepPath.fitted(s_k, theta, rng.normal(size=5), rng.normal(size=5), 0.4, knots=4)
    interp = P.StepPath(CubicSpline(s_k, theta, axis=0, bc_type="natural"), 0.4)
    from scipy.interpolate import make_interp_spline

    quintic = P.StepPath(make_interp_spline(s_k, theta, k=5), 0.4)  # not a cubic: jet evaluates it plainly
    paths = [lsq, interp, P.Bumped(lsq, 2, 0.1), P.Sloped(interp, a=rng.normal(size=5), b=rng.normal(size=5)),
             _hand_path().step(0), quintic]  # fmt: skip
    for path in paths:
        for s in (-0.05, 0.0, 0.1, 0.25, 1 / 3, 0.5, 0.75, 0.999, 1.0, 1.04):
            J = P.jet(path, s)
            for row, want in zip(J, (path.q(s), path.dq(s), path.ddq(s)), strict=True):
                assert _close(row, want, max(1.0, np.max(np.abs(want)))), (type(path).__name__, s)
