"""The error families every layer raises and every front end catches (no GL, no UI).

- PresetError (lighteditor.scene.presets): a preset file or scene that breaks the format; `field: problem`.
- RenderError: the scene cannot be drawn as asked (a texture that cannot be decoded or is too large, lights
  that do not fit a storage, a G-buffer range, a shader that does not compile, no OpenGL). The command line,
  the editor's viewport and its accuracy window catch RenderError and show its one-line message.
"""

from __future__ import annotations

import contextlib
import sys


class RenderError(RuntimeError):
    """The scene cannot be rendered as asked; str() is one line for the user."""


def complain(message: str) -> None:
    """The command line's one line on stderr: `lighteditor: message`, on one line whatever the message holds."""
    with contextlib.suppress(OSError):  # a terminal closed under us (SIGHUP): the exit code still says it
        print(f"lighteditor: {' '.join(message.split())}", file=sys.stderr)
