"""Two builds of the C core on W1's loop in one process, alternated run by run (D41).

    python benchmarks/w1_loop_ab.py A.so B.so [--runs 200]

Each library is loaded with ctypes (from its own path) and swapped into ``bipedlab._ccore``
before each run; runs alternate A, B, A, B, ... so that the host's load hits both alike. The
CPU time (``time.process_time_ns``) of ``PreparedRun.advance`` (the loop alone, as
``w1_loop.py``), median and minimum; and whether the two builds give W1 the same theta
(max |delta|).
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import ctypes  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from bipedlab import _ccore  # noqa: E402
from w1_loop import w1_prepare  # noqa: E402


def load(path, tmp, tag):
    """The library at ``path``, loaded from a copy of its own (two same-named files would be one)."""
    dst = os.path.join(tmp, f"lib_{tag}.so")
    shutil.copy(path, dst)
    lib = ctypes.CDLL(dst)
    _ccore._declare(lib)
    return lib


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--runs", type=int, default=200)
    args = ap.parse_args(argv)
    _ccore.load()
    make = w1_prepare()
    with tempfile.TemporaryDirectory() as tmp:
        libs = {"A": load(args.a, tmp, "A"), "B": load(args.b, tmp, "B")}
        theta = {}
        for tag, lib in libs.items():
            _ccore._lib = lib
            r = make()
            r.advance()
            res = r.finish()
            theta[tag] = res.theta
            assert res.status.name == "COMPLETED_STEPS", (tag, res.status)
        cpu = {"A": [], "B": []}
        for _ in range(args.runs):
            for tag, lib in libs.items():
                _ccore._lib = lib
                r = make()
                t0 = time.process_time_ns()
                r.advance()
                cpu[tag].append((time.process_time_ns() - t0) * 1e-6)
    same = theta["A"].shape == theta["B"].shape
    d = float(np.max(np.abs(theta["A"] - theta["B"]))) if same else float("nan")
    for tag in "AB":
        print(f"{tag}: median {statistics.median(cpu[tag]):.3f} ms, min {min(cpu[tag]):.3f} ms")
    ratio = statistics.median(cpu["A"]) / statistics.median(cpu["B"])
    print(f"A / B (median): {ratio:.3f}; max |theta_A - theta_B| {d:.3g} rad; load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
