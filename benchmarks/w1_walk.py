"""W1 as the issue defines it, bipedlab alone: tzafestas-small, computed torque (lambda = 150),
10 steps on flat ground, control period 2 ms, RK4 substeps of 0.5 ms.

The gait is W1's, as ``benchmarks/walk.py`` builds it: by default the Tzafestas walking gait
of ``bipedlab walk`` (``--gait posture``: the earlier W1 gait, bipedlab's posture gait with
the torso kept vertical and step-start errors blended out). A quick check of
the bipedlab figure alone (seconds, no MuJoCo or Pinocchio); ``benchmarks/walk.py`` times the
same walk beside the peers' loops and gives the ratios. Median of repeated runs.

    python benchmarks/w1_walk.py [--repeats R] [--gait tzafestas|posture]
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
from bipedlab.gaits.tzafestas import walking_gait  # noqa: E402
from bipedlab.scenario import TZAFESTAS_WALK  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--gait", choices=("tzafestas", "posture"), default="tzafestas")
    args = ap.parse_args()
    m = models.get("tzafestas-small")
    if args.gait == "posture":
        g = posture_gait()
        ref, th0, dth0, outputs, blend = g.reference, g.theta0, g.dtheta0, torso_vertical_outputs(m), 0.15
    else:
        g = walking_gait(m, **TZAFESTAS_WALK[m.name], post_impact_rates=True)
        ref, th0, dth0, outputs, blend = g.reference, g.theta0, g.dtheta0, g.outputs, g.blend
    ct = ComputedTorque(m, ref, bandwidth=150.0, outputs=outputs, blend=blend)
    kw = dict(initial=(th0, dth0), steps=10, mu=0.66, contact="stop")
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
        f"W1 ({args.gait} gait): {r.n_steps} steps, {sim:.3f} s simulated, "
        f"every impact admissible: {r.all_impacts_admissible()}"
    )
    print(f"wall time median {wall * 1e3:.2f} ms (min {min(walls) * 1e3:.2f}, max {max(walls) * 1e3:.2f})")
    verdict = "PASS" if sim / wall >= 1000 else "FAIL"
    print(f"real-time factor {sim / wall:.0f}x  [{verdict}] target >= 1000x")


if __name__ == "__main__":
    main()
