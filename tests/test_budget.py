"""The error budget of culled and deferred: what a pixel skips adds at most B steps, at every pixel.

The bound itself is checked against the float64 reference's per-light contribution at many points of many
boxes (specular included, eyes anywhere above the plane); the renderings against the reference at every
pixel of the bench's light fields and of random scenes; the skipped light (forward minus culled, in float)
against B / 255 directly; and the work against the per-pixel minimum.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scene_edits import with_light, with_part

from lighteditor.bench.plan import spread_field
from lighteditor.gpu import culled
from lighteditor.gpu.culled import bound_inputs, frame_budget
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths import budget, culling
from lighteditor.maths.accuracy import compare, interior
from lighteditor.maths.budget import (
    BoundInputs,
    Boxes,
    budget_bins,
    highlight_interval,
    pair_bounds,
    pair_interval,
    pixel_minimum,
)
from lighteditor.maths.reference import ground_hits, render_reference, total_light
from lighteditor.scene.falloff import STEP_8BIT
from lighteditor.scene.generate import light_field, random_scene
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Attenuation, Camera, DirectionalLight, Ground, Material, PointLight, Scene

SIZE = (96, 54)
# culled:budget=0.75 and deferred:budget=0.75 are what auto draws at E = 1: a float error below 1 step moves the
# rounded value by at most 1
BUDGETED = ["culled", "culled:tile=7", "deferred", "culled:budget=0.25,tile=32", "culled:budget=0.75",
            "deferred:budget=0.75"]


def _one_light_scene(rng: np.random.Generator, eye: tuple[float, float, float], power: float) -> Scene:
    light = PointLight("l", True, tuple(rng.uniform(0, 1, 3).tolist()), float(rng.uniform(0, 0.2)),
                       float(rng.uniform(0, 1)), tuple(rng.uniform([-3, -0.5, -3], [3, 3, 3]).tolist()),
                       Attenuation(float(rng.uniform(0.2, 2)), float(rng.uniform(0, 1)), float(rng.uniform(0, 1))))
    dark_sun = DirectionalLight((0.0, 0.0, 0.0), 0.0, 0.0, (0.0, -1.0, 0.0))
    camera = Camera(eye, (0.0, 0.0, 0.0))
    return Scene("one", camera, Ground((-5.0, 0.0, -5.0), (10.0, 10.0)), Material(float(rng.uniform(0, 1)), power),
                 dark_sun, [light])


@pytest.mark.parametrize("power", [0.0, 1.0, 16.0, 200.0])
def test_the_bound_is_never_below_the_light_at_any_point_of_its_box(power):
    """Many random lights, eyes and boxes; 400 points per box (corners and edges included)."""
    rng = np.random.default_rng(8)
    tightest = widest = highlight_tightest = np.inf
    for _ in range(60):
        eye = tuple(rng.uniform([-6, 0.3, -6], [6, 8, 6]).tolist())
        scene = _one_light_scene(rng, eye, power)
        lights = LightTable.from_scene(scene)
        inputs = BoundInputs(lights, lights.positions_at(0.0), scene.material.specular_intensity, power,
                             np.asarray(eye), 0.0)
        for _ in range(5):
            low = rng.uniform(-4, 3, 2)
            box = np.array([low[0], low[1], *(low + rng.uniform(0.01, 2.0, 2))])
            boxes = Boxes.of(box[None, :], inputs)
            bound = pair_bounds(inputs, boxes, np.array([0]), np.array([0]))[0]
            low, high = (v[0] for v in pair_interval(inputs, boxes, np.array([0]), np.array([0])))
            u = np.linspace(0.0, 1.0, 20)
            gx, gz = np.meshgrid(box[0] + u * (box[2] - box[0]), box[1] + u * (box[3] - box[1]))
            points = np.stack([gx.ravel(), np.zeros(gx.size), gz.ravel()], axis=1)
            per_point = total_light(scene, points, 0.0)
            light = per_point.max()
            assert light <= bound * (1 + 1e-9) + 1e-15, (light, bound)
            # Without its colour the light lies in [low, high] at every point (approximate=True's range).
            colourless = per_point.max(axis=1) / max(scene.point_lights[0].color)
            assert colourless.max() <= high * (1 + 1e-9) + 1e-15 and colourless.min() >= low * (1 - 1e-9) - 1e-15
            # The highlight alone (the light less the same light with no specular) lies in its own range.
            highlight_low, highlight_high = (v[0] for v in highlight_interval(inputs, boxes, np.array([0]),
                                                                             np.array([0])))
            plain = total_light(_without_highlight(scene), points, 0.0).max(axis=1) / max(scene.point_lights[0].color)
            highlight = colourless - plain
            assert highlight.max() <= highlight_high * (1 + 1e-9) + 1e-12
            assert highlight.min() >= highlight_low * (1 - 1e-9) - 1e-12
            assert highlight_high <= high * (1 + 1e-12)
            if light > 1e-6:
                tightest = min(tightest, bound / light)
                widest = min(widest, colourless.min() / max(low, 1e-300))
            if highlight.max() > 1e-6:
                highlight_tightest = min(highlight_tightest, highlight_high / highlight.max())
    assert tightest < 1.5  # the bound is not vacuous: somewhere it is close to the light
    assert widest < 1.5  # nor is the lower one
    assert power == 0.0 or highlight_tightest < 1.5  # nor the highlight's (power 0: s^0 = 1 is exact anyway)


def _without_highlight(scene: Scene) -> Scene:
    return replace(scene, material=replace(scene.material, specular_intensity=0.0))


@pytest.mark.parametrize("power", [1.0, 32.0, 200.0])
def test_the_bounds_hold_for_boxes_wider_than_the_distance_to_the_eye_or_the_light(power):
    """The coarse levels' boxes are many units wide: the eye or a low light's mirror image can lie within the
    box's ball, where the directions to the box go every way (a cone of 90 degrees was wrong there)."""
    rng = np.random.default_rng(21)
    for k in range(80):
        # near eyes (within the ball) and far, low ones looking along the ground past a low light
        eye = tuple(rng.uniform([-3, 0.3, -3], [3, 3, 3]).tolist() if k % 2 else
                    rng.uniform([-10, 0.5, -40], [10, 4, -15]).tolist())
        scene = _one_light_scene(rng, eye, power)
        scene = with_light(scene, 0, position=tuple(rng.uniform([-3, 0.05, -3], [3, 0.5, 3]).tolist()))
        lights = LightTable.from_scene(scene)
        inputs = BoundInputs(lights, lights.positions_at(0.0), scene.material.specular_intensity, power,
                             np.asarray(eye), 0.0)
        low_corner = rng.uniform(-5, -2, 2)
        box = np.array([low_corner[0], low_corner[1], *(low_corner + rng.uniform(4.0, 10.0, 2))])
        boxes = Boxes.of(box[None, :], inputs)
        low, high = (v[0] for v in pair_interval(inputs, boxes, np.array([0]), np.array([0])))
        u = np.linspace(0.0, 1.0, 60)
        gx, gz = np.meshgrid(box[0] + u * (box[2] - box[0]), box[1] + u * (box[3] - box[1]))
        points = np.stack([gx.ravel(), np.zeros(gx.size), gz.ravel()], axis=1)
        colourless = total_light(scene, points, 0.0).max(axis=1) / max(scene.point_lights[0].color)
        assert colourless.max() <= high * (1 + 1e-9) + 1e-15, (colourless.max(), high)
        assert colourless.min() >= low * (1 - 1e-9) - 1e-15, (colourless.min(), low)
        highlight_low, highlight_high = (v[0] for v in highlight_interval(inputs, boxes, np.array([0]),
                                                                         np.array([0])))
        plain = total_light(_without_highlight(scene), points, 0.0).max(axis=1) / max(scene.point_lights[0].color)
        assert (colourless - plain).max() <= highlight_high * (1 + 1e-9) + 1e-12
        assert (colourless - plain).min() >= highlight_low * (1 - 1e-9) - 1e-12


