"""Tzafestas's sliding-mode controller (§3.2-3.3, §4.4-4.5) against hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import ComputedTorque, Measurement, SlidingMode
from bipedlab.control import _laws as L
from bipedlab.control.computed_torque import torso_vertical_outputs
from bipedlab.control.sliding_mode import parameter_box
from bipedlab.models.uncertainty import perturb
from bipedlab.scenario import Scenario

M = models.get("tzafestas-small")
ZERO = dict(e_m=0.0, e_I=0.0, e_l=0.0, e_d=0.0)
TABLE_III = dict(e_m=0.45, e_I=0.45, e_l=0.10, e_d=0.20)


def _measurement(model, theta, dtheta, t=0.0, step=0, stance=0):
    q, dq = model.engine.to_relative(theta, dtheta)
    return Measurement(t, t, step, stance, np.asarray(theta, float), np.asarray(dtheta, float), q, dq,
                       np.full(5, np.nan), 0.0, np.zeros(2))  # fmt: skip


def _expected_torque(model, theta, dtheta, R_out, u_act):
    """tau of T = D theta_ddot + h + G, theta_ddot = S_out [u0, u_act], T_q0 = 0 (eq. (27a), (60a))."""
    eng = model.engine
    D = eng.mass_matrix(theta)
    H = eng.bias(theta, dtheta)
    S = np.linalg.inv(eng.layouts[0].R)
    So = np.linalg.inv(R_out)
    base = So[:, 1:] @ u_act
    # S_0^T (D (So0 u0 + base) + H) = 0
    u0 = -(S[:, 0] @ (D @ base + H)) / (S[:, 0] @ D @ So[:, 0])
    T = D @ (So[:, 0] * u0 + base) + H
    return (S.T @ T)[1:]


STATES = [
    (np.array([-0.2, -0.22, 0.03, -0.25, -0.5]), np.array([1.2, 1.1, -0.2, 0.4, 0.3])),
    (np.array([0.1, 0.05, -0.05, 0.3, 0.1]), np.array([0.8, 1.0, 0.3, -1.5, -2.0])),
    (np.array([0.0, -0.1, 0.0, 0.0, -0.4]), np.zeros(5)),
]


@pytest.mark.parametrize("outputs", [None, "torso"])
@pytest.mark.parametrize("k", range(len(STATES)))
def test_without_uncertainty_the_first_sample_is_computed_torque(outputs, k):
    """s_i = 0 at a step's first sample (eq. (51)); with no uncertainty L_i = 1: T = CT's torque."""
    th, dth = STATES[k]
    R_out = None if outputs is None else torso_vertical_outputs(M)
    ref = [0.05, -0.1, 0.2, 0.3]
    smc = SlidingMode(M, ref, bandwidth=150.0, outputs=R_out, **ZERO)
    ct = ComputedTorque(M, ref, bandwidth=150.0, outputs=R_out)
    ct.reset()
    m = _measurement(M, th, dth)
    tau_smc, tau_ct = smc.compute(m), ct.compute(m)
    assert np.allclose(smc.state()[smc.internal_names.index("surface1") :][:4], 0.0, atol=1e-12)
    assert np.allclose(tau_smc, tau_ct, rtol=1e-12, atol=1e-9)


def test_without_uncertainty_the_robust_term_is_lambda_s_and_phi_is_eta_over_lambda():
    """No uncertainty: beta = L = 1, k = k(x_d) = eta, so (45a) keeps Phi = eta / lam and (46)
    gives kbar = lam Phi: u_i = u_hat_i - lam Phi sat(s_i / Phi) (hand-computed torque)."""
    lam, eta = 150.0, 30.0
    ref = np.array([0.05, -0.1, 0.2, 0.3])
    smc = SlidingMode(M, ref, bandwidth=lam, eta=eta, **ZERO)
    th0, dth0 = STATES[0]
    smc.compute(_measurement(M, th0, dth0))
    names = smc.internal_names
    I0 = smc.state()[names.index("integral1") :][:4].copy()
    dt = 0.002
    th1, dth1 = th0 + dt * dth0 + np.array([0.004, -0.003, 0.002, 0.001, -0.002]), dth0 + 0.3
    m1 = _measurement(M, th1, dth1, t=dt)
    tau = smc.compute(m1)
    st = smc.state()
    phi = st[names.index("boundary_layer1") :][:4]
    assert np.allclose(phi, eta / lam, rtol=1e-12)
    assert np.allclose(st[names.index("gain1") :][:4], 1.0, rtol=1e-12)
    assert np.allclose(st[names.index("beta1") :][:4], 1.0, rtol=1e-12)
    assert np.allclose(st[names.index("k1") :][:4], eta, rtol=1e-12)
    e = m1.q[1:] - ref
    de = m1.dq[1:]
    I1 = I0 + e * dt  # integral fraction None: always integrating
    s = de + 2 * lam * e + lam**2 * I1
    assert np.allclose(st[names.index("surface1") :][:4], s, rtol=1e-10)
    u = -2 * lam * de - lam**2 * e - lam * phi * np.clip(s / phi, -1.0, 1.0)
    expected = _expected_torque(M, th1, dth1, M.engine.layouts[0].R, u)
    assert np.allclose(tau, expected, rtol=1e-10, atol=1e-8)
    # and it is not computed torque: the surface term is there
    ct = ComputedTorque(M, ref, bandwidth=lam)
    ct.reset()
    assert np.abs(ct.compute(m1) - tau).max() > 1.0


@pytest.mark.parametrize("fraction", [0.5, 0.2, 1.0])
@pytest.mark.parametrize("ratio", [0.98, 1.02])
def test_the_integrator_switches_at_the_stated_fraction(fraction, ratio):
    """§4.5: e is integrated only while |s| <= fraction * Phi (Phi = eta / lam without uncertainty)."""
    lam, eta = 150.0, 30.0
    ref = np.array([0.05, -0.1, 0.2, 0.3])
    smc = SlidingMode(M, ref, bandwidth=lam, eta=eta, integral_fraction=fraction, **ZERO)
    th0, dth0 = STATES[0]
    smc.compute(_measurement(M, th0, dth0))
    dt = 0.002
    m1 = _measurement(M, th0 + dt * dth0, dth0, t=dt)
    e, de = m1.q[1:] - ref, m1.dq[1:]
    phi = eta / lam
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    target = sign * ratio * fraction * phi  # s before this sample's integration
    iI = smc.internal_names.index("integral1")
    I_pre = (target - de - 2 * lam * e) / lam**2
    smc._cs[iI : iI + 4] = I_pre
    smc.compute(m1)
    st = smc.state()
    I_post = st[iI : iI + 4]
    flags = st[smc.internal_names.index("integrating1") :][:4]
    if ratio < 1.0:
        assert np.allclose(I_post, I_pre + e * dt, rtol=1e-12, atol=0)
        assert np.all(flags == 1.0)
    else:
        assert np.array_equal(I_post, I_pre)
        assert np.all(flags == 0.0)


def test_integrating_everywhere_ignores_the_layer():
    smc = SlidingMode(M, [0.0] * 4, **ZERO)
    th0, dth0 = STATES[1]
    smc.compute(_measurement(M, th0, dth0))
    iI = smc.internal_names.index("integral1")
    smc._cs[iI : iI + 4] = 1.0  # |s| far outside the boundary layer
    smc.compute(_measurement(M, th0, dth0, t=0.002))
    assert np.all(smc.state()[smc.internal_names.index("integrating1") :][:4] == 1.0)


def test_parameter_box_contains_every_perturbed_plant():
    """M and mu of plants perturbed within (e_m, e_I, e_l, e_d) lie inside the box, both stances."""
    for st in (0, 1):
        lo, hi, mlo, mhi = parameter_box(M, **TABLE_III, stance=st)
        nominal = M.engine.layouts[st]
        assert np.all(lo <= nominal.M) and np.all(nominal.M <= hi)
        plants = [perturb(M, 0.45, 0.45, 0.10, 0.20, pattern=p) for p in ("heavy", "light", "torso-heavy",
                                                                            "torso-light")]  # fmt: skip
        plants += [perturb(M, 0.45, 0.45, 0.10, 0.20, pattern="random", seed=s) for s in range(20)]
        for p in plants:
            lay = p.engine.layouts[st]
            assert np.all(lo <= lay.M * (1 + 1e-12)) and np.all(lay.M <= hi * (1 + 1e-12)), p.name
            assert np.all(mlo <= lay.mu * (1 + 1e-12)) and np.all(lay.mu <= mhi * (1 + 1e-12)), p.name
        # the bound is attained: the heavy corner (d high) gives the stance shank's M_11 bound
        heavy = perturb(M, 0.45, 0.45, 0.10, 0.20, pattern="heavy").engine.layouts[st]
        assert heavy.M[0, 0] == pytest.approx(hi[0, 0], rel=1e-12)


def test_bounds_of_D_and_H_hold_against_the_engine():
    """The compiled bounds of D_z[i,i], |Delta D_z[i,j]| and |Delta H_z[i]| contain the true values
    of perturbed plants at random states (the engine computes the truth)."""
    rng = np.random.default_rng(3)
    R_out = torso_vertical_outputs(M)
    So = np.linalg.inv(R_out)
    P = M.engine.packed(0)
    B = np.concatenate([a.ravel() for a in parameter_box(M, **TABLE_III)])
    plants = [perturb(M, 0.45, 0.45, 0.10, 0.20, pattern="random", seed=s) for s in range(8)]
    plants += [perturb(M, 0.45, 0.45, 0.10, 0.20, pattern=p) for p in ("heavy", "light", "torso-light")]
    worst = 0.0
    for _ in range(30):
        th = rng.uniform(-0.6, 0.6, 5)
        dth = rng.uniform(-3, 3, 5)
        s, c = np.sin(th), np.cos(th)
        Dz_hat = So.T @ M.engine.mass_matrix(th) @ So
        Hz_hat = So.T @ M.engine.bias(th, dth)
        for p in plants:
            Dz = So.T @ p.engine.mass_matrix(th) @ So
            Hz = So.T @ p.engine.bias(th, dth)
            for i in range(1, 5):
                hat, lo, hi = L.smc_diagonal_interval(P, B, So.ravel(), 5, s, c, i)
                assert hat == pytest.approx(Dz_hat[i, i], rel=1e-12)
                assert lo <= Dz[i, i] * (1 + 1e-12) and Dz[i, i] <= hi * (1 + 1e-12)
                hb = L.smc_bias_bound(P, B, So.ravel(), 5, s, c, dth, i)
                assert abs(Hz[i] - Hz_hat[i]) <= hb * (1 + 1e-12) + 1e-12
                worst = max(worst, abs(Hz[i] - Hz_hat[i]) / hb)
                for j in range(1, 5):
                    if j != i:
                        cb = L.smc_coupling_bound(P, B, So.ravel(), 5, s, c, i, j)
                        assert abs(Dz[i, j] - Dz_hat[i, j]) <= cb * (1 + 1e-12) + 1e-12
    assert worst > 0.3  # the bias bound is not vacuous: some plant comes near it


def _walk(model_name, steps, uncertainty=0.45, pattern="heavy", **options):
    sc = Scenario(model=model_name, controller="smc", uncertainty=uncertainty, pattern=pattern, steps=steps,
                  controller_options=options)  # fmt: skip
    plant, ctrl, kw = sc.build()
    return ctrl, simulate(plant, ctrl, **kw)


def test_balancing_conditions_hold_along_a_run():
    """Phi follows (45a) while k(x_d) >= lam Phi / beta_d and (45b) otherwise, exactly over each
    sample (zero-order hold of k(x_d), beta_d), from Phi(0) = beta_d k(x_d(0)) / lam; and
    kbar = k(x) - k(x_d) + lam Phi / beta_d (46)."""
    lam = 150.0
    ctrl, r = _walk("tzafestas-small", 3)
    assert r.success
    rows = np.isfinite(r.tau).all(axis=1)
    t = r.t[rows]
    phi, kd, bd = (ctrl.internal(r, w)[rows] for w in ("boundary_layer", "k_desired", "beta_desired"))
    k, kbar = ctrl.internal(r, "k")[rows], ctrl.internal(r, "kbar")[rows]
    assert np.allclose(phi[0], bd[0] * kd[0] / lam, rtol=1e-12)
    dt = np.diff(t)[:, None]
    ss = bd[:-1] * kd[:-1] / lam
    grow = kd[:-1] >= lam * phi[:-1] / bd[:-1]
    rate = np.where(grow, lam, lam / bd[:-1] ** 2)
    assert grow.any() and (~grow).any()  # both branches of (45) occur
    assert np.allclose(phi[1:], ss + (phi[:-1] - ss) * np.exp(-rate * dt), rtol=1e-12, atol=1e-14)
    # The continuous form: dPhi/dt + a Phi = a Phi_ss up to the O(dt) of a finite difference.
    regular = dt[:, 0] > 1e-4
    lhs = (np.diff(phi, axis=0) / dt + rate * phi[:-1])[regular]
    rhs = (rate * ss)[regular]
    assert np.all(np.abs(lhs - rhs) <= 0.5 * (rate * dt)[regular] * np.abs(rate * (phi[:-1] - ss))[regular]
                  + 1e-9)  # fmt: skip
    assert np.allclose(kbar, k - kd + lam * phi / bd, rtol=1e-12)
    assert np.all(phi > 0)


def _table_iii_plant(name, pattern, seed=None):
    """The plant of §4.4: the estimate perturbed at e_m = e_I = 0.45, e_l = 0.10, e_d = 0.20."""
    from bipedlab.studies.tzafestas_smc import random_plant

    est = models.get(name)
    if seed is None:
        return perturb(est, **TABLE_III, pattern=pattern)
    return random_plant(est, TABLE_III, seed)


def _smc_walk(name, plant, steps):
    """SMC (Table III's bounds) on the paper's gait, T_s = 2 ms, contact 'stop', mu = 0.66."""
    from bipedlab.studies.tzafestas_smc import controller, gait_plan, walk

    plan = gait_plan(name)
    ctrl = controller("all", models.get(name), plan)
    return ctrl, walk(plant, ctrl, plan, steps)


def _surfaces(ctrl, r):
    rows = np.isfinite(r.tau).all(axis=1)
    s, phi = ctrl.internal(r, "surface")[rows], ctrl.internal(r, "boundary_layer")[rows]
    start = np.array([0.0] + [i.time for i in r.impacts])[r.step[rows]]
    return s, phi, r.t[rows] - start, np.flatnonzero(np.diff(r.step[rows], prepend=-1) != 0)


@pytest.mark.parametrize("pattern", ["heavy", "torso-heavy"])
def test_surfaces_stay_inside_the_boundary_layer_after_each_impact_transient(pattern):
    """Within the assumed bounds (Table III's plant), |s_i| <= Phi_i at every sample from 0.05 s
    into each step on (Fig. 25), and s starts the run at zero (eq. (51))."""
    ctrl, r = _smc_walk("tzafestas-small", _table_iii_plant("tzafestas-small", pattern), 6)
    assert r.n_steps >= 2
    s, phi, ts, _ = _surfaces(ctrl, r)
    assert np.allclose(s[0], 0.0, atol=1e-12)
    late = ts >= 0.05
    assert late.sum() > 100
    assert np.all(np.abs(s[late]) <= phi[late])


def test_surfaces_inside_the_boundary_layer_at_every_sample():
    """Fig. 25: |s_i| <= Phi_i at every sample, impacts included, now that each step's reference
    starts at the post-impact rates."""
    ctrl, r = _smc_walk("tzafestas-small", _table_iii_plant("tzafestas-small", "heavy"), 6)
    s, phi, _, _ = _surfaces(ctrl, r)
    assert np.all(np.abs(s) <= phi)


def test_surfaces_start_at_zero_at_every_step():
    """Eq. (51): s_i = 0 at every step's first sample (the interval spanning the impact is not
    integrated)."""
    ctrl, r = _smc_walk("tzafestas-small", _table_iii_plant("tzafestas-small", "heavy"), 6)
    s, _, _, firsts = _surfaces(ctrl, r)
    assert np.allclose(s[firsts], 0.0, atol=1e-9)


#: Plants of Table III's box on which SMC walks 50 steps on the paper's gait (corners and seeded
#: draws per biped; the full list is in docs/reproductions/tzafestas.md); failing ones are xfails below.
WALKS = [("tzafestas-small", "heavy", None), ("tzafestas-small", "light", None),
         ("tzafestas-small", "torso-light", None), ("tzafestas-small", "random", 2),
         ("tzafestas-human", "heavy", None), ("tzafestas-human", "light", None),
         ("tzafestas-human", "torso-heavy", None), ("tzafestas-human", "random", 3)]  # fmt: skip


def _check_fifty_steps(name, pattern, seed):
    _check_fifty_steps_plant(name, _table_iii_plant(name, pattern, seed))


def _check_fifty_steps_plant(name, plant):
    _, r = _smc_walk(name, plant, 50)
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 50, (r.status, r.n_steps)
    assert r.all_impacts_admissible()
    assert not r.events_of("scuff")
    strides = np.array([i.step_length for i in r.impacts])
    assert strides.max() - strides.min() <= 0.01 * strides.mean()


@pytest.mark.parametrize("name, pattern, seed", WALKS)
def test_fifty_steps_at_45_percent_uncertainty(name, pattern, seed):
    """Acceptance: 50 steps under SMC on the paper's gait with the plant of §4.4 (e_m = e_I = 0.45,
    e_l = 0.10, e_d = 0.20), every impact admissible, no scuff, no slip or lift-off (contact monitor
    'stop', mu = 0.66), stride constant to 1 %."""
    _check_fifty_steps(name, pattern, seed)


@pytest.mark.parametrize("name, seed", [("tzafestas-small", 0), ("tzafestas-small", 1),
                                        ("tzafestas-human", 0), ("tzafestas-human", 1)])  # fmt: skip
@pytest.mark.xfail(strict=True, reason="draw 0: the swing foot scuffs at every step (the run completes); "
                   "draw 1: the stance foot slips (small) or lifts off (human) at the first impact; CT fails "
                   "on both too "
                   "(docs/reproductions/tzafestas.md)")  # fmt: skip
def test_fifty_steps_at_45_percent_uncertainty_on_every_plant(name, seed):
    _check_fifty_steps(name, "random", seed)


@pytest.mark.parametrize("name", ["tzafestas-small", "tzafestas-human"])
def test_fifty_steps_on_the_exact_model(name):
    """SMC with Table III's bounds walks 50 steps on the exact model (every impact admissible, no
    scuff, slip or lift-off), as CT does."""
    _check_fifty_steps_plant(name, models.get(name))


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(bandwidth=0.0), "bandwidth"),
        (dict(bandwidth=float("nan")), "bandwidth"),
        (dict(eta=-1.0), "eta"),
        (dict(e_m=-0.1), "e_m"),
        (dict(e_I=float("inf")), "e_I"),
        (dict(e_l=-0.1), "e_l"),
        (dict(e_d="x"), "e_d"),
        (dict(integral_fraction=0.0), "integral_fraction"),
        (dict(integral_fraction=-0.5), "integral_fraction"),
        (dict(blend=-0.1), "blend"),
        (dict(outputs=np.eye(3)), "outputs"),
    ],
)
def test_bad_parameters_raise_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SlidingMode(M, [0.0] * 4, **kwargs)


def test_scenario_registers_smc_with_the_papers_bounds():
    sc = Scenario(model="tzafestas-small", controller="smc", steps=1)
    _, ctrl, _ = sc.build()
    assert isinstance(ctrl, SlidingMode)
    assert ctrl.levels == TABLE_III and ctrl.eta == 30.0 and ctrl.bandwidth == 150.0
    assert ctrl.integral_fraction is None
    sc = Scenario(model="tzafestas-small", controller="smc", steps=1,
                  controller_options={"e_m": 1.0, "integral_fraction": 0.2})  # fmt: skip
    _, ctrl, _ = sc.build()
    assert ctrl.levels["e_m"] == 1.0 and ctrl.levels["e_I"] == 1.0 and ctrl.integral_fraction == 0.2
    assert math.isclose(ctrl.blend, sc.gait_plan().blend)
