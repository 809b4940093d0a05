"""The editor bench's table of a person's steps (bench.editor_frames.activity_cost_table), on a small field: every
step measured, the steps that change nothing drawn redraw nothing, and an edit, its undo and redo each bring a
picture (the command `lighteditor bench --editor --editor-lights N` prints it)."""

from __future__ import annotations

import subprocess
import sys


def _rows(table: str) -> dict[str, list[str]]:
    rows = {}
    for line in table.splitlines():
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        if line.startswith("| ") and not line.startswith("| step") and len(cells) == 8:
            rows[cells[0]] = cells[1:]
    return rows


def test_a_persons_steps_are_measured_and_only_edits_redraw(workdir):
    from lighteditor.bench.editor_frames import activity_cost_table

    rows = _rows(activity_cost_table(300, (160, 90), repeats=1))
    assert list(rows) == ["click in the list", "scroll the list", "keystroke in the filter", "typed edit", "undo",
                          "redo"]
    for step, (worst, _, cpu, draws, full, off, _) in rows.items():
        assert float(worst) > 0 and float(cpu) >= 0, step
        drawn = int(draws) + int(off)  # on the UI thread or off it
        if step in ("typed edit", "undo", "redo"):
            assert drawn >= 1, (step, rows[step])
        else:
            assert drawn == 0 and full == "0", (step, rows[step])


def test_editor_lights_needs_the_editor_bench(workdir):
    done = subprocess.run([sys.executable, "-m", "lighteditor", "bench", "--editor-lights", "10"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and "--editor-lights N goes with --editor" in done.stderr
