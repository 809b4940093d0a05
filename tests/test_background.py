"""The editor's one background worker (lighteditor.util.background): latest wins, failures never reach the UI thread."""

from __future__ import annotations

import logging
import threading

from lighteditor.util.background import Latest, take_failures


def test_the_latest_job_wins_and_a_superseded_one_is_never_run_or_shown():
    worker: Latest[str] = Latest("test")
    started, release = threading.Event(), threading.Event()
    ran: list[str] = []

    def job(name: str, block: bool = False) -> str:
        ran.append(name)
        if block:
            started.set()
            release.wait(10)
        return name

    worker.submit(job, "first", True)
    assert started.wait(10) and worker.busy
    worker.submit(job, "second")  # waits for the first ...
    newest = worker.submit(job, "third")  # ... and is replaced before it starts
    assert worker.current(newest) and not worker.current(newest - 1)
    assert worker.poll() is None  # nothing finished yet
    release.set()
    worker.join(10)
    assert ran == ["first", "third"]  # the second never ran
    assert worker.poll() == "third" and worker.poll() is None  # the first's result was dropped; each given once
    assert not worker.busy


def test_a_failure_is_logged_and_shown_once_never_raised(caplog):
    take_failures()
    worker: Latest[int] = Latest("accuracy")

    def fails() -> int:
        raise ValueError("the reference ran out of memory")

    with caplog.at_level(logging.ERROR, logger="lighteditor.util.background"):
        worker.submit(fails)  # nothing raised here, or later on this thread
        worker.join(10)
    assert worker.poll() is None
    assert worker.error == "accuracy failed: ValueError: the reference ran out of memory"
    assert take_failures() == [worker.error] and take_failures() == []  # once in the status bar
    assert "the reference ran out of memory" in caplog.text and "Traceback" in caplog.text
    worker.submit(lambda: 7)
    worker.join(10)
    assert worker.poll() == 7 and worker.error is None  # a later success clears it


def test_a_superseded_jobs_failure_says_nothing():
    take_failures()
    worker: Latest[str] = Latest("inspect")
    started, release = threading.Event(), threading.Event()

    def fails_late() -> str:
        started.set()
        release.wait(10)
        raise RuntimeError("stale")

    worker.submit(fails_late)
    assert started.wait(10)
    worker.submit(lambda: "fresh")
    release.set()
    worker.join(10)
    assert worker.poll() == "fresh" and worker.error is None and take_failures() == []
