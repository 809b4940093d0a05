"""vertex:max_error=E keeps its mesh while the lights move, re-checked every frame on the GPU
(lighteditor.gpu.mesh_check): the GPU's lattice light is the float64 one to float32, a kept mesh is within E at
every frame, and one that fails is rebuilt."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import replace

import numpy as np
import pytest

from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.mesh_check import Lattice, MeshLighting, moving
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.vertex import frozen_lights
from lighteditor.maths.accuracy import interior
from lighteditor.maths.adaptive_mesh import build_mesh, feature_split
from lighteditor.maths.reference import render_reference, total_light
from lighteditor.scene.generate import random_scene
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Attenuation, PointLight
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

SIZE = (160, 100)
pytestmark = pytest.mark.gl


def _random(seed: int):
    return random_scene(np.random.default_rng(1000 + seed), textured=True, max_lights=64)  # the bench's random-N


def _over(renderer, scene, time: float, error: float) -> int:
    """Interior pixels more than E + 1/2 steps (and float32's 0.02) from the float64 reference."""
    reference, mask = render_reference(scene, SIZE, time)
    picture = renderer.render(scene, SIZE, time, RenderOptions.parse(f"vertex:max_error={error:g}"))
    return int(((np.abs(picture - np.clip(reference, 0.0, 1.0) * 255) > error + 0.52).any(axis=2)
                & interior(mask)).sum())


def test_the_mesh_vertices_are_the_lattices_first_points():
    scene = _random(2)
    mesh = build_mesh(scene, frozen_lights(frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)), 0.0, 0.75)
    lattice = Lattice.of(mesh, scene.ground.size)
    # vertex_lattice.vs reads vertex i's light at the lattice's row i
    assert np.allclose(lattice.local[:mesh.vertex_count], mesh.vertices[:, [0, 2]], atol=1e-5)
    assert len(np.unique(lattice.local, axis=0)) == len(lattice.local)
    assert lattice.of_triangle.max() == len(lattice.local) - 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_gpus_lattice_light_is_the_float64_one(renderer, seed):
    scene = _random(seed)
    lights = LightTable.from_scene(scene)
    if not len(lights):
        pytest.skip("a scene without point lights")  # seeds 0-2 have lights: guards a change of generator
    frame = frame_inputs(scene, lights, SIZE, 0.7)
    mesh = build_mesh(scene, frozen_lights(frame), 0.0, 0.75)
    lighting = MeshLighting(renderer.gpu)
    try:
        lighting.light(mesh, scene, frame)
        gpu = lighting.lattice_light()
    finally:
        lighting.release()
    lattice = Lattice.of(mesh, scene.ground.size)
    x0, y0, z0 = scene.ground.origin
    points = np.stack([x0 + lattice.local[:, 0], np.full(len(lattice.local), y0), z0 + lattice.local[:, 1]], axis=1)
    cpu = total_light(scene, points, 0.0, frozen_lights(frame))
    # float32 against float64: thousandths of a step at most (FLOAT_MARGIN keeps 0.25 back for it)
    assert np.abs(gpu - cpu).max() * 255 < 0.01


def test_the_rechecks_foot_rule_is_the_builds(renderer):
    """holds_features looks the rule's cells up among the splittable leaves (adaptive_mesh.feature_cells), the
    moving lights only once the others held: it answers as the build's feature_split over every leaf does."""
    answers = set()
    for seed in range(8):
        scene = _random(seed)
        lights = LightTable.from_scene(scene)
        mesh = build_mesh(scene, frozen_lights(frame_inputs(scene, lights, SIZE, 0.0)), 0.0, 0.75)
        lighting = MeshLighting(renderer.gpu)
        try:
            for time in np.linspace(0.0, 8.0, 25):
                frame = frame_inputs(scene, lights, SIZE, float(time))
                split = feature_split(scene, frozen_lights(frame), 0.0, mesh.cells, mesh.grid) & mesh.splittable
                held = lighting.holds_features(mesh, scene, frame)
                assert held == (not split.any()), (seed, time)
                answers.add(held)
        finally:
            lighting.release()
    assert answers == {True, False}  # both outcomes were asked of it


