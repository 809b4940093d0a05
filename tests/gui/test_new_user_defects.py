"""The editor tried as a new user would (issue 7): each test drives the real GUI into one defect found
that way and holds the fix."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from gui_steps import CTRL, SHIFT, Key, pause

from lighteditor.editor import widgets
from lighteditor.editor.app import EditorApp


def test_non_finite_typed_values_are_refused_and_say_why(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        state.time = 1.5
        ctx.yield_(1)
        ctx.item_input_value("**/Time", "nan")  # turned the whole ground white
        assert state.time == 1.5
        kept["time"] = app.status_text() + " | " + (state.notice.text if state.notice else "")
        ctx.set_ref("Lights")
        colour = state.scene.point_lights[0].color
        ctx.item_input_value("**/light0/Colour/##X", "inf")  # drew the wrong colour, emptied the plot
        assert state.scene.point_lights[0].color == colour
        assert "Colour: " in state.notice.text and "not a finite number" in state.notice.text
        direction = state.scene.sun.direction
        ctx.item_input_value("**/sun/Azimuth", "nan")  # gave a NaN sun direction
        ctx.item_input_value("**/sun/Elevation", "nan")  # became +90 degrees: the sun shone from below
        assert state.scene.sun.direction == direction
        assert state.notice.text.startswith("Elevation: nan is not a finite number")
        for field in ("**/light0/Diffuse", "**/light0/Constant", "**/sun/Diffuse"):
            before = state.scene.copy()
            ctx.item_input_value(field, "inf")
            assert state.scene == before, field
        ctx.item_input_value("**/light0/Position/$$0/", "-inf")
        assert all(math.isfinite(c) for c in state.scene.point_lights[0].position)
        ctx.item_input_value("**/light0/Range", "nan")
        assert math.isfinite(app.lights_panel.panel.range_text)
        assert state.problem is None  # the scene is still a valid preset

    drive(app, test)
    assert "Time: nan is not a finite number; kept 1.5" in kept["time"]


def test_a_refusal_says_where_an_inf_came_from_and_goes_with_the_next_edit(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state
    seen = {}

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", "1e39")  # float32 makes it inf: the notice said only "inf"
        ctx.yield_(1)
        seen["refused"] = state.notice.text if state.notice else ""
        ctx.item_input_value("**/light0/Diffuse", 0.7)
        ctx.yield_(2)
        seen["after"] = state.notice  # "kept 0.5" no longer described the field

    drive(app, test)
    assert seen["refused"].startswith("Diffuse: inf is not a finite number (past 3.4e38, the largest float32")
    assert seen["after"] is None and state.scene.point_lights[0].diffuse_intensity == 0.7


def test_a_new_editor_shows_none_of_the_last_ones_refusals(workdir: Path, drive):
    # Notes are keyed by widget ID, which repeats across editors in one process: the last editor's
    # note under Diffuse showed in the next for its few seconds, then vanished and moved every field below.
    preset = workdir / "presets" / "tutorial20.json"
    first = EditorApp(preset)
    shown = {}

    def refuse(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", "inf")
        ctx.yield_(1)
        shown["first"] = widgets.refusal_notes()

    drive(first, refuse)
    assert any(note.startswith("Diffuse: inf is not a finite number") for note in shown["first"])
    second = EditorApp(preset)

    def look(ctx):
        ctx.yield_(2)
        shown["second"] = widgets.refusal_notes()

    drive(second, look)
    assert shown["second"] == []


def _save_as(ctx, path: Path) -> None:
    ctx.key_press(CTRL | SHIFT | Key.s)
    ctx.yield_(2)
    ctx.item_click("//Save preset as/##path")
    ctx.key_chars_replace(str(path))
    ctx.item_click("//Save preset as/Save")
    ctx.yield_(2)


def test_save_as_onto_an_existing_file_asks_first(workdir: Path, drive):
    studio = workdir / "presets" / "studio.json"
    before = studio.read_text()
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state

    def test(ctx):
        _save_as(ctx, studio)
        assert ctx.item_exists("//Replace file/Cancel") and "studio.json already exists" in app.question.text
        ctx.item_click("//Replace file/Cancel")
        assert studio.read_text() == before and state.document.path.name == "tutorial20.json"
        _save_as(ctx, studio)
        ctx.item_click("//Replace file/Replace")
        assert state.document.path == studio.resolve()

    drive(app, test)
    assert studio.read_text() != before and "tutorial 20" in json.loads(studio.read_text())["name"].lower()


def test_shortcuts_wait_while_a_dialog_is_open(workdir: Path, drive):
    studio = workdir / "presets" / "studio.json"
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state
    seen = {}

    def test(ctx):
        ctx.item_input_value("//Lights/**/light0/Diffuse", 1.25)  # unsaved: Ctrl+N would ask about it
        _save_as(ctx, studio)
        assert "studio.json already exists" in app.question.text
        for chord in (CTRL | Key.n, CTRL | Key.o, CTRL | Key.z, CTRL | Key.s):
            ctx.key_press(chord)
            ctx.yield_(2)
            seen[chord] = (app.question.title, app.file_dialog.title, state.scene.point_lights[0].diffuse_intensity)
        ctx.item_click("//Replace file/Cancel")

    drive(app, test)
    for chord, (question, dialog, diffuse) in seen.items():
        assert question == "Replace file" and dialog is None and diffuse == 1.25, chord  # nothing behind the question
    assert state.dirty and state.document.path.name == "tutorial20.json"


def test_typed_values_are_saved_as_the_shortest_decimal(workdir: Path, drive):
    preset = workdir / "presets" / "tutorial20.json"
    app = EditorApp(preset)
    state = app.state

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", 1.3)
        ctx.item_input_value("**/light0/Ambient", 0.7)
        ctx.item_input_value("**/light0/Position/$$1/", 1.1)
        ctx.key_press(CTRL | Key.s)
        ctx.yield_(2)
        assert not state.dirty

    drive(app, test)
    light = json.loads(preset.read_text())["point_lights"][0]
    assert '"diffuse_intensity": 1.3,' in preset.read_text() and light["diffuse_intensity"] == 1.3
    assert light["ambient_intensity"] == 0.7
    assert light["position"] == [7, 1.1, 10]  # the other components kept their exact values


def test_a_many_light_preset_opens_with_a_many_light_method(workdir: Path, drive):
    from lighteditor.scene.generate import light_field
    from lighteditor.scene.presets import save_preset

    crowded = workdir / "crowded.json"
    save_preset(light_field(400), crowded)
    app = EditorApp(crowded)
    state = app.state
    kept = {}

    def test(ctx):
        ctx.yield_(3)
        kept["status"] = app.status_text()
        kept["drawn"] = app.viewport.frames_drawn

    drive(app, test)
    # auto (the default) draws culled while it works out its pick: never forward's seconds a frame
    assert state.options.method == "auto" and not state.show_markers
    assert state.notice is not None and "400 lights: markers off" in state.notice.text
    assert kept["drawn"] >= 1 and "auto" in kept["status"]
    from lighteditor.gpu.auto import AutoMethod

    assert AutoMethod.interim(400) == "culled" and AutoMethod.interim(8) == "forward"


def test_a_switched_off_motion_comes_back_to_its_own_light_only(workdir: Path, drive):
    from gui_steps import open_with_dialog

    from lighteditor.scene.model import Motion

    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        orange = state.scene.point_lights[0].motion
        ctx.item_uncheck("**/light0/Motion")
        ctx.item_click("**/Delete")  # the blue light is light 0 now
        ctx.item_uncheck("**/light0/Motion")
        ctx.item_check("**/light0/Motion")
        assert state.scene.point_lights[0].motion != orange  # its own motion, not the orange one's
        assert state.scene.point_lights[0].name == "blue"
        ctx.item_uncheck("**/light0/Motion")
        open_with_dialog(ctx, workdir / "presets" / "studio.json")
        ctx.item_click("//Unsaved changes/Discard")
        ctx.yield_(2)
        ctx.set_ref("Lights")
        ctx.item_click("**/key")
        ctx.item_check("**/light0/Motion")  # another file: a fresh motion, nothing stashed before
        assert state.scene.point_lights[0].motion == Motion((0.0, 0.0, 1.0), 2.0, 1.0, 0.0)

    drive(app, test)


def test_a_new_light_lands_where_it_is_seen(workdir: Path, drive):
    from lighteditor.scene.camera import view_projection

    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/Add")
        light = state.scene.point_lights[-1]
        w, h = app.viewport.image_size
        clip = view_projection(state.view_camera, (w, h)) @ np.array([*light.position, 1.0])
        ndc = clip[:3] / clip[3]
        assert clip[3] > 0 and abs(ndc[0]) < 1 and abs(ndc[1]) < 1  # in front of the camera, on screen
        ground = state.scene.ground
        assert ground.origin[1] < light.position[1] <= ground.origin[1] + 1.0  # just above the ground
        assert ground.origin[0] <= light.position[0] <= ground.origin[0] + ground.size[0]
        assert ground.origin[2] <= light.position[2] <= ground.origin[2] + ground.size[1]

    drive(app, test)


def test_the_open_dialog_opens_on_double_click_and_lists_no_schema(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state

    def test(ctx):
        from imgui_bundle import imgui

        # A loaded machine draws a frame in a few hundred ms: the two clicks must still count as one double-click.
        io = imgui.get_io()
        io.mouse_single_click_delay, io.mouse_double_click_time = 6.0, 5.0
        ctx.key_press(CTRL | Key.o)
        ctx.yield_(2)
        ctx.set_ref("//Open preset")
        assert ctx.item_exists("**/studio.json")
        assert not ctx.item_exists("**/lighteditor-preset.schema.json")
        ctx.item_double_click("**/studio.json")
        ctx.yield_(2)
        assert state.document.path.name == "studio.json"
        assert app.file_dialog.title is None

    drive(app, test)


def test_zoom_stops_at_a_sane_distance_and_save_camera_stores_it(workdir: Path, drive):
    from lighteditor.editor.camera_control import zoom_limits

    app = EditorApp(workdir / "presets" / "tutorial20-elevated.json")
    state = app.state

    def distance(camera):
        return math.dist(camera.position, camera.target)

    def test(ctx):
        pause(ctx)
        state.selected = None
        nearest, farthest = zoom_limits(state.scene)
        ctx.mouse_move("**/canvas")
        for _ in range(6):
            ctx.mouse_wheel_y(-10)  # 60 steps out: 1.5e15 units away before
        assert distance(state.view_camera) == pytest.approx(farthest)
        ctx.item_click("**/Save camera")
        assert distance(state.scene.camera) <= farthest * (1 + 1e-9)
        ctx.mouse_move("**/canvas")
        for _ in range(20):
            ctx.mouse_wheel_y(10)
        assert distance(state.view_camera) == pytest.approx(nearest)

    drive(app, test)


def test_the_accuracy_result_is_whole_and_marked_stale_after_an_edit(workdir: Path, drive):
    from gui_steps import wait_until

    app = EditorApp(workdir / "presets" / "tutorial20-elevated.json")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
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


def test_the_accuracy_window_measures_what_the_viewport_lights_a_soloed_light_alone(workdir: Path, drive):
    from gui_steps import wait_until

    from lighteditor.gpu.options import RenderOptions

    app = EditorApp(workdir / "presets" / "torches.json")
    measured = {}

    def test(ctx):
        pause(ctx)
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


def test_the_range_field_shows_a_typed_small_value(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "torches.json")

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Range", 0.001)
        assert ctx.item_read_as_float("**/light0/Range") == pytest.approx(0.001)  # what the field shows

    drive(app, test)


def test_the_edit_menu_duplicates_deletes_and_deselects(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "torches.json")
    state = app.state

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/torch west 2")
        ctx.set_ref("##MainMenuBar")
        ctx.menu_click("Edit/Duplicate light")
        assert len(state.scene.point_lights) == 9 and state.selected == 3  # the copy, after the original
        ctx.menu_click("Edit/Delete selected lights")
        assert len(state.scene.point_lights) == 8 and state.selected is not None
        ctx.menu_click("Edit/Deselect")
        assert state.selected is None
        state.selected = 1
        ctx.key_press(Key.escape)
        assert state.selected is None
        state.selected = 1
        ctx.mouse_teleport_to_pos((4, 796))
        ctx.set_ref("Viewport")
        ctx.mouse_move("**/canvas")  # the middle of the view, away from every marker
        ctx.mouse_click(0)
        assert state.selected is None

    drive(app, test)


def test_the_selected_lights_fields_are_in_view_in_the_default_layout(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    kept = {}

    def test(ctx):
        ctx.yield_(3)
        window = ctx.get_window_by_ref("Lights")
        kept["bottom"] = window.inner_rect.max.y
        for field in ("Name", "Ambient", "Diffuse", "Position/$$2/", "Constant", "Linear", "Exp"):
            kept[field] = ctx.item_info(f"//Lights/light0/{field}").rect_full.max.y

    drive(app, test)
    bottom = kept.pop("bottom")
    assert all(y <= bottom for y in kept.values()), (kept, bottom)


def test_the_radius_rings_say_what_they_mark(workdir: Path, drive):
    from lighteditor.scene.falloff import STEP_8BIT, VISIBLE_SHARE, light_radius, share_radius

    app = EditorApp(workdir / "presets" / "torches.json")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        state.selected = 0
        ctx.yield_(3)
        kept["labels"] = list(app.viewport.ring_labels)

    drive(app, test)
    light, material = state.scene.point_lights[0], state.scene.material
    reach, pool = light_radius(light, material, STEP_8BIT), share_radius(light, material, VISIBLE_SHARE)
    assert pool < reach / 3  # the pool a user sees is far inside the 1/255 reach
    assert kept["labels"] == [f"1/255 reach {reach:.3g}", f"10% of peak {pool:.3g}"]


def test_delete_removes_every_selected_light_in_one_undo_step(workdir: Path, drive):
    app = EditorApp(workdir / "presets" / "studio.json")
    state = app.state
    seen = {}

    def test(ctx):
        names = [light.name for light in state.scene.point_lights]  # studio: three lights, none moving
        ctx.set_ref("Lights")
        ctx.item_click(f"**/{names[0]}")
        ctx.key_press(CTRL | Key.a)  # all of them
        ctx.mouse_teleport_to_pos((4, 796))  # off every text field: Delete is a bare key
        ctx.key_press(Key.delete)  # it used to delete only the one the fields show
        ctx.yield_(2)
        seen["after delete"] = len(state.scene.point_lights)
        ctx.key_press(CTRL | Key.z)
        ctx.yield_(2)
        seen["after undo"] = [light.name for light in state.scene.point_lights] == names

    drive(app, test)
    assert seen == {"after delete": 0, "after undo": True}


def test_a_folder_typed_in_the_file_dialog_opens_it(workdir: Path, drive):
    folder = workdir / "shots"
    folder.mkdir()
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    state = app.state
    seen = {}

    def test(ctx):
        _save_as(ctx, folder)  # Save wrote shots.json beside the folder
        seen["folder"] = app.file_dialog.folder
        seen["open"] = app.file_dialog.title
        ctx.item_click("//Save preset as/##path")
        ctx.key_chars_replace("mine")
        ctx.item_click("//Save preset as/Save")
        ctx.yield_(2)

    drive(app, test)
    assert seen == {"folder": folder.resolve(), "open": "Save preset as"}
    assert not (workdir / "shots.json").exists() and (folder / "mine.json").is_file()
    assert state.document.path == (folder / "mine.json").resolve()


def test_open_recent_of_a_deleted_file_says_so_once_and_drops_it(workdir: Path, drive):
    gone = workdir / "presets" / "studio.json"
    app = EditorApp(workdir / "presets" / "tutorial20.json")
    app.recent.add(gone)
    gone.unlink()
    seen = {}

    def test(ctx):
        app.files.request_open(gone)  # what the Open recent entry does
        ctx.yield_(2)
        seen["problem"] = app.question.text
        seen["recent"] = list(app.recent.paths)

    drive(app, test)
    assert seen["problem"].startswith("Cannot open studio.json:") and seen["problem"].count(str(gone)) == 1, seen
    assert gone.resolve() not in seen["recent"]


def test_the_ring_labels_never_overlap_when_the_rings_are_small(workdir: Path, drive):
    # Issue 24: the ring labels overlapped when the rings were small (the view far from the light).
    import dataclasses

    app = EditorApp(workdir / "presets" / "torches.json")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        state.selected = 0
        camera = state.view_camera
        away = tuple(t + 16.0 * (p - t) for p, t in zip(camera.position, camera.target, strict=True))
        state.view_camera = dataclasses.replace(camera, position=away, far=camera.far * 40)
        ctx.yield_(3)
        kept["labels"] = list(app.viewport.ring_labels)
        kept["rects"] = list(app.viewport.ring_label_rects)

    drive(app, test)
    assert len(kept["rects"]) == 2, kept
    (x1, y1, w1, h1), (x2, y2, w2, h2) = kept["rects"]
    assert not (x1 < x2 + w2 and x2 < x1 + w1 and y1 < y2 + h2 and y2 < y1 + h1), kept
