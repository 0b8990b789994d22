"""The scalar derivative's bias rows by per-link sums and its force rows formed once per call.

(h + G)_i = by_i (-g mu_i + sum_j M_ij u_j) - ax_i sum_j M_ij v_j with u_j = sy_j c_j w_j^2,
v_j = sx_j s_j w_j^2 (Tzafestas eq. (8), (9); ``kernels._bias_sums``), and the force rows
F = (E tau, -g mu) formed once per held torque (``kernels._force_rows``) and read by every
derivative of the integrator (``kernels.state_derivative_forced_into``). Checked: against the
pairwise formula (to rounding), between the entry points that must give the same bits, and
the generic-size copies (a 5-link model with 3 inputs takes none of the constant-size paths)
against RK4 written out on the public forward dynamics.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numba import njit

from bipedlab import models
from bipedlab.control import Passive
from bipedlab.dynamics import kernels as K
from bipedlab.dynamics.layout import HEADER
from bipedlab.sim import _core as C
from plain_rk4 import plain_rk4

EPS = np.finfo(float).eps


def _underactuated():
    """tzafestas-small with its swing knee passive: n = 5, k = 3, the generic copies."""
    m = models.get("tzafestas-small")
    joints = tuple(dataclasses.replace(j, actuated=False) if j.name == "swing_knee" else j for j in m.joints)
    return dataclasses.replace(m, name="tzafestas-small-passive-knee", joints=joints)


MODELS = [models.get("tzafestas-small"), models.get("yang-kneeless"), _underactuated()]
IDS = ["5-links-4-inputs", "3-links-3-inputs", "5-links-3-inputs"]


def _states(model, rng, count):
    n = model.n_links
    th = rng.uniform(-0.8, 0.8, (count, n))
    dth = rng.normal(0.0, 3.0, (count, n))
    tau = rng.normal(0.0, 20.0, (count, model.n_inputs))
    return th, dth, tau


def _forced_cases(model, seed, count):
    """Random states of ``model`` with their trigonometry, torques, force rows and scratch."""
    P, n = model.engine.packed(0), model.n_links
    D, acc = np.zeros((n, n)), np.zeros(n)
    for th, dth, tau in zip(*_states(model, np.random.default_rng(seed), count), strict=True):
        F = np.empty(2 * n)
        K.force_rows_into(P, tau, F)
        yield np.concatenate([th, dth]), np.sin(th), np.cos(th), tau, F, D, acc


def _coefficients(P):
    n = int(P[0])
    sx = P[HEADER : HEADER + n]
    sy = P[HEADER + n : HEADER + 2 * n]
    M = P[HEADER + 2 * n : HEADER + 2 * n + n * n].reshape(n, n)
    mu = P[HEADER + 2 * n + n * n : HEADER + 3 * n + n * n]
    return n, sx, sy, M, mu, P[1]


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_bias_rows_by_link_sums_are_the_pairwise_formula(model):
    """bias_into against Tzafestas eq. (8), (9) summed pair by pair with libm's sine of the
    angle differences: h_i = sum_j M_ij py_ij sin(theta_i - r_ij theta_j) dtheta_j^2,
    G_i = -g mu_i sy_i sin(theta_i). To rounding: 16 eps of the sum of the terms' magnitudes
    (each term is a product of a few rounded factors, five of them added)."""
    P = model.engine.packed(0)
    n, sx, sy, M, mu, g = _coefficients(P)
    rng = np.random.default_rng(21)
    for th, dth, _ in zip(*_states(model, rng, 200), strict=True):
        got = np.empty(n)
        K.bias_into(P, np.sin(th), np.cos(th), dth, got)
        for i in range(n):
            terms = [-g * mu[i] * sy[i] * math.sin(th[i])]
            for j in range(n):
                if j != i:
                    m = M[min(i, j), max(i, j)]
                    py, r = sy[i] * sy[j], sx[i] * sx[j] * sy[i] * sy[j]
                    terms.append(m * py * math.sin(th[i] - r * th[j]) * dth[j] ** 2)
            ref = math.fsum(terms)
            assert abs(got[i] - ref) <= 16 * EPS * sum(abs(t) for t in terms), (i, got[i], ref)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_force_rows_are_e_tau_and_minus_g_mu(model):
    """F = (E tau, -g mu): -g mu_i is one rounded product (the same bits as numpy's), E tau
    a dot product of k terms (to k eps of its magnitude)."""
    P = model.engine.packed(0)
    n, _, _, _, mu, g = _coefficients(P)
    E = model.input_matrix
    rng = np.random.default_rng(22)
    for _, _, tau in zip(*_states(model, rng, 50), strict=True):
        F = np.full(2 * n, np.nan)
        K.force_rows_into(P, tau, F)
        assert np.array_equal(F[n:], -g * mu)
        assert np.all(np.abs(F[:n] - E @ tau) <= len(tau) * EPS * (np.abs(E) @ np.abs(tau)))


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_forced_derivative_is_the_torque_derivative_bit_for_bit(model):
    """state_derivative_forced_into with F from force_rows_into and state_derivative_fused_into
    with the torques (which forms F itself, into dx) are the same arithmetic: equal bits."""
    P, n = model.engine.packed(0), model.n_links
    for x, s, c, tau, F, D, acc in _forced_cases(model, 23, 50):
        dth = x[n:]
        a, b = np.empty(2 * n), np.empty(2 * n)
        assert K.state_derivative_forced_into(P, x, s, c, F, a, D, acc)
        assert K.state_derivative_fused_into(P, x, s, c, tau, b, D, acc)
        assert np.array_equal(a, b)
        assert np.array_equal(a[:n], dth)


@njit(cache=True, _nrt=False, fastmath={"contract"})
def _generic_accelerations(P, x, s, c, F, D, acc):
    """The generic copy of the forced accelerations (n read at run time), for any model."""
    n = int(P[0])
    return K._accelerations_forced(P, s, c, x, n, F, D, acc, n)


def test_constant_size_and_generic_copies_agree_to_rounding():
    """The 5-link derivative's constant-size copy (the j-factors on the stack, every loop
    unrolled) and the generic copy (factors formed in every row, loops kept): the same
    formulas, but not the same bits, as LLVM contracts a sum of two products by fusing the
    one with fewer uses, which differ between the unrolled and the looped code (about 2 eps
    apart here). Within the 1e-13 the lane plant is held to against the scalar kernel."""
    model = MODELS[0]
    P, n = model.engine.packed(0), model.n_links
    for x, s, c, _, F, D, acc in _forced_cases(model, 24, 50):
        dx = np.empty(2 * n)
        assert K.state_derivative_forced_into(P, x, s, c, F, dx, D, acc)
        generic = np.empty(n)
        assert _generic_accelerations(P, x, s, c, F, np.zeros((n, n)), generic)
        assert np.max(np.abs(dx[n:] - generic)) <= 1e-13 * max(1.0, np.max(np.abs(generic)))


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_substep_with_the_force_rows_given_matches_a_plain_rk4(model):
    """rk4_step (F formed into xout) and rk4_forced_step (F given, the event location's) give
    the same bits, and the substep is RK4 written out on the public forward dynamics with
    libm trigonometry to rounding (the contract of tests/test_sim.py: 1e-13)."""
    n = model.n_links
    P = model.engine.packed(0)
    h = 0.0005
    rng = np.random.default_rng(25)
    W, D = np.zeros((5, 2 * n)), np.zeros((n, n))
    s, c, acc = np.zeros(n), np.zeros(n), np.zeros(n)

    for th, dth, tau in zip(*_states(model, rng, 10), strict=True):
        x = np.concatenate([0.3 * th, dth])
        plain = plain_rk4(model, x, tau, h)
        out = np.zeros(2 * n)
        assert C.rk4_step(P, x, tau, h, n, out, W, s, c, D, acc, np.sin(x[:n]), np.cos(x[:n]))
        assert np.max(np.abs(out - plain)) < 1e-13 * max(1.0, np.max(np.abs(plain)))
        F, again = np.empty(2 * n), np.zeros(2 * n)
        K.force_rows_into(P, tau, F)
        assert C.rk4_forced_step(P, x, F, h, n, again, W, s, c, D, acc, np.sin(x[:n]), np.cos(x[:n]))
        assert np.array_equal(out, again)


def _workspaces(n):
    """The tuple of workspaces ``_core.advance`` takes, in the driver's order (W: 8 rows)."""
    v = [np.zeros(n), np.zeros(n), np.zeros((n, n))]
    v += [np.zeros(k) for k in (n, n, n, 2 * n, 2 * n, 2, 2)]
    v += [np.zeros((n + 2, n + 2)), np.zeros((4, n + 2)), np.zeros((8, 2 * n))]
    return tuple(v + [np.zeros(k) for k in (n, n, 2 * n, n, 2, 2, 2)])


@pytest.mark.parametrize("model", [MODELS[1], MODELS[2]], ids=IDS[1:])
def test_generic_advance_substep_is_rk4_step_bit_for_bit(model):
    """advance's generic copy keeps the force rows in the caller's W[5], formed once per call;
    its substep is rk4_step's, bit for bit (tests/test_sim.py checks the 5-link copy)."""
    from bipedlab.sim.simulate import prepare

    n, h = model.n_links, 0.0005
    rng = np.random.default_rng(26)
    run = prepare(model, Passive(model), initial=(np.zeros(n), np.zeros(n)), duration=1.0, exchange=None,
                  contact="record", mu=None, substep=h)  # fmt: skip
    for th, dth, tau in zip(*_states(model, rng, 5), strict=True):
        run.X[C.X_T] = 0.0
        run.X[C.X_STATE : C.X_STATE + 2 * n] = np.concatenate([0.5 * th, dth])  # as test_sim's chain test
        x0 = run.X[C.X_STATE : C.X_STATE + 2 * n].copy()
        ws = _workspaces(n)
        code = C.advance(run.Ps, run.T, run.RL, run.O, run.X, run.Ev, run.Im, tau, h, n, ws)
        assert code == C.REACHED and run.X[C.X_T] == h
        F = np.empty(2 * n)
        K.force_rows_into(run.Ps[0], tau, F)
        assert np.array_equal(ws[12][5], F)  # W[5]: the rows the call formed
        out, W, D = np.zeros(2 * n), np.zeros((5, 2 * n)), np.zeros((n, n))
        s0 = np.array([math.sin(v) for v in x0[:n]])
        c0 = np.array([math.cos(v) for v in x0[:n]])
        assert C.rk4_step(run.Ps[0], x0, tau, h, n, out, W, np.zeros(n), np.zeros(n), D, np.zeros(n), s0, c0)
        assert np.array_equal(run.X[C.X_STATE : C.X_STATE + 2 * n], out)
