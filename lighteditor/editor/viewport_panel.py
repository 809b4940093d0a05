"""The Viewport window: its toolbar above the picture (viewport.py draws the picture and handles the mouse)."""

from __future__ import annotations

import moderngl
from imgui_bundle import imgui

from lighteditor.editor.inspect_views import InspectViews
from lighteditor.editor.panel import MAIN_SPACE, Panel
from lighteditor.editor.state import EditorState
from lighteditor.editor.toolbar import ViewportToolbar
from lighteditor.editor.viewport import Viewport
from lighteditor.gpu.renderer import Renderer


class ViewportPanel(Panel):
    title = "Viewport"
    dock_space = MAIN_SPACE
    window_flags = imgui.WindowFlags_.no_scrollbar | imgui.WindowFlags_.no_scroll_with_mouse

    def __init__(self, render_size: tuple[int, int] | None = None) -> None:
        self.toolbar = ViewportToolbar()
        self.viewport: Viewport | None = None
        self.render_size = render_size
        self.busy = False  # the mouse or the gizmo is dragging something in the picture
        self.inspect = InspectViews()  # the View menu's inspect views and compare

    def start(self, ctx: moderngl.Context, renderer: Renderer) -> None:
        self.viewport = Viewport(ctx, renderer)
        self.viewport.fixed_size = self.render_size
        self.inspect.start(ctx, renderer)
        self.viewport.inspect = self.inspect

    def release(self) -> None:
        self.inspect.close()
        if self.viewport is not None and self.viewport.painter is not None:
            self.viewport.painter.drop()  # the window closes: nothing more is wanted of it

    def draw(self, state: EditorState) -> None:
        self.toolbar.draw(state)
        if self.viewport is not None:
            self.busy = self.viewport.draw(state, imgui.is_any_item_active())

    @property
    def aspect(self) -> float:
        width, height = self.viewport.image_size if self.viewport is not None else (16, 9)
        return width / max(height, 1)
