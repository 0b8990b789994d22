"""Smaller engine entry points: flight dynamics, D_dot, friction margins, conversions."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.dynamics import friction_margin
from bipedlab.models import coordinates as co

NAMES = models.names()


@pytest.mark.parametrize("name", NAMES)
def test_flight_dynamics_obeys_momentum_theorems(name):
    """In the air, with internal torques only: m a_G = -m g e_y and dH_G/dt = 0 (Tzafestas (13))."""
    m = models.get(name)
    eng = m.engine
    rng = np.random.default_rng(60)
    h = 1e-6
    for _ in range(20):
        th, dth = rng.uniform(-1, 1, m.n_links), rng.uniform(-2, 2, m.n_links)
        vb = rng.uniform(-1, 1, 2)
        tau = rng.normal(0, 10, m.n_inputs)
        if m.joints[0].actuated:
            tau[0] = 0.0  # an ankle torque in the air would push against nothing: external
        ddth, ab = eng.flight_forward_dynamics(th, dth, tau)
        aG = eng.point_jacobian("com", th) @ ddth + eng.point_bias_acceleration("com", th, dth) + ab
        assert np.allclose(m.total_mass * aG, [0.0, -m.total_mass * m.gravity], atol=1e-9)

        def H(dt, th=th, dth=dth, ddth=ddth, vb=vb, ab=ab):
            t2 = th + dt * dth + 0.5 * dt * dt * ddth
            return eng.angular_momentum(t2, dth + dt * ddth, about="com", base_velocity=vb + dt * ab)

        assert abs((H(h) - H(-h)) / (2 * h)) <= 1e-5 * (1 + abs(H(0.0)))


@pytest.mark.parametrize("name", NAMES)
def test_mass_matrix_derivative_matches_finite_difference(name):
    m = models.get(name)
    rng = np.random.default_rng(61)
    for _ in range(20):
        th, dth = rng.uniform(-1, 1, m.n_links), rng.uniform(-2, 2, m.n_links)
        eps = 1e-6
        fd = (m.mass_matrix(th + eps * dth) - m.mass_matrix(th - eps * dth)) / (2 * eps)
        assert np.allclose(m.engine.mass_matrix_derivative(th, dth), fd, atol=1e-8)


def test_generalized_force_and_ground_reaction_with_torques():
    m = models.get("tzafestas-small")
    eng = m.engine
    rng = np.random.default_rng(62)
    th, dth, tau = rng.uniform(-1, 1, 5), rng.uniform(-2, 2, 5), rng.normal(0, 10, 4)
    assert np.array_equal(eng.generalized_force(tau), m.input_matrix @ tau)
    by_tau = eng.ground_reaction(th, dth, tau=tau)
    by_acc = eng.ground_reaction(th, dth, ddtheta=m.forward_dynamics(th, dth, tau))
    assert np.allclose(by_tau, by_acc, rtol=1e-14)
    with pytest.raises(ValueError, match="exactly one of tau or ddtheta"):
        eng.ground_reaction(th, dth)


def test_friction_margin():
    """Chevallereau eq. (13): R_x + mu R_z > 0 and -R_x + mu R_z > 0."""
    assert friction_margin([0.0, 10.0], 0.5) == pytest.approx(5.0)
    assert friction_margin([4.0, 10.0], 0.5) == pytest.approx(1.0)
    assert friction_margin([-6.0, 10.0], 0.5) == pytest.approx(-1.0)  # outside the cone
    assert friction_margin([100.0, 1.0], None) == 1.0  # infinite friction: only R_z > 0
    assert friction_margin([0.0, -1.0], None) < 0


def test_tzafestas_relative_conversions_round_trip():
    m = models.get("tzafestas-human")
    rng = np.random.default_rng(63)
    th, dth = rng.uniform(-1, 1, 5), rng.uniform(-1, 1, 5)
    q, dq = co.to_tzafestas_relative(m, th, dth)
    th2, dth2 = co.from_tzafestas_relative(m, q, dq)
    assert np.allclose(th2, th, atol=1e-15) and np.allclose(dth2, dth, atol=1e-15)
    assert q[3] == pytest.approx(th[2] + th[3])  # q3 = theta3 + theta4 (eq. (A7))
