"""The lane loop's screen (``_lanes_loop._screen``) against the monitors' tests written in numpy.

The screen decides, for each lane, whether a sample's recorded substeps can skip the scalar
replay of the monitors; a lane it passes is never replayed, so its verdicts must be exactly
those of the monitors' tests with the screen's margin. Here random records (with NaN states,
failed factorisations, lifted feet, deep points, slips, touchdowns and scuffs mixed in) are
screened by the compiled code, with the model sizes and watched-point counts as constants as
the lane loop compiles it, and by an independent numpy evaluation of the same tests.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from bipedlab.dynamics import lanes as LN
from bipedlab.sim import _lanes_loop as LL

L = LN.LANES
STEPS = 4
# The numba lane loop's screen, compiled here: with -n, on the numba group's worker (D51).
pytestmark = pytest.mark.numba


@njit(cache=False)
def _screen_5(M, Rx, Ra, Rs, Rc, Rok, steps, nw, bad):
    LL._screen(M, Rx, Ra, Rs, Rc, Rok, steps, 5, nw, bad)  # n = 5 a constant, as in drive_group


@njit(cache=False)
def _screen_3(M, Rx, Ra, Rs, Rc, Rok, steps, nw, bad):
    LL._screen(M, Rx, Ra, Rs, Rc, Rok, steps, 3, nw, bad)


def _case(rng, n, nw):
    """A random record and screen buffer, and the raw parameters they were made from."""
    m = 2 * n
    prm = {
        "sx": rng.choice([-1.0, 1.0], (n, L)) * rng.uniform(0.2, 1.0, (n, L)),
        "sy": rng.choice([-1.0, 1.0], (n, L)) * rng.uniform(0.2, 1.0, (n, L)),
        "mu": rng.uniform(0.5, 5.0, (n, L)),
        "foot": rng.uniform(-0.6, 0.6, (n, L)),
        "hip": rng.uniform(-0.6, 0.6, (n, L)),
        "W": rng.uniform(-0.6, 0.6, (max(nw, 1), n, L)),
        # Most lanes clearly routine, a few of each failure: the foot lifts off (mg small),
        # the robot is below the terrain (hgt high), the hip too low.
        "mg": np.where(rng.random(L) < 0.1, rng.uniform(-20.0, 20.0, L), rng.uniform(100.0, 400.0, L)),
        "fy": rng.uniform(-0.05, 0.05, L),
        "hgt": np.where(rng.random(L) < 0.15, rng.uniform(-0.5, 0.5, L), rng.uniform(-3.0, -2.5, L)),
        "friction": np.where(rng.random(L) < 0.2, -1.0, rng.uniform(0.3, 1.5, L)),
        "hipmin": np.where(rng.random(L) < 0.1, rng.uniform(0.0, 3.0, L), rng.uniform(-6.0, -4.0, L)),
        "armd": rng.uniform(-2.0, 2.0, L),
        "dir": rng.choice([-1.0, 1.0], L),
        "armed": (rng.random(L) < 0.5).astype(float),
        "guard": (rng.random(L) < 0.8).astype(float),
    }
    theta = rng.uniform(-1.2, 1.2, (STEPS + 1, n, L))
    Rs = np.sin(theta)
    Rc = np.cos(theta)
    Rx = rng.uniform(-1.0, 1.0, (STEPS + 1, m, L))
    Ra = rng.uniform(-5.0, 5.0, (STEPS, n, L))
    Rok = np.where(rng.random((STEPS, L)) < 0.02, 0.0, 1.0)
    bad_state = rng.random((STEPS + 1, m, L)) < 0.002
    Rx[bad_state] = rng.choice([np.nan, np.inf, -np.inf], bad_state.sum())
    M = np.zeros((LL.screen_rows(n), L))
    M[0:n] = prm["mu"] * prm["sx"]
    M[n : 2 * n] = prm["mu"] * prm["sy"]
    M[2 * n : 3 * n] = prm["foot"] * prm["sx"]
    M[3 * n : 4 * n] = prm["foot"] * prm["sy"]
    M[4 * n : 5 * n] = prm["hip"] * prm["sy"]
    for p in range(nw):
        M[5 * n + p * n : 5 * n + (p + 1) * n] = prm["W"][p] * prm["sy"]
    o = (5 + LL.NW_MAX) * n
    for slot, key in (
        (LL.S_MG, "mg"), (LL.S_FY, "fy"), (LL.S_HGT, "hgt"), (LL.S_MU, "friction"), (LL.S_HIPMIN, "hipmin"),
        (LL.S_ARMD, "armd"), (LL.S_DIR, "dir"), (LL.S_ARMED, "armed"), (LL.S_GUARD, "guard"),
    ):  # fmt: skip
        M[o + slot] = prm[key]
    M[o + LL.S_APPLIES] = 1.0
    flat = [a.reshape(-1).copy() for a in (M, Rx, Ra, Rs, Rc, Rok)]
    return prm, (theta, Rs, Rc, Rx, Ra, Rok), flat


def _min(a, b):
    """Python's (and numba's) min(a, b): a unless b < a (a NaN b is passed over)."""
    return np.where(b < a, b, a)


def _reference(prm, rec, n, nw):
    """Bad substeps per lane: the monitors' tests (``_core._monitor_contact_on``,
    ``_monitor_state``, the touchdown guard) with the margin SLACK, in numpy over the lanes."""
    _, Rs, Rc, Rx, Ra, Rok = rec
    S = LL.SLACK
    bad = np.zeros(L)
    for j in range(STEPS):
        rx = np.zeros(L)
        ry = np.zeros(L)
        p0 = np.zeros(L)
        p1 = np.zeros(L)
        hy = np.zeros(L)
        for k in range(n):
            d = Rx[j, n + k]
            a = Ra[j, k]
            rx += prm["mu"][k] * prm["sx"][k] * (Rc[j, k] * a - Rs[j, k] * (d * d))
            ry += prm["mu"][k] * prm["sy"][k] * (-Rs[j, k] * a - Rc[j, k] * (d * d))
            p0 += prm["foot"][k] * prm["sx"][k] * Rs[j + 1, k]
            p1 += prm["foot"][k] * prm["sy"][k] * Rc[j + 1, k]
            hy += prm["hip"][k] * prm["sy"][k] * Rc[j + 1, k]
        deep = np.full(L, np.inf)
        for p in range(nw):
            py = np.zeros(L)
            for k in range(n):
                py += prm["W"][p, k] * prm["sy"][k] * Rc[j + 1, k]
            deep = _min(deep, prm["fy"] + py - prm["hgt"])
        r1 = ry + prm["mg"]
        f = prm["friction"]
        cone = _min(rx + f * r1, -rx + f * r1)
        g = prm["fy"] + p1 - prm["hgt"]
        hip = prm["fy"] + hy - prm["hgt"]
        armed = prm["armed"] > 0.0
        away = p0 * prm["dir"] < prm["armd"] - S
        foot = np.where(armed, g > S, away & (g > -1e-9 + S)) | (prm["guard"] == 0.0)
        finite = np.isfinite(Rx[j + 1]).all(axis=0)
        ok = (Rok[j] == 1.0) & finite & (r1 > S) & ((f < 0.0) | (cone > S))
        ok &= (deep > -1e-9 + S) & (hip > prm["hipmin"] + S) & foot
        bad += ~ok
    return bad


@pytest.mark.parametrize("n, nw", [(5, 4), (5, 2), (5, 3), (5, 0), (3, 2)])
def test_screen_verdicts_equal_the_monitors_tests(n, nw):
    rng = np.random.default_rng(1000 * n + nw)
    screen = _screen_5 if n == 5 else _screen_3
    passed = failed = 0
    for _ in range(200):
        prm, rec, (M, Rx, Ra, Rs, Rc, Rok) = _case(rng, n, nw)
        bad = np.full(L, -1.0)
        screen(M, Rx, Ra, Rs, Rc, Rok, STEPS, nw, bad)
        with np.errstate(invalid="ignore"):
            np.testing.assert_array_equal(bad, _reference(prm, rec, n, nw))
        passed += int((bad == 0).sum())
        failed += int((bad > 0).sum())
    # The random cases exercise both verdicts (a test of one outcome only would prove little).
    assert passed > 50 and failed > 50
