"""Which point lights can reach which pixels: the binning behind the culled and deferred methods (numpy, no GL).

A light adds less than eps to every channel beyond its effective radius r (falloff.effective_radius; the
texture, diffuse and specular factors are all at most 1). On the ground plane its reach is therefore a disc,
the sphere of radius r cut by the plane. The disc's bounding square, cut to the ground's rectangle, is clipped
against the near plane and projected: the pixel rectangle around the result holds every pixel the light can
reach. Lights whose rectangle misses the screen, or whose disc misses the ground, reach no visible pixel and
are dropped. Binning then keeps a (light, tile) pair only where the disc meets the box around the tile's own
footprint on the ground plane. Everything is vectorised over lights and pairs; nothing loops in Python.

Coordinates are the frame's (camera-relative by default): `view_projection` maps them to clip space.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

PIXEL_MARGIN = 1.0
"""Pixels added around each projected bound: the GPU interpolates positions in float32."""
SUBPIXEL_BITS = 8
"""The rasterizer's subpixel precision the bins assume (GL_SUBPIXEL_BITS: 8 on llvmpipe and NVIDIA's drivers; GL
asks for 4 at least). Renderer widens CENTRE_MARGIN for a context that reports fewer (fit_centre_margin)."""
CENTRE_MARGIN = 2.0 ** -SUBPIXEL_BITS
"""Pixels added around the pixels' centres where a tile's ground box is that of the points its pixels shade
(tile_edges with centre_margin). A rasterizer snaps the vertices to a grid of 2^-GL_SUBPIXEL_BITS pixels and
interpolates over the snapped triangle, so a fragment gets the position the exact triangle has within half a
step (per axis) of its pixel's centre; a whole step covers that twice, and float32's interpolation (about 1e-4
of a pixel, vertices of up to a few hundred units camera-relative) besides (docs/light-tree.md)."""


WORLD_ROUNDING = 8.0 * 2.0**-24
"""Every ground box (budget.ground_footprints) is widened on the ground by this times the largest coordinate of
the ground's points (its farthest corner from the frame's origin: the eye, camera-relative): the point a fragment
shades is off by the float32 rounding of its vertex (the mesh's position, gWorld's translation, their sum: three
half-steps of 2^-23 of the coordinates) and of the interpolation (a few steps more), in world units, which no
margin in pixels covers where a pixel's ground is small (a low eye, a large ground). Measured on llvmpipe: 1.7e-4
units on a 16,000-unit ground seen from 24 up, a quarter of 2^-24 of that corner's distance
(tests/test_bilinear_far.py reads back where fragments are shaded). Not enough under grazing views of far larger
grounds, nor with camera_relative=false far from the origin (docs/light-tree.md: where the argument stops)."""
_fit_lock = threading.Lock()  # the editor's window and its workers' contexts fit on their own threads


def fit_centre_margin(subpixel_bits: int) -> None:
    """Widen CENTRE_MARGIN to a GL's subpixel grid where it is coarser than SUBPIXEL_BITS (at least GL's 4 bits
    assumed): a process's bins then hold on every context it draws with. Never narrowed: finer grids than 1/256
    of a pixel would bring the margin near float32's rounding. A binning reads the margin once (budget_bins)."""
    global CENTRE_MARGIN
    with _fit_lock:
        CENTRE_MARGIN = max(CENTRE_MARGIN, 2.0 ** -min(max(int(subpixel_bits), 4), SUBPIXEL_BITS))


@dataclass(frozen=True, slots=True)
class ScreenBounds:
    """Per light, a pixel rectangle (x right, y up from the bottom row, as gl_FragCoord) it cannot leave."""

    low: np.ndarray  # n x 2, float pixels
    high: np.ndarray  # n x 2
    visible: np.ndarray  # n bool: the light reaches some visible ground
    disc_centre: np.ndarray  # n x 2: (x, z) of the light's foot on the ground plane
    disc_radius: np.ndarray  # n: radius of its reach on the plane


