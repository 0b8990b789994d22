"""C leaf kernels against their numba originals: compile time, and the speed of the
integrator's derivative (``state_derivative_forced_into``) and the computed-torque law on the
5-link model (tzafestas-small), in one process.

On a shared machine the median mixes in other processes' load: the minimum and the 10th
percentile of many short rounds are printed beside it (the rounds alternate the sides, so the
load falls on both alike).

Both sides are timed the same way: a compiled loop (numba: an ``@njit`` loop; C: a loop in a
C harness compiled with the leaf sources) calls the function ``REPS`` times on the same
inputs, and the time per call is the median over ``ROUNDS`` alternated rounds. Run with the
repository's ``src`` on the path: ``python benchmarks/c_leaf_speed.py``.
"""

from __future__ import annotations

import ctypes
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import c_leaf  # noqa: E402
from bipedlab import models  # noqa: E402
from bipedlab.control import _laws as L  # noqa: E402
from bipedlab.dynamics import kernels as K  # noqa: E402

REPS = 2000
ROUNDS = 301

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <time.h>
#include "kernels.h"
#include "laws.h"

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* Seconds for reps calls of the forced derivative on the same inputs. */
double bench_forced(const double *P, const double *x, const double *s, const double *c, const double *F,
                    double *dx, double *D, double *acc, int reps) {
    int n = (int)P[0];
    double t0 = now();
    for (int r = 0; r < reps; r++) bl_state_derivative_forced_into(P, x, s, c, F, dx, D, n, acc);
    return now() - t0;
}

/* Seconds for reps calls of computed torque on the same measurement. */
double bench_ct(const double *cp, double *cs, const double *meas, int n, const double *qd, const double *dqd,
                const double *ddqd, double *e, double *de, double *tau, double *wk, int reps) {
    double t0 = now();
    for (int r = 0; r < reps; r++) bl_computed_torque(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk);
    return now() - t0;
}
"""


@njit(cache=False, nogil=True)
def _numba_forced(P, x, s, c, F, dx, D, acc, reps):
    ok = True
    for _ in range(reps):
        ok &= K.state_derivative_forced_into(P, x, s, c, F, dx, D, acc)
    return ok


@njit(cache=False, nogil=True)
def _numba_ct(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk, reps):
    for _ in range(reps):
        L.computed_torque(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk)


def compile_times(directory: Path, repeats: int = 3) -> list[dict]:
    out = []
    for i in range(repeats):
        (Path(directory) / f"t{i}").mkdir()
        out.append(c_leaf.build(Path(directory) / f"t{i}")[1])
    return out


def main():
    work = Path(tempfile.mkdtemp())
    times = compile_times(work)
    wall = [t["wall_s"] for t in times]
    cpu = [t["cpu_s"] for t in times]
    print(f"cc of the leaf sources: {times[0]['command']}")
    print(f"  wall {min(wall):.2f} s min / {statistics.median(wall):.2f} s median, ", end="")
    print(f"CPU {min(cpu):.2f} s min / {statistics.median(cpu):.2f} s median ({len(times)} builds)")

    src = work / "harness.c"
    src.write_text(HARNESS)
    libs = {}
    for label, extra in (("C", ()), ("C -march=native", ("-march=native",))):
        lib_path = work / f"libbench{len(libs)}.so"
        subprocess.run(
            [c_leaf.compiler(), *c_leaf.FLAGS, *extra, "-I", str(c_leaf.CSRC), "-shared", "-fPIC", str(src),
             *(str(c_leaf.CSRC / f"{m}.c") for m in c_leaf.LEAF), "-o", str(lib_path), "-lm"],
            check=True,
        )  # fmt: skip
        lib = ctypes.CDLL(str(lib_path))
        ptr = ctypes.c_void_p
        lib.bench_forced.restype = ctypes.c_double
        lib.bench_forced.argtypes = [ptr] * 8 + [ctypes.c_int]
        lib.bench_ct.restype = ctypes.c_double
        lib.bench_ct.argtypes = [ptr, ptr, ptr, ctypes.c_int] + [ptr] * 7 + [ctypes.c_int]
        libs[label] = lib

    # The derivative at a W1-like state of tzafestas-small.
    P = models.get("tzafestas-small").engine.packed(0)
    n = 5
    rng = np.random.default_rng(0)
    th, dth = rng.uniform(-0.5, 0.5, n), rng.normal(0, 1.0, n)
    x = np.concatenate([th, dth])
    s, c = np.sin(th), np.cos(th)
    F = np.empty(2 * n)
    K.force_rows_into(P, rng.normal(0, 30, 4), F)
    dx, D, acc = np.empty(2 * n), np.empty((n, n)), np.empty(n)
    a = lambda arr: arr.ctypes.data  # noqa: E731

    # Computed torque of the default walk's controller at one of its samples.
    from bipedlab.scenario import Scenario

    plant, ctrl, kwargs = Scenario(steps=1).build()
    kind, cp, _, rp = ctrl.compiled()
    ctrl.reset()
    cs = ctrl._cs.copy()
    q, dq = plant.engine.to_relative(th, dth)
    meas = np.concatenate([[0.1, 0.1, 0, 0, 0, 0, 0], th, dth, q, dq, np.zeros(n)])
    n_in = 4
    qd, dqd, ddqd, e, de, tau = (np.zeros(n_in) for _ in range(6))
    wk = np.empty(L.workspace_size(n, n_in))
    L.tracking_errors(cp, rp, meas, n, qd, dqd, ddqd, e, de)

    _numba_forced(P, x, s, c, F, dx, D, acc, 10)  # compile
    _numba_ct(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk, 10)
    names = ("numba", *libs)
    rows = {"forced derivative": {k: [] for k in names}, "computed torque": {k: [] for k in names}}
    for _ in range(ROUNDS):
        t0 = time.perf_counter()
        _numba_forced(P, x, s, c, F, dx, D, acc, REPS)
        rows["forced derivative"]["numba"].append((time.perf_counter() - t0) / REPS)
        t0 = time.perf_counter()
        _numba_ct(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk, REPS)
        rows["computed torque"]["numba"].append((time.perf_counter() - t0) / REPS)
        for label, lib in libs.items():
            sec = lib.bench_forced(a(P), a(x), a(s), a(c), a(F), a(dx), a(D), a(acc), REPS)
            rows["forced derivative"][label].append(sec / REPS)
            sec = lib.bench_ct(
                a(cp), a(cs), a(meas), n, a(qd), a(dqd), a(ddqd), a(e), a(de), a(tau), a(wk), REPS
            )
            rows["computed torque"][label].append(sec / REPS)
    print(f"5-link model, {ROUNDS} alternated rounds of {REPS} calls, ns per call: median / p10 / min")
    for name, per in rows.items():
        nb = statistics.median(per["numba"])
        line = "  ".join(
            f"{k} {1e9 * statistics.median(v):6.1f} / {1e9 * np.percentile(v, 10):5.1f} / {1e9 * min(v):5.1f}"
            f" (median x{statistics.median(v) / nb:.2f})"
            for k, v in per.items()
        )
        print(f"  {name:18s} {line}")


if __name__ == "__main__":
    main()
