"""`auto:max_error=E`: the cheapest registered method and setting whose error is known to stay within E steps.

Error, from the guarantees: forward is exact (within 1 step: float32 and the 8-bit rounding); culled and
deferred with budget = E - 1/4 (on a GL that rounds to nearest; E - 1/2 elsewhere) leave out at most that much,
below E whole steps, so with the rounding they are within E of the rounded reference (whole_budget); vertex
with max_error = the same is checked (its mesh reports whether every drawn triangle met it; a mesh that did not
is dropped), and so is a uniform mesh vertex:cells=K (UNIFORM_CELLS; the same check on the triangles it draws,
lighteditor.adaptive_mesh.check_uniform): the coarsest that passes is weighed, the others are not. Below E = 1
nothing is guaranteed, and auto draws forward and says so.

Cost, per candidate: the per-frame CPU work it must do, measured outright for this scene, view and size
(culled's binning is run once at the output size: it also gives the pixel-light evaluations exactly), plus the
GPU's share from a model ms = a + b * ground pixels + c * evaluations (millions; culled's evaluations without a
highlight count PLAIN_COST of one). The constants come from a
short calibration on this GL (calibrate(): renders of light fields at small sizes, less their measured CPU
work), cached per GL renderer string in the config folder; `lighteditor bench --calibrate` redoes it, and a GL
without one uses FALLBACK's (this project's machine's). The
choice is remade when what it depends on changes (size, camera, material, light count or their intensities
and falloff; not when lights only move), in the background when `background` is set (the editor keeps drawing
the previous pick meanwhile).
"""

from __future__ import annotations

import json
import math
import statistics
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import moderngl
import numpy as np

from lighteditor.adaptive_mesh import AdaptiveMesh
from lighteditor.atomic import write_atomically
from lighteditor.background import Latest
from lighteditor.budget import load_kernels, pixel_minimum
from lighteditor.config import config_dir
from lighteditor.falloff import STEP_8BIT
from lighteditor.gpu.culled import bound_inputs, frame_budget
from lighteditor.gpu.frame import FrameInputs, frame_inputs
from lighteditor.gpu.method import Method, MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.resources import GpuResources
from lighteditor.light_table import LightTable, digest
from lighteditor.reference import ground_hits
from lighteditor.scene import Scene

CALIBRATION_FILE = "auto-calibration.json"
CALIBRATION_VERSION = 5  # 2: the GPU's share only, against ground pixels and evaluations; 3: culled reads
# four light indices a fetch (its evaluations cost less); 4: culled leaves out highlights (PLAIN_COST) and reads
# short lists one light a fetch; 5: the adaptive mesh is its own family (drawn with its lattice's light)
FAMILIES = ("forward", "culled16", "culled32", "deferred", "vertex", "adaptive")
SAMPLE_SIZE = (96, 54)  # where the ground's coverage and the per-pixel work are sampled
SAMPLE_POINTS = 96
INTERIM_FORWARD_LIGHTS = 256  # beyond this, culled draws while the first pick is worked out
VERTEX_LIGHT_LIMIT = 32  # beyond this the CPU lighting that builds the adaptive mesh costs seconds
# The uniform meshes auto weighs (powers of two: their checks share one lattice). Below 16 cells no bench scene's
# light is smooth enough; 128 cells' check costs 0.3 to 1 s of numpy at up to 32 lights and its 16,641 vertices
# cost about forward's time on llvmpipe; 256's check takes 2.5 to 5 s and its drawing is dearer than forward's.
UNIFORM_CELLS = (16, 32, 64, 128)
# A moving scene's adaptive mesh is re-checked every frame and rebuilt when the check fails: it is checked at these
# (seconds, frames) ahead, and taken to be rebuilt once in the frames of the last that it still meets (random-2's
# held 5 s, random-1's a tenth of a second), else every frame.
REBUILD_HORIZONS = ((0.1, 6), (0.5, 30), (1.0, 60))
# What culled's evaluation of a light without its highlight costs against one with it (lighting.fs's WithSpecular
# false: no reflection, normalisations or pow; measured on llvmpipe at field-1024, 1280x720); the mesh re-check's
# lattice passes evaluate so for a material without a highlight (0.70 of the pass measured on random-2).
PLAIN_COST = 0.7
# What lattice_bounds.fs costs a triangle, in forward's evaluations (llvmpipe: 50 to 95 ns a triangle against
# about 8 ns an evaluation, on random-1, random-2 and studio's meshes).
BOUND_EVALUATIONS = 12
FLOAT_MARGIN = 0.25  # steps kept back from a whole step for the GPU's float32 sums (far less in practice)


