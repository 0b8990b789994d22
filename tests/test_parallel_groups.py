"""The suite's parallel grouping (tests/conftest.py): with ``pytest -n``, the tests that share a
fixture wider than a function, or numba's compile (the ``numba`` mark), get one
``xdist_group``, so that one worker computes the fixture, or compiles, once."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import conftest


class FakeItem:
    """What the grouping reads of a collected test: its fixtures, parameters and marks."""

    def __init__(self, fixtures=(), params=None, marks=()):
        params = params or {}
        defs = {
            name: [SimpleNamespace(scope=scope, baseid=baseid, params=[1, 2] if name in params else None)]
            for name, scope, baseid in fixtures
        }
        self._fixtureinfo = SimpleNamespace(name2fixturedefs=defs)
        if params:
            self.callspec = SimpleNamespace(params=params)
        self.marks = [getattr(pytest.mark, m) for m in marks]

    def iter_markers(self, name):
        return (m.mark for m in self.marks if m.name == name)

    def get_closest_marker(self, name):
        return next(self.iter_markers(name), None)

    def add_marker(self, mark):
        self.marks.append(mark)

    def group(self):
        names = [m.args[0] for m in self.iter_markers("xdist_group")]
        assert len(names) <= 1
        return names[0] if names else None


MOD = ("site", "module", "tests/test_a.py")


def test_tests_sharing_a_module_fixture_share_a_group_and_others_have_none():
    a, b = FakeItem([MOD]), FakeItem([MOD, ("tmp_path", "function", "")])
    alone = FakeItem([("tmp_path", "function", ""), ("tmp_path_factory", "session", "")])  # pytest's own
    conftest._group_for_parallel([a, b, alone])
    assert a.group() == b.group() is not None
    assert alone.group() is None


def test_each_parameter_of_a_module_fixture_is_its_own_group():
    items = [FakeItem([("case", "module", "tests/test_o.py")], params={"case": p}) for p in ("x", "y", "x")]
    conftest._group_for_parallel(items)
    assert items[0].group() == items[2].group() != items[1].group()


def test_groups_are_joined_through_a_test_that_uses_both_fixtures():
    other = ("walk", "module", "tests/test_a.py")
    a, bridge, c = FakeItem([MOD]), FakeItem([MOD, other]), FakeItem([other])
    conftest._group_for_parallel([a, bridge, c])
    assert a.group() == bridge.group() == c.group() is not None


def test_the_numba_mark_puts_tests_of_different_modules_together():
    a, b = FakeItem(marks=["numba"]), FakeItem([MOD], marks=["numba"])
    c = FakeItem([MOD])  # shares b's fixture: joins the numba group through it
    conftest._group_for_parallel([a, b, c])
    assert a.group() == b.group() == c.group() is not None


def test_the_c_cores_comparisons_with_numba_are_marked():
    """The real marks: the C core's comparisons with numba are marked, and so share a worker."""
    import test_c_core
    import test_c_leaf
    import test_landing

    walk = test_landing.test_the_c_core_and_the_numba_fallback_walk_the_feedback_alike
    for owner in (test_c_core, test_c_leaf, walk):
        marks = owner.pytestmark if isinstance(owner.pytestmark, list) else [owner.pytestmark]
        assert any(m.name == "numba" for m in marks), owner.__name__


GROUPED = """
import os
from pathlib import Path

import pytest


def record(kind):
    with open(Path(os.environ["GROUPS_LOG"]) / f"{kind}-{os.getpid()}", "a") as f:
        f.write(os.environ["PYTEST_XDIST_WORKER"] + "\\n")


@pytest.fixture(scope="module")
def shared():
    return object()


@pytest.mark.parametrize("i", range(8))
def test_grouped(shared, i):
    record("grouped")


@pytest.mark.parametrize("i", range(8))
def test_free(i):
    record("free")
"""


@pytest.mark.skipif(importlib.util.find_spec("xdist") is None, reason="pytest-xdist is not installed")
def test_under_n_2_a_group_runs_on_one_worker(tmp_path):
    """The scheduling itself, in a pytest run of its own with `-n 2`: the tests sharing a module
    fixture all run on one worker (they did not before D51: each worker parsed `-n 2` as no
    loadgroup and sent no group names)."""
    (tmp_path / "conftest.py").write_text(Path(conftest.__file__).read_text())
    (tmp_path / "test_g.py").write_text(GROUPED)
    log = tmp_path / "log"
    log.mkdir()
    env = {**os.environ, "GROUPS_LOG": str(log)}
    args = [sys.executable, "-m", "pytest", "-n", "2", "-q", "-p", "no:cacheprovider", "test_g.py"]
    out = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr

    def workers(kind):
        return [w for p in log.glob(f"{kind}-*") for w in p.read_text().split()]

    grouped, free = workers("grouped"), workers("free")
    assert len(grouped) == len(free) == 8
    # The check can fail: without the groups the 8 are units of their own and the first ones
    # go to both workers (measured on the conftest before D51). Where the ungrouped ones run
    # is the scheduler's choice (a loaded machine gave them all to one worker).
    assert len(set(grouped)) == 1, grouped
