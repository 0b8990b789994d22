"""Path tracking on the Tzafestas 5-link bipeds (Chevallereau et al. 2004 §III.B; docs/decisions.md D54)."""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.control.path_tracking import PathTracking, unactuated_row
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from bipedlab.gaits import stair_path as P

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


def test_the_bump_and_the_path_pieces_against_finite_differences(small, nominal):
    """Bumped: zero with its slope at both ends, the amount at s = 1/2, and dq, ddq the derivatives of q
    (central differences, an independent computation); likewise the spline path itself."""
    path, _, _ = nominal
    base = path.step(3).path  # a steady step's path under its torso bump
    b = P.Bumped(base, 2, 0.1)
    for s in (0.0, 1.0):
        assert np.array_equal(b.q(s), base.q(s)) and np.array_equal(b.dq(s), base.dq(s))
    assert b.q(0.5)[2] - base.q(0.5)[2] == pytest.approx(0.1, abs=1e-15)
    h = 1e-5
    for p in (b, path.step(0), path.step(5)):
        for s in (0.13, 0.47, 0.77):  # off the knots (k / 8, k / 3): the cubic's third derivative jumps there
            assert np.allclose((p.q(s + h) - p.q(s - h)) / (2 * h), p.dq(s), atol=1e-7)
            assert np.allclose((p.dq(s + h) - p.dq(s - h)) / (2 * h), p.ddq(s), atol=1e-5)


def test_the_10_cm_climb_walks_both_torso_corners_under_the_sliding_feedback(small, nominal):
    """10 cm, 6 stairs, Table III's 45 %: on the torso-heavy and torso-light corners (which no timed
    reference walks, D49) the path law with the nominal model climbs cleanly, every touchdown where the
    path puts it (strides within 1 mm of the nominal walk's) while the step times differ (the speed is
    the unactuated row's); without the torso bump the torso-heavy corner slips in step 1 (D54)."""
    path, plan, r = nominal
    strides = [i.step_length for i in r.impacts[:6]]
    for pattern, faster in (("torso-heavy", True), ("torso-light", False)):
        w = P.walk_path(small, 0.10, TREAD, plant=SE.corner_plant(small, pattern), path=(path, plan), steps=6)
        assert SD.clean(w, 0.10) and w.n_steps == 6, SE.first_violation(w)
        assert [i.step_length for i in w.impacts] == pytest.approx(strides, abs=1e-3)
        assert (w.impacts[3].step_duration < 0.9 * r.impacts[3].step_duration) == faster
        assert (w.impacts[3].step_duration > 1.1 * r.impacts[3].step_duration) == (not faster)
    flat, plan0, _ = P.nominal_path(small, 0.10, TREAD, steps=8, torso_bump=0.0)
    plant = SE.corner_plant(small, "torso-heavy")
    th = P.walk_path(small, 0.10, TREAD, plant=plant, path=(flat, plan0), steps=6)
    assert SE.first_violation(th)[:2] == ("SLIP", 1)


def test_the_redirected_first_touchdown_is_admissible_on_every_corner_and_keeps_eq_22(small):
    """11 cm: held on its path, the first touchdown pushes the torso-light corner's trailing foot down
    (eq. (20)'s third margin negative: no law holding the path can land it); redirected (the swing leg's
    rates at touchdown only), the trailing foot lifts off at >= 1 mm/s per unit s_dot on the exact model
    and every corner, the cone margins keep half their values, and eq. (22) still holds on the nominal."""
    path, _, _ = P.nominal_path(small, 0.11, TREAD, steps=4)
    plants = {"exact": small, **{c: SE.corner_plant(small, c) for c in SE.CORNERS}}
    before = {n: P.touchdown_margins(p, path) for n, p in plants.items()}
    assert before["torso-light"][2] < 0.0 < before["exact"][2]
    red, a = P.redirect_touchdown(small, path, plants, 0.001)
    assert np.all(a[:3] == 0.0) and np.any(a[3:] != 0.0)
    for n, p in plants.items():
        after = P.touchdown_margins(p, red)
        assert after[2] >= 0.001 - 1e-9
        assert np.all(after[:2] >= 0.5 * before[n][:2] - 1e-9)
    assert np.array_equal(red.step(0).q(1.0), path.step(0).q(1.0))
    assert np.allclose(red.step(0).dq(1.0) - path.step(0).dq(1.0), a, atol=1e-12)
    assert np.max(P.impact_continuity(small, red)[:, 0]) < 1e-9
    with pytest.raises(ValueError, match="no touchdown rates"):
        P.redirect_touchdown(small, path, plants, 10.0)


def test_the_scenario_registers_path_tracking_for_the_tzafestas_bipeds():
    """``bipedlab walk --controller path-tracking`` on 10 cm stairs at 45 % torso-light (4 stairs): clean;
    the law is chosen by controller_options, a wrong one is refused naming it, RABBIT is refused."""
    from bipedlab.scenario import Scenario

    kw = dict(model="tzafestas-small", controller="path-tracking", terrain="stairs", stair_height=0.1,
              steps=4, uncertainty=0.45, pattern="torso-light")  # fmt: skip
    r = Scenario(**kw).run(contact="record")
    assert r.n_steps == 4 and SE.first_violation(r) is None and r.all_impacts_admissible
    assert r.settings["controller"] == "PathTracking"
    with pytest.raises(ValueError, match="law must be one of"):
        Scenario(**kw, controller_options={"law": "pd"}).run()
    with pytest.raises(ValueError, match="path-tracking"):
        Scenario(model="rabbit", controller="path-tracking")


def _assert_clean(r, rise, steps=20):
    """On the simulated trajectory: every touchdown one stair of ``rise``, every impact admissible (the
    impulse upward and in the cone, the trailing foot lifting off: Chevallereau et al. 2004, eq. (20)),
    recomputed from the impulse; the reaction upward and in the cone at every sample; no event."""
    assert r.status.success and r.n_steps == steps, r.status
    assert [i.step_height for i in r.impacts] == pytest.approx([rise] * steps, abs=1e-9)
    for i in r.impacts:
        ix, iy = i.impulse
        assert iy > 0.0 and abs(ix) < SD.MU * iy and i.trailing_foot_velocity[1] > 0.0
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < SD.MU * fn[ok])
    for kind in ("slip", "liftoff", "scuff", "penetration", "trip", "inadmissible_impact"):
        assert not r.events_of(kind), kind


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(SE.REGION_45_PATH))
def test_region_45_path_both_ways(key):
    """REGION_45_PATH rechecked both ways (20 stairs): the exact model under the computed-torque feedback
    and every listed corner under the sliding feedback walk cleanly; every corner not listed does not."""
    model, rise, tread = models.get(key[0]), key[1] / 100.0, key[2] / 1000.0
    path, plan, _ = P.design_path(model, rise, tread)
    _assert_clean(P.walk_path(model, rise, tread, law="computed-torque", path=(path, plan)), rise)
    for c in SE.CORNERS:
        r = P.walk_path(model, rise, tread, plant=SE.corner_plant(model, c), path=(path, plan))
        if c in SE.REGION_45_PATH[key]:
            _assert_clean(r, rise)
        else:
            assert SE.first_violation(r) is not None or r.n_steps < 20, c
