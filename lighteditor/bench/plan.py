"""What `lighteditor bench` runs: the plans (methods, light counts, sizes, repetitions) and their scenes."""

from __future__ import annotations

import math
from dataclasses import dataclass

from lighteditor.gpu.registry import UPLOADS as UPLOAD_SETTINGS
from lighteditor.scene.generate import light_field
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

UPLOADS = tuple(u for u in UPLOAD_SETTINGS if u != "auto")  # the light storages whose upload cost is measured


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
    # auto against the oracle (lighteditor.bench.oracle): on every scene above, the spread fields, these presets
    # and seeded random scenes, each of these methods and auto:max_error=max_error are timed and measured.
    oracle_methods: tuple[str, ...] = ("forward", "culled", "culled:tile=32", "vertex:cells=64",
                                       "culled:eps=0.002")
    oracle_presets: tuple[str, ...] = ("tutorial20", "studio", "torches")
    random_scenes: int = 3
    max_error: float = 1.0
    # the job auto is asked to choose for (a frame's time decides), and over which a moving scene's adaptive mesh
    # is timed against it (bench.oracle.job_mean_ms)
    oracle_job_frames: int = 600


FULL = BenchPlan(
    "full",
    methods=("forward", "forward:upload=uniforms", "forward:upload=arrays", "forward:upload=texture",
             "vertex", "vertex:cells=8", "vertex:cells=64", "vertex:cells=256",
             "culled", "culled:tile=8", "culled:tile=32", "culled:budget=2", "culled:eps=0.001953125",
             "culled:eps=0.01", "culled:eps=0.05",
             # the G-buffer formats at the old eps (under a budget the volumes reach far and cost minutes a
             # frame at 1024 lights on llvmpipe): their own precision, comparable with earlier runs
             "deferred", "deferred:eps=0.001953125", "deferred:position=depth,eps=0.001953125",
             "deferred:normals=f16,position=f16,eps=0.001953125", "deferred:normals=u8,position=depth,eps=0.001953125",
             "deferred:normals=u8,position=f16,eps=0.001953125"),
    scaling_counts=(4096, 10000),
)
QUICK = BenchPlan(
    "quick",
    # deferred under a budget draws volumes that reach far: minutes a frame at 1024 lights on llvmpipe
    methods=("forward", "vertex:cells=16", "culled", "culled:eps=0.02", "culled:eps=0.001953125",
             "deferred:normals=u8,position=f16,eps=0.001953125"),
    warmup=1,
    upload_repetitions=10,
    oracle_methods=("forward", "culled", "culled:tile=32", "vertex:cells=64"),
    random_scenes=2,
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
    oracle_methods=("forward", "culled"),
    oracle_presets=("tutorial20",),
    random_scenes=1,
    oracle_job_frames=60,  # a clip, not a still; a moving mesh timed over 60 frames, not 600
)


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
