"""A first result without numba: ``import bipedlab`` and a walk on the C core import neither numba
nor llvmlite (bipedlab._jit, docs/compiled-core.md "Cold start"), and once numba is imported the
compiled modules hold numba's own dispatchers, as when the decorators were numba's.

Each check runs in a fresh interpreter: this one has imported numba long ago.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from bipedlab import _ccore

SRC = str(Path(__file__).resolve().parent.parent / "src")


def _run(code: str, **env) -> str:
    full = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", ""), **env}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, timeout=300)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    return out.stdout


_NO_C = "the C core is not built here (python -m bipedlab._build): the walk runs on numba, which it imports"


@pytest.mark.skipif(_ccore.library_path() is None or _ccore.load() is None, reason=_NO_C)
def test_import_and_a_default_walk_on_the_c_core_import_no_numba():
    code = (
        "import sys\n"
        "import bipedlab\n"
        "heavy = [m for m in ('numba', 'llvmlite', 'matplotlib', 'scipy') if m in sys.modules]\n"
        "print('after import:', heavy)\n"
        "r = bipedlab.Scenario(steps=3).run()\n"
        "from bipedlab.studies.base import provenance\n"
        "from importlib.metadata import version\n"
        "p = provenance()\n"
        "print('walk:', int(r.status), r.n_steps, p['numba'] == version('numba'))\n"
        "print('after walk:', [m for m in ('numba', 'llvmlite') if m in sys.modules])\n"
    )
    out = _run(code, BIPEDLAB_CORE="c")
    assert "after import: []" in out, out
    assert "walk: 1 3 True" in out, out  # the walk ran its steps and the summary still names numba's version
    assert "after walk: []" in out, out


_CHECK_DISPATCHERS = """
import sys
import bipedlab
from bipedlab import _jit
from bipedlab.dynamics import kernels as K
from bipedlab.sim import _core
{before}
import numba
from numba.core import inline_closurecall as icc
from numba.core.registry import CPUDispatcher
from numba.extending import intrinsic
assert _jit.active()
left = []
def visit(where, value, depth=0):
    if isinstance(value, (_jit.Lazy, _jit.LazyName)):
        left.append(where)
    elif type(value) is tuple and depth < 3:
        for i, v in enumerate(value):
            visit(f"{{where}}[{{i}}]", v, depth + 1)
for name, mod in list(sys.modules.items()):
    if name.startswith("bipedlab"):
        for k, v in list(vars(mod).items()):
            visit(f"{{name}}.{{k}}", v)
print("stand-ins left:", left)
print("dispatchers:", all(isinstance(f, CPUDispatcher) for f in
      (K._trig, K.forward_dynamics_into, _core.advance, _core.terrain_height, _core.K._solve5)))
print("inline kept:", _core.terrain_height.targetoptions.get("inline"), K._dims.targetoptions.get("inline"))
print("same py_func:", _core.terrain_height.py_func is bipedlab.terrain.terrain_height.py_func)
print("types:", K.types is numba.core.types, _core.prange is numba.prange)
print("intrinsic:", type(K._stack_matrix).__name__ if hasattr(K, "_stack_matrix") else "n/a")
print("inliner patched:", getattr(icc.InlineWorker.inline_ir, "_bipedlab_shared_memo", False))
@_jit.njit(cache=False)
def late(x):
    return K._dims(x)