def is_llvmpipe(renderer_name: str) -> bool:
    """The GL this project measures on: FALLBACK's constants are its, and it rounds float colours to the nearest
    8-bit value (tests/test_auto.py checks it)."""
    return "llvmpipe" in renderer_name


def rounds_to_nearest(renderer_name: str) -> bool:
    """Whether this GL is known to convert float colours to 8 bits by rounding to nearest. GL lets a conversion
    return either of the two nearest values ("rounding to nearest is preferred"); other GLs than llvmpipe get
    the budget that holds either way."""
    return is_llvmpipe(renderer_name)


def whole_budget(max_error: float, nearest: bool = True) -> float:
    """The budget that keeps an 8-bit image within max_error steps of the rounded reference: errors are whole
    steps, so E = 1.5 is held as 1 (k = floor(E)). Where the GL rounds to nearest, a float error below k steps
    changes the rounded value by at most k (round(x) - round(y) <= x - y + 1): k less FLOAT_MARGIN (0.75 for
    E = 1). Where it may take either neighbour, the output is within 1 of the float, so the float error must
    stay within k - 1/2 (the output is then less than k + 1 from the rounded reference)."""
    return round(math.floor(max_error + 1e-9) - (FLOAT_MARGIN if nearest else 0.5), 6)


def _counted(count: float, noun: str) -> str:
    """'1 step', '3 steps': the count as shown, rounded to whole ones."""
    shown = f"{count:.0f}"
    return f"{shown} {noun}" if shown == "1" else f"{shown} {noun}s"


def candidates(max_error: float, nearest: bool = True) -> list[tuple[str, str, str]]:
    """(family, method string, why its error is within max_error) for every candidate that qualifies; nearest:
    whether the GL rounds to nearest (whole_budget)."""
    if max_error < 1.0:
        return [("forward", "forward", "exact up to float32 and the 8-bit rounding (no method guarantees less "
                 "than 1 step)")]
    budget = whole_budget(max_error, nearest)
    held = f"below {_counted(math.floor(max_error + 1e-9), 'step')}, so after the 8-bit rounding within E"
    approximated = (f"what it leaves out (far lights and highlights at the middle of their range) is off by at "
                    f"most {budget:g} steps at any pixel: {held}")
    skipped = f"what it skips adds at most {budget:g} steps at any pixel: {held}"
    return [
        ("forward", "forward", "exact: within 1 step (float32 and the 8-bit rounding)"),
        ("culled16", RenderOptions.of("culled", budget=budget).label(), approximated),
        ("culled32", RenderOptions.of("culled", budget=budget, tile=32).label(), approximated),
        ("deferred", RenderOptions.of("deferred", budget=budget).label(), skipped),
        ("adaptive", RenderOptions.of("vertex", max_error=budget).label(),
         f"mesh checked to {budget:g} steps on every drawn triangle (lattice and curvature bound): {held}"),
        *(("vertex", RenderOptions.of("vertex", cells=cells).label(),
           f"every drawn triangle checked within {budget:g} steps (lattice + curvature bound): {held}")
          for cells in UNIFORM_CELLS),
    ]


def uniform_cells(method: str) -> int:
    """K where the method string is the uniform mesh vertex:cells=K, else 0."""
    options = RenderOptions.parse(method)
    return options.cells if options.method == "vertex" and options.max_error <= 0.0 else 0


@dataclass(frozen=True, slots=True)
class Workload:
    """What one candidate's frame costs at this scene, view and size."""

    pixels: float  # ground pixels at the output size
    evaluations: float  # light evaluations a frame does: per ground pixel (per vertex for vertex), sun included
    cpu_ms: float = 0.0  # CPU work a frame does before drawing, measured (culled's binning; a moving mesh's build)
    note: str = ""  # what auto says of it


