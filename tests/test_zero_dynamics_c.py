"""The walking cycle's zero dynamics in C (``bl_stance_fall``, ``_csrc/zero_dynamics.c``; D61)
against the Python RK4 of ``gaits.tzafestas._stance_fall`` that it replaces on the C core: the
same touchdown, the same refusals, the same walking cycle."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import _ccore, models
from bipedlab.control.computed_torque import torso_vertical_outputs
from bipedlab.gaits import tzafestas as T

pytestmark = pytest.mark.skipif(not _ccore.use_c(), reason="the compiled core is not built")

MODEL = models.get("tzafestas-small")


@pytest.fixture(scope="module")
def steady():
    """The default gait's steady step at its cycle: (table, R, x_plus, dx_plus, x_td, t_hold, T)."""
    T._cycle_found.cache_clear()
    c = T.walking_cycle(MODEL)
    R = torso_vertical_outputs(MODEL)
    plan = T.walking_gait(MODEL)
    table = plan.reference.tables[1]
    x_plus, dx_plus = float((R @ c.theta_plus)[0]), float((R @ c.dtheta_plus)[0])
    return table, R, x_plus, dx_plus, float((R @ c.theta_minus)[0]), 0.75 * 0.4, c


def _both(*args, **kw):
    """(outcome, value) of the Python loop and of the C one: the touchdown (t, dx), or the error."""
    out = []
    for in_c in (False, True):
        try:
            out.append(("ok", T._stance_fall(MODEL, *args, in_c=in_c, **kw)))
        except ValueError as exc:
            out.append(("error", str(exc)))
    return out


def test_the_touchdown_agrees_with_the_python_loop_to_rounding(steady):
    table, R, x0, dx0, x_td, t_hold, cycle = steady
    (kp, (tp, dxp)), (kc, (tc, dxc)) = _both(table, R, x0, dx0, x_td, t_hold, 4.0, strict=True)
    assert kp == kc == "ok"
    assert tc == pytest.approx(tp, rel=1e-12, abs=1e-13) and dxc == pytest.approx(dxp, rel=1e-12)
    # and it is the cycle: the step's end rate is the fixed point, its time the cycle's step time
    assert dxc == pytest.approx(cycle.omega, rel=1e-10) and tc == pytest.approx(cycle.step_time, rel=1e-10)
    # another start (off the cycle, faster): still the same numbers, and a different touchdown
    (_, (tp2, dxp2)), (_, (tc2, dxc2)) = _both(table, R, x0, 1.1 * dx0, x_td, t_hold, 4.0, strict=False)
    assert tc2 == pytest.approx(tp2, rel=1e-12) and dxc2 == pytest.approx(dxp2, rel=1e-12)
    assert abs(tc2 - tc) > 1e-3


def test_the_refusals_are_the_python_loops(steady):
    table, R, x0, dx0, x_td, t_hold, _ = steady
    # too slow a start: the stance leg stops after the hold (the same angle, printed alike)
    stop = _both(table, R, x0, 0.2 * dx0, x_td, t_hold, 4.0, strict=False)
    assert stop[0] == stop[1] and stop[0][0] == "error" and "stops" in stop[0][1]
    # a floor above the swing foot's path, strict: the foot is "low" at the same instant
    low = _both(table, R, x0, dx0, x_td, t_hold, 4.0, strict=True, floor=0.5)
    assert low[0] == low[1] and "swing foot reaches the ground" in low[0][1]
    # the same floor not strict: no refusal, the touchdown as without it
    (_, a), (_, b) = _both(table, R, x0, dx0, x_td, t_hold, 4.0, strict=False, floor=0.5)
    assert b == pytest.approx(a, rel=1e-12)
    # too short a horizon: no touchdown
    short = _both(table, R, x0, dx0, x_td, t_hold, 0.1, strict=False)
    assert short[0] == short[1] == ("error", "no touchdown within 0.1 s")


def test_the_default_gait_is_the_same_on_either_loop(monkeypatch):
    """The plan the walk runs (cycle, start rate) from the C loop and from the Python one."""
    plans = []
    for in_c in (False, True):
        real = T._stance_fall
        monkeypatch.setattr(T, "_stance_fall", lambda *a, _c=in_c, _f=real, **k: _f(*a, **{"in_c": _c, **k}))
        T._cycle_found.cache_clear()
        plans.append((T.walking_cycle(MODEL), T.walking_gait(MODEL)))
        monkeypatch.undo()
    T._cycle_found.cache_clear()
    (cp, gp), (cc, gc) = plans
    assert cc.omega == pytest.approx(cp.omega, rel=1e-13)
    assert cc.step_time == pytest.approx(cp.step_time, rel=1e-12)
    np.testing.assert_allclose(gc.dtheta0, gp.dtheta0, rtol=1e-12)
    np.testing.assert_allclose(cc.dtheta_plus, cp.dtheta_plus, rtol=1e-12)
