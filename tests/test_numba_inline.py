"""numba's inliner copies the callee's IR with one memo per IR (bipedlab._numba_inline): the
same IR as its block-by-block copy, in time linear in the callee's size."""

from __future__ import annotations

import copy

import numpy as np
from numba import njit
from numba.core import inline_closurecall as icc
from numba.core.compiler import run_frontend

from bipedlab import _numba_inline
from bipedlab.dynamics import kernels as K


@njit(inline="always")
def _square(x):
    return x * x


@njit(inline="always")
def _poly(x, n):
    acc = 0.0
    for i in range(n):
        if i % 2:
            acc += _square(x) * i
        else:
            acc -= x
    return acc


@njit
def _caller(x, n):
    return _poly(x, n) + _poly(-x, n)


def _blockwise(the_ir):
    """numba's own copy_ir: each block deep-copied with a memo of its own."""
    out = the_ir.copy()
    out.blocks = {label: copy.deepcopy(b) for label, b in the_ir.blocks.items()}
    return out


def _shared(the_ir):
    shim = _numba_inline._SharedMemoCopy()
    out = the_ir.copy()
    out.blocks = {label: shim.deepcopy(b) for label, b in the_ir.blocks.items()}
    return out


def _dump(func_ir) -> dict:
    return {label: [str(s) for s in b.body] for label, b in func_ir.blocks.items()}


def test_the_shared_memo_copy_is_the_blockwise_copy_statement_for_statement():
    f_ir = run_frontend(K._schur5_solve.py_func)  # a large single-scope body: 5x5 block solve
    slow, fast = _blockwise(f_ir), _shared(f_ir)
    assert sorted(slow.blocks) == sorted(fast.blocks) == sorted(f_ir.blocks)
    assert _dump(slow) == _dump(fast) == _dump(f_ir)
    # one scope copy shared by every block (numba's copy made one per block), equal to the source's
    assert len({id(b.scope) for b in fast.blocks.values()}) == 1
    assert len({id(b.scope) for b in slow.blocks.values()}) == len(slow.blocks)
    scope = next(iter(fast.blocks.values())).scope
    assert scope is not next(iter(f_ir.blocks.values())).scope
    assert scope.localvars._con.keys() == next(iter(f_ir.blocks.values())).scope.localvars._con.keys()
    # a deep copy: the copy's statements are new objects, mutating them leaves the source alone
    label = next(iter(fast.blocks))
    fast.blocks[label].body.clear()
    assert f_ir.blocks[label].body


# The copy's speed (one scope copy for the whole body instead of one per block) is a timing, so
# it is not asserted here (timed tests flake on shared machines; one did in CI under load): the
# test above checks its cause, one shared scope (the compile time it saves: docs/decisions.md).

def test_installed_at_import_and_inlined_code_still_computes_the_same():
    assert getattr(icc.InlineWorker.inline_ir, "_bipedlab_shared_memo", False)
    for x, n in [(0.5, 0), (1.5, 7), (-2.0, 10)]:
        assert _caller(x, n) == _caller.py_func(x, n)
    # the block solve (a leaf that inlines its building blocks at IR level), compiled afresh
    # through numba's own inliner and through the patched one: the same numbers, bit for bit
    patched = icc.InlineWorker.inline_ir
    opts = dict(_nrt=False, fastmath={"contract"})
    try:
        icc.InlineWorker.inline_ir = patched.__wrapped__
        plain = njit(**opts)(K._solve5.py_func)
        plain.compile("(float64[:, ::1], float64[::1])")
    finally:
        icc.InlineWorker.inline_ir = patched
    shared = njit(**opts)(K._solve5.py_func)
    shared.compile("(float64[:, ::1], float64[::1])")
    rng = np.random.default_rng(3)
    for cond in (1.0, 1e3, 1e9):  # the last one takes the LDL^T fallback
        q, _ = np.linalg.qr(rng.normal(size=(5, 5)))
        a = q @ np.diag(np.geomspace(1.0, cond, 5)) @ q.T
        b1 = rng.normal(size=5)
        b2 = b1.copy()
        assert plain(a.copy(), b1) == shared(a.copy(), b2)
        assert np.array_equal(b1, b2)
