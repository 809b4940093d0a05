"""Where lighteditor keeps its own files (window layout, recent files, auto's calibration).

LIGHTEDITOR_CONFIG_DIR overrides the folder (the tests use a fresh one each run).
"""

from __future__ import annotations

import os
from pathlib import Path


def config_dir() -> Path:
    override = os.environ.get("LIGHTEDITOR_CONFIG_DIR")
    if override:
        folder = Path(override)
    else:
        base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
        folder = Path(base) / "lighteditor"
    folder.mkdir(parents=True, exist_ok=True)
    return folder
