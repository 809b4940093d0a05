"""culled:bilinear=true: a light left out may be added as the bilinear interpolation of its exact values at the
corners of its tile's ground box, charged budget_kernel.curvature_cost. Checked here: the curvature bound against
the interpolation's real error at points of boxes near and far from random lights (shiny, dull, ambient, lights
that never fade); the budget's guarantee at every ground pixel and channel against the float64 sum of the lights
(the tree's random fields and the bench's field towards the horizon and from above, moving lights too); the GL
image within one step of the reference and within B/255 of forward."""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import replace
from types import SimpleNamespace

import moderngl
import numpy as np
import pytest
from scene_edits import with_light, with_part
from test_light_tree import (
    FIELDS,  # the tree's random fields (pytest puts tests/ on the path)
    assert_within_a_step_and_the_budget,
)

from lighteditor.bench.tree_field import tree_field
from lighteditor.gpu.culled import frame_budget
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths import budget, culling
from lighteditor.maths import budget_kernel as bk
from lighteditor.maths.budget import Boxes, inherit_corners
from lighteditor.maths.reference import ground_hits, light_parts
from lighteditor.scene.falloff import STEP_8BIT, attenuation_for_range
from lighteditor.scene.generate import light_field
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Attenuation, Camera, Material

SIZE = (192, 108)  # tiles small enough against these fields for bilinear far lights to pay


def _bench_field(view: str) -> object:
    return tree_field(1500, view)


CASES = {**FIELDS, "bench-horizon": lambda: _bench_field("horizon"), "bench-above": lambda: _bench_field("above")}


def _interpolated(far: np.ndarray, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """lighting.fs's TileFarLight in float64: far is 5 x 4 (box, corners); x, z the points (k)."""
    x0, z0, x1, z1 = far[0]
    t = np.clip((x - x0) / (x1 - x0), 0, 1) if x1 > x0 else np.zeros_like(x)
    u = np.clip((z - z0) / (z1 - z0), 0, 1) if z1 > z0 else np.zeros_like(z)
    t, u = t[:, None], u[:, None]
    return (1 - t) * (1 - u) * far[1] + t * (1 - u) * far[2] + (1 - t) * u * far[3] + t * u * far[4]


def _worst_bilinear(scene, time: float, size=SIZE, budget_steps: float = 0.5, tile: int = 16, split: int = 1):
    """The largest gap, over every pixel seeing ground and every channel, between the exact float64 sum of the
    point lights and what culled:bilinear=true adds there (its listed lights exactly, with or without their
    highlight, plus the tile's bilinear far light at the pixel's ground point); the pixels checked; and how many
    tiles' far light is not one constant (the bilinear part is used)."""
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, time)
    bins = frame_budget(scene, frame, budget_steps, tile, approximate=True, bilinear=True, split=split)
    assert bins.far_light is None and bins.far_bilinear is not None
    assert bins.skipped_bound.max() <= budget_steps * STEP_8BIT
    hits = ground_hits(scene, size)
    dull = with_part(scene, "material", specular_intensity=0.0)
    points = hits.points - frame.origin  # the frame's coordinates, as the boxes are
    rows, columns = np.nonzero(hits.mask)
    listed_tile = bins.bins.tile  # tile / split where deep tiles were split
    tile_rows, tile_columns = (size[1] - 1 - rows) // listed_tile, columns // listed_tile
    ranges, plain = bins.bins.ranges, bins.bins.plain
    far = bins.far_bilinear.astype(np.float64)
    # Per pixel, how many times its tile lists each light with its highlight and without (the list's last `plain`),
    # and the tile's far light at its ground point: what culled adds there, tile by tile
    lights = len(LightTable.from_scene(scene))
    shiny_listed = np.zeros((len(rows), lights), np.int16)
    plain_listed = np.zeros((len(rows), lights), np.int16)
    added = np.zeros((len(rows), 3))
    tiles, tile_of = np.unique(np.stack([tile_rows, tile_columns], axis=1), axis=0, return_inverse=True)
    for t, (r, c) in enumerate(tiles):
        here = np.flatnonzero(tile_of.ravel() == t)
        first, count = ranges[r, c]
        listed = bins.bins.indices[first:first + count]
        without = plain[r, c]
        np.add.at(shiny_listed, (here[:, None], listed[None, :count - without]), 1)
        np.add.at(plain_listed, (here[:, None], listed[None, count - without:]), 1)
        added[here] = _interpolated(far[r, c], points[here, 0], points[here, 2])[:, :3]
    exact = np.zeros((len(rows), 3))
    shiny_parts, plain_parts = light_parts(scene, hits.points, time), light_parts(dull, hits.points, time)
    next(shiny_parts), next(plain_parts)  # the sun's: never left out
    for i, (part, plain_part) in enumerate(zip(shiny_parts, plain_parts, strict=True)):  # one light at a time
        exact += part
        added += shiny_listed[:, i, None] * part + plain_listed[:, i, None] * plain_part
    worst = float(np.abs(exact - added).max())
    corners = far[..., 1:, :3]
    varying = int((np.abs(corners - corners[..., :1, :]).max(axis=(2, 3)) > 1e-6).sum())
    return worst / STEP_8BIT, len(rows), varying


