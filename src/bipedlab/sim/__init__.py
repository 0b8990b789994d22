"""The hybrid walking simulator."""

from .result import Event, EventKind, Impact, Result, Status
from .simulate import InitialState, TimedExchange, simulate

__all__ = ["simulate", "InitialState", "TimedExchange", "Result", "Status", "Event", "EventKind", "Impact"]
