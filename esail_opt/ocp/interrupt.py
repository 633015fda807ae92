"""Ctrl-C and SIGTERM during an IPOPT solve: the solve stops, and the signal reaches the program.

CasADi checks for a pending signal between IPOPT's iterations and stops the solve when a handler raises,
but it swallows the exception: the solver returns ``NonIpopt_Exception_Thrown`` as if the start had
failed. A search then goes on to its next start, so a user's Ctrl-C, or the SIGTERM of ``timeout`` or
a batch system, ended one start and the command ran on for minutes. :func:`signals_delivered_after`
records the signals that arrive while IPOPT runs and delivers them again to the handlers the program
had set (the command's own, Python's default KeyboardInterrupt, or the system's default) once the
solver has returned.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

WATCHED_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _SignalDuringSolve(BaseException):
    """Raised in a recording handler so that CasADi stops IPOPT at its next check."""


@contextmanager
def signals_delivered_after() -> Iterator[None]:
    """Run the block with SIGINT and SIGTERM recorded; deliver each recorded signal again afterwards.

    A signal the process ignores stays ignored (worker processes ignore SIGINT: their parent handles it).
    Outside the main thread signals cannot be handled, and the block runs unchanged.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []

    def record(signum: int, frame) -> None:
        caught.append(signum)
        raise _SignalDuringSolve()

    previous = {s: signal.getsignal(s) for s in WATCHED_SIGNALS}
    for s, handler in previous.items():
        if handler is not signal.SIG_IGN and handler is not None:
            signal.signal(s, record)
    aborted = False
    try:
        yield
    except _SignalDuringSolve:  # the signal arrived outside IPOPT's own checks: delivered below as well
        aborted = True
    finally:
        for s, handler in previous.items():
            if handler is not None:
                signal.signal(s, handler)
    for signum in dict.fromkeys(caught):  # each signal once, in the order it came
        signal.raise_signal(signum)  # the program's own handler runs now (it may raise, as KeyboardInterrupt does)
    if aborted:  # the program's handlers returned, but the block did not finish: it has no result
        raise KeyboardInterrupt()
