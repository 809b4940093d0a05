"""One exposure for a whole imported file (no GL, no UI): physical intensities (a 20,000 lux sun, a 180 cd lamp)
taken as the tutorial's factors turn the picture white, and a file in small units turns it black.

The rule: the factor that brings the brightest point of the ground to a summed light of EXPOSURE_TARGET (the
largest channel of the sun plus every lit point light, ambient, diffuse and specular, as reference.total_light
adds them for a white texture, at t = 0), over a grid of GRID x GRID points and the foot of every light; rounded
to 3 significant digits so that the printed factor, given back as --intensity-scale, gives the same preset.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lighteditor.maths.reference import total_light
from lighteditor.scene.model import Scene

EXPOSURE_TARGET = 1.0
GRID = 64


def brightest_ground_light(scene: Scene) -> float:
    """The largest channel of the summed light over the ground (GRID x GRID points and every light's foot)."""
    ground = scene.ground
    x0, y, z0 = ground.origin
    xs = np.linspace(x0, x0 + ground.size[0], GRID + 1)
    zs = np.linspace(z0, z0 + ground.size[1], GRID + 1)
    grid = np.stack(np.meshgrid(xs, zs, indexing="ij"), axis=-1).reshape(-1, 2)
    feet = np.array([[min(max(light.position[0], x0), x0 + ground.size[0]),
                      min(max(light.position[2], z0), z0 + ground.size[1])]
                     for light in scene.point_lights if light.enabled]).reshape(-1, 2)
    flat = np.concatenate([grid, feet])
    points = np.column_stack([flat[:, 0], np.full(len(flat), y), flat[:, 1]])
    return float(np.max(total_light(scene, points, 0.0)))


def exposure_for(scene: Scene) -> float | None:
    """The rule's factor; None where the ground gets no light at all (nothing to expose)."""
    brightest = brightest_ground_light(scene)
    if not 0.0 < brightest < math.inf:
        return None
    return float(f"{EXPOSURE_TARGET / brightest:.3g}")


def scale_intensities(scene: Scene, factor: float) -> Scene:
    """The scene with every light's ambient and diffuse intensity times the factor (colours and falloff kept)."""
    sun = scene.sun
    return replace(scene, sun=replace(sun, ambient_intensity=sun.ambient_intensity * factor,
                                      diffuse_intensity=sun.diffuse_intensity * factor),
                   point_lights=[replace(light, ambient_intensity=light.ambient_intensity * factor,
                                         diffuse_intensity=light.diffuse_intensity * factor)
                                 for light in scene.point_lights])
