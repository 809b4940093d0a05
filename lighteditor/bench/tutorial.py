"""The first benchmark: the tutorial preset at 1920 x 1200, GPU forward against the numpy reference."""

from __future__ import annotations

from lighteditor.bench.timing import time_frames
from lighteditor.gpu.context import renderer_name
from lighteditor.gpu.headless import headless_renderer
from lighteditor.maths.reference import render_reference
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset

SIZE = (1920, 1200)


def tutorial_table(frames: int = 20) -> str:
    renderer = headless_renderer()
    scene = load_preset(default_preset())
    target = renderer.offscreen_target(SIZE, linear=False)
    lights = LightTable.from_scene(scene)  # flattened once, as the editor does: the frame is the GPU's work
    frame = [0]

    def gpu_frame() -> None:
        frame[0] += 1
        renderer.draw(scene, target, time=frame[0] / 60.0, lights=lights)

    gpu = time_frames(gpu_frame, renderer.ctx.finish, warmup=3, repetitions=frames)
    cpu = time_frames(lambda: render_reference(scene, SIZE, time=1.0), lambda: None, warmup=0, repetitions=3)
    rows = [
        "| path | ms per frame (median) | CPU-side ms | frames timed | relative |",
        "|---|---:|---:|---:|---:|",
        f"| GPU forward ({renderer_name(renderer.ctx)}) | {gpu.median_ms:.1f} | {gpu.cpu_ms:.2f} "
        f"| {gpu.repetitions} | 1.0 |",
        f"| numpy float64 reference | {cpu.median_ms:.1f} | {cpu.median_ms:.1f} | {cpu.repetitions} "
        f"| {cpu.median_ms / gpu.median_ms:.1f}x slower |",
    ]
    return f"tutorial20 at {SIZE[0]}x{SIZE[1]}\n\n" + "\n".join(rows)
