"""`lighteditor bench --choice`: auto's whole job, choosing included, against the best pinned method's, for jobs of
1, 60 and 600 frames on the bench's scenes, all measured in one run.

A job's time is its first frame (the preparation: a binning, a mesh build, auto's choice) plus the frames after it
at their steady time: first + (N - 1) x steady. Each first frame is drawn by a renderer that has drawn nothing of
that scene (its programs compiled beforehand on another scene, as a process's first frame has them after its
start); steady frames are drawn with the jobs taking turns frame by frame (a moving scene's as the mean of a second
of frames in a row, so that a mesh's rebuilds count as often as they come). Two steps per scene:

1. the best pinned method for each N: the pinned methods (auto's candidates whose error is within E by their
   guarantee; a uniform mesh where its check passes on the scene, as auto would check it) timed together over a few
   rounds, each job's first frame the least of the rounds and its steady frame the median;
2. auto against it: auto's job (asked afresh for N frames: the frame count is part of its choice) and the best's,
   timed side by side in pairs (_paired_jobs), the ratio the median of the pairs'.

numba's kernels are loaded before anything is timed, and their load, measured in a fresh process, is added to the
first frame of every job that needs them (every pinned method but forward; auto where it prepared anything or
picked another), as a command pays it.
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
# auto's job and the best pinned one's are timed side by side in pairs, the ratio the pairs' median (a ratio of two
# least samples of a few ms had moved by a tenth from run to run with both drawing forward). A still's first frame
# swings by a third from renderer to renderer, the same work on both (16 pairs' median moved by 0.1 between runs,
# 48 pairs' by 0.03): a still is drawn in as many pairs as STILL_SECONDS of first frames hold, from DEAR_PAIRS to
# STILL_PAIRS; a longer job in JOB_PAIRS where the best's first frame is under STILL_MS, else DEAR_PAIRS
STILL_SECONDS, STILL_PAIRS, DEAR_PAIRS = 8.0, 64, 4
STILL_MS, JOB_PAIRS = 50.0, 16
WARM_PAIRS = 8  # pairs of stills drawn and not kept before the first scene's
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
    ratio: float  # the median of auto's job over the best pinned one's, pair by pair (_paired_jobs)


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
                   backwards: bool = False) -> list[JobTime]:
    """One round: each pinned method's first and steady frames; backwards: the first frames in the other order (a
    round alternates, so that going first or last favours no one)."""
    jobs: list = [None] * len(pinned)
    firsts: list[float] = [0.0] * len(jobs)
    try:
        for k in reversed(range(len(jobs))) if backwards else range(len(jobs)):
            renderer = _fresh_renderer(ctx, everything)
            jobs[k] = (renderer, pinned[k])
            firsts[k] = _first_ms(renderer, scene, pinned[k])
        steady = _steady_ms(jobs, scene)
    finally:
        for job in jobs:
            if job is not None:
                job[0].release()
    return [JobTime(f, s) for f, s in zip(firsts, steady, strict=True)]


def _paired_jobs(ctx: moderngl.Context, scene: Scene, everything: list[str], auto_method: str, best: str,
                 frames: int, kernels: float, count: int) -> list[tuple[float, float, object]]:
    """`count` pairs of whole jobs of `frames` frames, auto's and the best pinned method's, timed side by side: each
    on a fresh renderer, the first frames in turns (which goes first alternating), then their steady frames taking
    turns (_steady_ms) with only the two of them drawing. (auto's job, the best's job, auto's choice) per pair,
    numba's load added where a job needs it. The best was found among all the pinned methods timed together;
    its comparison with auto is made apart, since with a dozen renderers drawing in turns one job's frames came out
    a fifth dearer than another's drawing the very same method."""
    pairs = []
    warm = everything  # the first pair's renderers compile every method's programs; the others only what it drew
    for i in range(count):
        renderers, firsts = {}, {}
        try:
            for method in (best, auto_method)[::1 if i % 2 else -1]:
                renderer = renderers[method] = _fresh_renderer(ctx, warm)
                if method == auto_method:
                    renderer.method("auto").forget()
                    renderer.method("auto").horizon = frames
                firsts[method] = _first_ms(renderer, scene, method)
            choice = renderers[auto_method].method("auto").last_choice
            # a fresh renderer warmed with a dozen methods took four times the pair's frames (64 pairs of stills)
            warm = list(dict.fromkeys([best, auto_method, *([choice.method] if choice else everything)]))
            jobs = [(renderers[auto_method], auto_method), (renderers[best], best)]
            steady = _steady_ms(jobs, scene) if frames > 1 else [0.0, 0.0]
        finally:
            for renderer in renderers.values():
                renderer.release()
        auto_kernels = kernels if choice is not None and (choice.prepared_kinds or choice.method != "forward") else 0.0
        best_kernels = kernels if best != "forward" else 0.0
        pairs.append((JobTime(firsts[auto_method] + auto_kernels, steady[0]).job(frames),
                      JobTime(firsts[best] + best_kernels, steady[1]).job(frames), choice))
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
    scenes = choice_scenes()
    # Pairs of stills not kept, before any is: the first scene's pairs in a process ran a tenth slower for auto than
    # the same scene's later (tutorial20: 1.13 against 1.04), whatever the first frames of _fresh_renderer warm.
    _paired_jobs(ctx, scenes[0][1], everything, auto_method, "forward", 1, kernels, WARM_PAIRS)
    for name, scene in scenes:
        pinned = _pinned(scene, max_error)
        measured, started = [], time.perf_counter()
        while len(measured) < ROUNDS or (len(measured) < MAX_ROUNDS
                                         and time.perf_counter() - started < SCENE_SECONDS):
            measured.append(_measure_scene(ctx, scene, pinned, everything, len(measured) % 2 == 1))
        # which pinned method is best: the first frame's least (noise on a one-off clock sample only adds), the
        # steady frame's median, over the rounds
        times = [JobTime(min(m[k].first_ms for m in measured) + (kernels if method != "forward" else 0.0),
                         statistics.median(m[k].steady_ms for m in measured))
                 for k, method in enumerate(pinned)]
        pinned_times = dict(zip(pinned, times, strict=True))
        for frames in JOBS:
            best = min(pinned, key=lambda m, n=frames: pinned_times[m].job(n))
            first_ms = pinned_times[best].first_ms
            if frames == 1:
                count = min(STILL_PAIRS, max(DEAR_PAIRS, round(1000.0 * STILL_SECONDS / (2.0 * first_ms))))
            else:
                count = JOB_PAIRS if first_ms < STILL_MS else DEAR_PAIRS
            pairs = _paired_jobs(ctx, scene, everything, auto_method, best, frames, kernels, count)
            choice = pairs[-1][2]
            prepared = ", ".join(choice.prepared_kinds) if choice else ""
            row = ChoiceRow(name, len(scene.point_lights), frames, choice.method if choice else "?",
                            statistics.median(a for a, _, _ in pairs), best,
                            statistics.median(b for _, b, _ in pairs), prepared,
                            statistics.median(a / b for a, b, _ in pairs))
            rows.append(row)
            progress(f"  {name} x{frames}: auto -> {row.auto_pick} {row.auto_ms:.0f} ms, best {best} "
                     f"{row.best_ms:.0f} ms ({row.ratio:.2f}x, {count} pairs)")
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
