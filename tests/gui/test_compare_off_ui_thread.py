"""Issue 24, deliver 4: compare's A (and B) are drawn off the UI thread, A with a method fit for its light count.
A 10,000-light preset file as A was drawn on the UI thread with B's method (forward): about 30 frames in 38 s."""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path

import pytest
from gui_steps import in_window
from imgui_bundle import imgui

from lighteditor.editor import inspect_views
from lighteditor.editor.app import EditorApp
from lighteditor.gpu.options import RenderOptions
from lighteditor.scene.generate import light_field
from lighteditor.scene.presets import dumps_preset

LIGHTS = 2000  # well past MANY_LIGHTS: forward is no method for it, and the test stays short


def test_a_with_many_lights_is_drawn_off_the_ui_thread_with_a_method_fit_for_it(workdir: Path, drive,
                                                                                monkeypatch: pytest.MonkeyPatch):
    side = 40.0 * math.sqrt(LIGHTS / 1024)
    many = workdir / "many.json"
    many.write_text(dumps_preset(light_field(LIGHTS, size=(side, side))))
    drawn: list[tuple[str, str, int]] = []
    compare = inspect_views._compare_off_ui_thread

    def watched(gl, key, scene, table, a_scene, size, time_, b_options, a_options, shown):
        drawn.append((threading.current_thread().name, a_options.method, len(a_scene.point_lights)))
        time.sleep(1.0)  # a 10,000-light A's seconds: the editor must keep drawing frames meanwhile
        return compare(gl, key, scene, table, a_scene, size, time_, b_options, a_options, shown)

    monkeypatch.setattr(inspect_views, "_compare_off_ui_thread", watched)
    app = in_window(EditorApp(workdir / "presets" / "tutorial20.json"))
    app.state.options = RenderOptions.parse("forward")  # B's method: right for B's few lights, not for A's
    views = app.viewport_panel.inspect
    seen: dict[str, object] = {}

    def test(ctx):
        ctx.set_ref("Viewport")
        ctx.item_click("**/Pause")
        assert views.load_a(many) is None
        frames, began = app.frames, time.perf_counter()
        ctx.yield_(2)
        for _ in range(1200):
            if views.shown is not None and views.shown.key == views._wanted and not views.busy():
                break
            ctx.yield_(1)
        seen["frames a second"] = (app.frames - frames) / (time.perf_counter() - began)
        seen["status"] = app.status_text()

    drive(app, test)
    assert drawn, "compare drew on the UI thread"
    assert all(name != threading.main_thread().name for name, _, _ in drawn), drawn
    assert {(method, count) for _, method, count in drawn} == {("culled", LIGHTS)}, drawn  # not B's forward
    assert seen["frames a second"] > 5, seen
    assert "A/B: RMSE" in str(seen["status"]), seen


def test_compare_still_works_where_no_second_context_can_be_made(workdir: Path, drive,
                                                                monkeypatch: pytest.MonkeyPatch):
    import moderngl

    made = moderngl.create_context

    def refused(*args: object, **kwargs: object):
        if kwargs.get("standalone"):
            raise Exception("EGL: no display")  # what glcontext raises where EGL is missing
        return made(*args, **kwargs)

    monkeypatch.setattr(moderngl, "create_context", refused)
    app = in_window(EditorApp(workdir / "presets" / "tutorial20.json"))
    views = app.viewport_panel.inspect
    seen: dict[str, object] = {}

    def test(ctx):
        ctx.set_ref("Viewport")
        ctx.item_click("**/Pause")
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.a)  # A: the lighting now
        for _ in range(600):
            ctx.yield_(1)
            if "A/B: RMSE" in views.status():
                break
        seen["status"] = views.status()

    drive(app, test)
    assert "A/B: RMSE 0.000 steps, worst 0 steps" in str(seen["status"]), seen
