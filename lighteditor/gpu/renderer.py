"""The renderer: a scene into any framebuffer of any size, by any method, on any moderngl context."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import moderngl
import numpy as np

from lighteditor.gpu.context import subpixel_bits
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.method import Method
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.programs import ShaderError, compile_program
from lighteditor.gpu.registry import method_spec
from lighteditor.gpu.resources import CLEAR_COLOR, GpuResources
from lighteditor.maths.culling import fit_centre_margin
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.util.errors import RenderError


class Renderer:
    """Owns the GL objects of one context; methods are made on first use and kept."""

    def __init__(self, ctx: moderngl.Context, shader_dir: Path | None = None) -> None:
        self.ctx = ctx
        self.gpu = GpuResources(ctx, shader_dir)
        self._methods: dict[str, Method] = {}
        self._targets: dict[tuple[tuple[int, int], bool], moderngl.Framebuffer] = {}
        self._scene_lights: tuple[Scene, LightTable] | None = None  # the last scene drawn and its lit lights
        self._margin_fitted = False

    def method(self, name: str) -> Any:
        """The registered method `name`, made on first use and kept (Any: tests read a method's own fields)."""
        if name not in self._methods:
            self._methods[name] = method_spec(name).load()(self.gpu, self.method)
        return self._methods[name]

    def draw(self, scene: Scene, target: moderngl.Framebuffer, time: float = 0.0,
             options: RenderOptions | None = None, lights: LightTable | None = None) -> None:
        """Clear `target` and draw the scene into all of it; `lights` defaults to the enabled ones."""
        options = options or RenderOptions()
        if not self._margin_fitted:  # at the first draw, the context current (moderngl keeps ctx.info's first answer)
            fit_centre_margin(subpixel_bits(self.ctx))  # the bins' boxes around the pixels' centres hold on this GL
            self._margin_fitted = True
        size = target.size
        frame = frame_inputs(scene, lights if lights is not None else self._lights_of(scene), size, time,
                             options.camera_relative)
        target.use()
        target.viewport = (0, 0, *size)
        # The tutorial's state: no depth test, back faces culled. Set every frame, since a window's
        # other users (ImGui) change GL state behind moderngl's back.
        self.ctx.enable_only(moderngl.CULL_FACE)
        self.ctx.cull_face = "back"
        self.ctx.front_face = "ccw"
        target.clear(*CLEAR_COLOR)
        self.method(options.method).draw(scene, frame, target, options)

    def _lights_of(self, scene: Scene) -> LightTable:
        """The scene's lit lights, made once for a scene drawn frame after frame (a clip): the scene is frozen, and
        the same table lets auto know its choice's key again without hashing the lights."""
        if self._scene_lights is None or self._scene_lights[0] is not scene:
            self._scene_lights = (scene, LightTable.from_scene(scene))
        return self._scene_lights[1]

    def reload_shaders(self) -> int:
        """Recompile every program in use from the shader files on disk; returns how many.

        Raises ShaderError (file, line, driver message) and changes nothing if any fails: the last
        good programs keep drawing.
        """
        fresh = self.gpu.shaders.fresh()
        compiled: dict = {}
        try:
            for key in self.gpu.program_keys():
                compiled[key] = compile_program(self.ctx, *key, library=fresh)
        except ShaderError:
            for program in compiled.values():
                program.release()
            raise
        for method in self._methods.values():
            method.release()  # they cache per-program state (uniform locations)
        self._methods.clear()
        self.gpu.replace_programs(compiled, fresh)
        return len(compiled)

    def offscreen_target(self, size: tuple[int, int], linear: bool) -> moderngl.Framebuffer:
        key = (tuple(size), linear)
        target = self._targets.get(key)
        if target is None:
            limit = int(self.ctx.info["GL_MAX_RENDERBUFFER_SIZE"]) or max(size)  # 0: not reported
            if min(size) < 1 or max(size) > limit:
                raise RenderError(f"cannot render {size[0]}x{size[1]} pixels: this GL takes 1 to {limit} a side")
            color = self.ctx.renderbuffer(size, 4, dtype="f4" if linear else "f1")
            target = self.ctx.framebuffer(color_attachments=[color])
            self._targets[key] = target
        return target

    def render(self, scene: Scene, size: tuple[int, int], time: float = 0.0,
               options: RenderOptions | None = None, linear: bool = False,
               lights: LightTable | None = None) -> np.ndarray:
        """H x W x 3, top row first: uint8 as an 8-bit target stores it, or float32 unclamped."""
        target = self.offscreen_target(size, linear)
        self.draw(scene, target, time, options, lights)
        raw = target.read(components=3, dtype="f4" if linear else "f1")
        pixels = np.frombuffer(raw, dtype=np.float32 if linear else np.uint8)
        return pixels.reshape(size[1], size[0], 3)[::-1].copy()

    def release(self) -> None:
        # moderngl re-binds the last framebuffer after a read: never leave it one we delete.
        self.ctx.detect_framebuffer(0).use()
        for method in self._methods.values():
            method.release()
        for target in self._targets.values():
            for attachment in target.color_attachments:
                attachment.release()
            target.release()
        self._methods.clear()
        self._targets.clear()
        self.gpu.release()

