"""Chevallereau et al. (2004): the studies (quick forms in CI, full forms slow), the designer, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab import models, studies
from bipedlab.analysis import CyclicAnalysis
from bipedlab.cli import main
from bipedlab.paths import REFERENCE_PARAMETERS, REFERENCE_SPEC, along, design_path
from bipedlab.studies import chevallereau  # noqa: F401 - registers the studies

RABBIT = models.get("rabbit")


def _rows(res):
    return {r.quantity: r for r in res.rows}


def test_path_study_quick(quick_study):
    res, folder = quick_study("chevallereau-path")
    rows = _rows(res)
    assert rows["f(0+)"].paper == 18.30 and rows["s_dot_c (eq. (40))"].paper == 1.54
    # ours: a stable cycle inside the admissible interval (the corollary and §V.C)
    assert res.passed
    assert 0 < rows["f(0+)"].ours < rows["f(1-)"].ours
    data = json.loads((folder / "results.json").read_text())
    assert len(data["rows"]) == len(res.rows) and (folder / "chevallereau-f-phi.png").exists()


def test_paper_numbers_are_consistent_with_each_other():
    """The paper's criterion 94172 from its own f(0+), f(1-), s_dot_m, s_dot_c (rounded)."""
    p = chevallereau.PAPER_NUMBERS
    phi1 = (p["f1"] ** 2 - p["f0"] ** 2) * p["sdot_cycle"] ** 2  # eq. (40)
    phi_m = -((p["sdot_min"] * p["f0"]) ** 2)  # Theorem 1
    crit = phi1 * p["f0"] ** 2 + phi_m * (p["f1"] ** 2 - p["f0"] ** 2)
    # 3-digit rounding of s_dot_c and s_dot_m moves the criterion by ~1.5 %
    assert crit == pytest.approx(p["criterion"], rel=0.015)


def test_cycle_study_quick(quick_study):
    res, folder = quick_study("chevallereau-cycle")
    rows = _rows(res)
    assert res.passed
    assert rows["max |s_dot(k+1) - (37)/(46) prediction| / prediction"].ours < 1e-4
    assert (folder / "chevallereau-fig9a.png").exists()


def test_modelling_error_study_quick(quick_study):
    res, _ = quick_study("chevallereau-modelling-error")
    rows = _rows(res)
    assert rows["steps completed"].ours == 5
    assert rows["max tracking error"].paper == 0.005


@pytest.mark.slow
@pytest.mark.parametrize("name", ["chevallereau-cycle", "chevallereau-modelling-error"])
def test_full_studies(tmp_path, name):
    res = studies.run(name, quick=False, out=tmp_path)
    assert _rows(res)["steps completed"].ours == 15


@pytest.mark.slow
def test_designer_meets_its_spec_and_finds_the_stored_path():
    """design_path from its initial guess: every condition, checked by the analysis; and the
    studies' stored path is what it finds (to SLSQP's tolerance: measured 7e-6)."""
    spec = REFERENCE_SPEC
    res = design_path(RABBIT, spec)
    assert res.success and res.constraint_violation < 1e-8
    np.testing.assert_allclose(res.parameters, REFERENCE_PARAMETERS, atol=1e-4)
    a = CyclicAnalysis(RABBIT, res.path, n=201)
    # the designer estimates Phi on its 41-point grid: its margin holds to ~1e-3 on a fine one
    assert a.stable and a.sdot_cycle > 1.3 * a.sdot_min * (1 - 1e-3)
    assert np.all(a.impact_margins[:2] > spec.impact_margin - 1e-6) and a.impact_margins[2] > 0
    s = np.linspace(0, 1, 201)
    foot = along(RABBIT, res.path, s)["swing_foot"]
    assert np.all(foot[1:-1, 1] > 0) and foot[-1, 0] == pytest.approx(spec.step_length, abs=1e-8)
    lo, hi = a.admissible_interval
    assert lo < a.sdot_cycle and (1 + spec.reaction_margin) * a.sdot_cycle < hi


def test_cli_analyze_path_json(capsys):
    assert main(["analyze", "path", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] is True and out["f0"] < out["f1"]
    assert out["sdot_min"] < out["sdot_cycle"] < out["sdot_upper"]


def test_cli_analyze_rejects_bad_model(capsys):
    assert main(["analyze", "path", "--model", "nope"]) == 2
    assert "unknown model 'nope'" in capsys.readouterr().err
