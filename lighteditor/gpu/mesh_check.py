"""`vertex:max_error=E` lights its mesh on the GPU's pixel threads and keeps it while a re-check says it holds.

The adaptive mesh (lighteditor.maths.adaptive_mesh) is built on the CPU in float64, about 70 ms for 18 lights; a scene
whose lights moved needed one every frame. Most frames, the mesh built for an earlier frame still meets E where
the lights are now (random-2's holds for 5 s of its motion). So when the lights, the eye or the time change,
the mesh's drawn triangles are checked again with the same bound at the same lattice points (the formula of
adaptive_mesh.bounds_from_light) and the same rule for a light's foot or highlight (adaptive_mesh.feature_split's,
as feature_cells), and only a mesh that fails is rebuilt.

The light at the lattice points is evaluated by lighting.fs's functions in a fragment pass, one fragment per point
(shaders/lattice_lighting.fs), into float32 textures: the lights that stay put (and the sun), once per mesh, eye and
material, and the moving ones every frame, added to the first (without the point lights' highlight where the
material has none: see lattice_lighting.fs). Every vertex of the mesh is a lattice point (the first rows), so the
mesh is drawn with those values (shaders/vertex_lattice.vs) instead of lighting each vertex again in the vertex
shader, which llvmpipe runs on one thread: the check bounds exactly the light that is interpolated. The bound itself
is a second pass, one fragment per drawn triangle (shaders/lattice_bounds.fs, the GPU's copy of the CPU's formula,
with an allowance for its float32 rounding), so that one float per triangle is read back. What float32 itself is off
from the float64 reference is forward's error, which the budget's FLOAT_MARGIN (lighteditor.gpu.auto) keeps back for
every method; tests/test_mesh_check.py compares the GPU's lattice light with the float64 one and its bounds with the
CPU's.

On llvmpipe a draw that samples a texture waits for the draws into it, and the CPU's work while the GPU's two
threads run takes several times as long on this project's 2 cores: the re-check's CPU part runs first, then the
passes are queued in the order they depend on each other (lattice, bounds, the mesh), and only then is the bound
read back.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from lighteditor.gpu.frame import FrameInputs, frozen_lights
from lighteditor.gpu.light_storage import STORAGES, LightStorage, block_holds
from lighteditor.gpu.resources import GpuResources, nearest_texture
from lighteditor.gpu.uniforms import COMMON_DEFINES, set_scene_uniforms, set_value
from lighteditor.maths.adaptive_mesh import (
    CORNER_POINTS,
    LATTICE,
    SAFETY,
    TRIPLES,
    WEIGHTS,
    AdaptiveMesh,
    feature_cells,
    lattice_points,
    lattice_steps,
    leaf_keys,
    leaf_levels,
)
from lighteditor.scene.falloff import STEP_8BIT
from lighteditor.scene.light_table import LightTable, digest
from lighteditor.scene.model import Scene

ROW = 256  # lattice points per row of the textures (vertex_lattice.vs reads gl_VertexID's texel)
# texture units: 0 is the ground's, 1 the light storage's
POINTS_UNIT, STATIC_UNIT, LIGHT_UNIT, TRIANGLE_POINTS_UNIT, TRIANGLE_STEPS_UNIT = 2, 3, 4, 5, 6
NOT_FINITE = 1e30  # lattice_bounds.fs's bound for a light that is not finite


@dataclass(frozen=True, slots=True)
class Lattice:
    """A mesh's lattice: the distinct points of its drawn triangles, the mesh's vertices first (in their order),
    and per triangle which points are its lattice's."""

    local: np.ndarray  # P x 2 ground-local (x, z), float64
    of_triangle: np.ndarray  # t x p rows of `local`, in adaptive_mesh.lattice_points' order

    @classmethod
    def of(cls, mesh: AdaptiveMesh, size: tuple[float, float]) -> Lattice:
        side = mesh.grid * LATTICE + 1
        points = lattice_points(mesh.triangles)
        keys = (points[..., 0] * side + points[..., 1]).ravel()
        corners = np.zeros((mesh.vertex_count, 2), dtype=np.int64)
        corners[mesh.indices] = mesh.triangles.reshape(-1, 2)  # each vertex's place, in finest cells
        vertex_keys = corners[:, 0] * LATTICE * side + corners[:, 1] * LATTICE
        ordered = np.concatenate([vertex_keys, np.setdiff1d(keys, vertex_keys)])
        sorter = np.argsort(ordered)
        rows = sorter[np.searchsorted(ordered, keys, sorter=sorter)]
        gx, gz = np.divmod(ordered, side)
        local = np.stack([gx / (side - 1) * size[0], gz / (side - 1) * size[1]], axis=1)
        return cls(local, rows.reshape(points.shape[:2]))


