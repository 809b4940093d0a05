"""The editor application: hello_imgui's runner, a docked layout, menus, shortcuts and file handling."""

from __future__ import annotations

import statistics
import sys
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

# isort: off
# imgui_bundle first: it points the glfw package at its own GLFW library, so both drive one window.
from imgui_bundle import hello_imgui, imgui, imguizmo, immapp
import glfw
from imgui_bundle.glfw_utils import glfw_window_hello_imgui
# isort: on

from lighteditor.editor import dialogs
from lighteditor.editor.accuracy_panel import AccuracyPanel
from lighteditor.editor.document import Document
from lighteditor.editor.panels import PanelState, draw_lights_window
from lighteditor.editor.settings import RecentFiles, layout_ini
from lighteditor.editor.state import EditorState, Notice
from lighteditor.editor.viewport import Viewport
from lighteditor.gpu.context import renderer_name
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.programs import ShaderError
from lighteditor.gpu.registry import menu_entries
from lighteditor.gpu.renderer import Renderer
from lighteditor.presets import PresetError

WINDOW_SIZE = (1280, 800)
POLL_SECONDS = 0.5  # how often the open file and the shaders are checked for changes
SCREENSHOT_DT = 1.0 / 60.0
METHOD_CHOICES = menu_entries()  # every registered method's menu entries

Key = imgui.Key
CTRL, SHIFT = Key.mod_ctrl, Key.mod_shift


class WindowUnavailableError(RuntimeError):
    """No window could be opened (no usable display): the caller may render headlessly instead."""


