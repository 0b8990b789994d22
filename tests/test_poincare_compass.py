"""The passive compass-gait walker's cycle against the published values (validation 2 of the
Poincaré analysis): Goswami, Thuilot & Espiau (1998) at their parameters and slope, and Garcia,
Chatterjee, Ruina & Coleman (1998)'s simplest walker as the limit of vanishing foot mass."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bipedlab import models
from bipedlab.analysis.poincare import analyze
from bipedlab.analysis.section import ReturnMap
from bipedlab.control import Passive
from bipedlab.terrain import HeightFunction

OPTIONS = dict(mu=None, arm_distance=0.05)  # the swing foot scuffs at mid-stance (ignored, as in the papers)
#: Garcia et al. 1998, Table 1, gamma = 0.009, the stable "long" step (g = l = 1): stance angle to the
#: slope normal just after heelstrike, its rate, and the multipliers (as the authors' code prints them).
GARCIA = dict(theta=0.20031090049483, rate=-0.19983247291764,
              multiplier=complex(-0.19120868949940, 0.55633363687106))  # fmt: skip


def slope(gamma):
    return HeightFunction(lambda x: -np.tan(gamma) * np.asarray(x), x_min=-3.0, x_max=60.0)


def walker_start(model, gamma, alpha, rate):
    """Section point with the legs at +-alpha about the slope normal, the stance leg's rate
    ``rate`` (rad/s) and, as for a massless swing leg, the trailing leg's rate cos(2 alpha) times it."""
    x = np.array([gamma - alpha, 0.0, gamma + alpha, rate, 0.0, rate * np.cos(2 * alpha)])
    return ReturnMap(model, Passive(model), terrain=slope(gamma), **OPTIONS).project(x)


def cycle(model, gamma, x0, **kw):
    return analyze(plant=model, controller=Passive(model), initial=(x0[:3], x0[3:]), start=x0,
                   terrain=slope(gamma), **OPTIONS, **kw)  # fmt: skip


def test_compass_gait_catalogue_model_is_goswamis():
    m = models.get("compass-gait")
    assert m.n_links == 3 and m.n_inputs == 2 and not m.joints[0].actuated
    assert m.legs[0][0].mass == 5.0 and m.torso.mass == 10.0 and m.legs[0][0].com == 0.5
    assert m.leg_length == 1.0 and m.torso.com == 0.0


def test_compass_gait_fixed_point_at_goswamis_slope():
    """Goswami, Thuilot & Espiau (1998): m = 5 kg, M = 10 kg, a = b = 0.5 m, slope 3 deg; the
    symmetric gait's state just after impact (theta_ns, theta_s, dtheta_ns, dtheta_s) =
    (0.3234, -0.2187, 0.3772, 1.0918) in our angles, g = 9.8 m/s^2. The legs are symmetric
    about the slope normal: (0.3234 + (-0.2187)) / 2 = 3 deg.

    Provenance: the four numbers were first written from memory of Goswami et al.'s fixed point
    (the paper itself is not reachable from here). They are corroborated by an independent public
    implementation of Spong, Holm & Lee (2007, "Passivity-based control of bipedal locomotion",
    IEEE Robotics & Automation Magazine 14(2)) at Goswami's parameters: its passive cycle starts
    from (q1, q2, dq1, dq2) = (0.2187, -0.3234, -1.0918, -0.3772), stance leg first, angles of
    the opposite sign (q1 + q2 = -6 deg: symmetric about the 3 deg slope's normal), and its energy
    regulator's reference, "total energy for passive limit cycle", is 153.0787 J (heights from the
    stance foot). Both are checked below: our fixed point to their four digits, our energy at it
    to their seven. (GitHub TheCoolKidsTable/CompassGait, parameters.m, CBRmodel_lagrangian.m.)"""
    m = models.compass_gait(gravity=9.8)
    gamma = np.deg2rad(3.0)
    x0 = walker_start(m, gamma, 0.271, 1.09)
    res = cycle(m, gamma, x0, steps=(1e-4, 1e-5))
    assert res.fixed_point.converged and res.verdict == "stable"
    x = res.fixed_point.x
    assert np.allclose(x[[2, 0, 5, 3]], [0.3234, -0.2187, 0.3772, 1.0918], atol=1.5e-4)  # 4 printed digits
    # The cycle's energy (kinetic + potential, heights from the stance foot): 153.0787 J printed.
    assert abs(m.engine.total_energy(x[:3], x[3:]) - 153.0787) < 1e-4
    assert x[1] == 0.0 and x[4] == 0.0  # the hip's rotor stays still
    assert res.multipliers.size == 3  # 4 leg states - 1 constraint (the rotor left out)
    assert res.spectral_radius < 0.9 and res.error < 1e-5


