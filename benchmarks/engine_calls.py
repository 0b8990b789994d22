"""Benchmark: the cost of each :class:`~bipedlab.dynamics.engine.Engine` entry point called from Python.

Run from the repository root::

    python benchmarks/engine_calls.py                 # the core that runs (C when built)
    BIPEDLAB_CORE=numba python benchmarks/engine_calls.py
    python benchmarks/engine_calls.py --quick --json out.json --save values.npz

What is measured
----------------
Every public entry point of ``tzafestas-small``'s engine (5 links, 4 inputs) with one well-formed
state (float64 arrays of the right shapes, stance 0), and the batched ones with 64 states: the
median over ``--repeats`` repeats (interleaved: each round times every row once, so that a slow
phase of a shared machine hits all rows alike) of the time per call, each repeat a loop of
``--number`` calls. This is the per-call overhead of the Python-facing interface (argument
checks, conversions, the compiled call) plus the kernel itself, which is well under a
microsecond for one state.

``--save`` writes every entry point's values for the same inputs to an .npz file, so that two
versions of the interface can be compared bit for bit (``--compare other.npz``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np


def calls(eng):
    """{name: zero-argument callable} of every entry point, on fixed inputs."""
    rng = np.random.default_rng(7)
    n, k = eng.n, eng.n_inputs
    th = rng.uniform(-0.4, 0.4, n)
    dth = rng.uniform(-1.0, 1.0, n)
    tau = rng.uniform(-5.0, 5.0, k)
    ddth = rng.uniform(-2.0, 2.0, n)
    force = eng.generalized_force(tau)
    N = 64
    TH = rng.uniform(-0.4, 0.4, (N, n))
    DTH = rng.uniform(-1.0, 1.0, (N, n))
    TAU = rng.uniform(-5.0, 5.0, (N, k))
    q = eng.to_relative(th)
    return {
        "mass_matrix": lambda: eng.mass_matrix(th),
        "bias": lambda: eng.bias(th, dth),
        "gravity": lambda: eng.gravity(th),
        "coriolis": lambda: eng.coriolis(th, dth),
        "mass_matrix_derivative": lambda: eng.mass_matrix_derivative(th, dth),
        "generalized_force": lambda: eng.generalized_force(tau),
        "forward_dynamics": lambda: eng.forward_dynamics(th, dth, tau),
        "forward_dynamics stance=1": lambda: eng.forward_dynamics(th, dth, tau, 1),
        "forward_dynamics_generalized": lambda: eng.forward_dynamics_generalized(th, dth, force),
        "inverse_dynamics": lambda: eng.inverse_dynamics(th, dth, ddth),
        "to_relative": lambda: eng.to_relative(th, dth),
        "from_relative": lambda: eng.from_relative(q),
        "relative_dynamics": lambda: eng.relative_dynamics(th, dth),
        "points": lambda: eng.points(th),
        "point_jacobian": lambda: eng.point_jacobian("swing_foot", th),
        "swing_foot": lambda: eng.swing_foot(th),
        "swing_foot_velocity": lambda: eng.swing_foot_velocity(th, dth),
        "kinetic_energy": lambda: eng.kinetic_energy(th, dth),
        "total_energy": lambda: eng.total_energy(th, dth),
        "angular_momentum": lambda: eng.angular_momentum(th, dth),
        "flight_mass_matrix": lambda: eng.flight_mass_matrix(th),
        "flight_bias": lambda: eng.flight_bias(th, dth),
        "flight_forward_dynamics": lambda: eng.flight_forward_dynamics(th, dth, tau),
        "impact": lambda: eng.impact(th, dth),
        "relabel": lambda: eng.relabel(th, dth),
        "ground_reaction tau": lambda: eng.ground_reaction(th, dth, tau=tau),
        "ground_reaction ddtheta": lambda: eng.ground_reaction(th, dth, ddtheta=ddth),
        "regressor": lambda: eng.regressor(th, dth, ddth),
        "forward_dynamics_batch (64)": lambda: eng.forward_dynamics_batch(TH, DTH, TAU),
        "mass_matrix_batch (64)": lambda: eng.mass_matrix_batch(TH),
        "bias_batch (64)": lambda: eng.bias_batch(TH, DTH),
        "impact_batch (64)": lambda: eng.impact_batch(TH, DTH),
    }


def values(value) -> list:
    """The arrays of an entry point's value (an ImpactResult's fields, a tuple's items, a dict's)."""
    if isinstance(value, np.ndarray):
        return [value]
    if isinstance(value, float | int):
        return [np.array(value)]
    if isinstance(value, dict):
        return [np.asarray(v) for v in value.values()]
    if hasattr(value, "__dataclass_fields__"):
        return [np.asarray(getattr(value, f)) for f in value.__dataclass_fields__]
    return [a for v in value for a in values(v)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (indicative only)")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--number", type=int, default=None, help="calls per repeat")
    ap.add_argument("--json", help="write the medians (us per call) here")
    ap.add_argument("--save", help="write every entry point's values here (.npz)")
    ap.add_argument("--compare", help="compare the values with this --save file, bit for bit")
    ap.add_argument("--only", help="comma-separated entry points (default all)")
    args = ap.parse_args(argv)
    from bipedlab import _ccore, models

    eng = models.get("tzafestas-small").engine
    table = calls(eng)
    if args.only:
        table = {k: v for k, v in table.items() if k in args.only.split(",")}
    out = {k: values(f()) for k, f in table.items()}  # also compiles the numba kernels
    if args.save:
        np.savez(args.save, **{f"{k}|{i}": a for k, arrs in out.items() for i, a in enumerate(arrs)})
    if args.compare:
        ref = np.load(args.compare)
        bad = []
        for k, arrs in out.items():
            for i, a in enumerate(arrs):
                b = ref[f"{k}|{i}"]
                if a.shape != b.shape or a.tobytes() != b.tobytes():
                    bad.append(f"{k}[{i}]")
        print("bit for bit:", "all equal" if not bad else "DIFFER: " + ", ".join(bad))
        if bad:
            return 1
    repeats = args.repeats or (5 if args.quick else 41)
    number = args.number or (100 if args.quick else 400)
    times = {k: [] for k in table}
    for _ in range(repeats):
        for k, f in table.items():
            t0 = time.perf_counter()
            for _ in range(number):
                f()
            times[k].append((time.perf_counter() - t0) / number * 1e6)
    core = _ccore.choice()
    print(f"core: {core}; {repeats} repeats of {number} calls; us per call (median, min)")
    med = {}
    for k, ts in times.items():
        med[k] = statistics.median(ts)
        print(f"  {k:32s} {med[k]:8.2f} {min(ts):8.2f}")
    if args.json:
        with open(args.json, "w") as fh:
            best = {k: min(ts) for k, ts in times.items()}
            out = {"core": core, "repeats": repeats, "number": number, "median_us": med, "min_us": best}
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
