"""Classical RK4 written out on a model's public forward dynamics (numpy, libm trigonometry):
the reference the compiled substeps are held to in the tests."""

from __future__ import annotations

import numpy as np


def plain_rk4(model, x, tau, h):
    """One RK4 step of x = (theta, dtheta) over h with the torques tau held."""
    n = model.n_links

    def f(y):
        return np.concatenate([y[n:], model.forward_dynamics(y[:n], y[n:], tau)])

    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
