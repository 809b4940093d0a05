"""Autosave and recovery through the real editor: edit, SIGKILL, start again, restore, compare."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from gui_steps import CTRL, Key

from lighteditor.editor.app import EditorApp
from lighteditor.editor.autosave import recovery_path
from lighteditor.presets import load_preset

CHILD_SECONDS = 300


def test_unsaved_edits_survive_sigkill_and_are_restored(workdir: Path, drive):
    preset = workdir / "presets" / "tutorial20.json"
    original = preset.read_text()
    expected = workdir / "expected.json"
    log = workdir / "child.log"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}  # this checkout's lighteditor
    with log.open("wb") as output:
        child = subprocess.Popen([sys.executable, str(Path(__file__).with_name("autosave_child.py")), str(preset),
                                  str(expected)], env=env, cwd=workdir, stdout=output, stderr=output)
        try:
            deadline = time.monotonic() + CHILD_SECONDS
            while not expected.exists() and child.poll() is None and time.monotonic() < deadline:
                time.sleep(0.2)
        finally:
            child.send_signal(signal.SIGKILL)  # no clean quit: nothing is saved or cleared
            child.wait()
    assert expected.exists(), f"the editor never autosaved: {log.read_text()[-3000:]}"
    assert preset.read_text() == original  # autosave never touches the preset itself
    assert recovery_path(preset).is_file()

    edited, before = load_preset(expected), load_preset(preset)
    app = EditorApp(preset)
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
    assert not recovery_path(preset).exists()  # a save (and the clean quit) clears the recovery file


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
    autosave._worker.join()
    assert recovery_path(preset).is_file()

    app = EditorApp(preset)

    def test(ctx):
        ctx.item_click("//Recovered edits/Discard")
        assert len(app.state.scene.point_lights) == 3 and not app.state.dirty

    drive(app, test)
    assert not recovery_path(preset).exists()


def test_a_preset_opened_later_offers_its_recovery_instead_of_dropping_it(workdir: Path, drive):
    from lighteditor.editor.autosave import Autosave
    from lighteditor.editor.document import Document
    from lighteditor.editor.state import EditorState

    preset = workdir / "presets" / "tutorial20.json"
    left = EditorState(Document.open(preset))  # a killed session's autosave of tutorial20
    left.add_light()
    left.end_frame(interacting=False)
    autosave = Autosave(interval=0.0)
    autosave.tick(left)
    autosave._worker.join()
    recovery = recovery_path(preset)
    assert recovery.is_file()
    app = EditorApp(workdir / "presets" / "studio.json")  # nothing to recover for studio at start-up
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
