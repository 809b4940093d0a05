"""Ctrl+C, SIGTERM and SIGHUP during a long render: remembered as well as raised.

Python raises KeyboardInterrupt in whatever Python code runs when the signal lands. Inside a ctypes
callback (llvmlite calls one while numba compiles the light culling's kernels) the exception is
printed and dropped, and a 5000-frame video rendered to its end after Ctrl+C. So the handlers also
leave a flag, which the frame loops read between two frames.
"""

from __future__ import annotations

import signal
from collections.abc import Callable

_heard: int | None = None  # the signal heard in this process, if any
# Signals that end the run as SIGTERM does: SIGHUP is what a closed terminal or a dropped ssh session sends.
ENDING = (signal.SIGTERM, signal.SIGHUP)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP: stops the run the way Ctrl+C does (temporaries removed, only complete files kept)."""


def stop_here() -> None:
    """In the main process: Ctrl+C, SIGTERM and SIGHUP raise at once, and are remembered."""
    for signum in (signal.SIGINT, *ENDING):
        _handle(signum, _remember_and_raise)


def stop_between_frames() -> None:
    """In a --jobs worker: Ctrl+C is the parent's to decide; SIGTERM and SIGHUP are only remembered.

    A terminal's Ctrl+C (and SIGHUP, as it closes) reaches every process of its group, and a worker
    waiting for its next job would die with a traceback; a signal raised mid-file would leave it half written.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for signum in ENDING:
        _handle(signum, _remember)


def _handle(signum: int, handler: Callable[[int, object], None]) -> None:
    # A signal the process was started ignoring stays ignored: nohup's SIGHUP, a script's `cmd &` SIGINT.
    if signal.getsignal(signum) is not signal.SIG_IGN:
        signal.signal(signum, handler)


def remember(signum: int) -> None:
    """As if `signum` had been heard (a --jobs worker whose parent is gone stops as on SIGTERM)."""
    _remember(signum, None)


def heard() -> bool:
    """Whether Ctrl+C, SIGTERM or SIGHUP reached this process, even where its exception was lost."""
    return _heard is not None


def raise_if_heard() -> None:
    """Raise what the signal heard would have raised: Terminated for SIGTERM or SIGHUP, else KeyboardInterrupt."""
    if _heard in ENDING:
        raise Terminated
    if _heard is not None:
        raise KeyboardInterrupt


def terminated() -> bool:
    return _heard in ENDING


def exit_code() -> int:
    """As a shell reports a process ended by the signal heard: 130 for Ctrl+C, 143 for SIGTERM, 129 for SIGHUP."""
    return 128 + (_heard or signal.SIGINT)


def forget() -> None:
    """For tests, which hear signals on purpose in one long-lived process."""
    global _heard
    _heard = None


def _remember(signum: int, _frame: object) -> None:
    global _heard
    _heard = signum  # only a flag: anything more (an Event's lock) could deadlock in a handler


def _remember_and_raise(signum: int, frame: object) -> None:
    _remember(signum, frame)
    if signum in ENDING:
        signal.signal(signum, signal.SIG_IGN)  # once: a second one must not interrupt the cleanup
    raise_if_heard()
