"""One shape for every docked window: an object with a title, a dock space and draw(state).

The app lists its panels once; the layout iterates that list, and nothing picks a window by its
position. Panels that need GL get it in start(), once the window's context exists.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import moderngl

    from lighteditor.editor.state import EditorState
    from lighteditor.gpu.renderer import Renderer

MAIN_SPACE = "MainDockSpace"  # hello_imgui's own name for the full-window dock space
SIDE_SPACE = "PanelSpace"
LOWER_SIDE_SPACE = "LowerPanelSpace"


class Panel:
    title: str = ""
    dock_space: str = MAIN_SPACE
    window_flags: int = 0

    def start(self, ctx: moderngl.Context, renderer: Renderer) -> None:
        """GL is up: make what the panel draws with (called once, on the UI thread)."""

    def release(self) -> None:
        """The window closes: free GL objects."""

    def draw(self, state: EditorState) -> None:
        raise NotImplementedError
