"""`lighteditor bench --choice`: auto's whole job, choosing included, against the best pinned method's, for jobs of
1, 60 and 600 frames on the bench's scenes, all measured in one run.

A job's time is its first frame (the preparation: a binning, a mesh build, auto's choice) plus the frames after it
at their steady time: first + (N - 1) x steady, the first the least of the scene's rounds (for a still where forward is
pinned, auto's is forward's least plus the median difference of pairs of the two timed in turns), the steady the median.
Each first frame is drawn by a renderer that has drawn nothing of that scene (its programs compiled beforehand on
another scene, as a process's first frame has them after its start); the steady frames of all of a scene's renderers
take turns frame by frame (a moving scene's as the mean of a second of frames in a row, so that a mesh's rebuilds
count as often as they come). The pinned methods are auto's candidates whose error is within E by their guarantee
(for a uniform mesh: where its check passes on the scene, as auto would check it); the best is the least whole job
among them at each N. auto is measured afresh for each N: the frame count is part of its choice. numba's kernels are
loaded before anything is timed, and their load, measured in a fresh process, is added to the first frame of every
job that needs them (every pinned method but forward; auto where it prepared anything or picked another), as a
command pays it.
"""

from __future__ import annotations

import gc
import statistics
import time
from dataclasses import dataclass

import moderngl

from lighteditor.scene.generate import light_field, random_scene
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

JOBS = (1, 60, 600)
SIZE = (960, 600)
STEADY_FRAMES = 5
# A still scene whose steady frames take a few ms is timed over five times the frames: there a late wake-up of the
# clock in five frames moves a job of 60 by a tenth
CHEAP_FRAME_MS, CHEAP_STEADY_FRAMES = 25.0, 25
MOVING_FRAMES = 30  # a second of motion: the torches' adaptive mesh is rebuilt about every 5 frames
ROUNDS = 3  # each scene measured at least three times: the least first frame, the median steady one
# A cheap scene is measured again until SCENE_SECONDS are spent, up to MAX_ROUNDS: a still of a few lights takes
# milliseconds, where one late wake-up of the clock is a ratio of 2
MAX_ROUNDS = 11
SCENE_SECONDS = 4.0
# A still whose forward first frame is under STILL_MS is timed STILL_PAIRS more times (DEAR_STILL_PAIRS where it is
# dearer), forward's and auto's in turns: auto's still is then forward's least plus the median of the pairs'
# differences (a ratio of two least samples of a few ms moved by a tenth from run to run, both drawing forward)
STILL_MS, STILL_PAIRS = 50.0, 16
DEAR_STILL_PAIRS = 4  # a dearer still (1024 lights: 1.5 s a frame, whose least of three moved by a sixth), fewer
TARGET = 1.1  # auto's whole job at most this much of the best pinned one's: the bench says "NOT met" past it
PRESETS = ("tutorial20", "tutorial20-elevated", "studio", "torches", "grid64")
FIELDS = (16, 128, 1024)
FPS = 30.0  # a frame's step in scene time: moving lights move as in a clip


@dataclass(frozen=True, slots=True)
class JobTime:
    first_ms: float
    steady_ms: float

    def job(self, frames: int) -> float:
        return self.first_ms + (frames - 1) * self.steady_ms


@dataclass(frozen=True, slots=True)
class ChoiceRow:
    scene: str
    lights: int
    frames: int
    auto_pick: str
    auto_ms: float
    best: str
    best_ms: float
    prepared: str

    @property
    def ratio(self) -> float:
        return self.auto_ms / self.best_ms


def choice_scenes() -> list[tuple[str, Scene]]:
    import numpy as np

    scenes = [(name, load_preset(presets_dir() / f"{name}.json")) for name in PRESETS]
    scenes += [(f"field-{n}", light_field(n)) for n in FIELDS]
    scenes.append(("random-0", random_scene(np.random.default_rng(1000), textured=True, max_lights=64)))
    return scenes


def _fresh_renderer(ctx: moderngl.Context, methods: list[str]):  # noqa: ANN202 - a Renderer
    """A renderer whose programs are compiled (each method drew a small other scene) and whose caches hold
    nothing of the scenes timed."""
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.gpu.renderer import Renderer

    renderer = Renderer(ctx)
    warm = light_field(2)
    for method in methods:
        renderer.render(warm, (32, 18), 0.0, RenderOptions.parse(method))
    return renderer


def _first_ms(renderer, scene: Scene, method: str) -> float:  # noqa: ANN001 - a Renderer
    from lighteditor.gpu.options import RenderOptions

    # the garbage of the renderers released before collected now, not inside a frame of a few ms (as timeit does)
    gc.collect()
    gc.disable()
    try:
        t0 = time.perf_counter()
        renderer.render(scene, SIZE, 0.0, RenderOptions.parse(method))
        return 1000.0 * (time.perf_counter() - t0)
    finally:
        gc.enable()


