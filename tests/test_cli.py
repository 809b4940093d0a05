"""The command line: most tests call main([...]) in this process (tests/cli_run.py); the end-to-end ones start
`python -m lighteditor` as a user does, where the real process matters (its exit status and stderr, GL that
cannot load, no display)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_run import Ran, run_main
from PIL import Image

from lighteditor.util.resources import default_preset

TUTORIAL = default_preset()
ZERO_CONSTANT = ("must be > 0, got 0: the attenuation constant + linear*d + exp*d^2 would reach 0 at the light (a "
                 "division by zero)")


run = run_main


def process(*args: str, env: dict[str, str] | None = None, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """`python -m lighteditor ARGS`, end to end."""
    return subprocess.run([sys.executable, "-m", "lighteditor", *args], capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, cwd=cwd, timeout=300)


def read_png(path: Path) -> np.ndarray:
    with Image.open(path) as image:
        return np.asarray(image).copy()


def assert_one_line_error(result: subprocess.CompletedProcess | Ran, *words: str) -> None:
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert lines[0].startswith("lighteditor: ")
    for word in words:
        assert word in lines[0]


@pytest.mark.gl
def test_render_writes_the_same_pixels_as_the_api(tmp_path: Path):
    import lighteditor

    out = tmp_path / "tutorial.png"
    result = process("render", str(TUTORIAL), "-o", str(out), "--size", "320x200", "--time", "2.5")
    assert result.returncode == 0, result.stderr
    pixels = read_png(out)
    assert pixels.shape == (200, 320, 3)
    expected = lighteditor.render(lighteditor.load_preset(TUTORIAL), (320, 200), time=2.5)
    assert np.array_equal(pixels, expected)


@pytest.mark.gl
def test_render_default_size_is_the_tutorial_window(tmp_path: Path):
    out = tmp_path / "full.png"
    assert run("render", str(TUTORIAL), "-o", str(out)).returncode == 0
    with Image.open(out) as image:
        assert image.size == (1920, 1200)


@pytest.mark.gl
def test_frames_write_a_numbered_animation(tmp_path: Path):
    import lighteditor

    out = tmp_path / "chase.png"
    result = run("render", str(TUTORIAL), "-o", str(out), "--size", "64x40", "--frames", "3", "--fps", "2")
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["chase_0000.png", "chase_0001.png", "chase_0002.png"]
    scene = lighteditor.load_preset(TUTORIAL)
    for i, name in enumerate(names):  # frame i is at time i / fps
        assert np.array_equal(read_png(tmp_path / name),
                              lighteditor.render(scene, (64, 40), time=i / 2))
    assert "3/3" in result.stderr  # the progress bar
    patterned = run("render", str(TUTORIAL), "-o", str(tmp_path / "f%03d.png"), "--size", "8x8", "--frames", "2")
    assert patterned.returncode == 0
    assert (tmp_path / "f000.png").is_file() and (tmp_path / "f001.png").is_file()
    # a % that is no field: literal in a still's name (a name, not an error), %% in a sequence's
    assert run("render", str(TUTORIAL), "-o", str(tmp_path / "50%.png"), "--size", "8x8").returncode == 0
    assert run("render", str(TUTORIAL), "-o", str(tmp_path / "g%%_%d.png"), "--size", "8x8", "--frames", "1"
               ).returncode == 0
    assert (tmp_path / "50%.png").is_file() and (tmp_path / "g%_0.png").is_file()
    assert "(%% for a literal %)" in run("render", str(TUTORIAL), "-o", str(tmp_path / "50%.png"), "--size", "8x8",
                                         "--frames", "2").stderr


# Python's % took these (a %c wrote a null byte, %.0s the same file for every frame, %5.2f "e 0.00.png"):
# a sequence's name takes one %d or %0Nd field and %% only, refused before anything renders
NOT_FRAME_FIELDS = ["e%c.png", "same%.0s.png", "pct%s.png", "pct%x.png", "e%5.2f.png", "e%-4d.png", "e% d.png",
                    "e%4d.png", "two%d_%d.png", "50%.png", "end%"]


@pytest.mark.parametrize("name", NOT_FRAME_FIELDS)
def test_a_sequence_name_takes_only_a_frame_number_field_and_double_percents(name, tmp_path: Path):
    name = name if name.endswith(".png") else name + ".png"
    result = run("render", str(TUTORIAL), "-o", name, "--frames", "3", "--size", "32x20", cwd=tmp_path)
    assert_one_line_error(result, f"--output {name!r}", "%d or %0Nd such as %04d", "(%% for a literal %)")
    assert list(tmp_path.iterdir()) == []  # refused before anything rendered


@pytest.mark.gl
def test_double_percent_is_one_percent_in_every_output_name(tmp_path: Path):
    # a sequence with no field: %% is one %, and the _NNNN suffix is added (no "%d-style field" to refuse)
    sequence = run("render", str(TUTORIAL), "-o", "r%%.png", "--frames", "2", "--size", "32x20", cwd=tmp_path)
    assert sequence.returncode == 0, sequence.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r%_0000.png", "r%_0001.png"]
    # a still: %% is one % too (never a file named "pct%%.png"); a lone % that is no field stays literal
    for name, written in (("pct%%.png", "pct%.png"), ("50%.png", "50%.png"), ("n%%d.png", "n%d.png")):
        still = run("render", str(TUTORIAL), "-o", name, "--size", "32x20", cwd=tmp_path)
        assert still.returncode == 0, still.stderr
        assert read_png(tmp_path / written).shape == (20, 32, 3)
    assert not (tmp_path / "pct%%.png").exists() and not (tmp_path / "n%%d.png").exists()
    # a video is one file as a still is
    video = run("render", str(TUTORIAL), "-o", "v%%.gif", "--frames", "2", "--size", "32x20", cwd=tmp_path)
    assert video.returncode == 0, video.stderr
    assert (tmp_path / "v%.gif").is_file() and not (tmp_path / "v%%.gif").exists()


def test_validate_reports_each_file(tmp_path: Path):
    bad = tmp_path / "bad.json"
    doc = json.loads(TUTORIAL.read_text())
    doc["point_lights"][1]["attenuation"] = {"constant": 0, "linear": 0, "exp": 0}
    bad.write_text(json.dumps(doc))
    ok = run("validate", str(TUTORIAL))
    assert ok.returncode == 0 and "ok" in ok.stdout
    result = run("validate", str(TUTORIAL), str(bad))
    assert result.returncode == 1
    assert result.stderr.strip() == f"{bad}: point_lights[1].attenuation.constant: {ZERO_CONSTANT}"
    # folders and globs, as render takes them (not "cannot read: it is a folder")
    folder = run("validate", str(TUTORIAL.parent), str(tmp_path / "*.json"), str(tmp_path / "none*.json"))
    assert folder.returncode == 1
    assert f"{TUTORIAL}: ok" in folder.stdout.splitlines()
    assert folder.stderr.strip().splitlines() == [f"{tmp_path / 'none*.json'}: no file matches",
                                                  f"{bad}: point_lights[1].attenuation.constant: {ZERO_CONSTANT}"]


BAD_RENDER_ARGS = [
    (["render", "missing.json", "-o", "OUT"], ["missing.json", "cannot read"]),
    (["render", "BAD", "-o", "OUT"], ["camera.fov_y", "must be < 180"]),
    (["render", "TUTORIAL", "-o", "OUT", "--size", "big"], ["--size", "1920x1200"]),
    (["render", "TUTORIAL", "-o", "OUT", "--size", "0x10"], ["--size"]),
    (["render", "TUTORIAL", "-o", "OUT", "--time", "nan"], ["--time", "finite"]),
    (["render", "TUTORIAL", "-o", "OUT", "--frames", "0"], ["--frames", "at least 1"]),
    (["render", "TUTORIAL", "-o", "OUT", "--frames", "2", "--fps", "0"], ["--fps", "> 0"]),
    # refused before Fraction(1, 0) (the container's rate) or numpy's SeedSequence (a negative seed) raise a traceback
    (["render", "TUTORIAL", "-o", "clip.mp4", "--frames", "2", "--fps", "1e-9"], ["--fps must be 0.01 to 1000"]),
    (["generate", "--count", "2", "--seed", "-5", "-o", "data"], ["--seed", "at least 0"]),
    (["generate", "--count", "2", "-o", "OUT"], ["is a file, not a folder"]),  # not Python's "File exists"
    (["render", "TUTORIAL", "-o", "OUT", "--method", "magic"], ["--method", "method must be one of"]),
    (["render", "TUTORIAL", "-o", "OUT", "--method", "culled:eps=2"], ["eps must be a number in 0..1"]),
    (["render", "TUTORIAL", "-o", "nowhere/x.png"], ["does not exist"]),
    (["render", "TUTORIAL", "-o", "OUT.jpg"], ["must be a .png"]),
    (["render", "TUTORIAL"], ["-o/--output"]),
    # a frame-number field in one file's name was written literally ("x_%04d.mp4")
    (["render", "TUTORIAL", "-o", "x_%04d.mp4", "--frames", "2"], [".mp4 output is one file", "drop the field"]),
    (["render", "TUTORIAL", "-o", "x_%04d.png"], ["a still", "drop the field"]),
    (["frobnicate"], ["invalid choice"]),
    (["bench", "--oracle", ""], ["--oracle", "one or more bench scenes"]),  # not the whole 15-minute bench
    (["bench", "--oracle", "tutorial20", "--out", "OUT"], ["writes no files", "leave out --out"]),
]


@pytest.mark.parametrize(("args", "words"), BAD_RENDER_ARGS, ids=[" ".join(a)[:50] for a, _ in BAD_RENDER_ARGS])
def test_bad_input_is_one_line_and_leaves_the_output_untouched(args, words, tmp_path: Path):
    bad = tmp_path / "bad.json"
    doc = json.loads(TUTORIAL.read_text())
    doc["camera"]["fov_y"] = 200
    bad.write_text(json.dumps(doc))
    out = tmp_path / "out.png"
    out.write_bytes(b"previous image")
    mapping = {"BAD": str(bad), "TUTORIAL": str(TUTORIAL), "OUT": str(out), "OUT.jpg": str(tmp_path / "o.jpg")}
    result = run(*[mapping.get(a, a) for a in args], cwd=tmp_path)
    assert_one_line_error(result, *words)
    assert out.read_bytes() == b"previous image"


def test_no_opengl_says_how_to_get_it(tmp_path: Path):
    out = tmp_path / "out.png"
    out.write_bytes(b"previous image")
    # glvnd finds no EGL vendor library: what a machine without Mesa's EGL looks like.
    result = process("render", str(TUTORIAL), "-o", str(out),
                     env={"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent.json"})
    assert_one_line_error(result, "OpenGL", "libegl-mesa0")
    assert out.read_bytes() == b"previous image"


def test_no_command_prints_help():
    result = process()
    assert result.returncode == 2
    assert "render" in result.stderr and "validate" in result.stderr


@pytest.mark.gl
def test_edit_without_a_display_says_so_and_renders_instead(tmp_path: Path):
    env = {key: value for key, value in os.environ.items() if key not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "lighteditor", "edit"], capture_output=True, text=True,
                            env=env, cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "no display" in result.stderr and "headlessly" in result.stderr
    with Image.open(tmp_path / "out" / "tutorial20.png") as image:
        assert image.size == (1920, 1200)


def test_edit_of_a_broken_preset_names_the_file(tmp_path: Path):
    # the file is named: "preset: not valid JSON: Invalid control character ..." alone would not say which
    broken = tmp_path / "broken.json"
    broken.write_text('{"a\n')
    env = {key: value for key, value in os.environ.items() if key not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "lighteditor", "edit", str(broken)], capture_output=True,
                            text=True, env=env, cwd=tmp_path, timeout=300)
    assert_one_line_error(result, f"{broken}: preset: not valid JSON: Invalid control character at line 1 column 4")
    missing = subprocess.run([sys.executable, "-m", "lighteditor", "edit", str(tmp_path / "nope.json")],
                             capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert_one_line_error(missing, f"lighteditor: {tmp_path / 'nope.json'}: cannot read")  # named once
    assert missing.stderr.count("nope.json") == 1


@pytest.mark.parametrize(("target", "extra", "words"), [
    ("preset", [], ["--screenshot", "needs the .png suffix"]),  # not PNG data over the open preset
    ("shot.jpg", [], ["--screenshot", "needs the .png suffix"]),  # not PNG data under a .jpg name
    ("texture", [], ["--screenshot", "the preset's ground texture"]),
    (None, ["--frames", "3"], ["--frames", "give --screenshot OUT.png too"]),  # not the editor with --frames ignored
])
def test_edit_refuses_a_screenshot_that_would_replace_a_file_it_needs(tmp_path: Path, target, extra, words):
    preset, texture = tmp_path / "p.json", tmp_path / "g.png"
    document = json.loads(TUTORIAL.read_text())
    document["ground"]["texture"] = "g.png"
    preset.write_text(json.dumps(document))
    texture.write_bytes(Path(__file__).parent.parent.joinpath("docs", "editor.png").read_bytes())
    kept = {path: path.read_bytes() for path in (preset, texture)}
    named = {"preset": preset, "texture": texture, None: None}.get(target, tmp_path / str(target))
    shot = ["--screenshot", str(named)] if named is not None else []
    result = run("edit", str(preset), *shot, *extra)  # refused before any window: the display does not matter
    assert_one_line_error(result, *words)
    assert result.returncode == 2 and {path: path.read_bytes() for path in kept} == kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.png", "p.json"]


def test_edit_screenshot_without_a_display_is_one_line_error(tmp_path: Path):
    env = {key: value for key, value in os.environ.items() if key not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "lighteditor", "edit", "--screenshot", str(tmp_path / "s.png")],
                            capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert_one_line_error(result, "needs a display")
    assert not (tmp_path / "s.png").exists()
