"""`forward`: the tutorial's per-pixel shading, every lit point light at every ground pixel."""

from __future__ import annotations

import moderngl

from lighteditor.gpu.frame import FrameInputs
from lighteditor.gpu.light_storage import STORAGES, LightStorage, block_holds
from lighteditor.gpu.method import Method, MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.programs import Defines
from lighteditor.gpu.resources import GpuResources
from lighteditor.gpu.uniforms import COMMON_DEFINES, GROUND_TEXTURE_UNIT, set_scene_uniforms
from lighteditor.scene.model import Scene
from lighteditor.util.errors import RenderError


class TooManyLightsError(RenderError):
    """The chosen light storage cannot hold the scene's lights on this GL."""


def draw_ground(gpu: GpuResources, program: moderngl.Program, scene: Scene, frame: FrameInputs,
                target: moderngl.Framebuffer, cells: int = 1) -> None:
    """The tutorial's draw call: scene uniforms, the ground texture, the ground's triangles."""
    set_scene_uniforms(program, scene, frame)
    gpu.ground_texture(scene.ground).use(GROUND_TEXTURE_UNIT)
    vao = gpu.ground_vertex_array(program, scene.ground.size, cells)
    target.use()
    vao.render(moderngl.TRIANGLES)


class ForwardMethod(Method):
    vertex_shader = "lighting.vs"
    fragment_shader = "lighting.fs"

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        self._storages: dict[str, LightStorage] = {}

    def storage(self, options: RenderOptions, count: int) -> LightStorage:
        """The options' storage; `auto` takes the uniform block while the lights fit in it."""
        name = options.upload
        if name == "auto":
            block = self.storage_named("block")
            name = "block" if block_holds(block, count) else "texture"
        storage = self.storage_named(name)
        limit = storage.max_lights()
        if limit is not None and count > limit:
            raise TooManyLightsError(
                f"{count} point lights do not fit in upload={name}, which holds {limit} on this GL; "
                "use upload=texture (or auto) or the culled method")
        return storage

    def storage_named(self, name: str) -> LightStorage:
        """One of light_storage.STORAGES by name, made on first use and kept (the bench times each)."""
        if name not in self._storages:
            self._storages[name] = STORAGES[name](self.gpu.ctx)
        return self._storages[name]

    def program(self, storage: LightStorage, count: int) -> moderngl.Program:
        defines: Defines = COMMON_DEFINES + storage.defines(count)
        return self.gpu.program(self.vertex_shader, self.fragment_shader, defines)

    def cells(self, options: RenderOptions) -> int:
        """The ground's tessellation: the tutorial's one quad; per-pixel lighting does not need more."""
        return 1

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        storage = self.storage(options, len(frame.lights))
        program = self.program(storage, len(frame.lights))
        storage.upload(program, frame.lights, frame.light_positions)
        draw_ground(self.gpu, program, scene, frame, target, self.cells(options))

    def release(self) -> None:
        for storage in self._storages.values():
            storage.release()
        self._storages.clear()
