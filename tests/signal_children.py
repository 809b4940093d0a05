"""lighteditor as a child process whose signals start at their defaults, whoever started the tests.

A signal the process starts ignoring stays ignored (interrupts._handle: nohup's promise), so a test that
sends one must not depend on how CI was launched (under nohup SIGHUP is ignored; a background job of a
shell without job control ignores SIGINT).
"""

from __future__ import annotations

import sys

_LAUNCH = ("import runpy, signal, sys\n"
           "for name in ('SIGINT', 'SIGTERM', 'SIGHUP'):\n"
           "    signal.signal(getattr(signal, name), signal.SIG_DFL)\n"
           "for name in sys.argv.pop(1).split(','):\n"
           "    if name: signal.signal(getattr(signal, name), signal.SIG_IGN)\n"
           "runpy.run_module('lighteditor', run_name='__main__')\n")  # the command's entry


def lighteditor_command(*args: str, ignoring: tuple[str, ...] = ()) -> list[str]:
    """The command line for `lighteditor ARGS` with default signals, less those named in `ignoring`."""
    return [sys.executable, "-c", _LAUNCH, ",".join(ignoring), *args]
