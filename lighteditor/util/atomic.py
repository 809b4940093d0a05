"""Atomic file replacement: readers see the old file or the new one, never half of either."""

from __future__ import annotations

import os
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def write_atomically(path: str | Path, data: bytes) -> None:
    """Temporary file in the same folder, write, flush, fsync, rename over `path`, fsync the folder.

    Raises OSError; on any failure the temporary file is removed and `path` is untouched.
    """
    publish(stage(path, data), path)


def _temporary_beside(path: str | Path) -> tuple[int, str]:
    try:
        return tempfile.mkstemp(prefix=f".{Path(path).name}.", suffix=".tmp", dir=Path(path).parent)
    except OSError as error:  # name the file asked for, not the temporary nobody knows of
        raise OSError(error.errno, error.strerror, str(path)) from None


def stage(path: str | Path, data: bytes) -> Path:
    """The first half of write_atomically: `data` in a temporary beside `path`, on disk (fsynced).

    Writers on several threads stage in parallel and publish in the order they choose.
    """
    handle, name = _temporary_beside(path)
    try:
        with os.fdopen(handle, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
    except BaseException:
        Path(name).unlink(missing_ok=True)
        raise
    return Path(name)


def publish(temporary: Path, path: str | Path, sync: bool = True) -> None:
    """The second half: rename a staged temporary over `path` (removing it on failure).

    sync=False leaves the folder's fsync (which makes the rename survive a power cut) to a later
    sync_folder(), for writers that publish many files; atomicity does not depend on it.
    """
    path = Path(path)
    try:
        # Keep the permissions of the file we replace; a new file gets what open() would give it.
        mode = path.stat().st_mode & 0o777 if path.exists() else 0o666 & ~_umask()
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    if sync:
        sync_folder(path.parent)


@contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path beside `path` for a writer that needs a file name (a video encoder).

    When the block ends normally the temporary is fsynced and renamed over `path`; when it raises
    (Ctrl+C included) the temporary is removed and `path` is untouched.
    """
    handle, name = _temporary_beside(path)
    temporary = Path(name)
    try:
        os.close(handle)  # in the try: Ctrl+C landing here must not leave the temporary behind
        yield temporary
        fd = os.open(temporary, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    publish(temporary, path)


_umask_lock = threading.Lock()


def _umask() -> int:
    """The process's umask, learnt without changing it where the system says it (Linux 4.7+ in
    /proc/self/status): setting it for a moment, the only other way, would hand any thread creating a file
    at that moment a umask of 0, and no lock here can hold back another library's threads."""
    try:
        with open("/proc/self/status", encoding="ascii", errors="replace") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _umask_lock:  # no /proc: at least our own writer threads never interleave the dance
        mask = os.umask(0)
        os.umask(mask)
    return mask


def sync_folder(folder: str | Path) -> None:
    """fsync a folder, which makes the renames in it durable; not every system lets a folder be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
