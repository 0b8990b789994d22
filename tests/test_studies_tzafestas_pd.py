"""Tzafestas §5's PD claim (issue 20 item 3): the inertia-scaled PD at 2 ms and the literal
lambda^2 gains at 20 us, from 10 % to 200 % uncertainty on the Monte Carlo study's plants."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models, studies
from bipedlab.control import JointPD
from bipedlab.control.pd import inertia_scaled_gains


def test_inertia_gains_option_is_the_inertia_scaled_gains():
    m = models.get("tzafestas-small")
    ctrl = JointPD(m, np.zeros(4), bandwidth=150.0, gains="inertia")
    kp, kd = inertia_scaled_gains(m, 150.0)
    np.testing.assert_allclose(ctrl.kp, kp)
    np.testing.assert_allclose(ctrl.kd, kd)
    # the literal reading is unchanged
    assert JointPD(m, np.zeros(4), bandwidth=150.0).kp.tolist() == [22500.0] * 4
    with pytest.raises(ValueError, match="gains"):
        JointPD(m, np.zeros(4), bandwidth=150.0, gains="scaled")
    with pytest.raises(ValueError, match="needs bandwidth"):
        JointPD(m, np.zeros(4), kp=1.0, kd=1.0, gains="inertia")


def _rows(res):
    return {r.quantity: r for r in res.rows}


def test_pd_uncertainty_quick(quick_study):
    res, _ = quick_study("tzafestas-pd-uncertainty")
    rows = _rows(res)
    # measured: the inertia-scaled PD, stable at 2 ms but without gravity compensation, loses the
    # gait in the first step on every plant (0.1-0.26 rad of error), at every level
    assert rows["PD inertia-scaled, 2 ms: fall rate at or below 80 % (mean over levels)"].ours == 1.0
    # measured: the literal gains at 20 us walk every plant at 10 % and fail more often at 200 %
    lit = "PD literal lambda^2, 20 us: e = {}, fall rate; mean error of completed walks"
    assert rows[lit.format("0.1")].ours.startswith("0;")
    assert float(rows[lit.format("2")].ours.split(";")[0]) > 0


@pytest.mark.slow
def test_pd_uncertainty_full(tmp_path):
    res = studies.run("tzafestas-pd-uncertainty", quick=False, out=tmp_path)
    rows = _rows(res)
    scaled = "PD inertia-scaled, 2 ms: fall rate {} 80 % (mean over levels)"
    assert rows[scaled.format("at or below")].ours == 1.0 and rows[scaled.format("above")].ours == 1.0
    lit = "PD literal lambda^2, 20 us: fall rate {} 80 % (mean over levels)"
    # measured in the full run (docs/reproductions/tzafestas.md): falls grow with the uncertainty
    assert rows[lit.format("at or below")].ours < rows[lit.format("above")].ours
