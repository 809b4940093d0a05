"""The menu bar and the keyboard shortcuts, from one table: a command's menu entry shows its shortcut.

Ctrl chords work everywhere but in a dialog, which is modal (its menu is blocked too, so Ctrl+N under "Replace
file?" would have replaced the question unanswered); bare keys (Space, F, Delete, Esc) also wait while a text
field has the keyboard, so typing a name or a value never deletes a light.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from imgui_bundle import hello_imgui, imgui

from lighteditor.editor.file_commands import FileCommands
from lighteditor.editor.settings import RecentFiles
from lighteditor.editor.state import EditorState

Key = imgui.Key
HELLO_IMGUI_VIEW_MENU = "View##kdsflmkdflm"  # hello_imgui's own label for its View menu (docking_details.cpp)
CTRL, SHIFT = Key.mod_ctrl, Key.mod_shift


def _always() -> bool:
    return True


@dataclass(frozen=True)
class Command:
    menu: str
    label: str
    action: Callable[[], None]
    chords: tuple[int, ...] = ()
    shortcut: str = ""  # as shown in the menu
    enabled: Callable[[], bool] = _always
    separator_before: bool = False
    checked: Callable[[], bool] | None = None  # a toggle: its menu entry shows a check mark when on
    submenu: Callable[[], None] | None = None  # draws a submenu instead of acting
    while_typing: bool = True  # False: a chord a text field has its own use for (Ctrl+C copies its text)

    @property
    def bare(self) -> bool:
        """A key without Ctrl: it must not fire while the user types."""
        return any(not chord & CTRL for chord in self.chords)


class Commands:
    def __init__(self, state: EditorState, files: FileCommands, recent: RecentFiles,
                 runner_params: hello_imgui.RunnerParams, dialog_open: Callable[[], bool],
                 extra: Sequence[Command] = (), selected_lights: Callable[[], list[int]] | None = None) -> None:
        self.state = state
        self.extra = extra  # more commands (interop_commands), each shown after its menu's own
        self.files = files
        self.recent = recent
        self.runner_params = runner_params
        self.dialog_open = dialog_open
        # every selected light (the lights panel's selection), for Delete
        self.selected_lights = selected_lights or (lambda: [] if state.selected is None else [state.selected])
        self.table = self._table()

    def _table(self) -> list[Command]:
        state, files = self.state, self.files

        def selected() -> bool:
            return state.selected is not None

        def duplicate() -> None:
            if state.selected is not None:
                state.duplicate_light(state.selected)

        def delete() -> None:
            state.delete_lights(self.selected_lights())

        def play() -> None:
            state.playing = not state.playing

        return [
            Command("File", "New", files.new, (CTRL | Key.n,), "Ctrl+N"),
            Command("File", "Open...", files.open_dialog, (CTRL | Key.o,), "Ctrl+O"),
            Command("File", "Save", files.save, (CTRL | Key.s,), "Ctrl+S"),
            Command("File", "Save as...", files.save_as, (CTRL | SHIFT | Key.s,), "Ctrl+Shift+S"),
            *(command for command in self.extra if command.menu == "File"),
            Command("File", "Quit", files.request_quit, (CTRL | Key.q,), "Ctrl+Q", separator_before=True),
            Command("Edit", "Undo", state.undo, (CTRL | Key.z,), "Ctrl+Z", lambda: state.history.can_undo),
            Command("Edit", "Redo", state.redo, (CTRL | SHIFT | Key.z, CTRL | Key.y), "Ctrl+Shift+Z",
                    lambda: state.history.can_redo),
            Command("Edit", "Add light", state.add_light, separator_before=True),
            Command("Edit", "Duplicate light", duplicate, (CTRL | Key.d,), "Ctrl+D", selected),
            Command("Edit", "Delete selected lights", delete, (Key.delete,), "Delete", selected),
            Command("Edit", "Deselect", state.deselect, (Key.escape,), "Esc", selected),
            *(command for command in self.extra if command.menu == "Edit"),
            Command("Viewport", "Play / pause", play, (Key.space,), "Space"),
            Command("Viewport", "Reset camera", state.reset_camera, (Key.f,), "F"),
            *(command for command in self.extra if command.menu == "View"),
        ]

    # ------------------------------------------------------------------------------ menus

    def draw_menus(self) -> None:
        for menu in ("File", "Edit"):
            if imgui.begin_menu(menu):
                self._items(menu)
                imgui.end_menu()
        hello_imgui.show_view_menu(self.runner_params)  # the windows, the layout
        if imgui.begin_menu(HELLO_IMGUI_VIEW_MENU):  # the same ID: adds the inspect views to hello_imgui's View menu
            imgui.separator_text("Inspect")
            self._items("View")
            imgui.end_menu()
        if imgui.begin_menu("Viewport"):
            self._items("Viewport")
            imgui.end_menu()
        if imgui.begin_menu("Help"):
            if imgui.begin_menu("Keys"):
                self.draw_keys()
                imgui.end_menu()
            imgui.separator()
            imgui.text(CONTROLS_HELP)
            imgui.end_menu()

    def draw_keys(self) -> None:
        """Every key binding, from the table the shortcuts are handled from (so the list cannot drift)."""
        if imgui.begin_table("keys", 2, imgui.TableFlags_.row_bg | imgui.TableFlags_.sizing_fixed_fit):
            for command in self.table:
                if command.shortcut:
                    imgui.table_next_row()
                    imgui.table_next_column()
                    imgui.text(command.shortcut)
                    imgui.table_next_column()
                    imgui.text(f"{command.menu} > {command.label}")
            imgui.end_table()

    def _items(self, menu: str) -> None:
        for command in self.table:
            if command.menu != menu:
                continue
            if command.separator_before:
                imgui.separator()
            if menu == "File" and command.label == "Save":
                self._recent_menu()
            if command.submenu is not None:
                if imgui.begin_menu(command.label, command.enabled()):
                    command.submenu()
                    imgui.end_menu()
                continue
            checked = command.checked() if command.checked is not None else False
            if imgui.menu_item(command.label, command.shortcut, checked, command.enabled())[0]:
                command.action()

    def _recent_menu(self) -> None:
        if imgui.begin_menu("Open recent", bool(self.recent.paths)):
            for path in list(self.recent.paths):
                if imgui.menu_item(str(path), "", False)[0]:
                    self.files.request_open(path)
            imgui.end_menu()

    # ------------------------------------------------------------------------------ keys

    def handle_shortcuts(self) -> None:
        if self.dialog_open():
            return  # modal: the dialog's own buttons and keys only, as the menu (blocked by it)
        route = imgui.InputFlags_.route_global
        typing = imgui.get_io().want_text_input
        for command in self.table:
            if (command.bare or not command.while_typing) and typing:
                continue
            for chord in command.chords:
                if imgui.shortcut(chord, route) and command.enabled():
                    command.action()
                    break


CONTROLS_HELP = """Viewport
  left drag       orbit around the target
  right/middle    pan
  wheel           zoom
  click a marker  select that light (a click on nothing, or Esc, deselects)
  gizmo arrows    move the selected light
Fields
  Ctrl+click a slider to type any value (kept beyond the slider's range)
Keys
  every key binding is listed under Help > Keys"""
