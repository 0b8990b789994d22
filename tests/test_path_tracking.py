"""Path tracking on the Tzafestas 5-link bipeds (Chevallereau et al. 2004 §III.B; docs/decisions.md D54)."""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.control.path_tracking import PathTracking, unactuated_row
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from bipedlab.gaits import stair_path as P
from bipedlab.sim import simulate
from bipedlab.terrain import Staircase

TREAD = 0.362


class _Poly:
    """A hand-made path: theta_r(s) = a + b s + c s^2 per angle."""

    def __init__(self, a, b, c):
        self.a, self.b, self.c = (np.asarray(x, float) for x in (a, b, c))

    def q(self, s):
        return self.a + self.b * s + self.c * s * s

    def dq(self, s):
        return self.b + 2.0 * self.c * s

    def ddq(self, s):
        return 2.0 * self.c


def _hand_path():
    a = np.array([0.1, 0.12, 0.3, -0.2, -0.35])
    b = np.array([0.5, 0.45, 0.05, 0.9, 0.7])
    c = np.array([0.05, -0.1, 0.02, -0.3, 0.4])
    return P.SteppedPath([_Poly(a, b, c)])


@pytest.fixture(scope="module")
def small():
    return models.get("tzafestas-small")


@pytest.fixture(scope="module")
def nominal(small):
    return P.nominal_path(small, 0.10, TREAD, steps=8)


def test_unactuated_row_is_the_left_null_space_of_the_input_matrix(small):
    B = small.engine.input_matrix
    w = unactuated_row(B)
    assert w[0] == 1.0 and np.max(np.abs(w @ B)) < 1e-12
    with pytest.raises(ValueError, match="one unactuated direction"):
        unactuated_row(np.eye(5))


def test_on_the_path_the_feedback_is_zero_and_the_unactuated_row_holds(small):
    """On theta = theta_r(s), theta_dot = theta_r'(s) s_dot, every law's feedback is zero, and the torques
    of (30), applied to the model, give theta_ddot = theta_r' s_ddot + theta_r'' s_dot^2 (the engine's own
    forward dynamics, an independent computation): the unactuated row holds with the law's s_ddot."""
    path = _hand_path()
    s, sdot = 0.4, 2.3
    p = path.step(0)
    th, dth = p.q(s), p.dq(s) * sdot
    for law in ("computed-torque", "sliding-mode", "finite-time"):
        c = PathTracking(small, path, law=law)
        assert np.all(c.feedback(np.zeros(5), np.zeros(5)) == 0.0)
        tau, sddot, (qr, dqr, e) = c.solve(th, dth, 0, s, sdot)
        assert np.max(np.abs(e)) == 0.0
        dd = small.engine.forward_dynamics(th, dth, tau, 0)
        want = p.dq(s) * sddot + p.ddq(s) * sdot**2
        assert np.max(np.abs(dd - want)) < 1e-9
    # off the path, the feedback is not zero and the row still holds for the commanded accelerations
    c = PathTracking(small, path, law="computed-torque")
    tau, sddot, (_, _, e) = c.solve(th + 0.01, dth, 0, s, sdot)
    D, h = small.engine.mass_matrix(th + 0.01, 0), small.engine.bias(th + 0.01, dth, 0)
    dd = small.engine.forward_dynamics(th + 0.01, dth, tau, 0)
    assert abs(unactuated_row(small.engine.input_matrix) @ (D @ dd + h)) < 1e-8
    assert np.allclose(e, -0.01)


def test_the_sliding_feedback_is_computed_torque_inside_the_layer_and_saturates_outside(small):
    c = PathTracking(small, _hand_path(), law="sliding-mode", lam=150.0, phi=1.0)
    e, de = np.full(5, 1e-4), np.full(5, -2e-3)
    sigma = de + 150.0 * e  # 0.013, inside the layer
    assert np.allclose(c.feedback(e, de), 300.0 * de + 150.0**2 * e)
    assert np.allclose(c.feedback(e, de), 150.0 * de + 150.0 * sigma)
    big = np.full(5, 0.1)  # sigma = 15 > phi: k sat = k
    assert np.allclose(c.feedback(big, np.zeros(5)), 150.0)
    with pytest.raises(ValueError, match="law must be one of"):
        PathTracking(small, _hand_path(), law="pd")
    with pytest.raises(ValueError, match="phi"):
        PathTracking(small, _hand_path(), phi=0.0)


def test_the_nominal_path_keeps_eq_22_at_every_impact_on_the_nominal_model(small, nominal):
    """The post-impact rates of q_r^k(1) moving along q_r^k'(1) lie along q_r^{k+1}'(0) (the same impact
    map made the nominal walk), and s_dot after over before is T_k / T_{k+1}; on the torso-heavy corner's
    impact map they do not."""
    path, _, r = nominal
    cont = P.impact_continuity(small, path)
    assert np.max(cont[:, 0]) < 1e-9
    T = [p.duration for p in path.paths]
    assert cont[:, 1] == pytest.approx(np.array(T[:-1]) / np.array(T[1:]), rel=1e-9)
    off = P.impact_continuity(SE.corner_plant(small, "torso-heavy"), path)
    assert np.min(off[:, 0]) > 1e-3
    # the path ends at the nominal touchdown posture, starts at the nominal post-impact one
    for k, imp in enumerate(r.impacts[: len(path) - 1]):
        assert np.allclose(path.step(k).q(1.0), imp.theta, atol=1e-12)


def _walk(small, plant, path, plan, steps, law="sliding-mode"):
    c = PathTracking(small, path, law=law)
    terrain = Staircase(rises=(0.10,) * (steps + 2), tread=TREAD, start=0.2)
    return simulate(plant, c, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=steps, mu=SD.MU,
                    contact="record")  # fmt: skip


def test_the_heavy_corner_climbs_and_the_torso_heavy_one_speeds_up_along_the_path(small, nominal):
    """10 cm, 6 stairs under the sliding-mode feedback at Table III's 45 %: the heavy corner climbs cleanly
    with the nominal strides; on the torso-heavy corner the touchdowns land where the path puts them (the
    stride within 1 mm of the nominal) but the steps speed up (the geometric path leaves the speed to the
    unactuated row) and the foot slips in step 1 (D54)."""
    path, plan, r = nominal
    heavy = _walk(small, SE.corner_plant(small, "heavy"), path, plan, 6)
    assert SD.clean(heavy, 0.10) and heavy.n_steps == 6
    strides = [i.step_length for i in r.impacts[:6]]
    assert [i.step_length for i in heavy.impacts] == pytest.approx(strides, abs=2e-3)
    th = _walk(small, SE.corner_plant(small, "torso-heavy"), path, plan, 6)
    assert SE.first_violation(th)[:2] == ("SLIP", 1)
    assert th.impacts[0].step_length == pytest.approx(strides[0], abs=1e-3)
    assert th.impacts[1].step_duration < 0.9 * r.impacts[1].step_duration
