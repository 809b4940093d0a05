"""Undo and redo as whole-scene snapshots (no GL, no UI).

The editor commits a step when an interaction ends (no widget active, no gizmo or mouse drag in
progress), so that one slider drag, one gizmo drag or one typed value is one step.

Scenes are frozen (scene/model.py), so a snapshot is the edited scene itself, and snapshots share every
light an edit did not replace: a step at 10,000 lights costs a tuple of references, not 10,000 copies,
and no one can change a committed step afterwards (an assignment raises).
"""

from __future__ import annotations

from dataclasses import dataclass

from lighteditor.scene.model import Scene

DEFAULT_LIMIT = 500


@dataclass(frozen=True, slots=True)
class Snapshot:
    scene: Scene
    selected: int | None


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
