"""Two versions of ``sim/simulate.py`` on W1 in its real flow, alternated run by run (D62).

    python benchmarks/w1_flow_ab.py OLD/simulate.py NEW/simulate.py [--runs 150]

Each W1 run (``prepare``, ``advance``, ``finish``, then ``.theta``, which ``walk.py``'s timed runner
reads) follows a bare C plant replay (``bl_plant_replay``, 3.6 ms of C), as ``walk.py``'s W1 follows
the previous round's peers: the interpreter is as cold as the loop leaves it (D57). Both files run
on the same package and C library (``w1_python_ab.load``), each run's objects are freed before the
next replay (a Result kept alive across the other version's run moves the allocator's pattern, not
the code's cost), GC off, CPU time (``time.process_time_ns``), medians. Prints each piece per
version, the Python part (everything but ``advance``), W1 against the replay in the same flow, and
the ratios A / B.
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import ctypes  # noqa: E402
import gc  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from bipedlab import _ccore  # noqa: E402
from w1_python_ab import flow_pieces, load, w1  # noqa: E402

NOW = time.process_time_ns
PIECES = ("prepare", "advance", "finish", "theta", "simulate", "plant")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--runs", type=int, default=150)
    args = ap.parse_args(argv)
    m, ct, kw = w1()
    mods = {"A": load(args.a), "B": load(args.b)}
    lib = _ccore.load()
    d = ctypes.POINTER(ctypes.c_double)
    f = lib.bl_plant_replay
    f.restype, f.argtypes = ctypes.c_int, [d, d, ctypes.c_int, d, ctypes.c_double, ctypes.c_int, d]
    first = {tag: s.simulate(m, ct, **kw) for tag, s in mods.items()}
    if not np.array_equal(first["A"].theta, first["B"].theta):
        raise SystemExit("the two versions' W1 differ")
    taus = np.ascontiguousarray(first["A"].tau[:-1])
    X = np.empty((taus.shape[0] + 1, 10))
    P = np.ascontiguousarray(m.engine.packed(0))
    x0 = np.concatenate([kw["initial"][0], kw["initial"][1]])
    ptr = [a.ctypes.data_as(d) for a in (P, taus, x0, X)]
    del first
    out = {tag: {k: [] for k in PIECES} for tag in mods}
    gc.disable()
    try:
        for _ in range(args.runs):
            for tag, s in mods.items():
                t0 = NOW()
                f(ptr[0], ptr[1], taus.shape[0], ptr[2], 0.0005, 4, ptr[3])
                t1 = NOW()
                out[tag]["plant"].append(t1 - t0)
                pieces = flow_pieces(s.prepare, m, ct, kw)
                for k, v in zip(PIECES, pieces, strict=False):
                    out[tag][k].append(v)
    finally:
        gc.enable()
    med = {tag: {k: statistics.median(v) for k, v in o.items()} for tag, o in out.items()}
    for tag, md in med.items():
        pieces = ", ".join(f"{k} {v * 1e-3:.1f}" for k, v in md.items())
        print(f"{tag}: {pieces} us; Python {(md['simulate'] - md['advance']) * 1e-3:.1f} us; "
              f"W1 / plant {md['plant'] / md['simulate']:.3f}")  # fmt: skip
    ratios = ", ".join(f"{k} {med['A'][k] / med['B'][k]:.3f}" for k in PIECES)
    print(f"A / B (medians): {ratios}; load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
