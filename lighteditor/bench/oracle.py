"""The bench's judgement of auto: per scene, the fastest measured setting that met E in the same run (the
oracle), auto's pick, its measured time and error, and the culled budget's work efficiency.

Every scene of the bench (the light fields, the spread fields, grid64, the tutorial, studio and torches presets,
seeded random scenes) is timed with each of the plan's oracle methods, every candidate auto weighs (the uniform
meshes of its ladder among them), and auto; a setting meets E where its worst error is at most E, measured at the
timing size for scenes of up to FULL_SIZE_LIGHTS lights (at the accuracy size beyond: the reference costs a pass
per light). Work efficiency: pixel-light evaluations culled at budget B does at the timing size, against the fewest
a method that skips must do with the same bounds (at each of a few hundred sampled ground pixels, the lights left
after skipping smallest first there alone): below 1 where culled's approximation of far lights does better than any
skipping.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np

from lighteditor.maths.budget import DEFAULT_BUDGET, pixel_minimum
from lighteditor.maths.reference import ground_hits, render_reference
from lighteditor.scene.generate import random_scene
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

PRESETS = ("tutorial20", "studio", "torches")
EFFICIENCY_SAMPLES = 300
BIG = 2000  # lights: beyond this forward and deferred are not timed (an order of magnitude slower than culled)
FULL_SIZE_LIGHTS = 64  # up to this many lights the oracle measures errors at the timing size
DEFERRED_BUDGET_LIMIT = 128  # lights: beyond this deferred under a budget is not timed
QUICK_ROUND_S = 0.5  # a round of frames quicker than this: QUICK_ROUNDS of them (the means steady)
METHOD_TIME_OFFSET = 1e-3  # seconds between two methods' frames (time_together)
QUICK_ROUNDS = 15
# The oracle compares a frame's time: auto is asked for a job long enough that its frames, not what it prepares
# once, decide (bench --choice's longest job: BenchPlan.oracle_job_frames). Asked for a still, it rightly picks
# forward wherever preparing a faster method costs more than the one frame saves.


@dataclass(slots=True)
class OracleRow:
    scene: str
    lights: int
    oracle: str
    oracle_ms: float
    oracle_max: int
    auto_pick: str
    auto_ms: float
    auto_max: int
    auto_predicted_ms: float
    guaranteed: str  # the fastest measured of the settings auto may draw here (guaranteed_here) that met E
    guaranteed_ms: float
    efficiency: float | None  # culled at the default budget: evaluations done / the least needed
    done_per_pixel: float | None
    least_per_pixel: float | None

    @property
    def ratio(self) -> float:
        return self.auto_ms / self.oracle_ms

    @property
    def guaranteed_ratio(self) -> float:
        return self.auto_ms / self.guaranteed_ms


def oracle_scenes(plan) -> list[tuple[str, Scene]]:  # noqa: ANN001 - a BenchPlan
    from lighteditor.bench.plan import bench_scenes, spread_field

    scenes = bench_scenes(plan)
    scenes += [(f"spread-{n}", spread_field(n)) for n in plan.scaling_counts]
    scenes += [(name, load_preset(presets_dir() / f"{name}.json")) for name in plan.oracle_presets]
    for seed in range(plan.random_scenes):
        scenes.append((f"random-{seed}", random_scene(np.random.default_rng(1000 + seed), textured=True,
                                                      max_lights=64)))
    return scenes


def efficiency(renderer, plan, scene: Scene, lights: LightTable) -> tuple[float, float, float]:  # noqa: ANN001
    """(done / least, done per ground pixel, least per ground pixel) for culled at the default budget."""
    from lighteditor.gpu.culled import bound_inputs, frame_budget
    from lighteditor.gpu.frame import frame_inputs

    size = plan.timing_size
    frame = frame_inputs(scene, lights, size, 0.0)
    bins = frame_budget(scene, frame, DEFAULT_BUDGET, 16, approximate=True).bins
    hits = ground_hits(scene, size)
    if not len(hits.points):
        return 1.0, 0.0, 0.0
    done = bins.lights_per_pixel(size)[hits.mask]
    pick = np.linspace(0, len(hits.points) - 1, min(EFFICIENCY_SAMPLES, len(hits.points))).astype(int)
    least = pixel_minimum(bound_inputs(scene, frame), hits.points[pick] - frame.origin, DEFAULT_BUDGET)
    done_mean, least_mean = float(done.mean()), float(least.mean())
    return (done_mean / least_mean if least_mean > 0 else float("inf") if done_mean else 1.0), done_mean, least_mean


def oracle_methods(plan, lights: int, nearest: bool = True) -> list[str]:  # noqa: ANN001 - a BenchPlan
    """The plan's oracle methods and every candidate auto weighs (nearest: as on a GL that rounds to nearest,
    auto.whole_budget), less what costs far too much at this count."""
    from lighteditor.gpu.auto import VERTEX_LIGHT_LIMIT, candidates

    methods = list(dict.fromkeys([*plan.oracle_methods, *(m for _, m, _ in candidates(plan.max_error, nearest))]))
    out = []
    for method in methods:
        family = method.partition(":")[0]
        if lights > BIG and family in ("forward", "deferred"):
            continue
        if lights > DEFERRED_BUDGET_LIMIT and family == "deferred" and "eps=" not in method:
            continue  # under a budget its volumes reach far: minutes a frame on llvmpipe
        if family == "vertex" and method not in plan.oracle_methods and not 0 < lights <= VERTEX_LIGHT_LIMIT:
            continue  # auto's meshes (adaptive, uniform) beyond its limit: the CPU builds or checks them
        out.append(method)
    return out


def time_together(renderer, plan, methods: list[str], name: str, scene: Scene,  # noqa: ANN001
                  lights: LightTable, own: dict | None = None) -> list:
    """Each method's mean frame time (and median CPU time), the methods taking turns frame by frame (so that the
    machine's load drifts alike over all of them), each round starting one method later (a frame right after a
    CPU-heavy one, such as a mesh rebuilt by numpy, runs slower); more rounds where a round is quick. Frames
    advance time as time_case's do."""
    from lighteditor.bench.records import Row
    from lighteditor.gpu.options import RenderOptions

    options = [RenderOptions.parse(m) for m in methods]
    # own: a renderer of its own for a method (auto's: it draws with a method also timed here, and one renderer's
    # vertex method keeps one mesh, so a rebuild in one's frame made the other's next frame a cheap re-check)
    renderers = [(own or {}).get(m, renderer) for m in methods]
    target = renderer.offscreen_target(plan.timing_size, linear=False)
    frames = [0] * len(methods)
    times: list[list[float]] = [[] for _ in methods]
    cpu: list[list[float]] = [[] for _ in methods]  # until the draw call returned, as time_case's cpu_ms

    def frame(i: int) -> float:
        frames[i] += 1
        t0 = time.perf_counter()
        # Each method at times of its own, as if alone: no two draw the very same frame.
        renderers[i].draw(scene, target, frames[i] / 60.0 + i * METHOD_TIME_OFFSET, options[i], lights)
        t1 = time.perf_counter()
        renderer.ctx.finish()
        cpu[i].append(1000.0 * (t1 - t0))
        return 1000.0 * (time.perf_counter() - t0)

    for i in range(len(methods)):
        for _ in range(plan.warmup):
            frame(i)
    rounds = plan.repetitions
    done = 0
    while done < rounds:
        started = time.perf_counter()
        for k in range(len(methods)):  # each round starts one later: none always follows the heaviest
            i = (k + done) % len(methods)
            times[i].append(frame(i))
        done += 1
        if done == 1 and time.perf_counter() - started < QUICK_ROUND_S:
            rounds = max(rounds, QUICK_ROUNDS)
    width, height = plan.timing_size
    # The mean, not the median: a clip costs a frame's average, and a median hides a frame that is dear once in
    # a few (an adaptive mesh rebuilt every 5 frames at 0.8 s each looked like its cheap frames, 9 ms).
    return [Row(o.label(), name, len(lights), f"{width}x{height}", statistics.fmean(t),
                statistics.median(c[plan.warmup:]), len(t)) for o, t, c in zip(options, times, cpu, strict=True)]