def _steady_ms(jobs: list[tuple[object, str]], scene: Scene) -> list[float]:
    """Each (renderer, method)'s frame after its first, the jobs taking turns frame by frame (the machine's load
    drifts alike over all of them), each round in another order: the median of STEADY_FRAMES for a still scene
    (CHEAP_STEADY_FRAMES where the slowest job's median of those is under CHEAP_FRAME_MS);
    for a moving one the mean of MOVING_FRAMES in a row, so that a mesh's rebuild every few frames (hundreds of
    ms, where the frames between take twenty) counts as often as it happens in a job."""
    from lighteditor.gpu.options import RenderOptions

    times: list[list[float]] = [[] for _ in jobs]

    def take(first: int, count: int) -> None:
        for i in range(first, count + 1):
            # each round starts elsewhere: a frame right after a CPU-heavy one (a mesh's re-check) runs slower
            start = (i * len(jobs)) // count
            for k in [*range(start, len(jobs)), *range(start)]:
                renderer, method = jobs[k]
                t0 = time.perf_counter()
                renderer.render(scene, SIZE, i / FPS, RenderOptions.parse(method))
                times[k].append(1000.0 * (time.perf_counter() - t0))

    if scene.has_motion:
        take(1, MOVING_FRAMES)
        return [statistics.fmean(t) for t in times]
    take(1, STEADY_FRAMES)
    if max(statistics.median(t) for t in times) < CHEAP_FRAME_MS:
        take(STEADY_FRAMES + 1, CHEAP_STEADY_FRAMES)
    return [statistics.median(t) for t in times]


def _pinned(scene: Scene, max_error: float) -> list[str]:
    """auto's candidates that hold E on this scene: by their guarantee, a uniform mesh where its check passes."""
    from lighteditor.gpu.choosing.guarantees import VERTEX_LIGHT_LIMIT, candidates, uniform_cells, whole_budget
    from lighteditor.maths.adaptive_mesh import check_uniform
    from lighteditor.scene.light_table import LightTable

    lights = LightTable.from_scene(scene)
    out = []
    for family, method, _ in candidates(max_error):
        if family in ("vertex", "adaptive") and not 0 < len(lights) <= VERTEX_LIGHT_LIMIT:
            continue
        if family == "deferred" and len(lights) > 128:
            continue  # minutes a frame on llvmpipe under a budget (bench.oracle's DEFERRED_BUDGET_LIMIT)
        cells = uniform_cells(method)
        if cells and not check_uniform(scene, lights, 0.0, cells, whole_budget(max_error)).met:
            continue
        out.append(method)
    return out


def _measure_scene(ctx: moderngl.Context, scene: Scene, pinned: list[str], everything: list[str],
                   auto_method: str, backwards: bool = False) -> tuple[list[JobTime], dict]:
    """One round: each pinned method's and auto's (for each job length) first and steady frames; backwards: the
    first frames in the other order (a round alternates, so that going first or last favours no one)."""
    jobs: list = [None] * (len(pinned) + len(JOBS))
    firsts: list[float] = [0.0] * len(jobs)
    choices = {}
    try:
        order = list(range(len(jobs)))
        for k in reversed(order) if backwards else order:
            renderer = _fresh_renderer(ctx, everything)
            if k < len(pinned):
                jobs[k] = (renderer, pinned[k])
                firsts[k] = _first_ms(renderer, scene, pinned[k])
                continue
            frames = JOBS[k - len(pinned)]
            auto = renderer.method("auto")
            auto.forget()
            auto.horizon = frames
            jobs[k] = (renderer, auto_method)
            firsts[k] = _first_ms(renderer, scene, auto_method)
            choices[frames] = auto.last_choice
        steady = _steady_ms(jobs, scene)
    finally:
        for job in jobs:
            if job is not None:
                job[0].release()
    return [JobTime(f, s) for f, s in zip(firsts, steady, strict=True)], choices


def _still_pairs(ctx: moderngl.Context, scene: Scene, everything: list[str], auto_method: str,
                 count: int) -> list[tuple[float, float]]:
    """`count` (forward's, auto's) first frames, each on a fresh renderer, the two in turns (which goes first
    alternating): a still of a few ms is within the clock's noise of a round's one sample, and two frames drawn
    one after the other share the machine's load of that moment."""
    pairs = []
    for i in range(count):
        pair = {}
        for method in ("forward", auto_method)[::1 if i % 2 else -1]:
            renderer = _fresh_renderer(ctx, everything)
            try:
                if method != "forward":
                    renderer.method("auto").forget()
                    renderer.method("auto").horizon = 1
                pair[method] = _first_ms(renderer, scene, method)
            finally:
                renderer.release()
        pairs.append((pair["forward"], pair[auto_method]))
    return pairs


