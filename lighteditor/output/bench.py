"""`lighteditor bench --output`: frames per second of PNG sequences, every figure measured in one run.

- plain loop: render a frame, encode it, write it, then the next (what `render --frames` did before)
- overlapped: the pipeline (draw and read back on the GL thread, encode and write on worker threads)
- render only: draw and read back, no encoding: the ceiling the pipeline can approach
- batch: the same presets with --jobs 1 and --jobs 2 (process start-up included)
- whole process: `lighteditor render --frames N` against a plain Python loop of lighteditor.render and Pillow's
  default PNG save, each a process of its own, start-up included, taking turns
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from lighteditor.gpu.context import renderer_name
from lighteditor.gpu.headless import headless
from lighteditor.gpu.options import RenderOptions
from lighteditor.output.batch import run_batch
from lighteditor.output.jobs import RenderSettings, frame_paths
from lighteditor.output.pipeline import PILLOW_PNG, PngSequence
from lighteditor.output.sequence import render_only, render_overlapped, render_plain
from lighteditor.output.timeline import Timeline
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset, presets_dir

SIZE = (1920, 1200)
FRAMES = 120
BATCH_PRESETS = ("tutorial20", "tutorial20-elevated", "torches", "studio")
BATCH_FRAMES = 12
PROCESS_FRAMES = 60
PROCESS_ROUNDS = 3
# The plain loop a user would write: lighteditor.render for each frame, then Pillow's default PNG save.
PLAIN_LOOP = """
import sys
from pathlib import Path
from PIL import Image
import lighteditor
scene = lighteditor.load_preset(sys.argv[1])
size, frames, out = (int(sys.argv[2]), int(sys.argv[3])), int(sys.argv[4]), Path(sys.argv[5])
for i in range(frames):
    Image.fromarray(lighteditor.render(scene, size, i / 60.0)).save(out / f"frame-{i:04d}.png")
"""


def run_output_bench(smoke: bool = False) -> int:
    size, frames, batch_frames = ((160, 100), 12, 4) if smoke else (SIZE, FRAMES, BATCH_FRAMES)
    print(sequence_table(size, frames))
    print()
    print(batch_table(size, batch_frames))
    print()
    print(process_table(size, PROCESS_FRAMES if not smoke else 4, rounds=1 if smoke else PROCESS_ROUNDS))
    return 0


def sequence_table(size: tuple[int, int], frames: int) -> str:
    scene = load_preset(default_preset())
    options = RenderOptions()
    timeline = Timeline(0.0, 1 / 60, frames, 60.0)
    with headless() as renderer, tempfile.TemporaryDirectory(prefix="lighteditor-bench-") as folder:
        paths = frame_paths(Path(folder) / "frame.png", frames)
        render_only(renderer, scene, size, Timeline(0.0, 1 / 60, 3, 60.0), options)  # compile, warm up
        plain = _fps(frames, lambda: render_plain(renderer, scene, size, timeline, options, paths))
        same = _fps(frames, lambda: render_overlapped(renderer, scene, size, timeline, options,
                                                      PngSequence(paths, PILLOW_PNG)))
        overlapped = _fps(frames, lambda: render_overlapped(renderer, scene, size, timeline, options,
                                                            PngSequence(paths)))
        ceiling = _fps(frames, lambda: render_only(renderer, scene, size, timeline, options))
        name = renderer_name(renderer.ctx)
    rows = [
        f"tutorial20 at {size[0]}x{size[1]}, {frames} frames to PNG ({name})",
        "",
        "| loop | frames/s | relative to the plain loop |",
        "|---|---:|---:|",
        f"| plain: render, then encode and write (before) | {plain:.1f} | 1.00x |",
        f"| overlapped, zlib's default matching (the plain loop's bytes) | {same:.1f} | {same / plain:.2f}x |",
        f"| overlapped, zlib's RLE strategy (what render writes) | {overlapped:.1f} | {overlapped / plain:.2f}x |",
        f"| render and read back only (ceiling) | {ceiling:.1f} | {ceiling / plain:.2f}x |",
    ]
    return "\n".join(rows)


def batch_table(size: tuple[int, int], frames: int) -> str:
    presets = [presets_dir() / f"{name}.json" for name in BATCH_PRESETS]
    settings = RenderSettings(size=size, frames=frames)
    seconds = {}
    with tempfile.TemporaryDirectory(prefix="lighteditor-bench-") as folder:
        pairs = [(preset, Path(folder) / f"{preset.stem}.png") for preset in presets]
        for jobs in (1, 2):
            start = time.perf_counter()
            report = run_batch(pairs, settings, jobs=jobs, progress=False)
            seconds[jobs] = time.perf_counter() - start
            if report.failures:
                raise RuntimeError(report.failures[0])
    total = len(presets) * frames
    rows = [
        f"batch: {len(presets)} presets x {frames} frames at {size[0]}x{size[1]} to PNG "
        "(--jobs 2 includes starting its processes)",
        "",
        "| --jobs | seconds | frames/s | speed-up |",
        "|---:|---:|---:|---:|",
        *(f"| {jobs} | {seconds[jobs]:.3g} | {total / seconds[jobs]:.1f} | {seconds[1] / seconds[jobs]:.2f}x |"
          for jobs in (1, 2)),
    ]
    return "\n".join(rows)


def process_table(size: tuple[int, int], frames: int, rounds: int) -> str:
    """Whole processes, taking turns (the median of rounds): the command against the plain loop."""
    preset = str(default_preset())
    seconds: dict[str, list[float]] = {"render": [], "plain": []}
    with tempfile.TemporaryDirectory(prefix="lighteditor-bench-") as folder:
        commands = {
            "render": [sys.executable, "-m", "lighteditor.cli.commands", "render", preset, "-o", f"{folder}/s.png",
                       "--size", f"{size[0]}x{size[1]}", "--frames", str(frames)],
            "plain": [sys.executable, "-c", PLAIN_LOOP, preset, str(size[0]), str(size[1]), str(frames), folder],
        }
        for _ in range(rounds):
            for name, command in commands.items():
                start = time.perf_counter()
                subprocess.run(command, check=True, capture_output=True, timeout=1800)
                seconds[name].append(time.perf_counter() - start)
    render_s, plain_s = (sorted(seconds[n])[len(seconds[n]) // 2] for n in ("render", "plain"))
    return "\n".join([
        f"whole processes: tutorial20, {frames} frames at {size[0]}x{size[1]} to PNG, start-up included "
        f"(median of {rounds}, taking turns)",
        "",
        "| process | seconds | frames/s | relative to the plain loop |",
        "|---|---:|---:|---:|",
        f"| python loop of lighteditor.render + Pillow's default save | {plain_s:.2f} | {frames / plain_s:.1f} "
        "| 1.00x |",
        f"| `lighteditor render --frames {frames}` | {render_s:.2f} | {frames / render_s:.1f} | "
        f"{plain_s / render_s:.2f}x |",
    ])


def _fps(frames: int, run: Callable[[], None]) -> float:
    start = time.perf_counter()
    run()
    return frames / (time.perf_counter() - start)
