"""The energy balance of Yang's exchange (studies/yang_exchange.py).

Carnot's theorem is an independent check of the engine's impact map (it uses energy, where
the map is built from momentum balances); the rest pins down the claim the reproduction
document rests on: the desired gait (23)-(24) must gain kinetic energy through every exchange,
which no inelastic impact can give, on every geometry of the family.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import yang as gait
from bipedlab.studies import yang_exchange as yx

NAMES = ("yang-kneeless", "tzafestas-small", "tzafestas-human", "rabbit")


@pytest.mark.parametrize("name", NAMES)
def test_carnot_identity_for_the_impact_map(name):
    """KE- - KE+ = 1/2 dv^T D_a dv to rounding, at random pre-impact states."""
    model = models.get(name)
    rng = np.random.default_rng(3)
    n = model.n_links
    for _ in range(50):
        th = rng.uniform(-0.8, 0.8, n)
        dth = rng.uniform(-3.0, 3.0, n)
        before = model.engine.kinetic_energy(th, dth)
        assert abs(yx.carnot_residual(model, th, dth)) <= 1e-11 * (before + 1.0)


def test_carnot_identity_can_fail():
    """Post-impact rates off by 1 % (not the inelastic impact) leave a residual well above rounding."""
    model = models.get("yang-kneeless")
    q, dq, _ = gait.desired(gait.PERIOD)
    r = model.impact(q, dq)
    Da = model.engine.flight_mass_matrix(q)
    v = np.concatenate([1.01 * r.dtheta, r.stance_foot_velocity])
    dv = v - np.concatenate([dq, np.zeros(2)])
    residual = model.engine.kinetic_energy(q, dq) - 0.5 * v @ Da @ v - 0.5 * dv @ Da @ dv
    assert abs(residual) > 1e-3 * model.engine.kinetic_energy(q, dq)


def test_desired_gait_needs_energy_the_impact_cannot_give():
    """Our model: +11.5 % kinetic energy asked for, 33 % lost by the impact (numbers derived here)."""
    model = models.get("yang-kneeless")
    e = yx.exchange_energy(model)
    q, dq, _ = gait.desired(gait.PERIOD)
    q0, dq0, _ = gait.desired(0.0)
    # The rates rise through the exchange: old swing 1.026 -> new stance 1.323, old stance
    # 1.248 -> new swing 1.333 rad/s (eq. (23) at T- and 0+), the trunk at rest both sides.
    assert dq0[0] > dq[2] > 0 and dq0[2] > dq[0] > 0 and dq[1] == dq0[1] == 0
    assert e.required_gain > 1.05
    assert e.impact_after < e.before
    assert abs(e.before - e.impact_after - e.carnot_loss) <= 1e-12 * e.before
    # The impact's rates differ from the desired ones by about 1 rad/s (the kick).
    assert np.abs(e.rates_after - dq0).max() > 0.5


def test_every_geometry_of_the_family_needs_an_energy_gain():
    sweep = yx.energy_sweep(60, seed=5)
    assert sweep["count"] == 60
    assert sweep["gain_min"] > 1.0
    assert sweep["impact_ratio_max"] < 1.0
    assert sweep["carnot_max"] < 1e-12


def test_geometry_family_is_seeded_and_validated():
    a = yx.geometry_family(3, seed=2)
    b = yx.geometry_family(3, seed=2)
    assert [f for f, _ in a] == [f for f, _ in b]
    for f, m in a:
        lo, hi = yx.RANGES["mass"]
        assert lo <= f["mass"]["leg"] <= hi
        assert m.legs[0][0].mass == m.legs[1][0].mass  # both legs alike
    with pytest.raises(ValueError, match="count must be a positive integer"):
        yx.geometry_family(0)


def test_floor_is_below_frozen_on_our_geometry():
    """Two cycles: exact inverse dynamics beats the frozen m2 -25 % estimates, both walk."""
    rows = yx.floor_sweep([({}, models.get("yang-kneeless"))], cycles=2, last=1)
    (r,) = rows
    assert r["status"] == "COMPLETED_STEPS/COMPLETED_STEPS"
    assert 0.0 < r["floor"] < r["frozen"]
    assert r["ratio"] == pytest.approx(r["floor"] / r["frozen"])


# -- issue 20 item 6: the ten cases under the continuous and reset exchanges -------------------
def test_exchange_cases_study_quick(quick_study):
    """The CI form (1 cycle, two cases): every row written; under ``reset`` the exchange torques
    are in the human range the paper shows (measured 38-65 N m against ~400 N m at the rigid
    impact, docs/reproductions/yang.md)."""

    res, _ = quick_study("yang-exchange-cases")
    rows = {r.quantity: r for r in res.rows}
    assert len(rows) == len(res.rows) and len(rows) >= 20
    torque = rows["[reset] m2-25: peak |tau| in the 0.05 s after each exchange (median); whole cycles: "
                  "frozen; dead zone; no dead zone"].ours
    peaks = [float(x) for part in torque.split("; ") for x in part.split(", ")]
    assert max(peaks) < 150.0
    rms = [float(x) for x in rows["[reset] m2-25: RMS e (all) frozen; dead zone 0.2 s; no dead zone; floor"]
           .ours.split(", ")]  # fmt: skip
    assert rms[3] < rms[2] < rms[0]  # floor < adaptive (no dead zone) < frozen


def test_estimate_behaviour_counts_switching_estimates():
    from types import SimpleNamespace

    from bipedlab.studies.yang_cases import estimate_behaviour

    t = np.arange(0, 12.8, 0.01)
    p = np.ones((t.size, 20))
    p[:, 0] = np.where(np.sin(t) > 0, 1.5, 0.5)  # bound to bound
    p[:, 1] = 1.0 + 0.2 * np.sin(t)  # wanders, not settled
    p[-1, 2] = 1.5  # ends on a bound
    w = SimpleNamespace(t=t, internal=p)
    ctrl = SimpleNamespace(_bounds=([np.full(10, 0.5)] * 2, [np.full(10, 1.5)] * 2))
    b = estimate_behaviour(w, ctrl, cycles=10)
    assert b["switching"] == 1 and b["at_bound"] == 2 and b["settled"] == 17


@pytest.mark.slow
def test_exchange_cases_study_full(tmp_path):
    """The 100-cycle form: the facts docs/reproductions/yang.md states (its table is this run:
    2619 s on the shared 2-core machine, 2026-12-23)."""
    from bipedlab.studies import base
    from bipedlab.studies.yang import CASES

    res = base.run("yang-exchange-cases", quick=False, out=tmp_path)
    rows = {r.quantity: r for r in res.rows}
    for key, *_ in CASES:
        red = rows[f"[reset] {key}: reduction frozen / adaptive, dead zone 0.2 s; no dead zone"].ours
        assert float(red.split(", ")[1]) > 1.0  # without the dead zone adaptation helps under reset
        tq = rows[f"[reset] {key}: peak |tau| in the 0.05 s after each exchange (median); whole cycles: "
                  "frozen; dead zone; no dead zone"].ours
        assert max(float(x) for part in tq.split("; ") for x in part.split(", ")) < 150.0
        tq = rows[f"[continuous] {key}: peak |tau| in the 0.05 s after each exchange (median); whole "
                  "cycles: frozen; dead zone; no dead zone"].ours
        assert min(float(x) for part in tq.split("; ") for x in part.split(", ")) > 100.0
