"""W1 as the issue defines it, bipedlab alone: tzafestas-small, computed torque (lambda = 150),
10 steps on flat ground, control period 2 ms, RK4 substeps of 0.5 ms.

The gait is bipedlab's posture gait (``bipedlab.gaits.posture_gait``, torso kept vertical,
step-start errors blended out), which walks within the contact constraints. A quick check of
the bipedlab figure alone (seconds, no MuJoCo or Pinocchio); ``benchmarks/walk.py`` times the
same walk beside the peers' loops and gives the ratios. Median of repeated runs.

    python benchmarks/w1_walk.py [--repeats R]
"""

from __future__ import annotations

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from bipedlab import models, simulate  # noqa: E402
from bipedlab.control import ComputedTorque  # noqa: E402
from bipedlab.control.computed_torque import torso_vertical_outputs  # noqa: E402
from bipedlab.gaits import posture_gait  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    m = models.get("tzafestas-small")
    g = posture_gait()
    ct = ComputedTorque(m, g.reference, bandwidth=150.0, outputs=torso_vertical_outputs(m), blend=0.15)
    kw = dict(initial=(g.theta0, g.dtheta0), steps=10, mu=0.66, contact="stop")
    r = simulate(m, ct, **kw)  # compile / load the cache
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 10, r.status
    walls = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        simulate(m, ct, **kw)
        walls.append(time.perf_counter() - t0)
    wall = float(np.median(walls))
    sim = float(r.t[-1])
    print(
        f"W1: {r.n_steps} steps, {sim:.3f} s simulated, every impact admissible: {r.all_impacts_admissible()}"
    )
    print(f"wall time median {wall * 1e3:.2f} ms (min {min(walls) * 1e3:.2f}, max {max(walls) * 1e3:.2f})")
    verdict = "PASS" if sim / wall >= 1000 else "FAIL"
    print(f"real-time factor {sim / wall:.0f}x  [{verdict}] target >= 1000x")


if __name__ == "__main__":
    main()
