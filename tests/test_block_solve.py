"""The 5 x 5 block (Schur complement) solve of the dynamics kernels against LAPACK, and its
positive-definiteness test against the eigenvalues (kernels._schur5_solve)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.dynamics import kernels as K


def _spd(rng, cond):
    """A random 5 x 5 SPD matrix with condition number ``cond``."""
    q, _ = np.linalg.qr(rng.normal(size=(5, 5)))
    return (q * np.geomspace(1.0, 1.0 / cond, 5)) @ q.T


@pytest.mark.parametrize("cond", [1.0, 1e2, 1e3, 1e5, 1e8, 1e12])
def test_block_solve_matches_lapack(cond):
    """Forward error within a small multiple of cond(A) eps, as LDL^T's (measured: <= 8x).

    Badly conditioned blocks take the LDL^T fallback (SCHUR_MIN_RATIO); the catalogue's mass
    matrices (cond <= ~250) never do.
    """
    rng = np.random.default_rng(3)
    eps = np.finfo(float).eps
    for _ in range(100):
        A = _spd(rng, cond) * rng.uniform(0.01, 100.0)
        b = rng.normal(size=5)
        x = b.copy()
        assert K.schur5_solve_into(A.copy(), x)
        ref = np.linalg.solve(A, b)
        err = np.linalg.norm(x - ref) / np.linalg.norm(ref)
        assert err <= 20.0 * np.linalg.cond(A) * eps


def test_mass_matrices_take_the_block_path():
    """The catalogue's 5-link mass matrices are far from the fallback: both blocks' determinant
    ratios (det / product of the diagonal) stay above 5x SCHUR_MIN_RATIO over random postures."""
    rng = np.random.default_rng(6)
    for name in ("tzafestas-small", "tzafestas-human", "rabbit"):
        eng = models.get(name).engine
        for _ in range(300):
            A = eng.mass_matrix(rng.uniform(-1.5, 1.5, 5))
            C, B = A[2:, 2:], A[:2, 2:]
            S = A[:2, :2] - B @ np.linalg.solve(C, B.T)
            for blk in (C, S):
                assert np.linalg.det(blk) > 5 * K.SCHUR_MIN_RATIO * np.prod(np.diag(blk))


def test_block_solve_reads_the_lower_triangle_only():
    rng = np.random.default_rng(4)
    A = _spd(rng, 10.0)
    b = rng.normal(size=5)
    junk = A.copy()
    junk[np.triu_indices(5, 1)] = np.nan  # the upper triangle is never read
    x = b.copy()
    assert K.schur5_solve_into(junk, x)
    assert np.allclose(x, np.linalg.solve(A, b), rtol=1e-12)


def test_block_solve_refuses_what_is_not_positive_definite():
    """One negative eigenvalue (anywhere in [-2, -0.1]), negative definite or NaN: False, as
    the LDL^T pivot test says."""
    rng = np.random.default_rng(5)
    for _ in range(200):
        q, _ = np.linalg.qr(rng.normal(size=(5, 5)))
        ev = rng.uniform(0.1, 2.0, 5)
        ev[rng.integers(5)] *= -1.0
        A = (q * ev) @ q.T
        A = 0.5 * (A + A.T)
        assert not K.ldl_solve_into(A.copy(), np.ones(5), 5)
        assert not K.schur5_solve_into(A.copy(), np.ones(5))
    assert not K.schur5_solve_into(-np.eye(5), np.ones(5))
    for k in range(5):
        A = np.eye(5)
        A[k, k] = np.nan
        assert not K.schur5_solve_into(A, np.ones(5))


def test_forward_dynamics_refuses_a_singular_mass_matrix():
    """The 5-link forward dynamics (which takes the block solve) reports a mass matrix that is
    not positive definite: a NaN state, and a model whose packed diagonal inertia is zeroed."""
    m = models.get("tzafestas-small")
    P = m.engine.packed(0).copy()
    n = m.n_links
    th, dth, tau = np.full(n, 0.1), np.zeros(n), np.zeros(m.n_inputs)
    out, s, c, D = np.empty(n), np.empty(n), np.empty(n), np.empty((n, n))
    assert K.forward_dynamics_into(P, th, dth, tau, out, s, c, D)
    assert not K.forward_dynamics_into(P, np.full(n, np.nan), dth, tau, out, s, c, D)
    oM = K._off(n)[2]
    P[oM + 4 * n + 4] = 0.0  # D_44 = 0: not positive definite
    assert not K.forward_dynamics_into(P, th, dth, tau, out, s, c, D)