def test_a_point_box_bounds_the_light_exactly():
    rng = np.random.default_rng(3)
    scene = _one_light_scene(rng, (1.0, 4.0, -6.0), 16.0)
    lights = LightTable.from_scene(scene)
    inputs = BoundInputs(lights, lights.positions_at(0.0), scene.material.specular_intensity, 16.0,
                         np.asarray(scene.camera.position), 0.0)
    points = np.stack([rng.uniform(-4, 4, 50), np.zeros(50), rng.uniform(-4, 4, 50)], axis=1)
    boxes = Boxes.of(np.stack([points[:, 0], points[:, 2], points[:, 0], points[:, 2]], axis=1), inputs)
    bound = pair_bounds(inputs, boxes, np.arange(50), np.zeros(50, dtype=int))
    np.testing.assert_allclose(bound, total_light(scene, points, 0.0).max(axis=1), rtol=1e-6, atol=1e-12)


def _frame(scene: Scene, size: tuple[int, int] = SIZE):
    return frame_inputs(scene, LightTable.from_scene(scene), size, 0.0)


@pytest.mark.parametrize("count", [16, 128, 1024])
def test_no_tile_spends_more_than_its_budget_and_no_pixel_does_less_than_its_minimum(count):
    scene = light_field(count)
    size = (640, 360)
    frame = _frame(scene, size)
    budget = frame_budget(scene, frame, 0.5, 16)
    assert budget.skipped_bound.max() <= 0.5 * STEP_8BIT
    assert budget.skipped_bound.max() > 0.25 * STEP_8BIT  # it does skip: the budget is used
    hits = ground_hits(scene, size)
    sample = np.arange(0, len(hits.points), 151)
    done = budget.bins.lights_per_pixel(size)[hits.mask][sample]
    least = pixel_minimum(bound_inputs(scene, frame), hits.points[sample] - frame.origin, 0.5)
    # Skipping smallest first keeps the fewest lights under a sum: a tile (whose bounds are larger) can
    # never keep fewer than a pixel of it must.
    assert (done >= least).all()
    assert done.sum() < 3 * least.sum() + 2 * len(sample)


