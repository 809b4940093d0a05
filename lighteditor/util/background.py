"""One small latest-job-wins worker: the editor's background work (autosave, accuracy, inspect views, the
probe, auto's choice) goes through it, so each has the same three rules.

- Latest wins: a job submitted while another runs waits; a newer one replaces it before it starts, and the
  result of a job that a newer submission superseded is dropped, never shown.
- Plain data only: a job gets scenes, light tables, arrays, numbers (copies the UI thread no longer
  changes), never the renderer or a GL object: GL lives on the UI thread, and a context used from two
  threads fails in ways no test sees every time.
- A failure is logged with its traceback and kept as one line for the status bar (take_failures, each line
  once); it is never raised on the UI thread.

No GL, no UI: lighteditor.gpu (auto) and lighteditor.editor both use it.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any, Generic, TypeVar

log = logging.getLogger("lighteditor.util.background")

T = TypeVar("T")

_failures: list[str] = []  # one line per failed job, for the status bar (take_failures)
_failures_lock = threading.Lock()


def take_failures() -> list[str]:
    """The failures of every worker since the last call, oldest first; each is given once."""
    with _failures_lock:
        taken = list(_failures)
        _failures.clear()
    return taken


class Latest(Generic[T]):
    """A worker thread for one kind of job, latest wins. `poll()` gives the newest job's result once;
    `error` says why the newest finished job failed (None once one succeeds)."""

    def __init__(self, name: str, wake: Callable[[], None] | None = None) -> None:
        self.name = name
        self.wake = wake  # called from the worker when a result is ready (the editor wakes its idling loop)
        self.error: str | None = None
        self._lock = threading.Lock()
        self._submitted = 0  # jobs submitted so far: a job's number says whether a newer one came since
        self._next: tuple[int, Callable[..., T], tuple[Any, ...]] | None = None
        self._result: tuple[int, T] | None = None
        self._thread: threading.Thread | None = None

    def submit(self, job: Callable[..., T], *args: Any) -> int:
        """Run job(*args) in the background after the running one; replaces a job still waiting. Its number."""
        with self._lock:
            self._submitted += 1
            number = self._submitted
            self._next = (number, job, args)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, daemon=True, name=self.name)
                self._thread.start()
        return number

    @property
    def busy(self) -> bool:
        """A job runs or waits."""
        with self._lock:
            return self._thread is not None

    def current(self, number: int) -> bool:
        """Whether job `number` is the newest submitted (its result is wanted)."""
        with self._lock:
            return number == self._submitted

    def drop(self) -> None:
        """Whatever runs or waits is no longer wanted: its result and its failure are dropped."""
        with self._lock:
            self._submitted += 1
            self._next = None
            self._result = None

    def poll(self) -> T | None:
        """The newest job's result, once, when it has finished; None otherwise (and for a failed job)."""
        with self._lock:
            result, self._result = self._result, None
        return None if result is None else result[1]

    def join(self, timeout: float | None = None) -> None:
        """Wait until no job runs or waits (tests, and a clean end that must not lose a write)."""
        with self._lock:
            thread = self._thread
        if thread is not None:
            thread.join(timeout)

    def _run(self) -> None:
        while True:
            with self._lock:
                if self._next is None:
                    self._thread = None
                    return
                number, job, args = self._next
                self._next = None
            try:
                result = job(*args)
            except Exception as error:  # any failure of a job is the status bar's, never the UI thread's
                line = f"{self.name} failed: {type(error).__name__}: {error}"
                log.exception("%s", line)
                with self._lock:
                    wanted = number == self._submitted
                    if wanted:
                        self.error = line
                if wanted:  # a superseded job's failure says nothing about what is shown now
                    with _failures_lock:
                        _failures.append(line)
            else:
                with self._lock:
                    if number == self._submitted:  # a newer job was submitted meanwhile: this result is stale
                        self._result = (number, result)
                        self.error = None
            if self.wake is not None:
                self.wake()
