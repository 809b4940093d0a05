"""Issue 24, deliver 1: every input item of every window, as the test engine finds them (not a hand-kept list),
takes each hostile value; the editor stays alive, the scene finite and savable, and a refused value is
explained at its field. Also: every such item is drawn through lighteditor.editor.widgets (the one input path).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from gui_steps import Key, pause
from imgui_bundle import imgui
from imgui_bundle.imgui import test_engine

from lighteditor.editor import widgets
from lighteditor.scene.presets import check_document, scene_to_document

INPUTABLE = 1 << 20  # ImGuiItemFlags_Inputable: set by ImGui on every text, drag, slider and scalar field
LONE_SURROGATE = "\ud800"  # typed as a platform delivers it (UTF-16 to ImGui), not as a str it cannot encode
HOSTILE = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "-0", "", "x" * 10_000, LONE_SURROGATE, "%s",
           "a\0b"]
NOT_FINITE = {"nan", "inf", "-inf", "1e308", "-1e308"}  # 1e308 is inf in ImGui's float32 fields
# The walk in four parts, each an editor of its own: every field still takes every value, and the parts (the
# suite's longest test as one) run on both workers
WALK_PARTS = [HOSTILE[:3], HOSTILE[3:6], HOSTILE[6:9], HOSTILE[9:]]
# The walks are thousands of frames: in a window smaller still than the other GUI tests' (gui_steps.TEST_WINDOW)
# a frame costs a little less again (7.5 ms of CPU idle, not 8), and the walk finds the same 39 fields
WALK_WINDOW = (480, 300)


def _input_items(ctx) -> dict[int, int]:
    """ID -> parent ID of every input item in every window drawn now (root windows; docked ones are inside)."""
    found: dict[int, int] = {}
    for window in imgui.get_current_context().windows:
        if not window.was_active or window.parent_window is not None:
            continue
        items = test_engine.TestItemList()
        ctx.gather_items(items, test_engine.TestRef(window.id_), -1)
        for k in range(items.get_size()):
            info = items.get_by_index(k)
            if info.item_flags & INPUTABLE:
                found[info.id_] = info.parent_id
    return found


def _type(ctx, item: int, value: str) -> None:
    ref = test_engine.TestRef(item)
    if value == LONE_SURROGATE:
        ctx.item_input(ref)  # into the field's text mode (Ctrl+click on a slider or drag)
        ctx.key_press(imgui.Key.mod_ctrl | Key.a)
        imgui.get_io().add_input_character_utf16(0xD800)
        imgui.get_io().add_input_character_utf16(ord("1"))  # what follows a lone high surrogate
        ctx.yield_(1)
        ctx.key_press(Key.enter)
    else:
        ctx.item_input_value(ref, value)
    ctx.yield_(1)


@pytest.mark.parametrize("values", WALK_PARTS, ids=["nan-inf", "huge-tiny", "zero-empty-long", "surrogate-format-nul"])
def test_every_field_takes_every_hostile_value(editor, workdir: Path, drive, monkeypatch, values: list[str]):
    # Notes stay for the whole walk: one expiring moves the fields below it while the engine aims at them
    monkeypatch.setattr(widgets, "NOTE_SECONDS", 1e6)
    app = editor(window=WALK_WINDOW)
    state = app.state
    selection = app.lights_panel.panel.selection
    walked: dict[int, list[str]] = {}
    kinds: dict[int, tuple[str, str] | None] = {}
    trouble: list[str] = []
    kinds_seen: dict[int, tuple[str, str] | None] = {}
    start = state.scene.copy()

    def reset(ctx) -> None:
        """Each item starts from one layout: the first light selected, no filter (a typed filter hides the list)."""
        selection.filter = ""
        if state.problem is not None:  # reported already: the next field starts from a savable scene
            state.restore_recovered(start.copy())
        widgets.forget_notes()
        ctx.key_press(Key.escape)  # out of any field or popup left open (the editor's Escape deselects too)
        ctx.yield_(1)
        state.selected = 0
        ctx.yield_(3)

    def test(ctx) -> None:
        pause(ctx)
        reset(ctx)
        items = _input_items(ctx)
        kinds_seen.update({item: widgets.field_kind(item) or widgets.field_kind(parent)
                           for item, parent in items.items()})
        for item, parent in items.items():
            reset(ctx)
            kind = widgets.field_kind(item) or widgets.field_kind(parent) or kinds_seen.get(item)
            if not ctx.item_exists(test_engine.TestRef(item)):
                trouble.append(f"{kind}: gone after the walk of the fields before it")
                continue
            kinds[item] = kind
            name = f"{kind[1] if kind else item}"
            walked[item] = []
            for value in values:
                moment = time.monotonic()
                _type(ctx, item, value)
                walked[item].append(value)
                try:
                    check_document(scene_to_document(state.scene))
                except ValueError as error:
                    trouble.append(f"{name}, {value[:20]!r}: the scene cannot be saved: {error}")
                if state.problem is not None:
                    trouble.append(f"{name}, {value[:20]!r}: {state.problem}")
                if kind and kind[0] == "number" and value in NOT_FINITE and not widgets.notes_since(moment):
                    trouble.append(f"{name}, {value!r}: refused without a word at the field")
        ctx.key_press(imgui.Key.escape)

    try:
        drive(app, test)
    finally:
        if os.environ.get("HOSTILE_WALK_LOG"):  # the whole list, when a run finds many
            Path(os.environ["HOSTILE_WALK_LOG"]).write_text("\n".join(trouble))
    print(f"hostile walk: {len(walked)} input items x {len(values)} values")
    assert len(walked) >= 39, walked  # tutorial20 with a light selected: the Lights panel's fields and more
    assert all(kind is not None for kind in kinds.values()), f"fields not drawn through widgets: {kinds}"
    assert trouble == [], "\n".join(trouble)
    assert all(typed == values for typed in walked.values())
    out = workdir / "after-the-walk.json"
    assert state.save(out), state.notice


def test_the_walks_parts_are_every_hostile_value_once():
    assert [value for part in WALK_PARTS for value in part] == HOSTILE


# (the dialog's path field, the keys that open it)
DIALOG_FIELDS = [("//Open preset/##path", imgui.Key.mod_ctrl | Key.o),
                 ("//Save preset as/##path", imgui.Key.mod_ctrl | imgui.Key.mod_shift | Key.s)]


def test_the_file_dialogs_path_field_takes_every_hostile_value(editor, drive):
    """The walk above sees the windows of the layout; the file dialogs' path field (a modal) gets the same
    values, each with Enter: a path that cannot be opened or saved is one message, never a crash."""
    app = editor(window=WALK_WINDOW)
    state = app.state
    before = state.scene.copy()
    typed: dict[str, list[str]] = {field: [] for field, _ in DIALOG_FIELDS}

    def test(ctx) -> None:
        pause(ctx)
        for field, keys in DIALOG_FIELDS:
            for value in HOSTILE:
                if not ctx.item_exists(field):
                    ctx.key_press(keys)
                    ctx.yield_(3)
                if value == LONE_SURROGATE:
                    ctx.item_input(field)
                    imgui.get_io().add_input_character_utf16(0xD800)
                    imgui.get_io().add_input_character_utf16(ord("1"))
                    ctx.yield_(1)
                    ctx.key_press(Key.enter)
                else:
                    ctx.item_input_value(field, value)
                ctx.yield_(3)
                typed[field].append(value)
                if ctx.item_exists("//Problem/OK"):
                    ctx.item_click("//Problem/OK")
                ctx.key_press(Key.escape)  # out of whatever the value opened or left open
                ctx.yield_(2)

    drive(app, test)
    assert all(values == HOSTILE for values in typed.values()), typed
    assert state.scene == before and state.problem is None


def test_the_menus_text_fields_take_every_hostile_value(editor, drive):
    """Fields inside menus (the walk above sees the open windows only): View > Compare settings > A from preset,
    and the viewport toolbar's Method > custom method; each value with Enter."""
    app = editor(window=WALK_WINDOW)
    state = app.state
    before = state.scene.copy()
    typed: list[str] = []

    def test(ctx) -> None:
        pause(ctx)
        for value in HOSTILE:
            if value == LONE_SURROGATE:
                continue  # a text field cannot receive one: ImGui turns it into U+FFFD (the walk above types it)
            ctx.menu_action(test_engine.TestAction.hover, "//##MainMenuBar/View##kdsflmkdflm/Compare settings")
            ctx.item_input_value("//$FOCUSED/A from preset", value)
            ctx.yield_(2)
            if ctx.item_exists("//Problem/OK"):
                ctx.item_click("//Problem/OK")
            ctx.key_press(Key.escape)
            ctx.key_press(Key.escape)
            ctx.set_ref("Viewport")
            ctx.item_click("Method")
            ctx.item_input_value("//##Combo_00/##custom", value)
            ctx.yield_(2)
            if ctx.item_exists("//Problem/OK"):
                ctx.item_click("//Problem/OK")
            ctx.key_press(Key.escape)
            typed.append(value)

    drive(app, test)
    assert typed == [value for value in HOSTILE if value != LONE_SURROGATE]
    assert state.scene == before and state.problem is None
