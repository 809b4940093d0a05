"""culled:tree=true: the light tree's node bounds against their lights, a refit against a rebuild, and the
budget's guarantee (every pixel and channel within B / 255 of the exact sum) at every pixel of random fields:
clustered lights, very different ranges, lights near the horizon, moving lights; on the CPU against the float64
sums of the lights, and rendered against the reference and forward."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lighteditor.gpu.culled import bound_inputs, frame_budget
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths import budget_kernel as bk
from lighteditor.maths.accuracy import compare, interior
from lighteditor.maths.budget import Boxes, budget_bins
from lighteditor.maths.light_tree import LightTree, TreeCache
from lighteditor.maths.reference import ground_hits, light_parts, render_reference
from lighteditor.scene.falloff import STEP_8BIT, attenuation_for_range
from lighteditor.scene.generate import light_field
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Attenuation, Camera, Material, Motion

SIZE = (96, 54)


def _clustered(seed: int = 1, count: int = 300) -> object:
    """Lights in a few tight clusters (many lights a node's box barely larger than one light's)."""
    scene = light_field(count, seed=seed)
    rng = np.random.default_rng(seed)
    centres = rng.uniform(4, 36, (6, 2))

    def placed(light):
        x, z = centres[rng.integers(6)] + rng.normal(0, 0.4, 2)
        return replace(light, position=(float(x), float(rng.uniform(0.1, 1.0)), float(z)))

    return replace(scene, point_lights=[placed(light) for light in scene.point_lights])


def _ranges(seed: int = 2, count: int = 300) -> object:
    """Ranges from a third of a unit to sixty: a node mixes steep and flat falloffs."""
    scene = light_field(count, seed=seed)
    rng = np.random.default_rng(seed)
    def ranged(light):
        attenuation = attenuation_for_range(float(rng.choice([0.3, 1.0, 4.0, 20.0, 60.0])))
        return replace(light, attenuation=attenuation, ambient_intensity=float(rng.uniform(0, 0.1)))

    return replace(scene, point_lights=[ranged(light) for light in scene.point_lights])


def _horizon(seed: int = 3, count: int = 600) -> object:
    """A low eye looking over a wide field to its horizon: tiles whose footprint is tens of units deep."""
    scene = light_field(count, seed=seed, size=(60.0, 60.0))
    return replace(scene, camera=Camera((30.0, 1.5, -2.0), (30.0, 1.0, 30.0), (0.0, 1.0, 0.0), 60.0, 0.5, 400.0),
                   material=Material(0.8, 64.0))  # a shiny ground: highlights of lights near the horizon


def _moving(seed: int = 4, count: int = 300) -> object:
    scene = light_field(count, seed=seed)
    rng = np.random.default_rng(seed)
    def moving(light):
        return replace(light, motion=Motion(tuple(rng.normal(size=3).tolist()), float(rng.uniform(0.5, 6.0)),
                                            float(rng.uniform(0.5, 3.0)), float(rng.uniform(0, 6.3))))

    return replace(scene, point_lights=[moving(light) for light in scene.point_lights])


FIELDS = {"clustered": _clustered, "ranges": _ranges, "horizon": _horizon, "moving": _moving}


def _tree_of(scene, time: float = 0.0, size=SIZE):
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, time)
    packed = bound_inputs(scene, frame).packed()
    return frame, packed, LightTree.build(packed)


@pytest.mark.parametrize("name", ["clustered", "ranges"])
def test_every_node_bounds_its_lights_and_sums_them(name):
    _, packed, tree = _tree_of(FIELDS[name]())
    n = len(packed)
    assert len(tree.nodes) == 2 * n - 1
    assert sorted(tree.order.tolist()) == list(range(n))
    assert tree.depth() < 4 * np.log2(n)
    for k in range(len(tree.nodes)):
        lights = packed[tree.lights_of(k)]
        node = tree.nodes[k]
        np.testing.assert_array_equal(node[bk.NODE_X0:bk.NODE_Z0 + 1], lights[:, :3].min(axis=0))
        np.testing.assert_array_equal(node[bk.NODE_X1:bk.NODE_Z1 + 1], lights[:, :3].max(axis=0))
        colour = np.concatenate([lights[:, bk.LIGHT_RED:bk.LIGHT_RED + 3], np.ones((len(lights), 1))], axis=1)
        np.testing.assert_allclose(node[bk.NODE_WEIGHT:bk.NODE_WEIGHT + 4], colour.sum(axis=0), rtol=1e-12)
        np.testing.assert_allclose(node[bk.NODE_AMBIENT:bk.NODE_AMBIENT + 4],
                                   (colour * lights[:, [bk.LIGHT_AMBIENT]]).sum(axis=0), rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(node[bk.NODE_DIFFUSE:bk.NODE_DIFFUSE + 4],
                                   (colour * lights[:, [bk.LIGHT_DIFFUSE]]).sum(axis=0), rtol=1e-12)
        for low, high, column in ((bk.NODE_CONSTANT, bk.NODE_CONSTANT_MAX, bk.LIGHT_CONSTANT),
                                  (bk.NODE_LINEAR, bk.NODE_LINEAR_MAX, bk.LIGHT_LINEAR),
                                  (bk.NODE_EXP, bk.NODE_EXP_MAX, bk.LIGHT_EXP)):
            assert node[low] == lights[:, column].min() and node[high] == lights[:, column].max()
        left, right = tree.children[k]
        if left >= 0:
            assert tree.count[k] == tree.count[left] + tree.count[right]
        else:
            assert tree.count[k] == 1 and tree.leaf_light[k] == tree.lights_of(k)[0]


@pytest.mark.parametrize("name", ["ranges", "horizon"])
def test_a_nodes_range_holds_the_sum_of_its_lights_at_every_point_of_a_box(name):
    """node_range's per-channel bounds against the float64 reference's per-light sums, at points spread over
    boxes near and far from the node (the lights' own contributions, texture 1)."""
    scene = FIELDS[name]()
    frame, _, tree = _tree_of(scene)
    inputs = bound_inputs(scene, frame)
    rng = np.random.default_rng(7)
    lo, hi = frame.light_positions[:, [0, 2]].min(axis=0), frame.light_positions[:, [0, 2]].max(axis=0)
    plane = inputs.plane_y
    kernel_nodes = rng.choice(len(tree.nodes), 60, replace=False)
    for trial in range(20):
        corner = rng.uniform(lo - 5, hi + 5)
        extent = rng.uniform(0.01, 1) * rng.choice([0.1, 1.0, 10.0])
        box = np.array([[corner[0], corner[1], corner[0] + extent, corner[1] + extent]])
        boxes = Boxes.of(box, inputs).packed
        u, v = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 1, 9))
        points = np.stack([corner[0] + extent * u.ravel(), np.full(81, plane), corner[1] + extent * v.ravel()], 1)
        world = points + frame.origin
        per_light = np.stack(list(light_parts(scene, world, 0.0))[1:])  # n x points x 3
        low, high = np.empty(4), np.empty(4)
        for k in kernel_nodes:
            bk.node_range(tree.nodes, int(k), boxes, 0, *inputs.material, low, high)
            total = per_light[tree.lights_of(k)].sum(axis=0)  # points x 3
            assert (total <= high[:3] * (1 + 1e-9) + 1e-12).all(), (trial, k)
            assert (total >= low[:3] * (1 - 1e-9) - 1e-12).all(), (trial, k)