@dataclass(frozen=True, slots=True)
class JobTiming:
    mean_ms: float  # the job's mean frame, its first (a choice's, a mesh's build) included
    meshes_built: int  # adaptive meshes built over the job (1 where the first held throughout)


def job_mean_ms(ctx, plan, scene: Scene, lights: LightTable, method: str, frames: int) -> JobTiming:  # noqa: ANN001
    """A job's `frames` frames in a row at 60 a second on a renderer of its own, its programs compiled first on
    another scene (as a process has them by its first frame); auto is asked to choose for that job. A moving
    scene's adaptive mesh is rebuilt as often as its lights leave it, which a few frames near t = 0 do not show
    (random-2 at 1280x720: 4.1 ms a frame over the oracle's rounds, 17.4 ms over 600 frames)."""
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.gpu.renderer import Renderer
    from lighteditor.scene.generate import light_field

    own = Renderer(ctx)
    try:
        options = RenderOptions.parse(method)
        own.render(light_field(2), (32, 18), 0.0, options)
        if options.method == "auto":
            own.method("auto").forget()
            own.method("auto").horizon = frames
        vertex = own.method("vertex")
        built = vertex.built
        target = own.offscreen_target(plan.timing_size, linear=False)
        started = time.perf_counter()
        for k in range(frames):
            own.draw(scene, target, k / 60.0, options, lights)
        ctx.finish()
        return JobTiming(1000.0 * (time.perf_counter() - started) / frames, vertex.built - built)
    finally:
        own.release()


