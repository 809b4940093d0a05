"""Orbit, pan and zoom of the viewport's camera (no GL, no UI): pure maths on a Camera."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lighteditor.scene.camera import view_basis
from lighteditor.scene.model import Camera, Ground, Scene, Vec3

MAX_PITCH = math.radians(89.0)  # stay off the poles, where up is parallel to the view
ZOOM_STEP = 0.9
MIN_DISTANCE = 1e-3
ZOOM_OUT_SIZES = 10.0  # zooming out stops this many scene sizes from the target (or at 0.9 of far)
ZOOM_IN_SIZES = 1e-3


def orbit(camera: Camera, yaw: float, pitch: float) -> Camera:
    """Turn the eye around the target: yaw about world +y, pitch towards the poles (radians)."""
    eye, target = np.asarray(camera.position), np.asarray(camera.target)
    offset = eye - target
    distance = float(np.linalg.norm(offset))
    azimuth = math.atan2(offset[0], offset[2]) + yaw
    elevation = math.asin(max(-1.0, min(1.0, offset[1] / distance))) + pitch
    elevation = max(-MAX_PITCH, min(MAX_PITCH, elevation))
    direction = np.array([math.cos(elevation) * math.sin(azimuth), math.sin(elevation),
                          math.cos(elevation) * math.cos(azimuth)])
    return replace(camera, position=_vec(target + direction * distance), up=(0.0, 1.0, 0.0))


def pan(camera: Camera, dx: float, dy: float) -> Camera:
    """Slide eye and target along the screen's right and up, in units of the target's distance."""
    basis = view_basis(camera)
    distance = float(np.linalg.norm(np.asarray(camera.target) - basis.eye))
    shift = (basis.right * dx + basis.up * dy) * distance
    return replace(camera, position=_vec(np.asarray(camera.position) + shift),
                   target=_vec(np.asarray(camera.target) + shift))


def zoom(camera: Camera, steps: float, limits: tuple[float, float] = (MIN_DISTANCE, math.inf)) -> Camera:
    """Move the eye towards the target (steps > 0) or away from it, by ZOOM_STEP per step, keeping its
    distance to the target within `limits` (see zoom_limits)."""
    eye, target = np.asarray(camera.position), np.asarray(camera.target)
    offset = (eye - target) * (ZOOM_STEP ** steps)
    distance = float(np.linalg.norm(offset))
    nearest, farthest = limits
    if distance < nearest or distance > farthest:
        offset *= min(max(distance, nearest), farthest) / distance
    return replace(camera, position=_vec(target + offset))


def scene_size(scene: Scene) -> float:
    """The diagonal of the ground and the point lights at rest: the scale the view works at."""
    ground = scene.ground
    corners = [ground.origin, (ground.origin[0] + ground.size[0], ground.origin[1], ground.origin[2] + ground.size[1])]
    points = np.asarray(corners + [light.position for light in scene.point_lights], dtype=np.float64)
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0))) or 1.0


def zoom_limits(scene: Scene) -> tuple[float, float]:
    """How close and how far the view may zoom: a range of the scene's size, never beyond what the far
    plane can show, and always including the preset's own camera distance."""
    size = scene_size(scene)
    camera = scene.camera
    own = math.dist(camera.position, camera.target)
    farthest = max(min(ZOOM_OUT_SIZES * size, 0.9 * camera.far), own)
    return max(MIN_DISTANCE, min(ZOOM_IN_SIZES * size, own)), farthest


def seen_position(camera: Camera, ground: Ground, aspect: float) -> Vec3:
    """Where a new light is seen: above the ground where the screen's centre column first meets it in
    view, lifted a little towards the camera's height; else in front of the camera at the target."""
    basis = view_basis(camera)
    tan_half = math.tan(math.radians(camera.fov_y) / 2.0)
    ground_y = ground.origin[1]
    x0, z0 = ground.origin[0], ground.origin[2]
    x1, z1 = x0 + ground.size[0], z0 + ground.size[1]
    for ndc_y in (0.0, -0.2, -0.4, -0.6, -0.8):
        ray = basis.forward + basis.up * (ndc_y * tan_half)
        if ray[1] >= -1e-9:
            continue  # level or upward: it never meets the ground
        t = (ground_y - basis.eye[1]) / ray[1]
        hit = basis.eye + ray * t
        depth = t * float(np.dot(ray, basis.forward))
        if t > 0 and depth < camera.far and x0 <= hit[0] <= x1 and z0 <= hit[2] <= z1:
            lift = min(1.0, 0.1 * depth)  # above the ground, not so high that it leaves the view
            return (float(hit[0]), float(ground_y + lift), float(hit[2]))
    distance = min(max(math.dist(camera.position, camera.target), 2.0 * camera.near), 0.5 * camera.far)
    return _vec(basis.eye + basis.forward * distance)


def _vec(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def free_position(camera: Camera, wanted: Vec3, taken: list[Vec3]) -> Vec3:
    """`wanted`, or the nearest spot beside it along the screen's horizontal (right, left, further right...)
    that no light in `taken` already holds: Add three times makes three lights, not a stack of three at one
    spot. The spacing grows with the distance from the eye, so the lights are apart on the screen too."""
    basis = view_basis(camera)
    spacing = max(0.05, 0.06 * math.dist(camera.position, wanted))
    points = np.asarray(taken, dtype=np.float64).reshape(-1, 3)
    centre = np.asarray(wanted, dtype=np.float64)
    for k in range(64):
        offset = ((k + 1) // 2) * (1 if k % 2 else -1) * spacing
        candidate = centre + basis.right * offset
        if not len(points) or np.min(np.linalg.norm(points - candidate, axis=1)) >= spacing / 2:
            return _vec(candidate)
    return _vec(centre)
