"""`lighteditor bench --calibrate`: the cost model's constants measured on this GL (the only place auto's costs are
timed). Each family draws the CALIBRATION_CASES' light fields; its GPU share (the frame's time less the CPU work
it did) is fitted to the workloads choice.py computes the same way. Each preparation is timed on the same fields
and fitted to its inputs (cost_model.PREPARATIONS); numba's import and kernel load is timed in a fresh process,
as a command pays it.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from lighteditor.gpu.choosing.cost_model import (
    BINNED,
    FALLBACK,
    FAMILIES,
    PREPARATIONS,
    CostModel,
    SceneSample,
    Workload,
    binning_features,
    build_features,
    features,
    fit,
    lattice_features,
    uniform_lattice_points,
    worst_miss,
)
from lighteditor.gpu.choosing.guarantees import VERTEX_LIGHT_LIMIT, candidates, uniform_cells
from lighteditor.gpu.frame import FrameInputs, frame_inputs, frozen_lights
from lighteditor.gpu.options import RenderOptions
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene

if TYPE_CHECKING:
    from lighteditor.gpu.renderer import Renderer

# (light count, size) of the calibration's light fields: the ground's pixels and the lights vary apart, at sizes
# big enough that the per-pixel work outweighs the frame's fixed cost.
CALIBRATION_CASES = ((1, (320, 180)), (1, (640, 360)), (8, (320, 180)), (8, (640, 360)), (32, (320, 180)),
                     (32, (640, 360)), (128, (320, 180)), (128, (640, 360)), (512, (320, 180)))
CHECKED_CELLS = (16, 32, 64)  # the uniform checks timed (128's costs seconds at 32 lights and adds no new term)
KERNEL_LOAD = ("import time; t = time.perf_counter(); "
               "from lighteditor.maths.budget import load_kernels; load_kernels(); "
               "print(1000 * (time.perf_counter() - t))")


def timed(work: Callable[[], object], repetitions: int = 1) -> float:
    """The median ms of `work` over repetitions."""
    times = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        work()
        times.append(1000.0 * (time.perf_counter() - t0))
    return statistics.median(times)


def _time_draw(draw: Callable[[], None], ctx: moderngl.Context, repetitions: int) -> float:
    draw()
    ctx.finish()
    return timed(lambda: (draw(), ctx.finish()), repetitions)


def kernel_load_ms(repetitions: int = 3) -> float:
    """numba's import and the cached kernels' load, as a fresh process pays it (the kernels are compiled first)."""
    from lighteditor.maths.budget import load_kernels

    load_kernels()
    return statistics.median(float(subprocess.run([sys.executable, "-c", KERNEL_LOAD], capture_output=True,
                                                  text=True, check=True, timeout=300).stdout.split()[-1])
                             for _ in range(repetitions))


def _workload(family: str, method: str, scene: Scene, frame: FrameInputs, sample: SceneSample, renderer: Renderer,
              binning_ms: float) -> Workload:
    """What a timed frame of `family` worked on, with the CPU work it measured to take off its time."""
    from lighteditor.gpu.choosing.choice import culled_evaluations, deferred_evaluations
    from lighteditor.gpu.culled import frame_budget

    count = len(frame.lights)
    if family == "forward":
        return Workload(sample.pixels, sample.pixels * (count + 1.0))
    if family == "adaptive":
        return Workload(sample.pixels, renderer.method("vertex").last_mesh.vertex_count)
    if family == "vertex":
        return Workload(sample.pixels, (uniform_cells(method) + 1) ** 2 * (count + 1.0))
    if family == "deferred":
        return Workload(sample.pixels, deferred_evaluations(scene, frame, sample, 0.75)[0], binning_ms)
    options = RenderOptions.parse(method)
    budget = frame_budget(scene, frame, options.budget, options.tile, approximate=True,
                          bilinear=bool(options.bilinear))
    return Workload(sample.pixels, culled_evaluations(budget, sample, frame.size)[0])


def _time_preparations(scene: Scene, frame: FrameInputs, repetitions: int,
                       preparing: dict[str, list[tuple[np.ndarray, float]]]) -> dict[int, float]:
    """Each preparation timed on one light field, as a row of its model (cost_model.PREPARATIONS); one light at a
    time's binning ms per tile size (deferred's frame counts it)."""
    from lighteditor.gpu.culled import frame_budget
    from lighteditor.maths.adaptive_mesh import UniformChecker, build_mesh, feature_cells, leaf_levels

    count, size = len(frame.lights), frame.size
    binning = {}
    for tile, bilinear, kind in BINNED.values():
        ms = timed(lambda t=tile, b=bilinear: frame_budget(scene, frame, 0.75, t, approximate=True, bilinear=b),
                   repetitions)
        preparing[kind].append((binning_features(count, size, tile), ms))
        if not bilinear:
            binning[tile] = ms
    if count <= VERTEX_LIGHT_LIMIT:
        frozen = frozen_lights(frame)
        mesh = build_mesh(scene, frozen, 0.0, 0.75)
        preparing["leaves"].append((np.array([1.0, count]), float(mesh.leaves)))
        preparing["build"].append((build_features(count, mesh.leaves),
                                   timed(lambda: build_mesh(scene, frozen, 0.0, 0.75), repetitions)))
        for cells in CHECKED_CELLS:
            ms = timed(lambda c=cells: UniformChecker(scene, frozen, 0.0, c).check(c, 0.75), repetitions)
            preparing["lattice"].append((lattice_features(count, uniform_lattice_points(cells)), ms))
        levels = leaf_levels(mesh.cells)
        preparing["feature_rule"].append((np.ones(1), timed(
            lambda: feature_cells(scene, frozen, 0.0, levels, mesh.grid), repetitions)))
    return binning


def calibrate(ctx: moderngl.Context, renderer_name: str, repetitions: int = 3) -> CostModel:
    """Time each family and each preparation on the CALIBRATION_CASES' light fields and fit their constants."""
    from lighteditor.gpu.renderer import Renderer
    from lighteditor.maths.budget import load_kernels
    from lighteditor.scene.generate import light_field

    started = time.perf_counter()
    load_kernels()
    renderer = Renderer(ctx)
    rows: dict[str, list[tuple[np.ndarray, float]]] = {f: [] for f in FAMILIES}
    preparing: dict[str, list[tuple[np.ndarray, float]]] = {k: [] for k in PREPARATIONS}
    try:
        for count, size in CALIBRATION_CASES:
            scene = light_field(count)
            lights = LightTable.from_scene(scene)
            target = renderer.offscreen_target(size, linear=False)
            frame = frame_inputs(scene, lights, size, 0.0)
            sample = SceneSample.of(scene, frame)
            binning = _time_preparations(scene, frame, repetitions, preparing)
            for family, method, _ in candidates(1.0):
                if family in ("vertex", "adaptive") and count > VERTEX_LIGHT_LIMIT:
                    continue
                if family == "vertex" and not uniform_cells(method):
                    continue  # only the uniform meshes: one family, features (K + 1)^2 vertices x lights
                options = RenderOptions.parse(method)
                ms = _time_draw(lambda o=options, s=scene, t=target, lt=lights: renderer.draw(s, t, 0.0, o, lt),
                                ctx, repetitions)
                # the frames timed drew a kept mesh or kept bins (the scene does not move); deferred bins each
                work = _workload(family, method, scene, frame, sample, renderer, binning[16])
                rows[family].append((features(work), ms - work.cpu_ms))
        preparation = {k: fit(v) if v else [0.0] * n for (k, v), n in zip(preparing.items(), PREPARATIONS.values(),
                                                                          strict=True)}
        preparation["kernels"] = [kernel_load_ms(repetitions)]
    finally:
        renderer.release()
    # a family no case could draw keeps the fallback's constants (zeros would make it free)
    constants = {f: fit(rows[f]) if rows[f] else list(FALLBACK[f]) for f in FAMILIES}
    misses = {f: worst_miss(rows[f], constants[f]) for f in FAMILIES}
    misses.update({k: worst_miss(v, preparation[k]) for k, v in preparing.items() if v})
    return CostModel(renderer_name, constants, time.perf_counter() - started, preparation=preparation, misses=misses)
