"""The command line in the test's own process: `main([...])` with its output captured, answered as
subprocess.run answers, so that a test reads the same either way.

A subprocess costs its interpreter, numpy, jsonschema and an EGL context (about a second each run on a loaded
2-core machine); what a real process adds (the entry point, signals, exit codes, imports kept lean) is tested
by the few that still start one (test_cli.py's end-to-end tests, test_interrupts.py, test_sigterm.py,
test_auto_pays.py).
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from lighteditor.util import interrupts

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


@dataclass
class Ran:
    """What subprocess.run(..., capture_output=True, text=True) gives: the exit status and both outputs."""

    args: list[str]
    returncode: int
    stdout: str
    stderr: str


@contextlib.contextmanager
def _environment(changes: Mapping[str, str | None]) -> Iterator[None]:
    kept = {name: os.environ.get(name) for name in changes}
    try:
        for name, value in changes.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
        yield
    finally:
        for name, value in kept.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def run_main(*args: str, cwd: Path | None = None, env: Mapping[str, str | None] | None = None) -> Ran:
    """`lighteditor ARGS` as main(ARGS) here, in `cwd`, with `env`'s variables set (None: removed)."""
    from lighteditor.cli.commands import main

    handlers = {signum: signal.getsignal(signum) for signum in SIGNALS}  # main installs its own
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.ExitStack() as stack:
            if cwd is not None:
                stack.enter_context(contextlib.chdir(cwd))
            stack.enter_context(_environment(env or {}))
            stack.enter_context(contextlib.redirect_stdout(out))
            stack.enter_context(contextlib.redirect_stderr(err))
            try:
                code = main(list(args))
            except SystemExit as exit_:  # argparse's --help and --version
                code = exit_.code if isinstance(exit_.code, int) else 1
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
        interrupts.forget()
    return Ran(list(args), code, out.getvalue(), err.getvalue())