def test_a_refit_bounds_the_moved_lights_as_a_rebuild_does():
    scene = _moving()
    cache = TreeCache()
    _, packed0, _ = _tree_of(scene, 0.0)
    built = cache.tree_for(packed0)
    assert cache.last_action == "built"
    assert cache.tree_for(packed0) is built and cache.last_action == "reused"
    _, packed1, rebuilt = _tree_of(scene, 1.7)
    refitted = cache.tree_for(packed1)
    assert cache.last_action == "refitted" and cache.builds == 1
    # The same clusters (topology) as before, over the moved lights: every node's box holds its lights.
    np.testing.assert_array_equal(refitted.children, built.children)
    for k in range(len(refitted.nodes)):
        lights = packed1[refitted.lights_of(k)]
        assert (refitted.nodes[k, bk.NODE_X0:bk.NODE_Z0 + 1] == lights[:, :3].min(axis=0)).all()
        assert (refitted.nodes[k, bk.NODE_X1:bk.NODE_Z1 + 1] == lights[:, :3].max(axis=0)).all()
    # Against the rebuild: the root's sums and extremes agree, leaves hold the same values per light.
    np.testing.assert_allclose(refitted.nodes[0], rebuilt.nodes[0], rtol=1e-12)
    leaves = refitted.leaf_light >= 0
    by_light = np.empty_like(refitted.nodes[leaves])
    by_light[refitted.leaf_light[leaves]] = refitted.nodes[leaves]
    rebuilt_leaves = rebuilt.leaf_light >= 0
    rebuilt_by_light = np.empty_like(by_light)
    rebuilt_by_light[rebuilt.leaf_light[rebuilt_leaves]] = rebuilt.nodes[rebuilt_leaves]
    np.testing.assert_array_equal(by_light, rebuilt_by_light)
    # A refit to the lights a tree was built over gives that tree's nodes exactly.
    np.testing.assert_array_equal(rebuilt.refit(packed1).nodes, rebuilt.nodes)
    # Another count, or other colours, rebuild.
    changed = packed1.copy()
    changed[:, bk.LIGHT_RED] *= 0.5
    cache.tree_for(changed)
    assert cache.last_action == "built"
    with pytest.raises(ValueError, match="refitted"):
        rebuilt.refit(packed1[:-1])


