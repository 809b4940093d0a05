"""Every rendering method and setting held to the float64 reference, with the threshold it honestly meets.

Exact methods (every forward upload, culled at the default eps, deferred with a float32 or depth position)
stay within one 8-bit step, as forward does. vertex converges as the ground is refined; deferred with float16
positions loses a few steps where light changes fast. Failure regions are in test_stability.py.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import lighteditor
from lighteditor.gpu.culled import aligned_lists, eps_bins
from lighteditor.gpu.deferred import VOLUME_CIRCUMRADIUS, VOLUME_INDICES, VOLUME_VERTICES
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.light_storage import capacity_for
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.registry import REGISTRY
from lighteditor.maths.accuracy import compare
from lighteditor.maths.culling import bin_lights, screen_bounds
from lighteditor.maths.reference import ground_hits, render_reference
from lighteditor.scene.generate import light_field, random_scene
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Camera
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset, presets_dir

pytestmark = pytest.mark.gl

GRID64 = presets_dir() / "grid64.json"
EXACT = [
    "forward:upload=uniforms", "forward:upload=arrays", "forward:upload=block", "forward:upload=texture",
    "culled", "culled:tile=7", "culled:tile=64",
    "deferred", "deferred:position=depth", "deferred:normals=f16", "deferred:normals=u8",
    "deferred:normals=u8,position=depth",
]
FLOAT16_POSITIONS = ["deferred:position=f16", "deferred:normals=u8,position=f16"]
RANDOM_SCENES = 25
SMALL = (96, 64)


@functools.cache
def preset_reference(preset: str, size: tuple[int, int], time: float) -> tuple[np.ndarray, np.ndarray]:
    """A shipped preset's float64 reference, computed once for all the methods held to it (read-only: shared)."""
    ref, mask = render_reference(load_preset(presets_dir() / preset), size, time)
    ref.setflags(write=False)
    mask.setflags(write=False)
    return ref, mask


def measure(renderer, scene, size, method, time=0.0, reference=None):
    options = RenderOptions.parse(method)
    image = renderer.render(scene, size, time, options)
    linear = renderer.render(scene, size, time, options, linear=True)
    ref, mask = reference if reference is not None else render_reference(scene, size, time)
    return compare(image, ref, mask, linear)


@pytest.fixture(scope="module")
def random_cases():
    """Random scenes (half textured) with their references, shared by the methods."""
    rng = np.random.default_rng(404)
    cases = []
    for i in range(RANDOM_SCENES):
        scene = random_scene(rng, textured=i % 2 == 1)
        time = float(rng.uniform(0, 20))
        cases.append((scene, time, render_reference(scene, SMALL, time)))
    return cases


@pytest.mark.parametrize("method", EXACT)
@pytest.mark.parametrize("preset", ["tutorial20.json", "tutorial20-elevated.json", "grid64.json"])
def test_exact_methods_hold_one_step_on_the_presets(renderer, method, preset):
    result = measure(renderer, load_preset(presets_dir() / preset), (320, 200), method, time=1.3,
                     reference=preset_reference(preset, (320, 200), 1.3))
    assert result.pixels > 2000
    assert result.non_finite == 0
    assert result.max_steps <= 1, result


@pytest.mark.parametrize("method", EXACT)
def test_exact_methods_hold_one_step_on_random_scenes(renderer, random_cases, method):
    worst = 0
    for scene, time, reference in random_cases:
        result = measure(renderer, scene, SMALL, method, time, reference)
        assert result.non_finite == 0
        worst = max(worst, result.max_steps)
    assert worst <= 1, worst


@pytest.mark.parametrize("method", FLOAT16_POSITIONS)
def test_float16_positions_cost_a_few_steps(renderer, random_cases, method):
    # Measured: worst 4 steps on these scenes, 5 on grid64 at 320x200, with 99% of pixels within one.
    results = [measure(renderer, scene, SMALL, method, time, ref) for scene, time, ref in random_cases]
    results.append(measure(renderer, load_preset(GRID64), (320, 200), method,
                           reference=preset_reference(GRID64.name, (320, 200), 0.0)))
    assert all(r.non_finite == 0 for r in results)
    assert max(r.max_steps for r in results) <= 8
    assert min(r.within_one_step for r in results if r.pixels) >= 0.98