def moving(lights: LightTable) -> np.ndarray:
    """The rows whose position changes with time."""
    return (lights.motion_amplitude != 0.0) & (lights.motion_speed != 0.0)


class MeshLighting:
    """One mesh's lattice on the GPU: its light for this frame (what the mesh is drawn with) and its re-check."""

    def __init__(self, gpu: GpuResources) -> None:
        self.gpu = gpu
        self.checks = 0  # re-checks made (tests, the bench's notes)
        self._mesh: AdaptiveMesh | None = None
        self._lattice: Lattice | None = None
        self._points: moderngl.Texture | None = None
        self._lights: dict[bool, tuple[moderngl.Texture, moderngl.Framebuffer]] = {}  # moving or not
        self._triangles: tuple[moderngl.Texture, moderngl.Texture] | None = None  # lattice rows, steps
        self._bounds: tuple[moderngl.Texture, moderngl.Framebuffer] | None = None  # one bound per triangle
        self._static_key: str | None = None  # what the light in the static texture depends on (_static_key)
        self._moved = False  # this frame's moving lights are in their texture
        self._features_held: str | None = None  # the static key for which all lights held the rule on this mesh
        self._keyed: tuple[FrameInputs, Scene, np.ndarray, str] | None = None  # the last frame's moving, static key
        self._splittable: np.ndarray | None = None  # leaf_keys of the leaves the build could still split, sorted
        self._levels: np.ndarray | None = None  # the levels the mesh's leaves have
        self._bounds_set_for: tuple[moderngl.Program, AdaptiveMesh] | None = None  # queue_bounds' constant uniforms
        self._storages: dict[str, LightStorage] = {}

    def light(self, mesh: AdaptiveMesh, scene: Scene, frame: FrameInputs) -> None:
        """Evaluate the light at the mesh's lattice for this frame (the part that stays put only when it changed)."""
        self._prepare(mesh, scene)
        rows, key = self._frame_facts(scene, frame)
        if self._static_key != key:
            self._draw_lattice(scene, frame, ~rows, moved=False)
            self._static_key = key
        self._moved = bool(rows.any())
        if self._moved:
            self._draw_lattice(scene, frame, rows, moved=True)
        self.gpu.start_queued()  # llvmpipe lights the lattice while the CPU queues the next passes

    def queue_bounds(self) -> None:
        """Queue the bound of every drawn triangle for the light of the last light() call (worst_steps reads it):
        lattice_bounds.fs, one fragment per triangle, and have the GPU start on it. On llvmpipe this call waits
        for the lattice's passes (a draw that samples a texture waits for the draws into it)."""
        assert self._triangles is not None and self._bounds is not None and self._mesh is not None
        program = self.gpu.program("fullscreen.vs", "lattice_bounds.fs", _LATTICE_DEFINES)
        points, steps = self._triangles
        points.use(TRIANGLE_POINTS_UNIT)
        steps.use(TRIANGLE_STEPS_UNIT)
        done = self._bounds_set_for
        if done is None or done[0] is not program or done[1] is not self._mesh:  # the same every frame for a mesh
            for name, value in (("gTrianglePoints", TRIANGLE_POINTS_UNIT), ("gTriangleSteps", TRIANGLE_STEPS_UNIT),
                                ("gTriangleRow", ROW), ("gNumTriangles", len(self._mesh.triangles)),
                                ("gLatticeRow", ROW), ("gSafety", SAFETY)):
                set_value(program, name, value)
            self._bounds_set_for = (program, self._mesh)
        self.bind(program)
        target = self._bounds[1]
        target.use()
        target.viewport = (0, 0, *target.size)
        self.gpu.fullscreen_array(program).render(moderngl.TRIANGLES, vertices=3)
        self.gpu.start_queued()  # the bounds are worked out while the CPU goes on (the mesh's draw call)

    def holds_features(self, mesh: AdaptiveMesh, scene: Scene, frame: FrameInputs) -> bool:
        """The rule for a light's foot or highlight for this frame: the re-check's CPU part. Best called before
        light(): on llvmpipe the CPU's work while the GPU's threads run costs several times as long (2 cores)."""
        self._prepare(mesh, scene)
        self.checks += 1
        frozen = frozen_lights(frame)
        rows, key = self._frame_facts(scene, frame)
        if self._features_held == key:  # the lights that stay put held it, with this eye: only the moving ones
            frozen = frozen.subset(rows)
        assert self._splittable is not None and self._levels is not None
        cells = feature_cells(scene, frozen, 0.0, self._levels, mesh.grid)
        at = np.minimum(np.searchsorted(self._splittable, cells), len(self._splittable) - 1)
        held = not len(self._splittable) or not (self._splittable[at] == cells).any()
        if held:
            self._features_held = key
        return held

    def _frame_facts(self, scene: Scene, frame: FrameInputs) -> tuple[np.ndarray, str]:
        """This frame's moving rows and _static_key, worked out once (light() and holds_features() need both)."""
        if self._keyed is None or self._keyed[0] is not frame or self._keyed[1] is not scene:
            rows = moving(frame.lights)
            self._keyed = (frame, scene, rows, _static_key(scene, frame, ~rows))
        return self._keyed[2], self._keyed[3]

    def worst_steps(self) -> float:
        """The largest bound of the mesh's drawn triangles for the light of the last light() call, in 8-bit
        steps, from queue_bounds' pass (it waits for the GPU: the caller does the CPU's part of the check first)."""
        return float(self.bounds().max(initial=0.0)) / STEP_8BIT

    def bounds(self) -> np.ndarray:
        """queue_bounds' bound per drawn triangle, in light units (inf for a light that is not finite)."""
        assert self._bounds is not None and self._mesh is not None
        values = np.frombuffer(self._bounds[1].read(components=1, dtype="f4"), dtype=np.float32)
        bounds = values[:len(self._mesh.triangles)].astype(np.float64)
        return np.where(np.isfinite(bounds) & (bounds < NOT_FINITE), bounds, np.inf)

    def lattice_light(self) -> np.ndarray:
        """The light of the last light() call at the lattice's points, read back: P x 3 float64 (tests)."""
        return self._read(moved=self._moved)

    def bind(self, program: moderngl.Program) -> None:
        """This frame's light, as vertex_lattice.vs and lattice_bounds.fs read it: the static pass's where no
        light moves, else the moving pass's (it added the static light)."""
        self._lights[self._moved][0].use(LIGHT_UNIT)
        set_value(program, "gLatticeLight", LIGHT_UNIT)

    def _prepare(self, mesh: AdaptiveMesh, scene: Scene) -> None:
        if self._mesh is mesh:
            return
        self._release_textures()
        lattice = Lattice.of(mesh, scene.ground.size)
        ctx = self.gpu.ctx
        count = len(lattice.local)
        texels = np.zeros((_rows(count) * ROW, 2), dtype=np.float32)
        texels[:count] = lattice.local
        self._points = nearest_texture(ctx, (ROW, _rows(count)), 2, data=texels.tobytes())
        for moved in (False, True):
            self._lights[moved] = _target(ctx, (ROW, _rows(count)), 4)
        triangles = len(mesh.triangles)
        rows = np.zeros((_rows(triangles) * ROW, 12), dtype=np.int32)  # three RGBA texels a triangle
        rows[:triangles, :lattice.of_triangle.shape[1]] = lattice.of_triangle
        steps = np.zeros((_rows(triangles) * ROW, 4), dtype=np.float32)
        steps[:triangles] = lattice_steps(mesh.triangles)
        self._triangles = (nearest_texture(ctx, (3 * ROW, _rows(triangles)), 4, "i4", rows.tobytes()),
                           nearest_texture(ctx, (ROW, _rows(triangles)), 4, data=steps.tobytes()))
        self._bounds = _target(ctx, (ROW, _rows(triangles)), 1)
        self._mesh, self._lattice, self._static_key, self._features_held = mesh, lattice, None, None
        self._splittable = np.sort(leaf_keys(mesh.cells[mesh.splittable]))
        self._levels = leaf_levels(mesh.cells)

    def _draw_lattice(self, scene: Scene, frame: FrameInputs, rows: np.ndarray, moved: bool) -> None:
        """The light of the table's `rows` at the lattice's points: the sun with the lights that stay put, or the
        moving lights added to what that pass left (moved)."""
        assert self._points is not None
        lights = frame.lights.subset(rows)
        count = len(lights)
        storage = self._storage(count)
        pass_define = ((("ADD_STATIC", "1"),) if moved else (("WITH_SUN", "1"),)) + (
            ("HIGHLIGHTS", "true" if scene.material.has_highlight else "false"),)
        program = self.gpu.program("fullscreen.vs", "lattice_lighting.fs",
                                   COMMON_DEFINES + pass_define + storage.defines(count))
        if moved:
            self._lights[False][0].use(STATIC_UNIT)
            set_value(program, "gLatticeStatic", STATIC_UNIT)
        storage.upload(program, lights, frame.light_positions[rows])
        set_scene_uniforms(program, scene, frame)
        set_value(program, "gNumPointLights", count)
        set_value(program, "gLatticePoints", POINTS_UNIT)
        self._points.use(POINTS_UNIT)
        target = self._lights[moved][1]
        target.use()
        target.viewport = (0, 0, *target.size)
        self.gpu.fullscreen_array(program).render(moderngl.TRIANGLES, vertices=3)

    def _read(self, moved: bool) -> np.ndarray:
        """A light texture at the lattice's points: P x 3, float64 of the GPU's float32."""
        assert self._lattice is not None
        values = np.frombuffer(self._lights[moved][1].read(components=4, dtype="f4"), dtype=np.float32)
        return values.reshape(-1, 4)[:len(self._lattice.local), :3].astype(np.float64)

    def _storage(self, count: int) -> LightStorage:
        """The uniform block while the lights fit in it, else the texture (objects of its own: the draw's storage
        keeps the frame's whole table)."""
        for name in ("block", "texture"):
            if name not in self._storages:
                self._storages[name] = STORAGES[name](self.gpu.ctx)
            if name == "texture" or block_holds(self._storages[name], count):
                return self._storages[name]
        raise AssertionError("unreachable")

    def _release_textures(self) -> None:
        if self._lights:
            self.gpu.park()  # the targets may be the framebuffer moderngl restores after a read
        targets = [*self._lights.values(), *([self._bounds] if self._bounds is not None else [])]
        for texture, target in targets:
            target.release()
            texture.release()
        self._lights.clear()
        for texture in (self._points, *(self._triangles or ())):
            if texture is not None:
                texture.release()
        self._points, self._triangles, self._bounds, self._bounds_set_for = None, None, None, None
        self._mesh, self._lattice, self._static_key = None, None, None

    def release(self) -> None:
        self._release_textures()
        for storage in self._storages.values():
            storage.release()
        self._storages.clear()