@contextmanager
def _lit(renderer, seed: int, time: float):
    """The bench's random-N at `time`, its mesh and the mesh's lattice lit and bounded on the GPU."""
    scene = _random(seed)
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, time)
    mesh = build_mesh(scene, frozen_lights(frame), 0.0, 0.75)
    lighting = MeshLighting(renderer.gpu)
    try:
        lighting.light(mesh, scene, frame)
        lighting.queue_bounds()
        yield scene, mesh, lighting
    finally:
        lighting.release()


@pytest.mark.parametrize("seed", [1, 2])
def test_the_gpus_triangle_bounds_are_the_cpus_formula(renderer, seed):
    """lattice_bounds.fs is the GPU's copy of budget_kernel.lattice_bounds: on the same lattice light, every
    triangle's bound is the CPU's to float32, and never below it."""
    from lighteditor.maths.adaptive_mesh import bounds_from_light

    with _lit(renderer, seed, 0.7) as (scene, mesh, lighting):
        gpu = lighting.bounds()
        cpu = bounds_from_light(lighting.lattice_light(), Lattice.of(mesh, scene.ground.size).of_triangle,
                                mesh.triangles)
    assert len(gpu) == len(mesh.triangles) > 100
    assert (gpu >= cpu).all()  # its allowance for float32's rounding covers it
    assert np.abs(gpu - cpu).max() * 255 < 0.01
    assert gpu.max() * 255 > 0.3  # bounds of a mesh built for 0.75 steps, not zeros


def test_a_lattice_light_that_is_not_finite_fails_the_gpus_bound(renderer):
    with _lit(renderer, 2, 0.0) as (_, _, lighting):
        assert lighting.worst_steps() <= 0.75
        texture = lighting._lights[True][0]  # this frame's light (6 lights move), as a float32 overflow leaves it
        for value in (np.inf, np.nan):
            texture.write(np.array([value, 0.0, 0.0, 0.0], dtype=np.float32).tobytes(), viewport=(5, 0, 1, 1))
            lighting.queue_bounds()
            assert lighting.worst_steps() == np.inf


def test_a_kept_mesh_is_rechecked_every_frame_and_stays_within_E(renderer):
    scene = _random(2)  # 6 of its 18 lights move; its mesh held for 5 s of their motion
    method = renderer.method("vertex")
    built, kept = method.built, method.kept
    times = np.arange(0.0, 7.0, 0.25)
    for time in times:
        assert _over(renderer, scene, float(time), 0.75) == 0, time
    assert method.kept - kept >= len(times) // 2  # kept for most frames: the point of the re-check
    assert 1 <= method.built - built < len(times) // 2  # and rebuilt where it failed (past 5.6 s here)


def test_a_kept_mesh_stays_within_E_while_lights_stop_and_start_moving(renderer):
    """The frame's light is the static pass's where no light moves, else the moving pass's: which lights move
    changes what each pass holds."""
    def stopped(scene, time: float):
        """The scene with its lights held where they are at `time`."""
        return replace(scene, point_lights=[replace(light, position=tuple(light.position_at(time)), motion=None)
                                            for light in scene.point_lights])

    scene = _random(2)
    method = renderer.method("vertex")
    kept = method.kept
    for frame in range(5):
        time = 0.5 + 0.02 * frame
        assert _over(renderer, scene if frame % 2 == 0 else stopped(scene, time), time, 0.75) == 0, frame
        assert renderer.ctx.error == "GL_NO_ERROR"
    assert method.kept - kept >= 3


def test_a_kept_mesh_is_rechecked_for_another_eye(renderer):
    """No light moves: the static pass alone is the frame's light, checked again for the new eye."""
    scene = load_preset(presets_dir() / "studio.json")
    assert not moving(LightTable.from_scene(scene)).any()
    method = renderer.method("vertex")
    assert _over(renderer, scene, 0.0, 0.75) == 0
    kept, checks = method.kept, method.lighting.checks
    x, y, z = scene.camera.position
    moved = replace(scene, camera=replace(scene.camera, position=(x + 0.01, y, z)))
    assert _over(renderer, moved, 0.0, 0.75) == 0
    assert method.lighting.checks == checks + 1
    assert method.kept == kept + 1


