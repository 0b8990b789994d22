"""The study framework: registry, results.json rows, provenance."""

from __future__ import annotations

import json

import pytest

from bipedlab import studies
from bipedlab.studies import StudyResult, register


@register("unit-test-study", "A study used by the tests", "none")
def _study(quick, out, progress):
    res = StudyResult("unit-test-study", "A study used by the tests")
    res.add("answer", 42.0, 42.0 if quick else 41.5, "1", "quick mode rounds")
    res.add("missing", float("nan"), 1.0)
    return res


def test_run_writes_rows_and_provenance(tmp_path):
    res = studies.run("unit-test-study", quick=True, out=tmp_path)
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["study"] == "unit-test-study" and data["quick"] is True
    assert data["rows"][0] == {
        "quantity": "answer",
        "paper": 42.0,
        "ours": 42.0,
        "unit": "1",
        "note": "quick mode rounds",
    }
    assert data["rows"][1]["paper"] is None  # NaN is written as null, valid JSON
    assert "numba" in data["provenance"] and res.settings["wall_time_s"] >= 0


def test_unknown_study_lists_known():
    with pytest.raises(ValueError, match="unknown study 'nope'"):
        studies.get("nope")


def test_cli_study_list_and_run(tmp_path, capsys):
    from bipedlab.cli import main

    assert main(["study", "--list"]) == 0
    assert "unit-test-study" in capsys.readouterr().out
    assert main(["study", "unit-test-study", "--quick", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "results.json").exists()
    assert main(["study", "no-such-study"]) == 2
    assert "unknown study 'no-such-study'" in capsys.readouterr().err
