"""D(theta) and h(theta, theta_dot) of many models of one structure at one state, in one numpy pass.

A parameter box's models (:func:`~bipedlab.control.path_tracking.box_vertices`) share their nominal
model's structure: the link frames (sx_j, sy_j) and gravity are the same, only the constant inertia
coefficients M and the first mass moments mu differ (Tzafestas et al. 1996, eq. (7)-(9), in the form
of ``dynamics/layout.py``). D and h + G are linear in (M, mu) with one set of trigonometric factors per
state:

    D_ij = M_ij (ax_i ax_j + by_i by_j),   ax = sx o cos(theta), by = sy o sin(theta), D_ii = M_ii
    (h + G)_i = by_i (-g mu_i + sum_{j != i} M_ij u_j) - ax_i sum_{j != i} M_ij v_j,
    u_j = sy_j cos(theta_j) theta_dot_j^2,  v_j = sx_j sin(theta_j) theta_dot_j^2

so the models' (m, 5, 5) and (m, 5) arrays are a few broadcast products per sample instead of m
engine calls. The products are the kernels' own (``dynamics/kernels.py``: ``_mass_entry``,
``_bias_sums``, ``_bias_row``, M read from its upper triangle); the sums over j are BLAS's and the
compiled kernels contract to FMA, so the numbers agree with each model's engine to rounding (a few
1e-16 relative; tests/test_path_tracking_fast.py checks them against every model's engine).
"""

from __future__ import annotations

import numpy as np

from ..dynamics.layout import offsets

__all__ = ["StackedDynamics"]


class StackedDynamics:
    """The single-support D and h + G of ``engines`` (one structure) at one state, all at once.

    Parameters
    ----------
    engines : sequence of Engine
        The models' engines; their link frames, gravity and sizes must agree.
    """

    def __init__(self, engines):
        engines = list(engines)
        if not engines:
            raise ValueError("engines must hold at least one model's engine")
        n, k = engines[0].n, engines[0].n_inputs
        if any(e.n != n or e.n_inputs != k for e in engines):
            raise ValueError("the engines must share one structure (link frames, gravity, size)")
        o = offsets(n, k)
        self.n, self.count = n, len(engines)
        upper = np.triu(np.ones((n, n), bool), 1)
        self._frames, self._M, self._Moff, self._gmu = [], [], [], []
        for stance in (0, 1):
            P = np.array([e.packed(stance) for e in engines])
            frames = P[:, o["sx"] : o["M"]]
            if np.any(frames != frames[0]) or np.any(P[:, 1] != P[0, 1]):
                raise ValueError("the engines must share one structure (link frames, gravity, size)")
            M = P[:, o["M"] : o["mu"]].reshape(-1, n, n)
            # symmetric from the upper triangle, as the kernels read it (M is symmetric to rounding only)
            Ms = np.where(upper, M, 0.0)
            Ms = Ms + np.swapaxes(Ms, 1, 2)
            self._Moff.append(Ms.copy())  # the off-diagonal part: h's sums run over j != i
            Ms[:, range(n), range(n)] = M[:, range(n), range(n)]
            self._M.append(Ms)
            self._gmu.append(-P[:, 1:2] * P[:, o["mu"] : o["foot"]])  # q_i = -g mu_i, (m, n)
            self._frames.append(frames[0].reshape(2, n).copy())  # rows sx, sy
        self._F, self._uv = np.empty((2, n)), np.empty((2, n))  # scratch: (cos, sin) -> (ax, by); (u, v)

    def evaluate(self, theta, dtheta, stance=0):
        """(D, h): arrays (count, n, n) and (count, n), each model's D(theta) and h + G at the state."""
        F, uv = self._F, self._uv
        np.cos(theta, out=F[0])
        np.sin(theta, out=F[1])
        np.multiply(F, self._frames[stance][::-1], out=uv)  # (sy c, sx s)
        F *= self._frames[stance]  # (ax, by) = (sx c, sy s)
        uv *= dtheta * dtheta  # (u_j, v_j), the same for every row i
        # D_ij = M_ij (ax_i ax_j + by_i by_j) (the kernels' _mass_entry), the diagonal M_ii itself
        T = F.T @ F
        T.flat[:: self.n + 1] = 1.0
        D = self._M[stance] * T
        g = self._Moff[stance] @ uv.T  # (count, n, 2): sum_{j != i} M_ij (u_j, v_j)
        return D, F[1] * (self._gmu[stance] + g[:, :, 0]) - F[0] * g[:, :, 1]
