"""Run by test_autosave.py in a process of its own: the editor makes edits through its GUI, waits for
the autosave to hold them, writes what it holds to EXPECTED and keeps drawing until it is killed."""

from __future__ import annotations

import sys
from pathlib import Path

from imgui_bundle.immapp import testing

from lighteditor.editor.app import EditorApp
from lighteditor.scene.presets import dumps_preset
from lighteditor.util.atomic import write_atomically


def main(preset: Path, expected: Path, name: str = "recovered lamp") -> None:
    from gui_steps import in_window, patient  # beside this file: on sys.path as the script's folder

    app = in_window(EditorApp(preset))
    state = app.state

    def test(ctx) -> None:
        # whether this editor was asked about another session's edits (a live one's must never be offered)
        write_atomically(expected.with_suffix(".asked"), (app.question.title or "").encode())
        ctx.set_ref("Viewport")
        ctx.item_click("**/Pause")
        ctx.set_ref("Lights")
        ctx.item_input_value("**/light0/Diffuse", 1.25)
        ctx.item_click("**/Add")
        ctx.item_input_value("**/light2/Name", name)
        ctx.item_uncheck("**/row1/##enabled")
        ctx.yield_(2)
        while not app.autosave.holds(state.committed):
            ctx.yield_(5)
        # atomically: the parent kills this process as soon as the file exists, and must never read half of it
        write_atomically(expected, dumps_preset(state.committed, preset.parent).encode())
        while True:  # until SIGKILL
            ctx.yield_(10)

    patient(app.runner_params)
    testing.run(test_function=test, runner_params=app.runner_params, add_ons_params=app.add_ons)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]), *sys.argv[3:])
