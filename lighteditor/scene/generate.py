"""Scenes made by code: random ones for the accuracy tests, many-light ones for the bench."""

from __future__ import annotations

import colorsys
import math

import numpy as np

from lighteditor.scene.falloff import RANGE_TABLE, attenuation_for_range
from lighteditor.scene.model import (
    CHECKER,
    Attenuation,
    Camera,
    DirectionalLight,
    Ground,
    Material,
    Motion,
    PointLight,
    Scene,
)


def random_scene(rng: np.random.Generator, textured: bool, max_lights: int = 8) -> Scene:
    """A valid scene whose ground is in view, drawn from ranges a user would tune in."""
    origin = (float(rng.uniform(-5, 5)), float(rng.uniform(-1, 1)), float(rng.uniform(-5, 5)))
    size = (float(rng.uniform(4, 20)), float(rng.uniform(4, 30)))
    centre = np.array([origin[0] + size[0] / 2, origin[1], origin[2] + size[1] / 2])
    eye = centre + np.array([rng.uniform(-8, 8), rng.uniform(1, 12), rng.uniform(-size[1], -2)])
    target = centre + np.array([rng.uniform(-2, 2), 0.0, rng.uniform(-3, 3)])
    camera = Camera(tuple(eye.tolist()), tuple(target.tolist()), (0.0, 1.0, 0.0),
                    float(rng.uniform(30, 90)), float(rng.uniform(0.1, 1.0)), float(rng.uniform(20, 100)))
    shiny = rng.random() < 0.7
    # A power below 1 makes s^p infinitely steep at s = 0, and p = 0 a step: keep Ks = 0 there,
    # as the tutorial does (these regions are probed by the stability tests instead).
    material = (Material(float(rng.uniform(0, 1)), float(rng.uniform(1, 100))) if shiny
                else Material(0.0, float(rng.choice([0.0, 0.5]))))
    sun_dir = rng.normal(size=3)
    sun_dir[1] = -abs(sun_dir[1]) - 0.1 if rng.random() < 0.85 else abs(sun_dir[1])
    sun = DirectionalLight(tuple(rng.uniform(0, 1, 3).tolist()), float(rng.uniform(0, 0.2)),
                           float(rng.uniform(0, 0.6)), tuple(sun_dir.tolist()))
    lights = []
    for i in range(int(rng.integers(0, max_lights + 1))):
        position = (float(origin[0] + rng.uniform(-2, size[0] + 2)), float(origin[1] + rng.uniform(0.2, 4)),
                    float(origin[2] + rng.uniform(-2, size[1] + 2)))
        motion = None
        if rng.random() < 0.5:
            motion = Motion(tuple(rng.normal(size=3).tolist()), float(rng.uniform(0, 3)),
                            float(rng.uniform(-2, 2)), float(rng.uniform(-math.pi, math.pi)))
        lights.append(PointLight(
            f"random {i}", bool(rng.random() < 0.9), tuple(rng.uniform(0, 1, 3).tolist()),
            float(rng.uniform(0, 0.1)), float(rng.uniform(0, 1.2)), position,
            Attenuation(float(rng.uniform(0.3, 2)), float(rng.uniform(0, 0.5)), float(rng.uniform(0, 0.5))),
            motion))
    # A motion can carry a light below the ground; that is fine (only ambient reaches it).
    return Scene("random", camera, Ground(origin, size, CHECKER if textured else None), material, sun, lights)


def light_field(count: int, light_range: float = 2.0, seed: int = 0, size: tuple[float, float] = (40.0, 40.0),
                textured: bool = True) -> Scene:
    """`count` small coloured lights scattered over a large ground, seen from above at an angle.

    Each light fades out at about `light_range` units (the Ogre table's attenuation), so that a
    method that bins lights by reach has little to do per pixel however many lights there are.
    """
    rng = np.random.default_rng(seed)
    width, depth = size
    attenuation = attenuation_for_range(light_range)
    lights = []
    for i in range(count):
        hue = rng.random()
        color = tuple(float(0.5 + 0.5 * math.cos(2 * math.pi * (hue - k / 3))) for k in range(3))
        lights.append(PointLight(
            f"light {i}", True, color, 0.0, float(rng.uniform(0.5, 1.0)),
            (float(rng.uniform(0, width)), float(rng.uniform(0.2, 1.0)), float(rng.uniform(0, depth))),
            attenuation, None))
    camera = Camera((width / 2, width * 0.45, -depth * 0.25), (width / 2, 0.0, depth * 0.45), (0.0, 1.0, 0.0),
                    60.0, 0.5, 4.0 * max(width, depth))
    return Scene(f"{count} lights of range {light_range:g}", camera,
                 Ground((0.0, 0.0, 0.0), size, CHECKER if textured else None), Material(0.3, 16.0),
                 DirectionalLight((1.0, 1.0, 1.0), 0.02, 0.05, (-1.0, -1.0, 0.5)), lights)


# The distributions of `lighteditor generate` (docs/output.md states them too): the tutorial's ground, an
# elevated camera, and lights drawn as a user would set them up for a gallery or a data set.
DATASET_ATTENUATIONS = RANGE_TABLE[:7]  # the Ogre/LearnOpenGL rows for ranges 7 to 100: they fade on the ground
DATASET_POWERS = (4.0, 8.0, 16.0, 32.0, 64.0)


def dataset_scene(seed: int, index: int, max_lights: int = 8) -> Scene:
    """Scene `index` of the data set `seed`: the same pair always gives the same scene.

    Each scene draws from its own generator seeded with (seed, index), so a data set of N scenes is
    the first N of any larger one with the same seed.
    """
    rng = np.random.default_rng([seed, index])
    target = (5.0, 0.0, float(11 + rng.uniform(-2, 2)))
    eye = (float(5 + rng.uniform(-4, 4)), float(rng.uniform(6, 16)), float(rng.uniform(-8, -2)))
    camera = Camera(eye, target, (0.0, 1.0, 0.0), 60.0, 0.5, 100.0)
    azimuth = rng.uniform(0, 2 * math.pi)
    elevation = math.radians(rng.uniform(20, 80))
    sun = DirectionalLight((1.0, 1.0, 1.0), float(rng.uniform(0, 0.05)), float(rng.uniform(0, 0.2)),
                           (float(math.cos(elevation) * math.cos(azimuth)), -math.sin(elevation),
                            float(math.cos(elevation) * math.sin(azimuth))))
    material = Material(float(rng.uniform(0, 0.5)), float(rng.choice(DATASET_POWERS)))
    lights = []
    for i in range(int(rng.integers(1, max_lights + 1))):
        color = colorsys.hsv_to_rgb(float(rng.uniform(0, 1)), float(rng.uniform(0.3, 1)), 1.0)
        row = DATASET_ATTENUATIONS[int(rng.integers(len(DATASET_ATTENUATIONS)))]
        lights.append(PointLight(
            f"light {i}", True, tuple(float(c) for c in color), float(rng.uniform(0, 0.05)),
            float(rng.uniform(0.3, 1.0)),
            (float(rng.uniform(0, 10)), float(rng.uniform(0.2, 3.0)), float(rng.uniform(1, 21))),
            Attenuation(row[1], row[2], row[3]), None))
    return Scene(f"generated {seed}/{index}", camera, Ground((0.0, 0.0, 1.0), (10.0, 20.0), CHECKER),
                 material, sun, lights)