@pytest.mark.parametrize("preset", ["tutorial20-elevated.json", "grid64.json"])
def test_vertex_converges_to_the_reference_as_the_ground_is_refined(renderer, preset):
    scene = load_preset(presets_dir() / preset)
    size = (240, 150)
    reference = render_reference(scene, size)
    errors = [measure(renderer, scene, size, f"vertex:cells={k}", reference=reference) for k in (1, 4, 16, 64, 256)]
    rmse = [e.rmse_steps for e in errors]
    assert all(e.non_finite == 0 for e in errors)
    assert all(a > b for a, b in itertools.pairwise(rmse)), rmse
    assert errors[0].max_steps > 50  # one quad: the lights' pools are gone
    # Measured at 256 cells: worst 1 step (elevated tutorial) and 6 (grid64, lights 0.4 above the ground).
    assert errors[-1].max_steps <= 8 and errors[-1].within_one_step >= 0.99, errors[-1]


def test_vertex_with_one_cell_is_gouraud_on_the_tutorial_quad(renderer):
    """k = 1 lights the tutorial's four corners only: smooth, and off wherever the light peaks."""
    scene = load_preset(default_preset())
    result = measure(renderer, scene, (320, 200), "vertex")
    assert result.non_finite == 0
    assert result.max_steps > 10


@pytest.mark.parametrize("method", ["forward", "vertex:cells=8", "culled:eps=0.01,tile=32",
                                    "deferred:normals=u8,position=depth"])
def test_every_method_is_selectable_from_the_api_and_the_command_line(renderer, method, tmp_path: Path):
    from PIL import Image

    from lighteditor.cli.commands import main

    scene = load_preset(GRID64)
    size = (64, 40)
    expected = renderer.render(scene, size, 0.5, RenderOptions.parse(method))
    assert np.array_equal(lighteditor.render(scene, size, 0.5, method=method), expected)
    linear = lighteditor.render_linear(scene, size, 0.5, method=method)
    assert linear.dtype == np.float32 and np.isfinite(linear).all()
    out = tmp_path / "out.png"
    assert main(["render", str(GRID64), "-o", str(out), "--size", "64x40", "--time", "0.5",
                 "--method", method]) == 0
    with Image.open(out) as image:
        assert np.array_equal(np.asarray(image), expected)


@pytest.mark.parametrize("text", ["forward", "forward:upload=uniforms", "vertex:cells=32", "culled:eps=0.002,tile=8",
                                  "deferred:normals=u8,position=depth", "deferred:normals=f16,position=f16,eps=0.01",
                                  "culled:camera_relative=false"])
def test_method_labels_parse_back(text):
    options = RenderOptions.parse(text)
    assert RenderOptions.parse(options.label()) == options
    assert options.label() == text


def test_the_shader_is_built_for_the_scenes_light_count(renderer):
    for count, capacity in ((5, 8), (9, 16)):
        renderer.render(light_field(count, seed=3), (32, 20), 0.0, RenderOptions.parse("forward"))
        keys = [dict(defines) for _, fs, defines in renderer.gpu.program_keys() if fs == "lighting.fs"]
        wanted = {"POINT_LIGHTS_IN_BLOCK": "1", "MAX_POINT_LIGHTS": str(capacity)}
        assert any(wanted.items() <= key.items() for key in keys)
        assert capacity_for(count) == capacity


def test_lights_out_of_view_are_skipped_by_culled_and_deferred(renderer):
    scene = light_field(64, seed=5)
    # Half the lights far off the ground, where their short reach meets nothing visible.
    scene = replace(scene, point_lights=[
        replace(light, position=(light.position[0] + 500.0, *light.position[1:])) if k % 2 == 0 else light
        for k, light in enumerate(scene.point_lights)])
    size = (160, 90)
    renderer.render(scene, size, 0.0, RenderOptions.parse("culled"))
    bins = renderer.method("culled").last_bins
    assert not bins.kept[::2].any() and bins.kept[1::2].sum() > 16
    renderer.render(scene, size, 0.0, RenderOptions.parse("deferred"))
    volumes, full_screen = renderer.method("deferred").last_counts
    assert volumes + full_screen == bins.kept.sum()
    result = measure(renderer, scene, size, "culled")
    assert result.max_steps <= 1


def test_binning_is_conservative_at_every_ground_pixel():
    """No numpy-only shortcut: every pixel within a light's radius lists that light in its tile."""
    rng = np.random.default_rng(7)
    size = (200, 120)
    for _ in range(12):
        scene = random_scene(rng, textured=False, max_lights=24)
        table = LightTable.from_scene(scene)
        if not len(table):
            continue
        time = float(rng.uniform(0, 10))
        eps = float(rng.choice([1 / 512, 0.01, 0.05]))
        tile = int(rng.choice([8, 16, 32]))
        frame = frame_inputs(scene, table, size, time)
        radii = table.radii(scene.material.specular_intensity, eps)
        bounds = screen_bounds(frame.view_projection, frame.ground_world[:3, 3], scene.ground.size,
                               frame.light_positions, radii, size)
        bins = bin_lights(bounds, size, tile, frame.view_projection, float(frame.ground_world[1, 3]))
        hits = ground_hits(scene, size)
        rows, columns = np.nonzero(hits.mask)
        tile_rows = (size[1] - 1 - rows) // tile  # gl_FragCoord counts rows from the bottom
        tile_columns = columns // tile
        distance = np.linalg.norm(hits.points[:, None, :] - table.positions_at(time)[None, :, :], axis=2)
        for p, light in zip(*np.nonzero(distance < radii[None, :]), strict=True):
            first, count = bins.ranges[tile_rows[p], tile_columns[p]]
            listed = np.concatenate([bins.indices[: bins.global_count], bins.indices[first:first + count]])
            assert light in listed, (scene, eps, tile, p, light)


