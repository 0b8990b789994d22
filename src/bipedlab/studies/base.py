"""The study framework: a registry of reproductions, each knowing its paper's numbers.

A study is a function ``run(quick: bool, out: Path, progress) -> StudyResult`` registered
under a name. Running it writes ``results.json`` (rows {quantity, paper, ours, unit, note})
and its figures into ``out``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .._version import __version__

__all__ = ["Row", "StudyResult", "Study", "register", "get", "names", "run"]


@dataclass(frozen=True)
class Row:
    """One number of the paper beside ours."""

    quantity: str
    paper: float | str | None
    ours: float | str | None
    unit: str = ""
    note: str = ""


@dataclass
class StudyResult:
    name: str
    title: str
    rows: list = field(default_factory=list)
    figures: list = field(default_factory=list)  # (file name, caption) pairs
    notes: list = field(default_factory=list)
    settings: dict = field(default_factory=dict)
    quick: bool = False
    passed: bool | None = None  # acceptance checks of the study, when it has them

    def add(self, quantity, paper, ours, unit="", note=""):
        """Add one row: a quantity, the paper's value (None where the paper gives none), ours, its unit and
        a note.
        """
        self.rows.append(Row(quantity, _clean(paper), _clean(ours), unit, note))

    def _repr_html_(self) -> str:
        from ..viz.notebook import study_html

        return study_html(self)

    def to_json(self) -> dict:
        """The result as plain data, as ``results.json`` holds it (rows, figures, notes, settings,
        provenance).
        """
        return {
            "study": self.name,
            "title": self.title,
            "quick": self.quick,
            "passed": self.passed,
            "rows": [asdict(r) for r in self.rows],
            "figures": [{"file": f, "caption": c} for f, c in self.figures],
            "notes": self.notes,
            "settings": self.settings,
            "provenance": provenance(),
        }


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):
        return v.item()
    return v


def provenance() -> dict:
    import platform

    import numpy
    import scipy

    from .._jit import numba_version  # the installed version: importing numba costs 0.4 s

    return {
        "bipedlab": __version__,
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "numba": numba_version(),
        "python": platform.python_version(),
        "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    paper: str
    function: object


_REGISTRY: dict = {}


def register(name: str, title: str, paper: str):
    """Decorator registering ``function(quick, out, progress) -> StudyResult``."""

    def wrap(fn):
        _REGISTRY[name] = Study(name, title, paper, fn)
        return fn

    return wrap


def names() -> list:
    """Names of the registered studies, in registration order."""
    from . import _load  # noqa: F401 - import the study modules

    return sorted(_REGISTRY)


def get(name: str) -> Study:
    """The registered study ``name``; a ValueError lists the known ones."""
    from . import _load  # noqa: F401

    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown study {name!r}; known studies: {', '.join(sorted(_REGISTRY))}") from None


def run(name: str, *, quick: bool = False, out=None, progress=None) -> StudyResult:
    """Run study ``name``; write ``results.json`` and figures to ``out`` (default out/NAME)."""
    study = get(name)
    out = Path(out) if out is not None else Path("out") / name
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    result = study.function(quick=quick, out=out, progress=progress)
    result.quick = quick
    result.settings.setdefault("wall_time_s", round(time.perf_counter() - t0, 2))
    (out / "results.json").write_text(json.dumps(result.to_json(), indent=2))
    return result
