"""`vertex`: the tutorial's lighting per vertex (Gouraud) on the ground cut into cells x cells quads.

The same functions of lighting.fs run in the vertex shader; the fragment shader multiplies the
interpolated light by the texture. Cheap, and wrong wherever the light varies faster than the mesh:
a light close above a coarse ground loses its highlight (tests/test_stability.py measures it).
With `max_error=E` the mesh is lighteditor.adaptive_mesh's quadtree, refined until every drawn triangle's
check (its docstring says exactly what it guarantees) is within E steps of the CPU's lighting (or a cap is
reached: see `last_mesh.met`), rebuilt when the lights, the camera, the material or the time change.
max_error and cells are alternatives (the registry refuses both together, and max_error=0); a normalised
RenderOptions holds max_error = 0 for "not given".
"""

from __future__ import annotations

import hashlib
from dataclasses import replace

import moderngl
import numpy as np

from lighteditor.adaptive_mesh import AdaptiveMesh, build_mesh
from lighteditor.gpu.forward import ForwardMethod
from lighteditor.gpu.frame import FrameInputs
from lighteditor.gpu.method import MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.resources import GpuResources, vertex_format
from lighteditor.gpu.uniforms import GROUND_TEXTURE_UNIT, set_scene_uniforms
from lighteditor.light_table import LightTable
from lighteditor.scene import Scene


class VertexMethod(ForwardMethod):
    vertex_shader = "vertex_lighting.vs"
    fragment_shader = "vertex_lighting.fs"

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        self.last_mesh: AdaptiveMesh | None = None  # the adaptive mesh of the last frame, for tests and auto
        self._mesh_key: str | None = None
        self._buffers: tuple[moderngl.Buffer, moderngl.Buffer] | None = None
        self._vertex_arrays: dict[int, tuple[moderngl.Program, moderngl.VertexArray]] = {}

    def cells(self, options: RenderOptions) -> int:
        return options.cells

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        if options.max_error <= 0.0:
            super().draw(scene, frame, target, options)
            return
        storage = self.storage(options, len(frame.lights))
        program = self.program(storage, len(frame.lights))
        storage.upload(program, frame.lights, frame.light_positions)
        vao = self._adaptive_vertex_array(program, scene, frame, options.max_error)
        set_scene_uniforms(program, scene, frame)
        self.gpu.ground_texture(scene.ground).use(GROUND_TEXTURE_UNIT)
        target.use()
        vao.render(moderngl.TRIANGLES)

    def mesh(self, scene: Scene, frame: FrameInputs, max_error: float) -> AdaptiveMesh:
        """The adaptive mesh for this frame's lights and camera, rebuilt only when they change."""
        key = mesh_key(scene, frame, max_error)
        if key != self._mesh_key or self.last_mesh is None:
            self.last_mesh = build_mesh(scene, frozen_lights(frame), 0.0, max_error)
            self._mesh_key = key
            self._release_buffers()
        return self.last_mesh

    def _adaptive_vertex_array(self, program: moderngl.Program, scene: Scene, frame: FrameInputs,
                               max_error: float) -> moderngl.VertexArray:
        mesh = self.mesh(scene, frame, max_error)
        ctx = self.gpu.ctx
        if self._buffers is None:
            self._buffers = (ctx.buffer(mesh.vertices.tobytes()), ctx.buffer(mesh.indices.tobytes()))
        cached = self._vertex_arrays.get(program.glo)
        if cached is not None and cached[0] is program:
            return cached[1]
        vbo, ibo = self._buffers
        vao = ctx.vertex_array(program, [(vbo, *vertex_format(program))], index_buffer=ibo, index_element_size=4)
        self._vertex_arrays[program.glo] = (program, vao)
        return vao

    def _release_buffers(self) -> None:
        for _, vao in self._vertex_arrays.values():
            vao.release()
        self._vertex_arrays.clear()
        if self._buffers is not None:
            for buffer in self._buffers:
                buffer.release()
            self._buffers = None

    def release(self) -> None:
        self._release_buffers()
        super().release()


def frozen_lights(frame: FrameInputs) -> LightTable:
    """The frame's lights at rest where they are now, in world coordinates (the CPU lighting's input)."""
    lights = frame.lights
    return replace(lights, position=frame.light_positions + frame.origin,
                   motion_amplitude=np.zeros(len(lights)))


def mesh_key(scene: Scene, frame: FrameInputs, setting: object) -> str:
    """What a mesh and its check depend on: the lights where they are (so the time), the eye (highlights), the
    material, sun, ground; and the setting (max_error, or auto's uniform mesh and budget)."""
    digest = hashlib.blake2b(digest_size=16)
    lights = frame.lights
    for column in (frame.light_positions + frame.origin, lights.color, lights.ambient_intensity,
                   lights.diffuse_intensity, lights.constant, lights.linear, lights.exp):
        digest.update(np.ascontiguousarray(column).tobytes())
    digest.update(repr((scene.camera.position, scene.material, scene.sun, scene.ground.origin,
                        scene.ground.size, setting)).encode())
    return digest.hexdigest()
