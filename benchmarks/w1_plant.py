"""W1's plant alone in C and in numba: the ceiling of ``walk.py``'s ratio targets, per core (D41).

``walk.py``'s "bipedlab plant only" row replays torques through numba's copy of the simulator's
5-link substep (``walk._bipedlab_plant``). With the C core the loop runs C's substep, whose
derivative leaves out the biped's zero couplings (D41), so the ceiling of the C loop is C's own
plant: ``bl_plant_replay`` (``_csrc/core.c``), the same replay. This script replays W1's own
torques (its log, 2484 samples, from W1's initial state, the stance foot pinned: the same ODE as
W1 until its first touchdown, checked) through both, alternated, and prints the CPU time of
each (median, minimum) beside W1's loop (``PreparedRun.advance``, as ``w1_loop.py``).

    python benchmarks/w1_plant.py [--runs 100] [--lib PATH]
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import ctypes  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from bipedlab import _ccore  # noqa: E402
from w1_loop import w1_prepare  # noqa: E402
from walk import SUB, H, _bipedlab_plant  # noqa: E402

_D = ctypes.POINTER(ctypes.c_double)


def c_plant(lib, P, taus, x0, X):
    """bl_plant_replay: X gets the state at each sample."""
    f = lib.bl_plant_replay
    f.restype = ctypes.c_int
    f.argtypes = [_D, _D, ctypes.c_int, _D, ctypes.c_double, ctypes.c_int, _D]
    ok = f(P.ctypes.data_as(_D), taus.ctypes.data_as(_D), taus.shape[0], x0.ctypes.data_as(_D), H, SUB,
           X.ctypes.data_as(_D))  # fmt: skip
    if not ok:
        raise SystemExit("bl_plant_replay: not a 5-link / 4-input model")
    return X


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--lib", help="a built C core to load instead of the package's")
    args = ap.parse_args(argv)
    lib = _ccore.load()
    if args.lib:
        lib = ctypes.CDLL(os.path.abspath(args.lib))
        _ccore._declare(lib)
        _ccore._lib = lib
    make = w1_prepare()
    run = make()
    run.advance()
    res = run.finish()
    taus = np.ascontiguousarray(res.tau[:-1])  # the last row (the final state) has no torque
    P = np.ascontiguousarray(run.Ps[0])
    x0 = np.concatenate([res.theta[0], res.dtheta[0]])
    Xc, Xn = np.empty((taus.shape[0] + 1, 10)), np.empty((taus.shape[0] + 1, 10))
    has_c = hasattr(lib, "bl_plant_replay")  # a build before D41 has no C plant: numba's alone
    if has_c:
        c_plant(lib, P, taus, x0, Xc)
    else:
        _bipedlab_plant(P, taus, x0, H, SUB, Xc)
    _bipedlab_plant(P, taus, x0, H, SUB, Xn)
    k = int(np.count_nonzero(res.t < res.impacts[0].time - 1e-12)) - 1  # last sample before touchdown
    d_cn = float(np.max(np.abs(Xc[: k + 1, :5] - Xn[: k + 1, :5])))
    d_w1 = float(np.max(np.abs(Xc[: k + 1, :5] - res.theta[: k + 1])))
    if not (d_cn < 1e-9 and d_w1 < 1e-7):  # walk.py's checks: a wrong plant is never timed
        raise SystemExit(f"the plants disagree before the first touchdown: {d_cn:.3g}, {d_w1:.3g} rad")
    cpu = {"C plant": [], "numba plant": [], "W1 loop (C)": []}
    for _ in range(args.runs):
        r = make()
        t0 = time.process_time_ns()
        r.advance()
        cpu["W1 loop (C)"].append(time.process_time_ns() - t0)
        if has_c:
            t0 = time.process_time_ns()
            c_plant(lib, P, taus, x0, Xc)
            cpu["C plant"].append(time.process_time_ns() - t0)
        t0 = time.process_time_ns()
        _bipedlab_plant(P, taus, x0, H, SUB, Xn)
        cpu["numba plant"].append(time.process_time_ns() - t0)
    print(f"{taus.shape[0]} samples, {taus.shape[0] * SUB} substeps; to the first touchdown (sample {k}): "
          f"|C plant - numba plant| {d_cn:.2g} rad, |C plant - W1| {d_w1:.2g} rad")  # fmt: skip
    med = {key: statistics.median(v) * 1e-6 for key, v in cpu.items() if v}
    for key, v in cpu.items():
        if v:
            print(f"  {key:<12} CPU median {med[key]:.3f} ms, min {min(v) * 1e-6:.3f} ms")
    vs_c = f"{med['C plant'] / med['W1 loop (C)']:.3f} of the C plant's speed; " if has_c else ""
    print(f"  W1 loop: {vs_c}{med['numba plant'] / med['W1 loop (C)']:.3f} of the numba plant's; "
          f"load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
