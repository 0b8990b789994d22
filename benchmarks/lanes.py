"""Plant integration, one robot at a time against one robot per SIMD lane (issue 8).

Times ``steps`` RK4 substeps (h = 0.5 ms, torques held) of ``LANES`` perturbed
``tzafestas-small`` plants: the simulator's scalar ``rk4_step`` called robot by robot from a
compiled loop, and :meth:`bipedlab.dynamics.lanes.LaneGroup.rk4` advancing all of them at
once. Prints the median ns per robot-substep of each, their ratio, the largest difference of
the final states, and the plant-only real-time factor per core they imply (2000 substeps per
simulated second); then :func:`bipedlab.dynamics.lanes.rk4_record` as the closed loop
(``sim/_lanes_loop.py``) calls it, 4 substeps (one 2 ms control period) per call from a
compiled loop, with its record of every substep. Then the forward dynamics of one model at N = 10^4 states:
``kernels.forward_dynamics_batch`` (row by row) against ``lanes.forward_dynamics_many``.
One thread.

    python benchmarks/lanes.py [--repeats R] [--steps N] [--record-only]

``--record-only`` prints the ``rk4_record`` line alone (for alternating two source trees).
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from bipedlab import models  # noqa: E402
from bipedlab.dynamics import kernels as K  # noqa: E402
from bipedlab.dynamics import lanes  # noqa: E402
from bipedlab.sim import _core  # noqa: E402


@njit(cache=True)
def _scalar(Ps, X, tau, h, steps):
    """Robot by robot: the simulator's rk4_step with the accepted state's libm sincos."""
    n = 5
    W = np.zeros((5, 2 * n))
    s, c, s0, c0, acc = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    D = np.zeros((n, n))
    x, xo = np.zeros(2 * n), np.zeros(2 * n)
    for r in range(X.shape[0]):
        x[:] = X[r]
        for _ in range(steps):
            K._trig(x, s0, c0, n)
            _core.rk4_step(Ps[r], x, tau[r], h, n, xo, W, s, c, D, acc, s0, c0)
            x[:] = xo
        X[r] = x
    return X


@njit(cache=False)  # not cached: it inlines nothing, but its callee's tree varies between runs
def _record_calls(B, X, h, calls, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk):
    """``calls`` calls of rk4_record of ``steps`` substeps each, as the lane loop makes them."""
    for _ in range(calls):
        lanes.rk4_record(B, X, h, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk)


def record(group, x0, tau, h, total, repeats, steps=4):
    """Median ns per robot-substep of rk4_record, ``total`` substeps in calls of ``steps``."""
    n, k, L = group.n, group.k, lanes.LANES
    group._set("x", x0, 2 * n)
    group._set("tau", tau, k)
    o = group.layout
    B = group.buffer.reshape(-1)
    Rx = np.empty((steps + 1) * 2 * n * L)
    Rs, Rc = np.empty((steps + 1) * n * L), np.empty((steps + 1) * n * L)
    Ra, Rok, Wk = np.empty(steps * n * L), np.empty(steps * L), np.empty(lanes.record_workspace(n))
    X0 = B[o["x"] * L : (o["x"] + 2 * n) * L].copy()
    calls = total // steps
    _record_calls(B, X0.copy(), h, 2, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk)
    ts = []
    for _ in range(repeats):
        X = X0.copy()
        t = time.perf_counter()
        _record_calls(B, X, h, calls, steps, n, k, Rx, Ra, Rs, Rc, Rok, Wk)
        ts.append(time.perf_counter() - t)
    ns, lo = (f(ts) * 1e9 / (calls * steps * L) for f in (np.median, np.min))
    print(f"  lanes (rk4_record, {steps} substeps per call, as the lane loop): {ns:7.1f} ns per robot-substep"
          f" (min {lo:.1f}; plant alone {1e9 / (2000 * ns):6.0f}x real time per core; "
          f"all positive definite: {bool((Rok == 1.0).all())})")  # fmt: skip
    return X.reshape(2 * n, L).T


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--record-only", action="store_true", help="only the rk4_record line")
    args = ap.parse_args()
    m = models.get("tzafestas-small")
    L = lanes.LANES
    plants = [m.perturbed(mass=f, inertia=2.0 - f) for f in np.linspace(0.8, 1.2, L)]
    Ps = np.array([p.engine.packed(0) for p in plants])
    rng = np.random.default_rng(0)
    x0 = np.c_[rng.uniform(-0.05, 0.05, (L, 5)), rng.uniform(-0.2, 0.2, (L, 5))]
    x0[:, 1] += 0.1
    # Torques that hold the posture against gravity at x0 (so the robots stay near it).
    tau = np.array([np.linalg.lstsq(p.input_matrix, p.engine.gravity(x[:5]), rcond=None)[0]
                    for p, x in zip(plants, x0, strict=True)])  # fmt: skip
    group = lanes.pack(Ps)
    h = 5e-4
    if args.record_only:
        record(group, x0, tau, h, args.steps, args.repeats)
        return
    a = _scalar(Ps, x0.copy(), tau, h, 10)
    b, ok = group.rk4(x0, tau, h, 10)
    ts, tl = [], []
    for _ in range(args.repeats):
        t = time.perf_counter()
        a = _scalar(Ps, x0.copy(), tau, h, args.steps)
        ts.append(time.perf_counter() - t)
        t = time.perf_counter()
        b, ok = group.rk4(x0, tau, h, args.steps)
        tl.append(time.perf_counter() - t)
    per = 1e9 / (args.steps * L)
    s_ns, l_ns = np.median(ts) * per, np.median(tl) * per
    print(f"{L} tzafestas-small plants, {args.steps} RK4 substeps of 0.5 ms each, median of {args.repeats}")
    print(f"  scalar rk4_step, robot by robot: {s_ns:7.1f} ns per robot-substep "
          f"(plant alone {1e9 / (2000 * s_ns):6.0f}x real time per core)")  # fmt: skip
    print(f"  lanes (LaneGroup.rk4):           {l_ns:7.1f} ns per robot-substep "
          f"(plant alone {1e9 / (2000 * l_ns):6.0f}x real time per core)")  # fmt: skip
    print(f"  ratio scalar / lanes: {s_ns / l_ns:.2f}x; all positive definite: {bool(ok.all())}; "
          f"largest state difference after {args.steps} substeps: {np.abs(a - b).max():.1e}")  # fmt: skip
    xr = record(group, x0, tau, h, args.steps, args.repeats)
    print(f"  rk4_record against LaneGroup.rk4 after {args.steps} substeps: {np.abs(xr - b).max():.1e}")
    batch(args.repeats)


def batch(repeats: int, N: int = 10_000) -> None:
    P = models.get("tzafestas-small").engine.packed(0)
    rng = np.random.default_rng(1)
    th, dth, tau = rng.uniform(-1, 1, (N, 5)), rng.uniform(-3, 3, (N, 5)), rng.uniform(-10, 10, (N, 4))
    out = np.empty((N, 5))
    K.forward_dynamics_batch(P, th, dth, tau, out)
    lanes.forward_dynamics_many(P, th, dth, tau)
    ts, tl = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        K.forward_dynamics_batch(P, th, dth, tau, out)
        ts.append(time.perf_counter() - t)
        t = time.perf_counter()
        got = lanes.forward_dynamics_many(P, th, dth, tau)
        tl.append(time.perf_counter() - t)
    s_ns, l_ns = np.median(ts) / N * 1e9, np.median(tl) / N * 1e9
    rel = (np.abs(got - out) / (np.abs(out) + 1.0)).max()
    print(f"forward dynamics of tzafestas-small at {N} states, median of {repeats}")
    print(f"  kernels.forward_dynamics_batch: {s_ns:6.1f} ns per state ({1e3 / s_ns:5.1f} M states/s)")
    print(f"  lanes.forward_dynamics_many:    {l_ns:6.1f} ns per state ({1e3 / l_ns:5.1f} M states/s)")
    print(f"  ratio {s_ns / l_ns:.2f}x; largest relative difference {rel:.1e}")


if __name__ == "__main__":
    main()
