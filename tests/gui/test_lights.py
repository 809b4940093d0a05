"""The lights panel and the Edit menu: adding, duplicating, deleting and selecting lights, their motion, and
the method a many-light preset opens with."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gui_steps import CTRL, Key, in_window, pause

from lighteditor.editor.app import WINDOW_SIZE, EditorApp


def test_a_many_light_preset_opens_with_a_many_light_method(workdir: Path, drive):
    from lighteditor.scene.generate import light_field
    from lighteditor.scene.presets import save_preset

    crowded = workdir / "crowded.json"
    save_preset(light_field(400), crowded)
    app = in_window(EditorApp(crowded))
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


def test_a_switched_off_motion_comes_back_to_its_own_light_only(editor, workdir: Path, drive):
    from gui_steps import open_with_dialog

    from lighteditor.scene.model import Motion

    app = editor()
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


def test_a_new_light_lands_where_it_is_seen(editor, drive):
    from lighteditor.scene.camera import view_projection

    app = editor()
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


def test_the_edit_menu_duplicates_deletes_and_deselects(editor, drive):
    app = editor("torches.json")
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


def test_the_selected_lights_fields_are_in_view_in_the_default_layout(editor, drive):
    app = editor(window=WINDOW_SIZE)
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


def test_delete_removes_every_selected_light_in_one_undo_step(editor, drive):
    app = editor("studio.json")
    state = app.state
    seen = {}

    def test(ctx):
        names = [light.name for light in state.scene.point_lights]  # studio: three lights, none moving
        ctx.set_ref("Lights")
        ctx.item_click(f"**/{names[0]}")
        ctx.key_press(CTRL | Key.a)  # all of them
        ctx.mouse_teleport_to_pos((4, 796))  # off every text field: Delete is a bare key
        ctx.key_press(Key.delete)  # every selected light, not only the one the fields show
        ctx.yield_(2)
        seen["after delete"] = len(state.scene.point_lights)
        ctx.key_press(CTRL | Key.z)
        ctx.yield_(2)
        seen["after undo"] = [light.name for light in state.scene.point_lights] == names

    drive(app, test)
    assert seen == {"after delete": 0, "after undo": True}
