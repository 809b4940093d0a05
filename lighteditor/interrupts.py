"""Ctrl+C and SIGTERM during a long render: remembered as well as raised.

Python raises KeyboardInterrupt in whatever Python code runs when the signal lands. Inside a ctypes
callback (llvmlite calls one while numba compiles the light culling's kernels) the exception is
printed and dropped, and a 5000-frame video rendered to its end after Ctrl+C. So the handlers also
leave a flag, which the frame loops read between two frames.
"""

from __future__ import annotations

import signal

_heard: int | None = None  # the signal heard in this process, if any


class Terminated(KeyboardInterrupt):
    """SIGTERM: stops the run the way Ctrl+C does (temporaries removed, only complete files kept)."""


def stop_here() -> None:
    """In the main process: Ctrl+C and SIGTERM raise at once, and are remembered."""
    signal.signal(signal.SIGINT, _remember_and_raise)
    signal.signal(signal.SIGTERM, _remember_and_raise)


def stop_between_frames() -> None:
    """In a --jobs worker: Ctrl+C is the parent's to decide; SIGTERM is only remembered.

    A terminal's Ctrl+C reaches every process of its group, and a worker waiting for its next job
    would die with a traceback; SIGTERM raised mid-file would leave it half written.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _remember)


def heard() -> bool:
    """Whether Ctrl+C or SIGTERM reached this process, even where its exception was lost."""
    return _heard is not None


def raise_if_heard() -> None:
    """Raise what the signal heard would have raised: Terminated for SIGTERM, else KeyboardInterrupt."""
    if _heard == signal.SIGTERM:
        raise Terminated
    if _heard is not None:
        raise KeyboardInterrupt


def terminated() -> bool:
    return _heard == signal.SIGTERM


def forget() -> None:
    """For tests, which hear signals on purpose in one long-lived process."""
    global _heard
    _heard = None


def _remember(signum: int, _frame: object) -> None:
    global _heard
    _heard = signum  # only a flag: anything more (an Event's lock) could deadlock in a handler


def _remember_and_raise(signum: int, frame: object) -> None:
    _remember(signum, frame)
    if signum == signal.SIGTERM:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # once: a second SIGTERM must not interrupt the cleanup
    raise_if_heard()
