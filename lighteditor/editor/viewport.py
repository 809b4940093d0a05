"""The 3D viewport: the renderer into a framebuffer shown as an image, with markers, gizmo and mouse.

Nothing is re-rendered when nothing that the picture depends on changed. While something is
dragged (or the animation plays) and a full-size frame would blow the frame budget, the frame is
drawn at a lower resolution and refined when the interaction ends. A full-size picture that would blow
the budget (thousands of lights: seconds on a CPU rasteriser) is drawn off the UI thread (offscreen.py):
the last picture stays up until it comes, and the editor keeps answering meanwhile (an undo at 10,000
lights cost seconds of UI-thread time before this, now milliseconds).
"""

from __future__ import annotations

import copy
import math
import statistics
import time
from collections import deque
from dataclasses import dataclass, fields, replace

import moderngl
import numpy as np
from imgui_bundle import imgui, imguizmo

from lighteditor.editor.backdrop import Backdrop
from lighteditor.editor.camera_control import orbit, pan
from lighteditor.editor.inspect_views import InspectViews
from lighteditor.editor.offscreen import Painted, Painter, paint_picture
from lighteditor.editor.state import MANY_LIGHTS, EditorState
from lighteditor.gpu.auto import AutoMethod
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.renderer import Renderer
from lighteditor.scene.camera import look_at, perspective, view_basis, view_projection
from lighteditor.scene.falloff import STEP_8BIT, VISIBLE_SHARE, light_radius, share_radius
from lighteditor.scene.light_table import LightTable, is_lit, light_identities
from lighteditor.scene.model import PointLight, Scene
from lighteditor.util.errors import RenderError
from lighteditor.util.recent import Recent

gizmo = imguizmo.im_guizmo

FRAME_BUDGET_MS = 30.0  # above this per frame, interactive frames drop resolution
SCALES = (1.0, 0.71, 0.5, 0.35, 0.25)  # a few fixed levels: targets are reused, the picture does not jitter
ORBIT_RADIANS_PER_PIXEL = 0.008
PICK_RADIUS_PX = 9.0
MARKER_RADIUS_PX = 5.0
RADIUS_SEGMENTS = 96


@dataclass(frozen=True, slots=True)
class DrawKey:
    """Everything the picture depends on: when it is unchanged, the last frame is shown again."""

    revision: int
    camera: object
    size: tuple[int, int]
    time: float
    options: object
    solo: int | None
    shader_generation: int
    auto_pick: str | None = None  # with the auto method: its pick, made in the background (a new one redraws)


class SceneLights:
    """Every light of the edited scene as one LightTable (row i = light i), kept up to date row by row:
    after an edit only the lights that changed are read again (a full read costs ~30 ms at 10,000), and the
    tables of the last few tuples of lights are kept (an undo at 100,000 lights goes back to one of them)."""

    def __init__(self) -> None:
        # per tuple of lights (held: their identities stay theirs): (their identities, their table)
        self._recent: Recent[tuple[np.ndarray, LightTable]] = Recent()
        self._table: LightTable | None = None
        self._revision = -1

    def table(self, state: EditorState) -> LightTable:
        if self._table is not None and state.revision == self._revision:
            return self._table
        lights = state.scene.point_lights
        self._table = self._recent.get((lights,), lambda: self._read(lights))[1]
        self._revision = state.revision
        return self._table

    def _read(self, lights: tuple[PointLight, ...]) -> tuple[np.ndarray, LightTable]:
        """The table of `lights`: from the newest kept one where few lights differ from its."""
        newest = self._recent.latest()
        identities = light_identities(lights)
        changed = None
        if newest is not None and len(lights) == len(newest[0]):
            # A light that is not the object the newest table read (lights are frozen: the same object, the same light)
            changed = np.flatnonzero(identities != newest[0])
        if changed is None or len(changed) > len(lights) // 4:
            return identities, LightTable.from_lights(list(range(len(lights))), lights)
        table = newest[1]
        if len(changed):
            rows = LightTable.from_lights(changed, [lights[i] for i in changed])
            columns = {f.name: getattr(table, f.name).copy() for f in fields(LightTable)}
            for name, column in columns.items():
                column[changed] = getattr(rows, name)
            table = LightTable(**columns)
        return identities, table


