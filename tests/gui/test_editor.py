"""The editor through its real GUI: widgets clicked and dragged by the ImGui test engine."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from gui_steps import CTRL, SHIFT, Key, edit_file, open_with_dialog, pause, run_until_the_app_quits, wait_until
from imgui_bundle import imgui

from lighteditor.editor import widgets
from lighteditor.editor.app import EditorApp


def test_drag_the_orange_diffuse_add_delete_undo_redo(editor, drive):
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        assert state.playing and state.time > 0  # the tutorial's chase plays when it opens
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        assert state.selected == 0
        before = state.scene.point_lights[0].diffuse_intensity
        ctx.item_drag_with_delta("**/light0/Diffuse", (60, 0))
        after = state.scene.point_lights[0].diffuse_intensity
        assert after > before
        seen["after"] = after
        ctx.item_click("**/Add")
        assert len(state.scene.point_lights) == 3
        ctx.item_click("**/Delete")
        assert len(state.scene.point_lights) == 2
        ctx.key_press(CTRL | Key.z)  # the delete
        assert len(state.scene.point_lights) == 3
        ctx.key_press(CTRL | Key.z)  # the add
        assert len(state.scene.point_lights) == 2
        ctx.key_press(CTRL | Key.z)  # the whole drag, one step
        assert state.scene.point_lights[0].diffuse_intensity == before
        ctx.key_press(CTRL | SHIFT | Key.z)
        assert state.scene.point_lights[0].diffuse_intensity == after
        ctx.key_press(CTRL | Key.y)
        assert len(state.scene.point_lights) == 3
        ctx.yield_(2)
        assert app.title.endswith("* - lighteditor")

    drive(app, test)
    assert seen["after"] > 0.5






def test_save_reopen_and_compare(workdir: Path, drive):
    from lighteditor.scene.presets import load_preset

    preset = workdir / "presets" / "tutorial20.json"
    app = EditorApp(preset)
    state = app.state
    kept = {}

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_click("**/blue")
        ctx.item_drag_with_delta("**/light1/Ambient", (40, 0))
        ctx.item_click("**/Add")
        ctx.item_input_value("**/light2/Name", "new lamp")
        assert state.dirty
        ctx.key_press(CTRL | Key.s)
        ctx.yield_(2)
        assert not state.dirty
        assert not app.title.endswith("* - lighteditor")
        kept["edited"] = state.scene.copy()
        ctx.key_press(CTRL | Key.n)  # a new, untitled document, then the saved file again
        ctx.yield_(2)
        assert state.document.path is None and len(state.scene.point_lights) == 2
        open_with_dialog(ctx, preset)
        assert state.document.path == preset.resolve()
        kept["reopened"] = state.scene.copy()

    drive(app, test)
    assert kept["reopened"] == kept["edited"]
    assert kept["reopened"].point_lights[2].name == "new lamp"
    assert kept["reopened"].point_lights[1].ambient_intensity > 0
    assert load_preset(preset) == kept["edited"]
    import json

    assert str(preset.resolve()) in json.loads((workdir / "config" / "recent.json").read_text())


def test_viewport_pixels_equal_the_headless_render(editor, workdir: Path, drive):
    import numpy as np
    from imgui_bundle.immapp import testing
    from PIL import Image

    import lighteditor

    app = editor("tutorial20-elevated.json")
    state = app.state
    shot = workdir / "window.png"
    kept = {}

    def test(ctx):
        pause(ctx)
        state.time = 2.0
        state.show_radius = False  # overlays aside, the picture itself is compared
        state.selected = None  # no gizmo drawn over it
        ctx.mouse_teleport_to_pos((4, 796))  # the test engine draws its cursor: keep it off the picture
        ctx.yield_(3)
        testing.capture(ctx, str(shot))
        ctx.yield_(1)
        kept["rect"] = (int(app.viewport.image_min.x), int(app.viewport.image_min.y), *app.viewport.image_size)
        kept["scene"] = state.view_scene().copy()
        kept["time"] = state.time
        app.call_in_frame(lambda: kept.update(texture=app.viewport.read_pixels()))  # GL on the UI thread
        ctx.yield_(2)

    drive(app, test)
    x, y, w, h = kept["rect"]
    with Image.open(shot) as image:
        window = np.asarray(image.convert("RGB"))[y:y + h, x:x + w]
    markers = np.zeros((h, w), dtype=bool)  # light markers are drawn over the picture: leave them out
    headless = lighteditor.render(kept["scene"], (w, h), time=kept["time"])
    for light in kept["scene"].point_lights:
        from lighteditor.scene.camera import view_projection

        clip = view_projection(kept["scene"].camera, (w, h)) @ np.array([*light.position_at(kept["time"]), 1.0])
        if clip[3] > 0:
            px = (clip[0] / clip[3] * 0.5 + 0.5) * w
            py = (0.5 - clip[1] / clip[3] * 0.5) * h
            yy, xx = np.ogrid[:h, :w]
            markers |= (xx - px) ** 2 + (yy - py) ** 2 <= 10 ** 2
    assert np.abs(kept["texture"].astype(int) - headless.astype(int)).max() <= 1
    difference = np.abs(window.astype(int) - headless.astype(int)).max(axis=2)
    assert difference[~markers].max() <= 1, np.argwhere(difference > 1)[:10]
    assert (headless[~markers] > 0).any()  # a real picture, not two black ones


def test_a_broken_preset_shows_its_error_and_changes_nothing(editor, workdir: Path, drive):
    broken = workdir / "broken.json"
    text = (workdir / "presets" / "torches.json").read_text().replace('"fov_y": 60', '"fov_y": 0')
    broken.write_text(text)
    app = editor()
    state = app.state

    def test(ctx):
        before = state.scene.copy()
        open_with_dialog(ctx, broken)
        assert ctx.item_exists("//Problem/OK")
        assert "camera.fov_y: must be > 0" in app.question.text
        ctx.item_click("//Problem/OK")
        assert state.scene == before and state.document.path.name == "tutorial20.json"
        ctx.set_ref("Lights")
        ctx.item_click("**/Add")  # still running and answering
        assert len(state.scene.point_lights) == 3

    drive(app, test)


def test_a_typed_value_beyond_the_slider_range_is_kept(editor, drive):
    app = editor()
    state = app.state

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", 7.5)  # the slider goes to 2
        assert state.scene.point_lights[0].diffuse_intensity == 7.5
        ctx.item_input_value("**/light0/Diffuse", -3.0)  # intensities stay >= 0: refused, with the reason
        assert state.scene.point_lights[0].diffuse_intensity == 7.5
        assert any("Diffuse: -3 is outside 0 to inf" in note for note in widgets.refusal_notes())
        ctx.item_input_value("**/sun/Elevation", -30.0)
        x, y, z = state.scene.sun.direction
        assert abs(x * x + y * y + z * z - 1) < 1e-9 and abs(y + 0.5) < 1e-6

    drive(app, test)


def test_range_helper_motion_toggle_and_solo(editor, drive):
    from lighteditor.scene.falloff import attenuation_for_range

    app = editor()
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        ctx.item_input_value("**/light0/Range", 20.0)
        ctx.item_click("**/light0/Set from range")
        assert state.scene.point_lights[0].attenuation == attenuation_for_range(20.0)
        motion = state.scene.point_lights[0].motion
        ctx.item_uncheck("**/light0/Motion")
        assert state.scene.point_lights[0].motion is None
        ctx.item_check("**/light0/Motion")
        assert state.scene.point_lights[0].motion == motion  # switched back on as it was
        ctx.item_click("**/row1/S##solo")  # solo the blue light: a view state
        assert state.solo == 1 and not state.history.can_redo
        ctx.yield_(2)
        app.call_in_frame(lambda: kept.update(solo=app.viewport.read_pixels()))
        ctx.item_click("**/row1/S##solo")
        assert state.solo is None
        ctx.item_uncheck("**/row1/##enabled")  # mute the blue light
        assert not state.scene.point_lights[1].enabled
        ctx.yield_(2)
        app.call_in_frame(lambda: kept.update(muted=app.viewport.read_pixels()))
        ctx.yield_(2)

    drive(app, test)
    # Soloing blue leaves no orange light (red channel from the sun only, which is tiny); muting
    # blue leaves no blue light.
    assert kept["solo"][..., 0].max() < kept["muted"][..., 0].max()
    assert kept["muted"][..., 2].max() < kept["solo"][..., 2].max()






def test_the_open_file_reloads_when_it_changes_on_disk(workdir: Path, drive):
    preset = workdir / "presets" / "studio.json"
    app = EditorApp(preset)
    state = app.state

    def test(ctx):
        edit_file(preset, '"name": "key"', '"name": "key light"')
        assert wait_until(ctx, lambda: state.scene.point_lights[0].name == "key light")
        assert not state.dirty
        # With unsaved edits it asks first, and "Keep mine" keeps them.
        ctx.set_ref("Lights")
        ctx.item_click("**/Add")
        edit_file(preset, '"name": "fill"', '"name": "fill light"')
        assert wait_until(ctx, lambda: ctx.item_exists("//File changed on disk/Keep mine"))
        ctx.item_click("//File changed on disk/Keep mine")
        assert len(state.scene.point_lights) == 4 and state.scene.point_lights[1].name == "fill"
        edit_file(preset, '"name": "rim"', '"name": "rim light"')
        assert wait_until(ctx, lambda: ctx.item_exists("//File changed on disk/Reload"))
        ctx.item_click("//File changed on disk/Reload")
        assert len(state.scene.point_lights) == 3 and state.scene.point_lights[2].name == "rim light"

    drive(app, test)


def test_unsaved_changes_are_never_lost_without_asking(workdir: Path, drive):
    preset = workdir / "presets" / "tutorial20.json"
    app = EditorApp(preset)
    state = app.state

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_click("**/Add")
        ctx.key_press(CTRL | Key.n)
        ctx.yield_(2)
        assert ctx.item_exists("//Unsaved changes/Cancel")
        ctx.item_click("//Unsaved changes/Cancel")
        assert len(state.scene.point_lights) == 3
        app.files.on_drop(None, [str(workdir / "presets" / "studio.json")])  # a file dropped on the window
        ctx.yield_(2)
        ctx.item_click("//Unsaved changes/Cancel")
        assert state.document.path == preset.resolve()
        ctx.key_press(CTRL | Key.q)
        ctx.yield_(2)
        ctx.item_click("//Unsaved changes/Cancel")
        assert not app.runner_params.app_shall_exit
        app.files.on_drop(None, [str(workdir / "presets" / "studio.json")])
        ctx.yield_(2)
        ctx.item_click("//Unsaved changes/Save")  # saves, then opens the dropped file
        assert state.document.path.name == "studio.json"
        ctx.set_ref("Lights")
        ctx.item_click("**/Delete")
        from lighteditor.editor.glfw_library import glfw

        window = app._window
        glfw.set_window_should_close(window, True)  # the window's close button
        app.files.on_close(window)
        assert not glfw.window_should_close(window)
        ctx.yield_(2)
        ctx.item_click("//Unsaved changes/Cancel")
        ctx.key_press(CTRL | Key.n)
        ctx.yield_(2)
        ctx.item_click("//Unsaved changes/Discard")
        assert state.document.path is None

    drive(app, test)
    from lighteditor.scene.presets import load_preset

    assert len(load_preset(preset).point_lights) == 3  # "Save" wrote the added light
    assert len(load_preset(workdir / "presets" / "studio.json").point_lights) == 3  # "Discard" did not


def test_quit_after_discarding_exits(workdir: Path):
    preset = workdir / "presets" / "torches.json"
    before = preset.read_text()
    app = EditorApp(preset)

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_click("**/Add")
        ctx.key_press(CTRL | Key.q)
        ctx.yield_(2)
        assert ctx.item_exists("//Unsaved changes/Discard")
        ctx.item_click("//Unsaved changes/Discard")  # the editor quits here: nothing after it runs

    run_until_the_app_quits(app, test)  # fails if the editor is still running after Discard
    assert preset.read_text() == before


def test_shader_hot_reload_shows_the_error_and_keeps_drawing(editor, workdir: Path, drive):
    shader = workdir / "shaders" / "lighting.fs"
    good = shader.read_text()
    app = editor("tutorial20-elevated.json", shader_dir=workdir / "shaders")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        ctx.yield_(3)
        app.call_in_frame(lambda: kept.update(before=app.viewport.read_pixels()))
        broken = good.replace("FragColor = TextureLinear(gSampler, TexCoord0.xy) * TotalLight;",
                              "FragColor = TextureLinear(gSampler, TexCoord0.xy) * TotalLight\\n;oops")
        shader.write_text(broken)
        assert wait_until(ctx, lambda: app.shader_error is not None)
        kept["error"] = app.shader_error
        # still draws, with the last good program
        state.set_light(0, replace(state.scene.point_lights[0], diffuse_intensity=2.0))
        ctx.yield_(3)
        app.call_in_frame(lambda: kept.update(during=app.viewport.read_pixels()))
        # The fix: the shader now paints everything in half its colour.
        shader.write_text(good.replace("* TotalLight;", "* TotalLight * 0.5;"))
        assert wait_until(ctx, lambda: app.shader_error is None)
        ctx.yield_(3)
        app.call_in_frame(lambda: kept.update(after=app.viewport.read_pixels()))
        ctx.yield_(2)

    drive(app, test)
    assert kept["error"].startswith("lighting.fs:") and "error" in kept["error"]
    assert kept["during"].max() > kept["before"].max()  # brighter: drawn by the last good program
    assert 0 < kept["after"].max() < kept["during"].max()  # the edited shader is in use


def test_mouse_orbits_pans_and_zooms_the_view_not_the_preset(editor, drive):
    app = editor("tutorial20-elevated.json")
    state = app.state
    original = state.scene.camera

    def test(ctx):
        pause(ctx)
        state.selected = None  # no gizmo under the mouse
        ctx.mouse_move("**/canvas")
        ctx.mouse_drag_with_delta((120, 0))
        orbited = state.view_camera
        assert orbited.position != original.position and orbited.target == original.target
        ctx.mouse_drag_with_delta((0, 40), imgui.MouseButton_.right)
        assert state.view_camera.target != original.target
        before = state.view_camera
        ctx.mouse_wheel_y(3)
        import numpy as np

        def distance(c):
            return np.linalg.norm(np.subtract(c.position, c.target))

        assert distance(state.view_camera) < distance(before)
        assert state.scene.camera == original and not state.dirty
        ctx.item_click("**/Save camera")
        assert state.scene.camera == state.view_camera and state.dirty
        ctx.key_press(CTRL | Key.z)
        assert state.scene.camera == original
        ctx.item_click("**/Reset camera")
        assert state.view_camera == original

    drive(app, test)


def test_nothing_is_redrawn_while_nothing_changes(editor, drive):
    app = editor()
    state = app.state

    def test(ctx):
        pause(ctx)
        ctx.mouse_teleport_to_pos((4, 796))
        # auto (the default) picks in the background, and its pick landing redraws once: wait for it first
        assert wait_until(ctx, lambda: " -> " in app.status_text(), 2000)
        ctx.yield_(3)
        drawn = app.viewport.frames_drawn
        frames = app.frames
        ctx.yield_(30)
        assert app.frames >= frames + 30 and app.viewport.frames_drawn == drawn
        state.time = 3.0  # a change: one new frame
        ctx.yield_(5)
        assert app.viewport.frames_drawn == drawn + 1

    drive(app, test)


def test_the_accuracy_window_measures_without_freezing(editor, drive):
    app = editor("grid64.json")

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Accuracy")
        frames = app.frames
        ctx.item_click("**/Measure error")
        assert wait_until(ctx, lambda: app.accuracy.measurement.result is not None, 2000)
        assert app.frames > frames + 2  # frames kept coming while the reference computed
        result = app.accuracy.measurement.result
        assert result.pixels > 1000 and result.max_steps <= 1 and result.non_finite == 0

    drive(app, test)


def test_status_bar_reports_frame_time_lights_and_renderer(editor, workdir: Path, drive):
    app = editor("torches.json")
    kept = {}

    def test(ctx):
        ctx.yield_(10)
        kept["status"] = app.status_text()
        ctx.set_ref("Lights")
        ctx.item_uncheck("**/row1/##enabled")
        kept["muted"] = app.status_text()
        ctx.item_click("**/row1/S##solo")  # solo the muted light: only it is lit
        kept["solo"] = app.status_text()

    drive(app, test)
    assert (workdir / "config" / "layout.ini").is_file()  # the docked layout is kept between runs
    status = kept["status"]
    assert "frame " in status and " ms" in status and "view " in status
    assert "8 of 8 lights lit" in status and "llvmpipe" in status
    assert "7 of 8 lights lit" in kept["muted"]
    assert "1 of 8 lights lit" in kept["solo"]  # honours solo, as the light table and markers do


def test_screenshot_flag_draws_frames_saves_the_window_and_exits(workdir: Path):
    import os
    import subprocess
    import sys

    import numpy as np
    from PIL import Image

    out = workdir / "editor.png"
    result = subprocess.run([sys.executable, "-m", "lighteditor", "edit", str(workdir / "presets" / "grid64.json"),
                             "--screenshot", str(out), "--frames", "8"], capture_output=True, text=True,
                            env=os.environ, timeout=120)
    assert result.returncode == 0, result.stderr
    with Image.open(out) as image:
        pixels = np.asarray(image.convert("RGB"))
    assert pixels.shape == (800, 1280, 3)
    right = pixels[100:700, 500:1200]  # the viewport: the grid's coloured lights
    assert right.max() > 100 and len(np.unique(right.reshape(-1, 3), axis=0)) > 500


def test_gizmo_drag_moves_the_selected_light(editor, drive):
    import numpy as np

    from lighteditor.scene.camera import view_projection

    app = editor("studio.json")
    state = app.state

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_click("**/key")
        ctx.yield_(3)
        light = state.scene.point_lights[0]
        start = light.position
        w, h = app.viewport.image_size
        vp = view_projection(state.view_camera, (w, h))

        def screen(p):
            c = vp @ np.array([*p, 1.0])
            return np.array([app.viewport.image_min.x + (c[0] / c[3] * 0.5 + 0.5) * w,
                             app.viewport.image_min.y + (0.5 - c[1] / c[3] * 0.5) * h])

        centre = screen(start)
        along_x = screen((start[0] + 0.1, start[1], start[2])) - centre
        along_x /= np.linalg.norm(along_x)
        # ImGuizmo's arrows are about a tenth of the viewport's height long: grab the x arrow's middle.
        grab = centre + along_x * 0.06 * h
        ctx.mouse_move_to_pos(tuple(grab))
        ctx.yield_(2)
        ctx.mouse_down(0)
        for step in range(1, 11):
            ctx.mouse_move_to_pos(tuple(grab + along_x * 6 * step))
        ctx.mouse_up(0)
        ctx.yield_(2)
        moved = state.scene.point_lights[0].position
        assert moved[0] > start[0] + 0.1 and moved[1:] == pytest.approx(start[1:])
        assert state.view_camera == state.scene.camera  # the drag moved the light, not the view
        ctx.key_press(CTRL | Key.z)
        assert state.scene.point_lights[0].position == start  # one drag, one step

    drive(app, test)


def test_slow_frames_drop_resolution_while_dragging_and_refine_after(editor, drive, monkeypatch):
    import lighteditor.editor.viewport as viewport

    monkeypatch.setattr(viewport, "FRAME_BUDGET_MS", 0.01)  # every frame is too slow, as with many lights
    app = editor("grid64.json")
    kept = {}

    def test(ctx):
        pause(ctx)
        ctx.yield_(3)
        wait_until(ctx, lambda: app.viewport.up_to_date)
        kept["full"] = app.viewport.shown_size
        app.viewport.drawn_sizes.clear()
        ctx.set_ref("Lights")
        ctx.item_drag_with_delta("**/sun/Diffuse", (80, 0))
        ctx.yield_(3)
        wait_until(ctx, lambda: app.viewport.up_to_date)  # the full picture is drawn off the UI thread
        kept["sizes"] = list(app.viewport.drawn_sizes)
        kept["shown"] = app.viewport.shown_size

    drive(app, test)
    full, sizes = kept["full"], kept["sizes"]
    assert kept["shown"] == full  # refined once the drag ended
    assert any(size[0] < full[0] for size in sizes)  # reduced while dragging


def test_switching_the_method_live(editor, drive):
    import numpy as np

    from lighteditor.gpu.options import RenderOptions

    app = editor("grid64.json")
    state = app.state
    assert state.options.method == "auto" and state.options.max_error == 1.0  # the default
    state.options = RenderOptions.parse("forward")
    kept = {}

    def test(ctx):
        pause(ctx)
        state.selected = None
        ctx.yield_(3)
        wait_until(ctx, lambda: app.viewport.up_to_date)  # a picture drawn off the UI thread may be on its way
        app.call_in_frame(lambda: kept.update(forward=app.viewport.read_pixels()))
        ctx.item_click("Method")
        ctx.item_click("//##Combo_00/culled")
        assert state.options.method == "culled"
        ctx.yield_(3)
        wait_until(ctx, lambda: app.viewport.up_to_date)
        app.call_in_frame(lambda: kept.update(culled=app.viewport.read_pixels()))
        ctx.item_click("Method")
        ctx.item_input_value("//##Combo_00/##custom", "vertex:cells=2")
        assert state.options.label() == "vertex:cells=2"
        ctx.yield_(3)
        wait_until(ctx, lambda: app.viewport.up_to_date)
        app.call_in_frame(lambda: kept.update(vertex=app.viewport.read_pixels()))
        ctx.item_click("Method")
        ctx.item_input_value("//##Combo_00/##custom", "magic")
        ctx.yield_(3)
        assert ctx.item_exists("//Problem/OK") and "method must be one of" in app.question.text
        ctx.item_click("//Problem/OK")
        assert state.options.label() == "vertex:cells=2"
        ctx.item_click("Method")
        ctx.item_input_value("//##Combo_00/##custom", "culled:budget=0.5,eps=0.1")  # alternatives: refused
        ctx.yield_(3)
        assert ctx.item_exists("//Problem/OK") and "budget and eps are alternatives" in app.question.text
        ctx.item_click("//Problem/OK")
        assert state.options.label() == "vertex:cells=2"
        ctx.yield_(2)
        ctx.item_click("Method")
        ctx.item_click("//##Combo_00/auto")
        # auto chooses in the background (numba's first compile alone can take 20 s on a cold cache); the status
        # bar names its pick when it has one
        wait_until(ctx, lambda: " -> " in app.status_text(), 2000)
        kept["status"] = app.status_text()
        kept["why"] = app.auto_reason()  # the status bar's tooltip

    drive(app, test)
    assert "auto -> " in kept["status"], kept["status"]
    picked = kept["status"].split("auto -> ")[1].split()[0]
    assert kept["why"].startswith(f"auto:max_error=1 picked {picked} for a job of 60 frames: ")  # the editor's horizon
    assert "forward" in kept["why"]
    difference = np.abs(kept["culled"].astype(int) - kept["forward"].astype(int))
    assert difference.max() <= 1  # culled within its budget of half a step holds one step on grid64
    assert np.abs(kept["vertex"].astype(int) - kept["forward"].astype(int)).max() > 10  # 2x2 cells cannot
