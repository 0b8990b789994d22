"""Yang: the gait (23)-(24), the torques of §IV.1, the Lyapunov
function of the update law (15)-(16) along a run, and the study's quick form."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control.adaptive import AdaptiveInverseDynamics
from bipedlab.gaits import yang as gait
from bipedlab.models.coordinates import to_yang
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Flat

YANG = models.get("yang-kneeless")


# -- the desired gait (23)-(24) ----------------------------------------------------------------
def test_gait_values_at_the_exchange_by_hand():
    """theta_s(T-) = 0.264 sinh(3.08 * 0.64 - 1.02) + 0.037 theta_w(T-) (docs/paper-notes.md)."""
    assert gait.PERIOD == 0.64 and gait.STRIDE / gait.SPEED == pytest.approx(0.6401, abs=1e-4)
    w = -0.368 * np.sin(6.52 * 0.64 - 2.16)
    s = 0.264 * np.sinh(3.08 * 0.64 - 1.02) + 0.037 * w
    q, _, _ = gait.desired(0.64)
    assert q == pytest.approx([s, 0.0, w], abs=1e-15)
    assert q[0] == pytest.approx(0.2784, abs=1e-4) and q[2] == pytest.approx(-0.3326, abs=1e-4)
    q0, _, _ = gait.desired(0.0)  # after relabelling, the new swing leg starts at 0.3059
    assert q0[2] == pytest.approx(0.3059, abs=1e-4)


def test_gait_derivatives_by_central_differences():
    """Step h = 1e-4 s: truncation h^2/6 |q'''| <= 1e-8 * 6.52^3 * 0.4 / 6 ~ 2e-7."""
    t = np.linspace(0.0, gait.PERIOD, 41)
    h = 1e-4
    q, dq, ddq = gait.desired(t)
    qp, dqp, _ = gait.desired(t + h)
    qm, dqm, _ = gait.desired(t - h)
    assert np.abs((qp - qm) / (2 * h) - dq).max() < 2e-6
    assert np.abs((dqp - dqm) / (2 * h) - ddq).max() < 2e-5


def test_left_support_is_eq_24():
    """The one stance-labelled signal, read in left support, is eq. (24) written out."""
    T = gait.PERIOD
    for t in np.linspace(T, 2 * T, 9, endpoint=False):
        q, _, _ = gait.desired(t - T)
        th1 = -0.368 * np.sin(6.52 * (t - T) - 2.16)
        th3 = 0.264 * np.sinh(3.08 * (t - T) - 1.02) + 0.037 * th1
        assert to_yang(q, "left") == pytest.approx([th1, 0.0, th3], abs=1e-15)


def test_hermite_table_matches_the_formula():
    """Quintic Hermite on pieces of h = 0.02 s: f - p = f^(6)(xi) / 6! (u^2 - s^2)^3, s = h/2.

    |f^(6)| <= 0.368 * 6.52^6 + 0.264 * 3.08^6 * cosh(1.02) ~ 2.9e4, so (to leading order) the
    value, rate and acceleration errors are below 40 * s^6 = 4e-11, 40 * 1.72 s^5 = 7e-9 and
    40 * 6 s^4 = 2.4e-6.
    """
    ref = gait.reference()
    worst = np.zeros(3)
    for t in np.linspace(0, gait.PERIOD, 257):
        for d, (g, w) in enumerate(zip(ref(t), gait.desired(t), strict=True)):
            worst[d] = max(worst[d], np.abs(g - w).max())
    assert worst[0] < 4e-11 and worst[1] < 7e-9 and worst[2] < 2.4e-6


def test_gait_rejects_bad_input():
    with pytest.raises(ValueError, match="period"):
        gait.reference(period=-1.0)
    with pytest.raises(ValueError, match="pieces"):
        gait.reference(pieces=0)
    with pytest.raises(ValueError, match="t must be finite"):
        gait.desired(np.nan)


# -- torques of §IV.1 ------------------------------------------------------------------------
def test_torques_map_as_in_section_4_1():
    """Right support: T = (M1 - M2, M2 + M4, -M4); left: (-M2, M2 + M4, M3 - M4) in Yang's order.

    The paper prints M4 and M2 for the last and first entries, with the minus signs carried by
    -gamma_r3 M4 in (19) and -gamma_l1 M2 in (21): the same equations.
    """
    E = YANG.input_matrix
    M1, M2, M3, M4 = 3.0, -5.0, 7.0, 11.0
    assert E @ [M1, M2, M4] == pytest.approx([M1 - M2, M2 + M4, -M4])
    left = to_yang(E @ [M3, M4, M2], "left")  # left stance: ankle M3, stance hip M4, swing hip M2
    assert left == pytest.approx([-M2, M2 + M4, M3 - M4])


# -- the Lyapunov function along a run -------------------------------------------------------
def _lyapunov_run(control_period, flip=False):
    """m2 -25 % estimates, measured accelerations, no noise, no exchange, no dead zone."""
    estimate = YANG.perturbed(mass={"torso": 0.75})
    ctrl = AdaptiveInverseDynamics(estimate, gait.reference(), gamma_inv=0.14, dead_zone=0.0)
    if flip:  # a sign error in (15): the test must see it
        ctrl.PB = -ctrl.PB
    th0, dth0 = gait.initial_state()
    r = simulate(YANG, ctrl, initial=InitialState(th0 + [0.02, -0.03, 0.02], dth0, 0, (0.0, 0.0)),
                 exchange=None, duration=0.4, terrain=Flat(-10.0), mu=None, contact="record",
                 control_period=control_period, substep=min(control_period, 0.0005))  # fmt: skip
    return ctrl, r


def _increments_and_bound(ctrl, r):
    """V_k = x_k' P x_k + p~_k' Gamma p~_k and the bound on V_{k+1} - V_k derived below.

    Over [t_k, t_{k+1}) the torque is held. With w = theta_ddot - theta_ddot_d + K_v e_dot
    + K_p e, x_dot = A x + B w exactly, so x'Px gains -int x'Qx + 2 int f, f = x'PB w. At t_k+,
    w = Phi_k p~_k (eq. (12)), and the Euler step of (15) changes p~'Gamma p~ by -2 dt f(t_k+)
    + dt^2 r'Gamma r (r the rate; projection onto a box that holds the true p only lowers it).
    Hence V_{k+1} - V_k <= 2 int (f(t) - f(t_k+)) dt + dt^2 r'Gamma r
    <= 2 dt |f(t_{k+1}-) - f(t_k+)| + dt^2 r'Gamma r, f being monotone over one 2 ms sample
    (to O(dt^3)), and dropping -int x'Qx <= 0.
    """
    eng = r.model.engine
    n = 3
    N = len(r.t) - 1  # the last row has no controller output
    dt = np.diff(r.t[: N + 1])
    ptrue = eng.parameters("rowwise", 0)
    Gam = 1.0 / ctrl.gamma_inv
    q_d, dq_d = r.reference[:N], r.reference_rate[:N]
    ref = gait.reference()
    V, f_plus, f_minus, rGr, w_plus, w_model = [], [], [], [], [], []
    for k in range(N):
        th, dth, tau, p = r.theta[k], r.dtheta[k], r.tau[k], r.internal[k, :10]
        e, de = th - q_d[k], dth - dq_d[k]
        x = np.concatenate([e, de])
        pt = p - ptrue
        V.append(x @ ctrl.P @ x + pt @ (Gam * pt))
        _, _, ddqd = ref(r.t[k])
        acc = YANG.forward_dynamics(th, dth, tau)
        w = acc - ddqd + ctrl.kv * de + ctrl.kp * e
        f_plus.append(x @ ctrl.PB @ w)
        Y = eng.regressor(th, dth, acc, "rowwise", 0)
        Phi = np.linalg.solve(ctrl._D_hat(th, p, 0), Y)
        w_plus.append(w), w_model.append(Phi @ pt)
        rate = -ctrl.gamma_inv * (Phi.T @ (ctrl.PB.T @ x))
        rGr.append(rate @ (Gam * rate))
        if k + 1 <= N:  # f at t_{k+1}- with the held torque
            th1, dth1 = r.theta[k + 1], r.dtheta[k + 1]
            _, dq1, ddq1 = ref(r.t[k + 1])
            q1 = ref(r.t[k + 1])[0]
            e1, de1 = th1 - q1, dth1 - dq1
            w1 = YANG.forward_dynamics(th1, dth1, tau) - ddq1 + ctrl.kv * de1 + ctrl.kp * e1
            f_minus.append(np.concatenate([e1, de1]) @ ctrl.PB @ w1)
    V = np.array(V)
    dV = np.diff(V)
    fp, fm = np.array(f_plus), np.array(f_minus)
    bound = 2 * dt[: N - 1] * np.abs(fm[: N - 1] - fp[: N - 1]) + dt[: N - 1] ** 2 * np.array(rGr)[: N - 1]
    assert n == len(ctrl.kv)
    return V, dV, bound, np.array(w_plus), np.array(w_model)


@pytest.fixture(scope="module")
def lyapunov_run():
    return _lyapunov_run(0.002)


def test_error_equation_12_holds_at_each_sample(lyapunov_run):
    """e_ddot + K_v e_dot + K_p e = D_hat^-1 Y p~ at t_k+ with the plant's acceleration."""
    ctrl, r = lyapunov_run
    _, _, _, w, w_model = _increments_and_bound(ctrl, r)
    assert np.abs(w - w_model).max() <= 1e-9 * (1 + np.abs(w).max())
    assert np.abs(w).max() > 0.1  # the parameter error is felt: the identity is not 0 = 0


def test_lyapunov_function_does_not_increase_beyond_the_discretisation_bound(lyapunov_run):
    ctrl, r = lyapunov_run
    V, dV, bound, _, _ = _increments_and_bound(ctrl, r)
    assert np.all(dV <= bound)
    assert V[-1] < V[0]
    assert np.all(np.diff(r.internal[:, :10], axis=0)[:-1].any(axis=1))  # it adapted at every sample


def test_lyapunov_check_catches_a_sign_error():
    ctrl, r = _lyapunov_run(0.002, flip=True)
    V, dV, bound, _, _ = _increments_and_bound(ctrl, r)
    assert V[-1] - V[0] > bound.sum()  # an increase no discretisation error explains
    assert (dV / bound).max() > 10


# -- projection along a walk --------------------------------------------------------------------
def test_estimates_stay_within_their_bounds_along_a_walk():
    """A large Gamma^-1 drives estimates into their bounds within one cycle; none leaves them."""
    from bipedlab.studies.yang_walk import walk

    estimate = YANG.perturbed(mass={"torso": 0.75})
    ctrl = AdaptiveInverseDynamics(estimate, gait.reference(), gamma_inv=5.0, bounds=(0.8, 1.2))
    w = walk(YANG, ctrl, cycles=1)
    p = w.internal[:, :20]
    lo, hi = np.concatenate(ctrl._bounds[0]), np.concatenate(ctrl._bounds[1])
    assert np.all(p >= lo) and np.all(p <= hi)
    at_bound = np.isclose(p, lo, rtol=0, atol=1e-12) | np.isclose(p, hi, rtol=0, atol=1e-12)
    assert at_bound.any(axis=0).sum() >= 3  # the projection was exercised


# -- the exchange models of the study ----------------------------------------------------------
@pytest.mark.parametrize("exchange", ["continuous", "reset", "impact"])
def test_exchange_models(exchange):
    """reset: each step starts on the desired state; continuous: on the relabelled end state of
    the previous step (angles move at most dt max|dtheta| over the unlogged last sample);
    impact: the rates jump (the engine's impact map), angles are continuous the same way."""
    from bipedlab.studies.yang_walk import walk

    ctrl = AdaptiveInverseDynamics(YANG, gait.reference(), adapt=False)
    w = walk(YANG, ctrl, cycles=1, exchange=exchange)
    assert w.status in ("COMPLETED_STEPS", "COMPLETED_DURATION")
    k = int(np.flatnonzero(w.step == 1)[0])
    assert w.stance[k - 1] == 0 and w.stance[k] == 1
    assert w.t[k] == pytest.approx(gait.PERIOD, abs=1e-9) and w.t_step[k] == pytest.approx(0.0, abs=1e-9)
    th0, dth0 = gait.initial_state()
    before = YANG.relabel(w.theta[k - 1])
    if exchange == "reset":
        assert np.array_equal(w.theta[k], th0) and np.array_equal(w.dtheta[k], dth0)
    else:
        reach = 0.002 * np.abs(w.dtheta[k - 1]).max() * 1.5
        assert np.abs(w.theta[k] - before).max() <= reach
    rate_jump = np.abs(w.dtheta[k] - YANG.relabel(w.theta[k - 1], w.dtheta[k - 1])[1]).max()
    # Over one 2 ms sample the rates move by at most dt max|theta_ddot|, the latter read from
    # the step's own samples (x 1.5 for its change over the unlogged sample).
    within = 1.5 * np.abs(np.diff(w.dtheta[:k], axis=0)).max()
    if exchange == "impact":
        assert rate_jump > 10 * within  # the kick of docs/reproductions/yang.md
    elif exchange == "continuous":
        assert rate_jump <= within


def test_walk_rejects_bad_input():
    from bipedlab.studies.yang_walk import walk

    ctrl = AdaptiveInverseDynamics(YANG, gait.reference(), adapt=False)
    with pytest.raises(ValueError, match="exchange must be one of"):
        walk(YANG, ctrl, cycles=1, exchange="elastic")
    with pytest.raises(ValueError, match="cycles must be a positive integer"):
        walk(YANG, ctrl, cycles=0)


# -- the study ---------------------------------------------------------------------------------
def test_study_quick_form_writes_its_rows_and_figures(quick_study):
    """The CI form: 1 cycle per run; every row and figure is written."""
    from bipedlab.studies import base
    from bipedlab.studies import yang as study

    assert study.run is base.get("yang-adaptive").function
    res, folder = quick_study("yang-adaptive")
    data = json.loads((folder / "results.json").read_text())
    assert data["quick"] is True and len(data["rows"]) == len(res.rows) > 60
    for f, _ in res.figures:
        assert (folder / f).stat().st_size > 1000
    rows = {r["quantity"]: r for r in data["rows"]}
    assert all(r["ours"] == "yes" for q, r in rows.items() if "within their bounds" in q)
    # issue 20 item 7: the Slotine-Li finding leads the table
    assert data["rows"][0]["quantity"].startswith("HEADLINE: Slotine-Li")
    assert "skew residual" in data["rows"][0]["ours"]


@pytest.mark.slow
def test_study_full_supports_the_reproduction_document(tmp_path):
    """The 100-cycle study (~10 min): the facts docs/reproductions/yang.md rests on."""
    from bipedlab.studies import base
    from bipedlab.studies import yang as study

    res = base.run("yang-adaptive", quick=False, out=tmp_path)
    rows = {r.quantity: r for r in res.rows}
    assert not any("ended early" in n for n in res.notes)
    assert all(r.ours == "yes" for q, r in rows.items() if "within their bounds" in q)
    for key, *_ in study.CASES:
        # Exact inverse dynamics already has more than 1/10 of the frozen error.
        assert rows[f"{key}: floor / frozen RMS"].ours > 0.1

    def total(q):
        return float(rows[q].ours.split(";")[1])

    gain = next(r for q, r in rows.items() if "KE desired after / before the exchange" in q)
    assert float(gain.ours.split(" to ")[0]) > 1.0  # every geometry must gain energy
    floors = next(r for q, r in rows.items() if q.startswith("geometry family: floor / frozen RMS"))
    assert float(floors.ours.split(" to ")[0]) > 0.1

    # the headline: Slotine-Li adapts under the rigid exchange (measured 1.5x and 2.3x), against
    # the conclusion's "fail"; skew-symmetry to round-off (measured 2.3e-16)
    head = res.rows[0]
    assert head.quantity.startswith("HEADLINE: Slotine-Li")
    r0, r1, r10 = (float(x.split(" (")[0]) for x in head.ours.split("; ")[:3])
    assert r1 < r0 and r10 < r1
    assert float(head.ours.split("skew residual ")[1]) < 1e-12

    reset = "m2-25 [reset] {}: RMS e (e1, e2, e3; all)"
    assert total(reset.format("frozen")) / total(reset.format("adaptive, no dead zone")) >= 10