def measure_choice(ctx: moderngl.Context, max_error: float = 1.0, progress=print) -> list[ChoiceRow]:  # noqa: ANN001
    from lighteditor.gpu.choosing.calibration import kernel_load_ms
    from lighteditor.gpu.choosing.guarantees import candidates
    from lighteditor.maths.budget import load_kernels

    load_kernels()
    kernels = kernel_load_ms()
    progress(f"  numba's kernels load in {kernels:.0f} ms in a fresh process: added where a job needs them")
    everything = ["auto", *(m for _, m, _ in candidates(max_error))]
    auto_method = f"auto:max_error={max_error:g}"
    rows = []
    for name, scene in choice_scenes():
        pinned = _pinned(scene, max_error)
        measured, started = [], time.perf_counter()
        while len(measured) < ROUNDS or (len(measured) < MAX_ROUNDS
                                         and time.perf_counter() - started < SCENE_SECONDS):
            measured.append(_measure_scene(ctx, scene, pinned, everything, auto_method, len(measured) % 2 == 1))
        choices = measured[-1][1]
        # the first frame's least (noise on a one-off clock sample only adds), the steady frame's median
        firsts = [[m[0][k].first_ms for m in measured] for k in range(len(measured[0][0]))]
        shift = None
        if "forward" in pinned:
            count = STILL_PAIRS if min(firsts[pinned.index("forward")]) < STILL_MS else DEAR_STILL_PAIRS
            pairs = _still_pairs(ctx, scene, everything, auto_method, count)
            firsts[pinned.index("forward")] += [f for f, _ in pairs]
            shift = statistics.median(a - f for f, a in pairs)
        times = [JobTime(min(firsts[k]), statistics.median(m[0][k].steady_ms for m in measured))
                 for k in range(len(measured[0][0]))]
        if shift is not None:  # auto's still: forward's least plus what auto added to it, pair by pair
            still = len(pinned) + JOBS.index(1)
            times[still] = JobTime(times[pinned.index("forward")].first_ms + shift, times[still].steady_ms)
        times = [JobTime(t.first_ms + (kernels if method != "forward" else 0.0), t.steady_ms)
                 for t, method in zip(times, pinned, strict=False)] + times[len(pinned):]
        pinned_times = dict(zip(pinned, times, strict=False))
        for k, frames in enumerate(JOBS):
            choice, auto_time = choices[frames], times[len(pinned) + k]
            if choice is not None and (choice.prepared_kinds or choice.method != "forward"):
                auto_time = JobTime(auto_time.first_ms + kernels, auto_time.steady_ms)
            best = min(pinned, key=lambda m, n=frames: pinned_times[m].job(n))
            row = ChoiceRow(name, len(scene.point_lights), frames, choice.method if choice else "?",
                            auto_time.job(frames), best, pinned_times[best].job(frames),
                            ", ".join(choice.prepared_kinds) if choice else "")
            rows.append(row)
            progress(f"  {name} x{frames}: auto -> {row.auto_pick} {row.auto_ms:.0f} ms, best {best} "
                     f"{row.best_ms:.0f} ms ({row.ratio:.2f}x)")
    return rows


def choice_table(rows: list[ChoiceRow]) -> str:
    lines = [f"auto's whole job (choosing included) against the best pinned method's, {SIZE[0]}x{SIZE[1]}, one run:",
             "",
             "| scene | lights | frames | auto picked | auto's job | best pinned | its job | ratio |",
             "|---|---:|---:|---|---:|---|---:|---:|"]
    for r in rows:
        lines.append(f"| {r.scene} | {r.lights} | {r.frames} | {r.auto_pick} | {r.auto_ms:.0f} ms | {r.best} | "
                     f"{r.best_ms:.0f} ms | {r.ratio:.2f}x |")
    for frames in JOBS:
        worst = max((r for r in rows if r.frames == frames), key=lambda r: r.ratio, default=None)
        if worst is not None:
            met = "met" if worst.ratio <= TARGET else "NOT met"
            lines.append(f"\njobs of {frames} frame{'s' if frames > 1 else ''}: worst {worst.ratio:.2f}x "
                         f"({worst.scene}), target {TARGET}x: {met}")
    return "\n".join(lines)


def run_choice_bench() -> int:
    import sys

    from lighteditor.gpu.context import headless_current

    with headless_current() as ctx:
        rows = measure_choice(ctx, progress=lambda line: print(line, file=sys.stderr, flush=True))
    print(choice_table(rows))
    return 0
