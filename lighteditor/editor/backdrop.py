"""What is drawn behind ImGui each frame: the window colour by a clear, the viewport's picture by a blit.

Measured on llvmpipe (`lighteditor bench --editor`): every pixel ImGui draws is blended (read, mix,
write), so a window background across the whole window costs about as much as the rest of an empty
frame, and the viewport's picture drawn as an ImGui image over its window's background costs two such
layers. Here the docked windows draw no background (the frame is cleared to the window colour, which
costs next to nothing), and the picture is blitted into the window's framebuffer after the layout and
before ImGui draws, so that the markers, the gizmo and any popup still draw on top of it.
"""

from __future__ import annotations

import ctypes

import moderngl
from imgui_bundle import hello_imgui, imgui

from lighteditor.editor.glfw_library import glfw

GL_READ_FRAMEBUFFER = 0x8CA8
GL_DRAW_FRAMEBUFFER = 0x8CA9
GL_COLOR_BUFFER_BIT = 0x4000
GL_NEAREST, GL_LINEAR = 0x2600, 0x2601
GL_SCISSOR_TEST = 0x0C11

_BLIT = ctypes.CFUNCTYPE(None, *([ctypes.c_int] * 8), ctypes.c_uint, ctypes.c_uint)
_BIND = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)
_DISABLE = ctypes.CFUNCTYPE(None, ctypes.c_uint)


class Backdrop:
    """The picture to blit this frame, placed during the layout and drawn once before ImGui renders."""

    def __init__(self) -> None:
        self._picture: tuple[moderngl.Framebuffer, tuple[float, float, float, float]] | None = None
        self._gl: tuple | None = None
        self.blits = 0  # pictures blitted so far (tests)

    def show(self, framebuffer: moderngl.Framebuffer, position: imgui.ImVec2, size: tuple[float, float]) -> None:
        """Put `framebuffer`'s picture at `position` (screen coordinates) with `size` this frame, and keep
        the place in the layout as an ImGui image would."""
        self._picture = (framebuffer, (position.x, position.y, size[0], size[1]))
        imgui.dummy(size)

    def draw(self) -> None:
        """Blit the picture placed this frame (if any) into the window's framebuffer, then forget it."""
        picture, self._picture = self._picture, None
        if picture is None:
            return
        framebuffer, (x, y, width, height) = picture
        io = imgui.get_io()
        scale = io.display_framebuffer_scale
        screen_height = round(io.display_size.y * scale.y)
        x0, x1 = round(x * scale.x), round((x + width) * scale.x)
        y0, y1 = screen_height - round((y + height) * scale.y), screen_height - round(y * scale.y)
        blit, bind, disable = self._functions()
        source_width, source_height = framebuffer.size
        same_size = (x1 - x0, y1 - y0) == (source_width, source_height)
        disable(GL_SCISSOR_TEST)  # the blit obeys the scissor; ImGui sets its own per draw
        bind(GL_READ_FRAMEBUFFER, framebuffer.glo)
        bind(GL_DRAW_FRAMEBUFFER, 0)
        blit(0, 0, source_width, source_height, x0, y0, x1, y1, GL_COLOR_BUFFER_BIT,
             GL_NEAREST if same_size else GL_LINEAR)
        bind(GL_READ_FRAMEBUFFER, 0)
        self.blits += 1

    def _functions(self) -> tuple:
        # moderngl's copy_framebuffer blits whole framebuffers corner to corner: the picture needs a rectangle.
        if self._gl is None:
            self._gl = (_BLIT(_address("glBlitFramebuffer")), _BIND(_address("glBindFramebuffer")),
                        _DISABLE(_address("glDisable")))
        return self._gl


def _address(name: str) -> int:
    address = glfw.get_proc_address(name)
    if not address:
        raise RuntimeError(f"the window's OpenGL context has no {name}")
    return address


def clear_to_window_colour(params: hello_imgui.RunnerParams) -> None:
    """Clear each frame to the style's window background, opaque (call once the style is set up)."""
    colour = imgui.get_style().color_(imgui.Col_.window_bg)
    params.imgui_window_params.background_color = imgui.ImVec4(colour.x, colour.y, colour.z, 1.0)


def background_only_when_floating(title: str) -> None:
    """Call inside the dockable window `title`: docked, it lies on the cleared frame and needs no
    background of its own; floating (dragged out of the dock), it does. Takes effect from the next frame."""
    window = hello_imgui.get_runner_params().docking_params.dockable_window_of_name(title)
    if window is None:
        return
    flags = window.imgui_window_flags
    if imgui.is_window_docked():
        window.imgui_window_flags = flags | imgui.WindowFlags_.no_background
    else:
        window.imgui_window_flags = flags & ~imgui.WindowFlags_.no_background


def configure(params: hello_imgui.RunnerParams) -> None:
    """Runner settings that keep llvmpipe's work near an empty window's (see the module docstring)."""
    # hello_imgui asks for an 8x multisampled window by default: every pixel is then shaded and resolved several
    # times over (ImGui's text and lines are anti-aliased by their own textures anyway), and a multisampled window
    # cannot take the picture by a blit.
    params.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
    # Its default pass-through central node fills the whole dock space with the window colour behind the docked
    # windows: one more full-window blended layer, hidden by them.
    params.docking_params.main_dock_space_node_flags = imgui.DockNodeFlags_.none
