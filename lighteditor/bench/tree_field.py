"""The fields of the light-tree bench (bench --tree): point lights at field-1024's density (0.64 a square unit), heights
0.1 to 1 and ranges 1 to 4 units, on a square ground grown with the count, seen from 24 units up towards the
horizon or from above."""

from __future__ import annotations

import math

import numpy as np

from lighteditor.bench.plan import SPREAD_DENSITY
from lighteditor.scene.falloff import attenuation_for_range
from lighteditor.scene.generate import CHECKER
from lighteditor.scene.model import Camera, DirectionalLight, Ground, Material, PointLight, Scene

VIEWS = ("horizon", "above")
EYE_HEIGHT = 24.0
HORIZON_PITCH = 20.0  # degrees below the horizontal: the horizon 10 degrees above the view's centre
HORIZON_BACK = 12.0  # the eye this far before the field's near edge: the view's lower edge meets it 8 units in


def tree_field(count: int, view: str = "horizon", seed: int = 0) -> Scene:
    """`count` lights at SPREAD_DENSITY; view 'horizon' looks across the field from 12 units before its near
    edge, 24 units up, 20 degrees down (the horizon in view, the field from 8 units in); 'above' looks down at its
    middle from 24 units up."""
    if view not in VIEWS:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
    rng = np.random.default_rng(seed)
    side = math.sqrt(count / SPREAD_DENSITY)
    hues = rng.random(count)
    colours = 0.5 + 0.5 * np.cos(2 * math.pi * (hues[:, None] - np.arange(3)[None, :] / 3))
    diffuse = rng.uniform(0.5, 1.0, count)
    positions = np.stack([rng.uniform(0, side, count), rng.uniform(0.1, 1.0, count), rng.uniform(0, side, count)],
                         axis=1)
    ranges = rng.uniform(1.0, 4.0, count)
    lights = [PointLight(f"light {i}", True, tuple(map(float, colours[i])), 0.0, float(diffuse[i]),
                         tuple(map(float, positions[i])), attenuation_for_range(float(ranges[i])), None)
              for i in range(count)]
    middle = side / 2
    if view == "horizon":
        eye = (middle, EYE_HEIGHT, -HORIZON_BACK)
        target = (middle, EYE_HEIGHT - math.tan(math.radians(HORIZON_PITCH)) * 10.0, 10.0 - HORIZON_BACK)
    else:
        eye = (middle, EYE_HEIGHT, middle - 6.0)
        target = (middle, 0.0, middle)
    camera = Camera(eye, target, (0.0, 1.0, 0.0), 60.0, 0.5, 4.0 * side + 100.0)
    return Scene(f"{count} lights, {view}", camera, Ground((0.0, 0.0, 0.0), (side, side), CHECKER),
                 Material(0.3, 16.0), DirectionalLight((1.0, 1.0, 1.0), 0.02, 0.05, (-1.0, -1.0, 0.5)), lights)
