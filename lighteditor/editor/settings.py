"""Where the editor keeps its own files: the window layout and the recent files list.

LIGHTEDITOR_CONFIG_DIR overrides the folder (the GUI tests use a fresh one each run).
"""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

from lighteditor.util.atomic import write_atomically
from lighteditor.util.config import config_dir

RECENT_LIMIT = 8


def layout_ini() -> Path:
    """hello_imgui's settings file: docked layout, window geometry, open windows."""
    return config_dir() / "layout.ini"


class RecentFiles:
    def __init__(self, path: Path | None = None) -> None:
        self.path = path or config_dir() / "recent.json"
        self.paths: list[Path] = []
        try:
            entries = json.loads(self.path.read_text())
            self.paths = [Path(p) for p in entries if isinstance(p, str)][:RECENT_LIMIT]
        except (OSError, ValueError, TypeError):
            self.paths = []  # a missing or damaged list is simply empty

    def add(self, path: Path) -> None:
        path = Path(path).resolve()
        self._store([path, *(p for p in self.paths if p != path)][:RECENT_LIMIT])

    def forget(self, path: Path) -> None:
        """A file that is gone: off the list."""
        path = Path(path).resolve()
        self._store([p for p in self.paths if p != path])

    def _store(self, paths: list[Path]) -> None:
        self.paths = paths
        # The list is a convenience: failing to store it must not stop the save that caused it.
        with contextlib.suppress(OSError):
            write_atomically(self.path, (json.dumps([str(p) for p in self.paths], indent=2) + "\n").encode())
