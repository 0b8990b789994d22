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