def is_adaptive(method: str) -> bool:
    """Whether the method string is the adaptive mesh (vertex with max_error, not a uniform cells=K)."""
    from lighteditor.gpu.options import RenderOptions

    options = RenderOptions.parse(method)
    return options.method == "vertex" and options.max_error > 0.0


def guaranteed_here(method: str, scene: Scene, lights: LightTable, max_error: float, nearest: bool) -> bool:
    """Whether auto may draw `method` on this scene: one of its candidates, a mesh only up to VERTEX_LIGHT_LIMIT
    lights (auto builds and checks meshes on the CPU: beyond, it leaves them out) and a uniform mesh only where
    its check passes, at t = 0 as auto checks it (a picked uniform mesh is checked again each frame its lights
    move). The oracle's other settings (eps, budgets above E's) meet E only as measured."""
    from lighteditor.gpu.auto import VERTEX_LIGHT_LIMIT, candidates, uniform_cells, whole_budget
    from lighteditor.maths.adaptive_mesh import check_uniform

    families = {m: f for f, m, _ in candidates(max_error, nearest)}
    if method not in families:
        return False
    if families[method] in ("vertex", "adaptive") and not 0 < len(lights) <= VERTEX_LIGHT_LIMIT:
        return False
    cells = uniform_cells(method)
    return not cells or check_uniform(scene, lights, 0.0, cells, whole_budget(max_error, nearest)).met


def measure_oracle(renderer, plan, flip, results, bar, time_case, accuracy_case,  # noqa: ANN001
                   only: list[str] | None = None) -> None:
    """bench.measure's objects and its two case functions (passed in: measure calls this, no import cycle);
    only: these scenes (`bench --oracle`), else all."""

    from lighteditor.gpu.auto import rounds_to_nearest
    from lighteditor.gpu.context import renderer_name
    from lighteditor.gpu.renderer import Renderer

    auto_label = f"auto:max_error={plan.max_error:g}"
    nearest = rounds_to_nearest(renderer_name(renderer.ctx))  # auto's candidates on this GL
    auto_method = renderer.method("auto")
    auto_method.calibrate_if_missing = True
    try:
        auto_method.model()  # calibrate first (or load the cache), not inside a timing
    finally:
        auto_method.calibrate_if_missing = False  # the renderer is the process's: a later render must not stall on it
    auto_renderer = Renderer(renderer.ctx)  # auto as if alone (time_together's `own`)
    auto_renderer.method("auto").horizon = plan.oracle_job_frames
    try:
        _measure_scenes(renderer, auto_renderer, plan, flip, results, bar, accuracy_case, only, auto_label, nearest)
    finally:
        auto_renderer.release()


