"""Ctrl-C (SIGINT) during :func:`bipedlab.simulate`: the run stops at a point where its buffers are
whole, and what was simulated is kept (D164).

Python's own handler (:func:`signal.default_int_handler`) raises KeyboardInterrupt wherever the main
thread is, inside a concatenation of the log's buffers or half way through a decimation as well, and the
run's samples went with it. While a run advances under :func:`simulate`, in the main thread and with that
default handler in place, :func:`guard` puts :func:`_on_sigint` in its stead: it only records the request
(:data:`STATE`), and :meth:`~bipedlab.sim.simulate.PreparedRun.advance` reads it between the compiled
loop's calls, ends the run with the status INTERRUPTED and raises :class:`SimulationInterrupted`, which
:func:`simulate` gives the Result so far. A second Ctrl-C while the first is pending raises
KeyboardInterrupt at once, as Python's handler does (a user's controller stuck in a loop can still be
stopped); landing in the controller's call it still ends the run with its samples.

Any other handler (a user's own, ``SIG_IGN``) is left alone, and so is every thread but the main one
(where no signal handler runs): there nothing changes.
"""

from __future__ import annotations

import _signal
import signal
import threading

__all__ = ["SimulationInterrupted", "STATE", "guard", "release"]

_SIGINT = int(signal.SIGINT)
_DEFAULT = signal.default_int_handler
_MAIN = threading.main_thread().ident


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped a simulation; :attr:`result` is the run up to then.

    A KeyboardInterrupt, so that a loop over many simulations stops on Ctrl-C as before, and a
    caller that catches KeyboardInterrupt still does.

    Attributes
    ----------
    result : Result or None
        The run so far (status ``INTERRUPTED``; every sample logged before the Ctrl-C, bit for bit
        those of the uninterrupted run) as :func:`bipedlab.simulate` returns it; its status is the
        run's own end (``COMPLETED_STEPS`` ...) when the run ended at the very return at which the
        Ctrl-C was seen. None where the run was advanced by :meth:`PreparedRun.advance` directly (its
        ``finish()`` gives it).
    """

    def __init__(self, message: str = "", result=None):
        super().__init__(message)
        self.result = result


class _State:
    """The pending request (``requested``), set by :func:`_on_sigint`, cleared by :func:`guard` and
    :func:`release`: one per process, as the handler is."""

    __slots__ = ("requested",)

    def __init__(self):
        self.requested = False


STATE = _State()


def _on_sigint(signum, frame):
    """The handler while a run advances: the first Ctrl-C recorded for the run to read, a second one
    raised as Python's handler raises it."""
    if STATE.requested:
        # Python's handler back before raising: this one can also run inside release()'s own
        # signal.signal (CPython hands a pending signal to the old handler first), and raising there
        # would leave it in place, every later run "interrupted" at t = 0 (review15).
        _signal.signal(_SIGINT, _DEFAULT)
        STATE.requested = False
        raise KeyboardInterrupt
    STATE.requested = True


def guard() -> int:
    """Put :func:`_on_sigint` in place if this is the main thread and Python's default handler is
    there: 1 if it was put (:func:`release` takes it back), 2 if an outer run's is already there (the
    run watches the same request), 0 if the run is not watched (another thread, another handler).

    ``_signal``'s functions, not :mod:`signal`'s wrappers (which convert to enums): two
    ``sigaction`` calls a run in all (~1 us; D164's measurement).
    """
    if threading.get_ident() != _MAIN:
        return 0
    handler = _signal.getsignal(_SIGINT)
    if handler is _DEFAULT:
        STATE.requested = False
        _signal.signal(_SIGINT, _on_sigint)
        return 1
    return 2 if handler is _on_sigint else 0


def release(mode: int) -> bool:
    """Undo :func:`guard` (``mode`` its return): Python's handler back, unless the run's code put
    another in the meantime (then it is left), and the request cleared. Returns whether a Ctrl-C was
    pending, read once the handler is back (a later one is Python's KeyboardInterrupt: none is lost)."""
    pending = STATE.requested
    if mode == 1:
        if _signal.getsignal(_SIGINT) is _on_sigint:
            _signal.signal(_SIGINT, _DEFAULT)
        pending = STATE.requested
        STATE.requested = False
    return pending
