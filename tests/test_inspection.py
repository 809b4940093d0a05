"""The inspect views' numbers against what the GPU really does and against the float64 reference."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lighteditor.gpu.evaluated import lights_per_pixel
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.inspection import difference_stats, error_map, heat_colours, probe
from lighteditor.maths.reference import render_reference
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

pytestmark = pytest.mark.gl

SIZE = (192, 108)


def glowing(name: str, count: int):
    """A preset whose sun is off (no highlight either) and whose lights all have some ambient: wherever a
    method evaluates a light, the float picture is above 0 there, and nowhere else."""
    scene = load_preset(presets_dir() / f"{name}.json")
    return dataclasses.replace(
        scene, sun=dataclasses.replace(scene.sun, ambient_intensity=0.0, diffuse_intensity=0.0),
        # the sun's highlight does not scale with its intensities
        material=dataclasses.replace(scene.material, specular_intensity=0.0),
        point_lights=[dataclasses.replace(light, ambient_intensity=max(light.ambient_intensity, 0.05))
                      for light in scene.point_lights[:count]])


def evaluated_by_gpu(renderer, scene, options) -> np.ndarray:
    """Per pixel, how many lights the method evaluated, seen one light at a time in the real render."""
    full = LightTable.from_scene(scene)
    counts = np.zeros((SIZE[1], SIZE[0]), dtype=np.int32)
    for row in range(len(full)):
        linear = renderer.render(scene, SIZE, 0.5, options, linear=True, lights=full.subset([row]))
        counts += linear.sum(axis=2) > 0
    return counts


@pytest.mark.parametrize("method", ["culled:eps=0.05", "deferred:eps=0.05", "forward"])
def test_lights_per_pixel_is_what_the_method_evaluates(renderer, method):
    scene = glowing("grid64", 24)
    options = RenderOptions.parse(method)
    counted = lights_per_pixel(renderer, scene, LightTable.from_scene(scene), SIZE, 0.5, options)
    seen = evaluated_by_gpu(renderer, scene, options)
    ground = (counted > 0) | (seen > 0)
    agree = (counted == seen)[ground].mean()
    assert agree >= 0.99, f"{method}: {agree:.4f} of ground pixels agree"
    if method != "forward":
        assert counted.max() < len(scene.point_lights)  # the method really skips lights somewhere
        assert len(np.unique(counted[ground])) > 3


def test_culled_under_a_budget_counts_the_tile_lists_it_drew_with(renderer):
    # Under an error budget the lights' reach depends on all of them: count against the method's own record.
    scene = glowing("grid64", 64)
    options = RenderOptions.parse("culled")
    table = LightTable.from_scene(scene)
    counted = lights_per_pixel(renderer, scene, table, SIZE, 0.5, options)
    renderer.render(scene, SIZE, 0.5, options, lights=table)
    drawn = renderer.method("culled").last_bins.lights_per_pixel(SIZE)
    ground = counted > 0
    assert ground.mean() > 0.2 and (counted[ground] == drawn[ground]).all()
    assert counted.max() < len(table)


def test_auto_counts_as_the_method_it_picked(renderer):
    from lighteditor.gpu.auto import Choice

    scene = glowing("grid64", 24)
    table = LightTable.from_scene(scene)
    renderer.method("auto").last_choice = Choice("culled:eps=0.05", 1.0, 0.0, "as if auto had picked it")
    counted = lights_per_pixel(renderer, scene, table, SIZE, 0.5, RenderOptions.parse("auto"))
    expected = lights_per_pixel(renderer, scene, table, SIZE, 0.5, RenderOptions.parse("culled:eps=0.05"))
    assert (counted == expected).all()
    assert counted.max() < len(table)  # not forward's count: the pick really skips lights


def test_error_map_finds_the_worst_pixel(renderer):
    scene = load_preset(presets_dir() / "tutorial20-elevated.json")
    picture = renderer.render(scene, SIZE, 2.0)
    reference, mask = render_reference(scene, SIZE, 2.0)
    honest = error_map(picture, reference, mask)
    assert honest.worst <= 1 and honest.rmse < 0.5
    column, row = np.argwhere(mask)[len(np.argwhere(mask)) // 2][::-1]
    picture[row, column] = 255 - picture[row, column]
    broken = error_map(picture, reference, mask)
    assert broken.worst_pixel == (column, row) and broken.worst > 20
    assert broken.steps[~mask].max(initial=0) == 0


def test_probe_splits_the_reference_into_sun_and_lights():
    scene = load_preset(presets_dir() / "grid64.json")
    reference, mask = render_reference(scene, SIZE, 1.0)
    row, column = np.argwhere(mask)[len(np.argwhere(mask)) // 3]
    found = probe(scene, SIZE, (column, row), 1.0, top=64)
    assert found is not None
    assert found.final == pytest.approx(reference[row, column], abs=1e-12)
    assert found.sun + sum(light.value for light in found.lights) == pytest.approx(found.final, abs=1e-12)
    shares = [light.share for light in found.lights]
    assert shares == sorted(shares, reverse=True) and found.sun_share + sum(shares) == pytest.approx(1.0)
    assert found.lights[0].name == scene.point_lights[found.lights[0].index].name
    assert probe(scene, SIZE, (0, 0), 1.0) is None  # the sky: no ground there


def test_difference_stats_and_heat_colours():
    a = np.zeros((4, 4, 3), dtype=np.uint8)
    b = a.copy()
    b[0, 0, 0] = 12
    rmse, worst = difference_stats(a, b)
    assert worst == 12 and rmse == pytest.approx(12 / np.sqrt(48))
    colours = heat_colours(np.array([0.0, 5.0, 10.0]), 10.0)
    assert colours[0].tolist() == [0, 0, 0] and colours[2].tolist() == [255, 255, 255]


def test_compare_pictures_are_computed_without_the_ui():
    from lighteditor.maths.inspection import difference_steps, hottest, side_by_side, wipe

    a = np.zeros((4, 6, 3), np.uint8)
    b = np.full((4, 6, 3), 10, np.uint8)
    b[2, 5] = (10, 40, 10)
    assert wipe(a, b, 0.5)[:, :3].max() == 0 and (wipe(a, b, 0.5)[:, 3:] == b[:, 3:]).all()
    steps = difference_steps(a, b)
    assert steps.shape == (4, 6) and steps[2, 5] == 40 and steps[0, 0] == 10
    assert hottest(steps) == (40, (5, 2))  # (column, row)
    assert hottest(np.zeros((3, 3), np.int32)) == (0, (0, 0))
    halves = side_by_side(a, b)
    assert halves.shape == (4, 6, 3)
    assert halves[1:3, :3].max() == 0 and (halves[1:3, 3:] >= 10).all()  # A left, B right, half height, centred
    assert halves[0].max() == 0 and halves[3].max() == 0