@pytest.mark.gl
@pytest.mark.parametrize("count", [2, 16, 128, 1024])
def test_the_budget_holds_at_every_pixel_of_the_light_fields(renderer, count):
    scene = light_field(count)
    reference, mask = render_reference(scene, SIZE)
    forward = renderer.render(scene, SIZE, 0.0, RenderOptions.parse("forward"), linear=True)
    inside = interior(mask)
    for method in BUDGETED:
        options = RenderOptions.parse(method)
        image = renderer.render(scene, SIZE, 0.0, options)
        linear = renderer.render(scene, SIZE, 0.0, options, linear=True)
        result = compare(image, reference, mask, linear)
        assert result.non_finite == 0
        assert result.max_steps <= 1, (method, result)
        # What was left out, in float: never more than the budget either way (plus float32 rounding); skipped
        # (deferred), never negative.
        cut = (forward - linear)[inside]
        assert np.abs(cut).max() <= options.budget * STEP_8BIT + 2e-5, (method, np.abs(cut).max() / STEP_8BIT)
        if options.method == "deferred":
            assert cut.min() >= -2e-5, method


@pytest.mark.gl
@pytest.mark.parametrize("count", [16, 1024])
def test_reading_the_lists_one_or_four_lights_a_fetch_gives_the_same_image(renderer, monkeypatch, count):
    """lighting.fs reads long lists four lights a fetch (TILE_LISTS_BY_FOUR), short ones one a fetch: both ways
    evaluate the same lights, with and without their highlights, in the same order."""
    scene = light_field(count)
    size = (320, 180)
    images = []
    for by_four_from in (0.0, float("inf")):
        monkeypatch.setattr(culled, "BY_FOUR_FROM", by_four_from)
        images.append(renderer.render(scene, size, 0.0, RenderOptions.parse("culled"), linear=True))
    bins = renderer.method("culled").last_bins
    assert bins.plain.any() and (bins.ranges[..., 1] > bins.plain).any()  # both parts of the lists are drawn
    assert np.abs(images[0] - images[1]).max() <= 1e-6


@pytest.mark.gl
def test_a_per_light_eps_skips_more_than_the_budget_where_the_budget_does_not(renderer):
    """eps bounds each skipped light, not their sum: on the 1024 field at 1/512 the cut passes half a step."""
    scene = light_field(1024)
    forward = renderer.render(scene, SIZE, 0.0, RenderOptions.parse("forward"), linear=True)
    cuts = {}
    for method in ("culled:eps=0.001953125", "culled"):
        linear = renderer.render(scene, SIZE, 0.0, RenderOptions.parse(method), linear=True)
        cuts[method] = float((forward - linear).max()) / STEP_8BIT
    assert cuts["culled:eps=0.001953125"] > 0.6, cuts
    assert cuts["culled"] <= 0.5 + 0.01, cuts


@pytest.mark.gl
def test_the_budget_holds_on_random_scenes(renderer):
    rng = np.random.default_rng(88)
    worst = 0
    for i in range(16):
        scene = random_scene(rng, textured=i % 2 == 0, max_lights=48)
        time = float(rng.uniform(0, 10))
        reference, mask = render_reference(scene, (64, 40), time)
        for method in ("culled", "deferred", "culled:budget=0.75", "deferred:budget=0.75"):
            options = RenderOptions.parse(method)
            image = renderer.render(scene, (64, 40), time, options)
            worst = max(worst, compare(image, reference, mask).max_steps)
    assert worst <= 1


