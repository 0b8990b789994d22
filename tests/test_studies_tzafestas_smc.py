"""The Tzafestas sliding-mode studies (§4.4-4.5): quick forms in CI, full forms on demand."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab import models
from bipedlab.studies import tzafestas_smc as T
from bipedlab.studies.base import run


def _rows(out):
    data = json.loads((out / "results.json").read_text())
    return data, {r["quantity"]: r for r in data["rows"]}


def test_smc_vs_ct_quick(tmp_path, capsys):
    """Through the command line, ``bipedlab study tzafestas-smc-vs-ct --quick --out DIR``."""
    from bipedlab.cli import main

    assert main(["study", "tzafestas-smc-vs-ct", "--quick", "--out", str(tmp_path)]) == 0
    assert "tracking error from the blended reference, SMC" in capsys.readouterr().out
    data, rows = _rows(tmp_path)
    smc = rows["tracking error from the blended reference, SMC"]
    ct = rows["tracking error from the blended reference, CT"]
    assert smc["paper"] == 0.0025 and ct["paper"] == 0.0048
    # Fig. 24 vs 29: SMC tracks better than CT at 45 % uncertainty (the paper: by a factor 1.9).
    assert smc["ours"] < ct["ours"]
    assert rows["fraction of samples with |s_i| <= Phi_i"]["ours"] == 1.0
    for name in ("tzafestas-small", "tzafestas-human"):
        row = rows[f"{name}: steps under SMC, masses and inertias +45 %"]
        assert row["ours"] == row["paper"]
    assert data["passed"] is True
    for fig in data["figures"]:
        assert (tmp_path / fig["file"]).stat().st_size > 1000


def test_uncertainty_sweep_quick(tmp_path):
    res = run("tzafestas-uncertainty-sweep", quick=True, out=tmp_path)
    _, rows = _rows(tmp_path)
    runs = json.loads((tmp_path / "runs.json").read_text())
    assert len(runs) == len(T.LEVELS_QUICK) * len(T.FIG34) * (len(T.PATTERNS) + 2)
    # The acceptance rows agree with the runs they summarise, plant by plant.
    labels = list(T.FIG34)
    better = survive = True
    for level in T.LEVELS_QUICK:
        for r_ct in (r for r in runs if r["level"] == level and r["controller"] == "CT" and r["walks"]):
            for label in labels[1:]:
                r = next(x for x in runs if (x["level"], x["controller"], x["pattern"], x["seed"])
                         == (level, label, r_ct["pattern"], r_ct["seed"]))  # fmt: skip
                survive &= r["walks"]
                better &= (not r["walks"]) or r["blended"] < r_ct["blended"]
    assert rows["SMC walks on every plant where CT walks (all levels, all variants)"]["ours"] is survive
    q = "SMC error below CT's on every plant where both walk (all levels, all variants)"
    assert rows[q]["ours"] is better
    assert res.passed is (better and survive)
    # At 45 % SMC is better than CT on every plant (the Table III comparison).
    for r_ct in (r for r in runs if r["level"] == 0.45 and r["controller"] == "CT"):
        r = next(x for x in runs if (x["level"], x["controller"], x["pattern"], x["seed"])
                 == (0.45, labels[1], r_ct["pattern"], r_ct["seed"]))  # fmt: skip
        assert r["walks"] and r_ct["walks"] and r["blended"] < r_ct["blended"]


def test_blended_error_is_the_raw_error_after_the_blend():
    """After the blend window the two error measures coincide; inside it they differ by p(t)."""
    est = models.get("tzafestas-small")
    plan = T.gait_plan("tzafestas-small")
    r = T.walk(est, T.controller(None, est, plan), plan, 2)
    raw = np.abs(r.error).sum(axis=1)
    blended = T.blended_error_series(r, plan.blend)
    start = np.array([0.0] + [i.time for i in r.impacts])[r.step]
    late = (r.t - start >= plan.blend) & np.isfinite(raw)
    assert late.sum() > 50
    assert np.allclose(raw[late], blended[late], rtol=0, atol=0)
    second = (r.step == 1) & (r.t - start < 0.5 * plan.blend)
    assert np.all(blended[second] < raw[second])


def test_blended_error_needs_the_blend_log():
    est = models.get("tzafestas-small")
    plan = T.gait_plan("tzafestas-small")
    from bipedlab.control import JointPD

    r = T.walk(est, JointPD(est, plan.reference, bandwidth=20.0), plan, 1)
    with pytest.raises(ValueError, match="blend"):
        T.blended_error_series(r, plan.blend)


@pytest.mark.slow
def test_smc_vs_ct_full(tmp_path):
    res = run("tzafestas-smc-vs-ct", quick=False, out=tmp_path)
    _, rows = _rows(tmp_path)
    for pattern in T.PATTERNS[1:]:
        assert rows[f"blended-reference error CT / SMC, {pattern} plant"]["ours"] > 1.0
    assert res.passed is True


@pytest.mark.slow
def test_uncertainty_sweep_full(tmp_path):
    run("tzafestas-uncertainty-sweep", quick=False, out=tmp_path)
    _, rows = _rows(tmp_path)
    # Where every controller walks, SMC tracks better than CT on every plant (Fig. 34's claim).
    q = "SMC error below CT's on every plant where both walk (all levels, all variants)"
    assert rows[q]["ours"] is True
    # Up to 70 % SMC also walks wherever CT walks; beyond, it does not (docs/sliding-mode.md).
    for level in (0.1, 0.2, 0.45, 0.7):
        for what in ("worst-case patterns, max", "random draws, mean"):
            assert rows[f"e={level:g} {what}: plants where CT walks and SMC does not"]["ours"] == 0
