"""Frame times of the editor itself at a 1280 x 720 viewport, against the floor (needs a display: xvfb-run).

The floor is an empty hello_imgui window of the editor's size, measured in the same run: what any frame
costs here before the editor draws anything (on llvmpipe: clearing, one window background, the swap).
For each preset: the animation playing, a full-size redraw every frame (paused, time scrubbed), a slider
being dragged, and idle frames (nothing changes, so nothing is redrawn); each as wall-clock and CPU time
per frame (the process's CPU, llvmpipe's threads included: steadier than wall time on a loaded machine),
and both as ratios to the floor. Then the idle editor with hello_imgui's idling on: its CPU use. Last, at
10,000 lights, what a committed edit, an undo and a redo cost on the UI thread, and the time to the first frame;
and what a person's click in the light list, a turn of the mouse wheel over it, a keystroke in its filter, a value
typed into a light's field (clicked, typed, entered: committed), an undo and a redo cost there at the full
viewport: the worst frame and how many full-size redraws each caused (a click, a scroll or a keystroke that
changes nothing drawn should cause none).
"""

from __future__ import annotations

import itertools
import math
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from lighteditor.util.resources import presets_dir

VIEWPORT = (1280, 720)
WINDOW = (1280, 800)
PRESETS = ("tutorial20", "grid64")
FRAMES = 60
MANY = 10_000
EDITS = 5  # of each kind, for the median
EDIT_VIEWPORT = (320, 180)  # the drawing after each step is not what is measured: keep it small
IDLE_SECONDS = 3.0  # how long the idling editor is watched
TARGETS = {("tutorial20", "slider dragged"): 1.7, ("tutorial20", "idle"): 1.4}  # frame / floor, at most


@dataclass(frozen=True, slots=True)
class FrameCost:
    wall_ms: float  # median wall-clock time from one frame's start to the next
    cpu_ms: float  # median CPU time of the process over the same intervals


class FrameClock:
    """Stamps taken at the start of every frame (wall, process CPU, the UI thread's own CPU: the clock ticks on
    the UI thread); medians of the intervals between them."""

    def __init__(self) -> None:
        self.stamps: list[tuple[float, float, float]] = []

    def tick(self) -> None:
        self.stamps.append((time.perf_counter(), time.process_time(), time.thread_time()))

    def clear(self) -> None:
        self.stamps.clear()

    def cost(self) -> FrameCost:
        pairs = list(itertools.pairwise(self.stamps))
        return FrameCost(1000.0 * statistics.median(b[0] - a[0] for a, b in pairs),
                         1000.0 * statistics.median(b[1] - a[1] for a, b in pairs))


def _timed(function: Callable[[], None], clock: FrameClock) -> Callable[[], None]:
    def frame() -> None:
        clock.tick()
        function()

    return frame


def floor_cost(frames: int = FRAMES) -> FrameCost:
    """An empty hello_imgui window of the editor's size (its default full-window background), idling off."""
    from imgui_bundle import hello_imgui
    from imgui_bundle.immapp import testing

    from lighteditor.editor.app import allow_slow_tests

    params = hello_imgui.RunnerParams()
    params.app_window_params.window_geometry.size = WINDOW
    params.fps_idling.enable_idling = False
    params.ini_disable = True
    clock = FrameClock()
    params.callbacks.show_gui = clock.tick

    def test(ctx) -> None:  # noqa: ANN001 - the test engine's context
        ctx.yield_(10)
        clock.clear()
        ctx.yield_(frames)

    allow_slow_tests(params)
    testing.run(test_function=test, runner_params=params)
    return clock.cost()


