"""Files through the editor's dialogs: open, save as, recent files, and the keys while a dialog is open."""

from __future__ import annotations

import json
from pathlib import Path

from gui_steps import CTRL, SHIFT, Key


def _save_as(ctx, path: Path) -> None:
    ctx.key_press(CTRL | SHIFT | Key.s)
    ctx.yield_(2)
    ctx.item_click("//Save preset as/##path")
    ctx.key_chars_replace(str(path))
    ctx.item_click("//Save preset as/Save")
    ctx.yield_(2)


def test_save_as_onto_an_existing_file_asks_first(editor, workdir: Path, drive):
    studio = workdir / "presets" / "studio.json"
    before = studio.read_text()
    app = editor()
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


def test_shortcuts_wait_while_a_dialog_is_open(editor, workdir: Path, drive):
    studio = workdir / "presets" / "studio.json"
    app = editor()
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


def test_the_open_dialog_opens_on_double_click_and_lists_no_schema(editor, drive):
    app = editor()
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


def test_a_folder_typed_in_the_file_dialog_opens_it(editor, workdir: Path, drive):
    folder = workdir / "shots"
    folder.mkdir()
    app = editor()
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


def test_open_recent_of_a_deleted_file_says_so_once_and_drops_it(editor, workdir: Path, drive):
    gone = workdir / "presets" / "studio.json"
    app = editor()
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
