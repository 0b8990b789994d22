"""Session set-up: the 3-link lane loop compiles in a second process while the suite runs.

The lane loop has one compiled function per model size (``_lanes_loop.drive_lanes_5_4`` and
``drive_lanes_3_3``, docs/simulator.md "Cold compile"), each ~4 minutes cold on a 2-core CI
machine, and the suite needs both. The 5-link one is needed first and by many tests; the
3-link one only by the tests that take the ``three_link_lanes`` fixture. So when such a test
is collected and the 3-link loop is not in numba's disk cache, a child process compiles it
(tests/warm_lanes3.py) on the other core while this one runs the suite; the fixture waits
for the child before the first such test, which then loads the cache. Without the child
(a warm cache, or no such test collected) nothing changes: the test compiles what it needs.
On the C core (D40) the lane loop is C and no child is started.

In parallel (``pytest -n auto``, pytest-xdist, the README's test command) there is no child:
the workers are the second core. Instead the tests are grouped (``xdist_group``, scheduled
with ``--dist loadgroup``, which this file switches on) so that work is done once:

* the tests that share a fixture wider than a function (a module's simulated walk, the built
  documentation site, the 3-link lane loop, each study's quick form: ``quick_study``) run on
  one worker, which computes it once;
* the tests marked ``numba`` (each runs numba's compiled original of the C core, or other
  numba code, whose compile is minutes cold) run on one worker, which compiles it once.

The grouping reads the fixtures a test names in its signature: a shared fixture looked up
inside the test (``request.getfixturevalue``) is invisible to it, and such a test may run on
the other worker and compute the fixture there again (tests/test_walkers.py's two walks ran
twice that way: D112). Name the fixture instead.

The workers learn that the controller schedules by group from it (``pytest_configure_node``):
a worker's own parse of ``-n N`` says no groups, and a worker without them sends none (D51).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

_WARM = pytest.StashKey[tuple]()  # (the child, its log file)
_SCRIPT = Path(__file__).with_name("warm_lanes3.py")


def _cached() -> bool:
    """Whether drive_lanes_3_3 has an index in numba's disk cache (made stale by any edit:
    ``bipedlab._numba_cache`` deletes every entry when a source changes)."""
    from bipedlab.sim import _lanes_loop

    try:
        return Path(_lanes_loop.drive_lanes_3_3._cache._cache_file._index_path).is_file()
    except AttributeError:  # another numba's internals: compile in the test instead
        return True


def _parallel(config) -> bool:
    """Whether this process is one of several (a pytest-xdist worker or its controller)."""
    return bool(os.environ.get("PYTEST_XDIST_WORKER")) or bool(getattr(config.option, "numprocesses", 0))


#: The key of xdist's ``workerinput`` (the dict the controller hands each worker) that says the
#: controller schedules by group.
_LOADGROUP = "bipedlab_loadgroup"


@pytest.hookimpl(tryfirst=True)  # before xdist's own configure reads the mode
def pytest_configure(config):
    # `-n N` alone means --dist load, which ignores xdist_group; the groups below need loadgroup.
    if getattr(config.option, "dist", "no") == "load":
        config.option.dist = "loadgroup"
    # A worker parses the command line itself, and xdist sets its `loadgroup` option from that
    # parse (xdist.remote.setup_config): `-n N` alone gives it False, and a worker with False
    # sends no group names, so the controller's loadgroup scheduler had no groups and spread
    # every group over both workers (the numba compile and the docs site made twice, measured:
    # D51). The controller says what it does through the worker's input instead.
    if getattr(config, "workerinput", {}).get(_LOADGROUP):
        config.option.loadgroup = True


@pytest.hookimpl(optionalhook=True)  # an xdist hook: this file also runs without pytest-xdist
def pytest_configure_node(node):
    node.workerinput[_LOADGROUP] = node.config.getvalue("dist") == "loadgroup"


def _shared_fixtures(item) -> list[str]:
    """The project's fixtures wider than a function that ``item`` uses, each with its
    parameter where it has one (each parameter is its own fixture instance)."""
    keys = []
    params = getattr(getattr(item, "callspec", None), "params", {})
    for name, defs in item._fixtureinfo.name2fixturedefs.items():
        d = defs[-1]
        if d.scope == "function" or not d.baseid:  # "": pytest's and plugins' own fixtures
            continue
        key = f"{d.baseid}::{name}"
        if name in params and d.params is not None:
            key += f"[{params[name]!r}]"
        keys.append(key)
    return keys


def _group_for_parallel(items) -> None:
    """Give each test that must share a worker the same ``xdist_group`` (see the module notes):
    the tests linked by a shared fixture, transitively, form one group."""
    parent: dict[str, str] = {}

    def find(k):
        while parent.setdefault(k, k) != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    linked = []
    for item in items:
        keys = _shared_fixtures(item)
        if item.get_closest_marker("numba") is not None:
            keys.append("numba")
        for k in keys[1:]:
            parent[find(k)] = find(keys[0])
        linked.append(keys)
    for item, keys in zip(items, linked, strict=True):
        if keys:
            item.add_marker(pytest.mark.xdist_group(find(keys[0])))


@pytest.hookimpl(trylast=True)  # after -k / -m deselection: only the tests that will run
def pytest_collection_modifyitems(session, config, items):
    if _parallel(config):
        _group_for_parallel(items)
        return  # no warm-up child: the other worker is the other core
    if config.option.collectonly or not any("three_link_lanes" in it.fixturenames for it in items):
        return
    from bipedlab import _ccore

    if _ccore.use_c():  # the lane loop runs on C (D40): nothing of it to compile with numba
        return
    if not _cached():
        log = tempfile.TemporaryFile("w+")  # not a pipe: a full pipe would stall the child
        config.stash[_WARM] = subprocess.Popen([sys.executable, str(_SCRIPT)], stdout=log, stderr=log), log


def pytest_sessionfinish(session, exitstatus):
    proc, _ = session.config.stash.get(_WARM, (None, None))
    if proc is not None and proc.poll() is None:  # the tests that needed it did not run
        proc.kill()
        proc.wait()


def _numba_environment() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k.startswith("NUMBA_")}


@pytest.fixture(autouse=True)
def _numba_environment_kept():
    """Fail the test that leaves numba's environment changed, and put it back.

    numba reads its variables again at every compile; one changed in this process after its
    thread pool started makes the next compile raise "Cannot set NUMBA_NUM_THREADS to a
    different value once the threads have been launched", in whichever later test of the
    worker compiles first. A CI run failed so (D133: a test loaded docs/conf.py, which set
    NUMBA_NUM_THREADS=1); this names the test that changed it instead of its victim."""
    before = _numba_environment()
    yield
    after = _numba_environment()
    if after != before:
        for k in after.keys() - before.keys():
            del os.environ[k]
        os.environ.update(before)
        pytest.fail(f"the test changed numba's environment variables from {before} to {after}; "
                    "restore them (monkeypatch.setenv, mock.patch.dict(os.environ))")


@pytest.fixture(scope="session")
def three_link_lanes(pytestconfig):
    """The 3-link lane loop, compiled: waits for the warm-up child if one is running."""
    proc, log = pytestconfig.stash.get(_WARM, (None, None))
    if proc is not None:
        proc.wait(timeout=1800)
        # A failed warm-up is not a test result: the test compiles (and fails) on its own.
        if proc.returncode != 0:
            log.seek(0)
            print(f"tests/warm_lanes3.py failed ({proc.returncode}): {log.read()[-2000:]}", file=sys.stderr)


@pytest.fixture
def restore_registries():
    """Put the scenario's registries back as they were after a test that registers its own
    (a guide's "my-ct", say): later tests list what is registered and must see the built-ins. The
    stair table too (a guide's designs for its own biped), and the models read from files."""
    from bipedlab import scenario, terrain_registry
    from bipedlab.gaits import stair_designs, stair_envelope

    names = ("_GAITS", "_GAIT_MODELS", "_CONTROLLERS", "_CONTROLLER_SCOPE", "MODEL_DEFAULTS")
    saved = {name: dict(getattr(scenario, name)) for name in names}
    terrains = dict(terrain_registry._TERRAINS)
    # and the stair table (a guide's designs for its own biped, gaits.stair_homotopy)
    from bipedlab.models import files

    tables = [(t, dict(t)) for t in (stair_designs.STAIR_TABLE, stair_designs.DESCENT_GAPS,
                                                  stair_envelope.MODEL_OPTIONS, files._OWN)]
    yield
    for table, value in tables:
        table.clear()
        table.update(value)
    for name, value in saved.items():
        registry = getattr(scenario, name)
        registry.clear()
        registry.update(value)
    terrain_registry._TERRAINS.clear()
    terrain_registry._TERRAINS.update(terrains)
    scenario._PLANS.clear()
    scenario._BUILT.clear()


@pytest.fixture(scope="session")
def quick_study(tmp_path_factory):
    """``quick_study(name)``: the study's ``--quick`` form run once per process into one
    results folder (``quick_study.root``, ``NAME/results.json`` each, as ``bipedlab study``
    writes), then shared: ``(StudyResult, its folder)``. The tests of a study's quick form and
    the report of every study (tests/test_report.py) read the same run instead of each running
    it again (measured: D51); session-wide, so under ``-n`` they share one worker. A test must
    not change the result or the folder it is given."""
    from bipedlab import studies

    root = tmp_path_factory.mktemp("quick-studies")
    done = {}

    def run(name):
        if name not in done:
            done[name] = studies.run(name, quick=True, out=root / name)
        return done[name], root / name

    run.root = root
    return run


@pytest.fixture
def figures_unwritten(monkeypatch):
    """A walk's figures built but not written (``bipedlab.viz.style.save`` closes each unrendered): for a
    test of a command-line walk that asserts nothing of its PNGs. Rendering and writing the five PNGs is
    ~1.5 s of CPU a walk, most of a short walk's cost (D118); the plotting functions still run on the
    walk's result; tests/test_walk.py's test_walk_writes_every_output and tests/test_walkers.py's walks
    check the written figures, and the other command-line walks (ramps, registered terrains, ...) still
    write them."""
    import matplotlib.pyplot as plt

    from bipedlab.viz import style

    monkeypatch.setattr(style, "save", lambda fig, path: plt.close(fig))
