"""The inspect views, compare, the probe and the colour entry, driven through the real editor."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import gui_steps
import numpy as np
import pytest
from imgui_bundle import imgui

from lighteditor.editor.app import WINDOW_SIZE, EditorApp
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.inspection import error_map, heat_colours, lights_everywhere
from lighteditor.maths.reference import render_reference
from lighteditor.scene.colour import kelvin_to_rgb, with_intensity
from lighteditor.scene.model import Scene

Key = imgui.Key
CTRL, SHIFT = Key.mod_ctrl, Key.mod_shift


def pause(ctx) -> None:
    ctx.set_ref("Viewport")
    ctx.item_click("**/Pause")
    ctx.mouse_teleport_to_pos((4, 796))  # the test engine's cursor off the picture


def wait_for_view(ctx, app, frames: int = 600) -> bool:
    views = app.viewport_panel.inspect
    ctx.yield_(2)  # a drag that just ended asks for the full-size view on the next frame (progressive)
    for _ in range(frames):
        if views.shown is not None and views.shown.key == views._wanted and not views.busy():
            return True
        ctx.yield_(1)
    return False


def window_region(app, shot: Path) -> np.ndarray:
    from PIL import Image

    x, y = int(app.viewport.image_min.x), int(app.viewport.image_min.y)
    w, h = app.viewport.image_size
    with Image.open(shot) as image:
        return np.asarray(image.convert("RGB"))[y:y + h, x:x + w]


def test_lights_per_pixel_view_shows_the_methods_counts(editor, workdir: Path, drive):
    from imgui_bundle.immapp import testing

    app = editor("grid64.json", window=WINDOW_SIZE)  # the window's pixels against the view's: few edges
    state, views = app.state, app.viewport_panel.inspect
    shot = workdir / "window.png"
    kept = {}

    def test(ctx):
        pause(ctx)
        state.options = RenderOptions.parse("forward")
        state.show_markers = state.show_radius = False
        state.selected = None
        ctx.key_press(Key._2)
        assert views.state.view == "lights per pixel" and wait_for_view(ctx, app)
        kept["forward"] = views.shown
        state.options = RenderOptions.parse("culled:eps=0.02")
        ctx.yield_(1)
        assert wait_for_view(ctx, app)
        ctx.yield_(2)
        testing.capture(ctx, str(shot))
        kept["culled"] = views.shown
        kept["scene"] = state.view_scene().copy()
        kept["size"] = app.viewport.image_size
        kept["status"] = app.status_text()

    drive(app, test)
    forward, culled, size = kept["forward"], kept["culled"], kept["size"]
    expected = lights_everywhere(kept["scene"], size, 64)
    assert (forward.pixels == heat_colours(expected, 64)).all() and forward.top == 64
    assert 0 < culled.top < 64 and "up to" in kept["status"]
    # The window shows the view's pixels (the colour bar and the marked pixel aside).
    window = window_region(app, workdir / "window.png")
    same = (np.abs(window.astype(int) - culled.pixels.astype(int)).max(axis=2) <= 1).mean()
    assert same > 0.97


def test_one_light_view_leaves_the_scene_and_history_alone(editor, drive):
    from lighteditor.gpu.headless import headless
    from lighteditor.scene.light_table import LightTable

    app = editor("tutorial20-elevated.json")
    state, views = app.state, app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        state.time = 2.0
        state.selected = 1
        revision, undoable = state.revision, state.history.can_undo
        ctx.key_press(Key._3)
        assert wait_for_view(ctx, app)
        kept["pixels"] = views.shown.pixels
        kept["scene"] = state.view_scene().copy()
        kept["size"] = app.viewport.image_size
        assert state.revision == revision and state.history.can_undo == undoable and not state.dirty
        ctx.key_press(Key._3)  # again: back to the picture
        assert views.state.view == "picture"

    drive(app, test)
    scene: Scene = kept["scene"]
    alone = dataclasses.replace(scene, sun=dataclasses.replace(scene.sun, color=(0.0, 0.0, 0.0)))
    light = scene.point_lights[1]
    table = LightTable.from_lights([1], [light])
    with headless() as renderer:
        expected = renderer.render(alone, kept["size"], 2.0, lights=table)
    assert np.abs(kept["pixels"].astype(int) - expected.astype(int)).max() <= 1
    assert kept["pixels"][..., 2].max() > 50 and kept["pixels"][..., 0].max() < 10  # the blue light only


def test_error_view_marks_the_worst_pixel(editor, drive):
    app = editor("grid64.json")
    state, views = app.state, app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        state.options = RenderOptions.parse("culled:eps=0.05")  # a method that is wrong somewhere
        frames = app.frames
        ctx.key_press(Key._4)
        assert wait_for_view(ctx, app)
        assert app.frames > frames + 2  # the reference ran in the background
        kept["shown"] = views.shown
        kept["scene"] = state.view_scene().copy()
        kept["time"] = state.time

    drive(app, test)
    shown = kept["shown"]
    size = (shown.pixels.shape[1], shown.pixels.shape[0])
    import lighteditor

    picture = lighteditor.render(kept["scene"], size, time=kept["time"], method="culled:eps=0.05")
    reference, mask = render_reference(kept["scene"], size, kept["time"])
    expected = error_map(picture, reference, mask)
    assert expected.worst > 1 and shown.top == expected.worst and shown.marker == expected.worst_pixel
    assert (shown.pixels == heat_colours(expected.steps, expected.worst)).all()
    assert f"worst {expected.worst} steps" in shown.summary


def test_the_error_view_and_compare_measure_a_soloed_light_against_itself(editor, drive):
    app = editor("tutorial20-elevated.json")
    state, views = app.state, app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        state.options = RenderOptions.parse("forward")  # exact: within 1 step of the reference
        state.solo = 0  # the reference lit every light: forward read 86 steps off
        ctx.key_press(Key._4)
        assert wait_for_view(ctx, app)
        kept["error"] = views.shown.top
        views.state.view, views.state.against = "compare", "reference"
        ctx.yield_(2)
        assert wait_for_view(ctx, app)
        kept["compare"] = views.shown.summary

        views.state.view = "picture"
        ctx.menu_click("//##MainMenuBar/View##kdsflmkdflm/Compare settings/Compare against snapshot A")  # none
        # taken yet: B was compared with itself, a perfect 0
        kept["snapshot"] = views.state.snapshot is not None and views.state.view == "compare"

    drive(app, test)
    assert kept["error"] <= 1, kept
    assert "worst 0 steps" in kept["compare"] or "worst 1 steps" in kept["compare"], kept
    assert kept["snapshot"]  # A is the lighting as it was when asked


def test_compare_snapshot_wipe_side_by_side_and_difference(editor, drive):
    app = editor("tutorial20-elevated.json")
    state, views = app.state, app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        state.time = 2.0
        ctx.key_press(CTRL | SHIFT | Key.a)  # A: the lighting now
        assert views.state.view == "compare" and wait_for_view(ctx, app)
        assert "worst 0 steps" in app.status_text()
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        ctx.item_drag_with_delta("**/light0/Diffuse", (80, 0))  # B: brighter orange
        assert wait_for_view(ctx, app)
        a, b = views.shown.parts
        kept["a"], kept["b"] = a, b
        kept["status"] = app.status_text()
        views.state.wipe = 0.0
        ctx.yield_(2)
        kept["all_b"] = views.shown.pixels.copy()
        views.state.wipe = 1.0
        ctx.yield_(2)
        kept["all_a"] = views.shown.pixels.copy()
        ctx.key_press(Key.w)  # side by side
        assert views.state.show == "side by side" and wait_for_view(ctx, app)
        kept["side"] = views.shown.pixels.copy()
        kept["side status"] = app.status_text()
        ctx.key_press(Key.w)  # difference
        assert wait_for_view(ctx, app)
        kept["difference"] = views.shown
        kept["difference status"] = app.status_text()
        ctx.key_press(CTRL | Key.z)
        assert state.scene.point_lights[0].diffuse_intensity == views.state.snapshot.point_lights[0].diffuse_intensity

    drive(app, test)
    a, b = kept["a"], kept["b"]
    assert (kept["all_b"] == b).all() and (kept["all_a"] == a).all()
    worst = int(np.abs(a.astype(int) - b.astype(int)).max())
    assert worst > 5 and f"worst {worst} steps" in kept["status"]
    assert kept["side"].shape[1] == 2 * (a.shape[1] // 2)
    # Issue 24: side by side rendered each half at another aspect, so its RMSE differed from wipe's: now every
    # display shows the same two pictures of the full view (side by side at half scale) and one figure
    from lighteditor.maths.inspection import side_by_side

    assert (kept["side"] == side_by_side(a, b)).all()
    figures = [re.search(r"RMSE [0-9.]+ steps, worst [0-9]+ steps", kept[k]).group(0)
               for k in ("status", "side status", "difference status")]
    assert len(set(figures)) == 1, figures
    difference = kept["difference"]
    assert difference.legend.startswith("|A - B|") and difference.top == worst


def test_probe_tooltip_is_the_reference_at_that_pixel(editor, drive):
    app = editor("grid64.json")
    state, views = app.state, app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        ctx.key_press(Key.p)
        assert views.state.probe
        x0, y0 = app.viewport.image_min.x, app.viewport.image_min.y
        w, h = app.viewport.image_size
        ctx.mouse_move_to_pos((x0 + w * 0.5, y0 + h * 0.7))
        for _ in range(300):
            if views.probed is not None and views.probed[1] is not None:
                break
            ctx.yield_(1)
        kept["probe"] = views.probed[1]
        kept["scene"] = state.view_scene().copy()
        kept["time"] = state.time
        kept["size"] = (w, h)

    drive(app, test)
    found = kept["probe"]
    assert found is not None
    reference, _ = render_reference(kept["scene"], kept["size"], kept["time"])
    column, row = found.pixel
    assert found.final == pytest.approx(reference[row, column], abs=1e-12)
    assert len(found.lights) == 5 and found.lights[0].share >= found.lights[-1].share > 0


def test_kelvin_hex_and_intensity_entry(editor, drive):
    app = editor()
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_input_value("**/colour entry sun/##kelvin", 2700.0)
        kept["warm"] = state.scene.sun.color
        ctx.item_input_value("**/colour entry sun/##hex", "#336699")
        ctx.key_press(Key.enter)
        kept["hex"] = state.scene.sun.color
        ctx.item_input_value("**/colour entry sun/Kelvin, hex, x", 0.2)
        kept["scaled"] = state.scene.sun.color
        ctx.key_press(CTRL | Key.z)
        kept["undone"] = state.scene.sun.color

    drive(app, test)
    assert kept["warm"] == pytest.approx(kelvin_to_rgb(2700.0))  # the sun's colour had intensity 1
    assert kept["hex"] == pytest.approx((0x33 / 255, 0x66 / 255, 0x99 / 255))
    assert kept["scaled"] == pytest.approx(with_intensity(kept["hex"], 0.2))
    assert kept["undone"] == pytest.approx(kept["hex"])


def test_multi_select_edits_all_relatively_in_one_undo_step(editor, drive):
    app = editor("grid64.json")
    state = app.state
    selection = app.lights_panel.panel.selection
    kept = {}

    def test(ctx):
        pause(ctx)
        lights = state.scene.point_lights
        ctx.set_ref("Lights")
        ctx.item_click("**/grid 0-0")
        ctx.key_down(CTRL)
        ctx.item_click("**/grid 0-2")
        ctx.key_up(CTRL)
        ctx.key_down(SHIFT)
        ctx.item_click("**/grid 0-1")  # 0-0 .. 0-1 as the list shows them
        ctx.key_up(SHIFT)
        kept["selected"] = selection.indices(state)
        before = [light.diffuse_intensity for light in lights]
        ctx.item_drag_with_delta("**/light1/Diffuse", (60, 0))
        after = [light.diffuse_intensity for light in state.scene.point_lights]  # an edit makes a new scene
        kept["factors"] = [a / b for a, b in zip(after, before, strict=True)]
        ctx.key_press(CTRL | Key.z)  # one step for all three
        kept["undone"] = [light.diffuse_intensity for light in state.scene.point_lights] == before
        ctx.item_input_value("**/##filter", "grid 7")
        ctx.key_press(CTRL | Key.a)
        kept["filtered"] = selection.indices(state)
        kept["names"] = [lights[i].name for i in kept["filtered"]]

    drive(app, test)
    assert kept["selected"] == [0, 1, 2]
    factors = kept["factors"]
    assert factors[0] > 1.05 and factors[0] == pytest.approx(factors[1]) == pytest.approx(factors[2])
    assert all(f == 1.0 for f in factors[3:])
    assert kept["undone"]
    assert len(kept["filtered"]) == 8 and all(name.startswith("grid 7") for name in kept["names"])


@pytest.mark.slow
def test_ten_thousand_lights_select_all_and_edit(workdir: Path, drive):
    from lighteditor.scene.model import PointLight
    from lighteditor.scene.presets import load_preset, save_preset

    scene = dataclasses.replace(load_preset(workdir / "presets" / "grid64.json"), point_lights=[
        PointLight(f"spot {i}", position=(i % 100 * 0.1, 0.5, i // 100 * 0.2), diffuse_intensity=0.01 * (1 + i % 7))
        for i in range(10_000)])
    path = workdir / "many.json"
    save_preset(scene, path)
    # The picture at 320x200 (the window's size is the same): what is tested is the selection and the edit, and
    # on llvmpipe a full-size picture of 10,000 culled lights costs seconds a frame, most of this test's time
    app = gui_steps.in_window(EditorApp(path, render_size=(320, 200)))
    state = app.state
    state.options = RenderOptions.parse("culled")  # forward would shade 10,000 lights at every pixel
    state.show_markers = False
    kept = {}

    def test(ctx):
        ctx.mouse_teleport_to_pos((4, 796))  # nothing moves: no Pause to press
        ctx.set_ref("Lights")
        ctx.key_press(CTRL | Key.a)
        kept["count"] = len(app.lights_panel.panel.selection.indices(state))
        before = [light.diffuse_intensity for light in state.scene.point_lights]
        frames = app.frames
        ctx.item_drag_with_delta(f"**/light{state.selected}/Diffuse", (40, 0))
        kept["frames"] = app.frames - frames
        after = [light.diffuse_intensity for light in state.scene.point_lights]
        kept["ratios"] = {round(a / b, 9) for a, b in zip(after, before, strict=True)}

    drive(app, test)
    assert kept["count"] == 10_000
    assert len(kept["ratios"]) == 1 and next(iter(kept["ratios"])) > 1.0
    assert kept["frames"] > 2


def test_every_key_is_in_its_menu_entry_and_in_help_keys(editor, drive):
    app = editor()
    table = app.commands.table
    kept = {}

    def test(ctx):
        ctx.menu_click("//##MainMenuBar/Help/Keys")
        ctx.yield_(2)
        kept["opened"] = True

    drive(app, test)
    assert kept["opened"]
    for command in table:
        assert bool(command.chords) == bool(command.shortcut), command.label  # a key is shown where it works
    labels = {command.label for command in table if command.shortcut}
    assert {"Lights per pixel", "Compare", "Pixel probe", "Snapshot A", "Select all lights", "Undo"} <= labels


def test_a_from_a_preset_file_is_its_lighting_over_bs_ground_and_material(workdir: Path, drive):
    """Issue 24: 'A from preset file' took that file's ground and material too, so RMSE and worst measured the
    ground. The same lights in a file with another ground and material compare as equal now."""
    preset = workdir / "presets" / "tutorial20-elevated.json"
    other = json.loads(preset.read_text())
    other["ground"] = {"origin": [0, 0, 1], "size": [40, 40], "texture": None}
    other["material"] = {"specular_intensity": 1.0, "specular_power": 32}
    other_path = workdir / "same-lights-other-ground.json"
    other_path.write_text(json.dumps(other))
    app = gui_steps.in_window(EditorApp(preset))
    views = app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        assert views.load_a(other_path) is None
        assert wait_for_view(ctx, app)
        kept["status"] = app.status_text()

    drive(app, test)
    assert "worst 0 steps" in kept["status"], kept["status"]
    assert "lights and sun over B's ground, material and camera" in kept["status"]


def test_compare_is_progressive_as_the_picture_is(editor, drive):
    """Issue 24: compare's A and B were drawn at full size every frame of a drag (at 10,000 lights seconds
    each); now at half size while the hand moves, at full size once it stops."""
    app = editor("tutorial20-elevated.json")
    state, views = app.state, app.viewport_panel.inspect
    kept = {}

    def test(ctx):
        pause(ctx)
        ctx.key_press(CTRL | SHIFT | Key.a)  # A: the lighting now
        assert wait_for_view(ctx, app)
        kept["still"] = views.shown.parts[1].shape
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        ctx.mouse_move(f"**/light{state.selected}/Diffuse")
        ctx.mouse_down()
        position = imgui.get_io().mouse_pos
        ctx.mouse_move_to_pos(imgui.ImVec2(position.x + 40, position.y))
        assert wait_for_view(ctx, app)
        kept["dragging"] = views.shown.parts[1].shape
        ctx.mouse_up()
        assert wait_for_view(ctx, app)
        kept["released"] = views.shown.parts[1].shape

    drive(app, test)
    height, width = kept["still"][:2]
    assert kept["dragging"][:2] == (height // 2, width // 2), kept
    assert kept["released"] == kept["still"], kept


def test_the_accuracy_result_is_whole_and_marked_stale_after_an_edit(editor, drive):
    from gui_steps import wait_until

    app = editor("tutorial20-elevated.json")
    state = app.state
    kept = {}

    def test(ctx):
        gui_steps.pause(ctx)
        ctx.set_ref("Accuracy")
        ctx.item_click("**/Measure error")
        assert wait_until(ctx, lambda: app.accuracy.measurement.result is not None, 2000)
        ctx.yield_(2)
        kept["rect"] = app.accuracy.result_rect
        assert not app.accuracy.stale(state)
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", 0.9)
        ctx.yield_(2)
        assert app.accuracy.stale(state) and app.accuracy.shown_text.startswith("Stale")

    drive(app, test)
    right, window_right = kept["rect"]
    assert right <= window_right  # wrapped inside the window, not cut at its edge


def test_the_accuracy_window_measures_what_the_viewport_lights_a_soloed_light_alone(editor, drive):
    from gui_steps import wait_until

    from lighteditor.gpu.options import RenderOptions

    app = editor("torches.json")
    measured = {}

    def test(ctx):
        gui_steps.pause(ctx)
        app.state.options = RenderOptions.parse("vertex:cells=1")  # two triangles: each light's error differs
        for solo in (None, 0):
            app.state.solo = solo
            ctx.yield_(2)
            ctx.set_ref("Accuracy")
            ctx.item_click("**/Measure error")
            assert wait_until(ctx, lambda: app.accuracy.measurement.result is not None, 2000)
            measured[solo] = app.accuracy.measurement.result

    drive(app, test)
    # At 320x180: all eight torches 11% within a step, the first alone 46% (it measured all eight, soloed or not)
    assert measured[0].within_one_step > measured[None].within_one_step + 0.2