def editor_table(frames: int = FRAMES) -> str:
    before = floor_cost(frames)
    measured: list[tuple[str, str, FrameCost, float | None, str]] = []
    for name in PRESETS:
        measured += _measure(presets_dir() / f"{name}.json", frames)
    after = floor_cost(frames)
    # Two samples of the floor, one at each end of the run: the load of a shared machine drifts.
    floor = FrameCost((before.wall_ms + after.wall_ms) / 2, (before.cpu_ms + after.cpu_ms) / 2)
    share, idle_fps = idle_cpu(presets_dir() / "tutorial20.json")

    rows = [f"editor at a {VIEWPORT[0]}x{VIEWPORT[1]} viewport in a {WINDOW[0]}x{WINDOW[1]} window",
            "",
            f"floor (an empty hello_imgui window of {WINDOW[0]}x{WINDOW[1]}): {floor.wall_ms:.1f} ms a frame, "
            f"{floor.cpu_ms:.1f} ms CPU (before the editor {before.wall_ms:.1f} / {before.cpu_ms:.1f}, "
            f"after {after.wall_ms:.1f} / {after.cpu_ms:.1f})",
            "",
            "| preset | what | frame ms (median) | x floor | CPU ms per frame | x floor CPU "
            "| viewport draw ms (median) | drawn at |",
            "|---|---|---:|---:|---:|---:|---:|---|"]
    for preset, what, cost, draw, sizes in measured:
        rows.append(f"| {preset} | {what} | {cost.wall_ms:.1f} | {cost.wall_ms / floor.wall_ms:.2f} | "
                    f"{cost.cpu_ms:.1f} | {cost.cpu_ms / floor.cpu_ms:.2f} | "
                    f"{'-' if draw is None else f'{draw:.1f}'} | {sizes} |")
    rows += ["", f"idle editor, hello_imgui idling on (tutorial20, paused): {100 * share:.1f}% of one core, "
             f"{idle_fps:.1f} frames/s", "", "| target | frame x floor | CPU x floor | met |", "|---|---:|---:|---|"]
    for (preset, what), limit in TARGETS.items():
        cost = next(c for p, w, c, _, _ in measured if (p, w) == (preset, what))
        wall, cpu = cost.wall_ms / floor.wall_ms, cost.cpu_ms / floor.cpu_ms
        rows.append(f"| {preset}, {what}: <= {limit}x the floor | {wall:.2f} | {cpu:.2f} | "
                    f"{'yes' if wall <= limit else 'no'} |")
    return "\n".join(rows) + "\n\n" + edit_cost_table() + "\n\n" + activity_cost_table()


def edit_cost_table(count: int = MANY) -> str:
    """UI-thread ms of a committed edit, an undo and a redo at `count` lights: the state's step (history,
    the save check, the unsaved check) plus the viewport's light table update it causes. The drawing
    itself is the viewport draw time, apart."""
    from imgui_bundle.immapp import testing

    from lighteditor.editor.app import EditorApp, allow_slow_tests
    from lighteditor.scene.generate import light_field
    from lighteditor.scene.presets import dumps_preset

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
        cpu: dict[str, list[float]] = {what: [] for what in costs}  # the UI thread's own CPU in each step
        seen: dict[str, float] = {}

        def timed(what: str, step: Callable[[], None]) -> None:
            state, viewport = app.state, app.viewport
            begin, begin_cpu = time.perf_counter(), time.thread_time()
            step()
            _ = state.problem, state.dirty  # what the frame asks next: the save check, the title's mark
            viewport.light_table(state)
            viewport.scene_lights.table(state)
            costs[what].append(1000.0 * (time.perf_counter() - begin))
            cpu[what].append(1000.0 * (time.thread_time() - begin_cpu))

        def edit(k: int) -> None:
            state = app.state
            index = k * 97 % count
            light = state.scene.point_lights[index]
            state.set_light(index, replace(light, diffuse_intensity=round(light.diffuse_intensity + 0.01, 6)))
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
            "", "| step | median ms | worst ms | UI-thread CPU ms: median | worst |", "|---|---:|---:|---:|---:|"]
    rows += [f"| {what} | {statistics.median(ms):.1f} | {max(ms):.1f} | {statistics.median(cpu[what]):.1f} | "
             f"{max(cpu[what]):.1f} |" for what, ms in costs.items()]
    rows += [f"| open the preset (load and check) | {1000 * opened:.0f} | | | |",
             f"| open to the first frame drawn | {1000 * seen['first frame']:.0f} | | | |",
             f"| viewport draw at {EDIT_VIEWPORT[0]}x{EDIT_VIEWPORT[1]}, for comparison | {seen['draw']:.1f} | | | |"]
    return "\n".join(rows)


ACTIVITY_REPEATS = 3
SETTLE_FRAMES = 4  # after each step: the frames in which its redraws (reduced, then full) would come
PICTURE_WAIT_S = 120.0  # the longest a step waits for its picture drawn off the UI thread


