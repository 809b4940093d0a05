"""New, open, save, save as, quit, a dropped file, the file changing on disk: never losing an edit.

Every command that would drop unsaved edits asks first (Save, Discard, Cancel) through the
Question dialog; the file dialog picks paths.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from lighteditor.editor import dialogs
from lighteditor.editor.document import Document
from lighteditor.editor.settings import RecentFiles
from lighteditor.editor.state import EditorState, Notice


class FileCommands:
    def __init__(self, state: EditorState, file_dialog: dialogs.FileDialog, question: dialogs.Question,
                 recent: RecentFiles, quit_now: Callable[[], None]) -> None:
        self.state = state
        self.file_dialog = file_dialog
        self.question = question
        self.recent = recent
        self.quit_now = quit_now

    def when_saved_or_discarded(self, action: Callable[[], None], what: str) -> None:
        """Run `action`, asking first if it would lose unsaved edits."""
        if not self.state.dirty:
            action()
            return

        def save_then() -> None:
            if self.state.document.path is None:
                self.save_as(then=action)
            elif self._save_now():
                action()

        self.question.ask(dialogs.UNSAVED_TITLE,
                          f"{self.state.document.title} has unsaved changes. Save them before {what}?",
                          [("Save", save_then), ("Discard", action), ("Cancel", None)])

    def new(self) -> None:
        self.when_saved_or_discarded(lambda: self.state.replace_document(Document.new()), "starting a new preset")

    def open_dialog(self) -> None:
        start = self.state.document.path or Path.cwd()
        self.file_dialog.show(dialogs.OPEN_TITLE, start, self.request_open)

    def request_open(self, path: Path) -> None:
        self.when_saved_or_discarded(lambda: self._open_now(path), f"opening {Path(path).name}")

    def _open_now(self, path: Path) -> None:
        if self.state.open(Path(path)):
            self.recent.add(self.state.document.path)
        elif not dialogs.path_exists(Path(path)):
            self.recent.forget(path)  # Open recent of a file deleted since: no dead entry left

    def save(self) -> None:
        if self.state.document.path is None:
            self.save_as()
        else:
            self._save_now()

    def _save_now(self, path: Path | None = None) -> bool:
        saved = self.state.save(path)
        if saved:
            self.recent.add(self.state.document.path)
        return saved

    def save_as(self, then: Callable[[], None] | None = None) -> None:
        def write(path: Path) -> None:
            if self._save_now(path) and then is not None:
                then()

        def chosen(path: Path) -> None:
            path = Path(path).resolve()
            if path == self.state.document.path:  # its own file: a save
                write(path)
            else:  # another file: ask before replacing it
                dialogs.unless_it_replaces(self.question, path, lambda: write(path))

        start = self.state.document.path or Path.cwd() / "untitled.json"
        self.file_dialog.show(dialogs.SAVE_TITLE, start, chosen)

    def request_quit(self) -> None:
        self.when_saved_or_discarded(self.quit_now, "quitting")

    def on_close(self, window: object) -> None:
        """The window's close button: with unsaved edits, keep the window and ask."""
        from lighteditor.editor.glfw_library import glfw

        if self.state.dirty:
            glfw.set_window_should_close(window, False)
            self.request_quit()

    def on_drop(self, _window: object, paths: list[str]) -> None:
        if paths:
            self.request_open(Path(paths[0]))

    def poll_file(self) -> None:
        if self.state.document.deleted_on_disk():
            self.state.notice = Notice(f"{self.state.document.path} was deleted or moved on disk; the preset is still "
                                       "open here: File > Save writes it again", error=False, warning=True)
            return
        if not self.state.document.changed_on_disk():
            return
        if not self.state.dirty:
            self.state.reload_from_disk()
            return
        self.question.ask(dialogs.CHANGED_TITLE,
                          f"{self.state.document.title} changed on disk, and you have unsaved edits here.",
                          [("Reload", self.state.reload_from_disk), ("Keep mine", None)])
