"""`deferred`: a G-buffer, then one light volume per point light (after OGLDev's deferred-shading tutorials).

1. Geometry pass: the ground into the G-buffer: albedo (the filtered texture colour, alpha 1 where there is
   ground), the normal and, unless it is rebuilt from the depth buffer, the position.
2. Light pass into an RGBA32F accumulation target with additive blending: every point light as an
   icosahedron around the sphere where it adds at least eps, back faces only (so each pixel it covers is
   shaded once), depth-tested against the ground; the sun, and the lights whose volume would reach the
   near plane (or whose radius is infinite), in one full-screen pass that loops over them. Lights that
   reach no visible ground (lighteditor.maths.culling) are not drawn.
3. Final pass: albedo times light into the caller's target, as lighting.fs's last line.

Settings: `normals` = u8 | f16 | f32 is the format of the normal and albedo targets, `position` = f16 | f32
stores the position, `depth` rebuilds it from the 24-bit depth buffer; `budget` (steps, the default) or `eps`
as in culled.
"""

from __future__ import annotations

import math
from itertools import combinations

import moderngl
import numpy as np

from lighteditor.gpu.culled import frame_budget
from lighteditor.gpu.forward import draw_ground
from lighteditor.gpu.frame import FrameInputs, gl_matrix
from lighteditor.gpu.light_storage import LightTexture
from lighteditor.gpu.method import Method, MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.programs import Defines
from lighteditor.gpu.resources import GpuResources, nearest_texture
from lighteditor.gpu.uniforms import COMMON_DEFINES, set_scene_uniforms, set_value
from lighteditor.maths.culling import screen_bounds
from lighteditor.scene.camera import view_basis
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.util.errors import RenderError

GBUFFER_UNITS = {"gAlbedoMap": 4, "gNormalMap": 5, "gPositionMap": 6, "gDepthMap": 6, "gLightMap": 7}
TEXTURE_DTYPES = {"u8": "f1", "f16": "f2", "f32": "f4"}  # moderngl: f1 is 8-bit unsigned normalised
BUDGET_TILE = 16  # pixels: the tiles whose lists set the volumes' reach under a budget
NEAR_MARGIN = 1e-3  # relative: volumes this close to the near plane are drawn full-screen


def icosahedron() -> tuple[np.ndarray, np.ndarray]:
    """Vertices (12 x 3 float32) and counter-clockwise-outside triangles (60 int32) of an icosahedron
    whose faces touch the unit sphere from outside, so that it contains the sphere."""
    phi = (1.0 + math.sqrt(5.0)) / 2.0
    points = []
    for a in (-1.0, 1.0):
        for b in (-phi, phi):
            points += [(0.0, a, b), (a, b, 0.0), (b, 0.0, a)]
    vertices = np.asarray(points)
    edge = 2.0  # the shortest distance between these vertices
    faces = []
    for i, j, k in combinations(range(len(vertices)), 3):
        a, b, c = vertices[i], vertices[j], vertices[k]
        if all(abs(np.linalg.norm(p - q) - edge) < 1e-9 for p, q in ((a, b), (b, c), (c, a))):
            outward = np.dot(np.cross(b - a, c - a), a + b + c) > 0.0
            faces.append((i, j, k) if outward else (i, k, j))
    a, b, c = (vertices[[f[n] for f in faces]] for n in range(3))
    normals = np.cross(b - a, c - a)
    inradius = float(np.min(np.einsum("ij,ij->i", a, normals) / np.linalg.norm(normals, axis=1)))
    return (vertices / inradius).astype(np.float32), np.asarray(faces, dtype=np.int32).ravel()


VOLUME_VERTICES, VOLUME_INDICES = icosahedron()
VOLUME_CIRCUMRADIUS = float(np.linalg.norm(VOLUME_VERTICES, axis=1).max())  # times the light's radius

INSTANCE = np.dtype([("sphere", np.float32, 4), ("index", np.int32)])
FLOAT16_MAX = 65504.0


class GBufferRangeError(RenderError):
    """The G-buffer's position format cannot hold the scene's coordinates (they would become infinite)."""


DEPTH_STEP = 2.0 ** -24  # the depth buffer's resolution (24 bits)
DEPTH_RELATIVE_ERROR = 1e-3  # position=depth refuses views where positions are rebuilt worse than this


