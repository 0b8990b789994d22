"""The readings of the sliding mode's integral term (Tzafestas eq. (51), (61c), §4.5), by hand.

Without uncertainty (beta = L = 1, k = eta, Phi = eta / lam) the law is
u_i = u_hat_i - lam Phi sat(s_i / Phi) with s_i = de_i + 2 lam e_i + lam^2 I_i, so every reading
is checked on the stored integral I_i, the logged surface s_i and the torque.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.control import Measurement, SlidingMode
from bipedlab.control import _laws as L
from bipedlab.scenario import Scenario

M = models.get("tzafestas-small")
ZERO = dict(e_m=0.0, e_I=0.0, e_l=0.0, e_d=0.0)
LAM, ETA, DT = 150.0, 30.0, 0.002
PHI = ETA / LAM
REF = np.array([0.05, -0.1, 0.2, 0.3])
TH0, DTH0 = np.array([-0.2, -0.22, 0.03, -0.25, -0.5]), np.array([1.2, 1.1, -0.2, 0.4, 0.3])


def _measurement(theta, dtheta, t=0.0, step=0, t_step=None):
    q, dq = M.engine.to_relative(theta, dtheta)
    ts = t if t_step is None else t_step
    return Measurement(t, ts, step, 0, np.asarray(theta, float), np.asarray(dtheta, float), q, dq,
                       np.full(5, np.nan), 0.0, np.zeros(2))  # fmt: skip


def _slot(smc, name):
    i = smc.internal_names.index(f"{name}1")
    return slice(i, i + 4)


def _expected_torque(theta, dtheta, u_act):
    """tau of T = D theta_ddot + h + G, theta_ddot = R^-1 [u0, u_act], T_q0 = 0 (eq. (27a), (60a))."""
    eng = M.engine
    D, H = eng.mass_matrix(theta), eng.bias(theta, dtheta)
    S = np.linalg.inv(eng.layouts[0].R)
    base = S[:, 1:] @ u_act
    u0 = -(S[:, 0] @ (D @ base + H)) / (S[:, 0] @ D @ S[:, 0])
    return (S.T @ (D @ (S[:, 0] * u0 + base) + H))[1:]


def _smc(**options):
    return SlidingMode(M, REF, bandwidth=LAM, eta=ETA, **ZERO, **options)


def _errors(m):
    return m.q[1:] - REF, m.dq[1:]


@pytest.mark.parametrize("reset", ["step", "never"])
def test_the_constant_makes_s_zero_at_the_walks_first_sample(reset):
    smc = _smc(integral_reset=reset)
    m = _measurement(TH0, DTH0)
    smc.compute(m)
    e, de = _errors(m)
    st = smc.state()
    assert np.allclose(st[_slot(smc, "integral")], -(de + 2 * LAM * e) / LAM**2, rtol=1e-12)
    assert np.allclose(st[_slot(smc, "surface")], 0.0, atol=1e-12)


@pytest.mark.parametrize("reset", ["step", "never"])
def test_at_a_support_exchange_the_constant_is_reset_or_kept(reset):
    """"step": s_i = 0 again at the new step's first sample; "never": the integral carries over
    (nothing integrated over the interval that spans the impact) and s_i keeps its value."""
    smc = _smc(integral_reset=reset)
    smc.compute(_measurement(TH0, DTH0))
    m1 = _measurement(TH0 + DT * DTH0, DTH0, t=DT)
    smc.compute(m1)
    I1 = smc.state()[_slot(smc, "integral")].copy()
    e1, _ = _errors(m1)
    # one integration step inside the layer (full integral): the readings agree until the exchange
    e0, de0 = _errors(_measurement(TH0, DTH0))
    assert np.allclose(I1, -(de0 + 2 * LAM * e0) / LAM**2 + e1 * DT, rtol=1e-12)
    th2, dth2 = TH0 + np.array([0.01, -0.02, 0.015, 0.03, -0.01]), DTH0 - 0.5
    m2 = _measurement(th2, dth2, t=2 * DT, step=1, t_step=0.0)
    tau = smc.compute(m2)
    e2, de2 = _errors(m2)
    st = smc.state()
    if reset == "step":
        I2 = -(de2 + 2 * LAM * e2) / LAM**2
        s2 = np.zeros(4)
    else:
        I2 = I1
        s2 = de2 + 2 * LAM * e2 + LAM**2 * I1
        assert np.abs(s2).max() > 0.1  # a case where the two readings differ
    assert np.allclose(st[_slot(smc, "integral")], I2, rtol=1e-12, atol=1e-15)
    assert np.allclose(st[_slot(smc, "surface")], s2, rtol=1e-10, atol=1e-12)
    u = -2 * LAM * de2 - LAM**2 * e2 - LAM * PHI * np.clip(s2 / PHI, -1.0, 1.0)
    assert np.allclose(tau, _expected_torque(th2, dth2, u), rtol=1e-10, atol=1e-8)


def _window_case(outside, ratio, fraction=0.2):
    """One sample with the stored integral put where s (before integrating) is ratio * fraction * Phi."""
    smc = _smc(integral_fraction=fraction, integral_outside=outside)
    smc.compute(_measurement(TH0, DTH0))
    m1 = _measurement(TH0 + DT * DTH0, DTH0, t=DT)
    e, de = _errors(m1)
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    I_pre = (sign * ratio * fraction * PHI - de - 2 * LAM * e) / LAM**2
    smc._cs[_slot(smc, "integral")] = I_pre
    tau = smc.compute(m1)
    return smc, smc.state(), tau, m1, I_pre, e, de


@pytest.mark.parametrize("outside", ["freeze", "reset", "drop"])
def test_inside_the_window_every_reading_integrates(outside):
    smc, st, _, _, I_pre, e, de = _window_case(outside, 0.98)
    assert np.allclose(st[_slot(smc, "integral")], I_pre + e * DT, rtol=1e-12, atol=0)
    assert np.all(st[_slot(smc, "integrating")] == 1.0)
    assert np.allclose(st[_slot(smc, "surface")], de + 2 * LAM * e + LAM**2 * (I_pre + e * DT), rtol=1e-10)


@pytest.mark.parametrize("outside", ["freeze", "reset", "drop"])
def test_outside_the_window_the_integral_is_frozen_reset_or_dropped(outside):
    smc, st, tau, m1, I_pre, e, de = _window_case(outside, 1.5)
    I_post = st[_slot(smc, "integral")]
    expected_I = {"freeze": I_pre, "reset": np.zeros(4), "drop": I_pre}[outside]
    assert np.array_equal(I_post, expected_I)
    assert np.all(st[_slot(smc, "integrating")] == 0.0)
    s = de + 2 * LAM * e + (LAM**2 * I_pre if outside == "freeze" else 0.0)
    assert np.allclose(st[_slot(smc, "surface")], s, rtol=1e-10)
    u = -2 * LAM * de - LAM**2 * e - LAM * PHI * np.clip(s / PHI, -1.0, 1.0)
    assert np.allclose(tau, _expected_torque(m1.theta, m1.dtheta, u), rtol=1e-10, atol=1e-8)


def test_after_a_reset_outside_the_window_the_integral_restarts_from_zero():
    smc, st, _, _, _, _, _ = _window_case("reset", 1.5)
    m2 = _measurement(TH0 + 2 * DT * DTH0, DTH0, t=2 * DT)
    e2, de2 = _errors(m2)
    inside = np.abs(de2 + 2 * LAM * e2) <= 0.2 * PHI
    smc.compute(m2)
    st = smc.state()
    assert np.array_equal(st[_slot(smc, "integrating")] == 1.0, inside)
    assert np.allclose(st[_slot(smc, "integral")], np.where(inside, e2 * DT, 0.0), rtol=1e-12, atol=0)


def test_without_a_window_the_outside_reading_changes_nothing():
    taus = []
    for outside in ("freeze", "reset", "drop"):
        smc = _smc(integral_outside=outside)
        smc.compute(_measurement(TH0, DTH0))
        smc._cs[_slot(smc, "integral")] = 1.0  # |s| far outside the layer
        taus.append(smc.compute(_measurement(TH0, DTH0, t=DT)))
    assert np.array_equal(taus[0], taus[1]) and np.array_equal(taus[0], taus[2])


def test_a_parameter_vector_without_the_reading_is_the_default():
    """The two entries are appended to cp: a vector without them reads as "step" / "freeze"."""
    outs = []
    for trim in (False, True):
        smc = _smc(integral_fraction=0.2)
        kind, cp, cs, rp = smc.compiled()
        cp = cp[:-2] if trim else cp
        n, tau, qd, dqd, e = 5, np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4)
        wk = np.zeros(L.workspace_size(5, 4))
        from bipedlab.control._builtin import measurement_array

        for m in (_measurement(TH0, DTH0), _measurement(TH0 + DT * DTH0, DTH0, t=DT),
                  _measurement(TH0, DTH0, t=2 * DT, step=1, t_step=0.0)):  # fmt: skip
            L.control_law(kind, cp, cs, rp, measurement_array(m), n, tau, qd, dqd, e, wk)
        outs.append((tau.copy(), cs.copy()))
    assert np.array_equal(outs[0][0], outs[1][0]) and np.array_equal(outs[0][1], outs[1][1])


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(integral_reset="always"), "integral_reset"),
        (dict(integral_reset=None), "integral_reset"),
        (dict(integral_outside="zero"), "integral_outside"),
        (dict(integral_outside=1), "integral_outside"),
    ],
)
def test_bad_readings_raise_naming_the_field_and_value(kwargs, field):
    with pytest.raises(ValueError, match=rf"{field} must be one of .*got {kwargs[field]!r}"):
        SlidingMode(M, [0.0] * 4, **kwargs)


def test_scenario_passes_the_readings():
    sc = Scenario(model="tzafestas-small", controller="smc", steps=1,
                  controller_options={"integral_fraction": 0.2, "integral_reset": "never",
                                      "integral_outside": "drop"})  # fmt: skip
    _, ctrl, _ = sc.build()
    assert (ctrl.integral_reset, ctrl.integral_outside) == ("never", "drop")
    assert Scenario(model="tzafestas-small", controller="smc", steps=1).build()[1].integral_reset == "step"
