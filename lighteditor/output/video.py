"""Video and animated images through PyAV (FFmpeg in the wheel): .mp4, .webm, .gif, .webp.

PyAV encodes numpy frames in this process: no ffmpeg binary, no pipe to feed, and the same
library decodes the files in the tests (frame count, codec, pixel format). Frames go in one at a
time, so a clip of any length needs the memory of a few frames.
"""

from __future__ import annotations

import contextlib
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from lighteditor.output.formats import VIDEO_EXTRA_MISSING, VideoFormat, gif_delay
from lighteditor.util.errors import RenderError


class OutputError(RenderError):
    """An output cannot be written as asked (a missing extra, an encoder's refusal); one line."""


def require_av() -> Any:
    try:
        import av
    except ImportError:
        raise OutputError(VIDEO_EXTRA_MISSING) from None
    return av


def frame_rate(fps: float) -> Fraction:
    # FFmpeg wants a rational rate: 60 -> 60/1, 29.97 -> 30000/1001.
    return Fraction(fps).limit_denominator(1001)


class VideoWriter:
    """Encode RGB frames (H x W x 3 uint8, top row first) in order into one file; close() finishes it."""

    def __init__(self, path: str | Path, fmt: VideoFormat, size: tuple[int, int], fps: float) -> None:
        av = require_av()
        self._av = av
        self.size = size
        rate = frame_rate(fps)
        self._time_base = 1 / rate
        self._pts_step = 1
        if fmt.suffix == ".gif":  # frames timed in the format's hundredths, one delay for all (gif_delay)
            self._time_base, self._pts_step = Fraction(1, 100), gif_delay(fps)
            rate = Fraction(100, self._pts_step)
        try:
            self._container = av.open(str(path), "w", format=_muxer(fmt), options=dict(fmt.container_options))
            self._stream = self._container.add_stream(fmt.codec, rate=rate, options=dict(fmt.codec_options))
        except av.FFmpegError as error:
            raise OutputError(f"cannot write {fmt.suffix}: {error}") from None
        self._stream.width, self._stream.height = size
        self._stream.pix_fmt = fmt.pix_fmt
        self._palette = _palette_graph(av, size, self._time_base) if fmt.pix_fmt == "pal8" else None
        self._count = 0

    def write(self, pixels: np.ndarray) -> None:
        frame = self._av.VideoFrame.from_ndarray(np.ascontiguousarray(pixels), format="rgb24")
        frame.pts = self._count * self._pts_step
        frame.time_base = self._time_base
        self._count += 1
        if self._palette is None:
            self._encode(frame)
        else:
            self._palette.push(frame)
            self._drain_palette()

    def close(self) -> None:
        """Flush the encoder and finish the file (its index, its trailer)."""
        if self._palette is not None:
            self._palette.push(None)
            self._drain_palette()
        self._encode(None)
        self._container.close()

    def discard(self) -> None:
        """Close without caring whether the file is complete (it is about to be deleted)."""
        with contextlib.suppress(Exception):  # a half-written container may refuse to close cleanly
            self._container.close()

    def _encode(self, frame: Any) -> None:
        for packet in self._stream.encode(frame):
            self._container.mux(packet)

    def _drain_palette(self) -> None:
        while True:
            try:
                frame = self._palette.pull()
            except (self._av.BlockingIOError, self._av.EOFError):
                return
            self._encode(frame)


def _muxer(fmt: VideoFormat) -> str:
    # Named explicitly: the file is a temporary whose own suffix says nothing.
    return {".mp4": "mp4", ".webm": "webm", ".gif": "gif", ".webp": "webp"}[fmt.suffix]


def _palette_graph(av: Any, size: tuple[int, int], time_base: Fraction) -> Any:
    """rgb24 -> a 256-colour palette made for each frame -> pal8 with dithering (FFmpeg's GIF recipe).

    A palette per frame keeps every frame's colours as the lights move over the checkerboard; one
    palette for the whole clip would need every frame before the first could be written.
    """
    graph = av.filter.Graph()
    source = graph.add_buffer(width=size[0], height=size[1], format="rgb24", time_base=time_base)
    split = graph.add("split")
    palette = graph.add("palettegen", "stats_mode=single")
    use = graph.add("paletteuse", "new=1")
    sink = graph.add("buffersink")
    source.link_to(split)
    split.link_to(use, 0, 0)
    split.link_to(palette, 1, 0)
    palette.link_to(use, 0, 1)
    use.link_to(sink)
    graph.configure()
    return graph
