"""The open preset: its scene, its file, whether it has unsaved edits and whether the file changed."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset, save_preset
from lighteditor.util.resources import default_preset


class Document:
    """`scene` is the one being edited; `saved` the scene as the file holds it. Both are frozen: an edit puts a
    new scene in `scene`, sharing what it did not change with `saved`."""

    def __init__(self, scene: Scene, path: Path | None) -> None:
        self.saved = scene
        self.scene = scene
        self.path = path
        self._mtime = _mtime(path)

    @classmethod
    def open(cls, path: Path) -> Document:
        """Raises PresetError (with the field and the problem) if the file is not a valid preset."""
        path = Path(path).resolve()
        return cls(load_preset(path), path)

    @classmethod
    def new(cls) -> Document:
        """An untitled document: the tutorial's scene, not yet saved anywhere."""
        return cls(replace(load_preset(default_preset()), name="untitled"), None)

    @property
    def title(self) -> str:
        return self.path.name if self.path else "untitled"

    def save(self, snapshot: Scene, path: Path | None = None) -> None:
        """Write `snapshot` (the edited scene, committed) atomically; raises PresetError and changes
        nothing on failure."""
        target = Path(path or self.path or "untitled.json").resolve()
        save_preset(snapshot, target)
        self.path = target
        self.saved = snapshot
        self._mtime = _mtime(target)

    def changed_on_disk(self) -> bool:
        """True once after the file was replaced or modified by someone else."""
        if self.path is None:
            return False
        current = _mtime(self.path)
        if current == self._mtime or current is None:
            return False
        self._mtime = current
        return True

    def deleted_on_disk(self) -> bool:
        """True once after the file was deleted or moved away by someone else (the edits stay in the editor;
        should it come back, changed_on_disk says so)."""
        if self.path is None or self._mtime is None or _mtime(self.path) is not None:
            return False
        self._mtime = None
        return True

    def reload(self) -> None:
        """Read the file again (raises PresetError, keeping the current scene, if it is broken now)."""
        assert self.path is not None
        scene = load_preset(self.path)
        self.saved = scene
        self.scene = scene


def _mtime(path: Path | None) -> tuple[int, int] | None:
    if path is None:
        return None
    try:
        stat = os.stat(path)
    except OSError:
        return None
    return (stat.st_mtime_ns, stat.st_size)
