"""vertex:max_error=E: the adaptive quadtree mesh is crack-free, as fine as the lighting needs, and says when
it cannot meet E."""

from __future__ import annotations

import numpy as np
import pytest

from lighteditor.accuracy import compare
from lighteditor.adaptive_mesh import MAX_DEPTH, build_mesh
from lighteditor.gpu.options import RenderOptions
from lighteditor.light_table import LightTable
from lighteditor.presets import load_preset
from lighteditor.reference import render_reference
from lighteditor.resources import presets_dir
from lighteditor.scene import Attenuation, Material, PointLight

SIZE = (160, 100)


def _preset(name: str):
    return load_preset(presets_dir() / f"{name}.json")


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
    scene = _preset("studio")
    scene.material = Material(1.0, 5000.0)
    scene.point_lights = [PointLight("pin", True, (1.0, 1.0, 1.0), 0.0, 1.0, (5.0, 0.002, 10.0),
                                     Attenuation(1.0, 0.0, 0.0))]
    mesh = build_mesh(scene, LightTable.from_scene(scene), 0.0, 1.0, max_depth=6)
    assert not mesh.met
    assert mesh.depth == 6 and mesh.worst_steps > 1.0
    assert MAX_DEPTH >= 6
