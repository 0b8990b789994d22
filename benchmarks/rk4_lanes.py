"""Throughput of RK4 substeps of the 5-link dynamics advanced for K robots at once, one thread.

The question (issue 8, and the latency bound of W1 in docs/benchmarks.md): one robot's RK4
substep is a dependency chain (four derivatives, each ending in the mass-matrix solve), so a
core runs it at its latency. Do K independent robots advanced *stage-interleaved* (stage 1 of
every lane, then stage 2 of every lane, ...) run faster per substep, the out-of-order core
overlapping the lanes' chains? Each lane integrates its own state (distinct initial rates,
fixed torques) for ``count`` substeps; the per-lane arithmetic is that of ``_core.rk4_step``
(the same derivative leaf, the same angle-addition trigonometry), so a lane's result is
checked bit for bit against ``rk4_step`` applied to it alone.

    python benchmarks/rk4_lanes.py [--count N] [--repeats R]
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from bipedlab import models  # noqa: E402
from bipedlab.dynamics import kernels as K  # noqa: E402
from bipedlab.sim import _core as C  # noqa: E402


@njit(cache=False, nogil=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def lanes_rk4(P, X, tau, h, count, W, S0, C0, S, Cc, D, acc):
    """``count`` RK4 substeps of every lane of X (K x 10), stage-interleaved across lanes."""
    nl = X.shape[0]
    a = 0.5 * h
    for _ in range(count):
        for j in range(nl):
            for i in range(5):
                v = X[j, i]
                S0[j, i] = np.sin(v)
                C0[j, i] = np.cos(v)
            K.state_derivative_fused_into(P, X[j], S0[j], C0[j], tau, W[j, 0], D[j], acc[j])
        for st in range(1, 4):
            c = h if st == 3 else a
            for j in range(nl):
                tmp = W[j, 4]
                for i in range(10):
                    tmp[i] = X[j, i] + c * W[j, st - 1, i]
                K._shift_trig(S0[j], C0[j], tmp, W[j, st - 1], c, S[j], Cc[j], 5)
                K.state_derivative_fused_into(P, tmp, S[j], Cc[j], tau, W[j, st], D[j], acc[j])
        for j in range(nl):
            for i in range(10):
                X[j, i] = X[j, i] + h / 6.0 * (W[j, 0, i] + 2.0 * W[j, 1, i] + 2.0 * W[j, 2, i] + W[j, 3, i])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=20000, help="substeps per lane per timing")
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args()
    m = models.get("tzafestas-small")
    P = m.engine.packed(0)
    th = np.array([0.1, -0.2, 0.05, 0.3, -0.1])
    tau = np.array([1.0, -2.0, 0.5, 0.3])
    h = 5e-4
    rng = np.random.default_rng(0)

    def fresh(nl):
        X = np.tile(np.concatenate([th, np.zeros(5)]), (nl, 1))
        X[:, 5:] = rng.normal(0.0, 0.5, (nl, 5))
        ws = (np.zeros((nl, 5, 10)), np.zeros((nl, 5)), np.zeros((nl, 5)), np.zeros((nl, 5)),
              np.zeros((nl, 5)), np.zeros((nl, 5, 5)), np.zeros((nl, 5)))  # fmt: skip
        return X, ws

    # Check: a lane of the interleaved loop is rk4_step on that lane alone, bit for bit.
    X, ws = fresh(4)
    x1 = X[2].copy()
    lanes_rk4(P, X, tau, h, 3, *ws)
    xo, W1 = np.empty(10), np.zeros((8, 10))
    for _ in range(3):
        s0, c0 = np.sin(x1[:5]), np.cos(x1[:5])
        C.rk4_step(P, x1, tau, h, 5, xo, W1, np.empty(5), np.empty(5), np.zeros((5, 5)), np.empty(5), s0, c0)
        x1 = xo.copy()
    assert np.array_equal(X[2], x1), "a lane differs from rk4_step on it alone"
    print(f"{'lanes K':>8} {'ns per substep per lane':>24} {'throughput vs K = 1':>20}")
    base = None
    for nl in (1, 2, 4, 8):
        X, ws = fresh(nl)
        lanes_rk4(P, X, tau, h, 10, *ws)
        ts = []
        for _ in range(args.repeats):
            X, ws = fresh(nl)
            t0 = time.perf_counter()
            lanes_rk4(P, X, tau, h, args.count, *ws)
            ts.append(time.perf_counter() - t0)
        ns = float(np.median(ts)) / (args.count * nl) * 1e9
        base = base or ns
        print(f"{nl:>8} {ns:>24.1f} {base / ns:>19.2f}x")


if __name__ == "__main__":
    main()
