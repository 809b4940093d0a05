"""The editor's interop commands through its real GUI: menus clicked by the ImGui test engine, the system
clipboard as text, files written and read back, every scene change undone."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from imgui_bundle import hello_imgui, imgui

from lighteditor.editor.interop_commands import clipboard, set_clipboard
from lighteditor.interop.code_export import cpp_code
from lighteditor.interop.gltf_export import export_gltf
from lighteditor.interop.gltf_import import import_gltf
from lighteditor.interop.html_export import html_page
from lighteditor.scene.presets import load_preset

CTRL, Key = imgui.Key.mod_ctrl, imgui.Key


def patient() -> None:
    """These tests click through many dialogs: a loaded machine's slow frames must not trip the watchdog."""
    io = imgui.test_engine.get_io(hello_imgui.get_imgui_test_engine())
    io.config_watchdog_warning, io.config_watchdog_kill_test = 240.0, 480.0


# Another program reading the system clipboard, as a text editor or a second editor window would.
READ_CLIPBOARD = """
import glfw
glfw.init()
glfw.window_hint(glfw.VISIBLE, False)
glfw.create_window(64, 64, "reader", None, None)
print(glfw.get_clipboard_string(None).decode())
"""


def clipboard_seen_by_another_process(ctx) -> str:
    """Keep drawing frames while it asks: X hands the text over through the owning window's event loop."""
    reader = subprocess.Popen([sys.executable, "-c", READ_CLIPBOARD], stdout=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while reader.poll() is None and time.monotonic() < deadline:
        ctx.yield_(1)
    out, _ = reader.communicate(timeout=5)
    return out


def menu(ctx, path: str) -> None:
    ctx.menu_click(f"//##MainMenuBar/{path}")
    ctx.yield_(2)


def choose_path(ctx, title: str, path: Path, button: str) -> None:
    ctx.item_click(f"//{title}/##path")
    ctx.key_chars_replace(str(path))
    ctx.item_click(f"//{title}/{button}")
    ctx.yield_(2)


def test_export_gltf_and_code_import_back_and_undo(editor, workdir: Path, drive):
    app = editor()
    state = app.state
    studio = load_preset(workdir / "presets" / "studio.json")
    export_gltf(studio, workdir / "studio.glb")
    seen = {}

    def test(ctx):
        patient()
        menu(ctx, "File/Export glTF...")
        choose_path(ctx, "Export glTF", workdir / "chase.gltf", "Export")
        menu(ctx, "File/Export code...")
        choose_path(ctx, "Export code", workdir / "lights.h", "Export")
        menu(ctx, "File/Export code...")
        choose_path(ctx, "Export code", workdir / "lights.glsl", "Export")
        menu(ctx, "File/Export web page...")
        choose_path(ctx, "Export web page", workdir / "chase", "Export")  # the suffix is added
        before = state.scene.copy()
        menu(ctx, "File/Import glTF...")
        choose_path(ctx, "Import glTF", workdir / "studio.glb", "Import")
        seen["imported"] = state.scene.copy()
        ctx.key_press(CTRL | Key.z)
        seen["undone"] = state.scene.copy()
        assert state.scene == before
        (workdir / "broken.glb").write_bytes(b"glTF\x02\x00\x00\x00")
        menu(ctx, "File/Import glTF...")
        choose_path(ctx, "Import glTF", workdir / "broken.glb", "Import")
        seen["notice"] = app.question.text  # errors come up in the Problem dialog
        ctx.item_click("//Problem/OK")
        seen["after_broken"] = state.scene.copy()

    drive(app, test)
    tutorial = load_preset(workdir / "presets" / "tutorial20.json")
    assert import_gltf(workdir / "chase.gltf").scene == tutorial
    assert "SetPointLights(PointLight* pl, float Scale)" in (workdir / "lights.h").read_text()
    assert "const PointLight PointLightValues[2]" in (workdir / "lights.glsl").read_text()
    # the command line's converter, to the byte (tests/web open such pages in a browser)
    assert (workdir / "chase.html").read_text() == html_page(tutorial, file_name="tutorial20.json")
    assert seen["imported"] == studio
    assert seen["undone"] == tutorial == seen["after_broken"]
    assert "Cannot import broken.glb" in seen["notice"] and "truncated" in seen["notice"]


def test_copy_paste_lights_through_the_clipboard_and_copy_as_cpp(editor, workdir: Path, drive):
    app = editor()
    state = app.state
    seen = {}

    def test(ctx):
        patient()
        ctx.set_ref("Viewport")
        ctx.item_click("**/Pause")
        ctx.set_ref("Lights")
        ctx.item_click("**/blue")
        menu(ctx, "Edit/Copy light")
        seen["copied"] = json.loads(clipboard())
        seen["elsewhere"] = clipboard_seen_by_another_process(ctx)
        ctx.set_ref("Lights")
        ctx.item_click("**/orange")
        menu(ctx, "Edit/Paste light onto selected")
        orange = state.scene.point_lights[0]
        seen["pasted"] = (orange.name, orange.position, orange.color, orange.motion)
        ctx.key_press(CTRL | Key.z)
        seen["undone_color"] = state.scene.point_lights[0].color
        menu(ctx, "Edit/Paste as new light")
        seen["new"] = (len(state.scene.point_lights), state.scene.point_lights[-1].name, state.selected)
        menu(ctx, "Edit/Copy as C++")
        seen["cpp"] = clipboard()
        set_clipboard('{"color": [1, 1, 1]}')  # what a person might paste by mistake
        menu(ctx, "Edit/Paste as new light")
        seen["refused"] = (len(state.scene.point_lights), app.question.text)
        ctx.item_click("//Problem/OK")
        ctx.key_press(CTRL | Key.z)  # the paste as a new light
        seen["undone_new"] = [light.name for light in state.scene.point_lights]

    drive(app, test)
    blue = load_preset(workdir / "presets" / "tutorial20.json").point_lights[1]
    assert seen["copied"]["name"] == "blue" and seen["copied"]["color"] == [0.0, 0.5, 1.0]
    assert json.loads(seen["elsewhere"]) == seen["copied"]
    assert seen["pasted"] == ("orange", (7.0, 1.0, 10.0), blue.color, blue.motion)  # name and place stay
    assert seen["undone_color"] == (1.0, 0.5, 0.0)
    assert seen["new"] == (3, "blue 1", 2)
    assert seen["cpp"].startswith("// blue 1\npl[2].Color = Vector3f(0.0f, 0.5f, 1.0f);")
    count, notice = seen["refused"]
    assert count == 3 and "Cannot paste" in notice and "missing required key" in notice
    assert seen["undone_new"] == ["orange", "blue"]


def test_an_export_onto_an_existing_file_asks_first(editor, workdir: Path, drive):
    mine = workdir / "mytutorial.cpp"
    mine.write_text("// the user's own code\n")
    app = editor()
    seen = {}

    def test(ctx):
        menu(ctx, "File/Export code...")
        choose_path(ctx, "Export code", mine, "Export")  # replaced the user's file without a word
        seen["asked"] = app.question.text
        ctx.item_click("//Replace file/Cancel")
        ctx.yield_(2)
        seen["kept"] = mine.read_text()
        menu(ctx, "File/Export code...")
        choose_path(ctx, "Export code", mine, "Export")
        ctx.item_click("//Replace file/Replace")
        ctx.yield_(2)

    drive(app, test)
    assert "mytutorial.cpp already exists" in seen["asked"] and seen["kept"] == "// the user's own code\n"
    assert mine.read_text() == cpp_code(app.state.scene)  # replaced when asked to


def test_an_imports_warnings_reach_the_status_bar(editor, workdir: Path, drive):
    spot = workdir / "spot.gltf"
    spot.write_text(json.dumps({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"translation": [1, 2, 3], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "spot", "name": "s1", "intensity": 5}]}}}))
    app = editor()
    seen = {}

    def test(ctx):
        app.interop.import_file(spot)
        ctx.yield_(2)
        seen["bar"] = app.status_message()
        seen["warning"] = app.state.notice.warning

    drive(app, test)
    # two notes (the open scene's ground is kept: the file has no mesh; the exposure chosen), two warnings
    assert seen["bar"].startswith("Imported 1 lights from spot.gltf") and "(+4 more: hover)" in seen["bar"], seen
    assert seen["warning"]  # drawn in orange: something was dropped
    assert "imported as a point light" in app.state.notice.text
    assert "the open scene's ground is kept" in app.state.notice.text
    assert "exposure: the file's intensities x " in app.state.notice.text


