"""The stability-atlas study: quick form in CI, the full form behind -m slow."""

import json

import pytest

from bipedlab import studies


def test_stability_atlas_quick(quick_study):
    res, folder = quick_study("stability-atlas")
    data = json.loads((folder / "results.json").read_text())
    assert data["study"] == "stability-atlas" and data["passed"] is True
    rows = {r["quantity"]: r["ours"] for r in data["rows"]}
    ct = rows["Tzafestas gait, CT, lambda = 150, uncertainty 0 %: spectral radius"]
    smc = rows["Tzafestas gait, SMC, lambda = 150, uncertainty 0 %: spectral radius"]
    assert 0.0 < ct < 1.0 and 0.0 < smc < 1.0
    for q, v in rows.items():
        if "basin fraction" in q:
            assert 0.0 <= v <= 1.0
    assert (folder / res.figures[0][0]).stat().st_size > 1000
    assert any("SMC" in n for n in res.notes)
    # the stair design of the quick form (10 cm) and the planner's ramp walk: stable cycles, the
    # foot's place on the tread carried (multiplier 1) and its drift within the table's stride
    # tolerance (gaits/stair_designs.py: 2 mm a stair)
    stair = "stair design 10 cm (Tzafestas §4.3, CT)"
    assert 0.0 < rows[f"{stair}: spectral radius"] < 1.0
    assert 0.0 < rows[f"{stair}: basin fraction"] <= 1.0
    assert abs(rows[f"{stair}: drift of the foot on the tread"]) < 2.0
    drift = f"{stair}: drift of the foot on the tread"
    note = next(r["note"] for r in data["rows"] if r["quantity"] == drift)
    assert "multiplier 1.000000" in note
    assert 0.0 < rows["planner's ramp walk, slope -5 % (CT): spectral radius"] < 1.0
    assert any("carried with multiplier 1" in n for n in res.notes)


@pytest.mark.slow
def test_stability_atlas_full(tmp_path):
    res = studies.run("stability-atlas", quick=False, out=tmp_path)
    assert res.passed