def _ground_corners(scene: Scene, frame: FrameInputs) -> np.ndarray:
    """The ground's four corners in the frame's coordinates (4 x 3)."""
    return frame.ground_world[:3, 3] + np.array([[x, 0.0, z] for x in (0.0, scene.ground.size[0])
                                                 for z in (0.0, scene.ground.size[1])])


def position_bound(scene: Scene, frame: FrameInputs) -> float:
    """The largest coordinate a G-buffer position can hold: the ground's corners, and when the eye is the
    origin, no farther than the far plane's corners."""
    corners = _ground_corners(scene, frame)
    bound = float(np.abs(corners).max())
    if not frame.eye.any():  # camera-relative: the eye is the origin
        camera = scene.camera
        tan_half = math.tan(math.radians(camera.fov_y) / 2.0)
        aspect = frame.size[0] / frame.size[1]
        bound = min(bound, camera.far * math.sqrt(1.0 + tan_half * tan_half * (1.0 + aspect * aspect)))
    return bound


def depth_error(scene: Scene, frame: FrameInputs) -> tuple[float, float]:
    """How well the 24-bit depth buffer tells the ground's distances apart: (the error of a distance rebuilt
    from it, relative to the distance, at the farthest ground; that distance). It resolves distances d only to
    about d^2 / near * 2^-24, so a near far below 1 against what it sees loses it."""
    near = scene.camera.near
    farthest = min(scene.camera.far, float(np.linalg.norm(_ground_corners(scene, frame) - frame.eye, axis=1).max()))
    return farthest * DEPTH_STEP / near, farthest


def _refuse_depth_positions(scene: Scene, relative: float, farthest: float) -> None:
    """position=depth rebuilds each position from the depth buffer, off by `relative` (depth_error) here: more
    than DEPTH_RELATIVE_ERROR is refused (tests/test_stability.py finds where it breaks)."""
    raise GBufferRangeError(
        f"position=depth: camera.near {scene.camera.near:g} is too small for the 24-bit depth buffer at the "
        f"ground's farthest {farthest:.4g} units (positions off by {relative:.2g} of their distance, at most "
        f"{DEPTH_RELATIVE_ERROR:g}): use position=f32, or a near of at least "
        f"{farthest * DEPTH_STEP / DEPTH_RELATIVE_ERROR:.2g}")


class GBuffer:
    """The targets of one size and format; remade when either changes."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], normals: str, position: str) -> None:
        self.key = (size, normals, position)
        dtype = TEXTURE_DTYPES[normals]
        self.albedo = nearest_texture(ctx, size, 4, dtype)
        self.normal = nearest_texture(ctx, size, 4, dtype)
        self.position = nearest_texture(ctx, size, 4, TEXTURE_DTYPES[position]) if position != "depth" else None
        self.depth = ctx.depth_texture(size)
        self.depth.compare_func = ""  # read as a value, not compared
        self.depth.filter = (moderngl.NEAREST, moderngl.NEAREST)
        colors = [self.albedo, self.normal] + ([self.position] if self.position is not None else [])
        self.geometry = ctx.framebuffer(color_attachments=colors, depth_attachment=self.depth)
        self.light = nearest_texture(ctx, size, 4)
        # The geometry pass's depth, for the volumes' depth test (never written here).
        self.accumulate = ctx.framebuffer(color_attachments=[self.light], depth_attachment=self.depth)
        self.accumulate.depth_mask = False

    def bind(self) -> None:
        self.albedo.use(GBUFFER_UNITS["gAlbedoMap"])
        self.normal.use(GBUFFER_UNITS["gNormalMap"])
        (self.position or self.depth).use(GBUFFER_UNITS["gPositionMap"])
        self.light.use(GBUFFER_UNITS["gLightMap"])

    def release(self) -> None:
        for fbo in (self.geometry, self.accumulate):
            fbo.release()
        for texture in (self.albedo, self.normal, self.position, self.depth, self.light):
            if texture is not None:
                texture.release()


class InstanceBuffer:
    """A per-instance buffer rewritten every frame; grows by powers of two."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.buffer: moderngl.Buffer | None = None

    def write(self, data: bytes) -> moderngl.Buffer:
        size = max(len(data), 64)
        if self.buffer is None or self.buffer.size < size:
            self.release()
            self.buffer = self.ctx.buffer(reserve=1 << (size - 1).bit_length())
        self.buffer.write(data)
        return self.buffer

    def release(self) -> None:
        if self.buffer is not None:
            self.buffer.release()
            self.buffer = None