def _worst_cut(scene, time: float, size=SIZE, budget_steps: float = 0.5, cache: TreeCache | None = None,
               tile: int = 16) -> tuple[float, int]:
    """The largest gap, over every pixel seeing ground and every channel, between the exact float64 sum of the
    point lights and what culled:tree=true adds there (its evaluated lights exactly, in float64, with or
    without their highlight, plus the tile's far light); and the pixels checked."""
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, time)
    packed = bound_inputs(scene, frame).packed()
    tree = (cache or TreeCache()).tree_for(packed)
    bins = frame_budget(scene, frame, budget_steps, tile, approximate=True, tree=tree)
    hits = ground_hits(scene, size)
    per_light = np.stack(list(light_parts(scene, hits.points, time))[1:])  # n x k x 3
    dull = replace(scene, material=replace(scene.material, specular_intensity=0.0))
    per_light_plain = np.stack(list(light_parts(dull, hits.points, time))[1:])
    rows, columns = np.nonzero(hits.mask)
    tile_rows, tile_columns = (size[1] - 1 - rows) // tile, columns // tile
    ranges, plain = bins.bins.ranges, bins.bins.plain
    worst = 0.0
    for p in range(len(rows)):
        r, c = tile_rows[p], tile_columns[p]
        first, count = ranges[r, c]
        listed = bins.bins.indices[first:first + count]
        without = plain[r, c]
        added = per_light[listed[:count - without], p].sum(axis=0) + per_light_plain[listed[count - without:],
                                                                                    p].sum(axis=0)
        added = added + bins.far_light[r, c, :3]
        worst = max(worst, float(np.abs(per_light[:, p].sum(axis=0) - added).max()))
    return worst / STEP_8BIT, len(rows)


@pytest.mark.parametrize("name", list(FIELDS))
def test_the_budget_holds_at_every_pixel_with_the_tree(name):
    scene = FIELDS[name]()
    cache = TreeCache()
    for time in ((0.0, 0.8, 2.9) if name == "moving" else (0.0,)):
        worst, pixels = _worst_cut(scene, time, cache=cache)
        assert pixels > 1000
        assert worst <= 0.5 + 1e-6, (name, time, worst)
        assert worst > 0.05, (name, worst)  # it does leave lights out
    if name == "moving":
        assert cache.builds == 1  # the moving lights were refitted, not rebuilt


