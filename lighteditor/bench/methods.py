"""`lighteditor bench`: every method and setting, speed against accuracy, on scenes made for it.

Per case: the median wall-clock ms per frame at TIMING_SIZE (ctx.finish() after each frame, after warm-up),
the CPU-side ms (until the draw call returned), and the accuracy of one frame at ACCURACY_SIZE against the
float64 reference: RMSE and worst error in 8-bit steps, the fraction within one step, mean FLIP over the
ground, and the count of non-finite float pixels. Also the CPU cost of each light upload per frame.

Writes results.csv, results.md and speed_vs_accuracy.png into the output folder. All figures come from one
run on one machine: compare them as ratios (timings on shared machines drift by 20% run to run).
"""

from __future__ import annotations

import csv
import io
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from lighteditor.accuracy import compare, interior
from lighteditor.atomic import write_atomically
from lighteditor.bench.timing import time_frames
from lighteditor.falloff import CULL_THRESHOLD
from lighteditor.generate import light_field
from lighteditor.light_table import LightTable
from lighteditor.presets import load_preset
from lighteditor.reference import render_reference, to_8bit
from lighteditor.resources import presets_dir
from lighteditor.scene import Scene

INSTALL_HINT = "the bench needs matplotlib and flip-evaluator: pip install 'lighteditor[bench]'"
UPLOADS = ("uniforms", "arrays", "block", "texture")


class BenchDependencyError(RuntimeError):
    """matplotlib or flip-evaluator is missing; the message says how to install them."""


@dataclass(frozen=True, slots=True)
class BenchPlan:
    name: str
    methods: tuple[str, ...]
    counts: tuple[int, ...] = (2, 16, 128, 1024)  # light_field scenes
    grid64: bool = True  # the 64-light preset
    # More light counts, timed only, at the density of field-1024 (the ground grows with the count): the
    # lights reaching a pixel stay as many, so culled's time should stay nearly flat while forward's grows.
    scaling_counts: tuple[int, ...] = ()
    scaling_methods: tuple[str, ...] = ("culled",)
    timing_size: tuple[int, int] = (1280, 720)
    accuracy_size: tuple[int, int] = (320, 180)
    warmup: int = 2
    repetitions: int = 5
    upload_counts: tuple[int, ...] = (2, 64, 1024)
    upload_repetitions: int = 30


FULL = BenchPlan(
    "full",
    methods=("forward", "forward:upload=uniforms", "forward:upload=arrays", "forward:upload=texture",
             "vertex", "vertex:cells=8", "vertex:cells=64", "vertex:cells=256",
             "culled", "culled:tile=8", "culled:tile=32", "culled:eps=0.01", "culled:eps=0.05",
             "deferred", "deferred:position=depth", "deferred:normals=f16,position=f16",
             "deferred:normals=u8,position=depth", "deferred:normals=u8,position=f16"),
    scaling_counts=(4096, 10000),
)
QUICK = BenchPlan(
    "quick",
    methods=("forward", "vertex:cells=16", "culled", "culled:eps=0.02", "deferred",
             "deferred:normals=u8,position=f16"),
    warmup=1,
    upload_repetitions=10,
)
SMOKE = BenchPlan(  # `lighteditor bench --smoke`, for the tests: a few seconds
    "smoke",
    methods=("forward", "vertex:cells=4", "culled", "deferred:normals=u8,position=depth"),
    counts=(2, 16),
    grid64=False,
    scaling_counts=(64,),
    timing_size=(96, 54),
    accuracy_size=(64, 36),
    warmup=1,
    repetitions=1,
    upload_counts=(2, 64),
    upload_repetitions=2,
)
PLANS = {plan.name: plan for plan in (FULL, QUICK, SMOKE)}


@dataclass(slots=True)
class Row:
    method: str
    scene: str
    lights: int
    size: str
    median_ms: float
    cpu_ms: float
    reps: int
    accuracy_size: str = ""
    rmse_steps: float | None = None
    max_steps: int | None = None
    within_one: float | None = None
    mean_flip: float | None = None
    non_finite: int | None = None


@dataclass(slots=True)
class UploadRow:
    storage: str
    lights: int  # what was measured (the requested count, unless that did not compile)
    requested: int
    median_us: float
    reps: int
    note: str = ""