def activity_cost_table(count: int = MANY, size: tuple[int, int] = VIEWPORT, repeats: int = ACTIVITY_REPEATS) -> str:
    """At `count` lights and a `size` viewport, driven as a person does: each step's worst frame (UI-thread
    wall time, the freeze one sees, over every frame until the step's picture is up, the one drawn off the UI
    thread included), the viewport draws it caused on the UI thread, the full-size ones apart, the pictures
    drawn off the UI thread (offscreen.py) and how long the step's picture took to come."""
    from imgui_bundle import imgui
    from imgui_bundle.immapp import testing

    from lighteditor.editor.app import EditorApp, allow_slow_tests
    from lighteditor.scene.generate import light_field
    from lighteditor.scene.presets import dumps_preset

    ctrl, key = imgui.Key.mod_ctrl, imgui.Key
    with tempfile.TemporaryDirectory() as folder:
        preset = Path(folder) / f"lights{count}.json"
        side = 40.0 * math.sqrt(count / 1024)
        preset.write_text(dumps_preset(light_field(count, size=(side, side))))
        app = EditorApp(preset, render_size=size)
        app.runner_params.fps_idling.enable_idling = False
        app.runner_params.ini_disable = True
        clock = FrameClock()
        app.runner_params.callbacks.show_gui = _timed(app.runner_params.callbacks.show_gui, clock)
        results: dict[str, list[tuple[float, float, int, int, int, float]]] = {
            "click in the list": [], "scroll the list": [], "keystroke in the filter": [], "typed edit": [], "undo": [],
            "redo": []}
        frame_ms: dict[str, list[tuple[float, ...]]] = {what: [] for what in results}  # (mean, 90th percentile)

        def settle(ctx) -> None:  # noqa: ANN001 - the test engine's context
            """The step's frames, then until no picture is being drawn off the UI thread."""
            ctx.yield_(SETTLE_FRAMES)
            waited = time.perf_counter()
            while not getattr(app.viewport, "up_to_date", True) and time.perf_counter() - waited < PICTURE_WAIT_S:
                ctx.yield_(1)

        def measured(ctx, what: str, step: Callable[[], None]) -> None:  # noqa: ANN001 - test engine context
            viewport = app.viewport
            painted_sizes = getattr(viewport, "painted_sizes", ())  # () where nothing draws off the UI thread
            drawn, sizes, painted = viewport.frames_drawn, len(viewport.drawn_sizes), len(painted_sizes)
            clock.clear()
            began = time.perf_counter()
            step()
            settle(ctx)
            ended = time.perf_counter()
            walls = sorted(b[0] - a[0] for a, b in itertools.pairwise(clock.stamps))
            worst = walls[-1]
            typical = (statistics.mean(walls), walls[int(0.9 * (len(walls) - 1))])  # every frame of the step
            # The UI thread's own CPU in its worst frame: what the step costs there, whatever else the machine
            # runs (a shared machine's load stretches the wall time of every frame alike)
            worst_cpu = max(b[2] - a[2] for a, b in itertools.pairwise(clock.stamps))
            new_sizes = list(viewport.drawn_sizes)[sizes:] if sizes < viewport.drawn_sizes.maxlen else []
            full = sum(1 for drawn_size in new_sizes if drawn_size == viewport.image_size)
            off = len(painted_sizes) - painted
            results[what].append((1000.0 * worst, 1000.0 * worst_cpu, viewport.frames_drawn - drawn - off, full, off,
                                  ended - began if off else 0.0))
            frame_ms[what].append(tuple(1000.0 * t for t in typical))

        def test(ctx) -> None:  # noqa: ANN001 - the test engine's context
            app.state.playing = False
            while app.viewport is None or app.viewport.frames_drawn == 0:
                ctx.yield_(1)
            auto = app.renderer.method("auto") if app.state.options.method == "auto" else None
            # auto's first pick, made in the background (unless the picture is drawn off the UI thread, where
            # the painter's own renderer picks)
            while auto is not None and auto.poll() is None and not getattr(app.viewport, "painted_sizes", ()):
                ctx.yield_(1)
            settle(ctx)
            ctx.set_ref("Lights")
            for k in range(repeats):
                row = k + 1
                name = app.state.scene.point_lights[row].name
                measured(ctx, "click in the list", lambda row=row, name=name: ctx.item_click(f"**/row{row}/{name}"))
            # the mouse wheel over the list, a few rows a turn (the clipper draws only the rows in view)
            ctx.mouse_move(f"**/row1/{app.state.scene.point_lights[1].name}")
            for _ in range(repeats):
                measured(ctx, "scroll the list", lambda: ctx.mouse_wheel_y(-3.0))
            ctx.item_click("**/##filter")
            ctx.yield_(SETTLE_FRAMES)
            for _ in range(repeats):
                measured(ctx, "keystroke in the filter", lambda: ctx.key_chars("1"))
            ctx.key_chars_replace("")
            ctx.key_press(key.escape)
            for k in range(repeats):
                # an edit typed into the selected light's Diffuse field, as a person makes it: then undo it, redo it
                measured(ctx, "typed edit", lambda k=k: ctx.item_input_value(f"**/light{app.state.selected}/Diffuse",
                                                                         round(0.3 + 0.01 * k, 6)))
                measured(ctx, "undo", lambda: ctx.key_press(ctrl | key.z))
                measured(ctx, "redo", lambda: ctx.key_press(ctrl | key.y))

        allow_slow_tests(app.runner_params)
        testing.run(test_function=test, runner_params=app.runner_params, add_ons_params=app.add_ons)
    rows = [f"{count} lights at a {size[0]}x{size[1]} viewport ({app.state.options.label()}): a person's steps",
            "", "| step | worst frame ms (median of steps) | frame ms: mean / 90th percentile | worst UI-thread CPU ms "
            "| UI-thread draws | of them full size | drawn off the UI thread | picture up after s |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for what, seen in results.items():
        mean, p90 = (statistics.median(typical[k] for typical in frame_ms[what]) for k in (0, 1))
        rows.append(f"| {what} | {statistics.median(w for w, *_ in seen):.0f} | {mean:.0f} / {p90:.0f} | "
                    f"{statistics.median(c for _, c, *_ in seen):.0f} | "
                    f"{'/'.join(str(d) for _, _, d, *_ in seen)} | {'/'.join(str(f) for _, _, _, f, *_ in seen)} | "
                    f"{'/'.join(str(o) for *_, o, _ in seen)} | "
                    f"{'/'.join(f'{s:.1f}' if o else '-' for *_, o, s in seen)} |")
    return "\n".join(rows)


def _measure(preset: Path, frames: int) -> list[tuple[str, str, FrameCost, float | None, str]]:
    from imgui_bundle.immapp import testing

    from lighteditor.editor.app import EditorApp, allow_slow_tests

    app = EditorApp(preset, render_size=VIEWPORT)
    app.runner_params.fps_idling.enable_idling = False  # measure frames, not the idle throttle
    app.runner_params.ini_disable = True
    clock = FrameClock()
    app.runner_params.callbacks.show_gui = _timed(app.runner_params.callbacks.show_gui, clock)
    rows: list[tuple[str, str, FrameCost, float | None, str]] = []

    def sample(what: str, run: Callable[[], None]) -> None:
        clock.clear()
        app.viewport.draw_ms.clear()
        app.viewport.drawn_sizes.clear()
        run()
        sizes = ", ".join(f"{w}x{h}" for w, h in sorted(set(app.viewport.drawn_sizes))) or "not redrawn"
        rows.append((preset.stem, what, clock.cost(), app.viewport.median_draw_ms, sizes))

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


def idle_cpu(preset: Path, seconds: float = IDLE_SECONDS) -> tuple[float, float]:
    """(CPU time / wall time, frames per second) of the paused editor once hello_imgui says it idles.

    Run without the test engine: a running test keeps hello_imgui from idling.
    """
    from imgui_bundle import hello_imgui

    from lighteditor.editor.app import EditorApp

    app = EditorApp(preset, render_size=VIEWPORT)
    app.state.playing = False
    params = app.runner_params
    params.ini_disable = True
    params.fps_idling.time_active_after_last_event = 0.5  # start idling soon after the window opens
    started = time.perf_counter()
    window: list[tuple[float, float]] = []
    frames = [0]
    show_gui = params.callbacks.show_gui

    def frame() -> None:
        show_gui()
        now = time.perf_counter()
        if not window and hello_imgui.get_runner_params().fps_idling.is_idling:
            window.append((now, time.process_time()))
        elif window:
            frames[0] += 1
            if now - window[0][0] >= seconds:
                window.append((now, time.process_time()))
                params.app_shall_exit = True
        if now - started > 10 * seconds + 10:  # never idled: give up rather than hang
            params.app_shall_exit = True

    params.callbacks.show_gui = frame
    app.run()
    if len(window) < 2:
        return float("nan"), float("nan")
    (t0, c0), (t1, c1) = window
    return (c1 - c0) / (t1 - t0), frames[0] / (t1 - t0)
