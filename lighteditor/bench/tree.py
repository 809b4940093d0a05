"""`lighteditor bench --tree`: the light tree's table. On tree_field's fields (1,000, 10,000 and 100,000 lights at
field-1024's density, from 24 units up towards the horizon and from above), culled:budget=0.5 one light at a time
against culled:budget=0.5,tree=true, in the same run: frame time, binning time, evaluations per ground pixel
(mean, 99th percentile) next to the skip-only floor (budget.pixel_minimum at sampled ground pixels), and the worst
error against the float64 reference at a small size.

Every field is timed at the same size in the full plan (1280x720), so that the issue's targets compare like with
like; they are checked at the end (targets_table). split=16 (deep tiles halved down to single pixels) bins for
minutes at 100,000 lights towards the horizon: the full plan takes about a quarter of an hour on two cores.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from lighteditor.bench.tree_field import VIEWS, tree_field

TODAY = "culled:budget=0.5"  # what the issue measured against
METHODS = (TODAY, "culled:budget=0.5,tree=true", "culled:budget=0.5,bilinear=true",
           "culled:budget=0.5,bilinear=true,split=4", "culled:budget=0.5,bilinear=true,split=16")
FLOOR_SAMPLES = 400  # ground pixels at which the skip-only floor is found (each weighs every light)


@dataclass(frozen=True, slots=True)
class TreePlan:
    name: str
    counts: tuple[int, ...]
    timing_size: dict[int, tuple[int, int]]  # per light count
    accuracy_size: tuple[int, int] = (160, 90)
    repetitions: dict[int, int] | None = None  # per light count; default 3


FULL = TreePlan("full", (1000, 10000, 100000),
                {1000: (1280, 720), 10000: (1280, 720), 100000: (1280, 720)}, repetitions={100000: 1})
QUICK = TreePlan("quick", (1000, 10000), {1000: (1280, 720), 10000: (640, 360)})
SMOKE = TreePlan("smoke", (300,), {300: (96, 54)}, accuracy_size=(64, 36), repetitions={300: 1})
PLANS = {plan.name: plan for plan in (FULL, QUICK, SMOKE)}


@dataclass(slots=True)
class TreeRow:
    count: int
    view: str
    method: str
    size: str
    frame_ms: float
    binning_ms: float
    prepare_ms: float  # the tree's build (0 one light at a time)
    mean_evaluations: float
    p99_evaluations: float
    floor_mean: float
    floor_p99: float
    worst_steps: int  # 8-bit, against the reference, over the ground's interior
    worst_linear_steps: float  # before the rounding, against the reference


def tree_rows(plan: TreePlan, progress: bool = True) -> list[TreeRow]:
    from lighteditor.gpu.culled import bins_key, bound_inputs, frame_bins
    from lighteditor.gpu.frame import frame_inputs
    from lighteditor.gpu.headless import headless_renderer
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.maths.accuracy import compare, interior
    from lighteditor.maths.budget import load_kernels, pixel_minimum
    from lighteditor.maths.light_tree import TreeCache
    from lighteditor.maths.reference import ground_hits, render_reference
    from lighteditor.scene.falloff import STEP_8BIT
    from lighteditor.scene.light_table import LightTable

    load_kernels()  # compiling is not binning
    renderer = headless_renderer()
    rows = []
    for count in plan.counts:
        size = plan.timing_size[count]
        repetitions = (plan.repetitions or {}).get(count, 3)
        for view in VIEWS:
            scene = tree_field(count, view)
            lights = LightTable.from_scene(scene)
            frame = frame_inputs(scene, lights, size, 0.0)
            hits = ground_hits(scene, size)
            inputs = bound_inputs(scene, frame)
            rng = np.random.default_rng(count)
            sample = hits.points[rng.choice(len(hits.points), min(FLOOR_SAMPLES, len(hits.points)), replace=False)]
            floor = pixel_minimum(inputs, sample - frame.origin, 0.5) if len(sample) else np.zeros(1)
            reference, mask = render_reference(scene, plan.accuracy_size)
            for method in METHODS:
                options = RenderOptions.parse(method)
                trees = TreeCache()
                started = time.perf_counter()
                bins, far = frame_bins(scene, frame, options, trees)
                first = time.perf_counter() - started
                prepare = trees.last_seconds if options.tree else 0.0
                binning = [first - prepare]
                for _ in range(repetitions - 1):
                    started = time.perf_counter()
                    frame_bins(scene, frame, options, trees)  # the tree kept: reused
                    binning.append(time.perf_counter() - started)
                evaluations = bins.lights_per_pixel(size)[hits.mask]
                target = renderer.offscreen_target(size, linear=False)
                # the draws take the bins just timed (binning them again would add minutes at 100,000 lights)
                renderer.method("culled").keep_bins(bins_key(scene, frame, options), bins, far)
                renderer.draw(scene, target, 0.0, options, lights)  # the lists laid out, untimed
                renderer.ctx.finish()
                frames = []
                for _ in range(repetitions):
                    started = time.perf_counter()
                    renderer.draw(scene, target, 0.0, options, lights)
                    renderer.ctx.finish()
                    frames.append(time.perf_counter() - started)
                image = renderer.render(scene, plan.accuracy_size, 0.0, options, lights=lights)
                linear = renderer.render(scene, plan.accuracy_size, 0.0, options, linear=True, lights=lights)
                accuracy = compare(image, reference, mask, linear)
                inside = interior(mask)
                gap = np.abs(linear[..., :3].astype(np.float64) - reference)[inside]
                rows.append(TreeRow(
                    count, view, method, "{}x{}".format(*size), 1000 * statistics.median(frames),
                    1000 * statistics.median(binning), 1000 * prepare,
                    float(evaluations.mean()) if evaluations.size else 0.0,
                    float(np.percentile(evaluations, 99)) if evaluations.size else 0.0,
                    float(floor.mean()), float(np.percentile(floor, 99)), accuracy.max_steps,
                    float(gap.max()) / STEP_8BIT if gap.size else 0.0))
                if progress:
                    print(f"  {count} lights, {view}, {method}: {rows[-1].frame_ms:.0f} ms a frame", flush=True)
    return rows


def targets_table(rows: list[TreeRow]) -> str:
    """The issue's targets per method and view, from one run's rows: the worst error within one step everywhere;
    at 10,000 lights at most a quarter of today's frame (the frame with its bins kept, and the whole frame with
    the binning); 100,000 lights at most three times the 10,000-light frame (both timed at the same size); at most
    64 evaluations a ground pixel on average at 100,000. '-' where the run has no such row."""
    by = {(r.count, r.view, r.method): r for r in rows}
    lines = ["| view | method | worst <= 1 step | 10,000: frame / today's | with binning | "
             "100,000 / 10,000 frame | with binning | evals/px at 100,000 |",
             "|---|---|---|---:|---:|---:|---:|---:|"]

    def ratio(a: float, b: float, target: float) -> str:
        return f"{a / b:.2f} ({'met' if a / b <= target else 'not met'})" if b > 0 else "-"

    for view in dict.fromkeys(r.view for r in rows):
        for method in dict.fromkeys(r.method for r in rows):
            mine = [r for r in rows if r.view == view and r.method == method]
            if not mine:
                continue
            worst = "met" if all(r.worst_steps <= 1 for r in mine) else "not met"
            ten, today, hundred = by.get((10_000, view, method)), by.get((10_000, view, TODAY)), \
                by.get((100_000, view, method))
            cells = ["-"] * 5
            if ten and today:
                cells[0] = ratio(ten.frame_ms, today.frame_ms, 0.25)
                cells[1] = ratio(ten.frame_ms + ten.binning_ms, today.frame_ms + today.binning_ms, 0.25)
            if ten and hundred and ten.size == hundred.size:
                cells[2] = ratio(hundred.frame_ms, ten.frame_ms, 3.0)
                cells[3] = ratio(hundred.frame_ms + hundred.binning_ms, ten.frame_ms + ten.binning_ms, 3.0)
            if hundred:
                cells[4] = f"{hundred.mean_evaluations:.1f} ({'met' if hundred.mean_evaluations <= 64 else 'not met'})"
            lines.append(f"| {view} | {method} | {worst} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def tree_table(rows: list[TreeRow]) -> str:
    lines = ["| lights | view | method | size | frame ms | binning ms | tree build ms | evals/px mean | p99 | "
             "skip-only floor mean | p99 | worst (8-bit steps) | worst before rounding |",
             "|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r.count:,} | {r.view} | {r.method} | {r.size} | {r.frame_ms:.0f} | {r.binning_ms:.0f} | "
                     f"{r.prepare_ms:.1f} | {r.mean_evaluations:.1f} | {r.p99_evaluations:.0f} | "
                     f"{r.floor_mean:.1f} | {r.floor_p99:.0f} | {r.worst_steps} | {r.worst_linear_steps:.3f} |")
    return "\n".join(lines)


def preparation_table(counts: tuple[int, ...], repetitions: int = 3) -> str:
    """Per light count, best of `repetitions`: loading (and validating) the field saved as a preset, and the
    tree's build and refit over its lights."""
    import tempfile
    from pathlib import Path

    from lighteditor.gpu.culled import bound_inputs
    from lighteditor.gpu.frame import frame_inputs
    from lighteditor.maths.light_tree import LightTree
    from lighteditor.scene.light_table import LightTable
    from lighteditor.scene.presets import load_preset, save_preset

    lines = ["| lights | preset load + validate s | tree build ms | tree refit ms | tree depth |",
             "|---:|---:|---:|---:|---:|"]
    for count in counts:
        scene = tree_field(count)
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "field.json"
            save_preset(scene, path)
            load_preset(path)  # the validators made once a process, not per load
            load = _best(load_preset, path, repetitions)
        packed = bound_inputs(scene, frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)).packed()
        tree = LightTree.build(packed)
        build = _best(LightTree.build, packed, repetitions)
        refit = _best(tree.refit, packed, repetitions)
        lines.append(f"| {count:,} | {load:.2f} | {1000 * build:.1f} | {1000 * refit:.1f} | {tree.depth()} |")
    return "\n".join(lines)


def _best(call: Callable[[Any], object], argument: Any, repetitions: int) -> float:
    """The least of `repetitions` wall-clock timings of call(argument), in seconds."""
    times = []
    for _ in range(repetitions):
        started = time.perf_counter()
        call(argument)
        times.append(time.perf_counter() - started)
    return min(times)


def run_tree_bench(plan_name: str) -> int:
    plan = PLANS[plan_name]
    started = time.perf_counter()
    rows = tree_rows(plan)
    print(f"Light tree against one light at a time ({plan.name} plan, {time.perf_counter() - started:.0f} s); "
          f"worst error at {plan.accuracy_size[0]}x{plan.accuracy_size[1]} against the float64 reference; "
          f"skip-only floor at {FLOOR_SAMPLES} sampled ground pixels of the timing size\n")
    print(tree_table(rows))
    print("\nThe issue's targets, from these rows:\n")
    print(targets_table(rows))
    print("\nPreparation (best of 3):\n")
    print(preparation_table(plan.counts))
    return 0
