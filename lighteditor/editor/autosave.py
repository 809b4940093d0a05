"""Autosave and recovery: unsaved edits survive a crash, a kill or a power cut (no GL, no UI).

Every few seconds while the open document has committed, unsaved edits, the committed scene (which
never changes afterwards, see history.py) is handed to a worker thread that serialises it and writes
it atomically to a recovery file beside the layout, named after the preset's path ("untitled" for a
new document). Saving, discarding and a clean quit remove it; the next `lighteditor edit` of that
preset finds it and offers to restore the edits or discard them.

A committed state that could not be saved (`state.problem`) is not written: the file keeps the last
one that can be, so a restore always loads.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from lighteditor.atomic import write_atomically
from lighteditor.editor.settings import config_dir
from lighteditor.presets import PresetError, parse_preset, scene_to_document
from lighteditor.scene import Scene

AUTOSAVE_SECONDS = 3.0
FORMAT = "lighteditor-recovery"


def recovery_path(preset: Path | None) -> Path:
    """The recovery file of a preset (by its absolute path) or of the untitled document."""
    if preset is None:
        return config_dir() / "recovery-untitled.json"
    absolute = str(Path(preset).resolve())
    digest = hashlib.sha256(absolute.encode("utf-8")).hexdigest()[:16]
    return config_dir() / f"recovery-{Path(preset).stem}-{digest}.json"


@dataclass(frozen=True)
class Recovery:
    path: Path  # the recovery file
    preset: Path | None  # the preset it belongs to
    saved_at: str  # local time of the autosave, for the question
    scene: Scene | None  # None when the file cannot be read back
    error: str | None = None


def find_recovery(preset: Path | None) -> Recovery | None:
    """The recovery file left for `preset` by an editor that did not end cleanly, or None."""
    path = recovery_path(preset)
    if not path.is_file():
        return None
    try:
        wrapper = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(wrapper, dict) or wrapper.get("format") != FORMAT:
            raise PresetError(str(path), f"not a {FORMAT} file")
        base = wrapper.get("base_dir")
        scene = parse_preset(json.dumps(wrapper["document"]), Path(base) if base else None,
                             default_name=preset.stem if preset else "untitled")
        return Recovery(path, preset, str(wrapper.get("saved_at", "?")), scene)
    except (OSError, ValueError, KeyError, TypeError) as error:  # PresetError is a ValueError
        return Recovery(path, preset, "?", None, str(error))


def discard(recovery: Recovery) -> None:
    with contextlib.suppress(OSError):
        recovery.path.unlink()


class Autosave:
    def __init__(self, interval: float = AUTOSAVE_SECONDS) -> None:
        self.interval = interval
        self.armed = True  # off while the user is asked about an earlier session's recovery file
        self._worker: threading.Thread | None = None
        self._written: Scene | None = None  # the committed scene the file holds
        self._last = time.monotonic()
        self._owned: set[Path] = set()  # recovery files this session wrote
        self.error: str | None = None  # why the last write failed, if it did

    def tick(self, state) -> None:  # noqa: ANN001 - EditorState (no import cycle)
        """Once a frame, on the UI thread: start a write when one is due. Costs nothing at 10,000 lights
        (the serialising happens in the worker, from the committed scene)."""
        if not self.armed or self.busy:
            return
        target = recovery_path(state.document.path)
        for stale in self._owned - {target}:  # the document changed: saved or discarded before
            self._remove(stale)
        if not state.dirty:
            if target in self._owned:  # saved, or undone back to the file; another session's file stays
                self._remove(target)
            return
        committed = state.committed
        now = time.monotonic()
        if state.editing or committed is self._written or now - self._last < self.interval or state.problem:
            return
        self._last = now
        self._written = committed
        self._owned.add(target)
        base = state.document.path.parent if state.document.path else Path.cwd()
        self._worker = threading.Thread(target=self._write, args=(target, committed, state.document.path, base),
                                        daemon=True, name="autosave")
        self._worker.start()

    def adopt(self, path: Path) -> None:
        """The user restored the recovery file at `path`: it is this session's now (a save clears it)."""
        self._owned.add(path)

    def owns(self, path: Path) -> bool:
        """Whether this session wrote the recovery file at `path`."""
        return path in self._owned

    @property
    def busy(self) -> bool:
        return self._worker is not None and self._worker.is_alive()

    def holds(self, scene: Scene) -> bool:
        """True once the recovery file holds exactly this committed scene (for tests)."""
        return self._written is scene and not self.busy and self.error is None

    def _write(self, target: Path, scene: Scene, preset: Path | None, base: Path) -> None:
        wrapper = {"format": FORMAT, "preset": str(preset) if preset else None, "base_dir": str(base),
                   "saved_at": time.strftime("%Y-%m-%d %H:%M:%S"), "document": scene_to_document(scene, base)}
        try:
            write_atomically(target, json.dumps(wrapper).encode("utf-8"))
            self.error = None
        except (OSError, ValueError) as error:
            self.error = f"autosave to {target} failed: {error}"

    def _remove(self, path: Path) -> None:
        with contextlib.suppress(OSError):
            path.unlink()
        self._owned.discard(path)
        self._written = None

    def close(self) -> None:
        """A clean end: the edits were saved or discarded (quitting asks first), so nothing to recover."""
        if self._worker is not None:
            self._worker.join()
        for path in list(self._owned):
            self._remove(path)
