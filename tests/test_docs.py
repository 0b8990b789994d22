"""The documentation site: built from the docstrings with warnings as errors, its notebooks
executed, its pages loading in a browser; and the public API's names pinned and documented."""

from __future__ import annotations

import importlib
import inspect
import os
import re
import subprocess
import sys
from pathlib import Path
from unittest import mock

import pytest

from headless import file_url, find_chromium, open_page

ROOT = Path(__file__).resolve().parents[1]
needs_chromium = pytest.mark.skipif(find_chromium() is None, reason="no chromium on the PATH")

#: The public API, pinned: removing or adding a name is a conscious change of this list.
PUBLIC = {
    "bipedlab": [
        "__version__", "models", "control", "gaits", "terrain", "simulate", "simulate_batch", "Scenario",
        "walk", "Result", "Status", "InitialState", "TimedExchange", "AbstractTerrain", "Flat", "Stairs",
        "Staircase", "Slope", "HeightFunction",
    ],
    "bipedlab.control": [
        "AbstractController", "Measurement", "Passive", "JointPD", "ComputedTorque", "SlidingMode",
        "TimeScaling", "AdaptiveInverseDynamics", "SlotineLi", "bandwidth_gains",
    ],
    "bipedlab.models": [
        "BipedModel", "Joint", "Segment", "get", "names", "coordinates", "load", "from_mapping", "register",
        "registered", "resolve", "base_of", "to_toml", "known",
    ],
    "bipedlab.sim": [
        "simulate", "SimOptions", "InitialState", "TimedExchange", "Result", "Status", "Event", "EventKind",
        "Impact", "SimulationInterrupted",
    ],
}  # fmt: skip

#: Every module whose public names the API reference documents (docs/api/).
DOCUMENTED = [
    "bipedlab", "bipedlab.models", "bipedlab.control", "bipedlab.gaits", "bipedlab.paths",
    "bipedlab.terrain", "bipedlab.terrain_registry", "bipedlab.scenario", "bipedlab.walkers",
    "bipedlab.sim", "bipedlab.analysis", "bipedlab.sweep",
    "bipedlab.viz", "bipedlab.papers", "bipedlab.dynamics.engine", "bipedlab.studies.base",
]  # fmt: skip

#: An equation cited as "eq. (n)" or "(n)-(m)"; the docstring must say whose.
EQUATION = re.compile(r"\beqs?\.\s*\(\d")
PAPER = re.compile(
    r"Tzafestas|Chevallereau|Yang|Westervelt|Grizzle|Slotine|Spong|Hobbelen|McGeer|Goswami|Garcia|Featherstone"
)


@pytest.mark.parametrize("module", sorted(PUBLIC))
def test_the_public_names_are_pinned(module):
    assert sorted(importlib.import_module(module).__all__) == sorted(PUBLIC[module])


def _public_objects():
    for name in DOCUMENTED:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if inspect.ismodule(obj) or not (inspect.isclass(obj) or callable(obj)):
                continue
            yield f"{name}.{attr}", obj
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if member.startswith("_") or not (
                        inspect.isfunction(value) or isinstance(value, property)
                    ):
                        continue
                    yield f"{name}.{attr}.{member}", value


def test_every_public_name_has_a_docstring():
    missing = sorted({qual for qual, obj in _public_objects() if not inspect.getdoc(obj)})
    assert missing == []


def test_every_docstring_citing_an_equation_names_its_paper():
    unnamed = []
    for qual, obj in _public_objects():
        doc = inspect.getdoc(obj) or ""
        if EQUATION.search(doc) and not PAPER.search(doc):
            unnamed.append(qual)
    assert sorted(set(unnamed)) == []


def test_the_docstring_checks_can_fail():
    def undocumented():
        pass

    def cites(x):
        """The gain of eq. (26)."""

    assert inspect.getdoc(undocumented) is None
    assert EQUATION.search(inspect.getdoc(cites)) and not PAPER.search(inspect.getdoc(cites))


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site, built as the README says, with warnings as errors (notebooks executed)."""
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html", "docs", str(out)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=1500,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-4000:]
    return out


def test_the_site_builds_with_every_page_and_notebook(site):
    for page in ("index", "api/simulate", "api/control", "reproductions/tzafestas", "guide/concepts"):
        assert (site / f"{page}.html").is_file(), page
    for nb in (ROOT / "examples" / "notebooks").glob("*.ipynb"):
        text = (site / "notebooks" / f"{nb.stem}.html").read_text(encoding="utf-8")
        assert "output" in text and "Traceback" not in text, nb.name
    simulate_page = (site / "api" / "simulate.html").read_text(encoding="utf-8")
    assert "control_period" in simulate_page and "Status" in simulate_page


CHECK = """(() => ({
    images: Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.src.slice(0, 60)]),
    title: document.title,
    text: document.body.innerText.length,
}))()"""


@needs_chromium
@pytest.mark.parametrize(
    "page", ["index", "api/simulate", "reproductions/tzafestas", "notebooks/walk-and-compare"]
)
def test_a_site_page_loads_in_chromium_with_every_image(site, page, tmp_path):
    shot = Path(os.environ.get("BIPEDLAB_SHOTS", tmp_path)) / (page.replace("/", "-") + ".png")
    report = open_page(file_url(site / f"{page}.html"), CHECK, screenshot=shot, timeout=120)
    assert report.loaded and report.errors == []
    assert report.value["text"] > 500
    broken = [src for complete, width, src in report.value["images"] if not (complete and width > 0)]
    assert broken == []
    assert shot.stat().st_size > 10_000
    if page.startswith("reproductions") or page.startswith("notebooks"):
        assert report.value["images"], "the page's figures"


def test_the_numpydoc_template_patch_is_applied_only_to_the_numpydoc_it_was_read_from(monkeypatch):
    """D131 (review8): docs/conf.py's compile-once patch (D126) writes out numpydoc 1.11's call; another
    numpydoc is left as it is (its own call, the same pages), and where numpydoc's call leaves no template
    to keep, every docstring gets numpydoc's own call (no KeyError halting the build)."""
    import importlib.util

    import numpydoc
    from numpydoc import docscrape_sphinx
    from numpydoc import numpydoc as nd

    spec = importlib.util.spec_from_file_location("_bipedlab_docs_conf", ROOT / "docs" / "conf.py")
    conf = importlib.util.module_from_spec(spec)
    # conf.py is written for a build process: what it sets there (sys.path, NUMBA_NUM_THREADS) is
    # put back, so the later tests of this worker see the environment they started with (D133).
    monkeypatch.setattr(sys, "path", list(sys.path))
    with mock.patch.dict(os.environ):
        spec.loader.exec_module(conf)
    monkeypatch.setattr(nd, "get_doc_object", nd.get_doc_object)  # restored after the test
    unpatched = nd.get_doc_object
    monkeypatch.setattr(numpydoc, "__version__", "1.12.0")
    conf._numpydoc_template_once()
    assert nd.get_doc_object is unpatched
    calls = []

    def no_template(obj, what=None, doc=None, config=None, builder=None):
        calls.append(obj)
        return obj

    monkeypatch.setattr(numpydoc, "__version__", "1.11.0")
    monkeypatch.setattr(docscrape_sphinx, "get_doc_object", no_template)
    conf._numpydoc_template_once()
    assert nd.get_doc_object is not unpatched
    assert [nd.get_doc_object(o) for o in ("a", "b")] == ["a", "b"] and calls == ["a", "b"]
