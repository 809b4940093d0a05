"""The `lighteditor` command: Ctrl+C, SIGTERM and SIGHUP are handled before the heavy imports start.

Importing the command line loads numpy, jsonschema and more (about half a second); a Ctrl+C then printed
Python's traceback. Here the handlers are installed first (lighteditor.util.interrupts imports only `signal`), and
a stop during the imports ends with the same one line and exit code as one during a command.
"""

from __future__ import annotations

from lighteditor.util import interrupts
from lighteditor.util.errors import complain


def main() -> int:
    interrupts.stop_here()
    try:
        from lighteditor.cli.commands import main as run_command

        return run_command()  # which handles its own; this catches one between the import and its try
    except KeyboardInterrupt:  # Terminated too
        complain("terminated" if interrupts.terminated() else "interrupted")
        return interrupts.exit_code()