class Viewport:
    def __init__(self, ctx: moderngl.Context, renderer: Renderer) -> None:
        self.ctx = ctx
        self.backdrop = Backdrop()  # the picture goes under ImGui by a blit, not as an ImGui image
        self.inspect: InspectViews | None = None  # the inspect views and compare, shown in place of the picture
        self.renderer = renderer
        self.shader_generation = 0
        self.error: str | None = None
        self.draw_ms: deque[float] = deque(maxlen=30)
        self.drawn_sizes: deque[tuple[int, int]] = deque(maxlen=120)
        self.frames_drawn = 0
        # Full-size pictures drawn off the UI thread (None: never, e.g. for a screenshot taken after n frames)
        self.painter: Painter[Painted] | None = Painter("viewport picture", _wake,
                                                                renderer.gpu.shaders.directory)
        self.painted_sizes: deque[tuple[int, int]] = deque(maxlen=120)  # of the pictures the painter drew
        self._asked: DrawKey | None = None  # the picture asked of the painter last
        self.up_to_date = False  # the last frame showed what the picture should be now, at full size
        self._targets: dict[tuple[int, int], tuple[moderngl.Texture, moderngl.Framebuffer]] = {}
        self._shown: moderngl.Texture | None = None
        self._shown_fbo: moderngl.Framebuffer | None = None
        self._drawn: DrawKey | None = None
        self._ms_per_pixel: float | None = None
        self._lights: tuple[tuple[int, int | None], LightTable] | None = None
        self._markers: tuple[tuple, tuple[np.ndarray, np.ndarray]] | None = None  # (key, _marker_positions)
        self.scene_lights = SceneLights()  # every light, lit or not: the markers and the lit table
        self._drag: str | None = None  # "orbit" or "pan" while the mouse drags the picture
        self._drag_moved = 0.0
        self.image_min = imgui.ImVec2(0, 0)
        self.image_size = (0, 0)  # framebuffer pixels of the full-resolution picture
        self.fixed_size: tuple[int, int] | None = None  # render at this size whatever the window (bench)
        self.ring_labels: list[str] = []  # what the rings drawn in the last frame say (for tests)
        self.ring_label_rects: list[tuple[float, float, float, float]] = []  # where they are: x, y, w, h

    # ------------------------------------------------------------------------------ drawing

    def target(self, size: tuple[int, int]) -> tuple[moderngl.Texture, moderngl.Framebuffer]:
        if size not in self._targets:
            if len(self._targets) > len(SCALES):  # the full size and the reduced levels
                texture, fbo = self._targets.pop(next(iter(self._targets)))
                fbo.release()
                texture.release()
            texture = self.ctx.texture(size, 4)
            texture.swizzle = "RGB1"  # the shader's alpha is a by-product; ImGui would blend with it
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            self._targets[size] = (texture, self.ctx.framebuffer(color_attachments=[texture]))
        return self._targets[size]

    def light_table(self, state: EditorState) -> LightTable:
        """The lit lights (light_table.is_lit), from the table of all lights."""
        key = (state.revision, state.solo)
        if self._lights is None or self._lights[0] != key:
            every = self.scene_lights.table(state)
            lit = state.lit_rows
            self._lights = (key, every if len(lit) == len(every) else every.subset(lit))
        return self._lights[1]

    def render_if_needed(self, state: EditorState, full_size: tuple[int, int], interactive: bool) -> None:
        """Draw the picture when what it shows changed: the scene's revision, the view, the time, the size, the
        method (DrawKey). `interactive` (something is being dragged or typed, or the animation plays) only
        lowers the resolution of a picture that must be drawn anyway; it never causes a draw by itself: a
        click or a keystroke in a widget that changes nothing costs no frame (at 10,000 lights one is seconds).
        A reduced picture is drawn again at full size once the interaction ends."""
        pick = self.renderer.method("auto").poll() if state.options.method == "auto" else None
        wanted = DrawKey(state.revision, copy.copy(state.view_camera), full_size,
                         state.time if state.has_motion else 0.0, state.options, state.solo,
                         self.shader_generation, pick)
        self._take_painted(wanted)
        self.up_to_date = wanted == self._drawn
        if self.up_to_date:
            return
        same_picture = self._drawn is not None and replace(self._drawn, size=full_size) == wanted
        if same_picture and (interactive or self.error is not None):
            return  # a reduced picture of this very content is shown: refined when the interaction ends
        if not interactive and self._paint_elsewhere(state, full_size):
            if wanted != self._asked:  # the last picture stays up until the painter's comes
                self._asked = wanted
                table, scene = self.light_table(state), state.view_scene()  # frozen: safe in another thread
                self.painter.submit(self.shader_generation, paint_picture, wanted, scene, full_size, state.time,
                                    self._painter_options(state, scene, table, full_size), table)
            return
        self._asked = None  # drawn here: a picture still being painted is no longer wanted
        scale = 1.0
        if interactive and self._ms_per_pixel is not None:
            predicted = self._ms_per_pixel * full_size[0] * full_size[1]
            scale = next((s for s in SCALES if predicted * s * s <= FRAME_BUDGET_MS), SCALES[-1])
        elif self._ms_per_pixel is None and len(state.scene.point_lights) > MANY_LIGHTS:
            scale = SCALES[-1]  # a first picture soon (its cost is unknown yet); the next frame refines it
        size = (max(1, round(full_size[0] * scale)), max(1, round(full_size[1] * scale)))
        key = replace(wanted, size=size)
        texture, fbo = self.target(size)
        started = time.perf_counter()
        try:
            self.renderer.draw(state.view_scene(), fbo, state.time, state.options, self.light_table(state))
            self.ctx.finish()
        except RenderError as error:
            self.error = str(error)
            self._drawn = key  # do not retry every frame; a change of anything retries
            return
        finally:
            self.ctx.screen.use()  # hand the window's framebuffer back to ImGui
        elapsed = 1000.0 * (time.perf_counter() - started)
        self.draw_ms.append(elapsed)
        self.drawn_sizes.append(size)
        cost = elapsed / (size[0] * size[1])
        # Smoothed, so that one slow frame does not flip the resolution back and forth.
        self._ms_per_pixel = cost if self._ms_per_pixel is None else 0.7 * self._ms_per_pixel + 0.3 * cost
        self.error = None
        self._shown, self._shown_fbo = texture, fbo
        self._drawn = key
        self.frames_drawn += 1

    def _paint_elsewhere(self, state: EditorState, full_size: tuple[int, int]) -> bool:
        """Whether this full-size picture goes to the painter: it would blow the frame budget here and the
        painter can draw."""
        if self.painter is None or not self.painter.available:
            return False
        if self._ms_per_pixel is None:
            return False  # the first picture, reduced at many lights, is drawn here: it comes soon, and says the cost
        return self._ms_per_pixel * full_size[0] * full_size[1] > FRAME_BUDGET_MS

    def _painter_options(self, state: EditorState, scene: Scene, table: LightTable,
                         size: tuple[int, int]) -> RenderOptions:
        """The method the painter draws with: auto's pick for this frame (asked of the UI renderer's auto, which
        chooses in its background worker and meanwhile gives its last pick), or what auto draws while it has
        none. The painter's own auto would choose in the painter's thread: seconds of Python holding the lock
        the UI thread runs on."""
        options = state.options
        if options.method != "auto":
            return options
        auto = self.renderer.method("auto")
        frame = frame_inputs(scene, table, size, state.time, options.camera_relative)
        choice = auto.choice(scene, frame, options.max_error)
        pick = choice.method if choice is not None else AutoMethod.interim(len(table), options.max_error)
        return replace(RenderOptions.parse(pick), camera_relative=options.camera_relative)

    def _take_painted(self, wanted: DrawKey) -> None:
        """Show the painter's picture if it is of what is wanted now (an older one is dropped: newer is shown)."""
        if self.painter is None:
            return
        painted = self.painter.poll()
        if painted is None:
            if self._asked is not None and not self.painter.busy and self.painter.error is not None:
                self._asked = None  # it failed (logged, said in the status bar): draw here next
                if not self.painter.available:
                    self.painter = None
            return
        if painted.key != wanted or painted.key != self._asked:
            return
        self._asked = None
        if painted.pixels is None:
            self.error = painted.error
            self._drawn = painted.key
            return
        height, width = painted.pixels.shape[:2]
        texture, fbo = self.target((width, height))
        texture.write(painted.pixels.tobytes())  # its alpha is swizzled away (target)
        self.painted_sizes.append((width, height))
        cost = painted.ms / (width * height)
        self._ms_per_pixel = cost if self._ms_per_pixel is None else 0.7 * self._ms_per_pixel + 0.3 * cost
        self.error = None
        self._shown, self._shown_fbo = texture, fbo
        self._drawn = painted.key
        self.frames_drawn += 1

    @property
    def painting(self) -> bool:
        """A picture is being drawn off the UI thread (the one shown is older)."""
        return self._asked is not None

    @property
    def shown_size(self) -> tuple[int, int] | None:
        return self._shown.size if self._shown is not None else None

    @property
    def median_draw_ms(self) -> float | None:
        return statistics.median(self.draw_ms) if self.draw_ms else None

    def read_pixels(self) -> np.ndarray:
        """The last picture shown, H x W x 3 uint8, top row first (for tests and checks)."""
        assert self._shown is not None
        w, h = self._shown.size
        data = np.frombuffer(self._shown.read(), dtype=np.uint8).reshape(h, w, 4)
        return data[::-1, :, :3].copy()

    # ------------------------------------------------------------------------------ the window

    def draw(self, state: EditorState, interactive: bool) -> bool:
        """Draw the picture, overlays and gizmo in the current window; True while the mouse or
        gizmo is dragging something here."""
        avail = imgui.get_content_region_avail()
        scale = imgui.get_io().display_framebuffer_scale
        width, height = max(1, int(avail.x)), max(1, int(avail.y))
        full = self.fixed_size or (max(1, int(width * scale.x)), max(1, int(height * scale.y)))
        self.image_size = full
        state.view_aspect = width / height
        busy = interactive or self._drag is not None or gizmo.is_using()
        self.render_if_needed(state, full, busy or state.playing)

        self.image_min = imgui.get_cursor_screen_pos()
        shown = self.inspect.framebuffer(state, full, busy or state.playing) if self.inspect is not None else None
        if shown is not None or self._shown_fbo is not None:
            self.backdrop.show(shown or self._shown_fbo, self.image_min, (width, height))
        else:
            imgui.dummy((width, height))
        imgui.set_cursor_screen_pos(self.image_min)
        if self._drag is None and (gizmo.is_over() or gizmo.is_using()):
            # ImGuizmo only grabs the mouse when no item is hovered: leave the canvas out meanwhile.
            imgui.dummy((width, height))
        else:
            imgui.set_next_item_allow_overlap()  # the compare's wipe line is dragged over it
            imgui.invisible_button("canvas", (width, height),
                                   imgui.ButtonFlags_.mouse_button_left | imgui.ButtonFlags_.mouse_button_right
                                   | imgui.ButtonFlags_.mouse_button_middle)
            self._mouse(state)
        scene = state.view_scene()
        halves = self.inspect.halves(self.image_min, (width, height)) if self.inspect is not None else None
        if halves is None:
            self._draw_overlays(state, scene, (width, height))
        else:  # compare side by side: the view twice at half scale, each with its markers where its lights are
            whole = self.image_min
            for corner, half in halves:
                self.image_min = corner
                self._draw_overlays(state, scene, half)
            self.image_min = whole
        if self.inspect is not None:
            self.inspect.draw_overlays(state, self.image_min, (width, height), full)
        # the gizmo works in the full view: over two half-scale pictures it would point at neither
        moving = self._gizmo(state, scene, (width, height)) if halves is None else False
        if self.error:
            imgui.set_cursor_screen_pos(imgui.ImVec2(self.image_min.x + 8, self.image_min.y + 8))
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.4, 1.0), self.error)
        return self._drag is not None or moving

    def _mouse(self, state: EditorState) -> None:
        io = imgui.get_io()
        hovered = imgui.is_item_hovered()
        if imgui.is_item_activated():
            over_gizmo = gizmo.is_over() or gizmo.is_using()
            if imgui.is_mouse_down(imgui.MouseButton_.left):
                self._drag = None if over_gizmo else "orbit"
            else:
                self._drag = "pan"
            self._drag_moved = 0.0
        if self._drag is not None and imgui.is_item_active():
            dx, dy = io.mouse_delta.x, io.mouse_delta.y
            self._drag_moved += abs(dx) + abs(dy)
            if dx or dy:
                if self._drag == "orbit":
                    state.view_camera = orbit(state.view_camera, -dx * ORBIT_RADIANS_PER_PIXEL,
                                              dy * ORBIT_RADIANS_PER_PIXEL)
                else:
                    h = max(1.0, imgui.get_item_rect_size().y)
                    state.view_camera = pan(state.view_camera, -dx / h, dy / h)
        if imgui.is_item_deactivated():
            if self._drag == "orbit" and self._drag_moved < 3.0:
                self._pick(state, io.mouse_pos)
            self._drag = None
        if hovered and io.mouse_wheel:
            state.zoom_view(io.mouse_wheel)

    def _project(self, scene: Scene, size: tuple[int, int], points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Screen positions (k x 2) of world points, and which are in front of the near plane."""
        vp = view_projection(scene.camera, size)
        clip = np.c_[points, np.ones(len(points))] @ vp.T
        visible = clip[:, 3] > scene.camera.near * 0.5
        w = np.where(visible, clip[:, 3], 1.0)
        ndc = clip[:, :2] / w[:, None]
        x = self.image_min.x + (ndc[:, 0] * 0.5 + 0.5) * size[0]
        y = self.image_min.y + (0.5 - ndc[:, 1] * 0.5) * size[1]
        return np.c_[x, y], visible

    def _marker_positions(self, state: EditorState, scene: Scene,
                          size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Every light's marker on the screen, and which are in front: projected again only when the lights, the
        view, the size, the picture's place or (for moving lights) the time change (100,000 lights: 15 ms)."""
        lights = scene.point_lights
        if not lights:
            return np.zeros((0, 2)), np.zeros(0, dtype=bool)
        key = (state.revision, scene.camera, size, (self.image_min.x, self.image_min.y),
               state.time if scene.has_motion else 0.0)
        if self._markers is None or self._markers[0] != key:
            self._markers = (key, self._project(scene, size, self.scene_lights.table(state).positions_at(state.time)))
        return self._markers[1]

    def _draw_overlays(self, state: EditorState, scene: Scene, size: tuple[int, int]) -> None:
        draw = imgui.get_window_draw_list()
        draw.push_clip_rect(self.image_min, imgui.ImVec2(self.image_min.x + size[0], self.image_min.y + size[1]), True)
        self.ring_labels = []
        self.ring_label_rects = []
        if state.show_radius and state.selected is not None:
            self._draw_radius(draw, state, scene, size)
        selected = [] if state.selected is None else [state.selected]  # always marked
        if state.show_markers:
            shown, (screen, visible) = range(len(scene.point_lights)), self._marker_positions(state, scene, size)
        else:  # the selected light's alone: 100,000 projected for one dot cost an edit's frame 15 ms
            shown = selected
            screen, visible = self._project(scene, size, np.asarray(
                [scene.point_lights[i].position_at(state.time) for i in selected], dtype=np.float64).reshape(-1, 3))
        for row, i in enumerate(shown):
            light = scene.point_lights[i]
            k = i if state.show_markers else row
            if not visible[k]:
                continue
            centre = imgui.ImVec2(float(screen[k, 0]), float(screen[k, 1]))
            peak = max(max(light.color), 1e-6)
            colour = imgui.get_color_u32(imgui.ImVec4(*(min(1.0, c / peak) for c in light.color), 1.0))
            if is_lit(light, i, state.solo):
                draw.add_circle_filled(centre, MARKER_RADIUS_PX, colour, 16)
            else:
                draw.add_circle(centre, MARKER_RADIUS_PX, colour, 16, 1.5)
            outline = 0xFFFFFFFF if state.selected == i else 0xFF000000
            draw.add_circle(centre, MARKER_RADIUS_PX + 1.5, outline, 16, 1.5 if state.selected == i else 1.0)
        draw.pop_clip_rect()

    def _draw_radius(self, draw: imgui.ImDrawList, state: EditorState, scene: Scene, size: tuple[int, int]) -> None:
        """Two rings on the ground around the selected light, each labelled with what it marks."""
        light = scene.point_lights[state.selected]
        centre = np.asarray(light.position_at(state.time))
        for radius, what, colour in (
                (light_radius(light, scene.material, STEP_8BIT), "1/255 reach", (1.0, 1.0, 1.0, 0.8)),
                (share_radius(light, scene.material, VISIBLE_SHARE), f"{VISIBLE_SHARE:.0%} of peak",
                 (1.0, 0.85, 0.3, 0.9))):
            label = self._draw_ring(draw, scene, size, centre, radius, imgui.get_color_u32(imgui.ImVec4(*colour)))
            if label is not None:
                text = f"{what} {radius:.3g}"
                width, height = imgui.calc_text_size(text).x, imgui.get_font_size()
                x, y = label[0] + 4, label[1] - height
                # Small rings put both labels at one spot: each goes below any label it would cover
                while any(x < px + pw and px < x + width and y < py + ph and py < y + height
                          for px, py, pw, ph in self.ring_label_rects):
                    y += height + 2
                draw.add_text(imgui.ImVec2(x, y), imgui.get_color_u32(imgui.ImVec4(*colour)), text)
                self.ring_labels.append(text)
                self.ring_label_rects.append((x, y, width, height))

    def _draw_ring(self, draw: imgui.ImDrawList, scene: Scene, size: tuple[int, int], centre: np.ndarray,
                   radius: float, colour: int) -> tuple[float, float] | None:
        """The sphere of `radius` cut by the ground; where to put its label (None if not drawn)."""
        ground_y = scene.ground.origin[1]
        height = centre[1] - ground_y
        if not math.isfinite(radius) or radius <= abs(height):
            return None
        reach = math.sqrt(radius * radius - height * height)  # the sphere's circle on the ground
        angles = np.linspace(0.0, 2 * math.pi, RADIUS_SEGMENTS + 1)
        ring = np.c_[centre[0] + reach * np.cos(angles), np.full_like(angles, ground_y),
                     centre[2] + reach * np.sin(angles)]
        screen, visible = self._project(scene, size, ring)
        # Beyond the far plane the ground is not drawn: neither is its ring (the tutorial's lights
        # reach 1/255 only at ~1270 units, a ring on the horizon).
        depth = (ring - np.asarray(scene.camera.position)) @ view_basis(scene.camera).forward
        visible &= depth <= scene.camera.far
        inside = visible & (screen[:, 0] >= self.image_min.x) & (screen[:, 0] <= self.image_min.x + size[0]) \
            & (screen[:, 1] >= self.image_min.y) & (screen[:, 1] <= self.image_min.y + size[1])
        for k in range(RADIUS_SEGMENTS):
            if visible[k] and visible[k + 1]:
                draw.add_line(imgui.ImVec2(*screen[k]), imgui.ImVec2(*screen[k + 1]), colour, 1.5)
        if not inside.any():
            return None
        rightmost = int(np.argmax(np.where(inside, screen[:, 0], -np.inf)))
        return float(screen[rightmost, 0]), float(screen[rightmost, 1])

    def _pick(self, state: EditorState, mouse: imgui.ImVec2) -> None:
        size = (int(imgui.get_item_rect_size().x), int(imgui.get_item_rect_size().y))
        screen, visible = self._marker_positions(state, state.view_scene(), size)
        if not len(screen):
            state.selected = None
            return
        distance = np.hypot(screen[:, 0] - mouse.x, screen[:, 1] - mouse.y)
        distance[~visible] = np.inf
        nearest = int(np.argmin(distance))
        state.selected = nearest if distance[nearest] <= PICK_RADIUS_PX else None  # a click on nothing deselects

    def _gizmo(self, state: EditorState, scene: Scene, size: tuple[int, int]) -> bool:
        if state.selected is None:
            return False
        light = state.scene.point_lights[state.selected]
        cam = scene.camera
        view = gizmo.Matrix16(look_at(cam).T.ravel().tolist())
        proj = gizmo.Matrix16(perspective(cam.fov_y, size[0] / size[1], cam.near, cam.far).T.ravel().tolist())
        shown = light.position_at(state.time)
        model = gizmo.Matrix16([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, shown[0], shown[1], shown[2], 1])
        gizmo.set_drawlist(imgui.get_window_draw_list())
        gizmo.set_rect(self.image_min.x, self.image_min.y, size[0], size[1])
        if gizmo.manipulate(view, proj, gizmo.OPERATION.translate, gizmo.MODE.world, model):
            moved = model.values[12:15]
            position = tuple(float(p + (m - s)) for p, m, s in zip(light.position, moved, shown, strict=True))
            state.set_light(state.selected, replace(light, position=position))
        return gizmo.is_using()



def _wake() -> None:
    from lighteditor.editor.glfw_library import wake

    wake()  # the idling loop draws the painter's picture at once