@dataclass(frozen=True, slots=True)
class SceneSample:
    """The ground's coverage at the output size and sampled ground points (frame coordinates, pixel positions)."""

    pixels: float
    points: np.ndarray  # k x 3
    columns: np.ndarray  # k: the output pixel each point stands for
    rows: np.ndarray  # k, top row first

    @classmethod
    def of(cls, scene: Scene, frame: FrameInputs) -> SceneSample:
        hits = ground_hits(scene, SAMPLE_SIZE)
        pixels = float(hits.mask.mean() * frame.size[0] * frame.size[1])
        ys, xs = np.nonzero(hits.mask)
        pick = np.linspace(0, len(ys) - 1, min(SAMPLE_POINTS, len(ys))).astype(int) if len(ys) else ys
        scale_x, scale_y = frame.size[0] / SAMPLE_SIZE[0], frame.size[1] / SAMPLE_SIZE[1]
        columns = np.minimum(((xs[pick] + 0.5) * scale_x).astype(int), frame.size[0] - 1)
        rows = np.minimum(((ys[pick] + 0.5) * scale_y).astype(int), frame.size[1] - 1)
        return cls(pixels, hits.points[pick] - frame.origin, columns, rows)


def culled_workload(scene: Scene, frame: FrameInputs, sample: SceneSample, budget: float,
                    tile: int) -> Workload:
    """Bins the frame as culled would (timed: it is paid every frame) and counts what its pixels evaluate."""
    load_kernels()  # not a first call's loading in the time
    t0 = time.perf_counter()
    bins = frame_budget(scene, frame, budget, tile, approximate=True).bins
    cpu_ms = 1000.0 * (time.perf_counter() - t0)
    if len(sample.rows):
        per_pixel = bins.lights_per_pixel(frame.size)[sample.rows, sample.columns]
        plain = bins.plain_per_pixel(frame.size)[sample.rows, sample.columns]
    else:
        per_pixel = plain = np.zeros(1)
    mean, plain_mean = float(per_pixel.mean()), float(plain.mean())
    evaluations = mean - (1.0 - PLAIN_COST) * plain_mean  # in evaluations with the highlight
    return Workload(sample.pixels, sample.pixels * (evaluations + 1.0), cpu_ms,
                    f"about {_counted(mean, 'light')} a ground pixel ({plain_mean:.0f} without highlight), binning "
                    f"{cpu_ms:.0f} ms")


def forward_workload(sample: SceneSample, lights: int) -> Workload:
    return Workload(sample.pixels, sample.pixels * (lights + 1.0), 0.0, f"{lights} lights at every ground pixel")


def features(workload: Workload) -> np.ndarray:
    """The model's inputs (a constant first), in millions so that the constants read as ms per million."""
    return np.array([1.0, workload.pixels * 1e-6, workload.evaluations * 1e-6])


@dataclass(slots=True)
class CostModel:
    renderer: str
    constants: dict[str, list[float]]
    seconds: float = 0.0  # what the calibration took
    calibrated: bool = True  # False: FALLBACK's constants, not this GL's

    def predict(self, family: str, workload: Workload) -> float:
        """The frame's time: the measured CPU work plus the GPU's share from this family's constants."""
        return max(workload.cpu_ms + float(np.dot(self.constants[family], features(workload))), 0.01)


def _fit(rows: list[tuple[np.ndarray, float]]) -> list[float]:
    """Least squares of the relative error (a choice compares ratios), every constant >= 0: a negative one is
    dropped and the rest refitted."""
    x = np.array([r[0] for r in rows], dtype=float)
    y = np.array([max(r[1], 0.05) for r in rows])
    x, y = x / y[:, None], np.ones(len(y))
    active = np.ones(x.shape[1], dtype=bool) & (np.abs(x).max(axis=0) > 0)
    coefficients = np.zeros(x.shape[1])
    while active.any():
        solution, *_ = np.linalg.lstsq(x[:, active], y, rcond=None)
        if (solution >= 0).all():
            coefficients[active] = solution
            break
        active[np.flatnonzero(active)[np.argmin(solution)]] = False
    return coefficients.tolist()


# (light count, size) of the calibration's light fields: the ground's pixels and the lights vary apart, at sizes
# big enough that the per-pixel work outweighs the frame's fixed cost.
CALIBRATION_CASES = ((1, (320, 180)), (1, (640, 360)), (8, (320, 180)), (8, (640, 360)), (32, (320, 180)),
                     (32, (640, 360)), (128, (320, 180)), (128, (640, 360)), (512, (320, 180)))