@dataclass(slots=True)
class Results:
    plan: BenchPlan
    renderer: str
    rows: list[Row] = field(default_factory=list)
    uploads: list[UploadRow] = field(default_factory=list)
    seconds: float = 0.0


def bench_scenes(plan: BenchPlan) -> list[tuple[str, Scene]]:
    scenes = [(f"field-{n}", light_field(n)) for n in plan.counts]
    if plan.grid64:
        scenes.append(("grid64", load_preset(presets_dir() / "grid64.json")))
    return scenes


SPREAD_DENSITY = 1024 / (40.0 * 40.0)  # lights per square unit of light_field(1024)


def spread_field(count: int) -> Scene:
    """light_field(count) on a ground grown to keep field-1024's density (and its camera scaled with it)."""
    side = math.sqrt(count / SPREAD_DENSITY)
    return light_field(count, size=(side, side))


def run_methods(quick: bool, out: Path, plan: BenchPlan | None = None) -> int:
    """The command: run the plan, write the three files, print the targets and the upload table."""
    flip = _require_dependencies()
    plan = plan or (QUICK if quick else FULL)
    out.mkdir(parents=True, exist_ok=True)
    results = measure_plan(plan, flip)
    write_results(results, out)
    print(summary_text(results))
    print(f"\nwrote {out / 'results.csv'}, {out / 'results.md'} and {out / 'speed_vs_accuracy.png'} "
          f"in {results.seconds:.0f} s")
    return 0


def _require_dependencies() -> Callable:
    try:
        import flip_evaluator
        import matplotlib  # noqa: F401
    except ImportError as error:
        raise BenchDependencyError(f"{INSTALL_HINT} ({error})") from None
    return flip_evaluator.evaluate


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
    steps = len(cases) + len(UPLOADS) * len(plan.upload_counts)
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
    results.seconds = time.perf_counter() - started
    return results


def time_case(renderer, plan: BenchPlan, method: str, name: str, scene: Scene,  # noqa: ANN001
              lights: LightTable) -> Row:
    from lighteditor.gpu.options import RenderOptions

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
    from lighteditor.gpu.options import RenderOptions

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


# ------------------------------------------------------------------------------------------ reports

CSV_COLUMNS = ("method", "lights", "scene", "size", "median_ms", "cpu_ms", "reps", "accuracy_size",
               "rmse_steps", "max_steps", "within_one", "mean_flip", "non_finite")


def write_results(results: Results, out: Path) -> None:
    from lighteditor.bench.chart import speed_vs_accuracy_png

    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in results.rows:
        writer.writerow({k: _csv_value(v) for k, v in asdict(row).items()})
    write_atomically(out / "results.csv", buffer.getvalue().encode())
    write_atomically(out / "results.md", markdown(results).encode())
    write_atomically(out / "speed_vs_accuracy.png", speed_vs_accuracy_png(results))


def _csv_value(value: object) -> object:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return value


def _fmt(value: float | int | None, digits: int = 2) -> str:
    if value is None:
        return "-"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}f}"


