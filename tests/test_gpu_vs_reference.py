"""The GPU's forward method held to the float64 reference: within one 8-bit step (the README's claim), textured
or not, and with a camera whose up is not orthogonal to its view, aimed off the ground's centre; with lighting
that sums past 1, where the driver's 8-bit texture filtering used to show (shaders/texture_linear.glsl)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lighteditor.bench.plan import FULL
from lighteditor.maths.accuracy import compare
from lighteditor.maths.reference import render_reference
from lighteditor.scene.generate import light_field, random_scene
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
from lighteditor.scene.presets import load_preset
from lighteditor.util.images import write_png
from lighteditor.util.resources import default_preset, presets_dir

pytestmark = pytest.mark.gl

RANDOM_SCENES = 200
SIZE = (96, 64)


def measure(renderer, scene, size, time=0.0, method="forward"):
    from lighteditor.gpu.options import RenderOptions

    options = RenderOptions.parse(method)
    image = renderer.render(scene, size, time, options)
    linear = renderer.render(scene, size, time, options, linear=True)
    reference, mask = render_reference(scene, size, time)
    return compare(image, reference, mask, linear)


@pytest.mark.parametrize("time", [0.0, 1.7, 9.0])
@pytest.mark.parametrize("textured", [False, True])
def test_tutorial_preset_matches_reference(renderer, time, textured):
    scene = load_preset(default_preset())
    if not textured:
        scene = replace(scene, ground=replace(scene.ground, texture=None))
    result = measure(renderer, scene, (480, 300), time)
    assert result.pixels > 5000  # the ground strip is in view
    assert result.non_finite == 0
    assert result.max_steps <= 1, result


def test_tutorial_preset_at_full_size(renderer):
    result = measure(renderer, load_preset(default_preset()), (1920, 1200), 3.0)
    assert result.pixels > 200_000
    assert result.max_steps <= 1, result
    assert result.non_finite == 0


@pytest.mark.parametrize("textured", [False, True])
def test_random_scenes_match_reference(renderer, textured):
    rng = np.random.default_rng(20 + textured)
    worst, lowest_fraction, compared = 0, 1.0, 0
    for _ in range(RANDOM_SCENES):
        scene = random_scene(rng, textured)
        result = measure(renderer, scene, SIZE, float(rng.uniform(0, 20)))
        assert result.non_finite == 0
        if result.pixels == 0:
            continue
        compared += 1
        worst = max(worst, result.max_steps)
        lowest_fraction = min(lowest_fraction, result.within_one_step)
        assert result.max_steps <= 1, (scene, result)
    assert compared >= RANDOM_SCENES * 0.9  # the generator keeps the ground in view
    print(f"textured={textured}: {compared} scenes, worst {worst} steps, lowest within-1 {lowest_fraction:.4f}")


# The bench's random-N is random_scene(default_rng(1000 + N), textured=True, max_lights=64), measured at its
# accuracy size. Up to 64 lights sum past 1, so a texture sample off by under one step shows as two or three:
# with the driver's GL_LINEAR, seeds 1000, 1015, 1017, 1019, 1024 and 1025 of these were 2 to 3 steps off.
BENCH_SEEDS = range(1000, 1030)


@pytest.mark.parametrize("textured", [True, False])
def test_bench_random_scenes_match_reference(renderer, textured):
    size = FULL.accuracy_size
    worst = 0
    for seed in BENCH_SEEDS:
        scene = random_scene(np.random.default_rng(seed), textured=textured, max_lights=64)
        result = measure(renderer, scene, size)
        assert result.non_finite == 0
        assert result.max_steps <= 1, (seed, result)
        worst = max(worst, result.max_steps)
    print(f"textured={textured}: seeds {BENCH_SEEDS.start}..{BENCH_SEEDS.stop - 1}, worst {worst} steps")


@pytest.mark.parametrize("name", ["field-2", "field-16", "field-128", "tutorial20", "studio", "torches", "grid64"])
def test_bench_scenes_match_reference(renderer, name):
    scene = light_field(int(name[6:])) if name.startswith("field-") else load_preset(presets_dir() / f"{name}.json")
    result = measure(renderer, scene, FULL.accuracy_size)
    assert result.pixels > 1000 and result.non_finite == 0
    assert result.max_steps <= 1, result


def bright_checker_scene(texture: str) -> Scene:
    """Light summing to exactly 3 everywhere (the sun's 1 and four ambient-only lights' 0.5 each) over a black
    and white checker of single texels, magnified about 20 pixels a texel, every edge of the ground in view
    (clamp to edge): where the filtered texture is below 1/3 the output is 3 times it, so a filter weight
    1/256 off is 3 steps."""
    camera = Camera((1.6, 2.0, -0.6), (2.0, 0.0, 1.2), (0.0, 1.0, 0.0), 60.0, 0.5, 20.0)
    ambient_only = [PointLight(f"lamp {i}", True, (1.0, 1.0, 1.0), 0.5, 0.0, (0.5 + i, 1.0, 2.0),
                               Attenuation(1.0, 0.0, 0.0)) for i in range(4)]
    return Scene("bright checker", camera, Ground((0.0, 0.0, 0.0), (4.0, 3.0), texture), Material(0.0, 0.0),
                 DirectionalLight((1.0, 1.0, 1.0), 0.5, 0.5, (0.0, -1.0, 0.0)), ambient_only)


@pytest.mark.parametrize("method", ["forward", "vertex", "deferred"])
def test_bright_light_over_a_magnified_checker_matches_reference(renderer, tmp_path, method):
    cells = (np.arange(5)[:, None] + np.arange(7)[None, :]) % 2  # 7 x 5 texels: not square, not a power of 2
    texture = tmp_path / "checker.png"
    write_png(texture, np.repeat((255 * cells).astype(np.uint8)[..., None], 3, axis=2))
    scene = bright_checker_scene(str(texture))
    size = (240, 160)
    reference, mask = render_reference(scene, size)
    between = (reference[mask] > 0.02) & (reference[mask] < 0.98)  # neither black nor clipped: the filter shows
    assert between.all(axis=1).mean() > 0.1, "the view must show the texel transitions"
    result = measure(renderer, scene, size, method=method)
    assert result.pixels > 0.3 * size[0] * size[1] and result.non_finite == 0
    assert result.max_steps <= 1, (method, result)  # llvmpipe's GL_LINEAR: 4 steps off in all three


def asymmetric_scene(lights: list[PointLight] | None = None) -> Scene:
    """Up leans 37 degrees towards the view (not orthogonal to it), the target is off the ground's centre, the
    sun and every light are off every axis: a view basis that swapped, dropped or mis-signed a component, or
    assumed up orthogonal to the view, would show here."""
    camera = Camera((3.3, 6.1, -4.7), (7.9, 0.0, 9.4), (0.45, 0.5, 0.75), 52.0, 0.5, 60.0)
    default_lights = [
        PointLight("a", True, (1.0, 0.6, 0.2), 0.05, 0.9, (2.3, 1.7, 6.9), Attenuation(1.0, 0.3, 0.05),
                   Motion((0.3, -0.2, 0.9), 1.5, 0.7, 0.4)),
        PointLight("b", True, (0.2, 0.5, 1.0), 0.02, 1.1, (8.1, 0.9, 14.3), Attenuation(0.8, 0.1, 0.2)),
    ]
    return Scene("asymmetric", camera, Ground((0.0, 0.0, 1.0), (10.0, 20.0), CHECKER), Material(0.7, 24.0),
                 DirectionalLight((0.9, 0.8, 0.7), 0.1, 0.3, (-0.4, -0.8, 0.3)),
                 default_lights if lights is None else lights)


@pytest.mark.parametrize("method", ["forward", "culled", "deferred", "deferred:position=depth"])
def test_asymmetric_camera_matches_reference(renderer, method):
    scene = asymmetric_scene()
    view = np.subtract(scene.camera.target, scene.camera.position)
    assert abs(np.dot(view, scene.camera.up)) > 0.3 * np.linalg.norm(view) * np.linalg.norm(scene.camera.up)
    for size, time in (((160, 100), 0.0), ((97, 131), 2.3)):  # a portrait, odd size too
        result = measure(renderer, scene, size, time, method)
        assert result.pixels > 0.2 * size[0] * size[1] and result.non_finite == 0
        assert result.max_steps <= 1, (method, size, result)
        image = renderer.render(scene, size, time)
        assert np.abs(image.astype(int) - image[:, ::-1].astype(int)).mean() > 5  # not mirror-symmetric


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_the_screens_up_is_the_cameras_up_projected(renderer, side):
    """Checked without the shared view basis: a point on the ground in the plane of the view and the camera's
    up (the target plus t times right x +y, with right = view x up as gluLookAt defines it) is drawn in the
    middle column, above the centre when it lies towards the up vector; the target itself at the centre."""
    camera = asymmetric_scene().camera
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (camera.position, camera.target, camera.up))
    right = np.cross(target - eye, up)
    along = np.cross(right, (0.0, 1.0, 0.0))
    along *= side / np.linalg.norm(along)
    size = (200, 120)
    for t in (0.0, 1.5):
        point = target + t * along
        spot = PointLight("spot", True, (1.0, 1.0, 1.0), 0.0, 1.0, (point[0], 0.02, point[2]),
                          Attenuation(1e-4, 0.0, 40.0))
        scene = replace(asymmetric_scene([spot]), sun=DirectionalLight((0.0, 0.0, 0.0), 0.0, 0.0, (0.0, -1.0, 0.0)),
                        material=Material(0.0, 1.0))
        image = renderer.render(scene, size, 0.0).astype(int).sum(axis=2)
        row, column = np.unravel_index(np.argmax(image), image.shape)
        assert abs(column - (size[0] - 1) / 2) <= 1.5, (t, side, row, column)
        if t == 0.0:
            assert abs(row - (size[1] - 1) / 2) <= 1.5, (row, column)
        else:
            towards_up = np.dot(along, up) > 0  # moving along +up's ground trace goes up the screen
            assert (row < size[1] / 2 - 3) == towards_up, (side, row)
