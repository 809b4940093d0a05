"""vertex:max_error=E: the adaptive quadtree mesh is crack-free, as fine as the lighting needs, and says when
it cannot meet E."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scene_edits import with_light

from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.accuracy import compare, interior
from lighteditor.maths.adaptive_mesh import (
    MAX_DEPTH,
    MAX_LEAVES,
    AdaptiveMesh,
    build_mesh,
    check_uniform,
    uniform_triangles,
)
from lighteditor.maths.reference import render_reference, total_light
from lighteditor.scene.generate import random_scene
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Attenuation, Material, PointLight, Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

SIZE = (160, 100)


def _preset(name: str):
    if name.startswith("random"):  # random-N: lighteditor.scene.generate's scene of seed N
        return random_scene(np.random.default_rng(int(name.split("-")[1])), textured=True)
    return load_preset(presets_dir() / f"{name}.json")


def _frozen(scene: Scene, time: float) -> LightTable:
    """The lights at rest where they are at `time`, as the vertex method hands them to build_mesh."""
    lights = LightTable.from_scene(scene)
    return replace(lights, position=lights.positions_at(time), motion_amplitude=np.zeros(len(lights)))


def _dense_error(scene: Scene, lights: LightTable, mesh: AdaptiveMesh, order: int = 8) -> float:
    """Steps between the exact light and the drawn triangles' interpolation, at an order-`order` barycentric
    lattice of every triangle (denser than the mesh's own check, which must not know these points)."""
    x0, y0, z0 = scene.ground.origin
    xz = mesh.vertices[:, [0, 2]].astype(np.float64)
    corners = xz[mesh.indices.reshape(-1, 3)]  # t x 3 x 2

    def light(points: np.ndarray) -> np.ndarray:
        world = np.stack([x0 + points[..., 0], np.full(len(points), y0), z0 + points[..., 1]], axis=1)
        return total_light(scene, world, 0.0, lights)

    at_vertices = light(xz)[mesh.indices.reshape(-1, 3)]  # t x 3 x 3
    worst = 0.0
    for j in range(order + 1):
        for k in range(order + 1 - j):
            weights = np.array([order - j - k, j, k]) / order
            exact = light(np.einsum("v,tvc->tc", weights, corners))
            worst = max(worst, float(np.abs(exact - np.einsum("v,tvc->tc", weights, at_vertices)).max()))
    return worst * 255


@pytest.mark.parametrize("name", ["tutorial20", "studio", "grid64"])
def test_the_mesh_covers_the_ground_once_without_cracks(name):
    scene = _preset(name)
    mesh = build_mesh(scene, LightTable.from_scene(scene), 1.3, 4.0, max_depth=6)
    assert mesh.leaves > 16 and mesh.depth > 2  # it did refine
    xz = mesh.vertices[:, [0, 2]].astype(np.float64)
    triangles = mesh.indices.reshape(-1, 3)
    a, b, c = (xz[triangles[:, k]] for k in range(3))
    signed = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    # Every triangle wound as ground_mesh_data's (clockwise in x, z: counter-clockwise seen from +y) ...
    assert (signed < 0).all()
    # ... and together exactly the ground: no gap, no overlap.
    w, d = scene.ground.size
    assert -signed.sum() == pytest.approx(w * d, rel=1e-6)
    # No crack: an inner edge is shared by two triangles (a T-junction would leave a lone edge inside).
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    p, q = xz[unique[:, 0]], xz[unique[:, 1]]
    on_border = np.zeros(len(unique), dtype=bool)
    for k, edge in ((0, 0.0), (0, w), (1, 0.0), (1, d)):
        on_border |= np.isclose(p[:, k], edge) & np.isclose(q[:, k], edge)
    assert (counts == np.where(on_border, 1, 2)).all()


@pytest.mark.gl
@pytest.mark.parametrize(("name", "error"), [("studio", 4.0), ("tutorial20-elevated", 2.0)])
def test_adaptive_reaches_the_uniform_meshes_error_with_fewer_vertices(renderer, name, error):
    """The smallest uniform mesh as accurate as the adaptive one has more vertices than it."""
    scene = _preset(name)
    reference, mask = render_reference(scene, SIZE, 1.3)
    adaptive = compare(renderer.render(scene, SIZE, 1.3, RenderOptions.parse(f"vertex:max_error={error}")),
                       reference, mask)
    mesh = renderer.method("vertex").last_mesh
    assert mesh.met
    assert adaptive.max_steps <= error + 1  # the samples' error plus the 8-bit rounding
    for cells in (4, 8, 16, 32, 64, 128, 256):
        uniform = compare(renderer.render(scene, SIZE, 1.3, RenderOptions.parse(f"vertex:cells={cells}")),
                          reference, mask)
        if uniform.max_steps <= adaptive.max_steps:
            break
    assert mesh.vertex_count < (cells + 1) ** 2, (cells, uniform, adaptive)


@pytest.mark.gl
def test_the_mesh_is_rebuilt_when_the_lights_move_and_kept_when_nothing_changes(renderer):
    scene = _preset("tutorial20")
    options = RenderOptions.parse("vertex:max_error=2")
    method = renderer.method("vertex")
    renderer.render(scene, SIZE, 0.0, options)
    first = method.last_mesh
    renderer.render(scene, SIZE, 0.0, options)
    assert method.last_mesh is first
    renderer.render(scene, SIZE, 4.0, options)  # the chase has moved on
    assert method.last_mesh is not first
    assert not np.array_equal(method.last_mesh.vertices, first.vertices)


def test_a_highlight_narrower_than_the_finest_cell_is_reported_not_met():
    scene = replace(_preset("studio"), material=Material(1.0, 5000.0))
    scene = replace(scene, point_lights=[PointLight("pin", True, (1.0, 1.0, 1.0), 0.0, 1.0, (5.0, 0.002, 10.0),
                                     Attenuation(1.0, 0.0, 0.0))])
    mesh = build_mesh(scene, LightTable.from_scene(scene), 0.0, 1.0, max_depth=6)
    assert not mesh.met
    assert mesh.depth == 6 and mesh.worst_steps > 1.0
    assert MAX_DEPTH >= 6


# random-2 at E = 1 and random-4 at E = 4 were over E between the old check's samples (it checked the cells as two
# triangles, not the fans drawn next to finer cells, and at the finest levels at positions rounded to the grid).
@pytest.mark.parametrize("error", [1.0, 4.0])
@pytest.mark.parametrize("name", ["tutorial20", "studio", "random-1", "random-2", "random-3", "random-4", "random-5"])
def test_a_mesh_that_says_met_is_within_E_between_its_samples_too(name, error):
    scene = _preset(name)
    lights = _frozen(scene, 1.3)
    mesh = build_mesh(scene, lights, 0.0, error)
    assert mesh.met  # these are smooth enough: a mesh that reports otherwise is dishonest the other way
    assert mesh.worst_steps <= error
    assert _dense_error(scene, lights, mesh) <= error


def _per_pixel_guarantee(renderer, scene: Scene, size: tuple[int, int], time: float, error: float):
    """(the mesh, the pixels of the ground's interior more than E + 1/2 steps from the float64 reference).

    0.02 steps are float32's: the texture is filtered the same way, in float, by forward and vertex."""
    reference, mask = render_reference(scene, size, time)
    exact = np.clip(reference, 0.0, 1.0) * 255
    vertex = renderer.render(scene, size, time, RenderOptions.parse(f"vertex:max_error={error:g}"))
    over = (np.abs(vertex - exact) > error + 0.5 + 0.02).any(axis=2) & interior(mask)
    return renderer.method("vertex").last_mesh, int(over.sum())


@pytest.mark.gl
@pytest.mark.parametrize(("name", "size", "time", "error"), [
    ("tutorial20", (320, 200), 0.0, 0.5),  # the report: 25 steps off forward at rows 107-116 (the silhouette)
    ("tutorial20-elevated", SIZE, 1.3, 1.0),
    ("studio", SIZE, 1.3, 0.5),
    ("studio", SIZE, 4.0, 2.0),
    ("torches", SIZE, 1.3, 1.0),
    ("random-2", SIZE, 1.3, 1.0),
    ("random-4", SIZE, 1.3, 4.0),
    ("random-6", SIZE, 0.0, 0.5),
    ("random-8", SIZE, 2.0, 2.0),
    pytest.param("grid64", SIZE, 1.3, 8.0, marks=pytest.mark.slow),
])
def test_vertex_max_error_is_within_E_and_a_half_of_the_reference_at_every_interior_pixel(
        renderer, name, size, time, error):
    mesh, over = _per_pixel_guarantee(renderer, _preset(name), size, time, error)
    assert mesh.met and over == 0


@pytest.mark.gl
@pytest.mark.slow
def test_where_the_mesh_cannot_meet_E_it_says_so_and_still_draws_its_finest(renderer):
    """grid64's 64 pools of light under lights 0.15 to 0.65 up need more than MAX_LEAVES leaves at E = 2."""
    scene = _preset("grid64")
    mesh, _ = _per_pixel_guarantee(renderer, scene, SIZE, 1.3, 2.0)
    assert not mesh.met and mesh.worst_steps > 2.0
    assert mesh.leaves >= MAX_LEAVES - 3 and mesh.depth >= 8  # it went as fine as the leaf cap let it


@pytest.mark.gl
def test_the_reported_difference_from_forward_is_at_the_ground_silhouette_only(renderer):
    """Along the ground's outline a pixel is covered or not by how the rasteriser snaps the border vertices, which
    differ between forward's two triangles and the adaptive mesh's many: ground in one picture, sky in the other.
    Inside, the two differ by at most E + 1 steps (E for the light, 1 for the two roundings)."""
    scene = _preset("tutorial20")
    size = (320, 200)
    forward = renderer.render(scene, size, 0.0, RenderOptions.parse("forward")).astype(int)
    vertex = renderer.render(scene, size, 0.0, RenderOptions.parse("vertex:max_error=0.5")).astype(int)
    _, mask = render_reference(scene, size, 0.0)
    apart = np.abs(vertex - forward).max(axis=2)
    assert apart.max() > 2  # the report's pixels are still there ...
    assert apart[interior(mask)].max() <= 1  # ... and only there


def test_a_few_small_pools_on_a_large_ground_go_deeper_rather_than_give_up():
    """The bench's 2-light field: pools a fraction of a unit wide on a 40 x 40 ground stop at MAX_DEPTH short of
    E; with few leaves the mesh is built again DEEPER levels deeper, and meets E there."""
    from lighteditor.maths.adaptive_mesh import DEEPER, _build_mesh
    from lighteditor.scene.generate import light_field

    scene = light_field(2)
    lights = LightTable.from_scene(scene)
    shallow = _build_mesh(scene, lights, 0.0, 0.5, MAX_DEPTH, MAX_LEAVES)
    assert not shallow.met and shallow.depth == MAX_DEPTH and shallow.leaves < MAX_LEAVES // 2
    mesh = build_mesh(scene, lights, 0.0, 0.5)
    assert mesh.met and mesh.worst_steps <= 0.5
    assert MAX_DEPTH < mesh.depth <= MAX_DEPTH + DEEPER


def test_the_uniform_check_checks_exactly_the_triangles_vertex_cells_draws():
    from lighteditor.gpu.resources import ground_mesh_data

    vertices, indices = ground_mesh_data((10.0, 20.0), 8)
    drawn = vertices[:, [0, 2]][indices.reshape(-1, 3)]  # t x 3 x 2, in order
    assert np.array_equal(drawn, uniform_triangles(8) * np.array([10.0, 20.0]) / 8)
    with pytest.raises(ValueError, match="powers of two"):
        check_uniform(_preset("tutorial20"), LightTable.from_scene(_preset("tutorial20")), 0.0, 24, 0.5)


def _uniform(scene: Scene, cells: int):
    from types import SimpleNamespace

    from lighteditor.gpu.resources import ground_mesh_data

    vertices, indices = ground_mesh_data(scene.ground.size, cells)
    return SimpleNamespace(vertices=vertices, indices=indices)


@pytest.mark.gl
def test_a_uniform_mesh_that_passes_is_within_E_and_one_that_fails_truly_misses_it(renderer, high_light):
    """32 cells under a light 8 up pass at 0.5 steps, and are within 0.5 between the check's lattice points and
    within E + 1/2 of the reference at every interior pixel; under a light 2 up they fail, and the picture is
    more than a step off the reference somewhere (the 16 cells under a light 0.3 up: its pool is narrower than
    a cell)."""
    for height, cells, passes in ((8.0, 32, True), (2.0, 32, False)):
        scene = high_light(height)
        lights = _frozen(scene, 1.3)
        check = check_uniform(scene, lights, 0.0, cells, 0.5)
        assert check.met is passes and (check.worst_steps <= 0.5) is passes and not check.narrow
        size = (320, 200)  # at 160 x 100 the 2-up light's 4 steps fall between pixels (measured: 1)
        reference, mask = render_reference(scene, size, 1.3)
        exact = np.clip(reference, 0.0, 1.0) * 255
        image = renderer.render(scene, size, 1.3, RenderOptions.parse(f"vertex:cells={cells}"))
        worst = np.abs(image - exact).max(axis=2)[interior(mask)].max()
        if passes:
            assert _dense_error(scene, lights, _uniform(scene, cells)) <= 0.5
            assert worst <= 0.5 + 0.5 + 0.02
        else:  # as the bench measures auto: more than E = 1 step off the reference's 8-bit picture
            assert compare(image, reference, mask).max_steps > 1
    low = high_light(0.3)
    assert check_uniform(low, _frozen(low, 0.0), 0.0, 16, 0.5).narrow


def test_a_light_far_off_the_ground_builds_a_mesh_without_a_warning():
    # its foot's cell did not fit an int64: numpy warned "invalid value encountered in cast" (errors here)
    scene = with_light(load_preset(presets_dir() / "tutorial20.json"), 0, position=(1e30, 2.0, 3.0))
    mesh = build_mesh(scene, LightTable.from_scene(scene), 0.0, 1.0)
    assert mesh.met and mesh.vertex_count > 4
    assert check_uniform(scene, LightTable.from_scene(scene), 0.0, 16, 1.0).cells == 16
