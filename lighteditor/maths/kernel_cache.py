"""Where numba keeps lighteditor's compiled kernels (about 10 s of compiling saved a process): a folder named after
the sources the kernels are compiled from, under NUMBA_CACHE_DIR if set, else the user's cache folder, and the
pruning of folders that other versions of those sources left behind."""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import time
from collections.abc import Iterable
from pathlib import Path

import numba
from numba.core import config as numba_config

from lighteditor.util.config import cache_dir

KERNEL_FOLDER_PREFIX = "budget-kernels-"
UNUSED_DAYS = 30  # a kernel folder no process has used for this long is removed


def kernel_folder(sources: Iterable[Path]) -> str | None:
    """The folder for kernels compiled from `sources` (all the files whose formulas they take in: numba itself
    only notices a change to the decorated function's own file), made and marked as used now. None where no
    folder can be written: the kernels are then compiled in every process."""
    try:
        digest = hashlib.sha256(b"".join(Path(s).read_bytes() for s in sources) + numba.__version__.encode())
        base = Path(os.environ.get("NUMBA_CACHE_DIR") or cache_dir())
        folder = base / f"{KERNEL_FOLDER_PREFIX}{digest.hexdigest()[:16]}"
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
        os.utime(folder)  # its last use, which prune_unused_kernel_folders goes by
    except (OSError, RuntimeError):  # RuntimeError: no home folder
        return None
    prune_unused_kernel_folders(folder)
    return str(folder)


def prune_unused_kernel_folders(current: Path, unused_days: float = UNUSED_DAYS) -> list[Path]:
    """Remove the kernel folders beside `current` (other versions of the sources) that no process has used for
    `unused_days` (each folder is touched when a process starts with it): without this every edit or upgrade
    left 1.6 MB behind for good. A folder in recent use may belong to another installed lighteditor, so it stays.
    The folders removed."""
    cutoff = time.time() - unused_days * 86400.0
    removed = []
    for other in current.parent.glob(f"{KERNEL_FOLDER_PREFIX}*"):
        try:
            if other != current and other.is_dir() and not other.is_symlink() and other.stat().st_mtime < cutoff:
                shutil.rmtree(other)
                removed.append(other)
        except OSError:  # another process removed it first, or it is not ours to remove: leave it
            continue
    return removed


def point_numba_at(folder: str | None) -> str:
    """Make `folder` numba's cache folder (read as each `@njit(cache=True)` kernel is decorated; None leaves it)
    and return the previous one, which a kernel module restores after its last kernel so that nothing else
    compiled in the process lands in lighteditor's folder."""
    previous = numba_config.CACHE_DIR
    if folder is not None:
        numba_config.CACHE_DIR = folder
    return previous