class EditorApp:
    def __init__(self, preset: Path | None, screenshot: Path | None = None, frames: int = 30,
                 shader_dir: Path | None = None, render_size: tuple[int, int] | None = None) -> None:
        self.shader_dir = shader_dir
        self.render_size = render_size
        self.state = EditorState(Document.open(preset) if preset else Document.new())
        self.panel = PanelState()
        self.recent = RecentFiles()
        if self.state.document.path:
            self.recent.add(self.state.document.path)
        self.screenshot = screenshot
        self.screenshot_frames = frames
        self.file_dialog = dialogs.FileDialog()
        self.question = dialogs.Question()
        self.ctx = None
        self.renderer: Renderer | None = None
        self.viewport: Viewport | None = None
        self.accuracy: AccuracyPanel | None = None
        self.shader_error: str | None = None
        self.method_text = "culled:eps=0.001"
        self.frames = 0
        self.frame_ms: deque[float] = deque(maxlen=60)
        self._last_frame = time.perf_counter()
        self._last_poll = 0.0
        self._shader_state: dict | None = None
        self._title = ""
        self._window = None
        self.viewport_busy = False
        self._frame_calls: list[Callable[[], None]] = []
        self.runner_params = self._runner_params()
        self.add_ons = immapp.AddOnsParams(with_implot=True)

    # ------------------------------------------------------------------------------ set-up

    def _runner_params(self) -> hello_imgui.RunnerParams:
        params = hello_imgui.RunnerParams()
        params.app_window_params.window_title = "lighteditor"
        params.app_window_params.window_geometry.size = WINDOW_SIZE
        params.imgui_window_params.default_imgui_window_type = (
            hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space)
        params.imgui_window_params.show_menu_bar = True
        params.imgui_window_params.show_menu_app = False
        params.imgui_window_params.show_menu_view = False
        params.imgui_window_params.show_status_bar = True
        params.imgui_window_params.show_status_fps = False
        params.callbacks.show_menus = self._menus
        params.callbacks.show_status = self._status
        params.callbacks.post_init = self._post_init
        params.callbacks.show_gui = self._frame
        params.callbacks.before_imgui_render = self._end_frame
        params.callbacks.before_exit = self._before_exit
        params.docking_params = self._layout()
        if self.screenshot is not None:
            params.ini_disable = True  # the default layout, whatever this user arranged
            params.fps_idling.enable_idling = False
        else:
            params.ini_folder_type = hello_imgui.IniFolderType.absolute_path
            params.ini_filename = str(layout_ini())
            params.app_window_params.restore_previous_geometry = True
        return params

    def _layout(self) -> hello_imgui.DockingParams:
        split_panel = hello_imgui.DockingSplit("MainDockSpace", "PanelSpace", imgui.Dir.left, 0.34)
        split_lower = hello_imgui.DockingSplit("PanelSpace", "LowerPanelSpace", imgui.Dir.down, 0.3)
        windows = []
        for label, space, gui in (("Viewport", "MainDockSpace", self._viewport_window),
                                  ("Lights", "PanelSpace", lambda: draw_lights_window(self.state, self.panel)),
                                  ("Accuracy", "LowerPanelSpace", self._accuracy_window)):
            window = hello_imgui.DockableWindow(label, space, gui)
            windows.append(window)
        windows[0].imgui_window_flags = imgui.WindowFlags_.no_scrollbar | imgui.WindowFlags_.no_scroll_with_mouse
        docking = hello_imgui.DockingParams()
        docking.docking_splits = [split_panel, split_lower]
        docking.dockable_windows = windows
        return docking

    def _post_init(self) -> None:
        import moderngl

        self.ctx = moderngl.create_context(require=330)
        self.renderer = Renderer(self.ctx, self.shader_dir)
        self.viewport = Viewport(self.ctx, self.renderer)
        self.viewport.fixed_size = self.render_size
        self.accuracy = AccuracyPanel(self.ctx, self.renderer)
        self._shader_state = self.renderer.gpu.shaders.files_state()
        # Drags inside windows orbit, pan and move gizmos; windows move by their title bar only.
        imgui.get_io().config_windows_move_from_title_bar_only = True
        self._window = glfw_window_hello_imgui()
        glfw.set_drop_callback(self._window, self._on_drop)
        glfw.set_window_close_callback(self._window, self._on_close)

    def _before_exit(self) -> None:
        if self.accuracy is not None:
            self.accuracy.release()
        if self.renderer is not None:
            self.renderer.release()

    def run(self) -> int:
        try:
            immapp.run(self.runner_params, self.add_ons)
        except RuntimeError as error:
            if self.frames:  # the window was up: a real failure, not a missing display
                raise
            raise WindowUnavailableError(str(error)) from error
        if self.screenshot is not None:
            return self._save_screenshot()
        return 0

    # ------------------------------------------------------------------------------ every frame

    def call_in_frame(self, function: Callable[[], None]) -> None:
        """Run `function` on the UI thread at the start of the next frame, where GL is current.

        The test engine runs test functions on a thread of its own: GL calls must come through here.
        """
        self._frame_calls.append(function)

    def _frame(self) -> None:
        calls, self._frame_calls = self._frame_calls, []
        for call in calls:
            call()
        now = time.perf_counter()
        self.frame_ms.append(1000.0 * (now - self._last_frame))
        self._last_frame = now
        imguizmo.im_guizmo.begin_frame()
        dt = SCREENSHOT_DT if self.screenshot is not None else imgui.get_io().delta_time
        self.state.advance(dt)
        if self.state.playing:
            hello_imgui.request_refresh()  # keep full speed while the animation moves
        self._shortcuts()
        if now - self._last_poll > POLL_SECONDS:
            self._last_poll = now
            self._poll_file()
            self._poll_shaders()
        self._show_notice()
        self.file_dialog.draw()
        self.question.draw()
        self._update_title()

    def _end_frame(self) -> None:
        interacting = imgui.is_any_item_active() or imguizmo.im_guizmo.is_using() or self.viewport_busy
        self.state.end_frame(interacting)
        self.frames += 1
        if self.screenshot is not None and self.frames >= self.screenshot_frames:
            self.runner_params.app_shall_exit = True

    def _viewport_window(self) -> None:
        self._viewport_toolbar()
        if self.viewport is not None:
            self.viewport_busy = self.viewport.draw(self.state, imgui.is_any_item_active())

    def _viewport_toolbar(self) -> None:
        state = self.state
        if imgui.button("Pause" if state.playing else "Play"):
            state.playing = not state.playing
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_font_size() * 8)
        _, state.time = imgui.slider_float("Time", state.time, 0.0, state.period, "%.2f s")
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_font_size() * 11)
        if imgui.begin_combo("Method", state.options.label()):
            for choice in METHOD_CHOICES:
                if imgui.selectable(choice, choice == state.options.label())[0]:
                    state.options = RenderOptions.parse(choice)
            imgui.separator()
            imgui.set_next_item_width(imgui.get_font_size() * 14)
            entered, self.method_text = imgui.input_text("##custom", self.method_text,
                                                         imgui.InputTextFlags_.enter_returns_true)
            imgui.set_item_tooltip("Any method and settings, e.g. culled:eps=0.001,tile=32 (Enter applies)")
            if entered:
                try:
                    state.options = RenderOptions.parse(self.method_text)
                    imgui.close_current_popup()
                except ValueError as error:
                    state.notice = Notice(f"Method {self.method_text!r}: {error}")
            imgui.end_combo()
        imgui.same_line()
        if imgui.button("Reset camera"):
            state.reset_camera()
        imgui.set_item_tooltip("Back to the preset's camera")
        imgui.same_line()
        if imgui.button("Save camera"):
            state.save_camera()
        imgui.set_item_tooltip("Store this view as the preset's camera")
        imgui.same_line()
        _, state.show_radius = imgui.checkbox("Radius", state.show_radius)
        imgui.set_item_tooltip("Draw the selected light's reach (1/255) on the ground")
        imgui.same_line()
        _, state.show_markers = imgui.checkbox("Markers", state.show_markers)
        imgui.set_item_tooltip("Draw a dot in its colour at every light (the selected one is always marked)")

    def _accuracy_window(self) -> None:
        if self.accuracy is not None and self.viewport is not None:
            width, height = self.viewport.image_size
            self.accuracy.draw(self.state, width / max(height, 1))

    def _status(self) -> None:
        imgui.text(self.status_text())
        message, colour = self._status_message()
        if message:
            imgui.same_line()
            imgui.text_colored(colour, "  " + message.splitlines()[0])

    def status_text(self) -> str:
        parts = []
        if self.frame_ms:
            parts.append(f"frame {statistics.median(self.frame_ms):.1f} ms")
        if self.viewport is not None and self.viewport.median_draw_ms is not None:
            parts.append(f"view {self.viewport.median_draw_ms:.1f} ms")
        lights = self.state.scene.point_lights
        parts.append(f"{sum(light.enabled for light in lights)} of {len(lights)} lights lit")
        parts.append(self.state.options.label())
        if self.ctx is not None:
            parts.append(renderer_name(self.ctx))
        return "  |  ".join(parts)

    def _status_message(self) -> tuple[str | None, imgui.ImVec4]:
        red, grey = imgui.ImVec4(1.0, 0.45, 0.4, 1.0), imgui.ImVec4(0.7, 0.7, 0.7, 1.0)
        if self.shader_error:
            return f"shader: {self.shader_error}", red
        if self.state.problem:
            return f"cannot save: {self.state.problem}", red
        if self.state.notice and not self.state.notice.error:
            return self.state.notice.text, grey
        return None, grey

    def _update_title(self) -> None:
        title = f"{self.state.document.title}{' *' if self.state.dirty else ''} - lighteditor"
        if title != self._title and self._window is not None:
            glfw.set_window_title(self._window, title)
            self._title = title

    @property
    def title(self) -> str:
        return self._title

    # ------------------------------------------------------------------------------ menus and keys

    def _menus(self) -> None:
        if imgui.begin_menu("File"):
            if imgui.menu_item("New", "Ctrl+N", False)[0]:
                self.new()
            if imgui.menu_item("Open...", "Ctrl+O", False)[0]:
                self.open_dialog()
            if imgui.begin_menu("Open recent", bool(self.recent.paths)):
                for path in list(self.recent.paths):
                    if imgui.menu_item(str(path), "", False)[0]:
                        self.request_open(path)
                imgui.end_menu()
            if imgui.menu_item("Save", "Ctrl+S", False)[0]:
                self.save()
            if imgui.menu_item("Save as...", "Ctrl+Shift+S", False)[0]:
                self.save_as()
            imgui.separator()
            if imgui.menu_item("Quit", "Ctrl+Q", False)[0]:
                self.request_quit()
            imgui.end_menu()
        if imgui.begin_menu("Edit"):
            if imgui.menu_item("Undo", "Ctrl+Z", False, self.state.history.can_undo)[0]:
                self.state.undo()
            if imgui.menu_item("Redo", "Ctrl+Shift+Z", False, self.state.history.can_redo)[0]:
                self.state.redo()
            imgui.separator()
            if imgui.menu_item("Add light", "", False)[0]:
                self.state.add_light()
            imgui.end_menu()
        hello_imgui.show_view_menu(self.runner_params)
        if imgui.begin_menu("Help"):
            imgui.text(CONTROLS_HELP)
            imgui.end_menu()

    def _shortcuts(self) -> None:
        route = imgui.InputFlags_.route_global
        state = self.state
        for chord, action in ((CTRL | Key.s, self.save), (CTRL | SHIFT | Key.s, self.save_as),
                              (CTRL | Key.o, self.open_dialog), (CTRL | Key.n, self.new),
                              (CTRL | Key.q, self.request_quit), (CTRL | Key.z, state.undo),
                              (CTRL | SHIFT | Key.z, state.redo), (CTRL | Key.y, state.redo)):
            if imgui.shortcut(chord, route):
                action()
        if imgui.get_io().want_text_input:
            return
        if imgui.shortcut(Key.space, route):
            state.playing = not state.playing
        if imgui.shortcut(Key.f, route):
            state.reset_camera()
        if state.selected is not None and imgui.shortcut(Key.delete, route):
            state.delete_light(state.selected)
        if state.selected is not None and imgui.shortcut(CTRL | Key.d, route):
            state.duplicate_light(state.selected)

    # ------------------------------------------------------------------------------ files

    def _when_saved_or_discarded(self, action: Callable[[], None], what: str) -> None:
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
        self._when_saved_or_discarded(lambda: self.state.replace_document(Document.new()), "starting a new preset")

    def open_dialog(self) -> None:
        start = self.state.document.path or Path.cwd()
        self.file_dialog.show(dialogs.OPEN_TITLE, start, self.request_open)

    def request_open(self, path: Path) -> None:
        self._when_saved_or_discarded(lambda: self._open_now(path), f"opening {Path(path).name}")

    def _open_now(self, path: Path) -> None:
        if self.state.open(Path(path)):
            self.recent.add(self.state.document.path)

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
        def chosen(path: Path) -> None:
            if self._save_now(path) and then is not None:
                then()

        start = self.state.document.path or Path.cwd() / "untitled.json"
        self.file_dialog.show(dialogs.SAVE_TITLE, start, chosen)

    def request_quit(self) -> None:
        self._when_saved_or_discarded(self._quit_now, "quitting")

    def _quit_now(self) -> None:
        self.runner_params.app_shall_exit = True

    def _on_close(self, window: object) -> None:
        if self.state.dirty:
            glfw.set_window_should_close(window, False)  # ask first
            self.request_quit()

    def _on_drop(self, _window: object, paths: list[str]) -> None:
        if paths:
            self.request_open(Path(paths[0]))

    def _poll_file(self) -> None:
        if not self.state.document.changed_on_disk():
            return
        if not self.state.dirty:
            self.state.reload_from_disk()
            return
        self.question.ask(dialogs.CHANGED_TITLE,
                          f"{self.state.document.title} changed on disk, and you have unsaved edits here.",
                          [("Reload", self.state.reload_from_disk), ("Keep mine", None)])

    def _poll_shaders(self) -> None:
        if self.renderer is None:
            return
        current = self.renderer.gpu.shaders.files_state()
        if current == self._shader_state:
            return
        self._shader_state = current
        try:
            count = self.renderer.reload_shaders()
        except ShaderError as error:
            self.shader_error = error.message
            return
        self.shader_error = None
        assert self.viewport is not None
        self.viewport.shader_generation += 1
        self.state.notice = Notice(f"Shaders reloaded ({count} programs)", error=False)

    def _show_notice(self) -> None:
        notice = self.state.notice
        if notice is not None and notice.error and self.question.title is None:
            self.state.notice = None
            self.question.ask(dialogs.PROBLEM_TITLE, notice.text, [("OK", None)])

    def _save_screenshot(self) -> int:
        from lighteditor.atomic import write_atomically
        from lighteditor.cli import encode_png

        image = hello_imgui.final_app_window_screenshot()
        if image is None or image.size == 0:
            print("lighteditor: the window produced no picture to save", file=sys.stderr)
            return 1
        try:
            write_atomically(self.screenshot, encode_png(image[..., :3].copy()))
        except OSError as error:
            print(f"lighteditor: cannot write {self.screenshot}: {error.strerror or error}", file=sys.stderr)
            return 1
        return 0


CONTROLS_HELP = """Viewport
  left drag       orbit around the target
  right/middle    pan
  wheel           zoom
  click a marker  select that light
  gizmo arrows    move the selected light
Keys
  Ctrl+N / O / S  new, open, save;  Ctrl+Shift+S save as
  Ctrl+Z          undo;  Ctrl+Shift+Z or Ctrl+Y redo
  Space           play / pause;  F  reset the camera
  Delete / Ctrl+D delete / duplicate the selected light
  Ctrl+click a slider to type any value (kept beyond the slider's range)"""


def run_editor(preset: Path | None, screenshot: Path | None = None, frames: int = 30) -> int:
    try:
        app = EditorApp(preset, screenshot, frames)
    except PresetError as error:
        print(f"lighteditor: {error}", file=sys.stderr)
        return 1
    return app.run()