def markdown(results: Results) -> str:
    plan = results.plan
    lines = [
        f"# lighteditor bench ({plan.name})",
        "",
        f"- GL: {results.renderer}",
        f"- machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC",
        f"- timing at {plan.timing_size[0]}x{plan.timing_size[1]}: median of {plan.repetitions} frames after "
        f"{plan.warmup} warm-up, ctx.finish() and a wall clock; CPU ms = until the draw call returned",
        f"- accuracy at {plan.accuracy_size[0]}x{plan.accuracy_size[1]} against the float64 reference, over the "
        "ground's interior; errors in 8-bit steps; FLIP = mean LDR FLIP over the ground",
        f"- run time {results.seconds:.0f} s",
        "",
        "## Targets",
        "",
        *targets_table(results),
        "",
        "## Every case",
        "",
        "| method | scene | lights | ms/frame | CPU ms | reps | RMSE | max | within 1 | FLIP | non-finite |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results.rows:
        lines.append(f"| {r.method} | {r.scene} | {r.lights} | {r.median_ms:.1f} | {r.cpu_ms:.2f} | {r.reps} "
                     f"| {_fmt(r.rmse_steps, 3)} | {_fmt(r.max_steps)} | {_fmt(r.within_one, 4)} "
                     f"| {_fmt(r.mean_flip, 4)} | {_fmt(r.non_finite)} |")
    lines += ["", "## Light upload, CPU per frame", "", *upload_table(results), ""]
    return "\n".join(lines)


def upload_table(results: Results) -> list[str]:
    counts = sorted({u.requested for u in results.uploads})
    lines = ["| upload | " + " | ".join(f"{n} lights (µs)" for n in counts) + " |",
             "|---|" + "---:|" * len(counts)]
    names = {"uniforms": "method 1: uniform per field per light", "arrays": "method 2: array per field",
             "block": "uniform block (std140)", "texture": "texture (RGBA32F)"}
    for storage in UPLOADS:
        cells = []
        for n in counts:
            row = next((u for u in results.uploads if u.storage == storage and u.requested == n), None)
            cells.append("-" if row is None else f"{row.median_us:.1f}" + ("" if row.lights == n else
                                                                        f" (at {row.lights})"))
        lines.append(f"| {names[storage]} | " + " | ".join(cells) + " |")
    lines += [f"\n{u.storage}: {u.note}" for u in results.uploads if u.note]
    return lines


def _find(results: Results, method: str, scene: str) -> Row | None:
    return next((r for r in results.rows if r.method == method and r.scene == scene), None)


def targets_table(results: Results) -> list[str]:
    """The issue's targets, computed from this run's rows (a dash where the plan did not measure it)."""
    rows = []
    forward = [r for r in results.rows if r.method.startswith("forward") and r.max_steps is not None]
    if forward:
        worst = max(r.max_steps for r in forward)  # type: ignore[type-var]
        rows.append(("forward: worst error <= 1 step (every upload, every scene)", f"{worst} steps", worst <= 1))
    grid = _find(results, "culled", "grid64")
    if grid is not None and grid.max_steps is not None:
        rows.append((f"culled at eps = 1/{round(1 / CULL_THRESHOLD)}: worst error <= 1 step on grid64",
                     f"{grid.max_steps} steps", grid.max_steps <= 1))
    biggest = max(results.plan.counts, default=0)
    fwd, cul = _find(results, "forward", f"field-{biggest}"), _find(results, "culled", f"field-{biggest}")
    if fwd is not None and cul is not None:
        ratio = fwd.median_ms / cul.median_ms
        rows.append((f"culled >= 10x faster than forward, {biggest} small lights at {fwd.size}",
                     f"{ratio:.1f}x ({fwd.median_ms:.0f} vs {cul.median_ms:.0f} ms)", ratio >= 10))
    for prefix, what in (("field-", "on field-N's 40 x 40 ground"), ("spread-", "at field-1024's density")):
        series = culled_series(results, prefix)
        if len(series) >= 2:
            (n0, ms0), (n1, ms1) = series[0], series[-1]
            growth = (ms1 / ms0) / (n1 / n0)
            text = ", ".join(f"{n}: {ms:.0f}" for n, ms in series)
            rows.append((f"culled ms grows far slower than the light count, {what} (ms ratio / light ratio)",
                         f"{growth:.3f} ({text} ms)", growth < 0.25))
    block = next((u for u in results.uploads if u.storage == "block" and u.requested == 1024), None)
    method1 = next((u for u in results.uploads if u.storage == "uniforms" and u.requested == 1024), None)
    if block is not None and method1 is not None:
        ratio = method1.median_us / block.median_us
        rows.append(("upload at 1024 lights: block >= 20x cheaper than method 1",
                     f"{ratio:.0f}x ({method1.median_us:.0f} vs {block.median_us:.1f} µs)", ratio >= 20))
    lines = ["| target | measured | met |", "|---|---|---|"]
    lines += [f"| {what} | {value} | {'yes' if ok else 'NO'} |" for what, value, ok in rows]
    return lines


def culled_series(results: Results, prefix: str = "field-", method: str = "culled") -> list[tuple[int, float]]:
    """(lights, ms) of a method over the scenes named prefix-N; the spread- series starts at field-1024."""
    points = {r.lights: r.median_ms for r in results.rows if r.method == method and r.scene.startswith(prefix)}
    if prefix == "spread-" and points:
        start = _find(results, method, "field-1024")
        if start is not None:
            points[start.lights] = start.median_ms
    return sorted(points.items())


def summary_text(results: Results) -> str:
    return "\n".join([f"lighteditor bench ({results.plan.name}) on {results.renderer}", "",
                      *targets_table(results), "", "Light upload, CPU per frame:", "", *upload_table(results)])
