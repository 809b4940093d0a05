"""SIGTERM (kill, systemd, a CI timeout) stops a render the way Ctrl+C does: no temporaries, only whole files."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from PIL import Image
from signal_children import lighteditor_command

from lighteditor.util.resources import default_preset, presets_dir

TUTORIAL = default_preset()


def terminate(args: list[str], ready: Callable[[], bool], group: bool) -> subprocess.CompletedProcess:
    """Run lighteditor, wait until `ready()`, send SIGTERM (to its process group if `group`), wait for it."""
    return interrupt_with(signal.SIGTERM, args, ready, group)


def interrupt_with(signum: int, args: list[str], ready: Callable[[], bool],
                   group: bool = False) -> subprocess.CompletedProcess:
    process = subprocess.Popen(lighteditor_command(*args), start_new_session=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not ready() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    if group:
        os.killpg(process.pid, signum)
    else:
        process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    return subprocess.CompletedProcess(args, process.returncode, "", stderr)


def group_alive(group: int) -> bool:
    """Whether a process of the group still runs (a zombie does not: an init that reaps slowly is not our bug)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()  # after "pid (name)": state, ppid, pgrp, ...
        except (OSError, IndexError):
            continue  # gone meanwhile
        if int(fields[2]) == group and fields[0] != "Z":
            return True
    return False


def assert_only_complete_pngs(folder: Path, size: tuple[int, int]) -> list[Path]:
    assert [p.name for p in folder.iterdir() if p.name.endswith(".tmp")] == []
    frames = sorted(folder.glob("*.png"))
    for path in frames:
        with Image.open(path) as image:
            image.load()  # a truncated PNG raises here
            assert image.size == size
    return frames


@pytest.mark.gl
@pytest.mark.slow
def test_sigterm_leaves_only_complete_frames_and_no_temporaries(tmp_path: Path):
    result = terminate(["render", str(TUTORIAL), "-o", str(tmp_path / "chase.png"), "--frames", "2000",
                        "--size", "640x400"], lambda: len(list(tmp_path.glob("chase_*.png"))) >= 5, group=False)
    assert result.returncode == 143, result.stderr
    assert result.stderr.strip().splitlines()[-1] == "lighteditor: terminated"
    frames = assert_only_complete_pngs(tmp_path, (640, 400))
    assert 5 <= len(frames) < 2000
    assert [p.name for p in frames] == [f"chase_{i:04d}.png" for i in range(len(frames))]


@pytest.mark.gl
@pytest.mark.slow
def test_sigterm_to_every_job_leaves_only_complete_frames(tmp_path: Path):
    presets = [str(TUTORIAL), str(presets_dir() / "tutorial20-elevated.json")]
    result = terminate(["render", *presets, "--out-dir", str(tmp_path), "--frames", "400", "--size", "320x200",
                        "--jobs", "2"], lambda: len(list(tmp_path.glob("*.png"))) >= 10, group=True)
    assert result.returncode == 143, result.stderr
    assert "Traceback" not in result.stderr
    assert 10 <= len(assert_only_complete_pngs(tmp_path, (320, 200))) < 800


@pytest.mark.gl
@pytest.mark.slow
def test_sigterm_during_a_video_leaves_no_file(tmp_path: Path):
    pytest.importorskip("av", reason="the video extra (scripts/setup test installs it)")
    started = time.monotonic()

    def well_into_the_clip() -> bool:
        return bool(list(tmp_path.glob(".long.mp4.*.tmp"))) and time.monotonic() - started > 1.0

    result = terminate(["render", str(TUTORIAL), "-o", str(tmp_path / "long.mp4"), "--size", "320x200",
                        "--frames", "5000"], well_into_the_clip, group=False)
    assert result.returncode == 143, result.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.gl
@pytest.mark.slow
def test_sighup_stops_a_render_as_sigterm_does(tmp_path: Path):
    # what a closed terminal or a dropped ssh session sends: it killed the render mid-file before
    result = interrupt_with(signal.SIGHUP, ["render", str(TUTORIAL), "-o", str(tmp_path / "chase.png"), "--frames",
                                            "2000", "--size", "640x400"],
                            lambda: len(list(tmp_path.glob("chase_*.png"))) >= 5)
    assert result.returncode == 129, result.stderr
    assert result.stderr.strip().splitlines()[-1] == "lighteditor: terminated"
    assert 5 <= len(assert_only_complete_pngs(tmp_path, (640, 400))) < 2000


@pytest.mark.gl
@pytest.mark.slow
def test_jobs_workers_stop_when_their_parent_is_killed(tmp_path: Path):
    # SIGKILL (or the OOM killer) gives the parent no chance to tell its workers: they waited for work forever
    command = lighteditor_command("render", str(TUTORIAL), str(presets_dir() / "tutorial20-elevated.json"),
                                  "--out-dir", str(tmp_path), "--frames", "400", "--size", "320x200", "--jobs", "2",
                                  "--method", "forward")
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while len(list(tmp_path.glob("*.png"))) < 10 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    process.kill()
    process.wait()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and group_alive(process.pid):  # the group lives while any worker does
        time.sleep(0.1)
    orphaned = group_alive(process.pid)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)  # never leave them behind, even when the test fails
    assert not orphaned, "the workers outlived their parent by a minute"
    assert 10 <= len(assert_only_complete_pngs(tmp_path, (320, 200))) < 800


@pytest.mark.gl
def test_a_render_started_ignoring_sighup_goes_on_after_one(tmp_path: Path):
    # nohup's promise: the handlers must not replace a SIGHUP the process was started ignoring
    command = lighteditor_command("render", str(TUTORIAL), "-o", str(tmp_path / "chase.png"), "--frames", "60",
                                  "--size", "160x100", ignoring=("SIGHUP",))
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True)
    deadline = time.monotonic() + 120
    while len(list(tmp_path.glob("chase_*.png"))) < 3 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)
    process.send_signal(signal.SIGHUP)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 0, stderr
    assert len(assert_only_complete_pngs(tmp_path, (160, 100))) == 60
