"""Each method driven into the region where it fails, and the measured behaviour asserted.

Every render here is also read back as float32: no pixel may come from a NaN or an infinity, whether or
not the 8-bit target would have hidden it.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scene_edits import with_light

from lighteditor.gpu.deferred import GBufferRangeError
from lighteditor.gpu.forward import TooManyLightsError
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.accuracy import compare, interior
from lighteditor.maths.reference import render_reference, to_8bit
from lighteditor.scene.falloff import ATTENUATION_FLOOR
from lighteditor.scene.generate import light_field
from lighteditor.scene.model import Attenuation, Camera, DirectionalLight, Ground, Material, PointLight, Scene
from lighteditor.scene.presets import load_preset, save_preset
from lighteditor.util.resources import presets_dir

pytestmark = pytest.mark.gl

GRID64 = presets_dir() / "grid64.json"
PER_PIXEL = ["forward", "culled", "deferred", "deferred:normals=u8,position=depth", "deferred:normals=f16"]
EVERY_METHOD = [*PER_PIXEL, "vertex:cells=10"]


def render_both(renderer, scene, size, method, time=0.0):
    options = RenderOptions.parse(method)
    return renderer.render(scene, size, time, options), renderer.render(scene, size, time, options, linear=True)


def measure(renderer, scene, size, method, reference=None):
    image, linear = render_both(renderer, scene, size, method)
    ref, mask = reference if reference is not None else render_reference(scene, size)
    result = compare(image, ref, mask, linear)
    assert result.non_finite == 0, (method, result)
    assert np.isfinite(linear).all()
    return result


def one_light_scene(position, attenuation=None, material=None, textured=False) -> Scene:
    """A plain 10 x 20 ground seen from above at an angle, one white-ish light."""
    camera = Camera((5.0, 6.0, 2.0), (5.0, 0.0, 10.0), (0.0, 1.0, 0.0), 60.0, 0.5, 50.0)
    light = PointLight("probe", True, (1.0, 0.8, 0.6), 0.1, 0.8, position,
                       attenuation or Attenuation(1.0, 0.7, 1.8))
    return Scene("probe", camera, Ground((0.0, 0.0, 0.0), (10.0, 20.0), "checker" if textured else None),
                 material or Material(0.0, 0.0), DirectionalLight((1.0, 1.0, 1.0), 0.02, 0.05, (-1.0, -1.0, 0.0)),
                 [light])


def moved(scene: Scene, offset: float) -> Scene:
    """The same scene `offset` units from the world origin along x and z."""
    shift = np.array([offset, 0.0, offset])
    def move(v):
        return tuple((np.asarray(v, dtype=np.float64) + shift).tolist())

    return replace(scene, camera=replace(scene.camera, position=move(scene.camera.position),
                                         target=move(scene.camera.target)),
                   ground=replace(scene.ground, origin=move(scene.ground.origin)),
                   point_lights=[replace(light, position=move(light.position)) for light in scene.point_lights])


# ------------------------------------------------------------------------------------------ vertex

def test_vertex_loses_the_highlight_of_a_light_close_above_a_coarse_ground(renderer):
    """A light 0.3 above the tutorial's one quad, off every vertex of the meshes tried.

    Measured: with 1 cell the light adds 12% of what it should at the pixel under it (the pool of light
    falls between the corners; 141 steps off at worst); each refinement lowers the RMSE (17.7, 17.0, 6.6,
    3.8, 0.44, 0.05 steps at 1, 2, 4, 16, 64, 256 cells); at 256 cells the light under it is 0.8% short
    and the worst pixel 2 steps off.
    """
    position = (5.3, 0.3, 10.7)
    scene = one_light_scene(position, material=Material(0.5, 32.0))
    dark = with_light(scene, 0, enabled=False)
    size = (160, 120)
    reference = render_reference(scene, size)
    base = render_reference(dark, size)[0]
    ys, xs = np.nonzero(reference[1])
    under = np.argmax(reference[0][reference[1]].sum(axis=1))  # the pixel where the light peaks
    pixel = (ys[under], xs[under])
    wanted = float((reference[0] - base)[pixel].max())
    results, added = [], []
    for cells in (1, 2, 4, 16, 64, 256):
        image, linear = render_both(renderer, scene, size, f"vertex:cells={cells}")
        results.append(compare(image, *reference, linear))
        added.append(float((linear - base)[pixel].max()))
        assert results[-1].non_finite == 0
    assert added[0] < 0.2 * wanted, (added, wanted)
    assert results[0].max_steps > 100
    rmse = [r.rmse_steps for r in results]
    assert all(a > b for a, b in itertools.pairwise(rmse)), rmse
    assert added[-1] == pytest.approx(wanted, rel=0.02)
    assert results[-1].max_steps <= 4 and results[-1].within_one_step > 0.99, results[-1]


# ------------------------------------------------------------------------------------------ culled

@pytest.mark.parametrize("eps", [0.02, 0.08])
def test_culled_cut_at_a_high_eps_is_bounded_by_eps_times_the_lights_skipped(renderer, eps):
    """What culling removes is never negative and never more than eps per skipped light, per channel.

    Measured: the cut reaches a visible fraction of eps (the test would not see a broken bound otherwise)
    and the 8-bit image is off by more than a step: eps here is far above half a step.
    """
    scene = light_field(300, light_range=3.0, seed=11, size=(30.0, 30.0), textured=False)
    size = (160, 90)
    reference, mask = render_reference(scene, size)
    image, linear = render_both(renderer, scene, size, f"culled:eps={eps}")
    assert np.isfinite(linear).all()
    bins = renderer.method("culled").last_bins
    skipped = len(scene.point_lights) - bins.lights_per_pixel(size)
    inside = interior(mask)
    cut = (reference - linear)[inside]  # H x W x 3 -> k x 3
    bound = eps * skipped[inside][:, None]
    assert cut.min() >= -1e-4
    assert (cut <= bound + 1e-4).all(), float((cut - bound).max())
    assert cut.max() > 0.1 * eps
    assert skipped[inside].min() > 0
    assert compare(image, reference, mask, linear).max_steps > 1


# ------------------------------------------------------------------------------------------ deferred

def test_deferred_u8_normals_f16_positions_lose_precision_with_distance_unless_camera_relative(renderer):
    """grid64 moved 0 .. 10,000 units from the world origin, G-buffer with 8-bit normals and f16 positions.

    Measured: storing world positions (camera_relative=false), the RMSE grows with every step away from
    the origin (about 0.3, 2, 12, 37 steps at 0, 100, 1000, 10000) and the worst pixel passes 100 steps;
    camera-relative positions give the same error at every distance (about 0.7 RMSE, 8 worst).
    """
    base = load_preset(GRID64)
    size = (160, 90)
    world, relative = [], []
    for offset in (0.0, 100.0, 1000.0, 10000.0):
        scene = moved(base, offset)
        reference = render_reference(scene, size)
        world.append(measure(renderer, scene, size, "deferred:normals=u8,position=f16,camera_relative=false",
                             reference))
        relative.append(measure(renderer, scene, size, "deferred:normals=u8,position=f16", reference))
    world_rmse = [r.rmse_steps for r in world]
    assert all(a < b for a, b in itertools.pairwise(world_rmse)), world_rmse
    assert world[-1].max_steps > 100 and world_rmse[-1] > 10 * world_rmse[0]
    relative_rmse = [r.rmse_steps for r in relative]
    assert max(relative_rmse) - min(relative_rmse) < 0.05, relative_rmse
    assert max(r.max_steps for r in relative) <= 10 and max(relative_rmse) < 1.0


def test_deferred_f16_positions_refuse_coordinates_float16_cannot_hold(renderer):
    scene = moved(load_preset(GRID64), 100_000.0)
    with pytest.raises(GBufferRangeError, match="65504"):
        renderer.render(scene, (32, 20), 0.0, RenderOptions.parse("deferred:position=f16,camera_relative=false"))
    result = measure(renderer, scene, (160, 90), "deferred:position=f16")  # camera-relative: fine
    assert result.max_steps <= 10


# ------------------------------------------------------------------------------------------ every method

@pytest.mark.parametrize("method", EVERY_METHOD)
def test_a_light_exactly_on_the_surface(renderer, method):
    """The light at y = 0, at a vertex of the 10 x 10 mesh and under the centre pixel's ray.

    Where the pixel is the light, the direction to it is undefined: the reference takes the limit from
    above (full diffuse), the GPU's interpolated position misses the light by float32 rounding and gets
    the limit along the surface (no diffuse). Measured: per-pixel methods differ at that one pixel only.
    vertex evaluates the light at the vertex itself and takes the limit from above, as the reference.
    """
    scene = one_light_scene((5.0, 0.0, 10.0))
    size = (161, 121)  # odd: the centre pixel's ray is the view axis, which meets the light
    reference, mask = render_reference(scene, size)
    image, linear = render_both(renderer, scene, size, method)
    assert np.isfinite(linear).all()
    off = np.abs(image.astype(int) - to_8bit(reference).astype(int)).max(axis=-1) * interior(mask)
    if method.startswith("vertex"):
        assert linear.max() == pytest.approx(reference.max(), rel=0.01)
        return
    rows, columns = np.nonzero(off > 1)
    assert set(zip(rows.tolist(), columns.tolist(), strict=True)) <= {(60, 80)}


@pytest.mark.parametrize("method", EVERY_METHOD)
@pytest.mark.parametrize("height", [0.0, 0.3])
def test_constant_zero_attenuation_right_at_the_light(renderer, method, height):
    """constant = linear = 0, exp = 1 (the physical 1/d^2) with the light on or just above the ground.

    The divisor reaches 0 at the light; shader and reference floor it at ATTENUATION_FLOOR. Measured:
    finite everywhere, bounded by peak / floor, per-pixel methods exact to a step; vertex spreads the
    vertex nearest the light's huge value over its cells (hundreds of steps off).
    """
    scene = one_light_scene((5.0, height, 10.0), Attenuation(0.0, 0.0, 1.0))
    size = (161, 121)
    image, linear = render_both(renderer, scene, size, method)
    reference, mask = render_reference(scene, size)
    result = compare(image, reference, mask, linear)
    assert result.non_finite == 0 and np.isfinite(linear).all()
    assert linear.max() <= 1.2 / ATTENUATION_FLOOR
    if method.startswith("vertex"):
        assert result.max_steps > 100
    else:
        assert result.max_steps <= 1, result
        assert image.max() == 255  # the light's neighbourhood saturates, as in the reference


@pytest.mark.parametrize("method", EVERY_METHOD)
@pytest.mark.parametrize("power", [0.0, 10000.0])
def test_specular_power_zero_and_ten_thousand(renderer, method, power):
    """Power 0 makes the highlight a step (s^0 = 1 wherever s > 0); 10,000 a speck that underflows to 0.

    GLSL's pow is undefined for a base <= 0 and for 0^0: the shader only calls it for s > 0. Measured:
    per-pixel methods within a step; vertex off by tens of steps at 10 x 10 cells (power 0: ~30).
    """
    scene = one_light_scene((5.0, 1.0, 10.0), material=Material(0.5, power), textured=True)
    result = measure(renderer, scene, (161, 121), method)
    if method.startswith("vertex"):
        assert result.max_steps <= 60
    else:
        assert result.max_steps <= 1, result


@pytest.mark.parametrize("method", EVERY_METHOD)
def test_coordinates_of_a_million(renderer, method):
    """grid64 a million units from the origin: camera-relative rendering gives the same picture.

    Measured: the same pixels as at the origin (at most a step apart); with camera_relative=false float32
    positions 1e6 from the origin are 1/16 apart and the image is tens of steps off.
    """
    size = (160, 90)
    near, far = load_preset(GRID64), moved(load_preset(GRID64), 1e6)
    at_origin, _ = render_both(renderer, near, size, method)
    image, linear = render_both(renderer, far, size, method)
    assert np.isfinite(linear).all()
    assert np.abs(image.astype(int) - at_origin.astype(int)).max() <= 1
    if method.startswith("vertex"):
        return
    reference = render_reference(far, size)
    assert compare(image, *reference, linear).max_steps <= 1
    world = measure(renderer, far, size, method + (",camera_relative=false" if ":" in method
                                                   else ":camera_relative=false"), reference)
    assert world.max_steps > 10


# ------------------------------------------------------------------------------------------ many lights

@pytest.fixture(scope="module")
def ten_thousand():
    scene = light_field(10_000, light_range=1.5, seed=4, size=(60.0, 60.0))
    size = (80, 45)
    return scene, size, render_reference(scene, size)


@pytest.mark.parametrize("method", ["forward", "forward:upload=texture"])
def test_ten_thousand_lights_render_forward(renderer, ten_thousand, method):
    """forward (auto: past the uniform block's 1024 lights, the texture storage) renders them exactly."""
    scene, size, reference = ten_thousand
    result = measure(renderer, scene, size, method, reference)
    assert result.pixels > 1000
    assert result.max_steps <= 1, result


@pytest.mark.parametrize(("method", "worst"), [("culled", 2), ("deferred", 8),
                                               ("culled:eps=0.0001", 1), ("deferred:eps=0.0001", 1)])
def test_ten_thousand_lights_render_culled_and_deferred(renderer, ten_thousand, method, worst):
    """eps bounds each skipped light, not their sum: here about 130 lights reach each pixel at 1/512 and
    thousands more add a little each. Measured: culled 2 steps off (its tiles keep more of the tails),
    deferred 7 (its volumes are exact); at eps = 1e-4 both are within a step.
    """
    scene, size, reference = ten_thousand
    result = measure(renderer, scene, size, method, reference)
    assert result.pixels > 1000
    assert result.max_steps <= worst, result


@pytest.mark.parametrize("upload", ["uniforms", "arrays", "block"])
def test_ten_thousand_lights_are_refused_clearly_by_the_fixed_storages(renderer, ten_thousand, upload):
    scene, size, _ = ten_thousand
    message = rf"10000 point lights do not fit in upload={upload}, which holds 1024"
    with pytest.raises(TooManyLightsError, match=message):
        renderer.render(scene, size, 0.0, RenderOptions.parse(f"forward:upload={upload}"))


def test_ten_thousand_lights_refused_in_one_line_on_the_command_line(ten_thousand, tmp_path: Path, capsys):
    from lighteditor.cli.commands import main

    scene, _, _ = ten_thousand
    preset = tmp_path / "many.json"
    save_preset(scene, preset)
    code = main(["render", str(preset), "-o", str(tmp_path / "x.png"), "--size", "32x18",
                 "--method", "forward:upload=block"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0 and len(err) == 1 and "10000 point lights" in err[0]
    assert not (tmp_path / "x.png").exists()
    assert main(["render", str(preset), "-o", str(tmp_path / "y.png"), "--size", "32x18", "--method", "culled"]) == 0


TINY_NEAR_METHODS = ["forward", "culled", "culled:budget=0.5", "culled:eps=0.002", "deferred", "deferred:position=f32",
                     "auto"]


@pytest.mark.parametrize("near", [1e-3, 1e-6, 1e-12, 1e-20])
def test_a_tiny_near_plane_keeps_every_method_within_a_step(renderer, near):
    """A near far below 1 against what the camera sees: the 24-bit depth buffer no longer tells the ground's
    distances apart, and float64 cannot unproject the near plane past far/near ~ 1e16. Deferred lost the far
    ground (its depth test against the cleared 1.0) and the lights where volume and ground depths blurred;
    culled's tiles lost every light at 1e-20. Each method now stays within 1 step; position=depth, which can
    only rebuild positions from that depth, refuses and says why."""
    scene = load_preset(presets_dir() / "tutorial20-elevated.json")
    scene = replace(scene, camera=Camera(scene.camera.position, scene.camera.target, scene.camera.up,
                                         scene.camera.fov_y, near, scene.camera.far))
    size = (160, 100)
    reference = render_reference(scene, size)
    for method in TINY_NEAR_METHODS:
        result = measure(renderer, scene, size, method, reference)
        assert result.max_steps <= 1, (method, near, result)
    with pytest.raises(GBufferRangeError, match=r"position=depth: camera\.near .* use position=f32"):
        renderer.render(scene, size, 0.0, RenderOptions.parse("deferred:position=depth"))
