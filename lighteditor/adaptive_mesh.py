"""The ground's mesh for the vertex method, as fine as the lighting needs (numpy, no GL).

A quadtree over the ground: a cell is split where the float64 lighting (lighteditor.reference.total_light,
the texture left out: it is applied per pixel) at its centre, edge midpoints and quarter points differs by
more than E steps from what the drawn triangles interpolate from its corners (at the edge midpoints that is
the bilinear interpolation; inside, the two triangles of lighteditor.gpu.resources.ground_mesh_data). A cell
holding a light's foot or its mirror highlight is split while it is larger than the light's height, so that a
pool of light between the samples is not missed. The tree is then balanced (neighbours differ by at most one
level) and triangulated without cracks: a leaf next to finer leaves is a fan around its centre through their
shared edge midpoints, the others are two triangles.

Where the light changes faster than MAX_DEPTH allows (a highlight narrower than 1/2^MAX_DEPTH of the ground)
or the mesh would pass MAX_LEAVES (then only the worst cells are split), refinement stops there: `met` is
False and `worst_steps` says how far off the samples of the cells left unsplit still are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lighteditor.falloff import STEP_8BIT
from lighteditor.light_table import LightTable
from lighteditor.reference import total_light
from lighteditor.scene import Scene

MAX_DEPTH = 9  # at most 512 x 512 cells
MAX_LEAVES = 16_384
MIN_DEPTH = 2  # the first test is on 4 x 4 cells, so a light's pool is not missed from the corners alone
# Sample points inside a unit cell (u along x, v along z): centre, edge midpoints, quarter points.
SAMPLES = np.array([(0.5, 0.5), (0.5, 0.0), (0.0, 0.5), (1.0, 0.5), (0.5, 1.0),
                    (0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)])


@dataclass(frozen=True, slots=True)
class AdaptiveMesh:
    vertices: np.ndarray  # k x 8 float32: Position (ground-local), TexCoord, Normal, as ground_mesh_data
    indices: np.ndarray  # int32 triangles, counter-clockwise seen from +y
    leaves: int
    depth: int  # the finest level used
    worst_steps: float  # largest sample error of the leaves that were tested, in 8-bit steps
    met: bool  # every tested leaf is within max_error at its samples

    @property
    def vertex_count(self) -> int:
        return len(self.vertices)


def _interpolated(corners: np.ndarray) -> np.ndarray:
    """What the triangles (a, c, b), (b, c, d) of a cell interpolate at SAMPLES; corners: m x 4 x 3 (a b c d)."""
    a, b, c, d = (corners[:, i] for i in range(4))
    u, v = SAMPLES[:, 0][None, :, None], SAMPLES[:, 1][None, :, None]
    first = a[:, None] + u * (b - a)[:, None] + v * (c - a)[:, None]
    second = d[:, None] + (1 - u) * (c - d)[:, None] + (1 - v) * (b - d)[:, None]
    return np.where((u + v <= 1.0), first, second)


class _Lighting:
    """The float64 lighting at grid points of the finest level, each point evaluated once (a dense cache)."""

    def __init__(self, scene: Scene, lights: LightTable, time: float, grid: int) -> None:
        self.scene, self.lights, self.time, self.grid = scene, lights, time, grid
        self.values = np.zeros((grid + 1, grid + 1, 3))
        self.known = np.zeros((grid + 1, grid + 1), dtype=bool)

    def at(self, gx: np.ndarray, gz: np.ndarray) -> np.ndarray:
        """Light (not textured) at grid points given as integer arrays of any shape: shape + (3,)."""
        missing = ~self.known[gx, gz]
        if missing.any():
            keys = np.unique(gx[missing] * (self.grid + 1) + gz[missing])
            mx, mz = keys // (self.grid + 1), keys % (self.grid + 1)
            x0, y0, z0 = self.scene.ground.origin
            w, d = self.scene.ground.size
            points = np.stack([x0 + mx / self.grid * w, np.full(len(keys), y0), z0 + mz / self.grid * d], axis=1)
            self.values[mx, mz] = total_light(self.scene, points, self.time, self.lights)
            self.known[mx, mz] = True
        return self.values[gx, gz]


def _feature_split(scene: Scene, lights: LightTable, time: float, cells: np.ndarray, level: int) -> np.ndarray:
    """Cells (m x 2, at `level`) holding a light's foot or mirror highlight and larger than the light's height."""
    if not len(lights) or not len(cells):
        return np.zeros(len(cells), dtype=bool)
    x0, y0, z0 = scene.ground.origin
    w, d = scene.ground.size
    positions = lights.positions_at(time)
    height = positions[:, 1] - y0
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    points = [positions[:, [0, 2]]]
    if scene.material.specular_intensity > 0.0 and eye[1] > y0:
        # Where the ray from the eye to the light's mirror image meets the plane: the highlight's centre.
        t = (eye[1] - y0) / (eye[1] - y0 + np.maximum(height, 0.0))
        points.append(eye[[0, 2]] + t[:, None] * (positions[:, [0, 2]] - eye[[0, 2]]))
    n = 1 << level
    size = max(w, d) / n
    split = np.zeros(len(cells), dtype=bool)
    lookup = {(int(i), int(j)): k for k, (i, j) in enumerate(cells)}
    for foot in points:
        near = (height > 0.0) & (size > height)
        i = np.floor((foot[:, 0] - x0) / w * n).astype(np.int64)
        j = np.floor((foot[:, 1] - z0) / d * n).astype(np.int64)
        for a, b in zip(i[near].tolist(), j[near].tolist(), strict=True):
            k = lookup.get((a, b))
            if k is not None:
                split[k] = True
    return split


def build_mesh(scene: Scene, lights: LightTable, time: float, max_error_steps: float,
               max_depth: int = MAX_DEPTH, max_leaves: int = MAX_LEAVES) -> AdaptiveMesh:
    grid = 1 << max_depth
    lighting = _Lighting(scene, lights, time, grid)
    limit = max_error_steps * STEP_8BIT
    leaves: list[tuple[int, np.ndarray]] = []  # (level, m x 2 cell indices)
    cells = np.stack(np.meshgrid(np.arange(1 << MIN_DEPTH), np.arange(1 << MIN_DEPTH), indexing="ij"),
                     axis=-1).reshape(-1, 2)
    level = min(MIN_DEPTH, max_depth)
    cells = cells[(cells < (1 << level)).all(axis=1)]
    worst = 0.0
    met = True
    count = 0
    while True:
        step = grid >> level
        error = _cell_errors(lighting, cells, step)
        too_far = error > limit
        split = too_far | _feature_split(scene, lights, time, cells, level)
        room = (max_leaves - count - len(cells)) // 3  # each split adds three leaves
        if level == max_depth or room <= 0:
            leaves.append((level, cells))
            worst = max(worst, float(error.max(initial=0.0)))
            met = met and not too_far.any()
            break
        if split.sum() > room:  # at the cap: split the worst cells only, the others stay as they are
            split &= error >= np.sort(error[split])[-room]
            met = met and not (too_far & ~split).any()
        keep = cells[~split]
        leaves.append((level, keep))
        count += len(keep)
        worst = max(worst, float(error[~split].max(initial=0.0)))
        cells = (cells[split][:, None, :] * 2 + np.array([(0, 0), (1, 0), (0, 1), (1, 1)])[None]).reshape(-1, 2)
        level += 1
        if not len(cells):
            break
    levels = _balance(_level_map(leaves, max_depth), max_depth)
    vertices, indices, leaf_count = _triangulate(levels, max_depth, scene.ground.size)
    return AdaptiveMesh(vertices, indices, leaf_count, int(levels.max(initial=0)), worst / STEP_8BIT, met)


def _cell_errors(lighting: _Lighting, cells: np.ndarray, step: int) -> np.ndarray:
    """Per cell, the largest channel difference between the lighting and the triangles at the samples."""
    gx0, gz0 = cells[:, 0] * step, cells[:, 1] * step
    corners = lighting.at(np.stack([gx0, gx0 + step, gx0, gx0 + step], axis=1),
                          np.stack([gz0, gz0, gz0 + step, gz0 + step], axis=1))  # a b c d
    sx = gx0[:, None] + (SAMPLES[None, :, 0] * step).astype(np.int64)
    sz = gz0[:, None] + (SAMPLES[None, :, 1] * step).astype(np.int64)
    exact = lighting.at(sx, sz)
    return np.abs(exact - _interpolated(corners)).max(axis=(1, 2))


def _level_map(leaves: list[tuple[int, np.ndarray]], max_depth: int) -> np.ndarray:
    """The level of the leaf over each finest cell (grid x grid int8; index [x, z])."""
    grid = 1 << max_depth
    levels = np.zeros((grid, grid), dtype=np.int8)
    for level, cells in leaves:
        step = grid >> level
        for i, j in cells.tolist():
            levels[i * step:(i + 1) * step, j * step:(j + 1) * step] = level
    return levels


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


def _triangulate(levels: np.ndarray, max_depth: int,
                 size: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, int]:
    grid = 1 << max_depth
    triangles = []
    leaf_count = 0
    for level in range(max_depth + 1):
        step = grid >> level
        # Leaves are aligned blocks: the block is a leaf of this level where its first finest cell says so.
        i, j = np.nonzero(levels[::step, ::step] == level)
        if not len(i):
            continue
        leaf_count += len(i)
        x0, z0, x1, z1 = i * step, j * step, (i + 1) * step, (j + 1) * step
        half = step // 2
        a, b, c, d = (x0, z0), (x1, z0), (x0, z1), (x1, z1)

        def finer(x: np.ndarray, z: np.ndarray, level: int = level) -> np.ndarray:
            inside = (x >= 0) & (x < grid) & (z >= 0) & (z < grid)
            return inside & (levels[np.clip(x, 0, grid - 1), np.clip(z, 0, grid - 1)] > level)

        # Midpoints of edges whose neighbour is finer; with step 1 there is no finer neighbour.
        if step > 1:
            mids = [((x0, z0 + half), finer(x0 - 1, z0)), ((x0 + half, z1), finer(x0, z1)),
                    ((x1, z0 + half), finer(x1, z0)), ((x0 + half, z0), finer(x0, z0 - 1))]
        else:
            mids = []
        fan = np.zeros(len(i), dtype=bool)
        for _, present in mids:
            fan |= present
        plain = ~fan
        # Two triangles (a, c, b), (b, c, d), as ground_mesh_data.
        for p, q, r in ((a, c, b), (b, c, d)):
            triangles.append(np.stack([_key(*p, grid)[plain], _key(*q, grid)[plain], _key(*r, grid)[plain]], 1))
        if fan.any():
            centre = _key(x0 + half, z0 + half, grid)
            # The boundary clockwise in (x, z), as (a, c, b) runs: a -> c -> d -> b, with the edges' midpoints.
            for (p, q), (mid, present) in zip(((a, c), (c, d), (d, b), (b, a)), (mids[0], mids[1], mids[2],
                                                                                   mids[3]), strict=True):
                pk, qk, mk = _key(*p, grid), _key(*q, grid), _key(*mid, grid)
                one = fan & ~present
                two = fan & present
                triangles.append(np.stack([centre[one], pk[one], qk[one]], 1))
                triangles.append(np.stack([centre[two], pk[two], mk[two]], 1))
                triangles.append(np.stack([centre[two], mk[two], qk[two]], 1))
    all_triangles = np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)
    unique, inverse = np.unique(all_triangles.ravel(), return_inverse=True)
    gx, gz = unique // (grid + 1), unique % (grid + 1)
    vertices = np.zeros((len(unique), 8), dtype=np.float32)
    vertices[:, 0] = gx / grid * size[0]
    vertices[:, 2] = gz / grid * size[1]
    vertices[:, 3] = gx / grid
    vertices[:, 4] = gz / grid
    vertices[:, 6] = 1.0
    return vertices, inverse.astype(np.int32), leaf_count


def _key(x: np.ndarray, z: np.ndarray, grid: int) -> np.ndarray:
    return np.asarray(x, dtype=np.int64) * (grid + 1) + np.asarray(z, dtype=np.int64)
