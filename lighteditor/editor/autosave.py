"""Autosave and recovery: unsaved edits survive a crash, a kill or a power cut (no GL, no UI).

Every few seconds while the open document has committed, unsaved edits, the committed scene (which
never changes afterwards, see history.py) is handed to a worker thread that serialises it and writes
it atomically to a recovery file beside the layout. Saving, discarding and a clean quit remove it; the
next `lighteditor edit` of that preset finds it and offers to restore the edits or discard them.

A recovery file is its session's own: it is named after the preset's path ("untitled" for a new
document) and the session (`recovery-<preset>.<session>.json`), and the session holds an fcntl lock on
`session-<session>.lock` while the editor lives. Another editor offers a file only when it can take that
lock (the session that wrote it is gone: killed, crashed), and keeps the lock while it asks, so two
editors never offer, restore or delete one file, and two editors of one preset never share one.

A committed state that could not be saved (`state.problem`) is not written: the file keeps the last
one that can be, so a restore always loads.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import secrets
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from lighteditor.editor.settings import config_dir
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import PresetError, parse_preset, scene_to_document
from lighteditor.util.atomic import write_atomically
from lighteditor.util.background import Latest
from lighteditor.util.json_text import dumps_in_pieces

AUTOSAVE_SECONDS = 3.0
FORMAT = "lighteditor-recovery"


def recovery_key(preset: Path | None) -> str:
    """What names a preset's recovery files (by its absolute path), or the untitled document's."""
    if preset is None:
        return "untitled"
    absolute = str(Path(preset).resolve())
    digest = hashlib.sha256(absolute.encode("utf-8")).hexdigest()[:16]
    return f"{Path(preset).stem}-{digest}"


def recovery_path(preset: Path | None, session: str) -> Path:
    """The recovery file of a preset (or of the untitled document) in one editor session."""
    return config_dir() / f"recovery-{recovery_key(preset)}.{session}.json"


def recovery_files(preset: Path | None) -> list[Path]:
    """Every session's recovery file of `preset`, newest first (for the question and for tests)."""
    try:
        found = list(config_dir().glob(f"recovery-{recovery_key(preset)}.*.json"))
    except OSError:
        return []
    return sorted(found, key=_mtime, reverse=True)


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return 0.0


def _session_of(path: Path) -> str:
    return path.name.removesuffix(".json").rsplit(".", 1)[-1]


def _lock_path(session: str) -> Path:
    return config_dir() / f"session-{session}.lock"


def _lock(session: str) -> IO[bytes] | None:
    """The session's lock, taken without waiting; None while another open of it (a live editor) holds it."""
    try:
        config_dir().mkdir(parents=True, exist_ok=True)
        handle = _lock_path(session).open("ab")
    except OSError:
        return None
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        return None
    return handle


@dataclass(frozen=True)
class Recovery:
    path: Path  # the recovery file
    preset: Path | None  # the preset it belongs to
    saved_at: str  # local time of the autosave, for the question
    scene: Scene | None  # None when the file cannot be read back
    error: str | None = None
    claim: IO[bytes] | None = field(default=None, compare=False, repr=False)  # the dead session's lock, held


def _read(path: Path, preset: Path | None, claim: IO[bytes] | None) -> Recovery:
    try:
        wrapper = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(wrapper, dict) or wrapper.get("format") != FORMAT:
            raise PresetError(str(path), f"not a {FORMAT} file")
        base = wrapper.get("base_dir")
        scene = parse_preset(json.dumps(wrapper["document"]), Path(base) if base else None,
                             default_name=preset.stem if preset else "untitled")
        return Recovery(path, preset, str(wrapper.get("saved_at", "?")), scene, claim=claim)
    except (OSError, ValueError, KeyError, TypeError) as error:  # PresetError is a ValueError
        return Recovery(path, preset, "?", None, str(error), claim=claim)


def find_recovery(preset: Path | None) -> Recovery | None:
    """The newest recovery file left for `preset` by an editor session that is gone, claimed (its lock held,
    so no other editor offers it meanwhile: let it go with discard, set_aside or Autosave.adopt), or None."""
    for path in recovery_files(preset):
        claim = _lock(_session_of(path))
        if claim is None:
            continue  # a live session's (this one's too: its lock is held through another open)
        if path.is_file():  # another editor may have restored or discarded it a moment ago
            return _read(path, preset, claim)
        release(claim, _session_of(path))
    return None


def release(claim: IO[bytes] | None, session: str) -> None:
    """Let go of a claimed session's lock; its lock file goes once no recovery file of that session is left."""
    if claim is None:
        return
    with contextlib.suppress(OSError):
        if not any(config_dir().glob(f"recovery-*.{session}.json")):
            _lock_path(session).unlink()  # while still held: nobody can be claiming it through this file
    claim.close()


def discard(recovery: Recovery) -> None:
    with contextlib.suppress(OSError):
        recovery.path.unlink()
    release(recovery.claim, _session_of(recovery.path))


def set_aside(recovery: Recovery) -> None:
    """Keep an unreadable recovery file as .unreadable (no longer offered), and let go of it."""
    with contextlib.suppress(OSError):
        recovery.path.rename(recovery.path.with_suffix(".unreadable"))
    release(recovery.claim, _session_of(recovery.path))