class DeferredMethod(Method):
    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        ctx = gpu.ctx
        self.lights = LightTexture(ctx)
        self.gbuffer: GBuffer | None = None
        self.volume_vbo = ctx.buffer(VOLUME_VERTICES.tobytes())
        self.volume_ibo = ctx.buffer(VOLUME_INDICES.tobytes())
        self.volumes = InstanceBuffer(ctx)
        self._vertex_arrays: dict[tuple, tuple[moderngl.Program, moderngl.Buffer | None, moderngl.VertexArray]] = {}
        self.last_counts = (0, 0)  # (point lights drawn as volumes, as full-screen) in the last frame

    def _gbuffer(self, size: tuple[int, int], options: RenderOptions) -> GBuffer:
        key = (tuple(size), options.normals, options.position)
        if self.gbuffer is None or self.gbuffer.key != key:
            if self.gbuffer is not None:
                self.gbuffer.release()
            self.gbuffer = GBuffer(self.gpu.ctx, key[0], options.normals, options.position)
        return self.gbuffer

    def _vertex_array(self, program: moderngl.Program, instances: moderngl.Buffer | None) -> moderngl.VertexArray:
        """Volumes with their instances, or no attributes at all (full-screen passes).

        Cached per (program, buffer) object: a program or buffer remade under the same GL name is a new one.
        """
        key = (program.glo, None if instances is None else instances.glo)
        cached = self._vertex_arrays.get(key)
        if cached is not None and cached[0] is program and cached[1] is instances:
            return cached[2]
        if cached is not None:
            cached[2].release()
        ctx = self.gpu.ctx
        if instances is None:
            vao = ctx.vertex_array(program, [])
        else:
            content = [(self.volume_vbo, "3f", "Position"), (instances, "4f 1i/i", "LightSphere", "LightIndex")]
            vao = ctx.vertex_array(program, content, index_buffer=self.volume_ibo, index_element_size=4)
        self._vertex_arrays[key] = (program, instances, vao)
        return vao

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        reach = position_bound(scene, frame) if options.position == "f16" else 0.0
        if reach >= FLOAT16_MAX:
            raise GBufferRangeError(
                f"position=f16 holds coordinates below {FLOAT16_MAX:g} and this view reaches {reach:.6g}: "
                "use position=f32 or depth, or camera_relative=true")
        relative, farthest = depth_error(scene, frame)
        # Where the depth buffer cannot tell the ground from a volume's back face (a tiny near), the volumes are
        # drawn without the depth test: a pixel then evaluates a light it might have skipped, never misses one.
        depth_resolved = relative <= DEPTH_RELATIVE_ERROR
        if options.position == "depth" and not depth_resolved:
            _refuse_depth_positions(scene, relative, farthest)
        ctx = self.gpu.ctx
        gbuffer = self._gbuffer(frame.size, options)
        formats: Defines = ((("NORMALS_UNORM", "1"),) if options.normals == "u8" else ()) + (
            (("POSITION_FROM_DEPTH", "1"),) if options.position == "depth" else (("POSITION_IN_GBUFFER", "1"),))

        # 1. Geometry pass.
        geometry = self.gpu.program("lighting.vs", "deferred_geometry.fs", COMMON_DEFINES + formats)
        gbuffer.geometry.use()
        gbuffer.geometry.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE)  # depth is written only with the test on
        # <=, not <: with a tiny near every far depth rounds to the cleared 1.0, and "<" dropped that ground
        ctx.depth_func = "<="
        draw_ground(self.gpu, geometry, scene, frame, gbuffer.geometry)

        # 2. Light pass.
        volumes, full_screen, lights, positions = self.light_instances(scene, frame, options)
        self.last_counts = (len(volumes), full_screen)
        defines = COMMON_DEFINES + formats + self.lights.defines(len(lights))
        gbuffer.accumulate.use()
        gbuffer.accumulate.clear(0.0, 0.0, 0.0, 0.0)
        gbuffer.bind()
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        program = self.gpu.program("fullscreen.vs", "deferred_light.fs", (*defines, ("FULL_SCREEN", "1")))
        self._light_uniforms(program, scene, frame, lights, positions)
        set_value(program, "gNumPointLights", full_screen)  # rows 0 .. full_screen-1
        self._vertex_array(program, None).render(moderngl.TRIANGLES, vertices=3)
        if len(volumes):
            program = self.gpu.program("deferred_light.vs", "deferred_light.fs", defines)
            self._light_uniforms(program, scene, frame, lights, positions)
            ctx.enable(moderngl.CULL_FACE | (moderngl.DEPTH_TEST if depth_resolved else moderngl.NOTHING))
            ctx.cull_face = "front"  # back faces: one per covered pixel, wherever the eye is
            # A back face nearer than the ground there: the ground point is beyond the volume. The depth
            # texture is attached but not written (depth_mask off), so reading it below is no feedback loop.
            ctx.depth_func = ">="
            vao = self._vertex_array(program, self.volumes.write(volumes.tobytes()))
            vao.render(moderngl.TRIANGLES, instances=len(volumes))

        # 3. Final pass.
        final = self.gpu.program("fullscreen.vs", "deferred_final.fs")
        self._set_gbuffer_uniforms(final, frame)
        target.use()
        ctx.enable_only(moderngl.NOTHING)
        self._vertex_array(final, None).render(moderngl.TRIANGLES, vertices=3)
        # Leave the state as Renderer.draw set it.
        ctx.blend_func = moderngl.DEFAULT_BLENDING
        ctx.cull_face = "back"
        ctx.depth_func = "<"
        ctx.enable_only(moderngl.CULL_FACE)

    def light_instances(self, scene: Scene, frame: FrameInputs,
                        options: RenderOptions) -> tuple[np.ndarray, int, LightTable, np.ndarray]:
        """(volume instances, how many lights go full-screen, the drawn lights, their positions).

        The drawn lights are those that reach visible ground, the full-screen ones first: those with an
        infinite radius, or whose volume would reach the near plane. Under a budget a light's volume reaches
        the farthest ground of every tile that may not skip it (culled's binning, lighteditor.maths.budget), so a
        pixel misses only lights its tile skips; with eps set, it is the sphere where the light adds eps.
        """
        table = frame.lights
        if options.eps > 0.0:
            radii = table.radii(scene.material.specular_intensity, options.eps)
            bounds = screen_bounds(frame.view_projection, frame.ground_world[:3, 3], scene.ground.size,
                                   frame.light_positions, radii, frame.size)
            kept = np.flatnonzero(bounds.visible)
        else:
            radii = frame_budget(scene, frame, options.budget, BUDGET_TILE, with_reach=True).reach
            kept = np.flatnonzero(radii > 0.0)
        forward = view_basis(scene.camera).forward
        depth = (frame.light_positions[kept] - frame.eye) @ forward
        near = scene.camera.near * (1.0 + NEAR_MARGIN)
        with np.errstate(invalid="ignore"):
            as_volume = np.isfinite(radii[kept]) & (depth - radii[kept] * VOLUME_CIRCUMRADIUS > near)
        order = np.concatenate([kept[~as_volume], kept[as_volume]])
        full_screen = int((~as_volume).sum())
        volumes = np.zeros(len(order) - full_screen, dtype=INSTANCE)
        volumes["sphere"][:, :3] = frame.light_positions[order[full_screen:]]
        volumes["sphere"][:, 3] = radii[order[full_screen:]]
        volumes["index"] = np.arange(full_screen, len(order))
        return volumes, full_screen, table.subset(order), frame.light_positions[order]

    def _light_uniforms(self, program: moderngl.Program, scene: Scene, frame: FrameInputs, lights: LightTable,
                        positions: np.ndarray) -> None:
        self.lights.upload(program, lights, positions)
        set_scene_uniforms(program, scene, frame)
        self._set_gbuffer_uniforms(program, frame)

    def _set_gbuffer_uniforms(self, program: moderngl.Program, frame: FrameInputs) -> None:
        for name, unit in GBUFFER_UNITS.items():
            set_value(program, name, unit)
        for name, matrix in (("gVP", frame.view_projection), ("gInverseVP", np.linalg.inv(frame.view_projection))):
            uniform = program.get(name, None)
            if uniform is not None:
                uniform.write(gl_matrix(matrix))
        set_value(program, "gScreenSize", tuple(float(v) for v in frame.size))

    def release(self) -> None:
        for _, _, vao in self._vertex_arrays.values():
            vao.release()
        self._vertex_arrays.clear()
        for resource in (self.lights, self.volumes):
            resource.release()
        if self.gbuffer is not None:
            self.gbuffer.release()
            self.gbuffer = None
        self.volume_vbo.release()
        self.volume_ibo.release()