def calibrate(ctx: moderngl.Context, renderer_name: str, repetitions: int = 3) -> CostModel:
    """Time each family on the CALIBRATION_CASES' light fields; fit the GPU's share (each frame's time less the
    CPU work it measured) to the workloads that choose() computes the same way."""
    from lighteditor.generate import light_field
    from lighteditor.gpu.renderer import Renderer

    started = time.perf_counter()
    renderer = Renderer(ctx)
    rows: dict[str, list[tuple[np.ndarray, float]]] = {f: [] for f in FAMILIES}
    try:
        for count, size in CALIBRATION_CASES:
            scene = light_field(count)
            lights = LightTable.from_scene(scene)
            target = renderer.offscreen_target(size, linear=False)
            frame = frame_inputs(scene, lights, size, 0.0)
            sample, known = SceneSample.of(scene, frame), {}
            for family, method, _ in candidates(1.0):
                if family in ("vertex", "adaptive") and count > VERTEX_LIGHT_LIMIT:
                    continue
                if family == "vertex" and not uniform_cells(method):
                    continue  # only the uniform meshes: one family, features (K + 1)^2 vertices x lights
                options = RenderOptions.parse(method)
                ms = _time(lambda o=options, s=scene, t=target, lt=lights: renderer.draw(s, t, 0.0, o, lt),
                           ctx, repetitions)
                if family == "adaptive":  # the mesh was built (and kept) by the frames just timed
                    work = Workload(sample.pixels, renderer.method("vertex").last_mesh.vertex_count)
                elif family == "vertex":
                    work = Workload(sample.pixels, (uniform_cells(method) + 1) ** 2 * (count + 1.0))
                else:
                    work = family_workload(family, scene, frame, sample, 0.5, known)
                rows[family].append((features(work), ms - work.cpu_ms))
    finally:
        renderer.release()
    return CostModel(renderer_name, {f: _fit(rows[f]) for f in FAMILIES}, time.perf_counter() - started)


def family_workload(family: str, scene: Scene, frame: FrameInputs, sample: SceneSample, budget: float,
                    known: dict[str, Workload]) -> Workload:
    """The workload of forward, culled16, culled32 or deferred (vertex needs its mesh: the callers build it).
    known: the workloads already worked out for this frame; deferred reuses culled16's binning time (a little
    more than its own: culled's finest tiles also weigh the kept lights' highlights)."""
    if family == "forward":
        return forward_workload(sample, len(frame.lights))
    if family == "deferred":
        culled = known.get("culled16") or culled_workload(scene, frame, sample, budget, 16)
        return deferred_workload(scene, frame, sample, budget, culled)
    known[family] = culled_workload(scene, frame, sample, budget, 32 if family == "culled32" else 16)
    return known[family]


def deferred_workload(scene: Scene, frame: FrameInputs, sample: SceneSample, budget: float,
                      culled: Workload) -> Workload:
    """Deferred skips what it leaves out (its budget has no far-light term): each pixel evaluates at least the
    fewest lights skipping allows there (sampled); its binning is culled's at 16 pixels, less the far lights."""
    least = 0.0
    if len(frame.lights) and len(sample.points):
        least = float(pixel_minimum(bound_inputs(scene, frame), sample.points, budget).mean())
    return Workload(sample.pixels, sample.pixels * (least + 1.0), culled.cpu_ms,
                    f"at least {least:.0f} lights a ground pixel")


def _time(draw, ctx: moderngl.Context, repetitions: int) -> float:  # noqa: ANN001 - a no-argument callable
    draw()
    ctx.finish()
    times = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        draw()
        ctx.finish()
        times.append(1000.0 * (time.perf_counter() - t0))
    return statistics.median(times)


# One calibration of llvmpipe (LLVM 15, Mesa 22.3.6) on this project's quiet 2-core machine: what auto uses on a
# GL it has not calibrated (calibrating takes seconds of rendering and would stall a first render or the window).
# vertex (now the uniform meshes only, at K = 16 to 128) and adaptive are from a later run, calibration version 5.
FALLBACK = {"forward": [0.6082, 34.98, 10.87], "culled16": [1.423, 52.71, 9.152], "culled32": [0.8914, 51.48, 13.48],
            "deferred": [4.255, 0.0, 205.0], "vertex": [1.241, 2.717, 43.66], "adaptive": [0.5692, 3.768, 478.8]}


def calibration_path() -> Path:
    return config_dir() / CALIBRATION_FILE


def load_model(renderer_name: str) -> CostModel | None:
    """The cached constants for this GL renderer, or None (missing, damaged, older or another GL's)."""
    try:
        data = json.loads(calibration_path().read_text())
        entry = data["renderers"][renderer_name]
        if data.get("version") != CALIBRATION_VERSION or set(entry["constants"]) != set(FAMILIES):
            return None
        return CostModel(renderer_name, {k: [float(v) for v in entry["constants"][k]] for k in FAMILIES},
                         float(entry.get("seconds", 0.0)))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def save_model(model: CostModel) -> None:
    path = calibration_path()
    try:
        data = json.loads(path.read_text())
        if data.get("version") != CALIBRATION_VERSION:
            raise ValueError
    except (OSError, ValueError):
        data = {"version": CALIBRATION_VERSION, "renderers": {}}
    data["renderers"][model.renderer] = {"constants": model.constants, "seconds": round(model.seconds, 2)}
    write_atomically(path, (json.dumps(data, indent=2) + "\n").encode())


