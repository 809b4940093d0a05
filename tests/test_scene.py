"""The scene model: plain data (that it imports neither GL nor UI is tests/test_imports.py's rule)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from lighteditor.scene.model import Motion, PointLight
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset


def test_motion_follows_the_documented_formula():
    light = PointLight(position=(1.0, 2.0, 3.0), motion=Motion((0.0, 0.0, 2.0), 4.0, 0.5, 0.25))
    for t in (0.0, 1.0, 7.5):
        expected = 3.0 + 4.0 * math.cos(0.5 * t + 0.25)  # the axis is normalised
        assert light.position_at(t) == pytest.approx((1.0, 2.0, expected))
    assert PointLight(position=(1.0, 2.0, 3.0)).position_at(5.0) == (1.0, 2.0, 3.0)


def test_edits_make_new_scenes_that_compare_by_value():
    scene = load_preset(default_preset())
    light = scene.point_lights[0]
    other = replace(scene, point_lights=(replace(light, attenuation=replace(light.attenuation, linear=0.2)),
                                         *scene.point_lights[1:]))
    assert scene.point_lights[0].attenuation.linear == 0.1  # the original is untouched
    assert other != scene and other.point_lights[1] is scene.point_lights[1]  # unchanged lights are shared
    assert replace(scene) == scene and scene.copy() is scene  # frozen: a copy could never differ
    assert scene.has_motion


def test_a_light_knows_these_fields():
    from dataclasses import fields

    assert [f.name for f in fields(PointLight)] == ["name", "enabled", "color", "ambient_intensity",
                                                    "diffuse_intensity", "position", "attenuation", "motion"]
