"""Pictures drawn off the UI thread: a worker thread with a standalone GL context and a renderer of its own.

At 10,000 lights a full-size picture takes seconds on a CPU rasteriser (llvmpipe): drawn on the UI thread, an
undo froze the editor that long. A Painter draws such pictures in the editor's background worker
(lighteditor.util.background: latest wins, a failure is logged and said once) on a context that only that
worker ever touches, so the rule "no GL object crosses threads" holds: the UI thread hands over plain data
(a scene no one changes afterwards, a light table, numbers) and gets back pixels to upload.

Two things keep the UI thread running meanwhile. The worker's context is its own (a second llvmpipe context
has its own rasteriser threads: the window's frames do not queue behind the worker's picture). And the worker
waits for the GPU through ctypes, which lets go of Python's lock: moderngl's own finish and read hold it for
the whole draw (measured: a 3.5 s gap in every other thread), ctypes' glFinish does not.
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

import numpy as np

from lighteditor.gpu.context import REQUIRED_GL, unbind_egl
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.renderer import Renderer
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.util.background import Latest
from lighteditor.util.errors import RenderError

T = TypeVar("T")


class WorkerGL:
    """A standalone context and a renderer for it, made on first use inside a job and current only during a
    job (the worker's thread may end between jobs: a context left current there could not be made current on
    the next one). Only the painter's jobs touch it, one at a time."""

    def __init__(self, shader_dir: Path | None = None) -> None:
        self.shader_dir = shader_dir  # the UI renderer's: both draw with the same shader files
        self._ctx: Any = None
        self.renderer: Renderer | None = None
        self.generation = 0  # the shader generation the renderer's programs are of
        self._finish: Callable[[], None] | None = None
        self.unavailable: str | None = None  # why no context can be made here (the UI thread draws then)

    def enter(self, generation: int) -> Renderer:
        import moderngl

        if self._ctx is None:
            # Its rasteriser threads run at the UI's priority: niced (tried), on a loaded machine they starved
            # (a 4-light picture not done after 600 frames of a GUI test); the UI thread's frames do not wait
            # for them anyway (a context of its own, and glFinish without Python's lock).
            try:
                self._ctx = moderngl.create_context(standalone=True, require=REQUIRED_GL, backend="egl")
            except Exception as error:  # glcontext raises plain Exceptions with the loader's text
                self.unavailable = f"no context for drawing off the UI thread: {error}"
                raise RenderError(self.unavailable) from error
            unbind_egl()  # current on this thread only inside a job (below)
        self._ctx.__enter__()
        if self.renderer is None:
            self.renderer = Renderer(self._ctx, self.shader_dir)
            self.generation = generation
        assert self.renderer is not None
        if generation != self.generation:  # the UI's renderer reloaded the shader files: this one follows
            self.generation = generation
            self.renderer.reload_shaders()
        return self.renderer

    @staticmethod
    def leave() -> None:
        unbind_egl()

    def finish(self) -> None:
        """Wait for the GPU without holding Python's lock (see the module docstring)."""
        if self._finish is None:
            self._finish = _released_finish() or self._ctx.finish
        self._finish()


def _released_finish() -> Callable[[], None] | None:
    for name in ("libOpenGL.so.0", "libGL.so.1"):
        try:
            return ctypes.CDLL(name).glFinish  # CDLL calls release the GIL; glvnd sends it to the current context
        except (OSError, AttributeError):
            continue
    return None


def render_pixels(gl: WorkerGL, scene: Scene, size: tuple[int, int], time_: float, options: RenderOptions,
                  lights: LightTable | None, as_gl: bool = False) -> np.ndarray:
    """H x W x 3 uint8, top row first, as Renderer.render gives, waiting for the GPU without the GIL; as_gl:
    H x W x 4, bottom row first, as a texture takes it."""
    assert gl.renderer is not None
    target = gl.renderer.offscreen_target(size, False)
    gl.renderer.draw(scene, target, time_, options, lights)
    gl.finish()
    components = 4 if as_gl else 3
    pixels = np.frombuffer(target.read(components=components), dtype=np.uint8)
    pixels = pixels.reshape(size[1], size[0], components)
    return pixels if as_gl else pixels[::-1].copy()


def _in_worker_gl(gl: WorkerGL, generation: int, job: Callable[..., T], args: tuple) -> T:
    gl.enter(generation)
    try:
        return job(gl, *args)
    finally:
        gl.leave()


class Painter(Generic[T]):
    """Jobs that draw with the worker's renderer: job(gl, *args) runs off the UI thread, latest wins."""

    def __init__(self, name: str, wake: Callable[[], None] | None = None, shader_dir: Path | None = None) -> None:
        self._gl = WorkerGL(shader_dir)  # only this painter's jobs touch it, one at a time (one worker)
        self._worker: Latest[T] = Latest(name, wake=wake)

    @property
    def available(self) -> bool:
        """False once the worker could not make a context: the caller draws on the UI thread instead."""
        return self._gl.unavailable is None

    @property
    def busy(self) -> bool:
        return self._worker.busy

    @property
    def error(self) -> str | None:
        return self._worker.error

    def submit(self, generation: int, job: Callable[..., T], *args: object) -> None:
        self._worker.submit(_in_worker_gl, self._gl, generation, job, args)

    def poll(self) -> T | None:
        return self._worker.poll()

    def drop(self) -> None:
        self._worker.drop()

    def join(self, timeout: float | None = None) -> None:
        self._worker.join(timeout)


@dataclass(frozen=True)
class Painted:
    """A viewport picture drawn by the worker: what it shows (key), its pixels (None: it failed, see error)."""

    key: Any
    pixels: np.ndarray | None  # H x W x 4, bottom row first (as a texture takes it)
    ms: float
    error: str | None = None


def paint_picture(gl: WorkerGL, key: Any, scene: Scene, size: tuple[int, int], time_: float,
                  options: RenderOptions, lights: LightTable) -> Painted:
    """The viewport's picture, as Viewport.render_if_needed would draw it on the UI thread."""
    started = time.perf_counter()
    try:
        pixels = render_pixels(gl, scene, size, time_, options, lights, as_gl=True)
    except RenderError as error:
        return Painted(key, None, 0.0, str(error))
    return Painted(key, pixels, 1000.0 * (time.perf_counter() - started))