@pytest.mark.gl
@pytest.mark.slow
@pytest.mark.parametrize("count", [4096, 10000])
def test_the_budget_holds_on_the_spread_fields(renderer, count):
    """The bench's fields of 4096 and 10,000 lights (field-1024's density), at a small size."""
    scene = spread_field(count)
    size = (48, 27)
    reference, mask = render_reference(scene, size)
    for method in ("culled", "deferred", "culled:budget=0.75"):
        options = RenderOptions.parse(method)
        image = renderer.render(scene, size, 0.0, options)
        result = compare(image, reference, mask)
        assert result.pixels > 300
        assert result.max_steps <= 1, (method, result)


@pytest.mark.parametrize("count", [128, 1024])
def test_approximating_far_lights_leaves_out_more_than_skipping_within_the_same_budget(count):
    scene = light_field(count)
    size = (640, 360)
    frame = _frame(scene, size)
    skipped = frame_budget(scene, frame, 0.5, 16)
    approximated = frame_budget(scene, frame, 0.5, 16, approximate=True)
    assert approximated.skipped_bound.max() <= 0.5 * STEP_8BIT
    assert approximated.far_light is not None and approximated.far_light.shape == (*skipped.skipped_bound.shape, 4)
    assert approximated.far_light[..., :3].max() > 0.5 * STEP_8BIT  # what it adds is more than its error
    done = approximated.bins.lights_per_pixel(size).sum()
    assert done < 0.7 * skipped.bins.lights_per_pixel(size).sum()
    # The finest tiles leave out the highlights of most lights they keep, within the same budget; skipping
    # (deferred's light volumes) keeps every term of what it keeps.
    plain, kept = approximated.bins.plain, approximated.bins.ranges[..., 1]
    assert (plain <= kept).all() and plain.sum() > 0.3 * kept.sum()
    assert not skipped.bins.plain.any()


def test_with_no_specular_every_kept_light_is_evaluated_without_its_highlight():
    """A highlight of intensity 0 costs nothing to leave out: the shader then skips the specular term's work."""
    scene = with_part(light_field(128), "material", specular_intensity=0.0)
    frame = _frame(scene, (640, 360))
    approximated = frame_budget(scene, frame, 0.5, 16, approximate=True)
    kept = approximated.bins.ranges[..., 1]
    assert kept.sum() > 0 and np.array_equal(approximated.bins.plain, kept)


def test_budget_bins_with_no_lights_and_with_the_ground_out_of_view():
    scene = light_field(0)
    frame = _frame(scene)
    empty = budget_bins(bound_inputs(scene, frame), frame.view_projection, frame.ground_world[:3, 3],
                        scene.ground.size, SIZE, 16, 0.5)
    assert len(empty.bins.indices) == 0
    away = replace(light_field(64), camera=Camera((20.0, 5.0, -10.0), (20.0, 10.0, -30.0)))  # looking up and away
    frame = _frame(away)
    bins = budget_bins(bound_inputs(away, frame), frame.view_projection, frame.ground_world[:3, 3],
                       away.ground.size, SIZE, 16, 0.5)
    assert len(bins.bins.indices) == 0 and not bins.bins.kept.any()


@pytest.mark.parametrize("approximate", [False, True])
def test_the_binning_split_over_threads_gives_the_lists_of_one_piece(monkeypatch, approximate):
    """budget_bins runs each level's tiles in one piece per core: joined, they are what one piece gives."""
    scene = light_field(256)
    frame = _frame(scene, (640, 360))
    monkeypatch.setattr(budget, "PIECE_TILES", 1)  # as many pieces as cores, even for few tiles
    monkeypatch.setattr(budget, "_cores", lambda: 3)  # three pieces, whatever this machine has
    split = frame_budget(scene, frame, 0.5, 16, with_reach=True, approximate=approximate)
    monkeypatch.setattr(budget, "PIECE_TILES", 10**9)
    whole = frame_budget(scene, frame, 0.5, 16, with_reach=True, approximate=approximate)
    np.testing.assert_array_equal(split.bins.ranges, whole.bins.ranges)
    np.testing.assert_array_equal(split.bins.indices, whole.bins.indices)
    np.testing.assert_array_equal(split.bins.plain, whole.bins.plain)
    np.testing.assert_array_equal(split.skipped_bound, whole.skipped_bound)
    np.testing.assert_array_equal(split.reach, whole.reach)
    if approximate:
        np.testing.assert_array_equal(split.far_light, whole.far_light)
    assert len(whole.bins.indices) and whole.reach.max() > 0.0