def _measure_scenes(renderer, auto_renderer, plan, flip, results, bar, accuracy_case,  # noqa: ANN001
                    only: list[str] | None, auto_label: str, nearest: bool) -> None:
    from dataclasses import replace

    for name, scene in oracle_scenes(plan):
        if only is not None and name not in only:
            continue
        lights = LightTable.from_scene(scene)
        # Judged at the size it is timed at where the reference is affordable (a coarse mesh's worst error
        # can fall between the pixels of a smaller image), else at the accuracy size (at 160x90 eps = 0.002 passed
        # as 1 step on the 4096-light field, 2 steps at 320x180).
        accuracy_size = plan.timing_size if len(lights) <= FULL_SIZE_LIGHTS else plan.accuracy_size
        accuracy_plan = replace(plan, accuracy_size=accuracy_size)
        reference = render_reference(scene, accuracy_plan.accuracy_size)
        methods = oracle_methods(plan, len(lights), nearest)
        bar.set_postfix_str(f"oracle: {len(methods)} methods and auto on {name}")
        *measured, auto = time_together(renderer, plan, [*methods, auto_label], name, scene, lights,
                                        own={auto_label: auto_renderer})
        choice = auto_renderer.method("auto").last_choice
        if scene.has_motion:
            # an adaptive mesh over the job auto is asked about, its rebuilds counted; auto too where it draws one
            for row in [*measured, auto]:
                drawn = choice.method if row is auto else row.method
                if is_adaptive(drawn):
                    row.median_ms = job_mean_ms(renderer.ctx, plan, scene, lights, row.method,
                                                plan.oracle_job_frames).mean_ms
        for row in measured:
            results.together[(row.method, name)] = row.median_ms
            accuracy_case(renderer, accuracy_plan, row, scene, lights, reference, flip)
            known = results.find(row.method, name)
            if known is None:
                results.rows.append(row)
            elif known.max_steps is None:  # timed only there (the spread fields): its accuracy is this one's
                for attribute in ("accuracy_size", "rmse_steps", "max_steps", "within_one", "mean_flip",
                                  "non_finite"):
                    setattr(known, attribute, getattr(row, attribute))
        picked = replace(auto, method=choice.method)
        accuracy_case(renderer, accuracy_plan, picked, scene, lights, reference, flip)
        auto.rmse_steps, auto.max_steps, auto.within_one = picked.rmse_steps, picked.max_steps, picked.within_one
        auto.mean_flip, auto.non_finite, auto.accuracy_size = picked.mean_flip, picked.non_finite, picked.accuracy_size
        auto.method = "auto"  # one series in the chart: auto's picks, marked on the Pareto front
        results.rows.append(auto)
        met = [r for r in measured if r.max_steps is not None and r.max_steps <= plan.max_error]
        best = min(met, key=lambda r: r.median_ms) if met else picked
        sure = min((r for r in met if guaranteed_here(r.method, scene, lights, plan.max_error, nearest)),
                   key=lambda r: r.median_ms, default=picked)
        auto_ms, sure_ms = _side_by_side(renderer, auto_renderer, plan, name, scene, lights, auto_label, auto, sure,
                                         choice.method)
        eff, done, least = efficiency(renderer, plan, scene, lights)
        results.oracle.append(OracleRow(name, len(lights), best.method, best.median_ms, best.max_steps or 0,
                                        choice.method, auto_ms, auto.max_steps or 0, choice.predicted_ms,
                                        sure.method, sure_ms, eff, done, least))
        bar.update()


