"""Path tracking's torso-heavy climbs and the small biped's low rows (docs/decisions.md D79 (pathheavy))."""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import stair_envelope as SE
from bipedlab.gaits import stair_path as P

LOW = [("tzafestas-small", cm, 362) for cm in (1, 2, 3, 4)]


class _Retimed:
    """A step's path with its timing changed, its geometry kept: q_r(g(s)), g(s) = s + a s^2 (1 - s)^2.

    g(0) = 0, g(1) = 1 and g'(0) = g'(1) = 1: the touchdown posture, the end slopes and Chevallereau et
    al.'s eq. (22) are the path's own; only how s is spent along the step changes.
    """

    def __init__(self, path, a):
        self.path, self.a, self.duration = path, float(a), path.duration

    def _g(self, s):
        x, a = float(s), self.a
        return (x + a * x * x * (1 - x) ** 2, 1 + a * (2 * x * (1 - x) ** 2 - 2 * x * x * (1 - x)),
                a * (2 * (1 - x) ** 2 - 8 * x * (1 - x) + 2 * x * x))  # fmt: skip

    def q(self, s):
        return self.path.q(self._g(s)[0])

    def dq(self, s):
        g, g1, _ = self._g(s)
        return self.path.dq(g) * g1

    def ddq(self, s):
        g, g1, g2 = self._g(s)
        return self.path.ddq(g) * g1**2 + self.path.dq(g) * g2


@pytest.fixture(scope="module")
def small():
    return models.get("tzafestas-small")


def test_the_retimed_path_has_the_same_geometry_and_ends():
    """The test's retiming is what it claims (independent of any walk): same ends, same end slopes, and
    the same curve (q_r(g(s)) lies on q_r at another s), on a path of known cubics."""
    from scipy.interpolate import CubicSpline

    s = np.linspace(0.0, 1.0, 6)
    th = np.stack([np.sin(s + i) for i in range(5)], axis=1)
    p = P.StepPath(CubicSpline(s, th, axis=0), 0.4)
    r = _Retimed(p, 0.7)
    for x in (0.0, 1.0):
        assert np.allclose(r.q(x), p.q(x)) and np.allclose(r.dq(x), p.dq(x))
    assert not np.allclose(r.q(0.4), p.q(0.4))  # the timing did change
    g = 0.4 + 0.7 * 0.16 * 0.36
    assert np.allclose(r.q(0.4), p.q(g))
    h = 1e-6  # the derivatives against central differences
    assert np.allclose(r.dq(0.3), (r.q(0.3 + h) - r.q(0.3 - h)) / (2 * h), atol=1e-6)
    assert np.allclose(r.ddq(0.3), (r.dq(0.3 + h) - r.dq(0.3 - h)) / (2 * h), atol=1e-5)


def test_the_timing_profile_is_no_handle_on_torso_heavy(small):
    """Under path tracking the motion is the geometric path's: the unactuated row fixes s_ddot, so a
    retimed path (same curve, same ends) gives the same walk on the torso-heavy corner at 0.05 m, the
    same impacts and the same first violation (D79: why the timing cannot move its step-1 slip). ~2 s."""
    rise, tread = 0.05, 0.362
    path, plan, _ = P.design_path(small, rise, tread, steps=3)
    plant = SE.corner_plant(small, "torso-heavy")
    bumped = P.SteppedPath([path.step(0)] + [P.Bumped(p, 2, 0.05) for p in path.paths[1:]])
    walks = [P.walk_path(small, rise, tread, plant=plant, path=(pp, plan), steps=3)
             for pp in (path, P.SteppedPath([_Retimed(p, 0.5) for p in path.paths]), bumped)]  # fmt: skip
    t = [np.array([i.time for i in w.impacts]) for w in walks]
    assert len(t[0]) == len(t[1]) >= 2
    assert np.allclose(t[0], t[1], atol=1e-6)
    # the feedback acts on e at another s, so the two differ by the law's tracking error's second order
    # (8e-6 rad measured); a geometric handle of the size D54 tried (a 0.05 rad torso bump) moves the
    # motion by orders of magnitude more
    n = min(len(w.t) for w in walks)
    retimed = np.max(np.abs(walks[0].theta[:n] - walks[1].theta[:n]))
    bump = np.max(np.abs(walks[0].theta[:n] - walks[2].theta[:n]))
    assert retimed < 1e-2 * bump, (retimed, bump)
    bad = [SE.first_violation(w) for w in walks]
    assert bad[0] is not None and bad[0][:2] == bad[1][:2]


@pytest.mark.slow
@pytest.mark.parametrize("key", LOW)
def test_low_climbs_under_path_tracking_both_ways(small, key):
    """The low rows' REGION_45_PATH (D79) both ways, 20 stairs: the exact model under computed torque and
    every listed corner under the sliding feedback climb one stair a step without a contact event;
    every corner not listed does not."""
    rise, tread = key[1] / 100.0, key[2] / 1000.0
    path, plan, _ = P.design_path(small, rise, tread)

    def clean(r):
        return (SE.first_violation(r) is None and r.n_steps >= 20
                and all(abs(i.step_height - rise) < 1e-6 for i in r.impacts))  # fmt: skip

    assert clean(P.walk_path(small, rise, tread, law="computed-torque", path=(path, plan)))
    for c in SE.CORNERS:
        r = P.walk_path(small, rise, tread, plant=SE.corner_plant(small, c), path=(path, plan))
        assert clean(r) == (c in SE.REGION_45_PATH[key]), c
