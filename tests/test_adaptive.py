"""Adaptive inverse dynamics (Yang §II): hand-checked pieces of the law."""

from __future__ import annotations

import numpy as np

from bipedlab import models
from bipedlab.control.adaptive import AdaptiveInverseDynamics, _Estimates
from bipedlab.control.base import Measurement
from bipedlab.gaits import hold

YANG = models.get("yang-kneeless")


def measurement(theta, dtheta, t=0.5):
    eng = YANG._engine
    q, dq = eng.to_relative(theta, dtheta)
    return Measurement(t, t, 0, 0, theta, dtheta, q, dq, np.full(3, np.nan), 0.0, np.zeros(2))


def test_without_adaptation_is_inverse_dynamics_with_the_nominal_model():
    """tau = E^-1 (D a + h + G), a = -K_v de - K_p e for a constant reference (eq. (8))."""
    target = np.array([0.1, 0.0, -0.1])
    ctrl = AdaptiveInverseDynamics(YANG, hold(target), kv=6.325, kp=10.0, adapt=False)
    th, dth = np.array([0.15, 0.02, -0.12]), np.array([0.3, -0.1, 0.2])
    tau = ctrl.compute(measurement(th, dth))
    a = -6.325 * dth - 10.0 * (th - target)
    expected = np.linalg.solve(YANG.input_matrix, YANG.inverse_dynamics(th, dth, a))
    assert np.allclose(tau, expected, rtol=1e-12, atol=1e-12)


def test_lyapunov_matrix_solves_eq_16():
    ctrl = AdaptiveInverseDynamics(YANG, hold(np.zeros(3)))
    A, P = ctrl.A, ctrl.P
    assert np.allclose(A.T @ P + P @ A, -ctrl.Q, atol=1e-8 * np.abs(ctrl.Q).max())
    assert np.all(np.linalg.eigvalsh(P) > 0)


def test_projection_stops_at_bounds_and_resumes():
    est = _Estimates(
        [np.array([1.0, 1.0]), np.array([1.0, 1.0])], [[0.5, 0.5], [0.5, 0.5]], [[1.5, 1.5], [1.5, 1.5]]
    )
    est.update(0, np.array([10.0, -10.0]), 0.1)  # would go to 2.0 and 0.0
    assert np.array_equal(est.p[0], [1.5, 0.5])
    est.update(0, np.array([1.0, -1.0]), 0.1)  # still pushing outward: stays
    assert np.array_equal(est.p[0], [1.5, 0.5])
    est.update(0, np.array([-1.0, 1.0]), 0.1)  # derivative changed sign: resumes at once
    assert np.allclose(est.p[0], [1.4, 0.6])
    assert np.array_equal(est.p[1], [1.0, 1.0])  # the other stance leg's estimates untouched


def test_slotine_li_regressor():
    """Y(q, dq, v, a) p = D a + C v + G; with v = dq, a = ddq the ordinary regressor."""
    from bipedlab.control.adaptive import slotine_li_regressor

    rng = np.random.default_rng(50)
    for name in ("yang-kneeless", "tzafestas-small"):
        m = models.get(name)
        eng = m.engine
        for kind in ("rowwise", "symmetric"):
            p = eng.parameters(kind)
            for _ in range(20):
                th, dth, v, a = (rng.uniform(-1, 1, m.n_links) for _ in range(4))
                Y = slotine_li_regressor(eng, th, dth, v, a, kind)
                expected = m.mass_matrix(th) @ a + m.coriolis(th, dth) @ v + m.gravity_vector(th)
                assert np.allclose(Y @ p, expected, rtol=1e-12, atol=1e-12)
                assert np.allclose(
                    slotine_li_regressor(eng, th, dth, dth, a, kind), eng.regressor(th, dth, a, kind)
                )


def test_slotine_li_without_adaptation_hand_case():
    """p_hat = p, e = 0: T = D ddq_d + C dq dq_d + G (the feedforward), tau = E^-1 T."""
    from bipedlab.control.adaptive import SlotineLi

    target = np.array([0.1, 0.0, -0.1])
    ctrl = SlotineLi(YANG, hold(target), adapt=False)
    th, dth = target.copy(), np.zeros(3)
    tau = ctrl.compute(measurement(th, dth))
    assert np.allclose(YANG.input_matrix @ tau, YANG.gravity_vector(th), atol=1e-12)
