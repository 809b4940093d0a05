"""What the editor's inspect views show, computed from the real data (numpy; no GL, no UI).

- lights per pixel: how many point lights each pixel evaluates under a method, from what that method used:
  forward (and vertex, per vertex) every lit light wherever there is ground; culled its tile lists
  (culling.TileBins, as the shader reads them); deferred its full-screen lights plus each light volume
  whose back faces pass the depth test there (the same icosahedra and test as gpu/deferred.py);
- error: per-pixel difference in 8-bit steps between a picture and the float64 reference;
- compare: two pictures as a wipe, side by side or their per-pixel difference;
- probe: the float64 reference at one pixel, split into the sun's part and each point light's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lighteditor.maths.reference import ground_hits, ground_hits_at, light_parts, pixel_rays, sample_linear
from lighteditor.scene.camera import view_basis
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.scene.textures import ground_image

# ------------------------------------------------------------------------------------------ lights per pixel


def lights_everywhere(scene: Scene, size: tuple[int, int], count: int) -> np.ndarray:
    """H x W: `count` on every ground pixel (forward evaluates every lit light there), 0 elsewhere."""
    return np.where(ground_hits(scene, size).mask, count, 0).astype(np.int32)


def volume_coverage(scene: Scene, size: tuple[int, int], centres: np.ndarray, radii: np.ndarray,
                    vertices: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """H x W: how many of the convex volumes (unit polyhedron `vertices`/`indices` scaled by `radii` around
    `centres`, world coordinates) shade each ground pixel in a back-face pass with depth test >=: the ray
    through the pixel centre meets the volume and leaves it no nearer than the ground."""
    hits = ground_hits(scene, size)
    counts = np.zeros(hits.mask.shape, dtype=np.int32)
    if not len(centres) or not hits.mask.any():
        return counts
    rows, columns = np.nonzero(hits.mask)
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    dirs = pixel_rays(scene, size, columns, rows)  # k x 3, unit along the view direction
    ground_depth = (hits.points - eye) @ view_basis(scene.camera).forward
    a, b, c = (vertices[indices[n::3]].astype(np.float64) for n in range(3))
    normals = np.cross(b - a, c - a)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    offsets = np.einsum("ij,ij->i", a, normals)  # each face plane: n . p = offset (unit volume)
    facing = dirs @ normals.T  # k x faces
    for centre, radius in zip(np.asarray(centres, dtype=np.float64), np.asarray(radii, dtype=np.float64),
                              strict=True):
        start = (eye - centre) @ normals.T  # faces
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (offsets * radius - start)[None, :] / facing
        leave = np.where(facing > 0, t, np.inf).min(axis=1)
        enter = np.where(facing < 0, t, -np.inf).max(axis=1)
        counts[rows, columns] += (enter <= leave) & (leave >= ground_depth)
    return counts


# ------------------------------------------------------------------------------------------ error


@dataclass(frozen=True, slots=True)
class ErrorMap:
    steps: np.ndarray  # H x W: the largest channel's |picture - reference| in 8-bit steps, 0 off the ground
    mask: np.ndarray  # H x W: ground pixels (those compared)
    worst: int
    worst_pixel: tuple[int, int] | None  # (column, row) of the worst pixel, row 0 at the top
    rmse: float  # over the ground pixels' channels, in steps


def error_map(picture: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> ErrorMap:
    """Compare an 8-bit picture with the float64 reference (as an 8-bit target would store it) on `mask`."""
    expected = np.rint(np.clip(reference, 0.0, 1.0) * 255.0)
    difference = np.abs(picture.astype(np.float64) - expected)
    steps = np.where(mask, difference.max(axis=2), 0.0).astype(np.int32)
    if not mask.any():
        return ErrorMap(steps, mask, 0, None, 0.0)
    worst_index = int(np.argmax(steps))
    row, column = divmod(worst_index, steps.shape[1])
    rmse = float(np.sqrt(np.mean(difference[mask] ** 2)))
    return ErrorMap(steps, mask, int(steps[row, column]), (column, row), rmse)


def difference_stats(a: np.ndarray, b: np.ndarray) -> tuple[float, int]:
    """(RMSE, worst) in 8-bit steps between two 8-bit pictures of one size, over every channel."""
    difference = a.astype(np.float64) - b.astype(np.float64)
    return float(np.sqrt(np.mean(difference ** 2))), int(np.abs(difference).max(initial=0))


def hottest(values: np.ndarray) -> tuple[int, tuple[int, int]]:
    """The largest of an H x W map (0 for an empty one) and its first pixel (column, row), row 0 at the top."""
    row, column = np.unravel_index(int(np.argmax(values)), values.shape)
    return int(values.max(initial=0)), (int(column), int(row))


# ------------------------------------------------------------------------------------------ compare


def difference_steps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """H x W: the largest channel's |A - B| in 8-bit steps, between two 8-bit pictures of one size."""
    return np.abs(a.astype(np.int32) - b.astype(np.int32)).max(axis=2)


