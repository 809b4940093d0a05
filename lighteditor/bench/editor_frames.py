"""Frame times of the editor itself at a 1280 x 720 viewport (needs a display: run under xvfb-run).

For each preset: the animation playing, a full-size redraw every frame (paused, time scrubbed), a
slider being dragged, and idle frames (nothing changes, so nothing is redrawn). Then, at 10,000
lights, what a committed edit, an undo and a redo cost on the UI thread, and the time to the first frame.
"""

from __future__ import annotations

import math
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from lighteditor.resources import presets_dir

VIEWPORT = (1280, 720)
PRESETS = ("tutorial20", "grid64")
FRAMES = 60
MANY = 10_000
EDITS = 5  # of each kind, for the median
EDIT_VIEWPORT = (320, 180)  # the drawing after each step is not what is measured: keep it small


def editor_table(frames: int = FRAMES) -> str:
    rows = ["| preset | what | frame ms (median) | viewport draw ms (median) | drawn at |",
            "|---|---|---:|---:|---|"]
    for name in PRESETS:
        rows += _measure(presets_dir() / f"{name}.json", frames)
    return (f"editor at a {VIEWPORT[0]}x{VIEWPORT[1]} viewport\n\n" + "\n".join(rows) + "\n\n"
            + edit_cost_table())


def edit_cost_table(count: int = MANY) -> str:
    """UI-thread ms of a committed edit, an undo and a redo at `count` lights: the state's step (history,
    the save check, the unsaved check) plus the viewport's light table update it causes. The drawing
    itself is the viewport draw time, apart."""
    from imgui_bundle.immapp import testing

    from lighteditor.editor.app import EditorApp, allow_slow_tests
    from lighteditor.generate import light_field
    from lighteditor.presets import dumps_preset

    with tempfile.TemporaryDirectory() as folder:
        preset = Path(folder) / f"lights{count}.json"
        # The bench's spread-N field: the 1024-light field's density on a ground grown to hold `count`.
        side = 40.0 * math.sqrt(count / 1024)
        preset.write_text(dumps_preset(light_field(count, size=(side, side))))  # valid as made; opening checks it
        started = time.perf_counter()
        app = EditorApp(preset, render_size=EDIT_VIEWPORT)
        opened = time.perf_counter() - started
        app.runner_params.fps_idling.enable_idling = False
        app.runner_params.ini_disable = True
        costs: dict[str, list[float]] = {"committed edit": [], "undo": [], "redo": []}
        seen: dict[str, float] = {}

        def timed(what: str, step: Callable[[], None]) -> None:
            state, viewport = app.state, app.viewport
            begin = time.perf_counter()
            step()
            _ = state.problem, state.dirty  # what the frame asks next: the save check, the title's mark
            viewport.light_table(state)
            viewport.scene_lights.table(state)
            costs[what].append(1000.0 * (time.perf_counter() - begin))

        def edit(k: int) -> None:
            state = app.state
            light = state.editable_light(k * 97 % count)
            light.diffuse_intensity = round(light.diffuse_intensity + 0.01, 6)
            state.touch()
            state.end_frame(interacting=False)

        def test(ctx) -> None:  # noqa: ANN001 - the test engine's context
            while app.viewport is None or app.viewport.frames_drawn == 0:
                ctx.yield_(1)
            seen["first frame"] = time.perf_counter() - started
            app.state.playing = False
            for k in range(EDITS):
                app.call_in_frame(lambda k=k: timed("committed edit", lambda: edit(k)))
                ctx.yield_(2)
            for _ in range(EDITS):
                app.call_in_frame(lambda: timed("undo", app.state.undo))
                ctx.yield_(2)
            for _ in range(EDITS):
                app.call_in_frame(lambda: timed("redo", app.state.redo))
                ctx.yield_(2)
            seen["draw"] = app.viewport.median_draw_ms or 0.0

        allow_slow_tests(app.runner_params)
        testing.run(test_function=test, runner_params=app.runner_params, add_ons_params=app.add_ons)
    rows = [f"{count} lights ({app.state.options.label()}): UI-thread ms per step",
            "", "| step | median ms | worst ms |", "|---|---:|---:|"]
    rows += [f"| {what} | {statistics.median(ms):.1f} | {max(ms):.1f} |" for what, ms in costs.items()]
    rows += [f"| open the preset (load and check) | {1000 * opened:.0f} | |",
             f"| open to the first frame drawn | {1000 * seen['first frame']:.0f} | |",
             f"| viewport draw at {EDIT_VIEWPORT[0]}x{EDIT_VIEWPORT[1]}, for comparison | {seen['draw']:.1f} | |"]
    return "\n".join(rows)


def _measure(preset: Path, frames: int) -> list[str]:
    from imgui_bundle.immapp import testing

    from lighteditor.editor.app import EditorApp, allow_slow_tests

    app = EditorApp(preset, render_size=VIEWPORT)
    app.runner_params.fps_idling.enable_idling = False  # measure frames, not the idle throttle
    app.runner_params.ini_disable = True
    rows: list[str] = []

    def sample(what: str, run: Callable[[], None]) -> None:
        app.frame_ms.clear()
        app.viewport.draw_ms.clear()
        app.viewport.drawn_sizes.clear()
        run()
        draw = app.viewport.median_draw_ms
        sizes = ", ".join(f"{w}x{h}" for w, h in sorted(set(app.viewport.drawn_sizes))) or "not redrawn"
        rows.append(f"| {preset.stem} | {what} | {statistics.median(app.frame_ms):.1f} | "
                    f"{'-' if draw is None else f'{draw:.1f}'} | {sizes} |")

    def test(ctx) -> None:  # noqa: ANN001 - the test engine's context
        ctx.yield_(20)  # the layout settles, the shaders compile
        app.state.selected = 0

        def playing() -> None:
            app.state.playing = True
            ctx.yield_(frames)

        def scrubbing() -> None:
            app.state.playing = False
            for i in range(frames):
                app.state.time = 1.0 + i / 60.0
                ctx.yield_(1)

        def dragging() -> None:
            ctx.set_ref("Lights")
            ctx.item_drag_with_delta("**/light0/Diffuse", (120, 0))

        sample("animation playing", playing)
        sample("paused, time scrubbed every frame", scrubbing)
        sample("slider dragged", dragging)
        ctx.yield_(5)  # the refine after the drag
        sample("idle", lambda: ctx.yield_(frames))

    allow_slow_tests(app.runner_params)
    testing.run(test_function=test, runner_params=app.runner_params, add_ons_params=app.add_ons)
    return rows
