"""Built-in control laws against hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import ComputedTorque, JointPD
from bipedlab.control.computed_torque import torso_vertical_outputs

M = models.get("tzafestas-small")


def _run(ctrl, th0, duration=0.2):
    return simulate(M, ctrl, initial=(th0, np.zeros(5)), duration=duration, exchange=None, contact="record",
                    fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip


def test_computed_torque_gives_critically_damped_errors():
    """Exact model: every tracked error follows e0 (1 + lam t) exp(-lam t) (eq. (25)-(26))."""
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    q0 = M.engine.to_relative(th0)[1:]
    target = q0 + np.array([0.02, -0.03, 0.04, -0.05])
    lam = 50.0
    r = _run(ComputedTorque(M, target, bandwidth=lam), th0)
    t, e = r.t[:-1], r.error[:-1]
    e0 = q0 - target
    analytic = e0[None, :] * ((1 + lam * t) * np.exp(-lam * t))[:, None]
    # Zero-order hold at 2 ms (lam T = 0.1) perturbs the continuous solution by a few percent.
    assert np.abs(e - analytic).max() <= 0.05 * np.abs(e0).max()


def test_torso_vertical_output_tracks_the_torso_angle():
    """Tzafestas eq. (59): with q_r2 = theta2 the stance-hip loop keeps theta3 at its reference."""
    th0 = np.array([0.05, 0.05, 0.04, 0.3, -0.2])  # torso leaning 0.04 rad
    R_out = torso_vertical_outputs(M)
    z0 = R_out @ th0
    assert z0[2] == pytest.approx(0.04)  # the stance hip's row now reads theta3
    ref = z0[1:].copy()
    ref[1] = 0.0  # torso vertical
    lam = 50.0
    r = _run(ComputedTorque(M, ref, bandwidth=lam, outputs=R_out), th0)
    t = r.t[:-1]
    torso = r.theta[:-1, 2]
    analytic = 0.04 * (1 + lam * t) * np.exp(-lam * t)
    assert np.abs(torso - analytic).max() <= 0.05 * 0.04
    assert np.allclose(r.error[:-1, 1], torso, atol=1e-12)  # the logged error is theta3 - 0


def test_joint_pd_is_the_local_law():
    """tau_j = -K_P e_j - K_D de_j at the first sample (e = q - q_d, rates zero)."""
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    q0 = M.engine.to_relative(th0)[1:]
    target = q0 + 0.1
    r = _run(JointPD(M, target, kp=[100, 200, 300, 400], kd=10.0), th0, duration=0.01)
    assert np.allclose(r.tau[0], -np.array([100, 200, 300, 400]) * (q0 - target))


def test_outputs_validation():
    with pytest.raises(ValueError, match="invertible"):
        ComputedTorque(M, np.zeros(4), bandwidth=10.0, outputs=np.zeros((5, 5)))
    bad = torso_vertical_outputs(M)
    bad[0] = 0.0
    bad[0, 1] = 1.0
    with pytest.raises(ValueError, match="row 0"):
        ComputedTorque(M, np.zeros(4), bandwidth=10.0, outputs=bad)


def test_blend_removes_the_error_step_at_the_start_of_a_step():
    """With T_b > 0 the first sample sees zero effective error: tau equals CT at e = de = 0."""
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    q0 = M.engine.to_relative(th0)[1:]
    target = q0 + np.array([0.02, -0.03, 0.04, -0.05])
    blended = _run(ComputedTorque(M, target, bandwidth=150.0, blend=0.1), th0, duration=0.3)
    on_target = _run(ComputedTorque(M, q0, bandwidth=150.0), th0, duration=0.01)
    assert np.allclose(blended.tau[0], on_target.tau[0], rtol=1e-12, atol=1e-9)
    assert np.allclose(blended.error[0], q0 - target)  # the log keeps the true error
    # After T_b the correction has vanished (C2): the error then decays at lambda = 150.
    late = blended.t[:-1] > 0.25
    assert np.abs(blended.error[:-1][late]).max() < 1e-3 * np.abs(q0 - target).max()


@pytest.mark.parametrize("name, tsw, rate", [("tzafestas-small", 0.3, 1.3), ("tzafestas-human", 0.35, 1.1)])
def test_posture_gait_walks_fifty_steps_within_the_contact_constraints(name, tsw, rate):
    """CT at lambda = 150, torso vertical (eq. (59)), errors blended out after each impact.

    A posture-and-swing gait (not the paper's references): 50 steps on flat ground with
    mu = 0.66 and contact='stop', so any slip, lift-off, penetration or inadmissible impact
    would end the run; the stride must be constant to 1 %.
    """
    from bipedlab.gaits import posture_gait

    M = models.get(name)
    g = posture_gait(swing_time=tsw, rate=rate)
    ct = ComputedTorque(M, g.reference, bandwidth=150.0, outputs=torso_vertical_outputs(M), blend=0.15)
    r = simulate(M, ct, initial=(g.theta0, g.dtheta0), steps=50, mu=0.66, contact="stop")
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 50
    assert r.all_impacts_admissible()
    strides = np.array([i.step_length for i in r.impacts[5:]])
    assert strides.std() <= 0.01 * strides.mean()
    assert not r.events_of("SCUFF") and not r.events_of("PENETRATION")
