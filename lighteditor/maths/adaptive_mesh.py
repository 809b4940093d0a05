"""The ground's mesh for the vertex method, as fine as the lighting needs (numpy, no GL).

A quadtree over the ground, refined until every triangle that is drawn passes its check, then balanced
(neighbours differ by at most one level) and triangulated without cracks: a leaf next to finer leaves is a
fan around its centre through their shared edge midpoints, the others are two triangles (a, c, b), (b, c, d)
as lighteditor.gpu.resources.ground_mesh_data. The lighting compared is the float64 one
(lighteditor.maths.reference.total_light) without the texture, which the GPU applies per pixel.

What is checked, exactly. The check runs on the triangles as drawn (a first tree is grown top-down with
every cell checked as two triangles; then the tree is balanced and triangulated, fans included, every drawn
triangle is checked, a leaf whose triangles fail is split, and the whole is balanced and checked again).
For each triangle it evaluates the light at its order-LATTICE barycentric lattice (10 points at LATTICE = 3,
at their exact positions) and takes

    bound = max |light - interpolated| at the lattice points
            + SAFETY * M * (longest edge / LATTICE)^2 / 8,

where M is the largest second difference of the light along the lattice's three directions (two
perpendicular ones and the one between them, in every triangle drawn here), per unit length squared, and
SAFETY = 1 + sqrt 5: a Hessian whose quadratic form is at most M along those three directions has a spectral
norm of at most SAFETY * M, and linear interpolation on a triangle is off by at most (spectral norm) *
R^2 / 2, R its circumradius, so the second term bounds the interpolation error between lattice
points. A triangle passes when bound <= E steps in every channel. So, for a light that is quadratic at the
scale of the lattice (a third of a cell), the bound holds: the interpolated light is within E steps of the
exact light at every point of the ground, and the drawn pixel, texture(uv) * interpolated light, within E
steps of texture(uv) * light (the texture is at most 1; the 8-bit clamp only shrinks differences): within
E + 1/2 of the float64 reference after the 8-bit rounding (and float32's thousandths of a step: the texture
is filtered the same way, in float, in forward and here). A smooth light is nearly quadratic at that scale, and what its
curvature changes between lattice points is the bound's only gap.
It is not a proof for every light: a feature narrower than a third of a cell, where the curvature jumps
between lattice points, can hide between them. The narrow pools of light are those of lights close above
the ground, so a cell holding a light's foot or its mirror highlight is split while it is larger than the
light's height. The tests check the drawn triangles against a denser lattice, and every interior pixel
against the reference, on the shipped presets and random scenes.

The guarantee is on the ground's interior (lighteditor.maths.accuracy.interior, 2 pixels in from its silhouette, as
every accuracy figure here): along the ground's outline a pixel whose centre lies within the rasteriser's
sub-pixel snapping of the edge may be covered by one mesh and not by another (forward's two triangles against
the adaptive mesh's many border vertices); that pixel is then ground in one picture and background in the
other, whatever the lighting.

Where the depth alone stops it short of E with few leaves (a few small pools on a large ground), the mesh is
built once more with DEEPER more levels (the finer grid costs time everywhere, so only then). Where the light
changes faster than even that allows (a highlight narrower than 1/2^(MAX_DEPTH + DEEPER) of the ground) or the
mesh would pass MAX_LEAVES (then only the worst leaves are split), refinement stops: the mesh is still
drawn as fine as it got, `met` is False and `worst_steps` says how far off its worst triangle's bound is
(auto then does not use it).

The uniform meshes `vertex:cells=K` are checked by the same function (triangle_bounds) on the triangles they
draw (uniform_triangles, which ground_mesh_data draws), with the same rule for a light's foot or highlight:
check_uniform says whether K cells meet E; auto weighs a uniform mesh only where it does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lighteditor.maths.reference import total_light
from lighteditor.scene.falloff import STEP_8BIT
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene

MAX_DEPTH = 9  # at most 512 x 512 cells
DEEPER = 2  # levels more, once, where the depth alone stopped the mesh short of E
assert MAX_DEPTH + DEEPER <= 12  # _Checked packs cell indices in 12 bits
MAX_LEAVES = 16_384
MIN_DEPTH = 2  # the first test is on 4 x 4 cells, so a light's pool is not missed from the corners alone
LATTICE = 3  # each drawn triangle is checked at its order-3 barycentric lattice (10 points)
# A Hessian whose quadratic form is at most m along two perpendicular directions and the one between them (the
# lattice's) has a spectral norm of at most (1 + sqrt 5) m: the bound then holds for any quadratic light.
SAFETY = 1.0 + 5.0 ** 0.5


@dataclass(frozen=True, slots=True)
class AdaptiveMesh:
    vertices: np.ndarray  # k x 8 float32: Position (ground-local), TexCoord, Normal, as ground_mesh_data
    indices: np.ndarray  # int32 triangles, counter-clockwise seen from +y
    leaves: int
    depth: int  # the finest level used
    worst_steps: float  # the largest bound of any drawn triangle (module docstring), in 8-bit steps
    met: bool  # every drawn triangle's bound is within max_error
    triangles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 2), dtype=np.int64))  # as drawn, in
    # finest cells of a grid x grid ground (what a re-check evaluates again)
    cells: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), dtype=np.int64))  # the leaves' rows
    grid: int = 1

    @property
    def splittable(self) -> np.ndarray:
        """The leaves the build could still split (not at the finest level): where the foot rule applies, as the
        build applies it (a finest leaf's triangles' bound decides there)."""
        return self.cells[:, 0] < self.grid.bit_length() - 1

    @property
    def vertex_count(self) -> int:
        return len(self.vertices)


def _lattice() -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """The lattice's points as (j, k) (weights (n - j - k, j, k) of a, b, c) and, per direction, the triples
    of point indices (before, at, after) whose second difference is taken."""
    n = LATTICE
    points = [(j, k) for j in range(n + 1) for k in range(n + 1 - j)]
    index = {p: i for i, p in enumerate(points)}
    triples = []
    for dj, dk in ((1, 0), (0, 1), (-1, 1)):  # along b - a, c - a, c - b
        found = [(index[(j - dj, k - dk)], index[(j, k)], index[(j + dj, k + dk)]) for j, k in points
                 if (j - dj, k - dk) in index and (j + dj, k + dk) in index]
        triples.append(tuple(np.array(t) for t in zip(*found, strict=True)))
    return np.array(points), triples


LATTICE_POINTS, SECOND_DIFFERENCES = _lattice()
CORNERS = [int(np.nonzero((corner == LATTICE_POINTS).all(axis=1))[0][0]) for corner in ((0, 0), (LATTICE, 0),
                                                                                        (0, LATTICE))]
# The check's constants as the compiled kernel and lattice_bounds.fs take them: each lattice point's weights of a,
# b, c; the corners' points; and the second differences' (before, at, after, direction) rows.
WEIGHTS = np.stack([LATTICE - LATTICE_POINTS.sum(axis=1), LATTICE_POINTS[:, 0], LATTICE_POINTS[:, 1]],
                    axis=1) / LATTICE
CORNER_POINTS = np.array(CORNERS, dtype=np.int64)
TRIPLES = np.concatenate([np.stack([*triple, np.full(len(triple[0]), direction)], axis=1)
                           for direction, triple in enumerate(SECOND_DIFFERENCES)]).astype(np.int64)


class LatticeLighting:
    """The float64 lighting at points of a grid of `resolution` steps per side, each evaluated once (a sparse
    cache: sorted keys and their values)."""

    def __init__(self, scene: Scene, lights: LightTable, time: float, resolution: int) -> None:
        self.scene, self.lights, self.time, self.resolution = scene, lights, time, resolution
        self.keys = np.zeros(0, dtype=np.int64)
        self.values = np.zeros((0, 3))

    def at(self, gx: np.ndarray, gz: np.ndarray) -> np.ndarray:
        """Light (not textured) at grid points given as integer arrays of any shape: shape + (3,)."""
        keys = (gx * (self.resolution + 1) + gz).ravel()
        where = self._find(keys)
        missing = where < 0
        if missing.any():
            new = np.unique(keys[missing])
            mx, mz = new // (self.resolution + 1), new % (self.resolution + 1)
            x0, y0, z0 = self.scene.ground.origin
            w, d = self.scene.ground.size
            points = np.stack([x0 + mx / self.resolution * w, np.full(len(new), y0),
                               z0 + mz / self.resolution * d], axis=1)
            values = total_light(self.scene, points, self.time, self.lights)
            keys_all = np.concatenate([self.keys, new])
            order = np.argsort(keys_all, kind="stable")
            self.keys, self.values = keys_all[order], np.concatenate([self.values, values])[order]
            where = self._find(keys)
        return self.values[where].reshape(*np.shape(gx), 3)

    def _find(self, keys: np.ndarray) -> np.ndarray:
        at = np.minimum(np.searchsorted(self.keys, keys), max(len(self.keys) - 1, 0))
        if not len(self.keys):
            return np.full(len(keys), -1)
        return np.where(self.keys[at] == keys, at, -1)


def build_mesh(scene: Scene, lights: LightTable, time: float, max_error_steps: float,
               max_depth: int = MAX_DEPTH, max_leaves: int = MAX_LEAVES) -> AdaptiveMesh:
    """The mesh for max_error_steps; where the depth, not the leaf count, stopped it short of E (a few small
    pools of light on a large ground), once more DEEPER levels deeper (the finer grid costs time everywhere,
    so only then)."""
    mesh = _build_mesh(scene, lights, time, max_error_steps, max_depth, max_leaves)
    if not mesh.met and mesh.depth >= max_depth and mesh.leaves < max_leaves // 2:
        deeper = _build_mesh(scene, lights, time, max_error_steps, max_depth + DEEPER, max_leaves)
        if deeper.worst_steps < mesh.worst_steps:
            return deeper
    return mesh


def _build_mesh(scene: Scene, lights: LightTable, time: float, max_error_steps: float,
                max_depth: int, max_leaves: int) -> AdaptiveMesh:
    grid = 1 << max_depth
    lighting = LatticeLighting(scene, lights, time, grid * LATTICE)
    limit = max_error_steps * STEP_8BIT
    checked = _Checked()
    levels = _refine_plain(scene, lights, time, limit, max_depth, max_leaves, checked, lighting)
    capped = False
    while True:  # check what is drawn (fans, leaves split by balancing), split what fails, again
        levels = _balance(levels, max_depth)
        leaves = _leaves(levels, max_depth)
        triangles, owner = _leaf_triangles(leaves, grid)
        bound = checked.bounds(leaves, triangles, owner, lighting)
        too_far = bound > limit
        split = (too_far | feature_split(scene, lights, time, leaves, grid)) & (leaves[:, 0] < max_depth)
        room = (max_leaves - len(leaves)) // 3  # each split adds (at least) three leaves
        if capped or room <= 0:
            break
        if split.sum() > room:  # at the cap: split the worst leaves only, check the result once more, stop
            split &= bound >= np.sort(bound[split])[-room]
            capped = True
        if not split.any():
            break
        for level, i, j, _ in leaves[split].tolist():
            step = grid >> level
            levels[i * step:(i + 1) * step, j * step:(j + 1) * step] = level + 1
    triangles = draw_order(triangles)
    vertices, indices = _mesh_data(triangles, grid, scene.ground.size)
    return AdaptiveMesh(vertices, indices, len(leaves), int(leaves[:, 0].max(initial=0)),
                        float(bound.max(initial=0.0)) / STEP_8BIT, not too_far.any(), triangles, leaves, grid)


def _refine_plain(scene: Scene, lights: LightTable, time: float, limit: float, max_depth: int, max_leaves: int,
                  checked: _Checked, lighting: LatticeLighting) -> np.ndarray:
    """A first tree, top-down, with every cell checked as the two triangles most leaves are drawn as (cheap:
    no balancing per level). Its level map (grid x grid, index [x, z])."""
    grid = 1 << max_depth
    level = min(MIN_DEPTH, max_depth)
    levels = np.full((grid, grid), level, dtype=np.int8)
    n = 1 << level
    cells = np.stack([np.full(n * n, level), *np.divmod(np.arange(n * n), n), np.zeros(n * n, dtype=np.int64)],
                     axis=1).astype(np.int64)
    count = len(cells)
    while len(cells) and level < max_depth:
        triangles, owner = _leaf_triangles(cells, grid)
        split = (checked.bounds(cells, triangles, owner, lighting) > limit) | feature_split(
            scene, lights, time, cells, grid)
        if count + 3 * int(split.sum()) > max_leaves:  # the checking loop splits the worst ones at the cap
            break
        count += 3 * int(split.sum())
        level += 1
        parents = cells[split]
        cells = np.concatenate([np.stack([np.full(len(parents), level), 2 * parents[:, 1] + di,
                                          2 * parents[:, 2] + dj, np.zeros(len(parents), dtype=np.int64)], axis=1)
                                for di in (0, 1) for dj in (0, 1)])
        step = grid >> level
        for _, i, j, _ in cells.tolist():
            levels[i * step:(i + 1) * step, j * step:(j + 1) * step] = level
    return levels


class _Checked:
    """Each leaf's bound, computed once per leaf and fan pattern (a leaf is re-checked only when it or the
    triangles its neighbours impose on it change)."""

    def __init__(self) -> None:
        self.keys = np.zeros(0, dtype=np.int64)
        self.bounds_known = np.zeros(0)

    def bounds(self, leaves: np.ndarray, triangles: np.ndarray, owner: np.ndarray,
               lighting: LatticeLighting) -> np.ndarray:
        # 12 bits for i and j: MAX_DEPTH + DEEPER levels (2048 cells a side) must not share keys
        keys = ((leaves[:, 0].astype(np.int64) * 4096 + leaves[:, 1]) * 4096 + leaves[:, 2]) * 16 + leaves[:, 3]
        at = np.minimum(np.searchsorted(self.keys, keys), max(len(self.keys) - 1, 0))
        known = (self.keys[at] == keys) if len(self.keys) else np.zeros(len(keys), dtype=bool)
        bound = np.where(known, self.bounds_known[at] if len(self.keys) else 0.0, 0.0)
        todo = ~known[owner]
        if todo.any():
            per_triangle = triangle_bounds(lighting, triangles[todo])
            fresh = np.zeros(len(leaves))
            np.maximum.at(fresh, owner[todo], per_triangle)
            bound = np.where(known, bound, fresh)
            keys_all = np.concatenate([self.keys, keys[~known]])
            order = np.argsort(keys_all, kind="stable")
            self.keys, self.bounds_known = keys_all[order], np.concatenate([self.bounds_known, bound[~known]])[order]
        return bound


def lattice_points(triangles: np.ndarray) -> np.ndarray:
    """Each triangle's lattice points (t x p x 2), in 1/LATTICE of a finest cell: exact integers, so that shared
    points are found (the cache here, the GPU's re-check in lighteditor.gpu.mesh_check)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    n = LATTICE
    j, k = LATTICE_POINTS[:, 0], LATTICE_POINTS[:, 1]
    return ((n - j - k)[None, :, None] * a[:, None] + j[None, :, None] * b[:, None]
            + k[None, :, None] * c[:, None])


def triangle_bounds(lighting: LatticeLighting, triangles: np.ndarray) -> np.ndarray:
    """The check: per drawn triangle (t x 3 x 2 vertex coordinates in finest cells of the lighting's grid), the
    bound of the module docstring (float, 0..1 per channel). The adaptive build and check_uniform both call it."""
    points = lattice_points(triangles)
    light = lighting.at(points[..., 0], points[..., 1]).reshape(-1, 3)
    return bounds_from_light(light, np.arange(len(light)).reshape(points.shape[:2]), triangles)


def bounds_from_light(light: np.ndarray, of_triangle: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The bound of the module docstring per triangle from the light at points (P x 3) and, per triangle, which
    points are its lattice's (t x p, in lattice_points' order): the one formula of the check on the CPU, whoever
    evaluated the light (compiled by numba: budget_kernel; the GPU's re-check has its copy in
    shaders/lattice_bounds.fs)."""
    from lighteditor.maths.budget_kernel import lattice_bounds

    if not np.isfinite(light).all():  # the kernel's max() would drop a NaN: such a light meets nothing
        return np.full(len(of_triangle), np.inf)
    return lattice_bounds(np.ascontiguousarray(light, dtype=np.float64), np.ascontiguousarray(of_triangle),
                          lattice_steps(triangles), WEIGHTS, CORNER_POINTS, TRIPLES, SAFETY)


def lattice_steps(triangles: np.ndarray) -> np.ndarray:
    """Per triangle, the squared length of its lattice's step along b - a, c - a and c - b (the directions of
    SECOND_DIFFERENCES), and the longest of the three: t x 4, in finest cells squared."""
    a, b, c = (triangles[:, k].astype(np.float64) for k in range(3))
    steps = np.stack([((b - a) ** 2).sum(axis=1), ((c - a) ** 2).sum(axis=1), ((c - b) ** 2).sum(axis=1)],
                     axis=1) / LATTICE ** 2
    return np.ascontiguousarray(np.concatenate([steps, steps.max(axis=1, keepdims=True)], axis=1))


def holds_for(scene: Scene, lights: LightTable, mesh: AdaptiveMesh, max_error_steps: float) -> bool:
    """Whether a built mesh still meets max_error_steps for these lights (at rest where they are): the foot rule on
    the leaves it can still split, and every drawn triangle's bound (auto asks it of a moving scene's lights
    later on, to say how long a mesh holds)."""
    if (feature_split(scene, lights, 0.0, mesh.cells, mesh.grid) & mesh.splittable).any():
        return False
    lighting = LatticeLighting(scene, lights, 0.0, mesh.grid * LATTICE)
    return float(triangle_bounds(lighting, mesh.triangles).max(initial=0.0)) <= max_error_steps * STEP_8BIT


def least_leaves(scene: Scene, lights: LightTable) -> int:
    """A floor on the leaves of any mesh the build makes for these lights, from the foot rule alone: the first
    MIN_DEPTH levels, and the chain of splits down to the level where a cell is no wider than the lowest light
    is high above its foot (each split adds three leaves)."""
    (x0, y0, z0), (w, d) = scene.ground.origin, scene.ground.size
    positions = lights.positions_at(0.0)
    heights = positions[:, 1] - y0
    over = (heights > 0.0) & (positions[:, 0] >= x0) & (positions[:, 0] <= x0 + w) & (positions[:, 2] >= z0) \
        & (positions[:, 2] <= z0 + d)
    lowest = float(heights[over].min(initial=np.inf))
    level = MIN_DEPTH if not np.isfinite(lowest) else min(MAX_DEPTH, max(MIN_DEPTH, int(np.ceil(np.log2(
        max(w, d) / lowest)))))
    return 4 ** MIN_DEPTH + 3 * (level - MIN_DEPTH)


def uniform_triangles(cells: int) -> np.ndarray:
    """The uniform mesh's triangles exactly as lighteditor.gpu.resources.ground_mesh_data draws them (it takes
    its indices from here): (a, c, b), (b, c, d) per cell, cells in rows of constant z. t x 3 x 2 (x, z) vertex
    coordinates in cells."""
    z, x = np.divmod(np.arange(cells * cells, dtype=np.int64), cells)
    a, b, c, d = (np.stack(p, axis=1) for p in ((x, z), (x + 1, z), (x, z + 1), (x + 1, z + 1)))
    return np.stack([np.stack(t, axis=1) for t in ((a, c, b), (b, c, d))], axis=1).reshape(-1, 3, 2)


@dataclass(frozen=True, slots=True)
class UniformCheck:
    """The check of the uniform mesh `vertex:cells=K` (its drawn triangles, as the adaptive mesh's are)."""

    cells: int
    worst_steps: float  # the largest bound of any drawn triangle, in 8-bit steps
    narrow: bool  # a cell holding a light's foot or mirror highlight is wider than the light is high
    met: bool  # every drawn triangle's bound is within max_error, and not narrow


class UniformChecker:
    """Checks uniform meshes of cells dividing `finest` (powers of two) for one set of lights, sharing one lattice
    cache: a coarser mesh's lattice points are among a finer one's, so checking a ladder costs its finest."""

    def __init__(self, scene: Scene, lights: LightTable, time: float, finest: int) -> None:
        self.scene, self.lights, self.time, self.finest = scene, lights, time, finest
        self.lighting = LatticeLighting(scene, lights, time, finest * LATTICE)

    def check(self, cells: int, max_error_steps: float) -> UniformCheck:
        if cells <= 0 or cells & (cells - 1) or self.finest % cells:
            raise ValueError(f"cells={cells}: the check takes powers of two up to {self.finest}")
        bound = float(triangle_bounds(self.lighting, uniform_triangles(cells) * (self.finest // cells)).max())
        narrow = uniform_narrow(self.scene, self.lights, self.time, cells)
        return UniformCheck(cells, bound / STEP_8BIT, narrow, bound <= max_error_steps * STEP_8BIT and not narrow)


def uniform_narrow(scene: Scene, lights: LightTable, time: float, cells: int) -> bool:
    """Whether a uniform mesh of cells x cells has a cell holding a light's foot or highlight wider than the light
    is high (the check fails it whatever the bound: numpy alone, so auto asks it before pricing the check)."""
    level = cells.bit_length() - 1
    leaves = np.stack([np.full(cells * cells, level), *np.divmod(np.arange(cells * cells), cells),
                       np.zeros(cells * cells, dtype=np.int64)], axis=1).astype(np.int64)
    return bool(feature_split(scene, lights, time, leaves, cells).any())


def check_uniform(scene: Scene, lights: LightTable, time: float, cells: int,
                  max_error_steps: float) -> UniformCheck:
    """Whether every drawn triangle of `vertex:cells=cells` is within max_error_steps (module docstring)."""
    return UniformChecker(scene, lights, time, cells).check(cells, max_error_steps)


def feature_split(scene: Scene, lights: LightTable, time: float, leaves: np.ndarray, grid: int) -> np.ndarray:
    """Leaves holding a light's foot or mirror highlight and larger than the light's height."""
    if not len(lights) or not len(leaves):
        return np.zeros(len(leaves), dtype=bool)
    return np.isin(leaf_keys(leaves), feature_cells(scene, lights, time, leaf_levels(leaves), grid))


def leaf_keys(leaves: np.ndarray) -> np.ndarray:
    """Each leaf (level, x, z) as one int64, as feature_cells gives the cells."""
    return (leaves[:, 0].astype(np.int64) << 40) | (leaves[:, 1].astype(np.int64) << 20) | leaves[:, 2]


def leaf_levels(leaves: np.ndarray) -> np.ndarray:
    """The levels that leaves have, as feature_cells takes them."""
    return np.unique(leaves[:, 0]).astype(np.int64)


def feature_cells(scene: Scene, lights: LightTable, time: float, levels: np.ndarray, grid: int) -> np.ndarray:
    """feature_split's rule as leaf_keys of the cells it splits, at each of `levels` (a mesh's re-check asks
    this of a few moving lights every frame: no pass over the leaves)."""
    if not len(lights) or not len(levels):
        return np.zeros(0, dtype=np.int64)
    x0, y0, z0 = scene.ground.origin
    w, d = scene.ground.size
    positions = lights.positions_at(time)
    height = positions[:, 1] - y0
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    points = [positions[:, [0, 2]]]
    if scene.material.has_highlight and eye[1] > y0:
        # Where the ray from the eye to the light's mirror image meets the plane: the highlight's centre.
        t = (eye[1] - y0) / (eye[1] - y0 + np.maximum(height, 0.0))
        points.append(eye[[0, 2]] + t[:, None] * (positions[:, [0, 2]] - eye[[0, 2]]))
    feet = np.concatenate(points)
    heights = np.concatenate([height] * len(points))
    # clipped before the cast: a light 1e30 away has no int64 cell (numpy warned); -1 and grid are outside
    gx = np.clip(np.floor((feet[:, 0] - x0) / w * grid), -1, grid).astype(np.int64)
    gz = np.clip(np.floor((feet[:, 1] - z0) / d * grid), -1, grid).astype(np.int64)
    inside = (heights > 0.0) & (gx >= 0) & (gx < grid) & (gz >= 0) & (gz < grid)
    gx, gz, heights = gx[inside], gz[inside], heights[inside]
    # Per level that leaves have, the cells at that level holding a point whose light is lower than the cell is wide
    at = levels[:, None]
    steps = grid >> at
    near = max(w, d) * steps / grid > heights[None, :]
    return ((at << 40) | ((gx // steps) << 20) | (gz // steps))[near]


def _balance(levels: np.ndarray, max_depth: int) -> np.ndarray:
    """Split leaves until no leaf touches one two or more levels finer (edges and corners)."""
    grid = 1 << max_depth
    while True:
        padded = np.pad(levels, 1, mode="edge")
        around = np.max([padded[1 + dx:1 + dx + grid, 1 + dz:1 + dz + grid]
                         for dx in (-1, 0, 1) for dz in (-1, 0, 1)], axis=0)
        changed = False
        for level in range(max_depth - 1):
            n, step = 1 << level, grid >> level
            block_level = levels.reshape(n, step, n, step)[:, 0, :, 0]
            block_around = around.reshape(n, step, n, step).max(axis=(1, 3))
            split = (block_level == level) & (block_around >= level + 2)
            if split.any():
                expanded = np.repeat(np.repeat(split, step, axis=0), step, axis=1)
                levels[expanded & (levels == level)] = level + 1
                changed = True
        if not changed:
            return levels


def _leaves(levels: np.ndarray, max_depth: int) -> np.ndarray:
    """The leaves as rows (level, i, j, fan pattern): bit e set where edge e (x0, z1, x1, z0 sides) meets
    finer leaves, so the leaf is a fan through that edge's midpoint."""
    grid = 1 << max_depth
    rows = []
    for level in range(max_depth + 1):
        step = grid >> level
        # Leaves are aligned blocks: the block is a leaf of this level where its first finest cell says so.
        i, j = np.nonzero(levels[::step, ::step] == level)
        if not len(i):
            continue
        x0, z0, x1, z1 = i * step, j * step, (i + 1) * step, (j + 1) * step

        def finer(x: np.ndarray, z: np.ndarray, level: int = level) -> np.ndarray:
            inside = (x >= 0) & (x < grid) & (z >= 0) & (z < grid)
            return inside & (levels[np.clip(x, 0, grid - 1), np.clip(z, 0, grid - 1)] > level)

        pattern = np.zeros(len(i), dtype=np.int64)
        if step > 1:  # with step 1 there is no finer neighbour
            for bit, present in enumerate((finer(x0 - 1, z0), finer(x0, z1), finer(x1, z0), finer(x0, z0 - 1))):
                pattern |= present.astype(np.int64) << bit
        rows.append(np.stack([np.full(len(i), level), i, j, pattern], axis=1))
    return np.concatenate(rows).astype(np.int64) if rows else np.zeros((0, 4), dtype=np.int64)


def _leaf_triangles(leaves: np.ndarray, grid: int) -> tuple[np.ndarray, np.ndarray]:
    """The drawn triangles (t x 3 x 2 vertex coordinates in finest cells, wound as ground_mesh_data) and the
    leaf each belongs to."""
    step = grid >> leaves[:, 0]
    x0, z0 = leaves[:, 1] * step, leaves[:, 2] * step
    x1, z1, half = x0 + step, z0 + step, step // 2
    pattern = leaves[:, 3]
    a, b, c, d = (x0, z0), (x1, z0), (x0, z1), (x1, z1)
    centre = (x0 + half, z0 + half)
    mids = ((x0, z0 + half), (x0 + half, z1), (x1, z0 + half), (x0 + half, z0))
    plain = pattern == 0
    pieces: list[tuple[tuple, tuple, tuple, np.ndarray]] = [(a, c, b, plain), (b, c, d, plain)]
    # A fan: the boundary clockwise in (x, z), as (a, c, b) runs: a -> c -> d -> b, with the edges' midpoints.
    for bit, ((p, q), mid) in enumerate(zip(((a, c), (c, d), (d, b), (b, a)), mids, strict=True)):
        present = (pattern >> bit) & 1 == 1
        one, two = ~plain & ~present, ~plain & present
        pieces += [(centre, p, q, one), (centre, p, mid, two), (centre, mid, q, two)]
    triangles, owner = [], []
    for p, q, r, where in pieces:
        triangles.append(np.stack([np.stack(v, axis=1)[where] for v in (p, q, r)], axis=1))
        owner.append(np.nonzero(where)[0])
    return np.concatenate(triangles), np.concatenate(owner)


def _morton(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Interleaved bits of x and z (up to 16 each): neighbours on the ground are near in this order."""
    def spread(v: np.ndarray) -> np.ndarray:
        v = v.astype(np.int64) & 0xFFFF
        for shift, mask in ((8, 0x00FF00FF), (4, 0x0F0F0F0F), (2, 0x33333333), (1, 0x55555555)):
            v = (v | (v << shift)) & mask
        return v
    return spread(x) | (spread(z) << 1)


def draw_order(triangles: np.ndarray) -> np.ndarray:
    """The triangles in Morton order of their centroids: llvmpipe shades a vertex once while it is in its small
    cache of recent indices, and this order keeps a vertex's triangles close (the adaptive mesh drew 23% faster
    than in the quadtree's order on random-2, about what its vertex shading costs)."""
    centroid = triangles.sum(axis=1) // 3
    return triangles[np.argsort(_morton(centroid[:, 0], centroid[:, 1]), kind="stable")]


def _mesh_data(triangles: np.ndarray, grid: int, size: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices numbered in the order the triangles first use them (so that a vertex's uses are close)."""
    keys = triangles[..., 0].astype(np.int64) * (grid + 1) + triangles[..., 1]
    _, first, inverse = np.unique(keys.ravel(), return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    unique = keys.ravel()[np.sort(first)]
    inverse = rank[inverse]
    gx, gz = unique // (grid + 1), unique % (grid + 1)
    vertices = np.zeros((len(unique), 8), dtype=np.float32)
    vertices[:, 0] = gx / grid * size[0]
    vertices[:, 2] = gz / grid * size[1]
    vertices[:, 3] = gx / grid
    vertices[:, 4] = gz / grid
    vertices[:, 6] = 1.0
    return vertices, inverse.astype(np.int32)
