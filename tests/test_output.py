"""Frame sequences through the overlapped pipeline, batches of presets, --jobs, --loop, Ctrl+C."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_main
from PIL import Image
from signal_children import lighteditor_command

import lighteditor
from lighteditor.gpu.options import RenderOptions
from lighteditor.output.jobs import frame_paths
from lighteditor.output.pipeline import PILLOW_PNG, FramePipeline, PngSequence, RawFrame
from lighteditor.output.sequence import render_overlapped, render_plain
from lighteditor.output.timeline import Timeline
from lighteditor.util.resources import default_preset, presets_dir

TUTORIAL = default_preset()
SIZE = (48, 30)


run = run_main  # the command line in this process (tests/cli_run.py)


def process(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """`python -m lighteditor ARGS` in a process of its own: --jobs starts workers, the bench whole processes."""
    return subprocess.run([sys.executable, "-m", "lighteditor", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def read_png(path: Path) -> np.ndarray:
    with Image.open(path) as image:
        return np.asarray(image).copy()


def no_temporaries(folder: Path) -> bool:
    return not [p for p in folder.iterdir() if p.name.endswith(".tmp")]


def broken_preset(folder: Path) -> Path:
    doc = json.loads(TUTORIAL.read_text())
    doc["camera"]["fov_y"] = 200
    path = folder / "broken.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.gl
def test_overlapped_frames_are_the_renderers_frames_in_order(renderer, tmp_path: Path):
    scene = lighteditor.load_preset(TUTORIAL)
    frames = Timeline(0.5, 0.25, 9, 4.0)
    paths = frame_paths(tmp_path / "f.png", frames.count)
    render_overlapped(renderer, scene, SIZE, frames, RenderOptions(), PngSequence(paths), workers=3)
    for i, path in enumerate(paths):
        assert np.array_equal(read_png(path), renderer.render(scene, SIZE, 0.5 + 0.25 * i)), i
    assert no_temporaries(tmp_path)


@pytest.mark.gl
def test_with_pillows_settings_the_pipeline_writes_the_plain_loops_bytes(renderer, tmp_path: Path):
    scene = lighteditor.load_preset(presets_dir() / "tutorial20-elevated.json")
    frames = Timeline(0.0, 0.5, 4, 2.0)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    plain = frame_paths(tmp_path / "a" / "f.png", 4)
    overlapped = frame_paths(tmp_path / "b" / "f.png", 4)
    render_plain(renderer, scene, SIZE, frames, RenderOptions(), plain)
    render_overlapped(renderer, scene, SIZE, frames, RenderOptions(), PngSequence(overlapped, PILLOW_PNG))
    for a, b in zip(plain, overlapped, strict=True):
        assert a.read_bytes() == b.read_bytes()


class SlowFirstFrames(PngSequence):
    """Early frames take longest to prepare, so later ones are ready first and must wait their turn."""

    def __init__(self, paths: list[Path]) -> None:
        super().__init__(paths)
        self.committed: list[int] = []
        self.lock = threading.Lock()

    def prepare(self, frame: RawFrame) -> Path:
        time.sleep(0.02 * (len(self.paths) - frame.index))
        return super().prepare(frame)

    def commit(self, index: int, prepared: Path) -> None:
        with self.lock:
            self.committed.append(index)
            # every frame before this one is on disk already: the files present are always a prefix
            assert all(path.is_file() for path in self.paths[:index])
        super().commit(index, prepared)


def test_frames_are_committed_in_order_however_long_each_takes(tmp_path: Path):
    paths = frame_paths(tmp_path / "f.png", 6)
    sink = SlowFirstFrames(paths)
    with FramePipeline(sink, workers=4, depth=6) as pipeline:
        for i in range(6):
            pipeline.submit(RawFrame(i, (2, 2), bytes([i] * 12)))
    assert sink.committed == list(range(6))
    assert [read_png(p)[0, 0, 0] for p in paths] == list(range(6))


def test_a_failing_frame_stops_the_pipeline_and_leaves_only_complete_files(tmp_path: Path):
    paths = frame_paths(tmp_path / "f.png", 8)
    paths[3] = tmp_path / "missing-folder" / "f_0003.png"  # staging this one fails
    with pytest.raises(FileNotFoundError), FramePipeline(PngSequence(paths), workers=2) as pipeline:
        for i in range(8):
            pipeline.submit(RawFrame(i, (4, 4), bytes(48)))
            time.sleep(0.01)
    present = sorted(p.name for p in tmp_path.iterdir() if p.is_file())
    assert present == [p.name for p in paths[:len(present)]]  # a prefix, frames 0..k
    assert len(present) <= 3
    assert no_temporaries(tmp_path)


def interrupt(args: list[str], ready: Callable[..., bool]) -> subprocess.CompletedProcess:
    """Run lighteditor, wait until `ready()` (or `ready(process)`), press Ctrl+C, wait for it to exit.

    As a terminal does, SIGINT goes to the whole process group (the --jobs workers too).
    """
    process = subprocess.Popen(lighteditor_command(*args), start_new_session=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    check = ready if ready.__code__.co_argcount == 0 else (lambda: ready(process))
    deadline = time.monotonic() + 120
    while not check() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    return subprocess.CompletedProcess(args, process.returncode, "", stderr)


@pytest.mark.gl
def test_a_failure_before_the_first_frame_removes_the_videos_temporary(renderer, tmp_path: Path):
    pytest.importorskip("av", reason="the video extra (scripts/setup test installs it)")
    from lighteditor.output.formats import video_format
    from lighteditor.output.pipeline import VideoFile
    from lighteditor.util.errors import RenderError

    sink = VideoFile(tmp_path / "clip.mp4", video_format(tmp_path / "clip.mp4"), (64, 40), 30.0)
    assert len(list(tmp_path.glob(".clip.mp4.*.tmp"))) == 1
    with pytest.raises(RenderError, match="cannot render 0x0"):  # before the pipeline took the sink
        render_overlapped(renderer, lighteditor.load_preset(TUTORIAL), (0, 0), Timeline(0.0, 1 / 30, 2, 30.0),
                          RenderOptions.parse("forward"), sink)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.gl
@pytest.mark.slow
def test_ctrl_c_leaves_only_complete_frames_and_no_temporaries(tmp_path: Path):
    out = tmp_path / "chase.png"
    result = interrupt(["render", str(TUTORIAL), "-o", str(out), "--frames", "2000", "--size", "640x400"],
                       lambda: len(list(tmp_path.glob("chase_*.png"))) >= 5)
    assert result.returncode == 130, result.stderr
    assert result.stderr.strip().splitlines()[-1] == "lighteditor: interrupted"
    frames = sorted(tmp_path.glob("chase_*.png"))
    assert 5 <= len(frames) < 2000
    assert [p.name for p in frames] == [f"chase_{i:04d}.png" for i in range(len(frames))]
    for path in frames:
        with Image.open(path) as image:
            image.load()  # a truncated PNG raises here
            assert image.size == (640, 400)
    assert no_temporaries(tmp_path)


def _group_size(leader: int) -> int:
    """How many processes are in the process group `leader` leads (/proc: Linux)."""
    count = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # the process ended meanwhile
            continue
        count += int(fields[2]) == leader  # after the name: state, ppid, pgrp
    return count


@pytest.mark.gl
@pytest.mark.slow
def test_ctrl_c_while_the_workers_start_prints_no_traceback(tmp_path: Path):
    """Ctrl+C as soon as the --jobs workers exist, while they still import: each holds it until it has its own
    handling (it used to die in its import with a KeyboardInterrupt traceback, about half the time here)."""
    presets = [str(TUTORIAL), str(presets_dir() / "tutorial20-elevated.json")]
    for _ in range(3):
        result = interrupt(["render", *presets, "--out-dir", str(tmp_path), "--frames", "400", "--size", "320x200",
                            "--jobs", "2"], lambda process: _group_size(process.pid) >= 3)
        assert result.returncode == 130, result.stderr
        assert "Traceback" not in result.stderr, result.stderr
        assert result.stderr.strip().splitlines()[-1] == "lighteditor: interrupted"
        assert no_temporaries(tmp_path)


@pytest.mark.gl
@pytest.mark.slow
def test_ctrl_c_stops_every_job_and_leaves_only_complete_frames(tmp_path: Path):
    presets = [str(TUTORIAL), str(presets_dir() / "tutorial20-elevated.json")]
    result = interrupt(["render", *presets, "--out-dir", str(tmp_path), "--frames", "400", "--size", "320x200",
                        "--jobs", "2"], lambda: len(list(tmp_path.glob("*.png"))) >= 10)
    assert result.returncode == 130, result.stderr
    assert result.stderr.strip().splitlines()[-1] == "lighteditor: interrupted"
    assert "Traceback" not in result.stderr
    frames = sorted(tmp_path.glob("*.png"))
    assert 10 <= len(frames) < 800
    for path in frames:
        with Image.open(path) as image:
            image.load()
    assert no_temporaries(tmp_path)


@pytest.mark.gl
@pytest.mark.slow
def test_ctrl_c_during_a_video_leaves_no_file(tmp_path: Path):
    pytest.importorskip("av", reason="the video extra (scripts/setup test installs it)")
    started = time.monotonic()

    def well_into_the_clip() -> bool:  # its temporary exists and frames have gone in for a second
        if not list(tmp_path.glob(".long.mp4.*.tmp")):
            return False
        return time.monotonic() - started > 1.0

    result = interrupt(["render", str(TUTORIAL), "-o", str(tmp_path / "long.mp4"), "--size", "320x200",
                        "--frames", "5000"], well_into_the_clip)
    assert result.returncode == 130, result.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.gl
def test_a_batch_writes_every_good_preset_and_names_the_broken_one(tmp_path: Path):
    broken = broken_preset(tmp_path)
    elevated = presets_dir() / "tutorial20-elevated.json"
    out = tmp_path / "out"
    result = run("render", str(TUTORIAL), str(broken), str(elevated), "--out-dir", str(out), "--size", "48x30",
                 "--time", "1.5")
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert lines[-2].startswith(f"lighteditor: {broken}: camera.fov_y: ")
    assert lines[-1] == "lighteditor: 1 of 3 presets failed; the others were written"
    assert sorted(p.name for p in out.iterdir()) == ["tutorial20-elevated.png", "tutorial20.png"]
    for preset in (TUTORIAL, elevated):
        expected = lighteditor.render(lighteditor.load_preset(preset), SIZE, time=1.5)
        assert np.array_equal(read_png(out / f"{preset.stem}.png"), expected)


@pytest.mark.gl
def test_folders_and_globs_name_outputs_after_their_presets(tmp_path: Path):
    folder = run("render", str(presets_dir()), "--out-dir", str(tmp_path / "all"), "--size", "16x10")
    assert folder.returncode == 0, folder.stderr
    shipped = sorted(p.stem for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json"))
    assert sorted(p.stem for p in (tmp_path / "all").iterdir()) == shipped
    globbed = run("render", str(presets_dir() / "tutorial20*.json"), "--out-dir", str(tmp_path / "some"),
                  "--size", "16x10", "--frames", "2")
    assert globbed.returncode == 0, globbed.stderr
    assert sorted(p.name for p in (tmp_path / "some").iterdir()) == [
        "tutorial20-elevated_0000.png", "tutorial20-elevated_0001.png", "tutorial20_0000.png", "tutorial20_0001.png"]


def test_batch_input_problems_are_one_line(tmp_path: Path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for sub in ("a", "b"):
        (tmp_path / sub / "same.json").write_text(TUTORIAL.read_text())
    clash = run("render", str(tmp_path / "a" / "same.json"), str(tmp_path / "b" / "same.json"),
                "--out-dir", str(tmp_path / "out"))
    assert clash.returncode == 2 and "same name 'same'" in clash.stderr
    nothing = run("render", str(tmp_path / "nothing*.json"), "--out-dir", str(tmp_path / "out"))
    assert nothing.returncode == 2 and "no file matches" in nothing.stderr
    several = run("render", str(TUTORIAL), str(TUTORIAL), "-o", str(tmp_path / "x.png"))
    assert several.returncode == 2 and "--out-dir" in several.stderr
    for result in (clash, nothing, several):
        assert len(result.stderr.strip().splitlines()) == 1


@pytest.mark.gl
@pytest.mark.slow
def test_two_jobs_write_the_same_bytes_as_one(tmp_path: Path):
    presets = [str(TUTORIAL), str(presets_dir() / "studio.json")]
    common = ["--size", "48x30", "--frames", "10", "--fps", "5"]
    one = run("render", *presets, "--out-dir", str(tmp_path / "one"), *common)
    two = process("render", *presets, "--out-dir", str(tmp_path / "two"), *common, "--jobs", "2")
    assert one.returncode == 0 and two.returncode == 0, one.stderr + two.stderr
    names = sorted(p.name for p in (tmp_path / "one").iterdir())
    assert len(names) == 20
    assert names == sorted(p.name for p in (tmp_path / "two").iterdir())
    for name in names:
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes(), name


@pytest.mark.gl
def test_a_shorter_rerun_names_the_frames_left_from_the_longer_one(tmp_path: Path):
    out = tmp_path / "chase.png"
    first = run("render", str(TUTORIAL), "-o", str(out), "--frames", "3", "--size", "16x10")
    assert first.returncode == 0 and "note:" not in first.stderr
    again = run("render", str(TUTORIAL), "-o", str(out), "--frames", "2", "--size", "16x10")
    assert again.returncode == 0, again.stderr
    assert again.stderr.strip().splitlines()[-1] == (
        f"lighteditor: note: {tmp_path / 'chase_0002.png'} is left from an earlier, longer run (this one wrote 2 "
        "frames): remove it and the frames after it before assembling the sequence")
    assert (tmp_path / "chase_0002.png").exists()  # the user's file: named, never deleted
    once = run("render", str(TUTORIAL), "-o", str(out), "--frames", "1", "--size", "16x10")
    assert once.returncode == 0, once.stderr
    assert "(this one wrote 1 frame): remove it" in once.stderr.strip().splitlines()[-1]  # "1 frame", not "1 frames"


@pytest.mark.gl
def test_a_loop_is_one_period_and_its_last_frame_is_one_step_before_the_first(tmp_path: Path):
    preset = presets_dir() / "tutorial20-elevated.json"
    result = run("render", str(preset), "-o", str(tmp_path / "loop.png"), "--loop", "--fps", "3",
                 "--size", "48x30")
    assert result.returncode == 0, result.stderr
    period = 2 * math.pi / 0.342
    count = round(period * 3)
    frames = sorted(tmp_path.glob("loop_*.png"))
    assert len(frames) == count == 55
    scene = lighteditor.load_preset(preset)
    step = period / count
    first, last = read_png(frames[0]), read_png(frames[-1])
    assert np.array_equal(first, lighteditor.render(scene, SIZE, time=0.0))
    assert np.array_equal(last, lighteditor.render(scene, SIZE, time=(count - 1) * step))
    assert not np.array_equal(first, last)
    # frame N, the one after the last, would be frame 0 again: no jump when the clip repeats
    assert np.array_equal(lighteditor.render(scene, SIZE, time=count * step), first)


def test_loop_without_a_common_period_is_one_line(tmp_path: Path):
    doc = json.loads(TUTORIAL.read_text())
    doc["point_lights"][1]["motion"]["speed"] = 0.342 * math.sqrt(2)
    preset = tmp_path / "drift.json"
    preset.write_text(json.dumps(doc))
    result = run("render", str(preset), "-o", str(tmp_path / "x.png"), "--loop")
    assert result.returncode == 1
    assert result.stderr.strip().count("\n") == 0 and "share no period" in result.stderr
    assert list(tmp_path.iterdir()) == [preset]


def test_generate_is_reproducible_and_every_preset_validates(tmp_path: Path):
    first = run("generate", "--count", "12", "--seed", "7", "-o", str(tmp_path / "a"))
    again = run("generate", "--count", "12", "--seed", "7", "-o", str(tmp_path / "b"))
    other = run("generate", "--count", "3", "--seed", "8", "-o", str(tmp_path / "c"))
    assert first.returncode == again.returncode == other.returncode == 0, first.stderr
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == [f"scene_{i:04d}.json" for i in range(12)]
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
        scene = lighteditor.load_preset(tmp_path / "a" / name)  # valid: load validates
        assert 1 <= len(scene.point_lights) <= 8
        assert all(0.2 <= light.position[1] <= 3.0 for light in scene.point_lights)
    assert (tmp_path / "c" / "scene_0000.json").read_bytes() != (tmp_path / "a" / "scene_0000.json").read_bytes()
    validated = run("validate", *[str(tmp_path / "a" / n) for n in names])
    assert validated.returncode == 0
    bad = run("generate", "--count", "0", "-o", str(tmp_path / "d"))
    assert bad.returncode == 2 and "--count" in bad.stderr
    # a smaller set over a larger one left 9 of seed 7's scenes among seed 8's, without a word
    smaller = run("generate", "--count", "3", "--seed", "8", "-o", str(tmp_path / "a"))
    assert smaller.returncode == 0 and smaller.stderr.strip() == (
        f"lighteditor: note: {tmp_path / 'a' / 'scene_0003.json'} and 8 more are not from this run; remove them "
        f"before using {tmp_path / 'a'} as one data set")
    assert len(list((tmp_path / "a").iterdir())) == 12  # the user's files: named, never deleted


def test_generated_scenes_cover_their_stated_ranges():
    from lighteditor.scene.falloff import RANGE_TABLE
    from lighteditor.scene.generate import dataset_scene

    scenes = [dataset_scene(seed=1, index=i) for i in range(60)]
    counts = {len(s.point_lights) for s in scenes}
    assert min(counts) == 1 and max(counts) == 8
    lights = [light for scene in scenes for light in scene.point_lights]
    rows = {(li.attenuation.constant, li.attenuation.linear, li.attenuation.exp) for li in lights}
    assert rows <= {row[1:] for row in RANGE_TABLE[:7]} and len(rows) == 7
    assert dataset_scene(seed=1, index=5) == scenes[5]  # each scene depends on (seed, index) only
    assert all(scene.name == f"generated 1/{i}" for i, scene in enumerate(scenes))


@pytest.mark.gl
def test_the_output_bench_prints_every_row(tmp_path: Path):
    result = process("bench", "--output", "--smoke", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = {line.split("|")[1].strip(): line.split("|")[2].strip() for line in result.stdout.splitlines()
            if line.startswith("| ") and not line.startswith(("| loop", "| --jobs", "| process"))}
    assert len(rows) == 8  # 4 loops, 2 batches, 2 whole processes
    for label in ("plain: render, then encode and write (before)", "render and read back only (ceiling)", "1", "2",
                  "python loop of lighteditor.render + Pillow's default save", "`lighteditor render --frames 4`"):
        assert float(rows[label]) > 0
    assert list(tmp_path.iterdir()) == []  # its frames went to a temporary folder, now gone
