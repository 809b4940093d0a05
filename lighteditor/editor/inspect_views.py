"""The viewport's inspect views and A/B compare: pictures computed from the real data, shown in place of the
rendered picture (by the same blit), with a colour bar, a marked pixel and a status line.

The views' GPU renders run here on the UI thread (GL lives there); the float64 reference and the counting run
in one worker thread, so the editor keeps answering; the last finished image stays up meanwhile. Compare draws
A and B off the UI thread (offscreen.py: a worker with a context of its own), each with a method fit for its
light count: a 10,000-light A took seconds a frame here. Nothing here edits the scene: one light's view and
compare renders use copies, so the undo history never sees them.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import moderngl
import numpy as np
from imgui_bundle import imgui

from lighteditor.editor.commands import CTRL, SHIFT, Command, Key
from lighteditor.editor.glfw_library import wake
from lighteditor.editor.offscreen import Painter, WorkerGL, render_pixels
from lighteditor.editor.state import MANY_LIGHTS, EditorState, Notice
from lighteditor.editor.widgets import text_input
from lighteditor.gpu.auto import AutoMethod
from lighteditor.gpu.evaluated import lights_per_pixel_job
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.renderer import Renderer
from lighteditor.maths.inspection import (
    Probe,
    difference_stats,
    difference_steps,
    error_map,
    heat_colours,
    hottest,
    probe,
    side_by_side,
    wipe,
)
from lighteditor.maths.reference import render_reference, to_8bit
from lighteditor.scene.light_table import LightTable, as_lit
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import PresetError, load_preset
from lighteditor.util.background import Latest
from lighteditor.util.errors import RenderError

VIEWS = ("picture", "lights per pixel", "one light", "error", "compare")
AGAINST = ("snapshot A", "preset file", "forward", "reference")
SHOWS = ("wipe", "side by side", "difference")
REFERENCE_WIDTH = 320  # the float64 reference is numpy: a reduced size keeps it to a second or two
WIPE_GRAB_PX = 6.0
BAR_SIZE = (160.0, 10.0)
FORWARD = RenderOptions()


@dataclass
class InspectState:
    """View state only: never saved, never undone."""

    view: str = "picture"
    against: str = "snapshot A"
    show: str = "wipe"
    wipe: float = 0.5  # the wipe line's place, 0 (left edge) to 1: A left of it, B right of it
    probe: bool = False
    snapshot: Scene | None = None  # A, when against is "snapshot A" or "preset file"
    snapshot_name: str = ""
    preset_text: str = ""


@dataclass
class ViewImage:
    """One computed view: the pixels to show and what the overlays say about them."""

    key: tuple
    pixels: np.ndarray  # H x W x 3 uint8, top row first
    legend: str | None = None  # the colour bar's title (None: no bar)
    top: float = 0.0  # the colour bar's top value
    marker: tuple[int, int] | None = None  # (column, row) in pixels' coordinates: the maximum or worst pixel
    summary: str = ""  # for the status bar
    parts: tuple[np.ndarray, np.ndarray] | None = None  # compare: A and B, for a new wipe without a re-render
    wipe: float | None = None  # compare: where the wipe was when these pixels were composed
    serial: int = field(default_factory=itertools.count().__next__)  # a new image, a new number


class InspectViews:
    def __init__(self) -> None:
        self.ctx: moderngl.Context | None = None
        self.renderer: Renderer | None = None
        self.state = InspectState()
        self.shown: ViewImage | None = None
        self.probed: tuple[tuple, Probe | None] | None = None
        self._wanted: tuple | None = None
        self._wanted_content: tuple | None = None  # _wanted without its size
        self._wanted_size: tuple[int, int] | None = None
        # The editor's background worker (lighteditor.util.background), one for the views and one for the probe:
        # jobs on plain data (scenes, tables, pictures), the newest wins, a failure is logged and said once.
        self._views: Latest[ViewImage] = Latest("inspect view", wake=wake)
        self._probes: Latest[tuple[tuple, Probe | None]] = Latest("probe", wake=wake)
        self._painter: Painter[ViewImage] | None = None  # compare's A and B, drawn off the UI thread (start)
        self._failure_shown: str | None = None
        self._texture: moderngl.Texture | None = None
        self._fbo: moderngl.Framebuffer | None = None
        self._uploaded: int | None = None
        self._probe_job: tuple | None = None

    def start(self, ctx: moderngl.Context, renderer: Renderer) -> None:
        self.ctx, self.renderer = ctx, renderer
        self._painter = Painter("compare", wake, renderer.gpu.shaders.directory)
        self.shader_generation = 0  # the viewport's: the painter's renderer follows a shader reload

    # ------------------------------------------------------------------------------ choosing and computing

    @property
    def active(self) -> bool:
        return self.state.view != "picture"

    def take_snapshot(self, state: EditorState) -> None:
        """A := the lighting as it is now (a copy: later edits are B)."""
        self.state.snapshot = state.scene.copy()
        self.state.snapshot_name = f"snapshot at revision {state.revision}"
        self.state.against = "snapshot A"
        self.state.view = "compare"

    def load_a(self, path: Path) -> str | None:
        """A := a preset file's lighting; the error as one line, or None."""
        try:
            self.state.snapshot = load_preset(path)
        except PresetError as error:
            # a file that cannot be read names itself; a problem inside it is named by its field
            return str(error) if error.field == str(path) else f"{path}: {error}"
        self.state.snapshot_name = Path(path).name
        self.state.against = "preset file"
        self.state.view = "compare"
        return None

    def busy(self) -> bool:
        return self._views.busy or self._probes.busy or (self._painter is not None and self._painter.busy)

    def framebuffer(self, state: EditorState, size: tuple[int, int],
                    interactive: bool = False) -> moderngl.Framebuffer | None:
        """The framebuffer to show in place of the picture at `size`, or None for the picture itself.

        Progressive as the picture is: while something is dragged (`interactive`) a view whose content changed
        is computed at half size (a quarter of the pixels: compare draws A and B, at 10,000 lights each takes
        seconds at full size), and at full size once the interaction ends; activity alone recomputes nothing."""
        if not self.active or self.ctx is None:
            return None
        content = self._key(state, (0, 0))
        if content != self._wanted_content:
            wanted_size = (max(1, size[0] // 2), max(1, size[1] // 2)) if interactive else size
        elif not interactive:
            wanted_size = size  # the same content, refined to full size (or kept there)
        else:
            wanted_size = self._wanted_size or size
        key = self._key(state, wanted_size)
        if key != self._wanted:
            self._wanted, self._wanted_content, self._wanted_size = key, content, wanted_size
            self._start(state, wanted_size, key, interactive)
        self._collect()
        self._rewipe()
        if self.shown is None:
            return None
        if self._uploaded != self.shown.serial:  # a new image, or a new wipe
            self._upload(self.shown.pixels)
            self._uploaded = self.shown.serial
        return self._fbo

    def _key(self, state: EditorState, size: tuple[int, int]) -> tuple:
        s = self.state
        scene_key = (state.revision, copy.copy(state.view_camera), state.time if state.has_motion else 0.0,
                     state.options, state.solo, size)
        if s.view == "one light":
            return (s.view, scene_key, state.selected)
        if s.view == "compare":
            return (s.view, scene_key, s.against, s.show, id(s.snapshot))
        return (s.view, scene_key)

    def _start(self, state: EditorState, size: tuple[int, int], key: tuple, interactive: bool = False) -> None:
        """Do the GPU part now; queue the rest for the worker."""
        assert self.ctx is not None and self.renderer is not None
        scene = state.view_scene().copy()
        table = LightTable.from_scene(scene, state.solo)
        lit = as_lit(scene, state.solo)  # what the picture lights: the reference must see the same
        options, time = state.options, state.time
        view = self.state.view
        try:
            if view == "lights per pixel":
                # what needs the renderer (auto's pick, deferred's volumes) now: GL objects stay on this thread
                counting = lights_per_pixel_job(self.renderer, scene, table, size, time, options)
                self._queue(_lights_view, key, counting, options.label(), len(table))
            elif view == "one light":
                self._finish(_one_light(key, self.renderer, scene, state.selected, size, time, options))
            elif view == "error":
                small = _reduced(size)
                picture = self.renderer.render(scene, small, time, options, lights=table)
                self._queue(_error_view, key, lit, picture, small, time)
            elif view == "compare":
                self._compare(key, lit, table, size, time, options, state.solo, interactive)
        except RenderError as error:  # a method that cannot draw this scene says why, in the status bar
            self._finish(ViewImage(key, np.zeros((1, 1, 3), np.uint8), summary=f"cannot show {view}: {error}"))
        finally:
            self.ctx.screen.use()  # hand the window's framebuffer back to ImGui

    def _compare(self, key: tuple, scene: Scene, table: LightTable, size: tuple[int, int], time: float,
                 options: RenderOptions, solo: int | None, interactive: bool = False) -> None:
        """Compare's two pictures: at rest off the UI thread (the painter); while something is dragged at half size
        here, as the viewport's reduced frames are (a value that changes every frame would keep the painter
        a frame behind for as long as the hand moves)."""
        assert self.renderer is not None
        s = self.state
        if s.against == "reference":
            size = _reduced(size)
        # Every display (wipe, side by side, difference) from the same two pictures of the full view: one RMSE
        # and one worst figure whatever the display; side by side shows each at half scale, at the view's aspect.
        b_options = self._concrete(options, len(table))
        a_scene: Scene | None = None
        a_options = b_options
        if s.against == "forward":
            a_scene, a_options = scene, FORWARD
        elif s.against in ("snapshot A", "preset file") and s.snapshot is not None:
            kept = solo if solo is not None and solo < len(s.snapshot.point_lights) else None  # A soloed alike
            a_scene = as_lit(lighting_over(s.snapshot, scene), kept)  # A's lighting in B's world
            a_options = options_for_a(options, len(a_scene.point_lights))  # fit for A's light count
        if self._painter is not None and self._painter.available and not interactive:
            self._views.drop()  # a view asked of the other worker before this is no longer wanted
            self._painter.submit(self.shader_generation, _compare_off_ui_thread, key, scene, table, a_scene, size,
                                 time, b_options, a_options, copy.copy(s))
            return
        if self._painter is not None:
            self._painter.drop()  # a picture of an older content: no longer wanted
        b = self.renderer.render(scene, size, time, b_options, lights=table)
        if s.against == "reference":
            self._queue(_against_reference, key, scene, size, time, b, copy.copy(s))
            return
        a = b if a_scene is None else self.renderer.render(a_scene, size, time, a_options,
                                                            lights=table if a_scene is scene else None)
        self._finish(_composed(key, a, b, s))

    def _concrete(self, options: RenderOptions, lights: int) -> RenderOptions:
        """B's method as the painter draws it: auto's current pick (the UI renderer's auto chooses), or what auto
        draws while it has none; any other method as it is."""
        if options.method != "auto" or self.renderer is None:
            return options
        pick = self.renderer.method("auto").poll() or AutoMethod.interim(lights, options.max_error)
        return dataclasses.replace(RenderOptions.parse(pick), camera_relative=options.camera_relative)

    def _rewipe(self) -> None:
        """The wipe moved: compose again from the kept halves (no render)."""
        shown = self.shown
        if shown is None or shown.parts is None or self.state.show != "wipe" or shown.wipe == self.state.wipe:
            return
        self.shown = _composed(shown.key, shown.parts[0], shown.parts[1], self.state)

    def _queue(self, job: Callable[..., ViewImage], *args: object) -> None:
        if self._painter is not None:
            self._painter.drop()  # a compare asked of the painter before this is no longer wanted
        self._views.submit(job, *args)

    def _collect(self) -> None:
        painted = self._painter.poll() if self._painter is not None else None
        if painted is not None:
            self._finish(painted)
            self._failure_shown = None
            return
        if self._painter is not None and self._painter.error is not None and not self._painter.busy \
                and self._painter.error != self._failure_shown:
            self._failure_shown = self._painter.error  # logged, and said once in the status bar: here too
            self._finish(ViewImage(self._wanted or (), np.zeros((1, 1, 3), np.uint8),
                                   summary=f"cannot compute: {self._painter.error}"))
            if not self._painter.available:
                self._painter, self._wanted = None, None  # no context: compare draws on the UI thread from now
            return
        image = self._views.poll()
        if image is not None:
            self._finish(image)
            self._failure_shown = None
        elif self._views.error is not None and self._views.error != self._failure_shown and not self._views.busy:
            # the newest view could not be computed (logged, and said once in the status bar): say so here too
            self._failure_shown = self._views.error
            self._finish(ViewImage(self._wanted or (), np.zeros((1, 1, 3), np.uint8),
                                   summary=f"cannot compute: {self._views.error}"))

    def _finish(self, image: ViewImage) -> None:
        self.shown = image

    def _upload(self, pixels: np.ndarray) -> None:
        assert self.ctx is not None
        height, width = pixels.shape[:2]
        if self._texture is None or self._texture.size != (width, height):
            self.release()
            self._texture = self.ctx.texture((width, height), 3, alignment=1)
            self._fbo = self.ctx.framebuffer(color_attachments=[self._texture])
        self._texture.write(np.ascontiguousarray(pixels[::-1]).tobytes())  # GL's first row is the bottom one

    def close(self) -> None:
        """The window closes: nothing more is wanted of the painter (a running job ends by itself), GL goes."""
        if self._painter is not None:
            self._painter.drop()
        self.release()

    def release(self) -> None:
        if self._fbo is not None:
            self._fbo.release()
            self._fbo = None
        if self._texture is not None:
            self._texture.release()
            self._texture = None
        self._uploaded = None

    # ------------------------------------------------------------------------------ probe

    def probe_at(self, state: EditorState, size: tuple[int, int], pixel: tuple[int, int]) -> Probe | None:
        """The float64 reference at `pixel` of the picture, computed in the worker; None until it is known."""
        scene = state.view_scene()
        key = ("probe", state.revision, copy.copy(state.view_camera), state.time, state.solo, size, pixel)
        if self.probed is not None and self.probed[0] == key:
            return self.probed[1]
        found = self._probes.poll()
        if found is not None:
            self.probed = found
            if found[0] == key:
                return found[1]
        if self._probe_job != key and not self._probes.busy:
            self._probe_job = key
            self._probes.submit(_probed, key, scene.copy(), size, pixel, state.time,
                                LightTable.from_scene(scene, state.solo))
        return self.probed[1] if self.probed is not None else None

    # ------------------------------------------------------------------------------ overlays

    def halves(self, image_min: imgui.ImVec2, size: tuple[float, float]) -> list[tuple[imgui.ImVec2, tuple]] | None:
        """Where side by side shows A and B (top-left corner and size of each, the view at half scale), for the
        viewport's markers to be drawn over each; None when the view is shown once, full size."""
        if not self.active or self.state.view != "compare" or self.state.show != "side by side":
            return None
        half = (size[0] / 2, size[1] / 2)
        top = image_min.y + (size[1] - half[1]) / 2
        return [(imgui.ImVec2(image_min.x, top), half), (imgui.ImVec2(image_min.x + half[0], top), half)]

    def status(self) -> str:
        if not self.active or self.shown is None:
            return ""
        return self.shown.summary

    def draw_overlays(self, state: EditorState, image_min: imgui.ImVec2, size: tuple[float, float],
                      full_size: tuple[int, int]) -> None:
        """Colour bar, marked pixel, wipe line (draggable) and the probe's tooltip, over the shown image."""
        draw = imgui.get_window_draw_list()
        shown = self.shown if self.active else None
        if shown is not None:
            height, width = shown.pixels.shape[:2]
            if shown.marker is not None:
                x = image_min.x + (shown.marker[0] + 0.5) / width * size[0]
                y = image_min.y + (shown.marker[1] + 0.5) / height * size[1]
                draw.add_circle(imgui.ImVec2(x, y), 7.0, 0xFFFFFFFF, 20, 2.0)
                draw.add_circle(imgui.ImVec2(x, y), 9.0, 0xFF000000, 20, 1.5)
            if shown.legend is not None:
                _colour_bar(draw, image_min, size, shown.legend, shown.top)
            if self.state.view == "compare":
                self._compare_overlay(draw, image_min, size)
        if self.state.probe:
            self._probe_tooltip(state, image_min, size, full_size)

    def _compare_overlay(self, draw: imgui.ImDrawList, image_min: imgui.ImVec2, size: tuple[float, float]) -> None:
        s = self.state
        label_a = {"snapshot A": "A: snapshot", "preset file": f"A: {s.snapshot_name}", "forward": "A: forward",
                   "reference": "A: float64 reference"}[s.against]
        white = 0xFFFFFFFF
        if s.show == "wipe":
            x = image_min.x + s.wipe * size[0]
            draw.add_line(imgui.ImVec2(x, image_min.y), imgui.ImVec2(x, image_min.y + size[1]), white, 2.0)
            imgui.set_cursor_screen_pos(imgui.ImVec2(x - WIPE_GRAB_PX, image_min.y))
            imgui.invisible_button("wipe line", (2 * WIPE_GRAB_PX, size[1]))
            if imgui.is_item_hovered() or imgui.is_item_active():
                imgui.set_mouse_cursor(imgui.MouseCursor_.resize_ew)
            if imgui.is_item_active():
                mouse = imgui.get_io().mouse_pos.x
                s.wipe = min(1.0, max(0.0, (mouse - image_min.x) / max(size[0], 1.0)))
            imgui.set_item_tooltip("Drag: A on the left, B (the current lighting) on the right")
        elif s.show == "side by side":
            x = image_min.x + size[0] / 2
            draw.add_line(imgui.ImVec2(x, image_min.y), imgui.ImVec2(x, image_min.y + size[1]), white, 2.0)
        text_y = image_min.y + size[1] - imgui.get_text_line_height() - 24
        draw.add_text(imgui.ImVec2(image_min.x + 8, text_y), white, label_a)
        b_text = "B: current" if s.show != "difference" else "|A - B|"
        draw.add_text(imgui.ImVec2(image_min.x + size[0] - imgui.calc_text_size(b_text).x - 8, image_min.y + 8),
                      white, b_text)

    def _probe_tooltip(self, state: EditorState, image_min: imgui.ImVec2, size: tuple[float, float],
                       full_size: tuple[int, int]) -> None:
        mouse = imgui.get_io().mouse_pos
        inside = image_min.x <= mouse.x < image_min.x + size[0] and image_min.y <= mouse.y < image_min.y + size[1]
        if not inside or not imgui.is_window_hovered():
            return
        pixel = (int((mouse.x - image_min.x) / size[0] * full_size[0]),
                 int((mouse.y - image_min.y) / size[1] * full_size[1]))
        found = self.probe_at(state, full_size, pixel)
        imgui.begin_tooltip()
        imgui.text(f"pixel {pixel[0]}, {pixel[1]} (float64 reference)")
        if found is None:
            imgui.text_disabled("no ground here" if self.probed is not None and not self.busy() else "computing...")
        else:
            r, g, b = found.final
            imgui.text(f"final {r:.4f} {g:.4f} {b:.4f}  = {found.final_8bit} of 255")
            sr, sg, sb = found.sun
            imgui.text(f"sun   {sr:.4f} {sg:.4f} {sb:.4f}  ({100 * found.sun_share:.1f}%)")
            for light in found.lights:
                swatch = imgui.ImVec4(*(min(c, 1.0) for c in light.color), 1.0)
                imgui.color_button(f"##probe{light.index}", swatch, imgui.ColorEditFlags_.no_tooltip,
                                   (imgui.get_text_line_height(), imgui.get_text_line_height()))
                imgui.same_line()
                imgui.text(f"{light.name}: {100 * light.share:.1f}%")
        imgui.end_tooltip()

    # ------------------------------------------------------------------------------ the View menu's settings

    def draw_settings(self, state: EditorState) -> str | None:
        """The compare settings (inside a menu); the error of a preset that cannot be A, or None."""
        s = self.state
        for against in AGAINST:
            if imgui.menu_item(f"Compare against {against}", "", s.against == against)[0]:
                if against in ("snapshot A", "preset file") and s.snapshot is None:
                    self.take_snapshot(state)  # no A: B against itself would say a perfect 0, so A is the lighting now
                    continue  # "A: snapshot" until a preset file is typed in below
                s.against = against
                s.view = "compare"
        for show in SHOWS:
            if imgui.menu_item(f"Show {show}", "W" if show == "wipe" else "", s.show == show)[0]:
                s.show = show
        imgui.set_next_item_width(imgui.get_font_size() * 14)
        entered, s.preset_text = text_input("A from preset", s.preset_text, imgui.InputTextFlags_.enter_returns_true)
        imgui.set_item_tooltip("A preset file's path; Enter loads it as A (its lights, the current camera)")
        if entered:
            return self.load_a(Path(s.preset_text))
        return None


def _reduced(size: tuple[int, int]) -> tuple[int, int]:
    width = min(size[0], REFERENCE_WIDTH)
    return width, max(1, round(size[1] * width / max(size[0], 1)))


def _lights_view(key: tuple, counting: Callable[[], np.ndarray], label: str, lights: int) -> ViewImage:
    counts = counting()
    top, place = hottest(counts)
    return ViewImage(key, heat_colours(counts, max(top, 1)), "lights per pixel", top, place,
                     f"{label}: up to {top} of {lights} lights per pixel")


def _against_reference(key: tuple, scene: Scene, size: tuple[int, int], time: float, b: np.ndarray,
                       shown: InspectState) -> ViewImage:
    return _composed(key, to_8bit(render_reference(scene, size, time)[0]), b, shown)


def _probed(key: tuple, scene: Scene, size: tuple[int, int], pixel: tuple[int, int], time: float,
            table: LightTable) -> tuple[tuple, Probe | None]:
    return key, probe(scene, size, pixel, time, table)


def _one_light(key: tuple, renderer: Renderer, scene: Scene, selected: int | None, size: tuple[int, int],
               time: float, options: RenderOptions) -> ViewImage:
    alone = dataclasses.replace(scene, sun=dataclasses.replace(scene.sun, color=(0.0, 0.0, 0.0)))
    if selected is None:
        lights = LightTable.from_lights([], [])
        summary = "one light: none selected (select one; no sun)"
    else:
        light = scene.point_lights[selected]
        lights = LightTable.from_lights([selected], [light])  # muted or not soloed: shown all the same
        summary = f"only {light.name} (no sun)"
    pixels = renderer.render(alone, size, time, options, lights=lights)
    return ViewImage(key, pixels, summary=summary)


def _error_view(key: tuple, scene: Scene, picture: np.ndarray, size: tuple[int, int], time: float) -> ViewImage:
    reference, mask = render_reference(scene, size, time)
    found = error_map(picture, reference, mask)
    top = max(found.worst, 1)
    return ViewImage(key, heat_colours(found.steps, top), "error, 8-bit steps", top, found.worst_pixel,
                     f"against the reference at {size[0]}x{size[1]}: worst {found.worst} steps, "
                     f"RMSE {found.rmse:.3f}")


def options_for_a(options: RenderOptions, lights: int) -> RenderOptions:
    """How compare draws A: B's method, unless A's light count needs another. Forward on thousands of lights
    takes seconds a frame on a CPU rasteriser, and auto would remake its choice for A and then for B every
    frame: both draw A with what auto draws while it chooses (culled under the budget for many lights)."""
    if options.method == "auto" or (options.method == "forward" and lights > MANY_LIGHTS):
        pick = AutoMethod.interim(lights, options.max_error if options.method == "auto" else 1.0)
        return dataclasses.replace(RenderOptions.parse(pick), camera_relative=options.camera_relative)
    return options


def lighting_over(a: Scene, b: Scene) -> Scene:
    """A's lighting (its point lights and sun) over B's ground, material and camera: what compare compares, so
    its figures measure the lighting, not another file's ground or material."""
    return dataclasses.replace(b, point_lights=a.point_lights, sun=a.sun)


def _compare_off_ui_thread(gl: WorkerGL, key: tuple, scene: Scene, table: LightTable, a_scene: Scene | None,
                           size: tuple[int, int], time: float, b_options: RenderOptions, a_options: RenderOptions,
                           shown: InspectState) -> ViewImage:
    """Compare's pictures in the painter (offscreen.py): B, then A (or the reference), then the composed view."""
    try:
        b = render_pixels(gl, scene, size, time, b_options, table)
        if shown.against == "reference":
            return _against_reference(key, scene, size, time, b, shown)
        a = b if a_scene is None else render_pixels(gl, a_scene, size, time, a_options,
                                                    table if a_scene is scene else None)
    except RenderError as error:  # a method that cannot draw this scene says why, in the status bar
        return ViewImage(key, np.zeros((1, 1, 3), np.uint8), summary=f"cannot show compare: {error}")
    return _composed(key, a, b, shown)


def _composed(key: tuple, a: np.ndarray, b: np.ndarray, s: InspectState) -> ViewImage:
    rmse, worst = difference_stats(a, b)
    what = {"snapshot A": "snapshot A's", "preset file": f"{s.snapshot_name}'s"}.get(s.against)
    world = f" (A: {what} lights and sun over B's ground, material and camera)" if what else ""
    summary = f"A/B: RMSE {rmse:.3f} steps, worst {worst} steps{world}"
    if s.show == "side by side":
        return ViewImage(key, side_by_side(a, b), summary=summary, parts=(a, b))
    if s.show == "difference":
        steps = difference_steps(a, b)
        return ViewImage(key, heat_colours(steps, max(worst, 1)), "|A - B|, 8-bit steps", max(worst, 1),
                         hottest(steps)[1] if worst else None, summary, parts=(a, b))
    return ViewImage(key, wipe(a, b, s.wipe), summary=summary, parts=(a, b), wipe=s.wipe)


def _colour_bar(draw: imgui.ImDrawList, image_min: imgui.ImVec2, size: tuple[float, float], legend: str,
                top: float) -> None:
    width, height = BAR_SIZE
    x0 = image_min.x + size[0] - width - 12
    y0 = image_min.y + size[1] - height - 12
    steps = heat_colours(np.linspace(0.0, 1.0, 6), 1.0)
    draw.add_rect_filled(imgui.ImVec2(x0 - 6, y0 - 2 * imgui.get_text_line_height() - 6),
                         imgui.ImVec2(x0 + width + 6, y0 + height + 4), 0xB0000000)
    for k in range(5):
        left, right = (imgui.get_color_u32(imgui.ImVec4(*(steps[j] / 255.0), 1.0)) for j in (k, k + 1))
        draw.add_rect_filled_multi_color(imgui.ImVec2(x0 + width * k / 5, y0),
                                         imgui.ImVec2(x0 + width * (k + 1) / 5, y0 + height),
                                         left, right, right, left)
    text_y = y0 - imgui.get_text_line_height() - 2
    white = 0xFFFFFFFF
    draw.add_text(imgui.ImVec2(x0, text_y - imgui.get_text_line_height()), white, legend)
    draw.add_text(imgui.ImVec2(x0, text_y), white, "0")
    top_text = f"{top:g}"
    draw.add_text(imgui.ImVec2(x0 + width - imgui.calc_text_size(top_text).x, text_y), white, top_text)


def inspect_commands(views: InspectViews, state: EditorState) -> list[Command]:
    """The View menu's entries for the inspect views, with their keys."""
    s = views.state

    def choose(view: str) -> Callable[[], None]:
        def action() -> None:
            if view == "compare" and s.against == "snapshot A" and s.snapshot is None:
                views.take_snapshot(state)  # nothing to compare with yet: A is the lighting as it is now
                return
            s.view = "picture" if s.view == view and view != "picture" else view

        return action

    def flip_probe() -> None:
        s.probe = not s.probe

    def next_show() -> None:
        s.show = SHOWS[(SHOWS.index(s.show) + 1) % len(SHOWS)]
        s.view = "compare"

    keys = (Key._1, Key._2, Key._3, Key._4, Key._5)
    commands = [Command("View", f"{view.capitalize()}", choose(view), (key,), key_name,
                        checked=lambda view=view: s.view == view, separator_before=view == "picture")
                for view, key, key_name in zip(VIEWS, keys, "12345", strict=True)]
    commands += [
        Command("View", "Pixel probe", flip_probe, (Key.p,), "P", checked=lambda: s.probe),
        Command("View", "Snapshot A", lambda: views.take_snapshot(state), (CTRL | SHIFT | Key.a,), "Ctrl+Shift+A"),
        Command("View", "Next compare display", next_show, (Key.w,), "W"),
        Command("View", "Compare settings", lambda: None, submenu=lambda: _settings(views, state)),
    ]
    return commands


def _settings(views: InspectViews, state: EditorState) -> None:
    problem = views.draw_settings(state)
    if problem is not None:
        state.notice = Notice(f"Cannot compare with that preset:\n{problem}")