@dataclass(frozen=True, slots=True)
class Candidate:
    method: str
    predicted_ms: float | None  # None where it does not qualify
    error: str  # why its error is within E, or why it was left out


@dataclass(frozen=True, slots=True)
class Choice:
    method: str
    max_error: float
    predicted_ms: float
    reason: str
    considered: tuple[Candidate, ...] = field(default=())
    calibrated: bool = True  # False: picked with FALLBACK's constants (or without a model: see reason)
    checked: str = ""  # a uniform mesh's pick: the vertex.mesh_key of the frame its check passed for
    budget: float = 0.0  # the budget its guarantee was worked out with (whole_budget)

    def explain(self) -> str:
        lines = [f"auto:max_error={self.max_error:g} picked {self.method}: {self.reason}"]
        for c in self.considered:
            cost = "-" if c.predicted_ms is None else f"{c.predicted_ms:.1f} ms"
            lines.append(f"  {c.method:<34} {cost:>10}  {c.error}")
        return "\n".join(lines)


def choose(scene: Scene, frame: FrameInputs, max_error: float, model: CostModel,
           interactive: bool = False) -> Choice:
    """The cheapest candidate for this scene, view and size whose error is within max_error. interactive (the
    editor): the view and the lights change under the user's hand, so the adaptive mesh's re-check counts every
    frame (adaptive_workload), moving lights or not."""
    nearest = rounds_to_nearest(model.renderer)
    options = candidates(max_error, nearest)
    if len(options) == 1:
        family, method, why = options[0]
        return Choice(method, max_error, 0.0, why, (Candidate(method, None, why),))
    if not model.calibrated and not is_llvmpipe(model.renderer):
        # FALLBACK's constants are llvmpipe's: on another GL they would weigh CPU binning against a far faster GPU
        method = AutoMethod.interim(len(frame.lights), max_error)
        why = (f"not calibrated on this GL ({model.renderer}): {method}, the safe choice for "
               f"{len(frame.lights)} lights; `lighteditor bench --calibrate` measures this GL")
        return Choice(method, max_error, 0.0, why, (Candidate(method, None, why),), calibrated=False)
    budget = whole_budget(max_error, nearest)
    sample = SceneSample.of(scene, frame)
    n = len(frame.lights)
    considered = []
    known: dict[str, Workload] = {}
    uniform = [(method, why) for _, method, why in options if uniform_cells(method)]
    for family, method, why in options:
        if uniform_cells(method):
            continue  # weighed below, against the cheapest of the others
        if family == "adaptive":
            if not 0 < n <= VERTEX_LIGHT_LIMIT:
                considered.append(Candidate(method, None, f"left out: {n} lights (the CPU builds its mesh; at most "
                                                          f"{VERTEX_LIGHT_LIMIT})"))
                continue
            from lighteditor.adaptive_mesh import build_mesh
            from lighteditor.gpu.vertex import frozen_lights

            t0 = time.perf_counter()
            mesh = build_mesh(scene, frozen_lights(frame), 0.0, budget)
            mesh_ms = 1000 * (time.perf_counter() - t0)
            if not mesh.met:
                considered.append(Candidate(method, None, f"left out: its mesh cannot meet {budget:g} steps (its "
                                                          f"worst triangle's bound is {mesh.worst_steps:.1f} at "
                                                          "its cap)"))
                continue
            work = adaptive_workload(scene, frame, sample, mesh, mesh_ms, budget, model, interactive)
        else:
            work = family_workload(family, scene, frame, sample, budget, known)
        considered.append(Candidate(method, model.predict(family, work), f"{why}; {work.note}"))
    cheapest = min((c.predicted_ms for c in considered if c.predicted_ms is not None), default=math.inf)
    weighed, checked = weigh_uniform(scene, frame, sample, budget, model, uniform, cheapest,
                                     scene.has_motion or interactive)
    considered += weighed
    best = min((c for c in considered if c.predicted_ms is not None), key=lambda c: c.predicted_ms)
    others = sorted(c.predicted_ms for c in considered if c.predicted_ms is not None and c is not best)
    margin = f"; next {others[0]:.1f} ms" if others else ""
    reason = (f"{best.error}; predicted {best.predicted_ms:.1f} ms{margin} ({n} lights, "
              f"{sample.pixels / 1e3:.0f}k ground pixels)")
    if not model.calibrated:
        reason += "; default constants: `lighteditor bench --calibrate` measures this GL"
    return Choice(best.method, max_error, best.predicted_ms, reason, tuple(considered), model.calibrated,
                  checked if uniform_cells(best.method) else "", budget)


