"""`vertex`: the tutorial's lighting per vertex (Gouraud) on the ground cut into cells x cells quads.

The same functions of lighting.fs run in the vertex shader; the fragment shader multiplies the
interpolated light by the texture. Cheap, and wrong wherever the light varies faster than the mesh:
a light close above a coarse ground loses its highlight (tests/test_stability.py measures it).
With `max_error=E` the mesh is lighteditor.maths.adaptive_mesh's quadtree, refined until every drawn triangle's
check (its docstring says exactly what it guarantees) is within E steps of the CPU's lighting (or a cap is
reached: see `last_mesh.met`). When the lights, the camera, the material or the time change it is checked again
on the GPU (lighteditor.gpu.mesh_check, which also lights its vertices) and rebuilt only where that fails.
max_error and cells are alternatives (the registry refuses both together, and max_error=0); a normalised
RenderOptions holds max_error = 0 for "not given".
"""

from __future__ import annotations

import moderngl

from lighteditor.gpu.forward import ForwardMethod
from lighteditor.gpu.frame import FrameInputs, frozen_lights
from lighteditor.gpu.mesh_check import ROW as LATTICE_ROW
from lighteditor.gpu.mesh_check import MeshLighting
from lighteditor.gpu.method import MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.resources import CLEAR_COLOR, GpuResources, vertex_format
from lighteditor.gpu.uniforms import COMMON_DEFINES, GROUND_TEXTURE_UNIT, set_scene_uniforms, set_value
from lighteditor.maths.adaptive_mesh import AdaptiveMesh, build_mesh
from lighteditor.scene.light_table import digest
from lighteditor.scene.model import Scene


class VertexMethod(ForwardMethod):
    vertex_shader = "vertex_lighting.vs"
    fragment_shader = "vertex_lighting.fs"

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        self.last_mesh: AdaptiveMesh | None = None  # the adaptive mesh of the last frame, for tests and auto
        self._mesh_key: str | None = None
        self._buffers: tuple[moderngl.Buffer, moderngl.Buffer] | None = None
        self._vertex_arrays: dict[int, tuple[moderngl.Program, moderngl.VertexArray]] = {}
        self._built_for: str | None = None  # what a kept mesh must share with the frame (_built_for)
        self.lighting = MeshLighting(gpu)  # the mesh's light on the GPU, and its re-check
        self._unlit = False  # an adopted mesh whose lattice the GPU has not lit yet
        self.built = 0  # meshes built, and frames drawn with a kept mesh that passed its re-check (tests, bench)
        self.kept = 0

    def cells(self, options: RenderOptions) -> int:
        return options.cells

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        if options.max_error <= 0.0:
            super().draw(scene, frame, target, options)
            return
        key = mesh_key(scene, frame, options.max_error)
        if key == self._mesh_key and self.last_mesh is not None:
            if self._unlit:  # adopted: its lattice has not been lit yet
                self.lighting.light(self.last_mesh, scene, frame)
                self._unlit = False
            self._draw_mesh(scene, frame, target)
            return
        # The lights, the eye or the time changed: the kept mesh is checked again (mesh_check), rebuilt if not;
        # either lights the lattice
        self._unlit = False
        mesh = self.last_mesh
        if mesh is not None and mesh.met and self._built_for == _built_for(scene, frame, options) \
                and self._drawn_if_held(mesh, scene, frame, target, options.max_error):
            self._mesh_key = key
            self.kept += 1
            return
        self._build(scene, frame, options, key)
        assert self.last_mesh is not None
        self.lighting.light(self.last_mesh, scene, frame)
        self._draw_mesh(scene, frame, target)

    def _drawn_if_held(self, mesh: AdaptiveMesh, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
                       max_error: float) -> bool:
        """The re-check, with the frame drawn while the GPU bounds the mesh's triangles: whether the mesh still
        holds (the frame is then drawn in `target`; else `target` is as the renderer cleared it)."""
        if not self.lighting.holds_features(mesh, scene, frame):  # before the GPU's threads start: see there
            return False
        self.lighting.light(mesh, scene, frame)
        self.lighting.queue_bounds()
        self._draw_mesh(scene, frame, target)
        if self.lighting.worst_steps() <= max_error:  # waits for the GPU
            return True
        target.clear(*CLEAR_COLOR)  # the frame drawn while the check ran is not one to show
        return False

    def adopt(self, mesh: AdaptiveMesh, key: str, scene: Scene, frame: FrameInputs, options: RenderOptions) -> None:
        """A mesh built elsewhere for the frame of mesh_key `key` (auto's choice built it): drawn as if built here,
        and kept and re-checked as such; refused (nothing kept) where this frame is not the one it was built for."""
        if key != mesh_key(scene, frame, options.max_error):
            return
        self._keep(mesh, scene, frame, options, key)
        self._unlit = True

    def _build(self, scene: Scene, frame: FrameInputs, options: RenderOptions, key: str) -> None:
        self._keep(build_mesh(scene, frozen_lights(frame), 0.0, options.max_error), scene, frame, options, key)
        self.built += 1

    def _keep(self, mesh: AdaptiveMesh, scene: Scene, frame: FrameInputs, options: RenderOptions, key: str) -> None:
        self.last_mesh = mesh
        self._mesh_key, self._built_for = key, _built_for(scene, frame, options)
        self._release_buffers()

    def _draw_mesh(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer) -> None:
        program = self.gpu.program("vertex_lattice.vs", self.fragment_shader, COMMON_DEFINES)
        self.lighting.bind(program)
        set_value(program, "gLatticeRow", LATTICE_ROW)
        vao = self._adaptive_vertex_array(program)
        set_scene_uniforms(program, scene, frame)
        self.gpu.ground_texture(scene.ground).use(GROUND_TEXTURE_UNIT)
        target.use()
        target.viewport = (0, 0, *frame.size)
        vao.render(moderngl.TRIANGLES)

    def _adaptive_vertex_array(self, program: moderngl.Program) -> moderngl.VertexArray:
        mesh = self.last_mesh
        assert mesh is not None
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
        self.lighting.release()
        super().release()


def _built_for(scene: Scene, frame: FrameInputs, options: RenderOptions) -> str:
    """What a kept mesh must share with the frame: the ground's size (its vertices), E, and the lights but for
    where they are. A re-check covers motion and the eye; a mesh built for brighter or more lights would pass it
    for fewer or dimmer ones and stay finer (dearer) than they need, so a change of those builds it afresh."""
    return digest(frame.lights.shading(), (len(frame.lights), scene.ground.size, options.max_error))


def mesh_key(scene: Scene, frame: FrameInputs, setting: object) -> str:
    """What a mesh and its check depend on: the lights where they are (so the time), the eye (highlights), the
    material, sun, ground; and the setting (max_error, or auto's uniform mesh and budget)."""
    return digest((frame.light_positions + frame.origin, *frame.lights.shading()),
                  (scene.camera.position, scene.material, scene.sun, scene.ground.origin, scene.ground.size, setting))
