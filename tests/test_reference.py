"""The float64 reference itself, checked against values worked out by hand."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from lighteditor.maths.reference import ground_hits, render_reference, sample_linear, to_8bit
from lighteditor.scene.model import Attenuation, Camera, DirectionalLight, Ground, Material, PointLight, Scene


def top_down_scene(**light) -> Scene:
    """A camera straight above the middle of a 2 x 2 ground, looking down."""
    camera = Camera((1.0, 10.0, 1.0), (1.0, 0.0, 1.0), (0.0, 0.0, 1.0), 90.0, 0.1, 100.0)
    return Scene("t", camera, Ground((0.0, 0.0, 0.0), (2.0, 2.0), None), Material(0.0, 0.0),
                 DirectionalLight((1.0, 1.0, 1.0), 0.0, 0.0, (0.0, -1.0, 0.0)), [PointLight(**light)])


def test_pixel_centre_rays_hit_where_the_geometry_says():
    scene = top_down_scene()
    hits = ground_hits(scene, (201, 201))
    # 90 degrees from 10 units up sees 20 x 20 units; the 2 x 2 ground covers about 20 x 20 pixels.
    assert 19 ** 2 <= hits.mask.sum() <= 21 ** 2
    centre = np.flatnonzero(hits.mask.ravel() == True).size // 2  # noqa: E712
    assert hits.points[centre] == pytest.approx((1.0, 0.0, 1.0), abs=0.1)


def test_point_light_straight_above_matches_the_formula():
    light = dict(color=(1.0, 0.5, 0.25), ambient_intensity=0.1, diffuse_intensity=0.6,
                 position=(1.0, 2.0, 1.0), attenuation=Attenuation(1.0, 0.2, 0.05))
    scene = top_down_scene(**light)
    image, _mask = render_reference(scene, (101, 101))
    centre = image[50, 50]
    d = 2.0
    expected = (0.1 + 0.6 * 1.0) / (1.0 + 0.2 * d + 0.05 * d * d)
    assert centre == pytest.approx(np.array([1.0, 0.5, 0.25]) * expected, rel=1e-6)


def test_light_on_the_surface_and_zero_constant_stay_finite():
    scene = top_down_scene(color=(1.0, 1.0, 1.0), ambient_intensity=0.0, diffuse_intensity=1.0,
                           position=(1.0, 0.0, 1.0), attenuation=Attenuation(0.0, 1.0, 0.0))
    # An odd size puts a pixel centre exactly under the camera, on the light.
    image, _mask = render_reference(scene, (101, 101))
    assert np.isfinite(image).all()
    assert image[50, 50].min() > 1e5  # saturated, not NaN


def test_specular_power_zero_and_huge():
    scene = top_down_scene(color=(1.0, 1.0, 1.0), ambient_intensity=0.0, diffuse_intensity=0.0,
                           position=(1.0, 1.0, 1.0), attenuation=Attenuation(1.0, 0.0, 0.0))
    # the sun has a highlight of its own, even with Kd = 0
    scene = replace(scene, sun=replace(scene.sun, color=(0.0, 0.0, 0.0)), material=Material(1.0, 0.0))
    lit, mask = render_reference(scene, (51, 51))
    # p = 0: s^0 = 1 wherever s > 0 (the whole visible ground here), pow is never taken at s <= 0.
    assert lit[mask] == pytest.approx(1.0)
    scene = replace(scene, material=Material(1.0, 10000.0))
    sharp, _ = render_reference(scene, (51, 51))
    assert np.isfinite(sharp).all()
    assert sharp[25, 25].max() == pytest.approx(1.0)  # mirror direction straight up at the centre
    assert sharp[mask].min() == 0.0


def test_bilinear_sampling_follows_gl_linear():
    image = np.array([[[0, 0, 0], [255, 255, 255]]], dtype=np.uint8)  # 2 x 1 texels
    uv = np.array([[0.25, 0.5], [0.5, 0.5], [0.75, 0.5], [0.0, 0.5], [1.0, 0.5]])
    # Texel centres at u = 0.25 and 0.75; clamp to edge beyond them.
    assert sample_linear(image, uv)[:, 0] == pytest.approx([0.0, 0.5, 1.0, 0.0, 1.0])


def test_to_8bit_rounds_to_nearest_and_clamps():
    values = np.array([-1.0, 0.0, 0.5 / 255, 0.49 / 255, 1.0, 2.0, math.nan])
    assert to_8bit(values[:-1]).tolist() == [0, 0, 0, 0, 255, 255]