def ground_reach(positions: np.ndarray, radii: np.ndarray, ground_origin: np.ndarray,
                 ground_size: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per light: the box (x0, z0, x1, z1) of its disc cut to the ground, whether that is not empty, the disc radius."""
    height = positions[:, 1] - ground_origin[1]
    with np.errstate(invalid="ignore"):  # inf - inf cannot happen: heights are finite
        disc2 = radii * radii - height * height
    reaches = disc2 > 0.0
    disc = np.sqrt(np.maximum(disc2, 0.0))
    x0 = np.maximum(positions[:, 0] - disc, ground_origin[0])
    x1 = np.minimum(positions[:, 0] + disc, ground_origin[0] + ground_size[0])
    z0 = np.maximum(positions[:, 2] - disc, ground_origin[2])
    z1 = np.minimum(positions[:, 2] + disc, ground_origin[2] + ground_size[1])
    return np.stack([x0, z0, x1, z1], axis=1), reaches & (x0 <= x1) & (z0 <= z1), disc


def screen_bounds(view_projection: np.ndarray, ground_origin: np.ndarray, ground_size: tuple[float, float],
                  positions: np.ndarray, radii: np.ndarray, size: tuple[int, int]) -> ScreenBounds:
    """Where each light can reach the visible ground, as a conservative pixel rectangle."""
    n = len(positions)
    width, height = size
    box, on_ground, disc = ground_reach(positions, radii, np.asarray(ground_origin, dtype=np.float64), ground_size)
    # The box's corners, in order around it, on the plane: n x 4 x 4 homogeneous points.
    corners = np.ones((n, 4, 4))
    corners[:, :, 0] = box[:, [0, 2, 2, 0]]
    corners[:, :, 1] = ground_origin[1]
    corners[:, :, 2] = box[:, [1, 1, 3, 3]]
    clip = corners @ view_projection.T
    # Sutherland-Hodgman against the near plane (z + w >= 0), keeping only what the bound needs: the corners
    # in front, and the points where an edge crosses the plane.
    near = clip[:, :, 2] + clip[:, :, 3]
    following = np.roll(clip, -1, axis=1)
    near_following = np.roll(near, -1, axis=1)
    inside = near >= 0.0
    crosses = inside != (near_following >= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crosses, near / (near - near_following), 0.0)
    crossing = clip + t[:, :, None] * (following - clip)
    points = np.concatenate([clip, crossing], axis=1)  # n x 8 x 4
    valid = np.concatenate([inside, crosses], axis=1) & on_ground[:, None]
    w = np.where(valid, points[:, :, 3], 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        pixel_x = (points[:, :, 0] / w + 1.0) * 0.5 * width
        pixel_y = (points[:, :, 1] / w + 1.0) * 0.5 * height
    low = np.stack([np.where(valid, pixel_x, np.inf).min(axis=1), np.where(valid, pixel_y, np.inf).min(axis=1)], 1)
    high = np.stack([np.where(valid, pixel_x, -np.inf).max(axis=1),
                     np.where(valid, pixel_y, -np.inf).max(axis=1)], 1)
    low -= PIXEL_MARGIN
    high += PIXEL_MARGIN
    visible = (valid.any(axis=1) & (high[:, 0] >= 0.0) & (low[:, 0] <= width)
               & (high[:, 1] >= 0.0) & (low[:, 1] <= height))
    return ScreenBounds(low, high, visible, positions[:, [0, 2]], disc)


@dataclass(frozen=True, slots=True)
class TileBins:
    """Per screen tile, the lights that can reach it, as the TILED_LIGHTS branch of lighting.fs reads them.

    `indices` lists the lights reaching every tile first (`global_count` of them, evaluated at every pixel),
    then each tile's own lights; `ranges[row, column]` is (first, count) into `indices` for that tile, row 0
    at the bottom of the screen as gl_FragCoord counts. Under a budget the last `plain[row, column]` of a
    tile's lights are evaluated without their highlight (lighteditor.maths.budget); None: every light with it.
    """

    tile: int
    ranges: np.ndarray  # rows x columns x 2, int32
    indices: np.ndarray  # int32 light rows
    global_count: int
    kept: np.ndarray  # bool per light: evaluated somewhere
    plain: np.ndarray | None = None  # rows x columns, int32

    def lights_per_pixel(self, size: tuple[int, int]) -> np.ndarray:
        """H x W, top row first (as images are read back): how many lights each pixel evaluates."""
        return self._per_pixel(self.ranges[..., 1], size) + self.global_count

    def plain_per_pixel(self, size: tuple[int, int]) -> np.ndarray:
        """H x W as lights_per_pixel: how many of those each pixel evaluates without their highlight."""
        if self.plain is None:
            return np.zeros((size[1], size[0]), dtype=np.int32)
        return self._per_pixel(self.plain, size)

    def _per_pixel(self, per_tile: np.ndarray, size: tuple[int, int]) -> np.ndarray:
        width, height = size
        rows = (height - 1 - np.arange(height)) // self.tile
        columns = np.arange(width) // self.tile
        return per_tile[rows[:, None], columns[None, :]]


def tiles_for(size: tuple[int, int], tile: int) -> tuple[int, int]:
    return -(-size[0] // tile), -(-size[1] // tile)


def tile_footprints(view_projection: np.ndarray, plane_y: float, size: tuple[int, int],
                    tile: int) -> tuple[np.ndarray, np.ndarray]:
    """Per tile, the box (x0, z0, x1, z1) of the ground plane it sees (rows x columns x 4), and whether it is bounded.

    The tile is widened by PIXEL_MARGIN first. Its four corner rays meet the plane in a convex quadrilateral
    holding every ground point the tile shows, if all four meet it ahead of the near plane; otherwise (a tile
    over the horizon, or the eye below the plane) the footprint is unbounded and the tile keeps every candidate.
    """
    return _tile_rays(view_projection, plane_y, size, tile)


def edge_reach(view_projection: np.ndarray, ground_origin: np.ndarray, ground_size: tuple[float, float],
               size: tuple[int, int], snap: float) -> float:
    """How far beyond the ground's rectangle a fragment may be shaded: a rasterizer decides coverage on the snapped
    vertices but may interpolate at the exact pixel centre, so a pixel whose centre lies up to half a subpixel
    step (snap / 2) outside the rectangle's projection is shaded at the plane point under it. A screen move of
    one pixel moves a plane point at distance d from an eye h above the plane by at most d^2 / (f h) (f the
    focal length in pixels), largest at the rectangle's farthest corner: snap times that (twice the half-step).
    inf with the eye on the plane."""
    view_projection = np.asarray(view_projection, dtype=np.float64)
    # the eye: where clip x, y and w vanish; f: |row y| / |row w| of a rigid view under a perspective projection
    eye = np.linalg.solve(view_projection[[0, 1, 3], :3], -view_projection[[0, 1, 3], 3])
    focal = np.linalg.norm(view_projection[1, :3]) / np.linalg.norm(view_projection[3, :3]) * size[1] / 2.0
    height = abs(float(eye[1] - ground_origin[1]))
    xs = (ground_origin[0], ground_origin[0] + ground_size[0])
    zs = (ground_origin[2], ground_origin[2] + ground_size[1])
    farthest = max(float(np.hypot(np.hypot(x - eye[0], z - eye[2]), height)) for x in xs for z in zs)
    if not height > 0.0 or not focal > 0.0:
        return float("inf")
    return snap * farthest * farthest / (focal * height)


def tile_edges(size: tuple[int, int], tile: int,
               centre_margin: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per column and per row of tiles widened by PIXEL_MARGIN, its two edges in normalised device coordinates
    (columns x 2, rows x 2; rows from the bottom, as gl_FragCoord). With centre_margin (CENTRE_MARGIN as read
    once by the binning): the edges of the tile's pixels' centres widened by that instead (what its fragments
    shade: a small tile towards the horizon sees a strip of the ground a few pixels deep, not three more)."""
    columns, rows = tiles_for(size, tile)
    width, height = size
    margin = (np.array([0.5 - centre_margin, tile - 0.5 + centre_margin]) if centre_margin is not None
              else np.array([-PIXEL_MARGIN, tile + PIXEL_MARGIN]))
    x = np.arange(columns)[:, None] * tile + margin[None, :]
    y = np.arange(rows)[:, None] * tile + margin[None, :]
    return 2.0 * x / width - 1.0, 2.0 * y / height - 1.0


def tile_corners(view_projection: np.ndarray, size: tuple[int, int], tile: int) -> np.ndarray:
    """Per tile widened by PIXEL_MARGIN (tile_edges), its frustum's corners: rows x columns x 2 (y) x 2 (x) x 2
    (near, far) x 3."""
    x_ndc, y_ndc = tile_edges(size, tile)
    rows, columns = len(y_ndc), len(x_ndc)
    ndc = np.empty((rows, columns, 2, 2, 2, 4))  # row, column, corner y, corner x, near/far, xyzw
    ndc[..., 0] = x_ndc[None, :, None, :, None]
    ndc[..., 1] = y_ndc[:, None, :, None, None]
    ndc[..., 2] = np.array([-1.0, 1.0])  # the corner's points on the near and far planes
    ndc[..., 3] = 1.0
    points = ndc @ np.linalg.inv(view_projection).T
    # w rounds to 0 where float64 cannot unproject a plane (far/near past ~1e16: the far one, camera-relative):
    # the corner is then not finite, and the callers treat such a tile as seeing any of the ground.
    with np.errstate(divide="ignore", invalid="ignore"):
        return points[..., :3] / points[..., 3:]


def _tile_rays(view_projection: np.ndarray, plane_y: float, size: tuple[int, int],
               tile: int) -> tuple[np.ndarray, np.ndarray]:
    """tile_footprints' box and whether it is bounded."""
    columns, rows = tiles_for(size, tile)
    points = tile_corners(view_projection, size, tile)
    start, direction = points[..., 0, :], points[..., 1, :] - points[..., 0, :]
    with np.errstate(divide="ignore", invalid="ignore"):  # a ray along the plane, or a corner not finite
        t = (plane_y - start[..., 1]) / direction[..., 1]
        hits = (start + t[..., None] * direction).reshape(rows, columns, 4, 3)
    # a hit that is not finite (t infinite or NaN, or a far corner float64 cannot unproject: t = 0 times inf)
    # bounds nothing; nor does one behind the ray's start
    bounded = ((t >= 0.0).reshape(rows, columns, 4) & np.isfinite(hits).all(axis=-1)).all(axis=-1)
    box = np.concatenate([hits[..., [0, 2]].min(axis=2), hits[..., [0, 2]].max(axis=2)], axis=-1)
    return box, bounded


def bin_lights(bounds: ScreenBounds, size: tuple[int, int], tile: int,
               view_projection: np.ndarray | None = None, plane_y: float = 0.0) -> TileBins:
    """Expand each visible light's pixel rectangle into the tiles it covers and sort the pairs by tile.

    With `view_projection`, a (light, tile) pair is kept only where the light's disc meets the box around
    the tile's footprint on the plane y = plane_y (tile_footprints): most of the rectangle's corners go.
    """
    columns, rows = tiles_for(size, tile)
    lo = np.floor(np.nan_to_num(bounds.low, neginf=-1.0, posinf=-1.0) / tile)
    hi = np.floor(np.nan_to_num(bounds.high, neginf=-1.0, posinf=float(max(size))) / tile)
    lo = np.clip(lo, 0, [columns - 1, rows - 1]).astype(np.int64)
    hi = np.clip(hi, 0, [columns - 1, rows - 1]).astype(np.int64)
    visible = bounds.visible
    everywhere = visible & (lo == 0).all(axis=1) & (hi == [columns - 1, rows - 1]).all(axis=1)
    local = visible & ~everywhere
    global_rows = np.flatnonzero(everywhere)

    span = hi - lo + 1
    area = np.where(local, span[:, 0] * span[:, 1], 0)
    total = int(area.sum())
    light_of = np.repeat(np.arange(len(area)), area)
    start = np.cumsum(area) - area
    offset = np.arange(total) - np.repeat(start, area)
    span_x = np.repeat(span[:, 0], area)
    tile_x = np.repeat(lo[:, 0], area) + offset % span_x
    tile_y = np.repeat(lo[:, 1], area) + offset // span_x
    if view_projection is not None and total:
        boxes, bounded = tile_footprints(view_projection, plane_y, size, tile)
        flat = tile_y * columns + tile_x
        box = boxes.reshape(-1, 4)[flat]
        centre = bounds.disc_centre[light_of]
        dx = np.maximum(np.maximum(box[:, 0] - centre[:, 0], centre[:, 0] - box[:, 2]), 0.0)
        dz = np.maximum(np.maximum(box[:, 1] - centre[:, 1], centre[:, 1] - box[:, 3]), 0.0)
        keep = (dx * dx + dz * dz <= bounds.disc_radius[light_of] ** 2) | ~bounded.ravel()[flat]
        light_of, tile_x, tile_y = light_of[keep], tile_x[keep], tile_y[keep]
    tile_id = tile_y * columns + tile_x
    order = np.argsort(tile_id, kind="stable")  # stable: lights keep the scene's order within a tile
    counts = np.bincount(tile_id, minlength=columns * rows)
    first = np.cumsum(counts) - counts + len(global_rows)
    ranges = np.stack([first, counts], axis=1).reshape(rows, columns, 2).astype(np.int32)
    indices = np.concatenate([global_rows, light_of[order]]).astype(np.int32)
    kept = np.zeros(len(visible), dtype=bool)
    kept[global_rows] = True
    kept[light_of] = True
    return TileBins(tile, ranges, indices, len(global_rows), kept)
