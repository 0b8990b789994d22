"""The controller interface and what a controller sees.

A controller is reset at the start of a run, called at every sample with a
:class:`Measurement`, and told of every support exchange. It never sees the true model:
model-based controllers carry their own (estimated) model.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from . import _laws as L


@dataclass(frozen=True)
class Measurement:
    """What the robot's sensors report at one sample.

    Attributes
    ----------
    t : float
        Time (s).
    t_step : float
        Time since the current step began (s).
    step : int
        Index of the current step (0 for the first).
    stance : int
        Physical leg in support (0 or 1).
    theta, dtheta : ndarray
        Link angles and rates in the stance labelling (with measurement noise, if any).
    q, dq : ndarray
        Joint coordinates q = R theta (ground joint first) and their rates.
    ddtheta : ndarray
        Link accelerations just after the previous sample's torques were applied (an ideal
        accelerometer, Yang §II's "q_ddot measurable"); NaN at the first sample of a run,
        right after a support exchange, and unless the controller sets
        ``needs_acceleration = True``.
    terrain_ahead : float
        Height of the terrain ``sensor_range`` ahead of the stance foot, relative to the
        stance foot (the stair sensor of Tzafestas §4.3).
    foot : ndarray
        World position of the stance foot.
    """

    t: float
    t_step: float
    step: int
    stance: int
    theta: np.ndarray
    dtheta: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddtheta: np.ndarray
    terrain_ahead: float
    foot: np.ndarray

    @classmethod
    def from_array(cls, meas: np.ndarray, n: int) -> Measurement:
        th = L.M_THETA
        return cls(
            t=float(meas[L.M_T]),
            t_step=float(meas[L.M_TSTEP]),
            step=int(meas[L.M_STEP]),
            stance=int(meas[L.M_STANCE]),
            theta=meas[th : th + n].copy(),
            dtheta=meas[th + n : th + 2 * n].copy(),
            q=meas[th + 2 * n : th + 3 * n].copy(),
            dq=meas[th + 3 * n : th + 4 * n].copy(),
            ddtheta=meas[th + 4 * n : th + 5 * n].copy(),
            terrain_ahead=float(meas[L.M_AHEAD]),
            foot=meas[L.M_FOOTX : L.M_FOOTY + 1].copy(),
        )


class AbstractController(ABC):
    """Base of every controller.

    Subclass and implement :meth:`compute` for a pure-Python controller (it runs, more
    slowly, through the same simulator). Built-in controllers also implement
    :meth:`compiled`, which hands the simulator's compiled loop their law.

    Attributes
    ----------
    n_inputs : int
        Number of torques returned.
    internal_names : tuple of str
        Names of the internal-state entries logged in the Result (``state()``).
    """

    n_inputs: int = 0
    internal_names: tuple = ()
    #: Set True if ``compute`` reads ``Measurement.ddtheta`` (the simulator then computes it).
    needs_acceleration: bool = False

    def reset(self, model_info) -> None:  # noqa: B027 - optional hook
        """Called once before the run starts."""

    @abstractmethod
    def compute(self, measurement: Measurement) -> np.ndarray:
        """Joint torques for this sample (shape (n_inputs,))."""

    def on_impact(self, measurement: Measurement) -> None:  # noqa: B027 - optional hook
        """Called right after each support exchange, in the new labelling."""

    def reference(self, measurement: Measurement):
        """(q_d, dq_d, e) logged with the sample, or None."""
        return None

    def state(self) -> np.ndarray:
        """Internal state logged with each sample (integrators, estimates, ...)."""
        return np.zeros(len(self.internal_names))

    def compiled(self):
        """(kind, cp, cs, rp) for the compiled loop, or None for a Python-only controller."""
        return None
