"""Modal dialogs drawn with ImGui: a small file browser, the unsaved-changes question, errors.

Drawn with ImGui rather than the desktop's native dialogs so that they work the same everywhere,
under Xvfb too, and the GUI tests can drive them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from imgui_bundle import imgui

from lighteditor.editor.widgets import text_input

OPEN_TITLE = "Open preset"
SAVE_TITLE = "Save preset as"
UNSAVED_TITLE = "Unsaved changes"
REPLACE_TITLE = "Replace file"
RECOVERY_TITLE = "Recovered edits"
CHANGED_TITLE = "File changed on disk"
PROBLEM_TITLE = "Problem"


class _Modal:
    """A modal popup opened on request and drawn at the frame's top level.

    A popup opened from inside a menu would carry the menu's ID and never be found by the begin call
    at the top level, so `show`/`ask` only ask, and `_begin` opens it where it is drawn.
    """

    def __init__(self) -> None:
        self.title: str | None = None
        self._needs_open = False

    def _request(self, title: str) -> None:
        self.title = title
        self._needs_open = True

    def _begin(self, flags: int = 0) -> bool:
        if self.title is None:
            return False
        if self._needs_open:
            imgui.open_popup(self.title)
            self._needs_open = False
        opened, _ = imgui.begin_popup_modal(self.title, None, flags)
        if not opened:
            self.title = None
        return opened

    def _close(self) -> None:
        self.title = None
        imgui.close_current_popup()


def is_schema_name(name: str) -> bool:
    """The format's JSON Schema (*.schema.json) is a .json file but no preset: the dialog leaves it out."""
    return name.lower().endswith(".schema.json")


class FileDialog(_Modal):
    """Pick a .json path: type it, or click through folders and files."""

    def __init__(self) -> None:
        super().__init__()
        self.folder = Path.cwd()
        self.path_text = ""
        self._on_done: Callable[[Path], None] | None = None
        self.suffixes: tuple[str, ...] = (".json",)
        self.confirm: str | None = None

    def show(self, title: str, start: Path, on_done: Callable[[Path], None],
             suffixes: tuple[str, ...] = (".json",), confirm: str | None = None) -> None:
        """suffixes: the files listed; confirm: the button's label (Open or Save by the title otherwise)."""
        self.suffixes, self.confirm = suffixes, confirm
        start = Path(start).resolve()
        self.folder = start if _is_dir(start) else start.parent
        self.path_text = "" if _is_dir(start) else str(start)
        self._on_done = on_done
        self._request(title)

    def draw(self) -> None:
        imgui.set_next_window_size(imgui.ImVec2(imgui.get_font_size() * 40, imgui.get_font_size() * 26),
                                   imgui.Cond_.appearing)
        if not self._begin():
            return
        imgui.text(f"Folder: {self.folder}")
        imgui.set_next_item_width(-1)
        entered, self.path_text = text_input("##path", self.path_text, imgui.InputTextFlags_.enter_returns_true)
        picked = self._draw_listing()  # a double-clicked file is chosen at once
        confirm = imgui.button(self.confirm or ("Open" if self.title == OPEN_TITLE else "Save")) or entered or picked
        imgui.same_line()
        if imgui.button("Cancel") or imgui.is_key_pressed(imgui.Key.escape):
            self._close()
        elif confirm and self.path_text.strip():
            path = Path(self.path_text.strip()).expanduser()
            if not path.is_absolute():
                path = self.folder / path
            if _is_dir(path):  # a folder typed: go into it, as file dialogs do (Save wrote "FOLDER.json" beside it)
                self.folder, self.path_text = path.resolve(), ""
                imgui.end_popup()
                return
            if self.title == SAVE_TITLE and path.suffix.lower() != ".json":
                path = path.with_name(path.name + ".json")
            self._close()
            if self._on_done is not None:
                self._on_done(path)
        imgui.end_popup()

    def _draw_listing(self) -> bool:
        """The folder's subfolders and presets; True when a file was double-clicked."""
        picked = False
        height = -imgui.get_frame_height_with_spacing()
        if imgui.begin_child("listing", (0, height), imgui.ChildFlags_.borders):
            if imgui.selectable("..", False)[0]:
                self.folder = self.folder.parent
            try:
                entries = sorted(self.folder.iterdir(), key=lambda p: (not p.is_dir(), p.name.lower()))
            except OSError as error:
                imgui.text_colored(imgui.ImVec4(1, 0.4, 0.4, 1), f"cannot list: {error.strerror}")
                entries = []
            for entry in entries:
                if entry.name.startswith("."):
                    continue
                if entry.is_dir():
                    if imgui.selectable(f"{entry.name}/", False)[0]:
                        self.folder = entry
                elif entry.suffix.lower() in self.suffixes and not is_schema_name(entry.name):
                    chosen = str(entry) == self.path_text
                    if imgui.selectable(entry.name, chosen, imgui.SelectableFlags_.allow_double_click)[0]:
                        self.path_text = str(entry)
                    # In a popup the selectable reports its presses on release: ask the mouse instead.
                    if imgui.is_item_hovered() and imgui.is_mouse_double_clicked(imgui.MouseButton_.left):
                        self.path_text = str(entry)
                        picked = True
        imgui.end_child()
        return picked


def unless_it_replaces(question: Question, path: Path, write: Callable[[], None]) -> None:
    """Write now, or where `path` is an existing file, first ask whether to replace it."""
    if path_exists(path):
        question.ask(REPLACE_TITLE, f"{path.name} already exists in {path.parent}. Replace it?",
                     [("Replace", write), ("Cancel", None)])
    else:
        write()


class Question(_Modal):
    """A modal with buttons; each button runs its action and closes the dialog."""

    def __init__(self) -> None:
        super().__init__()
        self.text = ""
        self.buttons: list[tuple[str, Callable[[], None] | None]] = []

    def ask(self, title: str, text: str, buttons: list[tuple[str, Callable[[], None] | None]]) -> None:
        self.text, self.buttons = text, buttons
        self._request(title)

    def draw(self) -> None:
        if not self._begin(imgui.WindowFlags_.always_auto_resize):
            return
        imgui.push_text_wrap_pos(imgui.get_font_size() * 36)
        imgui.text_wrapped(self.text)
        imgui.pop_text_wrap_pos()
        imgui.separator()
        chosen = None
        for i, (label, action) in enumerate(self.buttons):
            if i:
                imgui.same_line()
            if imgui.button(label):
                chosen = (action,)
        if chosen is not None:
            self._close()
        imgui.end_popup()
        if chosen is not None and chosen[0] is not None:
            chosen[0]()


def _is_dir(path: Path) -> bool:
    """Path.is_dir, for any text typed: a name too long for the system raises there (ENAMETOOLONG) and ended
    the editor; it is no folder, and opening or saving it then says why."""
    try:
        return path.is_dir()
    except (OSError, ValueError):  # ValueError: a NUL, which no path may hold
        return False


def path_exists(path: Path) -> bool:
    """Path.exists for any path typed (see _is_dir): one the system cannot even look up does not exist."""
    try:
        return path.exists()
    except (OSError, ValueError):
        return False
