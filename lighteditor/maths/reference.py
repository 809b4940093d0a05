"""The float64 CPU renderer: the ground truth that every GPU method is held to.

Written from the tutorial's equations, not from the shader: one ray per pixel centre against the
ground plane, then ambient + diffuse + specular per light, the sum times the bilinearly filtered
texture. Defined where the tutorial is not: pow only for a positive base, a light on the surface
shines straight down the normal, and the attenuation is floored (falloff.ATTENUATION_FLOOR).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from lighteditor.scene.camera import view_basis
from lighteditor.scene.falloff import attenuation_factor
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene, normalized
from lighteditor.scene.textures import ground_image

NORMAL = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True, slots=True)
class GroundHits:
    """Where pixel-centre rays meet the visible ground: a mask and, for the masked pixels, points."""

    mask: np.ndarray  # H x W bool
    points: np.ndarray  # k x 3 world positions, in mask order (row-major)
    uv: np.ndarray  # k x 2


def ground_hits(scene: Scene, size: tuple[int, int]) -> GroundHits:
    """Pixels whose centre sees the ground's front face between the near and far planes."""
    width, height = size
    return ground_hits_at(scene, size, np.arange(width)[None, :], np.arange(height)[:, None])


def pixel_rays(scene: Scene, size: tuple[int, int], columns: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """World directions through the centres of pixels (columns, rows broadcast; row 0 at the top), with unit
    length along the view direction, so that the ray parameter is the view depth."""
    width, height = size
    basis = view_basis(scene.camera)
    tan_half = math.tan(math.radians(scene.camera.fov_y) / 2.0)
    ndc_x = (2.0 * (np.asarray(columns) + 0.5) / width - 1.0) * tan_half * width / height
    ndc_y = (1.0 - 2.0 * (np.asarray(rows) + 0.5) / height) * tan_half
    return (basis.forward + ndc_x[..., None] * basis.right + ndc_y[..., None] * basis.up)


def ground_hits_at(scene: Scene, size: tuple[int, int], columns: np.ndarray, rows: np.ndarray) -> GroundHits:
    """ground_hits for the pixels (columns, rows broadcast): the mask has their broadcast shape."""
    cam, ground = scene.camera, scene.ground
    basis = view_basis(cam)
    dirs = pixel_rays(scene, size, columns, rows)
    plane_y = ground.origin[1]
    height_above = basis.eye[1] - plane_y
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = -height_above / dirs[..., 1]
    points = basis.eye + depth[..., None] * dirs
    x0, _, z0 = ground.origin
    w, d = ground.size
    u = (points[..., 0] - x0) / w
    v = (points[..., 2] - z0) / d
    mask = ((height_above > 0.0) & (depth >= cam.near) & (depth <= cam.far)
            & (u >= 0.0) & (u <= 1.0) & (v >= 0.0) & (v <= 1.0))
    return GroundHits(mask, points[mask], np.stack([u[mask], v[mask]], axis=1))


def sample_linear(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """GL_LINEAR with clamp-to-edge and no mipmaps, in float64: k x 3 in 0..1 (the shaders' TextureLinear in
    shaders/texture_linear.glsl is the same formula in float32, not the driver's 8-bit filtering)."""
    texels = image.astype(np.float64) / 255.0
    h, w = texels.shape[:2]
    x = uv[:, 0] * w - 0.5
    y = uv[:, 1] * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    xa, xb = np.clip(x0, 0, w - 1).astype(int), np.clip(x0 + 1, 0, w - 1).astype(int)
    ya, yb = np.clip(y0, 0, h - 1).astype(int), np.clip(y0 + 1, 0, h - 1).astype(int)
    top = texels[ya, xa] * (1 - fx) + texels[ya, xb] * fx
    bottom = texels[yb, xa] * (1 - fx) + texels[yb, xb] * fx
    return top * (1 - fy) + bottom * fy


def _light(color: np.ndarray, ambient: float, diffuse: float, to_surface: np.ndarray,
           to_eye: np.ndarray, specular_intensity: float, specular_power: float) -> np.ndarray:
    """Ambient + diffuse + specular of one light for k points; to_surface is unit, k x 3."""
    diffuse_factor = -(to_surface @ NORMAL)
    lit = diffuse_factor > 0.0
    reflected = to_surface - 2.0 * (to_surface @ NORMAL)[:, None] * NORMAL[None, :]  # GLSL reflect
    reflected /= np.linalg.norm(reflected, axis=1, keepdims=True)
    specular_factor = np.einsum("ij,ij->i", to_eye, reflected)
    shiny = lit & (specular_factor > 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        specular = np.where(shiny, np.power(np.where(shiny, specular_factor, 1.0), specular_power), 0.0)
    strength = ambient + diffuse * np.where(lit, diffuse_factor, 0.0) + specular_intensity * specular
    return strength[:, None] * color[None, :]


def total_light(scene: Scene, points: np.ndarray, time: float,
                lights: LightTable | None = None) -> np.ndarray:
    """Sun plus every lit point light at world points (k x 3): k x 3 in linear units, unclamped."""
    parts = light_parts(scene, points, time, lights)
    total = next(parts)
    for part in parts:
        total += part
    return total


def light_parts(scene: Scene, points: np.ndarray, time: float,
                lights: LightTable | None = None) -> Iterator[np.ndarray]:
    """The sun's light at world points (k x 3), then each lit point light's, in the table's order."""
    material, sun = scene.material, scene.sun
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    to_eye = eye - points
    eye_distance = np.linalg.norm(to_eye, axis=1, keepdims=True)
    # The eye on the surface has no view direction: no highlight there.
    to_eye = np.divide(to_eye, eye_distance, out=np.zeros_like(to_eye), where=eye_distance > 0)
    ks, power = material.specular_intensity, material.specular_power

    sun_dir = np.broadcast_to(np.asarray(normalized(sun.direction)), points.shape)
    yield _light(np.asarray(sun.color), sun.ambient_intensity, sun.diffuse_intensity, sun_dir, to_eye, ks, power)
    table = LightTable.from_scene(scene) if lights is None else lights
    positions = table.positions_at(time)
    for i in range(len(table)):
        offset = points - positions[i]
        distance = np.linalg.norm(offset, axis=1)
        # A light on the surface: take the limit from above, straight down the normal.
        to_surface = np.where(distance[:, None] > 0, offset / np.where(distance > 0, distance, 1)[:, None],
                              -NORMAL[None, :])
        contribution = _light(table.color[i], table.ambient_intensity[i], table.diffuse_intensity[i],
                              to_surface, to_eye, ks, power)
        divisor = attenuation_factor(table.constant[i], table.linear[i], table.exp[i], distance)
        yield contribution / divisor[:, None]


def render_reference(scene: Scene, size: tuple[int, int], time: float = 0.0,
                     image: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(H x W x 3 float64 linear colour, H x W coverage mask); black where no ground is seen."""
    width, height = size
    hits = ground_hits(scene, size)
    texels = ground_image(scene.ground) if image is None else image
    colour = sample_linear(texels, hits.uv) * total_light(scene, hits.points, time)
    out = np.zeros((height, width, 3))
    out[hits.mask] = colour
    return out, hits.mask


def to_8bit(linear: np.ndarray) -> np.ndarray:
    """What an 8-bit UNORM target stores: clamp to 0..1, scale by 255, round to nearest."""
    return np.rint(np.clip(linear, 0.0, 1.0) * 255.0).astype(np.uint8)
