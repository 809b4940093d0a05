"""The editor's one import of GLFW: `from lighteditor.editor.glfw_library import glfw`.

imgui_bundle ships its own GLFW library, and importing the imgui_bundle package points the glfw package (pyGLFW)
at it. Importing glfw before imgui_bundle loads a second GLFW library beside it, whose functions know nothing of
hello_imgui's window (a drop callback that never fires, a clipboard of another library). Every editor module that
calls GLFW imports it from here, so the order holds whichever module is imported first; tests/test_imports.py
refuses `import glfw` anywhere else in lighteditor.
"""

# isort: off
import imgui_bundle  # noqa: F401  (must come first: it points the glfw package at imgui_bundle's GLFW library)
import glfw
# isort: on

__all__ = ["glfw", "wake", "window_open"]

_open = False  # hello_imgui's window is up (between the editor's post_init and before_exit)


def window_open(is_open: bool) -> None:
    global _open
    _open = is_open


def wake() -> None:
    """Wake the editor's idling loop from a worker thread (a result is ready); nothing once the window is gone
    (GLFW would print an error for an event posted after it ended)."""
    if _open:
        glfw.post_empty_event()
