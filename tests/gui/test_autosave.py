"""Autosave and recovery through the real editor: edit, SIGKILL, start again, restore, compare."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from gui_steps import CTRL, Key, in_window

from lighteditor.editor.app import EditorApp
from lighteditor.editor.autosave import recovery_files
from lighteditor.scene.presets import load_preset

CHILD_SECONDS = 300


def _edit_until_killed(workdir: Path, preset: Path, name: str) -> tuple[subprocess.Popen, Path]:
    """An editor process (autosave_child.py) that edits `preset`, names its new light `name`, and is left
    running once its autosave holds the edits (written to the returned file)."""
    expected = workdir / f"expected-{name.replace(' ', '-')}.json"
    log = workdir / f"{expected.stem}.log"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}  # this checkout's lighteditor
    with log.open("wb") as output:
        child = subprocess.Popen([sys.executable, str(Path(__file__).with_name("autosave_child.py")), str(preset),
                                  str(expected), name], env=env, cwd=workdir, stdout=output, stderr=output)
    deadline = time.monotonic() + CHILD_SECONDS
    while not expected.exists() and child.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    if not expected.exists():
        child.send_signal(signal.SIGKILL)
        child.wait()
        raise AssertionError(f"the editor never autosaved: {log.read_text()[-3000:]}")
    return child, expected


def test_unsaved_edits_survive_sigkill_and_are_restored(workdir: Path, drive):
    preset = workdir / "presets" / "tutorial20.json"
    original = preset.read_text()
    child, expected = _edit_until_killed(workdir, preset, "recovered lamp")
    child.send_signal(signal.SIGKILL)  # no clean quit: nothing is saved or cleared
    child.wait()
    assert preset.read_text() == original  # autosave never touches the preset itself
    assert len(recovery_files(preset)) == 1

    edited, before = load_preset(expected), load_preset(preset)
    app = in_window(EditorApp(preset))
    state = app.state
    kept = {}

    def test(ctx):
        assert ctx.item_exists("//Recovered edits/Restore")
        assert "tutorial20.json has unsaved edits" in app.question.text
        ctx.item_click("//Recovered edits/Restore")
        kept["restored"] = state.scene.copy()
        kept["dirty"] = state.dirty
        ctx.key_press(CTRL | Key.z)  # the restore is one undoable step back to the file
        kept["undone"] = state.scene.copy()
        ctx.key_press(CTRL | Key.y)
        ctx.key_press(CTRL | Key.s)
        ctx.yield_(2)

    drive(app, test)
    assert kept["restored"] == edited and kept["dirty"]
    assert kept["restored"].point_lights[2].name == "recovered lamp"
    assert kept["restored"].point_lights[0].diffuse_intensity == 1.25
    assert not kept["restored"].point_lights[1].enabled
    assert kept["undone"] == before
    assert load_preset(preset) == edited  # saved
    assert recovery_files(preset) == []  # a save (and the clean quit) clears the recovery file


def test_discarding_the_recovered_edits_removes_them(workdir: Path, drive):
    from lighteditor.editor.autosave import Autosave
    from lighteditor.editor.document import Document
    from lighteditor.editor.state import EditorState

    preset = workdir / "presets" / "studio.json"
    # An autosave left behind, as by a killed editor (written by the same code, without a window).
    state = EditorState(Document.open(preset))
    state.add_light()
    state.end_frame(interacting=False)
    autosave = Autosave(interval=0.0)
    autosave.tick(state)
    autosave.end_abruptly()  # as a kill ends it: its lock goes, its file stays
    assert len(recovery_files(preset)) == 1

    app = in_window(EditorApp(preset))

    def test(ctx):
        ctx.item_click("//Recovered edits/Discard")
        assert len(app.state.scene.point_lights) == 3 and not app.state.dirty

    drive(app, test)
    assert recovery_files(preset) == []


def test_a_preset_opened_later_offers_its_recovery_instead_of_dropping_it(editor, workdir: Path, drive):
    from lighteditor.editor.autosave import Autosave
    from lighteditor.editor.document import Document
    from lighteditor.editor.state import EditorState

    preset = workdir / "presets" / "tutorial20.json"
    left = EditorState(Document.open(preset))  # a killed session's autosave of tutorial20
    left.add_light()
    left.end_frame(interacting=False)
    autosave = Autosave(interval=0.0)
    autosave.tick(left)
    autosave.end_abruptly()
    [recovery] = recovery_files(preset)
    app = editor("studio.json")  # nothing to recover for studio at start-up
    state = app.state
    seen = {}

    def test(ctx):
        ctx.yield_(2)
        seen["asked at start"] = app.question.title
        app.files.request_open(preset)  # as File > Open does: the file was deleted a few frames later
        ctx.yield_(4)
        seen["asked"] = app.question.title
        seen["kept"] = recovery.is_file()
        ctx.item_click("//Recovered edits/Restore")
        ctx.yield_(2)

    drive(app, test)
    assert seen == {"asked at start": None, "asked": "Recovered edits", "kept": True}
    assert len(state.scene.point_lights) == len(left.scene.point_lights) and state.dirty


def test_two_editors_of_one_preset_keep_their_own_recovery_through_sigkill(workdir: Path, drive):
    """Issue 24: the second editor of a preset offered the first's (running) edits as a crashed session's, its
    Discard deleted them, its autosave overwrote them; after a kill the first editor's edits were gone."""
    preset = workdir / "presets" / "tutorial20.json"
    first, first_expected = _edit_until_killed(workdir, preset, "first lamp")
    try:
        second, second_expected = _edit_until_killed(workdir, preset, "second lamp")
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    second.send_signal(signal.SIGKILL)
    second.wait()
    assert first_expected.with_suffix(".asked").read_text() == ""  # nothing to offer at its start
    assert second_expected.with_suffix(".asked").read_text() == ""  # the first one's file was a live session's
    files = recovery_files(preset)
    assert len(files) == 2, files  # one each, neither overwritten

    app = in_window(EditorApp(preset))
    state = app.state
    kept = {}

    def test(ctx):
        assert ctx.item_exists("//Recovered edits/Restore")
        ctx.item_click("//Recovered edits/Restore")  # the newest: the second editor's
        kept["restored"] = state.scene.copy()
        ctx.key_press(CTRL | Key.s)
        ctx.yield_(2)

    drive(app, test)
    assert kept["restored"] == load_preset(second_expected)
    [left] = recovery_files(preset)  # the first editor's edits are still there, for the next editor
    from lighteditor.editor.autosave import discard, find_recovery

    recovery = find_recovery(preset)
    assert recovery is not None and recovery.path == left and recovery.scene == load_preset(first_expected)
    discard(recovery)
