"""The hybrid walking simulator."""

from ._interrupt import SimulationInterrupted
from .options import SimOptions
from .result import Event, EventKind, Impact, Result, Status
from .simulate import InitialState, TimedExchange, simulate

__all__ = [
    "simulate", "SimOptions", "InitialState", "TimedExchange", "Result", "Status", "Event", "EventKind",
    "Impact", "SimulationInterrupted",
]  # fmt: skip
