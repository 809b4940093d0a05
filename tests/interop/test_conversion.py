"""The tutorial <-> KHR_lights_punctual conversion, with numbers."""

from __future__ import annotations

import math

import pytest

from lighteditor.interop.conversion import (
    BLENDER_CANDELA_PER_WATT,
    GltfLight,
    gltf_falloff,
    gltf_window,
    point_from_gltf,
    point_to_gltf,
    roughness_from_power,
    sun_from_gltf,
    sun_to_gltf,
    tutorial_falloff,
)
from lighteditor.scene.falloff import STEP_8BIT, attenuation_for_range, light_radius
from lighteditor.scene.model import Attenuation, DirectionalLight, Material, PointLight
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset, presets_dir


def test_the_tutorials_light_in_numbers():
    orange = load_preset(default_preset()).point_lights[0]
    converted = point_to_gltf(orange, Material())
    assert converted.color == (1.0, 0.5, 0.0)
    assert converted.range == pytest.approx(1265.0)  # (0.5 * 255 - 1) / 0.1: the 1/255 reach
    assert converted.intensity == pytest.approx(math.pi * 0.5 / 1.1 / gltf_window(1.0, 1265.0))
    # agreed at 1 unit; the tutorial's linear falloff is far brighter further out
    assert gltf_falloff(converted, 1.0) == pytest.approx(tutorial_falloff(orange, 1.0))
    assert tutorial_falloff(orange, 5.0) == pytest.approx(0.5 / 1.5)
    assert gltf_falloff(converted, 5.0) == pytest.approx(0.5 / 1.1 / 25, rel=1e-6)
    assert tutorial_falloff(orange, 20.0) / gltf_falloff(converted, 20.0) == pytest.approx(146.7, rel=1e-3)


def test_window_is_khr_lights_punctuals():
    assert gltf_window(0.0, 10.0) == 1.0
    assert gltf_window(5.0, 10.0) == pytest.approx(1 - 0.5 ** 4)
    assert gltf_window(10.0, 10.0) == 0.0
    assert gltf_window(12.0, 10.0) == 0.0
    assert gltf_window(1e6, None) == 1.0


@pytest.mark.parametrize("name", ["tutorial20", "tutorial20-elevated", "torches", "studio", "grid64"])
def test_every_shipped_light_agrees_at_the_match_distance_and_ends_at_its_reach(name):
    scene = load_preset(presets_dir() / f"{name}.json")
    for light in scene.point_lights:
        converted = point_to_gltf(light, scene.material)
        assert converted.range == pytest.approx(light_radius(light, scene.material, STEP_8BIT))
        assert max(converted.color) == pytest.approx(1.0)
        d = min(1.0, converted.range / 2)
        assert gltf_falloff(converted, d) == pytest.approx(tutorial_falloff(light, d), rel=1e-12)


def test_color_above_one_moves_into_the_intensity():
    light = PointLight(color=(2.0, 1.0, 0.0), diffuse_intensity=1.0, attenuation=Attenuation(1.0, 0.0, 1.0))
    converted = point_to_gltf(light, Material())
    assert converted.color == (1.0, 0.5, 0.0)
    assert gltf_falloff(converted, 1.0) == pytest.approx(2.0 / 2.0)


def test_a_light_that_never_fades_has_no_range_and_a_dark_one_no_intensity():
    steady = PointLight(attenuation=Attenuation(1.0, 0.0, 0.0))
    assert point_to_gltf(steady, Material()).range is None
    dark = PointLight(color=(0.0, 0.0, 0.0))
    assert point_to_gltf(dark, Material()).intensity == 0.0


def test_short_reach_matches_at_half_the_range():
    faint = PointLight(diffuse_intensity=0.01, attenuation=Attenuation(1.0, 0.7, 1.8))
    converted = point_to_gltf(faint, Material())
    assert converted.range < 2.0
    d = converted.range / 2
    assert gltf_falloff(converted, d) == pytest.approx(tutorial_falloff(faint, d))


def test_import_is_the_physical_law_with_a_core_and_inverts_export():
    gltf = GltfLight((1.0, 0.5, 0.25), intensity=10.0, range=None)
    light = point_from_gltf(gltf, "bulb", (1.0, 2.0, 3.0))
    assert light.attenuation == Attenuation(0.01, 0.0, 1.0)
    assert light.ambient_intensity == 0.0 and light.color == (1.0, 0.5, 0.25)
    assert tutorial_falloff(light, 1.0) == pytest.approx(gltf_falloff(gltf, 1.0))
    for d in (2.0, 5.0, 20.0, 100.0):  # within 1% everywhere past the match distance
        assert tutorial_falloff(light, d) / gltf_falloff(gltf, d) == pytest.approx(1.0, abs=0.01)
    back = point_to_gltf(light, Material())
    assert back.intensity == pytest.approx(10.0, rel=1e-4)


def test_import_with_a_range_matches_at_one_unit():
    gltf = GltfLight((1.0, 1.0, 1.0), intensity=10.0, range=3.0)
    light = point_from_gltf(gltf, "short", (0.0, 0.0, 0.0))
    assert tutorial_falloff(light, 1.0) == pytest.approx(gltf_falloff(gltf, 1.0))
    assert tutorial_falloff(light, 3.0) > 0.0 == gltf_falloff(gltf, 3.0)  # the window is not kept


RANGES = [0.1, 0.3, 0.5, 1.0, 1.2, 2.0, 3.0, 10.0, 100.0, 1000.0]


@pytest.mark.parametrize("light_range", RANGES)
def test_a_foreign_light_of_any_range_is_matched_where_export_matches(light_range):
    """At 1 unit the window of a range <= 1 is 0: the light came in black (range 1.2 at half strength)."""
    gltf = GltfLight((1.0, 0.8, 0.6), intensity=4.0, range=light_range)
    light = point_from_gltf(gltf, "foreign", (0.0, 0.0, 0.0))
    d = min(1.0, light_range / 2)
    assert gltf_falloff(gltf, d) > 0.0
    assert tutorial_falloff(light, d) == pytest.approx(gltf_falloff(gltf, d), rel=1e-9)


@pytest.mark.parametrize("reach", RANGES)
def test_export_then_import_of_any_reach_agrees_at_the_match_distance(reach):
    original = PointLight(diffuse_intensity=0.8, attenuation=attenuation_for_range(reach))
    exported = point_to_gltf(original, Material())
    assert exported.range is not None
    back = point_from_gltf(exported, "back", (0.0, 0.0, 0.0))
    d = min(1.0, exported.range / 2)
    assert tutorial_falloff(back, d) == pytest.approx(tutorial_falloff(original, d), rel=1e-9)
    assert point_to_gltf(back, Material()).intensity > 0.0


def test_sun_both_ways():
    sun = DirectionalLight(color=(0.5, 0.25, 0.0), ambient_intensity=0.2, diffuse_intensity=0.4)
    converted = sun_to_gltf(sun)
    assert converted.color == (1.0, 0.5, 0.0)
    assert converted.intensity == pytest.approx(math.pi * 0.5 * 0.4)
    back = sun_from_gltf(converted, (0.0, -1.0, 0.0))
    assert back.diffuse_intensity == pytest.approx(0.2) and back.ambient_intensity == 0.0


def test_roughness_and_blender():
    assert roughness_from_power(0.0) == 1.0
    assert roughness_from_power(32.0) == pytest.approx((2 / 34) ** 0.25)
    assert roughness_from_power(1e9) < 0.01
    assert pytest.approx(54.35, rel=1e-3) == BLENDER_CANDELA_PER_WATT
