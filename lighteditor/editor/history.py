"""Undo and redo as whole-scene snapshots (no GL, no UI).

The editor commits a step when an interaction ends (no widget active, no gizmo or mouse drag in
progress), so that one slider drag, one gizmo drag or one typed value is one step.

A snapshot's point lights are never changed once committed, so snapshots share the light objects
that did not change: a step at 10,000 lights costs a list of references, not 10,000 copies. The
editor changes a light only after copying it out of the snapshots (EditorState.editable_light).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

from lighteditor.scene.model import Scene

DEFAULT_LIMIT = 500


@dataclass(frozen=True, slots=True)
class Snapshot:
    scene: Scene
    selected: int | None


def share_lights(scene: Scene) -> Scene:
    """A scene with its own camera, ground, material, sun and light list, sharing the light objects."""
    return Scene(scene.name, copy.copy(scene.camera), copy.copy(scene.ground), copy.copy(scene.material),
                 copy.copy(scene.sun), list(scene.point_lights))


class History:
    def __init__(self, limit: int = DEFAULT_LIMIT) -> None:
        self.limit = limit
        self._undo: list[Snapshot] = []
        self._redo: list[Snapshot] = []

    def record(self, before: Snapshot) -> None:
        """The state before an edit: undo returns to it. A new edit drops what could be redone."""
        self._undo.append(before)
        del self._undo[: max(0, len(self._undo) - self.limit)]
        self._redo.clear()

    def undo(self, current: Snapshot) -> Snapshot | None:
        if not self._undo:
            return None
        self._redo.append(current)
        return self._undo.pop()

    def redo(self, current: Snapshot) -> Snapshot | None:
        if not self._redo:
            return None
        self._undo.append(current)
        return self._redo.pop()

    def clear(self) -> None:
        self._undo.clear()
        self._redo.clear()

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def __len__(self) -> int:
        return len(self._undo)