def test_the_tree_and_the_lights_one_by_one_evaluate_alike_and_both_use_the_budget():
    scene = light_field(1024)
    size = (320, 180)
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, 0.0)
    one_by_one = frame_budget(scene, frame, 0.5, 16, approximate=True)
    tree = LightTree.build(bound_inputs(scene, frame).packed())
    walked = frame_budget(scene, frame, 0.5, 16, approximate=True, tree=tree)
    assert walked.skipped_bound.max() <= 0.5 * STEP_8BIT
    done, walked_done = (b.bins.lights_per_pixel(size).sum() for b in (one_by_one, walked))
    assert walked_done < 1.3 * done
    with pytest.raises(ValueError, match="approximate"):
        frame_budget(scene, frame, 0.5, 16, tree=tree)


def test_the_tree_with_no_lights_and_with_one():
    scene = light_field(1)
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    inputs = bound_inputs(scene, frame)
    args = (frame.view_projection, frame.ground_world[:3, 3], scene.ground.size, SIZE, 16, 0.5)
    one = budget_bins(inputs, *args, approximate=True, tree=LightTree.build(inputs.packed()))
    assert one.skipped_bound.max() <= 0.5 * STEP_8BIT
    scene = replace(scene, point_lights=[])
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    inputs = bound_inputs(scene, frame)
    none = budget_bins(inputs, *args, approximate=True, tree=LightTree.build(inputs.packed()))
    assert none.bins.indices.size == 0 and not none.far_light.any()


@pytest.mark.gl
@pytest.mark.parametrize("name", list(FIELDS))
def test_culled_with_the_tree_stays_within_a_step_of_the_reference(renderer, name):
    scene = FIELDS[name]()
    times = (0.0, 1.3) if name == "moving" else (0.0,)
    options = RenderOptions.parse("culled:tree=true")
    for time in times:
        assert_within_a_step_and_the_budget(renderer, scene, SIZE, time, options, name)


def assert_within_a_step_and_the_budget(renderer, scene, size: tuple[int, int], time: float, options,
                                        name: str) -> float:
    """The method's picture within 1 step of the float64 reference and, in float, within B = 0.5 steps of
    forward's on the ground's interior; what it left out there, in 8-bit steps."""
    reference, mask = render_reference(scene, size, time)
    forward = renderer.render(scene, size, time, RenderOptions.parse("forward"), linear=True)
    image = renderer.render(scene, size, time, options)
    linear = renderer.render(scene, size, time, options, linear=True)
    result = compare(image, reference, mask, linear)
    assert result.non_finite == 0
    assert result.max_steps <= 1, (name, time, result)
    cut = np.abs(forward - linear)[interior(mask)].max()
    assert cut <= 0.5 * STEP_8BIT + 2e-5, (name, cut / STEP_8BIT)
    return float(cut / STEP_8BIT)


def test_tree_is_a_setting_of_culled_and_not_of_eps():
    assert RenderOptions.parse("culled:tree=1").tree is True
    assert RenderOptions.parse("culled:tree=true,budget=0.25").label() == "culled:budget=0.25,tree=true"
    with pytest.raises(ValueError, match="alternatives"):
        RenderOptions.parse("culled:eps=0.01,tree=true")


def test_attenuation_of_zero_linear_and_exp_is_bounded_too():
    """A node of lights that never fade (linear = exp = 0) next to ones that do."""
    scene = _ranges(count=80)
    scene = replace(scene, point_lights=[
        replace(light, attenuation=Attenuation(4.0, 0.0, 0.0), diffuse_intensity=0.002) if k % 3 == 0 else light
        for k, light in enumerate(scene.point_lights)])
    worst, _ = _worst_cut(scene, 0.0)
    assert worst <= 0.5 + 1e-6