def wipe(a: np.ndarray, b: np.ndarray, fraction: float) -> np.ndarray:
    """A left of `fraction` of the width, B right of it."""
    split = round(fraction * a.shape[1])
    return np.concatenate([a[:, :split], b[:, split:]], axis=1)


def side_by_side(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A and B each at half scale (the view's own aspect), side by side, centred in the view's height."""
    height, width = a.shape[:2]
    half_h, half_w = max(1, height // 2), max(1, width // 2)
    out = np.zeros((height, 2 * half_w, 3), np.uint8)
    top = (height - half_h) // 2
    for k, picture in enumerate((a, b)):
        crop = picture[:2 * half_h, :2 * half_w].astype(np.uint16)
        if crop.shape[0] >= 2 and crop.shape[1] >= 2:
            small = (crop[0::2, 0::2] + crop[1::2, 0::2] + crop[0::2, 1::2] + crop[1::2, 1::2] + 2) // 4
        else:
            small = crop[:half_h, :half_w]
        out[top:top + small.shape[0], k * half_w:k * half_w + small.shape[1]] = small
    return out


# ------------------------------------------------------------------------------------------ probe


@dataclass(frozen=True, slots=True)
class LightShare:
    index: int  # in scene.point_lights
    name: str
    color: tuple[float, float, float]
    value: np.ndarray  # linear RGB this light adds to the pixel (texture included)
    share: float  # of the pixel's total light, by the sum of channels


@dataclass(frozen=True, slots=True)
class Probe:
    pixel: tuple[int, int]
    point: np.ndarray  # world position on the ground
    final: np.ndarray  # linear RGB, unclamped
    final_8bit: tuple[int, int, int]
    sun: np.ndarray  # the sun's part (texture included)
    sun_share: float
    lights: list[LightShare]  # the largest first


def probe(scene: Scene, size: tuple[int, int], pixel: tuple[int, int], time: float = 0.0,
          lights: LightTable | None = None, top: int = 5) -> Probe | None:
    """The float64 reference at one pixel (column, row from the top): None where it sees no ground."""
    column, row = pixel
    hits = ground_hits_at(scene, size, np.array([column]), np.array([row]))
    if not hits.mask.any():
        return None
    table = LightTable.from_scene(scene) if lights is None else lights
    texel = sample_linear(ground_image(scene.ground), hits.uv)[0]
    parts = [part[0] * texel for part in light_parts(scene, hits.points, time, table)]
    final = np.sum(parts, axis=0)
    total = max(float(final.sum()), 1e-300)
    order = sorted(range(1, len(parts)), key=lambda i: -float(parts[i].sum()))[:top]
    shares = []
    for i in order:
        light = scene.point_lights[int(table.index[i - 1])]
        shares.append(LightShare(int(table.index[i - 1]), light.name, light.color, parts[i],
                                 float(parts[i].sum()) / total))
    final_8bit = tuple(int(v) for v in np.rint(np.clip(final, 0.0, 1.0) * 255.0))
    return Probe(pixel, hits.points[0], final, final_8bit, parts[0],  # type: ignore[arg-type]
                 float(parts[0].sum()) / total, shares)


# ------------------------------------------------------------------------------------------ colour maps


def heat_colours(values: np.ndarray, top: float) -> np.ndarray:
    """H x W x 3 uint8: 0 black, then blue, green, yellow, red, white at `top` (a colour bar uses the same)."""
    stops = np.array([[0, 0, 0], [40, 60, 200], [40, 190, 80], [240, 220, 40], [230, 50, 30], [255, 255, 255]],
                     dtype=np.float64)
    t = np.clip(np.asarray(values, dtype=np.float64) / max(top, 1e-12), 0.0, 1.0) * (len(stops) - 1)
    low = np.minimum(np.floor(t).astype(int), len(stops) - 2)
    fraction = (t - low)[..., None]
    return np.rint(stops[low] * (1 - fraction) + stops[low + 1] * fraction).astype(np.uint8)
