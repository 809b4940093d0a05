"""OpenGL contexts: a standalone EGL one for headless work, or the window's own (the editor)."""

from __future__ import annotations

import ctypes
import sys
import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import moderngl

from lighteditor.util.errors import RenderError

REQUIRED_GL = 330

HOW_TO_GET_GL = (
    "lighteditor needs OpenGL 3.3 core. With no display it renders through EGL: on Debian or Ubuntu "
    "install Mesa's EGL and software rasteriser with 'apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri'"
    if sys.platform.startswith("linux")
    else "lighteditor needs OpenGL 3.3 core: update the graphics driver"
)


class GLUnavailableError(RenderError):
    """No OpenGL 3.3 context could be made; the message says how to get one."""


_headless: moderngl.Context | None = None


def headless_context() -> moderngl.Context:
    """The process's one standalone context (EGL on Linux, so no display is needed)."""
    global _headless
    if _headless is None:
        backend = {"backend": "egl"} if sys.platform.startswith("linux") else {}
        try:
            _headless = moderngl.create_context(standalone=True, require=REQUIRED_GL, **backend)
        except Exception as error:  # glcontext raises plain Exceptions with the loader's text
            raise GLUnavailableError(f"cannot create an OpenGL context ({error}). {HOW_TO_GET_GL}") from error
        unbind_egl()  # current only inside headless_current()
    return _headless


@contextmanager
def headless_current() -> Iterator[moderngl.Context]:
    """The headless context, current for the block and no longer current after it.

    A thread with an EGL context current cannot make a GLX one current (libglvnd refuses with
    BadAccess), so headless work unbinds when it is done: a window can open in the same process.
    """
    global _depth
    ctx = headless_context()
    ctx.__enter__()
    _depth += 1
    try:
        yield ctx
    finally:
        _depth -= 1
        if _depth == 0:  # nested blocks keep it current for the outer one
            unbind_egl()


_depth = 0


def unbind_egl() -> None:
    """Make no EGL context current on this thread (a no-op where there is no EGL)."""
    egl = _libegl()
    if egl is None:
        return
    display = egl.eglGetCurrentDisplay()
    if display:
        egl.eglMakeCurrent(display, None, None, None)


_egl: ctypes.CDLL | bool | None = False


def _libegl() -> ctypes.CDLL | None:
    global _egl
    if _egl is False:
        try:
            _egl = ctypes.CDLL("libEGL.so.1")
            _egl.eglGetCurrentDisplay.restype = ctypes.c_void_p
            _egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
            _egl.eglMakeCurrent.restype = ctypes.c_uint
        except OSError:
            _egl = None
    return _egl  # type: ignore[return-value]


_INFO: weakref.WeakKeyDictionary[moderngl.Context, dict[str, Any]] = weakref.WeakKeyDictionary()


def gl_info(ctx: moderngl.Context) -> dict[str, Any]:
    """ctx.info, asked once a context (it queries every limit of the GL, about 0.5 ms: a fresh renderer's auto asks
    for the GL's name on its first frame)."""
    info = _INFO.get(ctx)
    if info is None:
        info = _INFO[ctx] = ctx.info
    return info


def renderer_name(ctx: moderngl.Context) -> str:
    """The GL renderer and version, as auto's calibration is keyed."""
    info = gl_info(ctx)
    return f"{info['GL_RENDERER']} ({info['GL_VERSION']})"


def subpixel_bits(ctx: moderngl.Context) -> int:
    """GL_SUBPIXEL_BITS: the rasterizer snaps vertices to 1 / 2^bits of a pixel (GL's least, 4, where unknown)."""
    return int(gl_info(ctx).get("GL_SUBPIXEL_BITS", 4))