def test_light_volume_contains_the_unit_sphere():
    a, b, c = (VOLUME_VERTICES[VOLUME_INDICES.reshape(-1, 3)[:, k]].astype(np.float64) for k in range(3))
    normal = np.cross(b - a, c - a)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    distance = np.einsum("ij,ij->i", a, normal)
    assert len(distance) == 20
    assert (distance > 0).all()  # wound counter-clockwise seen from outside
    assert distance.min() >= 1.0 - 1e-6
    assert abs(VOLUME_CIRCUMRADIUS - 1.2584) < 1e-3  # 1 / the inradius of a unit icosahedron


def test_the_editors_method_menu_offers_labels_that_parse_back():
    from lighteditor.editor.app import METHOD_CHOICES

    for text in METHOD_CHOICES:
        assert RenderOptions.parse(text).label() == text
    assert {RenderOptions.parse(text).method for text in METHOD_CHOICES} == set(REGISTRY)


def test_the_tile_lists_start_at_multiples_of_four_and_keep_their_lights():
    """culled uploads each list aligned to four (lighting.fs fetches four indices at once), the part evaluated
    without highlights (a list's last lights) aligned too: same lights, in the same order."""
    rng = np.random.default_rng(4)
    counts = rng.integers(0, 9, size=(5, 7))
    plain = rng.integers(0, counts + 1)
    plain[0, 0], counts[0, 0] = 3, 3  # a list of only lights without highlights
    global_count = 3
    indices = rng.integers(0, 50, size=global_count + int(counts.sum())).astype(np.int32)
    first = global_count + np.cumsum(counts.ravel()) - counts.ravel()
    ranges = np.stack([first.reshape(5, 7), counts], axis=-1).astype(np.int32)
    aligned, out = aligned_lists(ranges, indices, global_count, plain)
    assert (aligned[..., 0::2] % 4 == 0).all() and (aligned[..., 0] >= 4).all()
    assert np.array_equal(aligned[..., 1], counts - plain) and np.array_equal(aligned[..., 3], plain)
    assert np.array_equal(out[:global_count], indices[:global_count])
    for (old_first, count), (new_first, full, after, without) in zip(ranges.reshape(-1, 2), aligned.reshape(-1, 4),
                                                                     strict=True):
        assert after >= new_first + full  # the parts do not overlap
        assert np.array_equal(out[new_first:new_first + full], indices[old_first:old_first + full])
        assert np.array_equal(out[after:after + without], indices[old_first + full:old_first + count])
    unsplit, _ = aligned_lists(ranges, indices, global_count)
    assert np.array_equal(unsplit[..., 1], counts) and not unsplit[..., 3].any()


def test_culled_with_lights_that_reach_every_tile_matches_forward(renderer):
    """At eps, lights whose reach covers the whole view are listed once, as global lights (and the tiles'
    own lists follow them, aligned): every light still counts once at every pixel."""
    scene = replace(light_field(12, light_range=5.0), camera=Camera((20.0, 6.0, 18.0), (20.0, 0.0, 21.0)))  # the
    # ground fills the view
    size = (96, 60)
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, 0.0)
    bins = eps_bins(scene, frame, 1e-3, 16)
    assert 1 <= bins.global_count < 12 and len(bins.indices) > bins.global_count
    culled = renderer.render(scene, size, 0.0, RenderOptions.parse("culled:eps=0.001"), linear=True)
    forward = renderer.render(scene, size, 0.0, RenderOptions.parse("forward"), linear=True)
    table = LightTable.from_scene(scene)
    local = np.setdiff1d(np.arange(len(table)), bins.indices[:bins.global_count])
    without_globals = renderer.render(scene, size, 0.0, RenderOptions.parse("forward"), linear=True,
                                      lights=table.subset(local))
    off = np.abs(culled - forward).max()
    assert off <= len(table) * 1e-3  # each light skipped somewhere adds less than eps there
    assert off < 0.1 * np.abs(without_globals - forward).max()  # the global lights are all there