@pytest.mark.gl
def test_the_tree_bench_measures_both_methods_on_both_views(renderer, capsys):
    from lighteditor.bench.tree import METHODS, SMOKE, tree_rows, tree_table
    from lighteditor.bench.tree_field import VIEWS
    from lighteditor.gpu.headless import headless_renderer

    culled = headless_renderer().method("culled")  # the bench's renderer
    binned = culled.binned
    rows = tree_rows(SMOKE, progress=False)
    assert [(r.view, r.method) for r in rows] == [(v, m) for v in VIEWS for m in METHODS]
    assert culled.binned == binned + len(rows)  # the timed frames drew the bins timed; only the accuracy size bins
    for row in rows:
        assert row.frame_ms > 0 and row.binning_ms > 0
        assert row.mean_evaluations > 0 and row.p99_evaluations >= row.mean_evaluations * 0.5
        assert row.floor_mean > 0  # the fields' ground is lit: some light must be evaluated
        assert row.worst_steps <= 1 and row.worst_linear_steps <= 0.5 + 0.05, row
        assert (row.prepare_ms > 0) == ("tree" in row.method)
    assert tree_table(rows).count("\n") == len(rows) + 1
    from lighteditor.bench.tree import preparation_table

    table = preparation_table((50,), repetitions=1)
    assert table.splitlines()[2].startswith("| 50 | ") and table.count("\n") == 2


def test_the_tree_bench_checks_the_issues_targets_from_its_rows():
    from lighteditor.bench.tree import TODAY, TreeRow, targets_table

    def row(count, method, frame, binning, evaluations, worst=1):
        return TreeRow(count, "horizon", method, "1280x720", frame, binning, 0.0, evaluations, evaluations, 1.0,
                       1.0, worst, 0.3)

    new = "culled:budget=0.5,bilinear=true"
    rows = [row(10_000, TODAY, 1000.0, 500.0, 600.0), row(10_000, new, 200.0, 1000.0, 50.0),
            row(100_000, TODAY, 9000.0, 9000.0, 5000.0), row(100_000, new, 700.0, 2000.0, 70.0, worst=2)]
    lines = targets_table(rows).splitlines()
    assert lines[2] == "| horizon | culled:budget=0.5 | met | 1.00 (not met) | 1.00 (not met) | 9.00 (not met) | " \
                       "12.00 (not met) | 5000.0 (not met) |"
    assert lines[3] == "| horizon | culled:budget=0.5,bilinear=true | not met | 0.20 (met) | 0.80 (not met) | " \
                       "3.50 (not met) | 2.25 (met) | 70.0 (not met) |"


def test_the_tree_fields_keep_the_bench_density_and_refuse_an_unknown_view():
    from lighteditor.bench.plan import SPREAD_DENSITY
    from lighteditor.bench.tree_field import tree_field

    scene = tree_field(500, "above")
    width, depth = scene.ground.size
    assert len(scene.point_lights) / (width * depth) == pytest.approx(SPREAD_DENSITY)
    heights = [light.position[1] for light in scene.point_lights]
    assert min(heights) >= 0.1 and max(heights) <= 1.0
    with pytest.raises(ValueError, match="view"):
        tree_field(10, "sideways")


def test_a_refit_that_loosens_the_tree_too_much_is_a_rebuild():
    """One light dragged across the field widens every node above it: past REBUILD_GROWTH the cache rebuilds,
    and the rebuilt tree is as tight as a fresh one."""
    from lighteditor.maths.light_tree import REBUILD_GROWTH

    scene = light_field(400)
    _, packed, _ = _tree_of(scene)
    cache = TreeCache()
    built = cache.tree_for(packed)
    nudged = packed.copy()
    nudged[0, 0] += 0.01
    assert cache.tree_for(nudged).extent() <= REBUILD_GROWTH * built.extent()
    assert cache.last_action == "refitted"
    dragged = packed.copy()
    dragged[:40, 0] = packed[:40, 0].max() - dragged[:40, 0]  # forty lights mirrored across the field
    assert built.refit(dragged).extent() > REBUILD_GROWTH * built.extent()
    tree = cache.tree_for(dragged)
    assert cache.last_action == "built" and cache.builds == 2
    assert tree.extent() == LightTree.build(dragged).extent()
