"""Steps the GUI tests share: driving the editor as a person does, and running it until it quits."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from imgui_bundle import imgui

CTRL, SHIFT, Key = imgui.Key.mod_ctrl, imgui.Key.mod_shift, imgui.Key
QUIT_FRAMES = 300  # an app that should quit and is still drawing after this many frames did not
# The editor's window in the GUI tests: llvmpipe's blending and Xvfb's copies cost by the pixel, and at this size an
# idle frame costs the editor's process about half the CPU of one at the default 1280x800 (8 ms, not 16), Xvfb's
# copies less too (the walks of test_hostile_walk.py are thousands of frames). Every item stays in reach (the
# engine scrolls to it); a test of the default layout or of the window's pixels keeps the default
# (lighteditor.editor.app.WINDOW_SIZE).
TEST_WINDOW = (640, 400)


def in_window(app, size: tuple[int, int] = TEST_WINDOW):
    """`app` (an EditorApp not yet run) opening a window of `size`: a test's config folder is fresh, so no saved
    geometry overrides it."""
    app.runner_params.app_window_params.window_geometry.size = size
    return app


def pause(ctx) -> None:
    """Stop the animation with the viewport's Pause button; the reference stays on the Viewport."""
    ctx.set_ref("Viewport")
    ctx.item_click("**/Pause")


def open_with_dialog(ctx, path: Path) -> None:
    ctx.key_press(CTRL | Key.o)
    ctx.yield_(2)
    ctx.item_click("//Open preset/##path")
    ctx.key_chars_replace(str(path))
    ctx.item_click("//Open preset/Open")
    ctx.yield_(2)


def wait_until(ctx, condition: Callable[[], bool], frames: int = 200) -> bool:
    for _ in range(frames):
        if condition():
            return True
        ctx.yield_(1)
    return condition()


def edit_file(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 2_000_000_000))  # a visibly newer file


def patient(runner_params) -> None:
    """Allow a GUI test 10 minutes (the engine's default, 60 s, is too short on a loaded machine)."""
    from lighteditor.editor.app import allow_slow_tests

    allow_slow_tests(runner_params)


def run_until_the_app_quits(app, test: Callable) -> None:
    """Run test(ctx), which ends with an action that must quit the editor.

    The test engine is told not to end the app itself, so only the editor can: if it is still
    drawing QUIT_FRAMES frames after the test's last step, this fails. An error of the test (an
    assertion, or an item the engine cannot find, which then stops the steps before the quitting
    one) fails it too.
    """
    from imgui_bundle.immapp import testing

    seen: dict = {"error": None, "done": False, "frames_after": 0, "stuck": False}

    def wrapped(ctx) -> None:
        try:
            test(ctx)
            if ctx.is_error():
                seen["error"] = AssertionError("the test engine reported an error: see its log above")
        except BaseException as error:
            seen["error"] = error
        seen["done"] = True

    prior = app.runner_params.callbacks.before_imgui_render

    def watchdog() -> None:
        prior()
        if seen["done"]:
            seen["frames_after"] += 1
            if seen["frames_after"] > QUIT_FRAMES:
                seen["stuck"] = True
                app.runner_params.app_shall_exit = True

    app.runner_params.callbacks.before_imgui_render = watchdog
    patient(app.runner_params)
    # raise_on_error is off only because the app, quitting as it should, leaves before the test
    # engine can mark the test finished; the errors it would raise are checked here instead.
    testing.run(test_function=wrapped, runner_params=app.runner_params, add_ons_params=app.add_ons,
                exit_after_test=False, raise_on_error=False)
    if seen["error"] is not None:
        raise seen["error"]
    assert not seen["stuck"], "the editor was still running after the quitting step"