def _static_key(scene: Scene, frame: FrameInputs, rows: np.ndarray) -> str:
    """What the light of the lights that stay put depends on: they, the eye, the sun, the material, the ground."""
    return digest((frame.light_positions[rows], *frame.lights.subset(rows).shading(), frame.eye, frame.origin,
                   frame.ground_world), (scene.material, scene.sun, frame.sun_direction.tolist()))


def _rows(count: int) -> int:
    """Texture rows for `count` items, ROW a row."""
    return max(1, -(-count // ROW))


def _target(ctx: moderngl.Context, size: tuple[int, int], components: int) -> tuple[moderngl.Texture,
                                                                                      moderngl.Framebuffer]:
    texture = nearest_texture(ctx, size, components)
    return texture, ctx.framebuffer(color_attachments=[texture])


def _glsl_list(rows: np.ndarray, kind: str) -> str:
    return ", ".join(f"{kind}({', '.join(repr(v) for v in row.tolist())})" for row in np.atleast_2d(rows))


# The lattice as lattice_bounds.fs takes it (adaptive_mesh's constants, the one copy)
_LATTICE_DEFINES = (("LATTICE_POINTS", str(len(WEIGHTS))), ("LATTICE_WEIGHTS", _glsl_list(WEIGHTS, "vec3")),
                    ("LATTICE_CORNERS", ", ".join(str(c) for c in CORNER_POINTS.tolist())),
                    ("SECOND_DIFFERENCES", str(len(TRIPLES))),
                    ("SECOND_DIFFERENCE_ROWS", _glsl_list(TRIPLES, "ivec4")))
