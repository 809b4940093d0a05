"""The scene model: plain data (that it imports neither GL nor UI is tests/test_imports.py's rule)."""

from __future__ import annotations

import math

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


def test_copies_are_deep_and_compare_by_value():
    scene = load_preset(default_preset())
    other = scene.copy()
    assert other == scene
    other.point_lights[0].attenuation.linear = 0.2
    assert scene.point_lights[0].attenuation.linear == 0.1
    assert other != scene
    assert scene.has_motion


def test_a_light_copy_knows_every_field():
    # PointLight.copy() lists the fields by hand (deepcopy is 30x slower at 10,000 lights): a new field
    # must be added there too.
    from dataclasses import fields

    light = PointLight("lamp", False, (0.1, 0.2, 0.3), 0.4, 0.5, (1.0, 2.0, 3.0), motion=Motion((1.0, 0.0, 0.0)))
    copied = light.copy()
    assert copied == light and copied.attenuation is not light.attenuation and copied.motion is not light.motion
    assert [f.name for f in fields(PointLight)] == ["name", "enabled", "color", "ambient_intensity",
                                                    "diffuse_intensity", "position", "attenuation", "motion"]