def test_the_cheapest_are_taken_first_while_their_sum_fits():
    """budget_kernel's selection (a quickselect) against the rule it implements: sort, take the cheapest while
    the running sum stays within the limit, of equal costs the first ones; ties, zeros, NaN and a limit of 0."""
    from lighteditor.maths.budget_kernel import cheapest_within

    rng = np.random.default_rng(5)
    for trial in range(3000):
        n = int(rng.integers(0, 40))
        cost = [rng.random(n), rng.integers(0, 4, n) * 0.25, np.zeros(n), rng.exponential(1.0, n) ** 3][trial % 4]
        if trial % 7 == 0 and n:
            cost[rng.integers(0, n)] = np.nan  # never chosen: it fits nothing
        limit = 0.0 if trial % 11 == 0 else float(rng.random() * max(np.nansum(cost), 1e-9) * 1.2)
        chosen = np.zeros(n, dtype=bool)
        used = cheapest_within(cost, n, limit, np.empty(max(n, 1)), chosen)
        fits = np.sort(cost[cost <= limit])
        taken = int(np.searchsorted(np.cumsum(fits), limit, side="right"))
        expected = np.zeros(n, dtype=bool)
        for i in np.argsort(cost, kind="stable")[:taken]:
            expected[i] = True
        assert np.array_equal(chosen, expected), (trial, cost, limit)
        assert used <= limit and np.isclose(used, fits[:taken].sum(), rtol=1e-12, atol=0.0)


def test_kernel_folders_of_other_versions_go_once_unused_for_a_month(tmp_path: Path):
    from lighteditor.maths.kernel_cache import KERNEL_FOLDER_PREFIX, UNUSED_DAYS, prune_unused_kernel_folders

    current, recent, old = (tmp_path / f"{KERNEL_FOLDER_PREFIX}{name}" for name in ("current", "recent", "old"))
    for folder in (current, recent, old):
        folder.mkdir()
        (folder / "kernel.nbi").write_bytes(b"index")
    stranger = tmp_path / "someone-elses"
    stranger.mkdir()
    month_ago = time.time() - (UNUSED_DAYS + 1) * 86400.0
    for folder in (current, old, stranger):
        os.utime(folder, (month_ago, month_ago))
    assert prune_unused_kernel_folders(current) == [old]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([current.name, recent.name, stranger.name])


def test_a_views_tile_footprints_are_kept_read_only_and_are_what_it_computes():
    """Moving lights seen from a still camera bin every frame at one view: its footprints are computed once."""
    scene = light_field(16)
    frame = _frame(scene)
    args = (frame.view_projection, frame.ground_world[:3, 3], scene.ground.size, frame.size, 16)
    kept = budget.ground_footprints(*args)
    assert budget.ground_footprints(*args) is kept
    assert not kept.box.flags.writeable and not kept.sees_ground.flags.writeable
    computed = budget._ground_footprints(*args, None, culling.CENTRE_MARGIN)
    np.testing.assert_array_equal(kept.box, computed.box)
    np.testing.assert_array_equal(kept.sees_ground, computed.sees_ground)
    resized = _frame(scene, (200, 120))
    other = budget.ground_footprints(resized.view_projection, resized.ground_world[:3, 3], scene.ground.size,
                                     resized.size, 16)
    assert other is not kept and other.box.shape != kept.box.shape  # another size (or view): computed afresh


@pytest.mark.gl
def test_a_frame_drawn_again_with_the_same_bins_lays_out_no_lists_again(renderer):
    """The lists' layout and texture writes are kept with the bins: a still view drawn twice lays them out once
    and draws the same picture; a light moved lays them out again."""
    scene = light_field(64)
    size = (160, 90)
    options = RenderOptions.parse("culled:budget=0.5,bilinear=true")
    method = renderer.method("culled")
    first = renderer.render(scene, size, 0.0, options, linear=True)
    laid_out = method.laid_out
    again = renderer.render(scene, size, 0.0, options, linear=True)
    assert method.laid_out == laid_out and np.array_equal(first, again)
    moved = with_light(scene, 0, position=(0.3, 0.4, 0.5))
    changed = renderer.render(moved, size, 0.0, options, linear=True)
    assert method.laid_out == laid_out + 1 and not np.array_equal(first, changed)
    assert np.array_equal(renderer.render(scene, size, 0.0, options, linear=True), first)  # and back