def _side_by_side(renderer, auto_renderer, plan, name: str, scene: Scene, lights: LightTable,  # noqa: ANN001
                  auto_label: str, auto, sure, drawn: str) -> tuple[float, float]:  # noqa: ANN001 - Rows
    """auto's frame and that of the fastest setting it may draw, timed again with only the two drawing in turns,
    each on a renderer of its own: among a dozen methods sharing one renderer, auto's own renderer (its textures and
    buffers evicted by theirs) drew tutorial20's 3 ms forward frame 1.28 times slower than forward did. Where
    either draws a moving scene's adaptive mesh, the job means already taken stand."""
    from lighteditor.gpu.renderer import Renderer

    if scene.has_motion and (is_adaptive(drawn) or is_adaptive(sure.method)):
        return auto.median_ms, sure.median_ms
    own = Renderer(renderer.ctx)
    try:
        again_sure, again_auto = time_together(renderer, plan, [sure.method, auto_label], name, scene, lights,
                                               own={sure.method: own, auto_label: auto_renderer})
    finally:
        own.release()
    return again_auto.median_ms, again_sure.median_ms


def oracle_table(rows: list[OracleRow], max_error: float) -> list[str]:
    lines = [f"| scene | lights | oracle (fastest that met E = {max_error:g}) | mean ms | max | auto's pick "
             "| mean ms | max | auto / oracle | predicted ms | fastest guaranteed that met E | ms | auto / it "
             "| culled budget: evaluations per pixel (skip-only least) | efficiency |",
             "|---|---:|---|---:|---:|---|---:|---:|---:|---:|---|---:|---:|---:|---:|"]
    for r in rows:
        work = "-" if r.done_per_pixel is None else f"{r.done_per_pixel:.1f} ({r.least_per_pixel:.1f})"
        eff = "-" if r.efficiency is None else f"{r.efficiency:.2f}"
        lines.append(f"| {r.scene} | {r.lights} | {r.oracle} | {r.oracle_ms:.1f} | {r.oracle_max} | {r.auto_pick} "
                     f"| {r.auto_ms:.1f} | {r.auto_max} | {r.ratio:.2f} | {r.auto_predicted_ms:.1f} "
                     f"| {r.guaranteed} | {r.guaranteed_ms:.1f} | {r.guaranteed_ratio:.2f} | {work} | {eff} |")
    return lines


def oracle_targets(results) -> list[tuple[str, str, bool]]:  # noqa: ANN001 - Results
    rows = results.oracle
    if not rows:
        return []
    plan = results.plan
    worst = max(rows, key=lambda r: r.auto_max)
    slowest = max(rows, key=lambda r: r.ratio)
    sure = max(rows, key=lambda r: r.guaranteed_ratio)
    # The target is held against the settings auto may draw: the fastest setting that met E as measured can be one
    # whose error nothing bounds (random-2's vertex:cells=64 is 2 steps off over a plain 82% grey ground; see
    # docs/methods.md, "auto against the oracle"), so it is shown beside, not aimed at.
    out = [(f"auto never exceeds E = {plan.max_error:g} (max error, every bench scene)",
            f"{worst.auto_max} steps (worst: {worst.scene})", worst.auto_max <= plan.max_error),
           (f"auto (choosing for a job of {plan.oracle_job_frames} frames) within 1.25x of the fastest setting it may "
            "draw (its error guaranteed on the scene) that met E, every bench scene",
            f"{sure.guaranteed_ratio:.2f}x at worst ({sure.scene}: {sure.auto_pick} {sure.auto_ms:.0f} ms vs "
            f"{sure.guaranteed} {sure.guaranteed_ms:.0f} ms)", sure.guaranteed_ratio <= 1.25),
           ("for comparison: auto within 1.25x of the oracle (the fastest setting that met E as measured, guaranteed "
            "or not)", f"{slowest.ratio:.2f}x at worst ({slowest.scene}: {slowest.auto_pick} {slowest.auto_ms:.0f} "
            f"ms vs {slowest.oracle} {slowest.oracle_ms:.0f} ms)", slowest.ratio <= 1.25)]
    # Where a pixel needs less than one light the ratio measures the tile's granularity, not the budget's work.
    effs = [r for r in rows if r.efficiency is not None and (r.least_per_pixel or 0.0) >= 1.0]
    if effs:
        worst_eff = max(effs, key=lambda r: r.efficiency)
        out.append(("culled budget work efficiency within 2x (evaluations done / least needed, scenes where a "
                    "pixel needs at least one light)", f"{worst_eff.efficiency:.2f}x at worst ({worst_eff.scene})",
                    worst_eff.efficiency <= 2.0))
    return out