def write_recovery(target: Path, scene: Scene, preset: Path | None, base: Path) -> None:
    """The worker's job (plain data: a committed scene, which never changes afterwards, and paths). Raises
    OSError or ValueError, which the worker logs and the status bar shows (`autosave failed: ...`)."""
    wrapper = {"format": FORMAT, "preset": str(preset) if preset else None, "base_dir": str(base),
               "saved_at": time.strftime("%Y-%m-%d %H:%M:%S"), "document": scene_to_document(scene, base)}
    try:
        write_atomically(target, dumps_in_pieces(wrapper).encode("utf-8"))  # frames go on meanwhile
    except OSError as error:  # name the file: the status bar's line is all the user sees
        raise OSError(error.errno, f"cannot write the recovery file {target}: {error.strerror}") from None


class Autosave:
    def __init__(self, interval: float = AUTOSAVE_SECONDS) -> None:
        self.interval = interval
        self.armed = True  # off while the user is asked about an earlier session's recovery file
        # This session's name in its files: the process and a random part (a pid is reused after a reboot)
        self.session = f"{os.getpid()}-{secrets.token_hex(4)}"
        self._lock: IO[bytes] | None = None  # held from the first write until close
        self._worker: Latest[None] = Latest("autosave")  # the editor's one kind of background worker
        self._written: Scene | None = None  # the committed scene the file holds
        self._last = time.monotonic()
        self._owned: set[Path] = set()  # recovery files this session wrote
        self._claims: list[Recovery] = []  # other (ended) sessions' files found and not yet let go

    @property
    def error(self) -> str | None:
        """Why the last write failed, if it did."""
        return self._worker.error

    def path(self, preset: Path | None) -> Path:
        """This session's recovery file for `preset`."""
        return recovery_path(preset, self.session)

    def find(self, preset: Path | None) -> Recovery | None:
        """An ended session's recovery file of `preset` (find_recovery), held until restored or let go."""
        recovery = find_recovery(preset)
        if recovery is not None:
            self._claims.append(recovery)
        return recovery

    def discard(self, recovery: Recovery) -> None:
        self._let_go(recovery)
        discard(recovery)

    def set_aside(self, recovery: Recovery) -> None:
        self._let_go(recovery)
        set_aside(recovery)

    def adopt(self, recovery: Recovery) -> None:
        """The user restored `recovery`: it becomes this session's file (a save clears it, a kill leaves it)."""
        self._let_go(recovery)
        target = self.path(recovery.preset)
        if self._locked():
            with contextlib.suppress(OSError):
                os.replace(recovery.path, target)
                self._owned.add(target)
        release(recovery.claim, _session_of(recovery.path))

    def owns(self, path: Path) -> bool:
        """Whether this session wrote the recovery file at `path`."""
        return path in self._owned

    def _let_go(self, recovery: Recovery) -> None:
        self._claims = [kept for kept in self._claims if kept is not recovery]

    def _locked(self) -> bool:
        if self._lock is None:
            self._lock = _lock(self.session)
            if self._lock is None:
                self.error = f"autosave cannot lock {_lock_path(self.session)}: no recovery file is written"
        return self._lock is not None

    def tick(self, state) -> None:  # noqa: ANN001 - EditorState (no import cycle)
        """Once a frame, on the UI thread: start a write when one is due. Costs nothing at 10,000 lights
        (the serialising happens in the worker, from the committed scene)."""
        if not self.armed or self.busy:
            return
        target = self.path(state.document.path)
        for stale in self._owned - {target}:  # the document changed: saved or discarded before
            self._remove(stale)
        if not state.dirty:
            if target in self._owned:  # saved, or undone back to the file
                self._remove(target)
            return
        committed = state.committed
        now = time.monotonic()
        if state.editing or committed is self._written or now - self._last < self.interval or state.problem:
            return
        self._last = now
        if not self._locked():  # a file nobody can tell is alive would be offered to the next editor
            return
        self._written = committed
        self._owned.add(target)
        base = state.document.path.parent if state.document.path else Path.cwd()
        self._worker.submit(write_recovery, target, committed, state.document.path, base)

    @property
    def busy(self) -> bool:
        return self._worker.busy

    def wait(self) -> None:
        """Until the write under way (if any) is on disk."""
        self._worker.join()

    def holds(self, scene: Scene) -> bool:
        """True once the recovery file holds exactly this committed scene (for tests)."""
        return self._written is scene and not self.busy and self.error is None

    def _remove(self, path: Path) -> None:
        with contextlib.suppress(OSError):
            path.unlink()
        self._owned.discard(path)
        self._written = None

    def close(self) -> None:
        """A clean end: the edits were saved or discarded (quitting asks first), so nothing to recover. An
        earlier session's file still being asked about stays for the next editor."""
        self._worker.join()
        for path in list(self._owned):
            self._remove(path)
        for recovery in self._claims:
            release(recovery.claim, _session_of(recovery.path))
        self._claims = []
        release(self._lock, self.session)
        self._lock = None

    def end_abruptly(self) -> None:
        """As a kill ends the session (for tests in one process): the lock goes, the recovery files stay."""
        self._worker.join()
        if self._lock is not None:
            self._lock.close()
            self._lock = None
