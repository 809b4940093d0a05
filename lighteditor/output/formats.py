"""The kinds of output `render` writes, chosen by the file's suffix (no GL, no PyAV needed to ask)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

GIF_MIN_DELAY = 2  # hundredths of a second: browsers show a GIF frame of 0 or 1 for 10


def gif_delay(fps: float) -> int:
    """A GIF frame's delay in hundredths (the format's unit), the same for every frame: round(100 / fps), at
    least GIF_MIN_DELAY. Per-frame delays rounded to match fps exactly (2, 2, 1, ... at 60) make a browser
    hold every frame of 1 for 10, so a GIF plays at a steady 100 / delay instead (60 frames/s at 50), and its
    frames are timed at that rate (RenderSettings.playing_as)."""
    return max(GIF_MIN_DELAY, round(100 / fps))


VIDEO_EXTRA_MISSING = ("video output needs PyAV, lighteditor's 'video' extra: "
                       "pip install 'lighteditor[video]' (or: bash scripts/setup video)")


@dataclass(frozen=True, slots=True)
class VideoFormat:
    """One container and codec, with the settings that make it play where people look at it."""

    suffix: str
    codec: str
    pix_fmt: str
    codec_options: dict[str, str] = field(default_factory=dict)
    container_options: dict[str, str] = field(default_factory=dict)
    even_size: bool = False  # 4:2:0 chroma: libx264 refuses odd widths and heights


VIDEO_FORMATS: dict[str, VideoFormat] = {
    # H.264 High in yuv420p plays in every browser; faststart puts the index first so it streams.
    ".mp4": VideoFormat(".mp4", "libx264", "yuv420p", {"crf": "18", "preset": "medium"},
                        {"movflags": "+faststart"}, even_size=True),
    # VP9 in constant-quality mode (b:v 0 with a crf), row threading for speed.
    ".webm": VideoFormat(".webm", "libvpx-vp9", "yuv420p", {"crf": "31", "b": "0", "row-mt": "1",
                                                            "deadline": "good", "cpu-used": "4"}),
    # The palette is made per frame by FFmpeg's palettegen/paletteuse (see video.py); loop forever.
    ".gif": VideoFormat(".gif", "gif", "pal8", {}, {"loop": "0"}),
    ".webp": VideoFormat(".webp", "libwebp_anim", "yuv420p", {"quality": "90"}, {"loop": "0"}),
}

FORMAT_NAMES = ("png", *(suffix[1:] for suffix in VIDEO_FORMATS))


def video_format(path: str | Path) -> VideoFormat | None:
    """The video format a path's suffix asks for, or None for a PNG (or anything else)."""
    return VIDEO_FORMATS.get(Path(path).suffix.lower())


def is_supported(path: str | Path) -> bool:
    return Path(path).suffix.lower() in (".png", *VIDEO_FORMATS)


def check_size(fmt: VideoFormat, size: tuple[int, int]) -> str | None:
    """Why `fmt` cannot be written at `size`, or None."""
    if fmt.even_size and (size[0] % 2 or size[1] % 2):
        return f"{fmt.suffix} (H.264, yuv420p) needs an even width and height, got {size[0]}x{size[1]}"
    return None
