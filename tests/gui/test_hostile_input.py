"""Issue 24: ordinary typing and pasting never crash the editor; every field refuses what it cannot hold and
says why at the field (each test drives the real GUI into one crash the issue found)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from gui_steps import CTRL, Key, pause

from lighteditor.editor import widgets
from lighteditor.editor.app import EditorApp
from lighteditor.scene.presets import load_preset


def _noted(words: str) -> bool:
    return any(words in note for note in widgets.refusal_notes())


def test_a_kelvin_of_nan_or_out_of_range_is_refused_at_the_field(editor, drive):
    # An uncaught ValueError (colour temperature must be 1000 to 40000 K, got nan) and the editor exited.
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        colour = state.scene.point_lights[0].color
        for typed in ("nan", "inf", "50000", "10"):
            ctx.item_input_value("**/light0/colour entry light/##kelvin", typed)
            ctx.yield_(1)
            seen[typed] = (state.scene.point_lights[0].color == colour, list(widgets.refusal_notes()))

    drive(app, test)
    for typed in ("nan", "inf"):
        assert seen[typed][0] and any("not a finite number" in note for note in seen[typed][1]), seen[typed]
    for typed in ("50000", "10"):
        assert seen[typed][0] and any("outside 1000 to 40000" in note for note in seen[typed][1]), seen[typed]
    assert state.problem is None


def test_an_intensity_past_float32_is_refused_and_the_colour_stays_finite(editor, drive):
    # 1e308 made the colour (inf, inf, inf); 5 next made it NaN, to_hex(NaN) raised, "Missing EndChild", abort.
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        for typed in ("1e308", "1e39", "1e31", "-1"):
            ctx.item_input_value("**/light0/colour entry light/Kelvin, hex, x", typed)
            ctx.yield_(1)
            seen[typed] = state.scene.point_lights[0].color
        ctx.item_input_value("**/light0/colour entry light/Kelvin, hex, x", "5")
        ctx.yield_(2)
        seen["5"] = state.scene.point_lights[0].color

    drive(app, test)
    assert all(math.isfinite(c) for colour in seen.values() for c in colour), seen
    assert max(seen["5"]) == 5.0 and state.problem is None


def test_the_hex_field_says_why_it_ignores_a_value(editor, drive):
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        for typed in ("zzz", "#ff800080", "#FFF"):
            ctx.item_input_value("**/colour entry sun/##hex", typed)
            ctx.yield_(1)
            seen[typed] = (state.scene.sun.color, list(widgets.refusal_notes()))

    drive(app, test)
    assert any("#rrggbb or #rgb" in note for note in seen["zzz"][1])
    assert any("alpha" in note for note in seen["#ff800080"][1])
    assert seen["#FFF"][0] == (1.0, 1.0, 1.0)


def test_the_kelvin_field_shows_only_a_temperature_set_for_that_light(editor, drive):
    # Every colour read 6504 K until a temperature was set (orange too), and a temperature was kept by list
    # position: delete a light and the next one showed its temperature.
    app = editor()
    state = app.state
    entry = app.lights_panel.panel.colour_entry
    seen = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        ctx.yield_(1)
        first = state.scene.point_lights[0]
        seen["orange before"] = entry.kelvin_of(f"light {state.light_key(first)}", first.color)
        ctx.item_input_value("**/light0/colour entry light/##kelvin", "3000")
        ctx.yield_(1)
        first = state.scene.point_lights[0]
        seen["orange set"] = entry.kelvin_of(f"light {state.light_key(first)}", first.color)
        ctx.item_click("**/Delete")
        ctx.yield_(2)
        second = state.scene.point_lights[0]
        seen["next light"] = entry.kelvin_of(f"light {state.light_key(second)}", second.color)

    drive(app, test)
    assert seen["orange before"] is None and seen["orange set"] == 3000.0 and seen["next light"] is None


def test_a_name_that_cannot_be_saved_is_refused_at_the_field(editor, workdir: Path, drive):
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        ctx.item_input_value("**/light0/Name", "x" * 10_000)
        ctx.yield_(1)
        seen["long"] = len(state.scene.point_lights[0].name)

    drive(app, test)
    assert seen["long"] == 10_000 and state.problem is None  # a long name is a name: saved and loaded
    out = workdir / "long.json"
    assert state.save(out) and len(load_preset(out).point_lights[0].name) == 10_000


def test_pasting_deeply_nested_text_as_a_light_says_why(editor, drive):
    # Edit > Paste as new light with `[` x 100000 on the clipboard: RecursionError and the editor exited.
    from gui_steps import CTRL, Key  # noqa: F401 - the shortcut keys, should the menu move

    from lighteditor.editor.interop_commands import set_clipboard

    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        for text in ("[" * 100_000, "[" * 100_000 + "]" * 100_000):
            set_clipboard(text)
            ctx.menu_click("//##MainMenuBar/Edit/Paste as new light")
            ctx.yield_(2)
            seen[len(text)] = (len(state.scene.point_lights), app.question.text)
            ctx.item_click("//Problem/OK")

    drive(app, test)
    for count, text in seen.values():
        assert count == 2 and "light: not valid JSON: nested too deeply" in text, text


def test_ctrl_c_and_ctrl_v_copy_and_paste_lights_but_not_while_typing(editor, drive):
    # Copy/Paste light have the shortcuts a user tries first: Ctrl+C and Ctrl+V.
    from gui_steps import CTRL, Key

    from lighteditor.editor.interop_commands import clipboard, set_clipboard

    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        set_clipboard("before")
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        ctx.key_press(CTRL | Key.c)
        ctx.yield_(2)
        seen["copied"] = clipboard()
        ctx.key_press(CTRL | Key.v)
        ctx.yield_(2)
        seen["pasted"] = len(state.scene.point_lights)
        ctx.item_click(f"**/light{state.selected}/Name")  # typing in a field: its own Ctrl+C and Ctrl+V
        ctx.key_press(CTRL | Key.a)
        set_clipboard("typed")
        ctx.key_press(CTRL | Key.c)
        ctx.key_press(CTRL | Key.v)
        ctx.yield_(2)
        seen["while typing"] = (len(state.scene.point_lights), '"name"' in clipboard())

    drive(app, test)
    assert '"name": "orange"' in seen["copied"]
    assert seen["pasted"] == 3
    assert seen["while typing"] == (3, False)  # the field's own copy and paste: no light copied or pasted


def test_a_preset_deleted_on_disk_while_open_is_mentioned_and_saved_again(workdir: Path, drive):
    # A preset deleted on disk while open is said: otherwise the editor shows a file that is no longer there.
    from gui_steps import CTRL, Key, wait_until

    preset = workdir / "presets" / "tutorial20.json"
    app = EditorApp(preset)
    state = app.state
    seen = {}

    def test(ctx):
        pause(ctx)
        preset.unlink()
        seen["said"] = wait_until(ctx, lambda: state.notice is not None and "deleted or moved" in state.notice.text)
        ctx.key_press(CTRL | Key.s)
        ctx.yield_(2)

    drive(app, test)
    assert seen["said"], state.notice
    assert load_preset(preset) == state.scene  # File > Save wrote it again


def test_select_shown_is_whole_at_the_default_width(editor, drive):
    # "Select shown" fits the Lights panel's default width: a button cut off there hides what it does.
    app = editor()
    seen = {}

    def test(ctx):
        pause(ctx)
        ctx.set_ref("Lights")
        info = ctx.item_info("**/Select shown")
        seen["full"] = (info.rect_full.min.x, info.rect_full.max.x)
        seen["shown"] = (info.rect_clipped.min.x, info.rect_clipped.max.x)

    drive(app, test)
    assert seen["full"] == seen["shown"], seen


def test_non_finite_typed_values_are_refused_and_say_why(editor, drive):
    app = editor()
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        state.time = 1.5
        ctx.yield_(1)
        ctx.item_input_value("**/Time", "nan")  # taken, it would turn the whole ground white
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


def test_a_refusal_says_where_an_inf_came_from_and_goes_with_the_next_edit(editor, drive):
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", "1e39")  # float32 makes it inf: the notice said only "inf"
        ctx.yield_(1)
        seen["refused"] = state.notice.text if state.notice else ""
        ctx.item_input_value("**/light0/Diffuse", 0.7)
        ctx.yield_(2)
        seen["after"] = state.notice  # after an edit, "kept 0.5" would not describe the field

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


def test_the_range_field_shows_a_typed_small_value(editor, drive):
    app = editor("torches.json")

    def test(ctx):
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Range", 0.001)
        assert ctx.item_read_as_float("**/light0/Range") == pytest.approx(0.001)  # what the field shows

    drive(app, test)
