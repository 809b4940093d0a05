"""Issue 24, deliver 4: the viewport is drawn again only when the picture changes; widget activity alone (a
click in the list, typing in the filter, a field held active) never redraws it. At 10,000 lights one click
cost three frames of seconds: a reduced picture while the row was active, then the full one again."""

from __future__ import annotations

import pytest
from gui_steps import pause, wait_until

from lighteditor.editor import viewport as viewport_module


@pytest.fixture
def every_frame_over_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    # tutorial20 is cheap: with a budget of almost nothing every interactive frame is one a big scene would
    # reduce, so a redraw caused by widget activity alone shows as a reduced picture here too
    monkeypatch.setattr(viewport_module, "FRAME_BUDGET_MS", 1e-6)


def test_clicks_and_typing_that_change_nothing_drawn_never_redraw(editor, drive, every_frame_over_budget):
    app = editor()
    state = app.state
    seen = {}

    def drawn() -> int:
        return app.viewport.frames_drawn

    def test(ctx):
        pause(ctx)
        # auto's first pick arrives from the background and redraws (the method changed): wait for it
        assert wait_until(ctx, lambda: app.renderer.method("auto").poll() is not None)
        ctx.yield_(5)
        assert wait_until(ctx, lambda: app.viewport.up_to_date)  # a picture drawn off the UI thread is up
        full = app.viewport.image_size
        seen["full"] = app.viewport.shown_size == full
        before = drawn()
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")  # selecting a light: the markers are an overlay, not the picture
        ctx.item_click(f"**/row1/{state.scene.point_lights[1].name}")
        ctx.item_click("**/##filter")
        ctx.key_chars("ora")  # typing in the filter: the list changes, the picture does not
        ctx.yield_(3)
        ctx.key_chars_replace("")
        ctx.mouse_move(f"**/light{state.selected}/Name")
        ctx.mouse_down()  # a text field held active, nothing typed
        ctx.yield_(5)
        ctx.mouse_up()
        ctx.yield_(3)
        seen["widget frames"] = drawn() - before
        before = drawn()
        # a change of the picture: drawn, and at full size once at rest
        ctx.item_input_value(f"**/light{state.selected}/Diffuse", 0.37)
        ctx.yield_(5)
        assert wait_until(ctx, lambda: app.viewport.up_to_date)
        seen["edit frames"] = drawn() - before
        seen["full after edit"] = app.viewport.shown_size == full
        seen["selected"] = state.selected

    drive(app, test)
    assert seen["full"] and seen["full after edit"], seen
    assert seen["widget frames"] == 0, seen
    assert seen["edit frames"] >= 1, seen
