"""The editor application: hello_imgui's runner, the docked panels, the frame loop and the status bar.

The windows are the panels listed in EditorApp.panels (panel.py gives them one shape); the menus
and shortcuts come from commands.py, the file commands from file_commands.py.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

from imgui_bundle import hello_imgui, imgui, imguizmo, immapp
from imgui_bundle.glfw_utils import glfw_window_hello_imgui

from lighteditor.editor import backdrop, dialogs, widgets
from lighteditor.editor.accuracy_panel import AccuracyPanel
from lighteditor.editor.autosave import Autosave
from lighteditor.editor.commands import CTRL, Command, Commands
from lighteditor.editor.document import Document
from lighteditor.editor.file_commands import FileCommands
from lighteditor.editor.glfw_library import glfw, window_open
from lighteditor.editor.inspect_views import inspect_commands
from lighteditor.editor.interop_commands import InteropCommands
from lighteditor.editor.lights_panel import LightsPanel
from lighteditor.editor.panel import LOWER_SIDE_SPACE, MAIN_SPACE, SIDE_SPACE, Panel
from lighteditor.editor.settings import RecentFiles, layout_ini
from lighteditor.editor.state import EditorState, Notice
from lighteditor.editor.toolbar import METHOD_CHOICES as METHOD_CHOICES  # read by tests
from lighteditor.editor.viewport import Viewport
from lighteditor.editor.viewport_panel import ViewportPanel
from lighteditor.gpu.auto import Choice
from lighteditor.gpu.context import renderer_name
from lighteditor.gpu.programs import ShaderError
from lighteditor.gpu.renderer import Renderer
from lighteditor.util.background import take_failures

WINDOW_SIZE = (1280, 800)
POLL_SECONDS = 0.5  # how often the open file and the shaders are checked for changes
IDLE_FPS = 1.0 / POLL_SECONDS  # frames per second while nothing happens: enough to notice a changed file
SCREENSHOT_DT = 1.0 / 60.0


class WindowUnavailableError(RuntimeError):
    """No window could be opened (no usable display): the caller may render headlessly instead."""


def status_line(message: str) -> str:
    """A message in one line of the status bar: the first, and how many more the tooltip holds."""
    lines = message.splitlines() or [""]
    return lines[0] + (f"  (+{len(lines) - 1} more: hover)" if len(lines) > 1 else "")


class EditorApp:
    def __init__(self, preset: Path | None, screenshot: Path | None = None, frames: int = 30,
                 shader_dir: Path | None = None, render_size: tuple[int, int] | None = None) -> None:
        self.shader_dir = shader_dir
        widgets.forget_notes()  # an earlier editor in this process (the GUI tests) left notes on the same IDs
        self.state = EditorState(Document.open(preset) if preset else Document.new())
        self.recent = RecentFiles()
        if self.state.document.path:
            self.recent.add(self.state.document.path)
        self.screenshot = screenshot
        self.screenshot_frames = frames
        self.file_dialog = dialogs.FileDialog()
        self.question = dialogs.Question()
        self.files = FileCommands(self.state, self.file_dialog, self.question, self.recent, self._quit_now)
        self.viewport_panel = ViewportPanel(render_size)
        self.lights_panel = LightsPanel()
        self.accuracy = AccuracyPanel(lambda: self.viewport_panel.aspect)
        self.panels: list[Panel] = [self.viewport_panel, self.lights_panel, self.accuracy]
        self.ctx = None
        self.renderer: Renderer | None = None
        self.shader_error: str | None = None
        self.frames = 0
        self.frame_ms: deque[float] = deque(maxlen=60)
        self._last_frame = time.perf_counter()
        self._last_poll = 0.0
        self._refused: tuple[Notice, int] | None = None  # the status bar's refusal and the scene revision it was for
        self._shader_state: dict | None = None
        self._title = ""
        self._window = None
        self._frame_calls: list[Callable[[], None]] = []
        self.runner_params = self._runner_params()
        self.interop = InteropCommands(self.state, self.file_dialog, self.question)
        select_all = Command("Edit", "Select all lights",
                             lambda: self.lights_panel.panel.selection.select_all(self.state), (CTRL | imgui.Key.a,),
                             "Ctrl+A")
        self.commands = Commands(self.state, self.files, self.recent, self.runner_params, self._dialog_open,
                                 [*self.interop.commands(), select_all,
                                  *inspect_commands(self.viewport_panel.inspect, self.state)],
                                 lambda: self.lights_panel.panel.selection.indices(self.state))
        self.add_ons = immapp.AddOnsParams(with_implot=True)
        self.autosave = Autosave()
        self._recovery_checked = self.state.document  # the document whose recovery file was looked for
        if screenshot is None:
            self._offer_recovery()

    @property
    def viewport(self) -> Viewport | None:
        return self.viewport_panel.viewport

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
        params.callbacks.show_menus = lambda: self.commands.draw_menus()
        params.callbacks.show_status = self._status
        params.callbacks.post_init = self._post_init
        params.callbacks.show_gui = self._frame
        params.callbacks.before_imgui_render = self._end_frame
        params.callbacks.before_exit = self._before_exit
        params.docking_params = self._layout()
        params.fps_idling.fps_idle = IDLE_FPS
        backdrop.configure(params)
        if self.screenshot is not None:
            params.ini_disable = True  # the default layout, whatever this user arranged
            params.fps_idling.enable_idling = False
        else:
            params.ini_folder_type = hello_imgui.IniFolderType.absolute_path
            params.ini_filename = str(layout_ini())
            params.app_window_params.restore_previous_geometry = True
        return params

    def _layout(self) -> hello_imgui.DockingParams:
        docking = hello_imgui.DockingParams()
        docking.docking_splits = [hello_imgui.DockingSplit(MAIN_SPACE, SIDE_SPACE, imgui.Dir.left, 0.34),
                                  hello_imgui.DockingSplit(SIDE_SPACE, LOWER_SIDE_SPACE, imgui.Dir.down, 0.3)]
        windows = []
        for panel in self.panels:
            window = hello_imgui.DockableWindow(panel.title, panel.dock_space,
                                                lambda panel=panel: self._draw_panel(panel))
            window.imgui_window_flags = panel.window_flags
            windows.append(window)
        docking.dockable_windows = windows
        return docking

    def _draw_panel(self, panel: Panel) -> None:
        backdrop.background_only_when_floating(panel.title)
        panel.draw(self.state)

    def _post_init(self) -> None:
        import moderngl

        self.ctx = moderngl.create_context(require=330)
        self.renderer = Renderer(self.ctx, self.shader_dir)
        self.renderer.method("auto").background = True  # a changed scene is re-chosen without a stall
        window_open(True)
        for panel in self.panels:
            panel.start(self.ctx, self.renderer)
        if self.screenshot is not None and self.viewport is not None:
            self.viewport.painter = None  # the n-th frame is the screenshot: every picture drawn in its frame
        self._shader_state = self.renderer.gpu.shaders.files_state()
        # Drags inside windows orbit, pan and move gizmos; windows move by their title bar only.
        imgui.get_io().config_windows_move_from_title_bar_only = True
        backdrop.clear_to_window_colour(self.runner_params)
        self._window = glfw_window_hello_imgui()
        glfw.set_drop_callback(self._window, self.files.on_drop)
        glfw.set_window_close_callback(self._window, self.files.on_close)

    def _before_exit(self) -> None:
        window_open(False)
        self.autosave.close()
        for panel in self.panels:
            panel.release()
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
        self.commands.handle_shortcuts()
        if now - self._last_poll > POLL_SECONDS:
            self._last_poll = now
            self.files.poll_file()
            self._poll_shaders()
        for failure in take_failures():  # background work failed (logged there): once, in the status bar
            self.state.notice = Notice(failure, error=False, warning=True)
        for refusal in widgets.take_refusals():  # a field refused a typed nan or inf: say why
            self.state.notice = Notice(refusal, error=False, warning=True)
            self._refused = (self.state.notice, self.state.revision)
        if self._refused is not None and self._refused[1] != self.state.revision:
            # an edit landed since: "kept 0.5" no longer describes the field
            if self.state.notice is self._refused[0]:
                self.state.notice = None
            self._refused = None
        self._show_notice()
        if self.state.document is not self._recovery_checked and self.question.title is None \
                and self.screenshot is None:
            # another document came in: a killed session's recovery file for it is offered, not dropped
            self._recovery_checked = self.state.document
            self._offer_recovery(startup=False)
        self.file_dialog.draw()
        self.question.draw()
        self._update_title()
        self.autosave.tick(self.state)

    def _end_frame(self) -> None:
        if self.viewport is not None:
            self.viewport.backdrop.draw()  # the picture under ImGui's overlays
        interacting = imgui.is_any_item_active() or imguizmo.im_guizmo.is_using() or self.viewport_panel.busy
        self.state.end_frame(interacting)
        if self.renderer is not None and self.state.options.method == "auto":  # choose when the hand stops
            self.renderer.method("auto").hold = interacting
        self.frames += 1
        if self.screenshot is not None and self.frames >= self.screenshot_frames:
            self.runner_params.app_shall_exit = True

    def _dialog_open(self) -> bool:
        return self.file_dialog.title is not None or self.question.title is not None

    def _status(self) -> None:
        imgui.text(self.status_text())
        why = self.auto_reason()
        if why:
            imgui.set_item_tooltip(why)  # what auto weighed and why it picked what it draws
        message, colour = self._status_message()
        if message:
            imgui.same_line()
            imgui.text_colored(colour, "  " + status_line(message))
            imgui.set_item_tooltip(message)  # every line (an import's warnings), and what the bar cuts off

    def status_message(self) -> str:
        """What the status bar shows after its figures: the message's first line, and how many more."""
        message, _ = self._status_message()
        return status_line(message) if message else ""

    def status_text(self) -> str:
        parts = []
        if self.frame_ms:
            parts.append(f"frame {statistics.median(self.frame_ms):.1f} ms")
        if self.viewport is not None and self.viewport.median_draw_ms is not None:
            parts.append(f"view {self.viewport.median_draw_ms:.1f} ms")
        lights = self.state.scene.point_lights
        parts.append(f"{self.state.lit_count} of {len(lights)} lights lit")
        parts.append(self.state.options.label() + self._auto_pick())
        if self.viewport_panel.inspect.status():
            parts.append(self.viewport_panel.inspect.status())  # the view's RMSE and worst difference
        if self.ctx is not None:
            parts.append(renderer_name(self.ctx))
        return "  |  ".join(parts)

    def _auto_choice(self) -> Choice | None:
        """auto's current choice, where the editor draws with auto and one is made."""
        if self.state.options.method != "auto" or self.renderer is None:
            return None
        return self.renderer.method("auto").last_choice

    def auto_reason(self) -> str:
        """With the auto method: its choice explained, as `lighteditor render -v` prints it ('' otherwise)."""
        choice = self._auto_choice()
        return "" if choice is None else choice.explain()

    def _auto_pick(self) -> str:
        """' -> culled' where auto draws: what it picked (hovering the status bar says why)."""
        if self.state.options.method != "auto" or self.renderer is None:
            return ""
        choice = self._auto_choice()
        if choice is None:
            return " (choosing)"
        choosing = " (choosing)" if self.renderer.method("auto").choosing else ""  # the last pick draws meanwhile
        return f" -> {choice.method}" + ("" if choice.calibrated else " (default constants)") + choosing

    def _status_message(self) -> tuple[str | None, imgui.ImVec4]:
        red, grey = imgui.ImVec4(1.0, 0.45, 0.4, 1.0), imgui.ImVec4(0.7, 0.7, 0.7, 1.0)
        orange = imgui.ImVec4(1.0, 0.6, 0.3, 1.0)
        if self.shader_error:
            return f"shader: {self.shader_error}", red
        if self.state.problem:
            return f"cannot save: {self.state.problem}", red
        notice = self.state.notice
        if notice and not notice.error:
            return notice.text, orange if notice.warning else grey
        return None, grey

    def _update_title(self) -> None:
        title = f"{self.state.document.title}{' *' if self.state.dirty else ''} - lighteditor"
        if title != self._title and self._window is not None:
            glfw.set_window_title(self._window, title)
            self._title = title

    @property
    def title(self) -> str:
        return self._title

    # ------------------------------------------------------------------------------ the rest

    def _offer_recovery(self, startup: bool = True) -> None:
        """An earlier session of this preset (at start-up, or of an untitled one) ended without saving: offer its
        edits. Also for a preset opened later (File > Open, Open recent, a dropped file, New)."""
        path = self.state.document.path
        recovery = self.autosave.find(path) or (self.autosave.find(None) if startup and path is not None else None)
        if recovery is None:
            return  # none, or only live sessions' files (another editor of this preset, this one's own)
        self.autosave.armed = False  # the file stays until the user decides
        name = recovery.preset.name if recovery.preset else "an untitled preset"

        def restore() -> None:
            if recovery.preset is None and self.state.document.path is not None:
                self.state.replace_document(Document.new())
            assert recovery.scene is not None
            self.state.restore_recovered(recovery.scene)
            self._recovery_checked = self.state.document  # this one's recovery is what was just restored
            self.autosave.adopt(recovery)
            self.autosave.armed = True

        def drop() -> None:
            self.autosave.discard(recovery)
            self.autosave.armed = True

        def set_aside() -> None:
            self.autosave.set_aside(recovery)
            self.autosave.armed = True

        if recovery.scene is None:
            self.question.ask(dialogs.RECOVERY_TITLE, f"Unsaved edits of {name} were autosaved but cannot be read "
                              f"back ({recovery.error}). The file is {recovery.path}.",
                              [("Discard", drop), ("Set it aside (.unreadable)", set_aside)])
            return
        self.question.ask(dialogs.RECOVERY_TITLE,
                          f"{name} has unsaved edits from a session that did not end normally (autosaved "
                          f"{recovery.saved_at}). Restore them? (Undo goes back to the file.)",
                          [("Restore", restore), ("Discard", drop)])

    def _quit_now(self) -> None:
        self.runner_params.app_shall_exit = True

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
        self.viewport_panel.inspect.shader_generation += 1  # compare's painter reloads them too
        self.state.notice = Notice(f"Shaders reloaded ({count} programs)", error=False)

    def _show_notice(self) -> None:
        notice = self.state.notice
        if notice is not None and notice.error and self.question.title is None:
            self.state.notice = None
            self.question.ask(dialogs.PROBLEM_TITLE, notice.text, [("OK", None)])

    def _save_screenshot(self) -> int:
        from lighteditor.util.images import write_png

        image = hello_imgui.final_app_window_screenshot()
        if image is None or image.size == 0:
            print("lighteditor: the window produced no picture to save", file=sys.stderr)
            return 1
        try:
            write_png(self.screenshot, image[..., :3])
        except OSError as error:
            print(f"lighteditor: cannot write {self.screenshot}: {error.strerror or error}", file=sys.stderr)
            return 1
        return 0


def allow_slow_tests(runner_params: hello_imgui.RunnerParams, seconds: float = 600.0) -> None:
    """The ImGui test engine aborts a test after 60 s of wall time; on a loaded 2-core machine under
    Xvfb a long GUI test or bench can take longer without anything being wrong."""

    def register() -> None:
        io = imgui.test_engine.get_io(hello_imgui.get_imgui_test_engine())
        io.config_watchdog_warning = seconds / 2
        io.config_watchdog_kill_test = seconds

    runner_params.callbacks.register_tests = register


def run_editor(preset: Path | None, screenshot: Path | None = None, frames: int = 30) -> int:
    """Open the editor; a preset that does not load raises PresetError (`lighteditor edit` names the file)."""
    return EditorApp(preset, screenshot, frames).run()