def adaptive_workload(scene: Scene, frame: FrameInputs, sample: SceneSample, mesh: AdaptiveMesh, mesh_ms: float,
                      budget: float, model: CostModel, interactive: bool) -> Workload:
    """The adaptive mesh's frame: drawing it (its vertices read their light), and where the lights move or the
    view changes (the editor) its re-check every frame (lighteditor.gpu.mesh_check: the lattice's light and the
    triangles' bounds on the GPU, at forward's cost per evaluation (PLAIN_COST of it for a material without a
    highlight), BOUND_EVALUATIONS a triangle; the feature rule measured here) and a rebuild when it fails: once
    in as many frames as it still holds for, looking REBUILD_HORIZONS ahead."""
    if not (scene.has_motion or interactive):
        return Workload(sample.pixels, mesh.vertex_count, 0.0, f"{mesh.vertex_count} vertices, built once")
    from lighteditor.adaptive_mesh import LATTICE, _Lighting, feature_cells, feature_split, leaf_levels, triangle_bounds
    from lighteditor.gpu.frame import frozen_lights
    from lighteditor.gpu.mesh_check import Lattice, moving

    lattice = Lattice.of(mesh, scene.ground.size)
    splittable = mesh.splittable
    rows = moving(frame.lights)
    checked = frozen_lights(frame) if interactive else frozen_lights(frame).subset(rows)
    levels = leaf_levels(mesh.cells)  # once per mesh in the re-check
    t0 = time.perf_counter()
    feature_cells(scene, checked, 0.0, levels, mesh.grid)  # as MeshLighting.holds_features, a frame
    check_ms = 1000.0 * (time.perf_counter() - t0)
    # the lattice's passes leave out the point lights' highlight where there is none (the sun keeps its own)
    highlight = 1.0 if scene.material.has_highlight else PLAIN_COST
    evaluated = len(frame.lights) * highlight + 1.0 if interactive else float(rows.sum()) * highlight
    check_ms += model.constants["forward"][2] * 1e-6 * (len(lattice.local) * evaluated
                                                         + len(mesh.triangles) * BOUND_EVALUATIONS)
    every = 1
    for seconds, frames in REBUILD_HORIZONS:
        later = frozen_lights(frame_inputs(scene, frame.lights, frame.size, frame.time + seconds))
        if (feature_split(scene, later, 0.0, mesh.cells, mesh.grid) & splittable).any() or float(
                triangle_bounds(_Lighting(scene, later, 0.0, mesh.grid * LATTICE), mesh.triangles).max()) \
                > budget * STEP_8BIT:
            break
        every = frames
    rebuilt = (f"rebuilt about once in {every} frames ({mesh_ms:.0f} ms)" if every > 1
               else f"rebuilt every frame ({mesh_ms:.0f} ms): it no longer holds {REBUILD_HORIZONS[0][0]:g} s later")
    return Workload(sample.pixels, mesh.vertex_count, check_ms + mesh_ms / every,
                    f"{mesh.vertex_count} vertices, {len(lattice.local)} lattice points re-checked every frame "
                    f"({check_ms:.1f} ms), {rebuilt}")


