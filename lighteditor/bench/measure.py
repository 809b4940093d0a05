"""How `lighteditor bench` measures: each case's wall-clock and CPU time and its accuracy against the float64
reference, and each light storage's upload cost. The records it fills are what the report reads."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator

import numpy as np

from lighteditor.bench.plan import UPLOADS, BenchPlan, bench_scenes, spread_field
from lighteditor.bench.records import Results, Row, UploadRow
from lighteditor.bench.timing import time_frames
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.accuracy import compare, interior
from lighteditor.maths.reference import render_reference, to_8bit
from lighteditor.scene.generate import light_field
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene


def measure_plan(plan: BenchPlan, flip: Callable) -> Results:
    from tqdm import tqdm

    from lighteditor.gpu.context import renderer_name
    from lighteditor.gpu.headless import headless_renderer

    started = time.perf_counter()
    renderer = headless_renderer()
    results = Results(plan, renderer_name(renderer.ctx))
    scenes = bench_scenes(plan)
    scaling = [(f"spread-{n}", spread_field(n)) for n in plan.scaling_counts]
    cases = [(m, name, scene, True) for name, scene in scenes for m in plan.methods]
    cases += [(m, name, scene, False) for name, scene in scaling for m in plan.scaling_methods]
    from lighteditor.bench.oracle import measure_oracle, oracle_scenes

    steps = len(cases) + len(UPLOADS) * len(plan.upload_counts) + len(oracle_scenes(plan))
    with tqdm(total=steps, desc="bench", unit="case", file=sys.stderr, dynamic_ncols=True) as bar:
        references: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for method, name, scene, accurate in cases:
            bar.set_postfix_str(f"{method} on {name}")
            lights = LightTable.from_scene(scene)
            row = time_case(renderer, plan, method, name, scene, lights)
            if accurate:
                if name not in references:
                    references[name] = render_reference(scene, plan.accuracy_size)
                accuracy_case(renderer, plan, row, scene, lights, references[name], flip)
            results.rows.append(row)
            bar.update()
        for row in measure_uploads(renderer, plan, bar):
            results.uploads.append(row)
        measure_oracle(renderer, plan, flip, results, bar, time_case, accuracy_case)
    results.seconds = time.perf_counter() - started
    return results


def time_case(renderer, plan: BenchPlan, method: str, name: str, scene: Scene,  # noqa: ANN001
              lights: LightTable) -> Row:
    options = RenderOptions.parse(method)
    target = renderer.offscreen_target(plan.timing_size, linear=False)
    frame = [0]

    def submit() -> None:
        frame[0] += 1
        renderer.draw(scene, target, frame[0] / 60.0, options, lights)

    timing = time_frames(submit, renderer.ctx.finish, plan.warmup, plan.repetitions)
    width, height = plan.timing_size
    return Row(options.label(), name, len(lights), f"{width}x{height}", timing.median_ms, timing.cpu_ms,
               timing.repetitions)


def accuracy_case(renderer, plan: BenchPlan, row: Row, scene: Scene, lights: LightTable,  # noqa: ANN001
                  reference: tuple[np.ndarray, np.ndarray], flip: Callable) -> None:
    options = RenderOptions.parse(row.method)
    image = renderer.render(scene, plan.accuracy_size, 0.0, options, lights=lights)
    linear = renderer.render(scene, plan.accuracy_size, 0.0, options, linear=True, lights=lights)
    ref, mask = reference
    result = compare(image, ref, mask, linear)
    row.accuracy_size = "{}x{}".format(*plan.accuracy_size)
    row.rmse_steps = result.rmse_steps
    row.max_steps = result.max_steps
    row.within_one = result.within_one_step
    row.non_finite = result.non_finite
    row.mean_flip = mean_flip(flip, image, ref, mask)


def mean_flip(flip: Callable, image: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> float:
    """LDR FLIP of the 8-bit images (as displayed: the tutorial writes without gamma), mean over the ground."""
    ref = to_8bit(reference).astype(np.float32) / 255.0
    test = image.astype(np.float32) / 255.0
    error_map, _, _ = flip(ref, test, "LDR", applyMagma=False)
    error_map = np.asarray(error_map).reshape(mask.shape)
    inside = interior(mask)
    return float(error_map[inside].mean()) if inside.any() else 0.0


def measure_uploads(renderer, plan: BenchPlan, bar) -> Iterator[UploadRow]:  # noqa: ANN001
    """CPU time of storage.upload() per frame: method 1, method 2, the uniform block, the texture."""
    from lighteditor.gpu.programs import ShaderError

    forward = renderer.method("forward")
    for storage_name in UPLOADS:
        storage = forward.storage_named(storage_name)
        for requested in plan.upload_counts:
            bar.set_postfix_str(f"upload={storage_name} with {requested} lights")
            count, note = requested, ""
            while True:
                try:
                    program = forward.program(storage, count)
                    break
                except ShaderError as error:
                    reason = error.message.splitlines()[0]
                    note = f"{requested} lights do not compile ({reason}); measured at {count // 2}"
                    count //= 2
            lights = LightTable.from_scene(light_field(count))
            positions = lights.positions_at(0.0)

            def upload(table: LightTable = lights, base: np.ndarray = positions, program: object = program,
                       storage: object = storage, frame: list[int] = [0]) -> None:  # noqa: B006 - a counter
                frame[0] += 1  # the lights move every frame, as they would in the editor
                storage.upload(program, table, base + 0.001 * frame[0])  # type: ignore[attr-defined]

            timing = time_frames(upload, lambda: None, warmup=2, repetitions=plan.upload_repetitions)
            yield UploadRow(storage_name, count, requested, 1000.0 * timing.cpu_ms, timing.repetitions, note)
            bar.update()
