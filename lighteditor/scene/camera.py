"""Camera maths in float64 numpy (no GL): the view basis, look-at and perspective matrices.

Matrices are row-major numpy arrays acting on column vectors (M @ v); GL wants their transpose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lighteditor.scene.model import Camera


@dataclass(frozen=True, slots=True)
class ViewBasis:
    eye: np.ndarray
    forward: np.ndarray
    right: np.ndarray
    up: np.ndarray


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # np.cross's own products, without its axis handling (most of its time on two 3-vectors: auto's choice and
    # the reference ask for the basis on every frame)
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def view_basis(camera: Camera) -> ViewBasis:
    """Right-handed: +x of the screen is `right`, the camera looks along `forward`."""
    eye = np.asarray(camera.position, dtype=np.float64)
    forward = np.asarray(camera.target, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    right = _cross(forward, np.asarray(camera.up, dtype=np.float64))
    right /= np.linalg.norm(right)
    return ViewBasis(eye, forward, right, _cross(right, forward))


def look_at(camera: Camera, origin: np.ndarray | None = None) -> np.ndarray:
    """World-to-view matrix; with `origin` the world is first shifted by -origin (camera-relative)."""
    b = view_basis(camera)
    eye = b.eye if origin is None else b.eye - origin
    view = np.identity(4)
    view[0, :3], view[1, :3], view[2, :3] = b.right, b.up, -b.forward
    view[:3, 3] = -view[:3, :3] @ eye
    return view


def perspective(fov_y_degrees: float, aspect: float, near: float, far: float) -> np.ndarray:
    """The OpenGL projection: view depth near..far maps to NDC z -1..1."""
    f = 1.0 / math.tan(math.radians(fov_y_degrees) / 2.0)
    proj = np.zeros((4, 4))
    proj[0, 0] = f / aspect
    proj[1, 1] = f
    proj[2, 2] = (far + near) / (near - far)
    proj[2, 3] = 2.0 * far * near / (near - far)
    proj[3, 2] = -1.0
    return proj


def view_projection(camera: Camera, size: tuple[int, int], origin: np.ndarray | None = None) -> np.ndarray:
    width, height = size
    return perspective(camera.fov_y, width / height, camera.near, camera.far) @ look_at(camera, origin)