def test_a_mesh_that_fails_its_recheck_is_rebuilt(renderer):
    scene = load_preset(presets_dir() / "tutorial20.json")  # the chase: one light sweeps 20 units along z
    method = renderer.method("vertex")
    assert _over(renderer, scene, 0.0, 2.0) == 0
    first, built = method.last_mesh, method.built
    assert _over(renderer, scene, 4.0, 2.0) == 0
    assert method.built == built + 1 and method.last_mesh is not first


def test_a_kept_mesh_is_checked_for_another_scene_too(renderer):
    """A mesh is kept across scenes with the same ground: the check decides, on the new scene's lights."""
    first = _random(2)
    second = replace(first.copy(), point_lights=[replace(light.copy(), position=(light.position[0] + 1.5,
                                                                               *light.position[1:]))
                                                 for light in first.point_lights])
    assert _over(renderer, first, 0.5, 0.75) == 0
    assert _over(renderer, second, 0.5, 0.75) == 0


def test_a_kept_mesh_whose_lattice_bound_fails_is_rebuilt(renderer):
    """The lattice bound decides here, not the rule for a light's foot: a light 3 up has moved 6 units across
    the ground, where the mesh built for it was left coarse (26 steps over at E = 1)."""
    def lit_at(x: float):
        scene = load_preset(presets_dir() / "tutorial20.json")
        return replace(scene, point_lights=[PointLight("moved", True, (1.0, 1.0, 1.0), 0.0, 5.0, (x, 3.0, 10.0),
                                                       Attenuation(1.0, 0.0, 0.3))])

    method = renderer.method("vertex")
    assert _over(renderer, lit_at(2.0), 0.0, 1.0) == 0
    first, built = method.last_mesh, method.built
    assert _over(renderer, lit_at(8.0), 0.0, 1.0) == 0
    assert method.built == built + 1 and method.last_mesh is not first


def test_a_light_too_low_for_the_finest_cell_does_not_rebuild_every_frame(renderer):
    """The build cannot split a leaf at its finest level, so its bound decides there; the re-check applied the
    foot rule to those leaves too and rebuilt every frame (a dim light 2 cm above the ground)."""
    scene = load_preset(presets_dir() / "tutorial20.json")
    scene = replace(scene, point_lights=[*scene.point_lights, PointLight(
        "low", True, (1.0, 1.0, 1.0), 0.0, 0.01, (3.0, 0.02, 5.0), Attenuation(1.0, 0.0, 0.0))])
    method = renderer.method("vertex")
    built = method.built
    for frame in range(6):
        assert _over(renderer, scene, frame / 60.0, 2.0) == 0
    assert method.built - built <= 2


def test_fewer_or_dimmer_lights_build_a_mesh_afresh(renderer):
    """A kept mesh never coarsens: one built for 18 lights passed its re-check for one and stayed 50 times
    finer (and dearer) than that light needs."""
    scene = _random(2)
    method = renderer.method("vertex")
    assert _over(renderer, scene, 0.0, 0.75) == 0
    many = method.last_mesh.vertex_count
    alone = replace(scene, point_lights=scene.point_lights[:1])
    assert _over(renderer, alone, 0.0, 0.75) == 0
    assert method.last_mesh.vertex_count < many / 4


def test_releasing_a_renderer_that_drew_a_kept_mesh_leaves_no_gl_error(gl_context):
    from lighteditor.gpu.context import headless_current
    from lighteditor.gpu.renderer import Renderer

    with headless_current() as ctx:
        other = Renderer(ctx)
        for time in (0.0, 0.1):  # the second frame keeps the mesh: its re-check's textures and targets too
            other.render(_random(2), SIZE, time, RenderOptions.parse("vertex:max_error=0.75"))
        assert other.method("vertex").kept == 1
        other.release()  # it released its parking framebuffer while bound: the next read or framebuffer failed
        ctx.simple_framebuffer((2, 2)).read()
        assert ctx.error == "GL_NO_ERROR"


def test_a_light_that_is_not_finite_meets_no_bound():
    from lighteditor.maths.adaptive_mesh import bounds_from_light, lattice_points

    triangles = np.array([[[0, 0], [1, 0], [0, 1]]])
    light = np.zeros((lattice_points(triangles).shape[1], 3))
    light[4, 1] = np.nan  # numba's max() dropped it: a float32 overflow on the GPU passed its re-check
    assert bounds_from_light(light, np.arange(len(light))[None, :], triangles)[0] == np.inf
