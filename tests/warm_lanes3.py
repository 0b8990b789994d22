"""Compile the 3-link lane loop into numba's disk cache (run by tests/conftest.py).

A 2-robot batch of Yang's kneeless biped in lanes, 0.1 s: enough to compile
``_lanes_loop.drive_lanes_3_3`` and everything it calls; the result is not looked at (the
tests check the physics).
"""

import numpy as np

from bipedlab import models
from bipedlab.control import JointPD
from bipedlab.sim.batch import simulate_batch

if __name__ == "__main__":
    m = models.get("yang-kneeless")
    pd = JointPD(m, np.zeros(m.n_inputs), bandwidth=8.0)
    initial = (np.zeros(3), np.array([0.4, -0.6, 0.3]))
    simulate_batch(
        [m, m], [pd, pd], lanes=True, initial=initial, duration=0.1, exchange=None, mu=None, contact="record"
    )
