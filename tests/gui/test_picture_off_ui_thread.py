"""Issue 24, deliver 4: a full-size picture that would blow the frame budget (thousands of lights on a CPU
rasteriser) is drawn off the UI thread (editor/offscreen.py); an edit, an undo and a redo then cost the UI
thread no full-size draw, the editor keeps drawing frames meanwhile, and the picture that comes is the one
the UI thread would have drawn."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from gui_steps import CTRL, Key, in_window, pause, wait_until

from lighteditor.editor import offscreen
from lighteditor.editor import viewport as viewport_module
from lighteditor.editor.app import EditorApp
from lighteditor.gpu.options import RenderOptions


@pytest.fixture
def every_picture_over_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    # tutorial20 is cheap: with a budget of almost nothing every full-size picture is one a big scene's would
    # be, so it goes where a 10,000-light scene's goes
    monkeypatch.setattr(viewport_module, "FRAME_BUDGET_MS", 1e-6)


def _settled(ctx, app: EditorApp) -> bool:
    ctx.yield_(3)
    return wait_until(ctx, lambda: app.viewport.up_to_date, frames=600)


def test_edit_undo_and_redo_draw_the_full_picture_off_the_ui_thread(workdir: Path, drive,
                                                                   every_picture_over_budget):
    app = in_window(EditorApp(workdir / "presets" / "tutorial20.json"))
    state = app.state
    seen: dict[str, object] = {}

    def same_as_ui_thread() -> int:
        """The largest difference (8-bit steps) from the picture the UI thread's renderer draws of this view."""
        viewport = app.viewport
        table = viewport.light_table(state)
        options = viewport._painter_options(state, state.view_scene(), table, viewport.image_size)
        expected = app.renderer.render(state.view_scene(), viewport.image_size, state.time, options, lights=table)
        app.ctx.screen.use()
        return int(np.abs(viewport.read_pixels().astype(int) - expected.astype(int)).max())

    def test(ctx):
        pause(ctx)
        assert _settled(ctx, app)
        full = app.viewport.image_size
        for step in ("edit", "undo", "redo"):
            ui_sizes, painted = len(app.viewport.drawn_sizes), len(app.viewport.painted_sizes)
            if step == "edit":
                ctx.set_ref("Lights")
                ctx.item_input_value(f"**/light{state.selected}/Diffuse", 0.37)
            else:
                ctx.key_press(CTRL | (Key.z if step == "undo" else Key.y))
            assert _settled(ctx, app), step
            seen[step] = {"full-size UI draws": list(app.viewport.drawn_sizes)[ui_sizes:].count(full),
                          "painted": len(app.viewport.painted_sizes) - painted,
                          "shown full": app.viewport.shown_size == full}
            app.call_in_frame(lambda step=step: seen.__setitem__(f"{step} differs", same_as_ui_thread()))
            ctx.yield_(2)

    drive(app, test)
    for step in ("edit", "undo", "redo"):
        assert seen[step] == {"full-size UI draws": 0, "painted": 1, "shown full": True}, (step, seen)
        assert seen[f"{step} differs"] <= 1, seen  # two contexts of one rasteriser: the same picture


def test_the_editor_keeps_drawing_frames_while_the_picture_is_drawn_elsewhere(workdir: Path, drive,
                                                                            every_picture_over_budget,
                                                                            monkeypatch: pytest.MonkeyPatch):
    painted = offscreen.paint_picture

    def slow(*args: object) -> offscreen.Painted:
        time.sleep(1.5)  # a 10,000-light picture's seconds
        return painted(*args)

    monkeypatch.setattr(viewport_module, "paint_picture", slow)
    app = in_window(EditorApp(workdir / "presets" / "tutorial20.json"))
    seen: dict[str, object] = {}

    def test(ctx):
        pause(ctx)
        assert _settled(ctx, app)
        ctx.set_ref("Lights")
        ctx.item_input_value(f"**/light{app.state.selected}/Diffuse", 0.37)  # a new picture
        ctx.yield_(3)
        seen["painting"] = app.viewport.painting
        frames, began = app.frames, time.perf_counter()
        assert _settled(ctx, app)
        seen["frames a second"] = (app.frames - frames) / (time.perf_counter() - began)

    drive(app, test)
    assert seen["painting"], seen
    assert seen["frames a second"] > 5, seen  # drawn on the UI thread, the wait would be one frame of 1.5 s


def test_a_painter_that_cannot_make_a_context_leaves_the_drawing_to_the_ui_thread(workdir: Path, drive,
                                                                                every_picture_over_budget,
                                                                                monkeypatch: pytest.MonkeyPatch):
    import moderngl

    made = moderngl.create_context

    def refused(*args: object, **kwargs: object):
        if kwargs.get("standalone"):
            raise Exception("EGL: no display")  # what glcontext raises where EGL is missing
        return made(*args, **kwargs)

    monkeypatch.setattr(moderngl, "create_context", refused)
    app = in_window(EditorApp(workdir / "presets" / "tutorial20.json"))
    seen: dict[str, object] = {}

    def test(ctx):
        pause(ctx)
        assert wait_until(ctx, lambda: app.viewport.painter is None, frames=300)
        ctx.set_ref("Lights")
        ctx.item_input_value(f"**/light{app.state.selected}/Diffuse", 0.37)
        ctx.yield_(5)
        seen["full"] = app.viewport.shown_size == app.viewport.image_size
        seen["options"] = app.state.options
        seen["error"] = app.viewport.error

    drive(app, test)
    assert seen["full"] and seen["error"] is None, seen
    assert isinstance(seen["options"], RenderOptions)


def test_a_result_ready_after_the_window_closed_wakes_nothing(editor, drive, capfd: pytest.CaptureFixture):
    """A worker (the painter, autosave, an inspect view) may finish after the window ended: its wake-up then
    posts no event to a GLFW that is gone (which printed "Glfw Error 65537: ... not initialized")."""
    from lighteditor.editor.glfw_library import wake

    drive(editor(), pause)
    capfd.readouterr()
    wake()
    out, err = capfd.readouterr()
    assert "Glfw Error" not in out + err