def weigh_uniform(scene: Scene, frame: FrameInputs, sample: SceneSample, budget: float, model: CostModel,
                  uniform: list[tuple[str, str]], cheapest: float,
                  rechecked: bool) -> tuple[list[Candidate], str]:
    """The uniform meshes (method, why), coarsest first: each is checked (check_uniform's bound on every drawn
    triangle) unless drawing it alone is predicted no cheaper than `cheapest`; the first that passes is
    weighed, the finer ones cost more and are not. rechecked (moving lights, the editor): its check is paid
    every frame. Also the mesh key of the frame the pass was for ("" if none passed)."""
    from lighteditor.adaptive_mesh import UniformChecker
    from lighteditor.gpu.vertex import frozen_lights, mesh_key

    n = len(frame.lights)
    if not 0 < n <= VERTEX_LIGHT_LIMIT:
        return [Candidate(m, None, f"left out: {n} lights (the CPU checks its mesh; at most {VERTEX_LIGHT_LIMIT})")
                for m, _ in uniform], ""
    out: list[Candidate] = []
    checker: UniformChecker | None = None
    passed, checking_ms = 0, 0.0
    for method, why in uniform:
        cells = uniform_cells(method)
        work = Workload(sample.pixels, (cells + 1) ** 2 * (n + 1.0))
        drawing = model.predict("vertex", work)
        if passed:
            out.append(Candidate(method, None, f"not checked: cells={passed} passed, and finer costs more"))
            continue
        if drawing >= cheapest:
            out.append(Candidate(method, None, f"not checked: drawing it is predicted {drawing:.1f} ms, no "
                                               f"cheaper than {cheapest:.1f} ms"))
            continue
        t0 = time.perf_counter()
        checker = checker or UniformChecker(scene, frozen_lights(frame), 0.0, max(UNIFORM_CELLS))
        check = checker.check(cells, budget)
        checking_ms += 1000 * (time.perf_counter() - t0)  # the ladder so far: about what one re-check costs
        if not check.met:
            failed = ("a cell holding a light's foot or highlight is wider than the light is high" if check.narrow
                      else f"its worst drawn triangle's bound is {check.worst_steps:.2f} steps")
            out.append(Candidate(method, None, f"left out: {failed} (over {budget:g})"))
            continue
        passed = cells
        cost = model.predict("vertex", replace(work, cpu_ms=checking_ms if rechecked else 0.0))
        when = f"re-checked every frame ({checking_ms:.0f} ms)" if rechecked else f"checked once ({checking_ms:.0f} ms)"
        out.append(Candidate(method, cost, f"{why}: worst {check.worst_steps:.2f}; {(cells + 1) ** 2} vertices, "
                                           + when))
    key = mesh_key(scene, frame, ("cells", passed, budget)) if passed else ""
    return out, key


def _choose_safely(key: str, scene: Scene, frame: FrameInputs, max_error: float, model: CostModel,
                   lights: int) -> tuple[str, Choice]:
    """choose() in the editor's background worker (plain data: a scene copy, the frame's arrays, the model), with
    the key it is made for: a failure there becomes the interim pick with its reason (the window goes on
    drawing; the status bar and `-v` say why). Any other exception the worker logs and says once."""
    try:
        return key, choose(scene, frame, max_error, model, interactive=True)
    except (ArithmeticError, MemoryError, ValueError) as error:
        method = AutoMethod.interim(lights, max_error)
        return key, Choice(method, max_error, 0.0, f"choosing failed ({error}): {method}, the safe choice",
                           calibrated=model.calibrated)


@lru_cache(maxsize=64)
def _options(method: str, camera_relative: bool) -> RenderOptions:
    """A pick's options, parsed once (auto draws with them every frame)."""
    return replace(RenderOptions.parse(method), camera_relative=camera_relative)


def choice_key(scene: Scene, frame: FrameInputs, max_error: float) -> str:
    """What a choice depends on: not where the lights are (moving lights keep the pick), but how many, how
    bright and how far they reach, and the view, the material and the size."""
    return digest(frame.lights.shading(), (frame.size, max_error, scene.camera, scene.material, scene.ground.origin,
                                           scene.ground.size, scene.has_motion))


