"""The controller's packing in W1's flow: repacked every run (as before D66) against the cache (D66).

    python benchmarks/w1_ctl_ab.py [--runs 200]

As ``w1_flow_ab.py``: each W1 run (``prepare``, ``advance``, ``finish``, ``.theta``) follows a bare C
plant replay, the two versions alternated run by run in one process, GC off, CPU time, medians. "A"
is W1's controller with ``compiled`` doing the packing on every call (the code before D66: the
parameters concatenated and the reference packed), "B" the same controller's cached ``compiled``.
Checks that both runs' W1 agree bit for bit first.
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import ctypes  # noqa: E402
import gc  # noqa: E402
import importlib  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from bipedlab import _ccore  # noqa: E402

S = importlib.import_module("bipedlab.sim.simulate")
from w1_python_ab import flow_pieces, w1  # noqa: E402

NOW = time.process_time_ns
PIECES = ("compiled", "prepare", "advance", "finish", "theta", "simulate", "plant")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    args = ap.parse_args(argv)
    m, ct_b, kw = w1()
    _, ct_a, _ = w1()

    def repack():  # the packing before D66, on every call
        return ct_a.kind, ct_a._cp(), ct_a._cs.copy(), ct_a.reference_signal.packed()

    ct_a.compiled = repack
    ctl = {"A": ct_a, "B": ct_b}
    first = {tag: S.simulate(m, c, **kw) for tag, c in ctl.items()}
    a, b = first["A"], first["B"]
    same = [np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True) for k in ("t", "theta", "tau")]
    if not all(same):
        raise SystemExit("the two versions' W1 differ")
    lib = _ccore.load()
    d = ctypes.POINTER(ctypes.c_double)
    f = lib.bl_plant_replay
    f.restype, f.argtypes = ctypes.c_int, [d, d, ctypes.c_int, d, ctypes.c_double, ctypes.c_int, d]
    taus = np.ascontiguousarray(first["A"].tau[:-1])
    X = np.empty((taus.shape[0] + 1, 10))
    P = np.ascontiguousarray(m.engine.packed(0))
    x0 = np.concatenate([kw["initial"][0], kw["initial"][1]])
    ptr = [a.ctypes.data_as(d) for a in (P, taus, x0, X)]
    del first, a, b
    out = {tag: {k: [] for k in PIECES} for tag in ctl}
    gc.disable()
    try:
        for _ in range(args.runs):
            for tag, c in ctl.items():
                f(ptr[0], ptr[1], taus.shape[0], ptr[2], 0.0005, 4, ptr[3])
                t0 = NOW()
                c.compiled()  # the piece alone, cold after the replay
                t1 = NOW()
                out[tag]["compiled"].append(t1 - t0)
                t0 = NOW()
                f(ptr[0], ptr[1], taus.shape[0], ptr[2], 0.0005, 4, ptr[3])
                out[tag]["plant"].append(NOW() - t0)
                pieces = flow_pieces(S.prepare, m, c, kw)
                for k, v in zip(PIECES[1:], pieces, strict=False):
                    out[tag][k].append(v)
    finally:
        gc.enable()
    med = {tag: {k: statistics.median(v) / 1e3 for k, v in o.items()} for tag, o in out.items()}
    print(f"{'us, median':>12} " + " ".join(f"{k:>9}" for k in PIECES))
    for tag in ctl:
        print(f"{tag:>12} " + " ".join(f"{med[tag][k]:9.1f}" for k in PIECES))
    print(f"{'A / B':>12} " + " ".join(f"{med['A'][k] / med['B'][k]:9.3f}" for k in PIECES))
    for tag in ctl:
        print(f"W1 / plant ({tag}): {med[tag]['plant'] / med[tag]['simulate']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