def _garcia_stride(z, gamma):
    """Garcia et al. 1998's simplest walker (beta = 0), its equations (3)-(4), heelstrike at
    phi = 2 theta past mid-stance and the collision (5): an independent stride function."""

    def f(t, y):
        th, thd, ph, phd = y
        s = np.sin(th - gamma)
        return [thd, s, phd, s + np.sin(ph) * (thd * thd - np.cos(th - gamma))]

    sol = solve_ivp(f, (0.0, 6.0), z, rtol=1e-13, atol=1e-14, dense_output=True)
    ts = np.linspace(0.5, 6.0, 2201)
    y = sol.sol(ts)
    g = y[2] - 2 * y[0]
    k = next(i for i in range(ts.size - 1) if y[0, i] < -0.1 and g[i] * g[i + 1] <= 0)
    t = brentq(lambda t: (lambda v: v[2] - 2 * v[0])(sol.sol(t)), ts[k], ts[k + 1], xtol=1e-15)
    th, thd, _, _ = sol.sol(t)
    c = np.cos(2 * th)
    return np.array([-th, c * thd, -2 * th, c * (1 - c) * thd])


@pytest.fixture(scope="module")
def simplest():
    m = models.simplest_walker(1e-6)
    gamma = 0.009
    w = np.sqrt(m.gravity / m.leg_length)  # the paper's time unit is sqrt(l/g)
    x0 = walker_start(m, gamma, GARCIA["theta"], -GARCIA["rate"] * w)
    return m, w, cycle(m, gamma, x0, steps=(1e-4, 3e-5, 1e-5, 3e-6))


def test_simplest_walker_fixed_point_matches_garcia(simplest):
    _, w, res = simplest
    x = res.fixed_point.x
    assert res.verdict == "stable"
    alpha = (x[2] - x[0]) / 2  # half the angle between the legs = Garcia's theta at heelstrike
    assert abs(alpha - GARCIA["theta"]) < 1e-6
    assert abs(x[3] / w + GARCIA["rate"]) < 1e-6  # rates in the paper's units (sign: our angles)


def test_simplest_walker_multipliers(simplest):
    """The dominant pair against an independent stride function (scipy, the beta = 0 equations)
    to 1e-4 (the foot mass beta = 1e-6 shifts it by ~1e-5), and against Garcia et al.'s printed
    pair to 2.5e-3: the independent computation puts the printed pair 1.7e-3 off, the accuracy of
    the 1998 finite differences (Bhounsule 2014 discusses it); the third multiplier ~beta."""
    _, _, res = simplest
    lam = res.multipliers
    z = np.array([GARCIA["theta"], GARCIA["rate"], 2 * GARCIA["theta"], 0.0])
    z[3] = z[1] * (1 - np.cos(2 * z[0]))
    h = 1e-5
    J = np.column_stack([(_garcia_stride(z + e, 0.009) - _garcia_stride(z - e, 0.009)) / (2 * h)
                         for e in np.eye(4) * h])  # fmt: skip
    ref = sorted(np.linalg.eigvals(J), key=lambda v: -abs(v))[0]
    assert abs(abs(lam[0].imag) - abs(ref.imag)) < 1e-4 and abs(lam[0].real - ref.real) < 1e-4
    assert abs(lam[0].real - GARCIA["multiplier"].real) < 2.5e-3
    assert abs(abs(lam[0].imag) - GARCIA["multiplier"].imag) < 2.5e-3
    assert abs(lam[2]) < 1e-4
    assert res.error < 1e-4


def test_simplest_walker_period_doubling_slope(simplest):
    """Garcia et al. 1998: the period-one gait is stable for 0 < gamma < 0.015 and then doubles
    its period. The dominant multiplier crosses -1 between 0.0150 and 0.0155 (interpolated
    crossing within 0.0005 of 0.015, the printed precision), and past it the analysis finds the
    stable period-two cycle."""
    m, _, res = simplest
    x = res.fixed_point.x
    lam = {}
    for gamma in (0.012, 0.0145, 0.015, 0.0155):  # continuation in the slope
        x = ReturnMap(m, Passive(m), terrain=slope(gamma), **OPTIONS).project(x)
        r = cycle(m, gamma, x, steps=(1e-5,))
        assert r.fixed_point.converged
        x = r.fixed_point.x
        lam[gamma] = r.multipliers[0]
    for gamma in (0.0145, 0.015, 0.0155):
        assert abs(lam[gamma].imag) < 1e-9  # the complex pair has split: a real, negative multiplier
    assert lam[0.015].real > -1.0 > lam[0.0155].real
    a, b = lam[0.015].real, lam[0.0155].real
    crossing = 0.015 + 0.0005 * (-1.0 - a) / (b - a)
    assert abs(crossing - 0.015) < 5e-4
    r = cycle(m, 0.0155, x, steps=(1e-5,))
    assert r.verdict == "unstable"
    two = r.extras["period_two"]
    assert two["spectral_radius"] < 1.0 and two["residual"] < 1e-9
    pts = np.array(two["points"])
    assert np.max(np.abs(pts[0] - pts[1])) > 1e-3  # two distinct steps