class AutoMethod(Method):
    """Draws with the pick of choose(). Where this GL has no cached constants it uses FALLBACK's (never a
    stall of seconds in a first render or the editor), unless calibrate_if_missing (the bench) is set."""

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        self.background = False  # the editor: remake the choice off the UI thread, keep drawing the last
        self.calibrate_if_missing = False
        self.last_choice: Choice | None = None
        self.fell_back = False  # the last frame drew the safe pick: the picked mesh missed E there
        self._rechecked: tuple[str, bool] | None = None  # a uniform pick's last re-check: (mesh key, passed)
        self._key: str | None = None
        self._model: CostModel | None = None
        # The editor's background worker (lighteditor.background): the newest choice wins
        self._worker: Latest[tuple[str, Choice]] = Latest("auto")
        self._asked: str | None = None  # the key of the choice asked of the worker last
        self.hold = False  # the editor: a value or the view is being dragged; no new choice until it stops
        self.choosing = False  # a new choice is wanted (held, or worked out): the last pick draws meanwhile

    def forget(self) -> None:
        """Drop the model and the choice: the next frame reads the cache again and chooses afresh."""
        self._model, self.last_choice, self._key, self._asked = None, None, None, None
        self._worker.drop()  # a choice under way was made with what is forgotten
        self._rechecked = None

    def model(self) -> CostModel:
        if self._model is None:
            from lighteditor.gpu.context import renderer_name

            name = renderer_name(self.gpu.ctx)
            self._model = load_model(name)
            if self._model is None and self.calibrate_if_missing:
                self._model = calibrate(self.gpu.ctx, name)
                save_model(self._model)
            elif self._model is None:
                self._model = CostModel(name, {k: list(v) for k, v in FALLBACK.items()}, calibrated=False)
        return self._model

    def choice(self, scene: Scene, frame: FrameInputs, max_error: float) -> Choice | None:
        """The pick for this frame; in the background mode None until the first one is ready."""
        key = choice_key(scene, frame, max_error)
        if key == self._key and self.last_choice is not None:
            self.choosing = False
            return self.last_choice
        model = self.model()
        if not self.background:
            self.last_choice, self._key = choose(scene, frame, max_error, model), key
            return self.last_choice
        if self._take_pending() == key:
            self.choosing = False
            return self.last_choice
        self.choosing = True
        # The hand stops before the editor chooses: none while a value or the view is dragged (each would be
        # stale a frame later), one when it stops; a key whose choice failed is not asked again.
        if not self.hold and not self._worker.busy and key != self._asked:
            self._asked = key
            self._worker.submit(_choose_safely, key, scene.copy(), frame, max_error, model, len(frame.lights))
        return self.last_choice  # the previous pick until the new one is ready

    @staticmethod
    def interim(lights: int, max_error: float = 1.0) -> str:
        """What draws while the first pick is worked out: forward (exact) for a few hundred lights, beyond that
        culled under the budget (within E too, where forward would take seconds a frame; the budget that holds on
        any GL, since this is also the pick where the GL is unknown)."""
        if lights <= INTERIM_FORWARD_LIGHTS or max_error < 1.0:
            return "forward"
        return RenderOptions.of("culled", budget=whole_budget(max_error, nearest=False)).label()

    def poll(self) -> str | None:
        """Take a background choice that has finished; the current pick (None while the first is worked out).
        The editor calls it every frame and redraws when the answer changes."""
        self._take_pending()
        return None if self.last_choice is None else self.last_choice.method

    def _take_pending(self) -> str | None:
        """Take a finished background choice (the key it was made for), or None."""
        found = self._worker.poll()
        if found is None:
            return None
        self._key, self.last_choice = found
        return self._key

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        choice = self.choice(scene, frame, options.max_error)
        target.use()  # a first calibration drew elsewhere
        target.viewport = (0, 0, *frame.size)
        method = self.interim(len(frame.lights), options.max_error) if choice is None else choice.method
        picked = _options(method, options.camera_relative)
        safe = _options(self.interim(len(frame.lights), options.max_error), options.camera_relative)
        self.fell_back = False
        if choice is not None and uniform_cells(method) and not self._uniform_holds(scene, frame, choice):
            # The lights, the time or the eye moved where the checked uniform mesh misses E: this frame with what
            # is safe, and choose again next frame.
            self._key, self._asked, self.fell_back, picked = None, None, True, safe
        self.methods(picked.method).draw(scene, frame, target, picked)
        if picked.method == "vertex" and picked.max_error > 0.0:
            mesh = self.methods("vertex").last_mesh
            if mesh is not None and not mesh.met:
                # The lights moved where the mesh cannot meet E: this frame again with what is safe, and
                # choose again next frame.
                self._key, self.fell_back = None, True
                self.methods(safe.method).draw(scene, frame, target, safe)

    def _uniform_holds(self, scene: Scene, frame: FrameInputs, choice: Choice) -> bool:
        """Whether the picked uniform mesh's check passes for this frame's lights and eye (checked again only
        when they differ from the choice's or the last re-check's)."""
        from lighteditor.adaptive_mesh import check_uniform
        from lighteditor.gpu.vertex import frozen_lights, mesh_key

        cells, budget = uniform_cells(choice.method), choice.budget
        key = mesh_key(scene, frame, ("cells", cells, budget))
        if key == choice.checked:
            return True
        if self._rechecked is None or self._rechecked[0] != key:
            self._rechecked = (key, check_uniform(scene, frozen_lights(frame), 0.0, cells, budget).met)
        return self._rechecked[1]

    def release(self) -> None:
        self._worker.drop()
        self._worker.join()
