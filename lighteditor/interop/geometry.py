"""A glTF file's ground, from its meshes' bounds (accessor min/max in the JSON: no buffer is read); no GL, no UI.

The ground is the largest upward-facing flat mesh: a mesh instance whose world box is at most FLAT_RATIO as
tall as its smaller side across and whose top is not above every light (that would be a ceiling, seen from
below: the bounds say nothing of the normals); the plane is at the top of that box, over its extent in x and z.
Without one, the plane is at the lowest point of all the geometry, over the geometry and the lights. A file
without meshes with bounds has no ground here (the importer's own rule applies).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from lighteditor.scene.model import CHECKER, Ground

FLAT_RATIO = 0.05


@dataclass(frozen=True, slots=True)
class Box:
    """A mesh instance's world-space bounds."""

    low: np.ndarray
    high: np.ndarray
    name: str

    @property
    def area(self) -> float:
        return float((self.high[0] - self.low[0]) * (self.high[2] - self.low[2]))

    @property
    def flat(self) -> bool:
        across = min(self.high[0] - self.low[0], self.high[2] - self.low[2])
        return across > 0.0 and self.high[1] - self.low[1] <= FLAT_RATIO * across


@dataclass(frozen=True, slots=True)
class GeometryGround:
    ground: Ground
    how: str
    """How it was found, for the import's note."""


def _bounds(accessors: list[Any], index: Any) -> tuple[np.ndarray, np.ndarray] | None:
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(accessors):
        return None
    accessor = accessors[index]
    if not isinstance(accessor, dict):
        return None
    low, high = accessor.get("min"), accessor.get("max")
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in [*(low or []), *(high or [])])
    if not (isinstance(low, list) and isinstance(high, list) and len(low) == len(high) == 3 and numbers):
        return None
    return np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)


def mesh_boxes(document: dict[str, Any], instances: Iterable[tuple[np.ndarray, dict[str, Any]]]) -> list[Box]:
    """World boxes of the mesh instances, (world matrix, node) pairs, whose POSITION accessors give bounds."""
    meshes = document.get("meshes") if isinstance(document.get("meshes"), list) else []
    accessors = document.get("accessors") if isinstance(document.get("accessors"), list) else []
    boxes = []
    for world, node in instances:
        index = node.get("mesh")
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(meshes) \
                or not isinstance(meshes[index], dict):
            continue
        primitives = meshes[index].get("primitives")
        for primitive in primitives if isinstance(primitives, list) else []:
            attributes = primitive.get("attributes") if isinstance(primitive, dict) else None
            if not isinstance(attributes, dict):
                continue
            bounds = _bounds(accessors, attributes.get("POSITION"))
            if bounds is None:
                continue
            corners = np.array([[x, y, z, 1.0] for x in (bounds[0][0], bounds[1][0])
                                for y in (bounds[0][1], bounds[1][1]) for z in (bounds[0][2], bounds[1][2])])
            placed = (world @ corners.T).T[:, :3]
            boxes.append(Box(placed.min(axis=0), placed.max(axis=0), str(node.get("name") or f"mesh {index}")))
    return boxes


def ground_from_geometry(boxes: list[Box], light_points: np.ndarray, margin: float) -> GeometryGround | None:
    """The ground the module's rule finds, or None without boxes."""
    if not boxes:
        return None
    highest_light = float(light_points[:, 1].max()) if len(light_points) else np.inf
    floors = [box for box in boxes if box.flat and box.high[1] <= highest_light]
    if floors:
        floor = max(floors, key=lambda box: box.area)
        ground = Ground(origin=(float(floor.low[0]), float(floor.high[1]), float(floor.low[2])),
                        size=(float(floor.high[0] - floor.low[0]), float(floor.high[2] - floor.low[2])),
                        texture=CHECKER)
        return GeometryGround(ground, f"the top of mesh {floor.name!r}, the largest upward-facing flat mesh")
    low = np.min([box.low for box in boxes], axis=0)
    high = np.max([box.high for box in boxes], axis=0)
    if len(light_points):
        low = np.minimum(low, light_points.min(axis=0) - margin)
        high = np.maximum(high, light_points.max(axis=0) + margin)
    ground = Ground(origin=(float(low[0]), float(np.min([box.low[1] for box in boxes])), float(low[2])),
                    size=(float(high[0] - low[0]), float(high[2] - low[2])), texture=CHECKER)
    return GeometryGround(ground, "the lowest point of the geometry (no upward-facing flat mesh), under the "
                                  f"geometry and {margin:g} units beyond the lights")
