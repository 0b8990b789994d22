"""The lane loop on the C core (``_csrc/lanes.c``, D40 (clanes)): its ctypes wrappers.

``sim/batch.py`` calls :func:`drive_lanes` for ``advance_batch(..., lanes=True)`` when the
compiled core is built (:func:`bipedlab._ccore.use_c`), in place of the numba
``sim._lanes_loop.drive_lanes``: the same arguments, the same results to rounding, and
nothing compiled by numba. The groups run on Python threads (ctypes releases the GIL for
each call), as the C batch without lanes runs its robots; each group is one call of
``bl_lanes_drive_group``, which advances its robots to the end of their runs.

The prototypes come from ``_csrc/lanes.h`` like every other (``_csig.py``, D42).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import _ccore as CC

#: bl_lanes_drive_group's own return codes (lanes.h).
OK, NO_SIZE, NO_MEMORY, BAD_SCRATCH = 0, 1, 2, 3
#: The sizes (links, inputs) with generated lane code (lanes_codegen.SIZES).
SIZES = ((5, 4), (3, 3))


def library():
    """The C library (None when it is not built). Its lane functions' prototypes are declared
    with every other's, from the headers (``lanes.h``, through the generated ``_csig.py``)."""
    return CC.load()


def _p(a, name, dtype=CC._F64) -> int:
    return CC._ptr(a, name, dtype)


def _cols(a) -> int:
    return a.shape[1] if a.ndim == 2 else 1


def drive_lanes(groups, sizes, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off, kinds, cp,
                cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas, scratch, codes, prow, otau,
                nrows, steps, threads=1):  # fmt: skip
    """``sim._lanes_loop.drive_lanes`` in C: every group (rows of ``groups``, ``sizes[g]``
    members each) to the end, the groups spread over ``threads`` Python threads.

    The arguments are the numba function's (``prow``, ``otau`` and ``nrows`` are accepted
    for that and not used: the C side takes the lane layout from the generated
    ``lanes_generated.h``). Raises ValueError for a model size without lane code, as the
    numba loop does, before anything runs."""
    del prow, otau, nrows  # the generated header's
    lib = library()
    size = (int(Ps[0, 0, 0]), int(Ps[0, 0, 3]))
    if size not in SIZES:
        have = " and ".join(map(str, SIZES))
        raise ValueError(f"the lanes have code for (links, inputs) = {have}, got {size}")
    i64 = CC._I64
    groups = np.ascontiguousarray(groups, dtype=np.int64)
    shared = (
        _p(Ps, "Ps"), Ps.shape[2], _p(T, "T"), _p(t_off, "t_off", i64), _p(RL, "RL"), _p(O, "O"),
        O.shape[1], _p(LIM, "LIM"), LIM.shape[1], _p(X, "X"), X.shape[1], _p(Lg, "Lg"),
        _p(lg_off, "lg_off", i64), Lg.shape[1], _p(Ev, "Ev"), _p(ev_off, "ev_off", i64), Ev.shape[1],
        _p(Im, "Im"), _p(im_off, "im_off", i64), Im.shape[1], _p(kinds, "kinds", i64), _p(cp, "cp"),
        _p(cp_off, "cp_off", i64), _p(cs, "cs"), _p(cs_off, "cs_off", i64), _p(rp, "rp"),
        _p(rp_off, "rp_off", i64), _p(nm, "noise_meas"), _p(nm_off, "nm_off", i64), _cols(nm),
        _p(nt, "noise_tau"), _p(nt_off, "nt_off", i64), _cols(nt), _p(ext, "ext"), ext.shape[1],
        _p(meas, "meas"), meas.shape[1], _p(scratch, "scratch"), scratch.shape[1], _p(codes, "codes", i64),
        int(steps),
    )  # fmt: skip
    base = groups.ctypes.data
    row = groups.strides[0]
    f = lib.bl_lanes_drive_group

    def one(g):
        rc = f(base + g * row, int(sizes[g]), *shared)
        if rc != OK:
            raise RuntimeError(f"bl_lanes_drive_group: error {rc} (1 size, 2 memory, 3 scratch: lanes.h)")

    count = groups.shape[0]
    threads = max(1, min(int(threads), count))
    if threads > 1:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            list(pool.map(one, range(count)))
    else:
        for g in range(count):
            one(g)


def rk4_record(B, X, h, steps, n, k, Rx, Ra, Rs, Rc, Rok):
    """``dynamics.lanes.rk4_record`` in C (the substeps' workspace is the C side's own)."""
    rc = library().bl_lanes_rk4_record(
        _p(B, "B"), _p(X, "X"), float(h), int(steps), int(n), int(k), _p(Rx, "Rx"), _p(Ra, "Ra"),
        _p(Rs, "Rs"), _p(Rc, "Rc"), _p(Rok, "Rok"),
    )  # fmt: skip
    if rc != OK:
        raise ValueError(f"no lane code for {n} links and {k} inputs")


def screen(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad):
    """``sim._lanes_loop._screen`` in C."""
    rc = library().bl_lanes_screen(
        _p(M, "M"), _p(Rx, "Rx"), _p(Ra, "Ra"), _p(Rs, "Rs"), _p(Rc, "Rc"), _p(Rok, "Rok"), int(steps),
        int(n), int(nw), _p(bad, "bad"),
    )  # fmt: skip
    if rc != OK:
        raise ValueError(f"no lane screen for {n} links")


def sincos_into(x, s, c):
    """``dynamics.lanes.sincos_into`` in C."""
    library().bl_lanes_sincos_into(_p(x, "x"), x.shape[0], _p(s, "s"), _p(c, "c"))
