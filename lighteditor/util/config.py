"""Where lighteditor keeps its own files (window layout, recent files, auto's calibration) and what it can
always make again (the compiled budget kernels).

LIGHTEDITOR_CONFIG_DIR overrides the config folder (the tests use a fresh one each run).
"""

from __future__ import annotations

import os
from pathlib import Path


def config_dir(create: bool = True) -> Path:
    """The config folder, made where create (a reader that finds nothing there needs no folder: auto's first
    frame reads the calibration, and a mkdir on every still was a fifth of what choosing cost)."""
    override = os.environ.get("LIGHTEDITOR_CONFIG_DIR")
    # os.path, one Path at the end: pathlib's parsing was most of what reading the calibration cost a still
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    folder = Path(override or os.path.join(base, "lighteditor"))
    if create:
        folder.mkdir(parents=True, exist_ok=True)
    return folder


def cache_dir() -> Path:
    """The user's cache folder for lighteditor (XDG_CACHE_HOME or ~/.cache); not made here."""
    return Path(os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")) / "lighteditor"