print("late:", type(late).__name__)
"""


@pytest.mark.parametrize("first", ["", "import numba\n"], ids=["lazy-then-numba", "numba-first"])
def test_once_numba_is_imported_every_module_holds_numbas_dispatchers(first):
    """After numba's import (by anyone), numba reads real dispatchers in every compiled module's
    globals: no stand-in is left, inlining options and Python functions are the decorators', the
    numba names are numba's, the inliner's faster copy is installed, and later decorators are
    numba's own. ``numba-first``: numba imported before bipedlab, the decorators numba's from
    the start."""
    before = "" if first else "assert 'numba' not in sys.modules"
    out = _run(first + _CHECK_DISPATCHERS.format(before=before))
    assert "stand-ins left: []" in out, out
    assert "dispatchers: True" in out, out
    assert "inline kept: always always" in out, out
    assert "same py_func: True" in out, out
    assert "types: True True" in out, out
    assert "inliner patched: True" in out, out
    assert "late: CPUDispatcher" in out, out


@pytest.mark.numba  # compiles terrain_height cold in a clean clone (~1.3 s of CPU): the numba group's worker
def test_a_stand_in_calls_numba_and_gives_the_python_functions_result():
    """A stand-in called from Python imports numba, compiles (or loads from the cache) and gives
    what the Python function gives; pickled then (numba's form), it loads as the module's dispatcher."""
    code = (
        "import pickle, sys\n"
        "import numpy as np\n"
        "from bipedlab import terrain, _jit\n"
        "f = terrain.terrain_height\n"
        "print('lazy:', isinstance(f, _jit.Lazy), 'numba' in sys.modules)\n"
        "T = terrain.Stairs(rise=0.1, tread=0.362).packed()\n"
        "xs = np.linspace(-0.5, 2.0, 23)\n"
        "got = [f(T, x) for x in xs]\n"
        "want = [f.py_func(T, x) for x in xs]\n"
        "print('numba:', 'numba' in sys.modules, _jit.active(), got == want, len(set(got)) > 2)\n"
        "print('pickle:', pickle.loads(pickle.dumps(f)) is terrain.terrain_height)\n"
    )
    out = _run(code, BIPEDLAB_CORE="numba")
    assert "lazy: True False" in out, out
    assert "numba: True True True True" in out, out
    assert "pickle: True" in out, out


def test_numba_imports_after_bipedlab_beside_another_librarys_lazy_proxy():
    """The swap at numba's import walks every loaded module's globals; an object there whose
    ``__class__`` raises (a lazy proxy, as Django's settings before configuration) must not
    break the user's ``import numba``, nor stop the swap."""
    code = (
        "import sys, types\n"
        "class Proxy:\n"
        "    @property\n"
        "    def __class__(self):\n"
        "        raise RuntimeError('settings are not configured')\n"
        "user = types.ModuleType('user_settings')\n"
        "user.settings = Proxy()\n"
        "sys.modules['user_settings'] = user\n"
        "import bipedlab\n"
        "from bipedlab import _jit\n"
        "from bipedlab.sim import _core\n"
        "import numba\n"
        "from numba.core.registry import CPUDispatcher\n"
        "print('swapped:', _jit.active(), isinstance(_core.advance, CPUDispatcher))\n"
    )
    assert "swapped: True True" in _run(code)


def test_a_failing_swap_warns_and_numba_still_imports():
    """A bipedlab bug in the swap must not break numba's import: a warning says what failed,
    and the stand-ins, left as they are, raise the error when called."""
    code = (
        "import sys, warnings\n"
        "import numpy as np\n"
        "from bipedlab import _jit, _numba_inline, terrain\n"
        "def broken():\n"
        "    raise RuntimeError('a bipedlab bug')\n"
        "_numba_inline.install = broken\n"
        "with warnings.catch_warnings(record=True) as said:\n"
        "    warnings.simplefilter('always')\n"
        "    import numba\n"
        "print('imported:', 'numba' in sys.modules, _jit.active(),\n"
        "      ['a bipedlab bug' in str(w.message) for w in said if w.category is RuntimeWarning])\n"
        "try:\n"
        "    terrain.terrain_height(np.zeros(4), 0.0)\n"
        "except RuntimeError as exc:\n"
        "    print('call:', exc)\n"
    )
    out = _run(code)
    assert "imported: True False [True]" in out, out
    assert "call: a bipedlab bug" in out, out


def test_stand_ins_pickle_by_name_only_where_the_name_leads_back_to_them():
    """A module-level stand-in pickles by name without importing numba; a closure's
    (``engine._checked_forward_dynamics``) and a re-decorated function's (``sim/_core.py``'s
    inlined ``terrain_height``, the Python function of ``bipedlab.terrain``'s) pickle as numba's
    dispatchers do, and load as those dispatchers, options included."""
    code = (
        "import pickle, sys\n"
        "from bipedlab import _jit, terrain\n"
        "from bipedlab.dynamics import engine\n"
        "from bipedlab.sim import _core\n"
        "named = terrain.terrain_height\n"
        "print('by name:', pickle.loads(pickle.dumps(named)) is named, 'numba' in sys.modules)\n"
        "held = [engine._checked_forward_dynamics(3, 2), _core.terrain_height]  # a list: not swapped\n"
        "print('stand-ins:', [type(f) is _jit.Lazy for f in held])\n"
        "back = [pickle.loads(pickle.dumps(f)) for f in held]\n"
        "print('loaded:', [b is f.dispatcher() for b, f in zip(back, held)])\n"
        "print('inlined:', back[1].py_func is terrain.terrain_height.py_func,\n"
        "      back[1].targetoptions.get('inline'))\n"
    )
    out = _run(code)
    assert "by name: True False" in out, out
    assert "stand-ins: [True, True]" in out, out
    assert "loaded: [True, True]" in out, out
    assert "inlined: True always" in out, out


def test_numba_found_by_another_meta_path_finder_is_watched_too():
    """numba found by a finder other than ``PathFinder`` (an editable install's or a bundler's,
    on ``sys.meta_path``): its import still swaps the dispatchers in."""
    code = (
        "import importlib.machinery, os, sys\n"
        "site = [p for p in sys.path if p and os.path.isfile(os.path.join(p, 'numba', '__init__.py'))]\n"
        "class Editable:  # top-level packages from `site`, which sys.path no longer names\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        return None if path is not None else importlib.machinery.PathFinder.find_spec(name, site)\n"
        "for p in site:\n"
        "    sys.path.remove(p)\n"
        "sys.meta_path.append(Editable())\n"
        "import bipedlab\n"
        "from bipedlab import _jit\n"
        "print('before:', 'numba' in sys.modules, _jit.active(), bool(site))\n"
        "import numba\n"
        "print('after:', os.path.dirname(os.path.dirname(numba.__file__)) in site, _jit.active())\n"
    )
    out = _run(code)
    assert "before: False False True" in out, out
    assert "after: True True" in out, out


@pytest.mark.skipif(_ccore.library_path() is None or _ccore.load() is None, reason=_NO_C)
def test_a_batch_on_the_c_core_imports_no_numba_and_counts_threads_as_numba_would():
    """A batch and its lanes on the C core (sim/batch.py, D110 (ownreuse)): the robots over Python threads,
    their count NUMBA_NUM_THREADS read without numba (here 3), a count outside 1..3 refused as before; the
    Results bitwise those of simulate one by one; and numba, imported afterwards, reads the same limit."""
    code = (
        "import sys\n"
        "import bipedlab\n"
        "from bipedlab import Scenario, simulate\n"
        "from bipedlab.sim import batch\n"
        "jobs = [Scenario(steps=2).build(), Scenario(steps=2, controller='smc').build()]\n"
        "got = batch.simulate_jobs(jobs)\n"
        "lanes = batch.simulate_jobs(jobs, threads=2, lanes=True)\n"
        "want = [simulate(p, c, **kw) for p, c, kw in jobs]\n"
        "same = all(a.status == b.status and a.theta.tobytes() == b.theta.tobytes()\n"
        "           and a.tau.tobytes() == b.tau.tobytes() and a.events == b.events\n"
        "           for a, b in zip(got, want))\n"
        "print('batch:', same, [r.n_steps for r in lanes], batch._thread_limit())\n"
        "for bad in (4, 0, True, 2.0):\n"
        "    try:\n"
        "        batch.simulate_jobs(jobs[:1], threads=bad)\n"
        "    except ValueError as err:\n"
        "        print('refused:', err)\n"
        "print('numba:', 'numba' in sys.modules)\n"
        "import numba\n"
        "print('numba limit:', numba.config.NUMBA_NUM_THREADS)\n"
    )
    out = _run(code, BIPEDLAB_CORE="c", NUMBA_NUM_THREADS="3")
    assert "batch: True [2, 2] 3" in out, out
    for bad in ("4", "0", "True", "2.0"):
        assert f"refused: threads must be an integer in 1..3 (NUMBA_NUM_THREADS), got {bad}\n" in out, out
    assert "numba: False" in out, out
    assert "numba limit: 3" in out, out