@pytest.mark.parametrize("name", list(CASES))
def test_the_budget_holds_at_every_pixel_with_bilinear_far_lights(name):
    scene = CASES[name]()
    for time in ((0.0, 0.8, 2.9) if name == "moving" else (0.0,)):
        worst, pixels, varying = _worst_bilinear(scene, time)
        assert pixels > 1000
        assert worst <= 0.5 + 1e-6, (name, time, worst)
        assert worst > 0.05, (name, worst)  # it does leave lights out
        assert varying > 0, name  # and some through their corners


@pytest.mark.parametrize("name", ["horizon", "ranges", "bench-horizon"])
def test_the_budget_holds_at_every_pixel_with_split_tiles(name, monkeypatch):
    """split=4: the tiles that would weigh many lights split into sub-tiles of 4 pixels, each its own list (from
    fewer lights than at 1280x720: these fields are small)."""
    monkeypatch.setattr(budget, "SPLIT_FROM", 48)
    scene = CASES[name]()
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    split = frame_budget(scene, frame, 0.5, 16, approximate=True, bilinear=True, split=4)
    assert split.bins.tile == 4  # some tiles were split: the lists are per sub-tile
    tiles = -(-SIZE[0] // 16) * -(-SIZE[1] // 16)
    assert len(np.unique(split.bins.ranges.reshape(-1, 2), axis=0)) > tiles  # more lists than 16-pixel tiles
    hits = ground_hits(scene, SIZE)
    whole = frame_budget(scene, frame, 0.5, 16, approximate=True, bilinear=True)
    assert split.bins.lights_per_pixel(SIZE)[hits.mask].mean() < whole.bins.lights_per_pixel(SIZE)[hits.mask].mean()
    for time in (0.0,):
        worst, pixels, varying = _worst_bilinear(scene, time, split=4)
        assert pixels > 1000
        assert worst <= 0.5 + 1e-6, (name, time, worst)
        assert worst > 0.05, (name, worst)  # it does leave lights out
        assert varying > 0, name  # and some through their corners


def test_small_tiles_ground_boxes_are_their_pixels_centres_and_lie_in_their_tiles():
    """With bilinear far lights a tile's ground box is that of its pixels' centres (what its fragments shade):
    a 2-pixel tile's lies within its 16-pixel tile's (the frustum widened by a pixel, and the centres'), and
    towards the horizon it is far shallower than an eighth of the frustum's."""
    scene = CASES["bench-horizon"]()
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    args = (frame.view_projection, frame.ground_world[:3, 3], scene.ground.size, SIZE)
    margin = culling.CENTRE_MARGIN
    for tiles in (budget.ground_footprints(*args, 16), budget.ground_footprints(*args, 16, margin)):
        small = budget.ground_footprints(*args, 2, margin)
        rows, columns = np.nonzero(small.sees_ground)
        box, tile = small.box[rows, columns], tiles.box[rows // 8, columns // 8]
        assert tiles.sees_ground[rows // 8, columns // 8].all()
        assert (box[:, :2] >= tile[:, :2] - 1e-9).all() and (box[:, 2:] <= tile[:, 2:] + 1e-9).all()
    frustum = budget.ground_footprints(*args, 16).box[rows // 8, columns // 8]
    deep = (frustum[:, 3] - frustum[:, 1]) > 10.0  # towards the horizon
    assert deep.any()
    assert np.median((box[deep, 3] - box[deep, 1]) / (frustum[deep, 3] - frustum[deep, 1])) < 1 / 8


def test_the_centres_margin_is_the_rasterizers_subpixel_step_and_only_ever_widens(monkeypatch):
    """CENTRE_MARGIN is one step of the subpixel grid the rasterizer snaps vertices to (GL_SUBPIXEL_BITS, 8
    assumed): a GL that reports fewer bits widens it (at most to GL's least, 4 bits), none narrows it, and the
    ground boxes of the centres widen with it (the footprints' cache knows the margin)."""
    monkeypatch.setattr(culling, "CENTRE_MARGIN", 2.0 ** -culling.SUBPIXEL_BITS)
    assert culling.CENTRE_MARGIN == 1 / 256
    culling.fit_centre_margin(12)
    assert culling.CENTRE_MARGIN == 1 / 256  # a finer grid: float32's rounding would come near
    culling.fit_centre_margin(6)
    assert culling.CENTRE_MARGIN == 1 / 64
    culling.fit_centre_margin(0)  # a GL that reports none: GL's least
    assert culling.CENTRE_MARGIN == 1 / 16
    culling.fit_centre_margin(8)
    assert culling.CENTRE_MARGIN == 1 / 16  # a process's bins hold on every context it drew with
    scene = CASES["bench-horizon"]()
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    args = (frame.view_projection, frame.ground_world[:3, 3], scene.ground.size, SIZE, 2)
    wide = budget.ground_footprints(*args, 1 / 16).box
    narrow = budget.ground_footprints(*args, 1 / 256).box
    seen = budget.ground_footprints(*args, 1 / 256).sees_ground
    assert (wide[seen][:, :2] <= narrow[seen][:, :2]).all() and (wide[seen][:, 2:] >= narrow[seen][:, 2:]).all()
    assert (wide[seen][:, 3] - wide[seen][:, 1] > narrow[seen][:, 3] - narrow[seen][:, 1] + 1e-9).mean() > 0.9
    # every level of a binning takes the margin in force when it began
    monkeypatch.setattr(budget, "_footprints", OrderedDict())
    frame_budget(scene, frame, 0.5, 16, approximate=True, bilinear=True)
    assert {(key[4], key[5]) for key in budget._footprints} == {(16 * scale, 1 / 16) for scale, _ in budget.LEVELS}


SHADED_POINT = """#version 330 core
in vec3 WorldPos0;
out vec4 FragColor;
void main() { FragColor = vec4(WorldPos0, 1.0); }
"""


def _shaded_points(renderer, scene, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, object]:
    """Where the GPU shades each ground pixel: the tutorial's vertex shader over the ground's triangles, writing
    the interpolated WorldPos0 to a float target. (rows from the bottom, columns, points), and the frame."""
    from lighteditor.gpu.resources import ground_mesh_data, vertex_format
    from lighteditor.gpu.uniforms import set_scene_uniforms

    ctx = renderer.ctx
    program = ctx.program(vertex_shader=renderer.gpu.shaders.read("lighting.vs"), fragment_shader=SHADED_POINT)
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, 0.0)
    set_scene_uniforms(program, scene, frame)
    vertices, indices = ground_mesh_data(scene.ground.size, 1)  # the ground culled draws (draw_ground, one cell)
    vertex_buffer, index_buffer = ctx.buffer(vertices.tobytes()), ctx.buffer(indices.tobytes())
    vao = ctx.vertex_array(program, [(vertex_buffer, *vertex_format(program))], index_buffer=index_buffer,
                           index_element_size=4)
    colour = ctx.texture(size, 4, dtype="f4")
    target = ctx.framebuffer([colour])
    try:
        target.use()
        target.viewport = (0, 0, *size)
        target.clear(0.0, 0.0, 0.0, 0.0)
        ctx.enable_only(moderngl.CULL_FACE)  # the tutorial's state, as Renderer.draw sets it
        vao.render(moderngl.TRIANGLES)
        data = np.frombuffer(target.read(components=4, dtype="f4"), np.float32).reshape(size[1], size[0], 4)
    finally:
        renderer.gpu.park()  # a framebuffer is released only while unbound
        for thing in (target, colour, vao, vertex_buffer, index_buffer, program):
            thing.release()
    rows, columns = np.nonzero(data[..., 3] > 0.0)
    return rows, columns, data[rows, columns, :3].astype(np.float64), frame


def _ground_around_the_eye(scene, side: float):
    x, _, z = scene.camera.position
    return replace(scene, ground=replace(scene.ground, origin=(x - side / 2, 0.0, z - side / 2), size=(side, side)))


def _low_eye_over_a_large_ground():
    """The bench's view from above brought down to 1 unit over a 500-unit ground."""
    scene = CASES["bench-above"]()
    camera = scene.camera
    (x, height, z), (tx, ty, tz) = camera.position, camera.target
    low = replace(camera, position=(x, 1.0, z), target=(tx, ty / height, tz), near=min(camera.near, 0.25))
    return _ground_around_the_eye(replace(scene, camera=low), 500.0)


def _a_far_larger_ground():
    """The bench's view from above over a 16,000-unit ground."""
    return _ground_around_the_eye(CASES["bench-above"](), 16000.0)


def _looking_at_the_ground_edge(side: float, pitch: float):
    """From 24 units over the middle of a ground `side` across, `pitch` degrees down, its far edge in view."""
    scene = CASES["bench-above"]()
    eye = (side / 2, 24.0, side / 2)
    yaw, down = math.radians(23.0), math.radians(pitch)
    ahead = (math.sin(yaw) * math.cos(down), -math.sin(down), math.cos(yaw) * math.cos(down))
    camera = replace(scene.camera, position=eye, target=tuple(e + 10.0 * a for e, a in zip(eye, ahead, strict=True)),
                     near=0.5, far=3.0 * side)
    return replace(scene, camera=camera, ground=replace(scene.ground, origin=(0.0, 0.0, 0.0), size=(side, side)))


SHADED_SCENES = {"low-eye": _low_eye_over_a_large_ground, "large-ground": _a_far_larger_ground,
                 "ground-edge": lambda: _looking_at_the_ground_edge(500.0, 20.0),
                 "far-ground-edge": lambda: _looking_at_the_ground_edge(16000.0, 5.0)}


@pytest.mark.gl
@pytest.mark.parametrize("name", ["bench-horizon", "bench-above", *SHADED_SCENES])
def test_every_fragment_is_shaded_inside_its_tiles_ground_box(renderer, name):
    """The premise of every budget: the point the GPU shades for a pixel (its interpolated WorldPos0, read back
    from a float target) lies in its tile's ground box, for the boxes of the pixels' centres (1-, 2- and 16-pixel
    tiles, CENTRE_MARGIN) and the frustum's (16 pixels). A low eye over a 500-unit ground and a 16,000-unit
    ground are where float32's rounding of the ground's coordinates outgrows a 1/256-pixel margin
    (culling.WORLD_ROUNDING covers it); a ground's far edge in view is where fragments are shaded off the ground
    (culling.edge_reach covers it)."""
    size = (1280, 720)  # small pixels: where the rounding in world units outgrows the margin in pixels
    scene = SHADED_SCENES.get(name, CASES.get(name))()
    rows, columns, points, frame = _shaded_points(renderer, scene, size)
    assert len(points) > size[0] * size[1] // 4
    args = (frame.view_projection, frame.ground_world[:3, 3], scene.ground.size, size)
    for tile, margin in ((1, culling.CENTRE_MARGIN), (2, culling.CENTRE_MARGIN), (16, culling.CENTRE_MARGIN),
                         (16, None)):
        prints = budget.ground_footprints(*args, tile, margin)
        assert prints.sees_ground[rows // tile, columns // tile].all(), (name, tile)
        box = prints.box[rows // tile, columns // tile]
        x, z = points[:, 0], points[:, 2]
        outside = np.maximum.reduce([box[:, 0] - x, x - box[:, 2], box[:, 1] - z, z - box[:, 3]])
        assert (outside <= 0.0).all(), (name, tile, margin, int((outside > 0).sum()), float(outside.max()))


@pytest.mark.gl
def test_a_renderer_fits_the_margin_to_its_gl_at_its_first_draw(renderer, monkeypatch):
    """The renderer reads GL_SUBPIXEL_BITS once the context is current: llvmpipe snaps to 1/256 of a pixel."""
    from lighteditor.gpu.context import subpixel_bits

    bits = subpixel_bits(renderer.ctx)
    assert bits >= 4
    monkeypatch.setattr(culling, "CENTRE_MARGIN", 0.0)
    monkeypatch.setattr(renderer, "_margin_fitted", False)
    renderer.render(CASES["bench-above"](), (32, 18), 0.0, RenderOptions.parse("forward"))
    fitted = culling.CENTRE_MARGIN
    assert fitted == 2.0 ** -min(bits, culling.SUBPIXEL_BITS)


def test_split_tiles_are_halved_while_they_would_weigh_many_lights(monkeypatch):
    """split=k halves a deep tile, and its halves again while they would weigh more than SPLIT_FROM lights, down
    to 16 / k pixels: the bins are at that size, some lists there are the smallest tiles' own and some are shared
    by a larger tile's cells, and the guarantee holds at every pixel."""
    split = 8
    monkeypatch.setattr(budget, "SPLIT_FROM", 150)
    scene = CASES["bench-horizon"]()
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    cut = frame_budget(scene, frame, 0.5, 16, approximate=True, bilinear=True, split=split)
    assert cut.bins.tile == 16 // split
    ranges = cut.bins.ranges.reshape(-1, 2)
    _, shared = np.unique(ranges[ranges[:, 1] > 0], axis=0, return_counts=True)
    assert (shared == 1).any() and (shared > 1).any()
    worst, pixels, varying = _worst_bilinear(scene, 0.0, split=split)
    assert pixels > 1000 and 0.05 < worst <= 0.5 + 1e-6 and varying > 0, worst
    with pytest.raises(ValueError, match="power of two"):
        frame_budget(scene, frame, 0.5, 12, approximate=True, bilinear=True, split=3)


def test_bilinear_far_lights_evaluate_fewer_lights_on_the_bench_field():
    """At 640x360 in tiles of 8 (the footprints of 1280x720's tiles of 16)."""
    scene = tree_field(3000, "above")
    size = (640, 360)
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, 0.0)
    hits = ground_hits(scene, size)
    constant = frame_budget(scene, frame, 0.5, 8, approximate=True)
    bilinear = frame_budget(scene, frame, 0.5, 8, approximate=True, bilinear=True)
    done, bilinear_done = (b.bins.lights_per_pixel(size)[hits.mask].mean() for b in (constant, bilinear))
    assert bilinear_done < 0.8 * done, (done, bilinear_done)


def _random_pairs(seed: int, count: int, specular: float, power: float):
    """Random lights (ranges a third of a unit to sixty, some ambient, a few that never fade) and ground boxes
    (sizes a hundredth of a unit to ten, near and far), packed as the kernels read them."""
    rng = np.random.default_rng(seed)
    lights = np.zeros((count, bk.LIGHT_COLUMNS))
    lights[:, bk.LIGHT_X] = rng.uniform(-20, 20, count)
    lights[:, bk.LIGHT_Y] = rng.uniform(0.02, 3.0, count)
    lights[:, bk.LIGHT_Z] = rng.uniform(-20, 20, count)
    for i in range(count):
        a = attenuation_for_range(float(rng.choice([0.3, 1.0, 4.0, 20.0, 60.0])))
        if i % 7 == 0:
            a = Attenuation(float(rng.uniform(0.5, 4.0)), 0.0, 0.0)
        lights[i, bk.LIGHT_CONSTANT:bk.LIGHT_EXP + 1] = a.constant, a.linear, a.exp
    lights[:, bk.LIGHT_AMBIENT] = rng.uniform(0, 0.2, count) * (rng.random(count) < 0.5)
    lights[:, bk.LIGHT_DIFFUSE] = rng.uniform(0.2, 1.0, count)
    lights[:, bk.LIGHT_RED:bk.LIGHT_RED + 3] = rng.uniform(0, 1, (count, 3))
    lights[:, bk.LIGHT_CHANNEL] = lights[:, bk.LIGHT_RED:bk.LIGHT_RED + 3].max(axis=1)
    centre = rng.uniform(-30, 30, (count, 2))
    half = np.exp(rng.uniform(np.log(0.005), np.log(5.0), (count, 2)))
    box = np.concatenate([centre - half, centre + half], axis=1)[:, [0, 1, 2, 3]]
    eye = np.array([rng.uniform(-10, 10), rng.uniform(1.0, 30.0), rng.uniform(-10, 10)])
    return lights, box, eye


@pytest.mark.parametrize("specular, power", [(0.0, 16.0), (0.5, 2.0), (0.3, 16.0), (1.0, 64.0)])
def test_the_curvature_bound_holds_over_its_box(specular, power):
    lights, box, eye = _random_pairs(int(power) + int(10 * specular), 400, specular, power)
    scene_material = Material(specular, power)
    boxes = Boxes.of(box, SimpleNamespace(eye=eye, plane_y=0.0))  # Boxes.of reads only these of the inputs
    index = np.arange(len(lights))
    cost = bk.curvature_costs(lights, boxes.packed, index, index, specular, power, 0.0, eye)
    finite = np.isfinite(cost)
    assert finite.mean() > 0.5  # most pairs are bounded
    steps = np.linspace(0.0, 1.0, 9)
    ratios = []
    for k in np.flatnonzero(finite):
        x0, z0, x1, z1 = box[k]
        xs, zs = np.meshgrid(x0 + steps * (x1 - x0), z0 + steps * (z1 - z0))
        xs, zs = xs.ravel(), zs.ravel()
        exact = np.array([bk.light_value(lights, k, x, z, 0.0, eye, specular, power)
                          for x, z in zip(xs, zs, strict=True)])
        far = np.zeros((5, 4))
        far[0] = box[k]
        for corner, (x, z) in enumerate([(x0, z0), (x1, z0), (x0, z1), (x1, z1)]):
            far[1 + corner] = bk.light_value(lights, k, x, z, 0.0, eye, specular, power)
        gap = np.abs(exact - _interpolated(far, xs, zs)[:, 0]).max()
        assert gap <= cost[k] * (1 + 1e-9) + 1e-15, (k, gap, cost[k])
        if cost[k] > 1e-12:
            ratios.append(gap / cost[k])
    assert max(ratios) > 1e-3  # the bound is not vacuous: some gaps come within a thousandth of it
    # light_value is the reference's formula
    field = replace(light_field(1), material=scene_material,
                    camera=Camera(tuple(eye), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 60.0, 0.5, 400.0))
    for k in range(0, len(lights), 40):
        scene = with_light(field, 0, position=tuple(lights[k, :3]),
                           color=tuple(lights[k, bk.LIGHT_RED:bk.LIGHT_RED + 3]),
                           ambient_intensity=lights[k, bk.LIGHT_AMBIENT], diffuse_intensity=lights[k, bk.LIGHT_DIFFUSE],
                           attenuation=Attenuation(*lights[k, bk.LIGHT_CONSTANT:bk.LIGHT_EXP + 1]), motion=None)
        points = np.array([[box[k, 0], 0.0, box[k, 1]], [box[k, 2], 0.0, box[k, 3]]])
        expected = list(light_parts(scene, points, 0.0))[1]
        got = [bk.light_value(lights, k, p[0], p[2], 0.0, eye, specular, power) for p in points]
        np.testing.assert_allclose(np.array(got)[:, None] * lights[k, bk.LIGHT_RED:bk.LIGHT_RED + 3], expected,
                                   rtol=1e-12, atol=1e-15)


def _highlight_pair(rng: np.random.Generator, power: float):
    """One light near the mirror direction of a ground box seen from a random eye (highlight only: no ambient
    or diffuse), and the box: where s comes near 1 and the highlight's curvature is largest."""
    lights = np.zeros((1, bk.LIGHT_COLUMNS))
    eye = np.array([0.0, rng.uniform(0.5, 30.0), 0.0])
    distance = np.exp(rng.uniform(np.log(0.5), np.log(200.0)))
    angle = rng.uniform(0, 2 * np.pi)
    cx, cz = distance * np.cos(angle), distance * np.sin(angle)
    beyond = np.exp(rng.uniform(np.log(0.3), np.log(50.0)))  # the light's distance past the box, on its mirror ray
    turn = angle + rng.normal(0, 0.2)
    height = max(beyond * eye[1] / distance * rng.uniform(0.5, 1.5), 0.01)
    lights[0, :3] = cx + beyond * np.cos(turn), height, cz + beyond * np.sin(turn)
    lights[0, bk.LIGHT_CONSTANT:bk.LIGHT_EXP + 1] = rng.choice([1.0, 0.1]), rng.uniform(0, 1), rng.uniform(0, 1)
    lights[0, bk.LIGHT_RED:bk.LIGHT_RED + 3] = 1.0
    lights[0, bk.LIGHT_CHANNEL] = 1.0
    half = np.exp(rng.uniform(np.log(0.01), np.log(min(beyond, distance) * 0.5)))
    box = np.array([[cx - half, cz - half, cx + half, cz + half * rng.uniform(0.3, 3.0)]])
    return lights, box, eye


def test_the_highlight_curvature_bound_holds_and_is_tight_near_the_mirror_direction():
    """s^p's second derivative bounded through sqrt(1 - s^2) and the peaks of s^a (1 - s^2)^b: the bound must hold
    at 17 x 17 points of every box, and come within a third of the real gap somewhere (the former bound, through
    m^(p-2), came within 0.21 at best on these pairs)."""
    rng = np.random.default_rng(11)
    ratios = []
    steps = np.linspace(0.0, 1.0, 17)
    for trial in range(600):
        power = float((2.0, 3.0, 8.0, 16.0, 64.0, 128.0)[trial % 6])
        lights, box, eye = _highlight_pair(rng, power)
        boxes = Boxes.of(box, SimpleNamespace(eye=eye, plane_y=0.0))
        cost = bk.curvature_costs(lights, boxes.packed, np.arange(1), np.arange(1), 1.0, power, 0.0, eye)[0]
        if not np.isfinite(cost):
            continue
        x0, z0, x1, z1 = box[0]
        xs, zs = np.meshgrid(x0 + steps * (x1 - x0), z0 + steps * (z1 - z0))
        xs, zs = xs.ravel(), zs.ravel()
        exact = np.array([bk.light_value(lights, 0, x, z, 0.0, eye, 1.0, power) for x, z in zip(xs, zs, strict=True)])
        far = np.zeros((5, 4))
        far[0] = box[0]
        for corner, (x, z) in enumerate([(x0, z0), (x1, z0), (x0, z1), (x1, z1)]):
            far[1 + corner] = bk.light_value(lights, 0, x, z, 0.0, eye, 1.0, power)
        gap = np.abs(exact - _interpolated(far, xs, zs)[:, 0]).max()
        assert gap <= cost * (1 + 1e-9) + 1e-15, (trial, power, gap, cost)
        if cost > 1e-12:
            ratios.append(gap / cost)
    assert len(ratios) > 500
    assert max(ratios) > 1 / 3, max(ratios)


def test_a_child_reproduces_its_parents_bilinear_far_light():
    rng = np.random.default_rng(5)
    parent_box = np.array([[0.0, 0.0, 4.0, 2.0]])
    corners = rng.uniform(0, 1, (1, 4, 4))
    child = np.array([[1.0, 0.5, 3.0, 1.5]])
    inherited = inherit_corners(parent_box, corners, child)
    xs, zs = rng.uniform(1.0, 3.0, 50), rng.uniform(0.5, 1.5, 50)
    parent_far = np.concatenate([parent_box[:, None], corners], axis=1)[0]
    child_far = np.concatenate([child[:, None], inherited], axis=1)[0]
    np.testing.assert_allclose(_interpolated(child_far, xs, zs), _interpolated(parent_far, xs, zs), atol=1e-12)


def test_bilinear_is_a_setting_of_culled_under_the_budget_only():
    assert RenderOptions.parse("culled:bilinear=true").bilinear is True
    for refused in ("culled:eps=0.01,bilinear=true", "culled:tree=true,bilinear=true"):
        with pytest.raises(ValueError, match="alternatives"):
            RenderOptions.parse(refused)


@pytest.mark.gl
@pytest.mark.parametrize("name, method", [("clustered", "culled:bilinear=true"), ("horizon", "culled:bilinear=true"),
                                          ("moving", "culled:bilinear=true"), ("bench-above", "culled:bilinear=true"),
                                          ("horizon", "culled:bilinear=true,split=4"),
                                          ("bench-horizon", "culled:bilinear=true,split=4"),
                                          ("horizon", "culled:bilinear=true,split=16"),
                                          ("bench-horizon", "culled:bilinear=true,split=16")])
def test_culled_with_bilinear_far_lights_stays_within_a_step_of_the_reference(renderer, name, method, monkeypatch):
    """Rendered: within one step of the reference and within B/255 of forward before the rounding. With split=16
    tiles are halved down to single pixels wherever they would weigh more than 48 lights here, and every box is
    its pixels' centres': this is what checks that the GPU shades each fragment within CENTRE_MARGIN of them."""
    if "split=16" in method:
        monkeypatch.setattr(budget, "SPLIT_FROM", 48)
    scene = CASES[name]()
    options = RenderOptions.parse(method)
    for time in ((0.0, 1.3) if name == "moving" else (0.0,)):
        left_out = assert_within_a_step_and_the_budget(renderer, scene, SIZE, time, options, name)
        assert left_out > 0.02  # it does leave lights out
