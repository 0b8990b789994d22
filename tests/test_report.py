"""The HTML report: gathers the studies (running missing ones), embeds their figures, and
loads in headless Chromium with no console error and every image decoded."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from bipedlab import report
from bipedlab.cli import main
from bipedlab.studies import base
from headless import file_url, find_chromium, open_page

CHECK = (
    "({sections: [...document.querySelectorAll('section.study')].map(s => s.id),"
    " images: [...document.images].map(i => [i.complete, i.naturalWidth]),"
    " videos: [...document.querySelectorAll('video')].length,"
    " captions: [...document.querySelectorAll('figcaption')].map(c => c.textContent)})"
)


def _toy(name, calls, *, gif=False, figure_file="fig.png"):
    """Register a toy study that writes a PNG (and a GIF) and two rows, counting its runs."""

    @base.register(name, f"Toy study {name}", "Toy et al. (2000)")
    def run(quick, out, progress):
        import matplotlib.pyplot as plt

        calls.append((name, quick))
        res = base.StudyResult(name, f"Toy study {name}")
        fig, ax = plt.subplots(figsize=(2, 1.5))
        ax.plot([0, 1], [0, 1])
        fig.savefig(out / "fig.png")
        plt.close(fig)
        res.figures.append((figure_file, "Toy trajectory (paper Fig. 7)"))
        if gif:
            from PIL import Image

            frames = [Image.new("RGB", (20, 10), (40 * k, 0, 0)) for k in range(3)]
            frames[0].save(out / "anim.gif", save_all=True, append_images=frames[1:], duration=100)
            res.figures.append(("anim.gif", "Toy animation (paper Fig. 8)"))
        res.add("peak torque", 12.0, 11.5, "N m", "within 5 %")
        res.add("speed <b>", None, float("nan"), "m/s")
        res.notes.append("The paper's Table II misprints l2.")
        res.settings["lambda"] = 150
        res.passed = True
        return res

    return run


@pytest.fixture
def registry(monkeypatch):
    """An empty study registry (the real studies are not run by these tests)."""
    import bipedlab.studies._load  # noqa: F401 - the real studies register now, not into ours

    monkeypatch.setattr(base, "_REGISTRY", {})
    return base._REGISTRY


def test_missing_studies_are_run_once_in_quick_form_then_reused(registry, tmp_path):
    calls = []
    _toy("toy-a", calls)
    _toy("toy-b", calls, gif=True)
    path, warnings = report.write_report(tmp_path / "r.html", tmp_path / "res")
    assert calls == [("toy-a", True), ("toy-b", True)] and warnings == []
    assert json.loads((tmp_path / "res" / "toy-a" / "results.json").read_text())["quick"] is True
    report.write_report(tmp_path / "r2.html", tmp_path / "res")
    assert len(calls) == 2  # results reused, not re-run
    page = path.read_text()
    assert 'id="study-toy-a"' in page and 'id="study-toy-b"' in page
    assert page.count("data:image/png;base64,") == 2 and page.count("data:image/gif;base64,") == 1
    assert "Toy trajectory (paper Fig. 7)" in page and "The paper&#x27;s Table II misprints l2." in page
    assert "speed &lt;b&gt;" in page  # user text is escaped
    assert re.search(r"<td class='num'>12</td><td class='num'>11.5</td><td>N m</td>", page)
    assert "bipedlab" in page and "numpy" in page  # provenance
    assert page.count('<span class="badge pass">checks passed</span>') == 4  # contents and sections


def test_no_run_lists_missing_studies_and_keeps_others(registry, tmp_path):
    calls = []
    _toy("toy-a", calls)
    sections = report.collect(tmp_path, run_missing=False)
    assert calls == [] and sections[0].data is None and "bipedlab study toy-a" in sections[0].problem
    page, warnings = report.render(sections)
    assert 'id="study-toy-a"' in page and any("no results" in w for w in warnings)
    assert page.count('<span class="badge fail">no results</span>') == 2


def test_a_failing_study_is_reported_not_raised(registry, tmp_path):
    @base.register("broken", "Broken", "nobody")
    def run(quick, out, progress):
        raise RuntimeError("diverged")

    (sec,) = report.collect(tmp_path)
    assert "RuntimeError: diverged" in sec.problem


def test_missing_figure_is_a_warning_not_a_broken_image(registry, tmp_path):
    _toy("toy-a", [], figure_file="nowhere.png")
    path, warnings = report.write_report(tmp_path / "r.html", tmp_path)
    assert any("nowhere.png" in w for w in warnings)
    assert "<img" not in path.read_text()


def test_a_caption_without_the_papers_figure_number_is_flagged(registry, tmp_path):
    @base.register("uncited", "Uncited", "nobody")
    def run(quick, out, progress):
        (out / "f.png").write_bytes((tmp_path / "x.png").read_bytes())
        res = base.StudyResult("uncited", "Uncited")
        res.figures.append(("f.png", "a nice plot"))
        return res

    import matplotlib.pyplot as plt

    fig, _ = plt.subplots(figsize=(1, 1))
    fig.savefig(tmp_path / "x.png")
    plt.close(fig)
    _, warnings = report.write_report(tmp_path / "r.html", tmp_path / "res")
    assert warnings == [
        "uncited: the caption of 'f.png' cites no figure, table, section or equation of the paper "
        "(e.g. 'as Fig. 12')"
    ]
    for cited in ("s_dot(s) (Fig. 9a)", "Return map (46)", "as in §IV", "Table II"):
        assert report._PAPER_FIGURE.search(cited), cited


def test_unregistered_results_are_included(registry, tmp_path):
    d = tmp_path / "old-study"
    d.mkdir()
    (d / "results.json").write_text(json.dumps({"title": "An old study", "rows": [], "figures": []}))
    (sec,) = report.collect(tmp_path)
    assert sec.title == "An old study" and not sec.registered


def test_cli_report(registry, tmp_path, capsys):
    _toy("toy-a", [])
    out = tmp_path / "rep.html"
    assert main(["report", "--out", str(out), "--results", str(tmp_path / "res"), "--quiet"]) == 0
    assert "wrote" in capsys.readouterr().out and out.stat().st_size > 1000


# -- in a browser ----------------------------------------------------------------------------
needs_chromium = pytest.mark.skipif(
    find_chromium() is None,
    reason="chromium is not installed (.ci/run installs it: apt-get install chromium)",
)


@needs_chromium
def test_browser_check_detects_planted_errors(tmp_path):
    """The check itself can fail: a JS error, a console error and a broken image are all seen."""
    bad = tmp_path / "bad.html"
    bad.write_text(
        "<!DOCTYPE html><html><body><section class='study' id='study-x'></section>"
        "<img src='data:image/png;base64,iVBORw0KGgoAAAA'>"
        "<script>console.error('planted'); undefinedFunction();</script></body></html>"
    )
    page = open_page(file_url(bad), CHECK)
    assert page.loaded
    assert any("undefinedFunction" in e for e in page.errors)
    assert any("planted" in e for e in page.errors)
    assert page.value["images"] == [[True, 0]]  # decoded to nothing


@needs_chromium
@pytest.mark.parametrize("n_studies", [0, 1, 3])
def test_report_loads_in_chromium(registry, tmp_path, n_studies):
    names = [f"toy-{k}" for k in range(n_studies)]
    for k, name in enumerate(names):
        _toy(name, [], gif=k == 1)
    path, warnings = report.write_report(tmp_path / "report.html", tmp_path / "res")
    assert warnings == []
    page = open_page(file_url(path), CHECK)
    assert page.loaded and page.errors == []
    assert page.value["sections"] == [f"study-{n}" for n in names]
    n_images = n_studies + (n_studies > 1)
    assert len(page.value["images"]) == n_images
    assert all(complete and width > 0 for complete, width in page.value["images"])
    assert page.value["captions"].count("Toy trajectory (paper Fig. 7)") == n_studies


@needs_chromium
def test_report_with_a_walk_loads_its_animation(registry, tmp_path):
    from bipedlab.scenario import Scenario
    from bipedlab.walk import walk

    walk(Scenario(steps=2), tmp_path / "walk")
    path, warnings = report.write_report(tmp_path / "report.html", tmp_path)
    assert warnings == []
    page = open_page(file_url(path), CHECK)
    assert page.errors == []
    widths = np.array([w for _, w in page.value["images"]])
    assert len(widths) == 6 and (widths > 0).all()  # the GIF and the five figures
    assert "The walk, animated (real time)." in page.value["captions"]


@needs_chromium
def test_report_of_every_registered_study_loads_in_chromium(tmp_path, quick_study):
    """The real catalogue: each registered study's --quick form (run once, the run its own
    tests check: the ``quick_study`` fixture) has its section, every image decodes, and the
    browser sees no error."""
    import bipedlab.studies._load  # noqa: F401
    from bipedlab import studies

    for name in studies.names():
        quick_study(name)
    path, _ = report.write_report(tmp_path / "report.html", quick_study.root)
    page = open_page(file_url(path), CHECK)
    assert page.loaded and page.errors == []
    assert page.value["sections"] == [f"study-{n}" for n in studies.names()]
    assert studies.names() and page.value["images"]
    assert all(complete and width > 0 for complete, width in page.value["images"])
