"""Shared machinery of the built-in (compiled) controllers."""

from __future__ import annotations

import numpy as np

from .. import _ccore
from .. import _validation as check
from ..gaits.reference import as_reference
from . import _laws as L
from .base import AbstractController, Measurement


def gains(field: str, value, n: int) -> np.ndarray:
    """``value`` (one gain, or one per actuated joint) as ``n`` finite non-negative gains."""
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError):  # numpy's broadcast words named neither the gain nor the count
        raise ValueError(f"{field} must be a number or {n} numbers (one per actuated joint), "
                         f"got {value!r}") from None  # fmt: skip
    if not np.isfinite(arr).all() or np.any(arr < 0):
        raise ValueError(f"{field} must be finite and non-negative, got {arr.tolist()}")
    return arr


def measurement_array(m: Measurement) -> np.ndarray:
    n = m.theta.size
    out = np.empty(L.M_THETA + 5 * n)
    out[: L.M_THETA] = (m.t, m.t_step, m.step, m.stance, m.terrain_ahead, m.foot[0], m.foot[1])
    out[L.M_THETA :] = np.concatenate([m.theta, m.dtheta, m.q, m.dq, m.ddtheta])
    return out


def _fingerprint(parts) -> tuple:
    """The values ``parts`` hold: each array's dtype, shape and bytes (a few us for W1's 14 parts)."""
    return tuple([(p.dtype, p.shape, p.tobytes()) if isinstance(p, np.ndarray) else p for p in parts])


def _reference_fingerprint(ref) -> tuple:
    """The values a :class:`StepReference`'s packing reads: its tables' arrays and its landing feedback."""
    return (tuple([(t.knots.shape, t.knots.tobytes(), t.coefficients.dtype, t.coefficients.shape,
                    t.coefficients.tobytes()) for t in ref.tables]), ref.landing)  # fmt: skip



def _pack(parts) -> np.ndarray:
    """The law's parameters (arrays and plain numbers, ``_cp_parts``) as one packed array."""
    return np.concatenate([p if isinstance(p, np.ndarray) else (p,) for p in parts])

class CompiledController(AbstractController):
    """A controller whose law is one of the compiled kinds of :mod:`._laws`."""

    kind: int = L.PASSIVE

    def __init__(self, structure, reference, kp, kd):
        check.model_like(f"{type(self).__name__}'s model", structure)
        self.n_links = structure.n_links
        self.joint_indices = np.array(
            [j for j, jt in enumerate(structure.joints) if jt.actuated], dtype=float
        )
        self.n_inputs = self.joint_indices.size
        self.reference_signal = as_reference(reference, self.n_inputs) if self.kind != L.PASSIVE else None
        self.kp = gains("kp", kp, self.n_inputs)
        self.kd = gains("kd", kd, self.n_inputs)
        self._cs = np.zeros(max(len(self.internal_names), 1))

    def _cp_parts(self) -> list:
        """The law's parameters in the loop's order (``_laws``): arrays and plain numbers."""
        return [self.n_inputs, self.joint_indices, self.kp, self.kd]

    def _cp(self) -> np.ndarray:
        return _pack(self._cp_parts())

    def compiled(self):
        """(kind, cp, cs, rp): the law's parameters and reference packed once, while their sources hold.

        The packing (``_cp`` and :meth:`StepReference.packed`) cost 50-90 us per run in W1's flow
        (D62); it is redone only when a source differs from the one packed, by value, not by
        identity: the gains, the output maps and the reference's tables are writeable arrays a user
        may change in place between runs (D66). The copies returned are the caller's own.
        """
        parts = self._cp_parts()
        ref = self.reference_signal
        key = (_fingerprint(parts), None if ref is None else _reference_fingerprint(ref))
        cached = self.__dict__.get("_packed")
        if cached is None or cached[0] != key:
            cp = _pack(parts)
            rp = ref.packed() if ref is not None else np.zeros(8)
            cached = self._packed = (key, cp, rp)
        return self.kind, cached[1].copy(), self._cs.copy(), cached[2].copy()

    def reset(self, model_info=None) -> None:
        self._cs = np.zeros(max(len(self.internal_names), 1))
        if len(self._cs) > 1:
            self._cs[1] = -1.0  # no step captured yet (the blend of ComputedTorque)

    def _run(self, measurement):
        kind, cp, _, rp = self.compiled()
        n_in = self.n_inputs
        tau, qd, dqd, e = (np.zeros(n_in) for _ in range(4))
        wk = np.empty(L.workspace_size(self.n_links, n_in))
        _ccore.control_law()(  # the loop's law (C when built): the same torques bit for bit
            kind, cp, self._cs, rp, measurement_array(measurement), self.n_links, tau, qd, dqd, e, wk
        )
        return tau, qd, dqd, e

    def compute(self, measurement: Measurement) -> np.ndarray:
        return self._run(measurement)[0]

    def reference(self, measurement: Measurement):
        _, qd, dqd, e = self._run(measurement)
        return qd, dqd, e

    def state(self) -> np.ndarray:
        return self._cs[: len(self.internal_names)].copy()


class Passive(CompiledController):
    """Zero torque at every joint (passive dynamics)."""

    kind = L.PASSIVE

    def __init__(self, structure):
        super().__init__(structure, None, 0.0, 0.0)


def output_maps(engine, outputs, unactuated_ground: bool):
    """(S = R^-1, R_out, S_out = R_out^-1) of the tracked outputs z = R_out theta.

    ``outputs`` None tracks the joint coordinates (R_out = R). With an unactuated ground joint
    its row must stay R's (the law eliminates it by T_q0 = 0, Tzafestas eq. (60a)).
    """
    R = engine.layouts[0].R
    if outputs is None:
        R_out = R
    else:
        try:
            R_out = np.asarray(outputs, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"outputs must be an invertible {R.shape} matrix, got {outputs!r}") from None
        if R_out.shape != R.shape or abs(np.linalg.det(R_out)) < 1e-9:
            raise ValueError(f"outputs must be an invertible {R.shape} matrix, got shape {R_out.shape}")
        if unactuated_ground and not np.allclose(R_out[0], R[0]):
            raise ValueError("outputs row 0 must be the unactuated ground joint's (R[0])")
    R_out = np.ascontiguousarray(R_out)
    return np.linalg.inv(R), R_out, np.linalg.inv(R_out)


def resolve_gains(who: str, kp, kd, bandwidth):
    """(kp, kd) from explicit gains or from a bandwidth lambda (Tzafestas eq. (26))."""
    if bandwidth is not None:
        if kp is not None or kd is not None:
            raise ValueError("give either bandwidth or kp/kd, not both")
        return bandwidth_gains(bandwidth)
    if kp is None or kd is None:
        raise ValueError(f"{who} needs kp and kd, or bandwidth")
    return kp, kd


def bandwidth_gains(lam: float):
    """K_D = 2 lambda, K_P = lambda^2: critically damped with bandwidth lambda (Tzafestas eq. (26))."""
    lam = check.positive("lambda", lam)
    return lam * lam, 2.0 * lam
