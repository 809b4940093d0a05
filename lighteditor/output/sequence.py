"""Render a scene's timeline into a sink: the overlapped pipeline, and the two loops it is measured against."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.renderer import Renderer
from lighteditor.output.pipeline import FramePipeline, FrameSink, RawFrame
from lighteditor.output.timeline import Timeline
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.util.images import write_png

Progress = Callable[[int], None]  # called with 1 as each frame is committed


def render_overlapped(renderer: Renderer, scene: Scene, size: tuple[int, int], timeline: Timeline,
                      options: RenderOptions, sink: FrameSink, workers: int | None = None,
                      progress: Progress | None = None, first: int = 0, count: int | None = None,
                      stop: Callable[[], bool] | None = None) -> None:
    """Frames first .. first+count-1 of the timeline into `sink` (its frame 0 is timeline frame `first`).

    The GL thread only draws and reads back; preparing and committing happen on the pipeline's workers.
    Raises what rendering or a worker raised; on any error or Ctrl+C the sink is aborted. `stop()`
    returning True between two frames counts as Ctrl+C (how a --jobs worker hears of it).
    """
    count = timeline.count - first if count is None else count
    on_commit = (lambda _index: progress(1)) if progress is not None else None
    try:  # the sink is ours from the first line: a failure or Ctrl+C before the pipeline takes it aborts it too
        target = renderer.offscreen_target(size, linear=False)
        lights = LightTable.from_scene(scene)  # the lit lights do not change over time, only their positions
        pipeline = FramePipeline(sink, workers, on_commit=on_commit)
    except BaseException:
        sink.abort()
        raise
    if options.method == "auto":  # auto weighs its candidates over the whole job
        renderer.method("auto").horizon = count
    with pipeline:
        for i in range(count):
            if stop is not None and stop():
                raise KeyboardInterrupt
            renderer.draw(scene, target, timeline.time(first + i), options, lights)
            pipeline.submit(RawFrame(i, size, target.read(components=3)))


def render_plain(renderer: Renderer, scene: Scene, size: tuple[int, int], timeline: Timeline,
                 options: RenderOptions, paths: list[Path]) -> None:
    """The loop `render --frames` ran before the pipeline: render a frame, encode it, write it, repeat."""
    for i, path in enumerate(paths):
        write_png(path, renderer.render(scene, size, timeline.time(i), options))


def render_only(renderer: Renderer, scene: Scene, size: tuple[int, int], timeline: Timeline,
                options: RenderOptions) -> None:
    """The ceiling: draw and read back every frame, encode nothing."""
    target = renderer.offscreen_target(size, linear=False)
    lights = LightTable.from_scene(scene)
    for i in range(timeline.count):
        renderer.draw(scene, target, timeline.time(i), options, lights)
        target.read(components=3)
