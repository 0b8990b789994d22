"""W1's Python side (``prepare``, ``finish``, ``simulate()``): two versions of ``sim/simulate.py``
in one process, alternated run by run, and ``prepare`` after different predecessors (D57).

    python benchmarks/w1_python_ab.py OLD/simulate.py NEW/simulate.py [--runs 200]
    python benchmarks/w1_python_ab.py --cold [--runs 150]

Each file is executed into a module of its own inside the package ``bipedlab.sim`` (its relative
imports resolve to the installed package: the same options, C library and records), so both run on
the same compiled core and only the Python differs. CPU time (``time.process_time_ns``), GC off,
medians; each version's W1 checked equal to the other's first. ``--cold`` times ``prepare`` right
after another ``prepare``, a one-sample W1, a full W1 and a bare C plant replay (``bl_plant_replay``,
3.6 ms of C): how warm the interpreter is decides what the Python side costs in W1's flow.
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
import types  # noqa: E402

import numpy as np  # noqa: E402

from bipedlab import Flat, _ccore, models  # noqa: E402
from bipedlab.control import ComputedTorque  # noqa: E402
from bipedlab.gaits.tzafestas import walking_gait  # noqa: E402
from bipedlab.scenario import TZAFESTAS_WALK  # noqa: E402
from bipedlab.sim import simulate as _sim  # noqa: E402, F401 - the package's own module, loaded first

NOW = time.process_time_ns


def w1():
    """(model, controller, simulate's keywords) of W1 as ``walk.py`` runs it."""
    m = models.get("tzafestas-small")
    g = walking_gait(m, **TZAFESTAS_WALK[m.name], post_impact_rates=True)
    ct = ComputedTorque(m, g.reference, bandwidth=150.0, outputs=g.outputs, blend=g.blend)
    kw = dict(initial=(g.theta0, g.dtheta0), steps=10, terrain=Flat(), control_period=0.002, substep=0.0005,
              method="rk4", mu=0.66, contact="stop")  # fmt: skip
    return m, ct, kw


def flow_pieces(prepare, model, controller, kw):
    """One W1 in its real sequence, timed piece by piece (CPU ns): prepare, advance, finish,
    the first read of ``theta``, and the whole ``simulate()`` they make up."""
    t0 = NOW()
    r = prepare(model, controller, **kw)
    t1 = NOW()
    r.advance()
    t2 = NOW()
    res = r.finish()
    t3 = NOW()
    res.theta  # noqa: B018 - the first read forms the series (D62)
    t4 = NOW()
    return (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t4 - t0)


def load(path: str):
    """``path`` (a version of sim/simulate.py) executed as a module of the package bipedlab.sim."""
    mod = types.ModuleType("bipedlab.sim.simulate")
    mod.__package__, mod.__file__ = "bipedlab.sim", path
    with open(path) as f:
        exec(compile(f.read(), path, "exec"), mod.__dict__)  # noqa: S102 - the user's own file
    return mod


def ab(a: str, b: str, runs: int) -> None:
    m, ct, kw = w1()
    mods = {"A": load(a), "B": load(b)}
    first = {tag: s.simulate(m, ct, **kw) for tag, s in mods.items()}
    if not np.array_equal(first["A"].theta, first["B"].theta) or first["A"].status != first["B"].status:
        raise SystemExit("the two versions' W1 differ")
    res = {tag: {"prepare": [], "finish": [], "simulate": []} for tag in mods}
    gc.disable()
    for _ in range(runs):
        for tag, s in mods.items():
            t0 = NOW()
            r = s.prepare(m, ct, **kw)
            t1 = NOW()
            r.advance()
            t2 = NOW()
            r.finish()
            t3 = NOW()
            res[tag]["prepare"].append(t1 - t0)
            res[tag]["finish"].append(t3 - t2)
            res[tag]["simulate"].append(t3 - t0)
    gc.enable()
    for tag in mods:
        print(tag, ", ".join(f"{k} {statistics.median(v) * 1e-3:.1f} us" for k, v in res[tag].items()))
    med = {tag: {k: statistics.median(v) for k, v in r.items()} for tag, r in res.items()}
    ratios = ", ".join(f"{k} {med['A'][k] / med['B'][k]:.3f}" for k in med["A"])
    print(f"A / B (medians): {ratios}; load {os.getloadavg()[0]:.2f}")


def cold(runs: int) -> None:
    from bipedlab.sim.simulate import prepare, simulate

    m, ct, kw = w1()
    lib = _ccore.load()
    d = ctypes.POINTER(ctypes.c_double)
    f = lib.bl_plant_replay
    f.restype, f.argtypes = ctypes.c_int, [d, d, ctypes.c_int, d, ctypes.c_double, ctypes.c_int, d]
    P = np.ascontiguousarray(m.engine.packed(0))
    taus, X = np.zeros((2474, 4)), np.empty((2475, 10))
    x0 = np.concatenate([kw["initial"][0], kw["initial"][1]])
    ptr = [a.ctypes.data_as(d) for a in (P, taus, x0, X)]
    before = {
        "another prepare": lambda: prepare(m, ct, **kw),
        "a one-sample W1": lambda: simulate(m, ct, duration=0.002, **kw),
        "a full W1": lambda: simulate(m, ct, **kw),
        "a 3.6 ms C plant replay": lambda: f(ptr[0], ptr[1], 2474, ptr[2], 0.0005, 4, ptr[3]),
    }
    out = {k: [] for k in before}
    gc.disable()
    for _ in range(runs):
        for k, fn in before.items():
            fn()
            t0 = NOW()
            prepare(m, ct, **kw)
            out[k].append(NOW() - t0)
    gc.enable()
    for k, v in out.items():
        print(f"prepare after {k:24s} {statistics.median(v) * 1e-3:6.1f} us")
    print(f"load {os.getloadavg()[0]:.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", nargs="?")
    ap.add_argument("b", nargs="?")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--cold", action="store_true")
    args = ap.parse_args(argv)
    if args.cold:
        cold(args.runs)
    elif args.a and args.b:
        ab(args.a, args.b, args.runs)
    else:
        ap.error("give two simulate.py files, or --cold")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
