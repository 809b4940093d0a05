"""The editor's interop commands: File > Import glTF..., Export glTF..., Export code..., Export web page...;
Edit > Copy light, Paste light onto selected, Paste as new light, Copy as C++.

The converters are lighteditor.interop's (the command line runs the same ones). The clipboard is the system's,
through GLFW rather than ImGui's (which the ImGui test engine keeps to itself), as text: a preset's light entry,
or C++, so lights move between two editor windows and into a text editor.
Import and the pastes are one undo step each; a failure shows its one line and changes nothing.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from lighteditor.editor import dialogs
from lighteditor.editor.commands import CTRL, SHIFT, Command, Key
from lighteditor.editor.state import EditorState, Notice, unique_name
from lighteditor.interop.clipboard import light_from_text, light_to_text
from lighteditor.interop.code_export import CPP_SUFFIXES, GLSL_SUFFIXES, cpp_code, cpp_light, glsl_code
from lighteditor.interop.gltf_export import export_gltf
from lighteditor.interop.gltf_import import import_gltf, texture_beside
from lighteditor.interop.html_export import HTML_SUFFIXES, html_page
from lighteditor.scene.model import PointLight, Scene
from lighteditor.scene.presets import PresetError
from lighteditor.util.atomic import write_atomically

IMPORT_TITLE = "Import glTF"
EXPORT_TITLE = "Export glTF"
CODE_TITLE = "Export code"
WEB_TITLE = "Export web page"
GLTF_SUFFIXES = (".gltf", ".glb")
CODE_SUFFIXES = (*CPP_SUFFIXES, *GLSL_SUFFIXES)


def set_clipboard(text: str) -> None:
    from lighteditor.editor.glfw_library import glfw

    glfw.set_clipboard_string(None, text)


def clipboard() -> str:
    from lighteditor.editor.glfw_library import glfw

    value = glfw.get_clipboard_string(None)
    return value.decode("utf-8", errors="replace") if value else ""


def _gltf_path(path: Path) -> Path:
    return path if path.suffix.lower() in GLTF_SUFFIXES else path.with_name(path.name + ".glb")


def _html_path(path: Path) -> Path:
    return path if path.suffix.lower() in HTML_SUFFIXES else path.with_name(path.name + ".html")


def _code_path(path: Path) -> Path:
    return path if path.suffix.lower() in CODE_SUFFIXES else path.with_name(path.name + ".h")


class InteropCommands:
    def __init__(self, state: EditorState, file_dialog: dialogs.FileDialog, question: dialogs.Question) -> None:
        self.state = state
        self.file_dialog = file_dialog
        self.question = question  # asks before an export replaces a file, as Save as does

    def commands(self) -> list[Command]:
        def selected() -> bool:
            return self.state.selected is not None

        return [
            Command("File", "Import glTF...", self.import_dialog, separator_before=True),
            Command("File", "Export glTF...", self.export_dialog),
            Command("File", "Export code...", self.code_dialog),
            Command("File", "Export web page...", self.web_dialog),
            # Ctrl+C, Ctrl+V and Ctrl+Shift+V act on lights only while no text field is typed in (which copies
            # and pastes its text with them)
            Command("Edit", "Copy light", self.copy_light, (CTRL | Key.c,), "Ctrl+C", enabled=selected,
                    separator_before=True, while_typing=False),
            Command("Edit", "Paste light onto selected", self.paste_onto_selected, (CTRL | SHIFT | Key.v,),
                    "Ctrl+Shift+V", enabled=selected, while_typing=False),
            Command("Edit", "Paste as new light", self.paste_as_new, (CTRL | Key.v,), "Ctrl+V", while_typing=False),
            Command("Edit", "Copy as C++", self.copy_cpp, enabled=selected),
        ]

    # ------------------------------------------------------------------------------ files

    def _start(self, suffix: str) -> Path:
        path = self.state.document.path
        return path.with_suffix(suffix) if path is not None else Path.cwd() / f"untitled{suffix}"

    def import_dialog(self) -> None:
        folder = self.state.document.path.parent if self.state.document.path else Path.cwd()
        self.file_dialog.show(IMPORT_TITLE, folder, self.import_file, suffixes=GLTF_SUFFIXES, confirm="Import")

    def import_file(self, path: Path) -> None:
        """Lights, sun and camera from a glTF file (the ground and material stay, unless it is lighteditor's)."""
        try:
            result = import_gltf(path, fallback_ground=self.state.scene)
        except PresetError as error:
            self.state.notice = Notice(f"Cannot import {Path(path).name}:\n{error}")
            return
        kept = []
        if result.texture_png is not None:  # the file's texture is gone: its embedded copy is written, as import does
            try:
                texture = self._keep_texture(Path(path), result.texture_png)
            except (OSError, PresetError) as error:
                why = error.strerror if isinstance(error, OSError) and error.strerror else error
                self.state.notice = Notice(f"Cannot import {Path(path).name}:\nits embedded ground texture cannot "
                                           f"be written ({why})")
                return
            result.scene = replace(result.scene, ground=replace(result.scene.ground, texture=texture.resolve()))
            kept = [f"the embedded ground texture is kept as {texture}"]
        self._replace_scene(result.scene)
        self.state.reset_camera()
        lines = [f"Imported {len(result.scene.point_lights)} lights from {Path(path).name}", *result.notes,
                 *result.warnings, *kept]
        self.state.notice = Notice("\n".join(lines), error=False, warning=bool(result.warnings))

    def _keep_texture(self, source: Path, png: bytes) -> Path:
        """Beside the open document (DOC.ground.png, as `lighteditor import` names it), or beside the imported
        file for an untitled one; never over another file."""
        document = self.state.document.path
        texture = texture_beside(document if document is not None else source, png)
        if not texture.exists():
            write_atomically(texture, png)
        return texture

    def export_dialog(self) -> None:
        def chosen(path: Path) -> None:
            path = _gltf_path(path)
            dialogs.unless_it_replaces(self.question, path, lambda: self.export_file(path))

        self.file_dialog.show(EXPORT_TITLE, self._start(".glb"), chosen, suffixes=GLTF_SUFFIXES, confirm="Export")

    def export_file(self, path: Path) -> None:
        path = _gltf_path(path)
        try:
            export_gltf(self.state.scene, path)
        except PresetError as error:
            self.state.notice = Notice(f"Not exported:\n{error}")
            return
        self.state.notice = Notice(f"Exported {path}", error=False)

    def code_dialog(self) -> None:
        def chosen(path: Path) -> None:
            path = _code_path(path)
            dialogs.unless_it_replaces(self.question, path, lambda: self.export_code(path))

        self.file_dialog.show(CODE_TITLE, self._start(".h"), chosen, suffixes=CODE_SUFFIXES, confirm="Export")

    def export_code(self, path: Path) -> None:
        """C++ for tutorial 20, or GLSL constants for a .glsl/.frag/.fs name."""
        path = _code_path(path)
        code = glsl_code(self.state.scene) if path.suffix.lower() in GLSL_SUFFIXES else cpp_code(self.state.scene)
        try:
            write_atomically(path, code.encode("utf-8"))
        except OSError as error:
            self.state.notice = Notice(f"Not exported:\n{path}: {error.strerror or error}")
            return
        self.state.notice = Notice(f"Exported {path}", error=False)

    def web_dialog(self) -> None:
        def chosen(path: Path) -> None:
            path = _html_path(path)
            dialogs.unless_it_replaces(self.question, path, lambda: self.export_web(path))

        self.file_dialog.show(WEB_TITLE, self._start(".html"), chosen, suffixes=HTML_SUFFIXES, confirm="Export")

    def export_web(self, path: Path) -> None:
        """One HTML page drawing the scene as edited (lighteditor export --to html's converter)."""
        path = _html_path(path)
        document = self.state.document.path
        try:
            page = html_page(self.state.scene, file_name=document.with_suffix(".json").name if document else
                             "preset.json")
            write_atomically(path, page.encode("utf-8"))
        except PresetError as error:
            self.state.notice = Notice(f"Not exported:\n{error}")
            return
        except OSError as error:
            self.state.notice = Notice(f"Not exported:\n{path}: {error.strerror or error}")
            return
        self.state.notice = Notice(f"Exported {path}", error=False)

    # ------------------------------------------------------------------------------ the clipboard

    def copy_light(self) -> None:
        if self.state.selected is not None:
            light = self.state.scene.point_lights[self.state.selected]
            set_clipboard(light_to_text(light))
            self.state.notice = Notice(f"Copied {light.name!r}", error=False)

    def copy_cpp(self) -> None:
        if self.state.selected is not None:
            set_clipboard(cpp_light(self.state.scene, self.state.selected))
            self.state.notice = Notice("Copied as C++ for the tutorial's SetPointLights", error=False)

    def _pasted(self) -> PointLight | None:
        base = self.state.document.path.parent if self.state.document.path else None
        try:
            return light_from_text(clipboard(), base)
        except PresetError as error:
            self.state.notice = Notice(f"Cannot paste:\n{error}")
            return None

    def paste_onto_selected(self) -> None:
        """The clipboard light's settings onto the selected light; its name and place stay."""
        index = self.state.selected
        light = self._pasted() if index is not None else None
        if light is None or index is None:
            return
        target = self.state.scene.point_lights[index]
        self.state.commit()
        self.state.set_light(index, replace(light, name=target.name, position=target.position))
        self._edited()

    def paste_as_new(self) -> None:
        light = self._pasted()
        if light is None:
            return
        lights = self.state.scene.point_lights
        if any(other.name == light.name for other in lights):
            light = replace(light, name=unique_name(light.name, lights))
        self.state.commit()
        self.state.set_scene(replace(self.state.scene, point_lights=(*lights, light)))
        self.state.selected = len(lights)
        self._edited()

    # ------------------------------------------------------------------------------ undo steps

    def _replace_scene(self, scene: Scene) -> None:
        self.state.commit()
        self.state.document.scene = scene
        self.state.selected = 0 if scene.point_lights else None
        self.state.solo = None
        self._edited()

    def _edited(self) -> None:
        self.state.touch()
        self.state.commit()  # one undo step, whatever the mouse does next
