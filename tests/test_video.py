"""Video and animated images: decoded back with PyAV and Pillow (frame count, size, codec, pixel format)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_run import Ran, run_main
from PIL import Image

import lighteditor
from lighteditor.util.resources import default_preset, presets_dir

av = pytest.importorskip("av", reason="the video extra (scripts/setup test installs it)")

TUTORIAL = default_preset()
ELEVATED = presets_dir() / "tutorial20-elevated.json"


def run(*args: str, code: str | None = None) -> subprocess.CompletedProcess | Ran:
    """The command line in this process (tests/cli_run.py), or `code` run as a script with ARGS."""
    if code is None:
        return run_main(*args)
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=300)


def decode(path: Path) -> tuple[list[np.ndarray], dict]:
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = [frame.to_ndarray(format="rgb24") for frame in container.decode(stream)]
        context = stream.codec_context
        return frames, {"codec": context.name, "pix_fmt": context.pix_fmt, "size": (stream.width, stream.height),
                        "rate": stream.average_rate, "profile": context.profile}


@pytest.mark.gl
@pytest.mark.parametrize(("suffix", "codec", "pix_fmt"), [(".mp4", "h264", "yuv420p"), (".webm", "vp9", "yuv420p")])
def test_video_decodes_with_its_codec_size_and_frame_count(tmp_path: Path, suffix: str, codec: str, pix_fmt: str):
    out = tmp_path / f"chase{suffix}"
    result = run("render", str(ELEVATED), "-o", str(out), "--size", "160x100", "--duration", "0.5", "--fps", "24")
    assert result.returncode == 0, result.stderr
    frames, stream = decode(out)
    assert len(frames) == 12
    assert (stream["codec"], stream["pix_fmt"]) == (codec, pix_fmt)
    assert stream["size"] == (160, 100)
    assert stream["rate"] == 24
    expected = lighteditor.render(lighteditor.load_preset(ELEVATED), (160, 100), time=0.25)
    assert np.abs(frames[6].astype(int) - expected).mean() < 3  # lossy, but the same picture
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary left


def _gif_delays(path: Path) -> list[int]:
    with Image.open(path) as image:
        delays = []
        for index in range(image.n_frames):
            image.seek(index)
            delays.append(image.info["duration"])
        return delays


@pytest.mark.gl
@pytest.mark.parametrize(("fps", "delay_ms"), [(60, 20), (30, 30), (1000, 20)])
def test_gif_frames_share_one_delay_a_browser_honours(tmp_path: Path, fps: int, delay_ms: int):
    # Delays rounded per frame to match 60 frames/s were 20, 10, 20, 20, 10 ms: browsers hold each 10 ms
    # frame for 100, so the clip stuttered; one delay of at least 2 hundredths plays steadily.
    out = tmp_path / "chase.gif"
    result = run("render", str(ELEVATED), "-o", str(out), "--size", "80x50", "--frames", "7", "--fps", str(fps))
    assert result.returncode == 0, result.stderr
    assert _gif_delays(out) == [delay_ms] * 7
    # and the frames are timed at the rate it plays: 0.5 s of animation is 0.5 s of GIF
    result = run("render", str(ELEVATED), "-o", str(out), "--size", "80x50", "--duration", "0.5", "--fps", str(fps))
    assert result.returncode == 0, result.stderr
    assert len(_gif_delays(out)) == round(0.5 * 1000 / delay_ms)


@pytest.mark.gl
def test_mp4_is_browser_playable_h264(tmp_path: Path):
    out = tmp_path / "chase.mp4"
    assert run("render", str(TUTORIAL), "-o", str(out), "--size", "64x40", "--frames", "3").returncode == 0
    _, stream = decode(out)
    assert stream["profile"] in ("High", "Main", "Constrained Baseline")
    data = out.read_bytes()
    assert data.index(b"moov") < data.index(b"mdat")  # faststart: the index before the data, so it streams


@pytest.mark.gl
def test_gif_and_webp_are_animated_and_loop(tmp_path: Path):
    for suffix in (".gif", ".webp"):
        out = tmp_path / f"chase{suffix}"
        result = run("render", str(ELEVATED), "-o", str(out), "--size", "80x50", "--frames", "6", "--fps", "10")
        assert result.returncode == 0, result.stderr
        with Image.open(out) as image:
            assert image.format == suffix[1:].upper()
            assert image.is_animated and image.n_frames == 6
            assert image.size == (80, 50)
            assert image.info["loop"] == 0  # forever
    frames, stream = decode(tmp_path / "chase.gif")
    assert stream["codec"] == "gif" and len(frames) == 6
    expected = lighteditor.render(lighteditor.load_preset(ELEVATED), (80, 50), time=0.2)
    assert np.abs(frames[2].astype(int) - expected).mean() < 4  # a palette of its own per frame


@pytest.mark.gl
def test_a_looped_clip_ends_one_frame_before_it_starts(tmp_path: Path):
    out = tmp_path / "loop.mp4"
    result = run("render", str(ELEVATED), "-o", str(out), "--size", "160x100", "--loop", "--fps", "3")
    assert result.returncode == 0, result.stderr
    period = 2 * math.pi / 0.342
    count = round(period * 3)
    frames, _ = decode(out)
    assert len(frames) == count
    scene = lighteditor.load_preset(ELEVATED)
    step = period / count

    def error(frame: np.ndarray, t: float) -> float:
        return float(np.abs(frame.astype(int) - lighteditor.render(scene, (160, 100), time=t)).mean())

    # the last frame is the scene one step before the period ends, not the first frame again
    assert error(frames[-1], (count - 1) * step) < error(frames[-1], 0.0)
    assert error(frames[-1], (count - 1) * step) < error(frames[-1], (count - 3) * step)
    assert error(frames[0], 0.0) < error(frames[0], step)
    assert np.array_equal(lighteditor.render(scene, (160, 100), time=count * step),
                          lighteditor.render(scene, (160, 100), time=0.0))


def test_odd_sizes_for_h264_are_one_line(tmp_path: Path):
    result = run("render", str(TUTORIAL), "-o", str(tmp_path / "x.mp4"), "--size", "63x40", "--frames", "2")
    assert result.returncode == 1
    assert result.stderr.strip().splitlines() == [
        f"lighteditor: {TUTORIAL}: .mp4 (H.264, yuv420p) needs an even width and height, got 63x40"]
    assert list(tmp_path.iterdir()) == []


def test_without_pyav_the_message_says_what_to_install(tmp_path: Path):
    hide_av = ("import sys; sys.modules['av'] = None; from lighteditor.cli.commands import main; "
               "sys.exit(main(sys.argv[1:]))")
    out = tmp_path / "x.webm"
    result = run("render", str(TUTORIAL), "-o", str(out), "--size", "16x10", "--frames", "2", code=hide_av)
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'lighteditor[video]'" in lines[0], result.stderr
    assert list(tmp_path.iterdir()) == []
