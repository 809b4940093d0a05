"""Edits of frozen scenes for the tests (scene/model.py: every part is frozen; an edit is a new scene)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from lighteditor.scene.model import PointLight, Scene


def with_light(scene: Scene, index: int, **changes: object) -> Scene:
    """The scene with light `index`'s fields changed."""
    lights = list(scene.point_lights)
    lights[index] = replace(lights[index], **changes)
    return replace(scene, point_lights=lights)


def with_each_light(scene: Scene, change: Callable[[PointLight], PointLight]) -> Scene:
    """The scene with every light replaced by change(light)."""
    return replace(scene, point_lights=[change(light) for light in scene.point_lights])


def with_part(scene: Scene, part: str, **changes: object) -> Scene:
    """The scene with a part's fields changed: with_part(scene, "sun", diffuse_intensity=0.0)."""
    return replace(scene, **{part: replace(getattr(scene, part), **changes)})