def test_an_imported_files_embedded_texture_is_kept_when_its_own_is_gone(editor, workdir: Path, drive):
    # The editor dropped it: the ground turned plain white while the notice said the embedded copy was used.
    document = json.loads((workdir / "presets" / "tutorial20.json").read_text())
    document["ground"]["texture"] = "g.png"
    source = workdir / "textured.json"
    source.write_text(json.dumps(document))
    picture = workdir / "g.png"
    picture.write_bytes((Path(__file__).parents[2] / "docs" / "tutorial20.png").read_bytes())
    glb = workdir / "textured.glb"
    export_gltf(load_preset(source), glb)
    picture.unlink()
    app = editor()
    kept = workdir / "presets" / "tutorial20.ground.png"
    kept.write_bytes(b"the user's own file")  # never written over: the next free name is taken
    seen = {}

    def test(ctx):
        app.interop.import_file(glb)
        ctx.yield_(3)
        seen["texture"] = app.state.scene.ground.texture
        seen["notice"] = app.state.notice.text

    drive(app, test)
    written = workdir / "presets" / "tutorial20.ground-2.png"
    assert Path(seen["texture"]) == written.resolve()
    assert written.read_bytes() == import_gltf(glb).texture_png and kept.read_bytes() == b"the user's own file"
    assert f"the embedded ground texture is kept as {written}" in seen["notice"]
