"""Frames at the renderer's speed: render and read back on the GL thread, encode on worker threads.

The GL thread draws frame i+1 while workers compress frame i (Pillow and FFmpeg release the GIL
while they work). A bounded number of frames is in flight, so memory stays at a few frames. Each
frame is committed (its file renamed into place, or handed to the video encoder) strictly in order,
so after Ctrl+C or an error the files present are complete and are frames 0..k with no gap.
"""

from __future__ import annotations

import os
import threading
import zlib
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from lighteditor.output.formats import VideoFormat
from lighteditor.util.atomic import publish, replacing, stage, sync_folder
from lighteditor.util.images import encode_png

# zlib's run-length strategy after PNG's row filters: about 40% less CPU than zlib's default matching
# for the tutorial's frames, files about 20% larger. Encoding is what bounds a sequence's speed.
FAST_PNG = {"compress_type": zlib.Z_RLE}
PILLOW_PNG: dict[str, int] = {}  # Pillow's defaults (zlib level 6): the bench's baseline for FAST_PNG


@dataclass(frozen=True, slots=True)
class RawFrame:
    """One frame as glReadPixels returns it: RGB rows, bottom row first, tightly packed."""

    index: int
    size: tuple[int, int]
    data: bytes

    def pixels(self) -> np.ndarray:
        """H x W x 3 uint8, top row first (what Renderer.render returns)."""
        width, height = self.size
        return np.frombuffer(self.data, dtype=np.uint8).reshape(height, width, 3)[::-1]


class FrameSink(Protocol):
    """Where frames go. prepare() runs on several worker threads at once; commit() in frame order."""

    def prepare(self, frame: RawFrame) -> Any: ...

    def commit(self, index: int, prepared: Any) -> None: ...

    def discard(self, prepared: Any) -> None:
        """Drop a prepared frame that will never be committed (the pipeline stopped)."""

    def finish(self) -> None: ...

    def abort(self) -> None: ...


class PngSequence:
    """Frame i to paths[i], each file atomically: encoded and staged (written, fsynced) in parallel,
    renamed into place in order."""

    def __init__(self, paths: list[Path], png: dict[str, int] = FAST_PNG) -> None:
        self.paths = paths
        self.png = png

    def prepare(self, frame: RawFrame) -> Path:
        return stage(self.paths[frame.index], encode_png(frame.pixels(), **self.png))

    def commit(self, index: int, prepared: Path) -> None:
        publish(prepared, self.paths[index], sync=False)

    def discard(self, prepared: Path) -> None:
        prepared.unlink(missing_ok=True)

    def finish(self) -> None:
        self._sync()

    def abort(self) -> None:
        self._sync()  # the files published so far are complete; make them durable too

    def _sync(self) -> None:
        for folder in {path.parent for path in self.paths}:
            sync_folder(folder)


class VideoFile:
    """All frames into one video; the file appears (atomically) only when the clip is complete."""

    def __init__(self, path: Path, fmt: VideoFormat, size: tuple[int, int], fps: float) -> None:
        from lighteditor.output.video import VideoWriter

        self._replacing = replacing(path)
        temporary = self._replacing.__enter__()
        try:
            self._writer = VideoWriter(temporary, fmt, size, fps)
        except BaseException as error:
            self._replacing.__exit__(type(error), error, error.__traceback__)
            raise

    def prepare(self, frame: RawFrame) -> np.ndarray:
        return np.ascontiguousarray(frame.pixels())

    def commit(self, index: int, prepared: np.ndarray) -> None:
        self._writer.write(prepared)

    def discard(self, prepared: np.ndarray) -> None:
        pass

    def finish(self) -> None:
        try:
            self._writer.close()
        except BaseException as error:
            self._replacing.__exit__(type(error), error, error.__traceback__)
            raise
        self._replacing.__exit__(None, None, None)

    def abort(self) -> None:
        self._writer.discard()
        self._replacing.__exit__(KeyboardInterrupt, KeyboardInterrupt(), None)  # removes the temporary


class FramePipeline:
    """Frames submitted in order, prepared in parallel, committed in order; at most `depth` in flight."""

    def __init__(self, sink: FrameSink, workers: int | None = None, depth: int | None = None,
                 on_commit: Callable[[int], None] | None = None) -> None:
        self.sink = sink
        workers = workers or min(4, os.cpu_count() or 1)
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="frame-encoder")
        self._slots = threading.BoundedSemaphore(depth or 2 * workers + 1)
        self._turn = threading.Condition()
        self._next = 0  # the index whose commit is due
        self._failure: BaseException | None = None
        self._stopping = False
        self._futures: list[Future] = []
        self._on_commit = on_commit

    def submit(self, frame: RawFrame) -> None:
        """Hand a frame over; blocks while the pipeline is full. Raises a worker's error here."""
        self._raise_failure()
        self._slots.acquire()
        self._futures = [f for f in self._futures if not f.done()]
        self._futures.append(self._pool.submit(self._work, frame))

    def close(self) -> None:
        """Wait for every frame to be committed and finish the output; raises the first error."""
        for future in self._futures:
            future.result()
        self._pool.shutdown(wait=True)
        self._raise_failure()
        self.sink.finish()

    def abort(self) -> None:
        """Stop: frames not yet committed are dropped, complete outputs stay, partial ones go."""
        with self._turn:
            self._stopping = True
            self._turn.notify_all()
        self._pool.shutdown(wait=True, cancel_futures=True)
        self.sink.abort()

    def __enter__(self) -> FramePipeline:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, trace: Any) -> None:
        if kind is None:
            try:
                self.close()
            except BaseException:
                self.abort()
                raise
        else:
            self.abort()

    def _work(self, frame: RawFrame) -> None:
        try:
            prepared = self.sink.prepare(frame)
            with self._turn:
                while self._next != frame.index and not self._stopping:
                    self._turn.wait()
                if self._stopping:
                    self.sink.discard(prepared)
                    return
            self.sink.commit(frame.index, prepared)
            with self._turn:
                self._next += 1
                self._turn.notify_all()
            if self._on_commit is not None:
                self._on_commit(frame.index)
        except BaseException as error:
            with self._turn:
                if self._failure is None:
                    self._failure = error
                self._stopping = True
                self._turn.notify_all()
        finally:
            self._slots.release()

    def _raise_failure(self) -> None:
        if self._failure is not None:
            raise self._failure
