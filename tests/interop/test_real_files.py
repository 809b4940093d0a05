"""Files nobody here wrote, and our files after the tools people run on glTF.

Writers: gltf-transform (tests/node/gltf_transform.mjs), pygltflib (below) and three.js's GLTFExporter
(tests/node/three_export.mjs). Each file's expected world positions come from outside the importer: the
writing tool's own scene graph (gltf-transform's getWorldTranslation, three.js's getWorldPosition) or trimesh's
(for pygltflib's file). Each imported preset is rendered on the GL context and checked for a plausible picture.
Rewriters of our own exports: pygltflib (load, save), gltf-transform (prune, center, copy .glb -> .gltf) and
trimesh (load, export).
"""

from __future__ import annotations

import base64
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pygltflib
import pytest
import trimesh
from PIL import Image
from scene_edits import with_light, with_part

from lighteditor.gpu.options import RenderOptions
from lighteditor.interop.exposure import brightest_ground_light
from lighteditor.interop.gltf_export import export_gltf
from lighteditor.interop.gltf_import import ImportResult, import_gltf
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

from .conftest import node_tools, run_node

SIZE = (160, 100)


def transform(command: str, *args: Path) -> None:
    run_node("gltf_transform.mjs", command, *map(str, args))


@pytest.fixture(scope="session")
def transform_files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("gltf-transform")
    node_tools()
    transform("write", folder)
    return folder


# ------------------------------------------------------------------------------ pygltflib's file

PYGLTFLIB_LIGHTS = [  # as a DCC writes them: a 5 lux sun, lamps of tens of candela
    {"name": "sun", "type": "directional", "color": [1.0, 0.95, 0.9], "intensity": 5.0},
    {"name": "desk", "type": "point", "color": [1.0, 0.7, 0.4], "intensity": 40.0, "range": 15.0},
    {"name": "cone", "type": "spot", "color": [0.5, 0.7, 1.0], "intensity": 25.0,
     "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
]


def _accessor_data(positions: np.ndarray) -> tuple[bytes, list[float], list[float]]:
    data = positions.astype(np.float32)
    return data.tobytes(), data.min(axis=0).tolist(), data.max(axis=0).tolist()


def write_pygltflib_file(path: Path) -> None:
    """A scene built with pygltflib's classes: matrix and TRS nodes, nested, a floor and a table."""
    g = pygltflib
    floor = np.array([[-8, 0, -8], [8, 0, 8], [8, 0, -8], [-8, 0, -8], [-8, 0, 8], [8, 0, 8]], np.float32)
    corners = [[x, y, z] for x in (-1, 1) for y in (0, 1.5) for z in (-1, 1)]
    table = np.array([*corners, corners[0]], np.float32)  # 3 triangles through the box's corners: its bounds
    blob = b""
    accessors, views = [], []
    for points in (floor, table):
        data, low, high = _accessor_data(points)
        views.append(g.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data), target=g.ARRAY_BUFFER))
        accessors.append(g.Accessor(bufferView=len(views) - 1, componentType=g.FLOAT, count=len(points),
                                    type=g.VEC3, min=low, max=high))
        blob += data
    uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    turn = np.identity(4)  # 30 degrees about z, then moved to (1, 2, -1): a column-major matrix node
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    turn[:2, :2] = [[c, -s], [s, c]]
    turn[:3, 3] = (1.0, 2.0, -1.0)
    nodes = [
        g.Node(name="floor", mesh=0, translation=[0.0, -2.0, 0.0]),
        g.Node(name="table", mesh=1, translation=[3.0, -2.0, 0.0], scale=[1.0, 1.0, 2.0]),
        g.Node(name="lamps", matrix=turn.T.reshape(-1).tolist(), children=[3, 4]),
        g.Node(name="desk", translation=[0.0, 1.0, 0.5], extensions={"KHR_lights_punctual": {"light": 1}}),
        g.Node(name="cone", translation=[2.0, 0.0, 0.0], rotation=[-0.7071068, 0.0, 0.0, 0.7071068],
               scale=[0.5, 0.5, 0.5], extensions={"KHR_lights_punctual": {"light": 2}}),
        g.Node(name="sun", rotation=[-0.5, 0.0, 0.0, 0.8660254], extensions={"KHR_lights_punctual": {"light": 0}}),
        g.Node(name="eye", camera=0, translation=[0.0, 3.0, 12.0], rotation=[-0.0871557, 0.0, 0.0, 0.9961947]),
    ]
    gltf = g.GLTF2(
        asset=g.Asset(version="2.0", generator="pygltflib test scene"),
        scene=0, scenes=[g.Scene(name="pygltflib room", nodes=[0, 1, 2, 5, 6])], nodes=nodes,
        meshes=[g.Mesh(name=n, primitives=[g.Primitive(attributes=g.Attributes(POSITION=i))])
                for i, n in enumerate(("floor", "table"))],
        accessors=accessors, bufferViews=views, buffers=[g.Buffer(byteLength=len(blob), uri=uri)],
        cameras=[g.Camera(type="perspective", perspective=g.Perspective(yfov=0.9, znear=0.1, zfar=100.0))],
        extensionsUsed=["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        extensions={"KHR_lights_punctual": {"lights": PYGLTFLIB_LIGHTS}},
    )
    gltf.save(str(path))


def trimesh_world(path: Path, node: str) -> np.ndarray:
    """trimesh's world matrix of a named node: its own walk of the node tree, not ours."""
    scene = trimesh.load(str(path), force="scene")
    matrix, _ = scene.graph.get(frame_to=node)
    return np.asarray(matrix)


@pytest.fixture(scope="session")
def pygltflib_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("pygltflib") / "room.gltf"
    write_pygltflib_file(path)
    return path


# ------------------------------------------------------------------------------ the picture

def picture(renderer, scene: Scene) -> np.ndarray:
    return renderer.render(scene, SIZE, 0.0, RenderOptions.parse("forward"))


def picture_figures(pixels: np.ndarray) -> tuple[float, float, float]:
    """The share of the frame lit (any channel above 12 of 255), the share of the lit pixels that are white
    (every channel at 250 or more) and their mean brightness (the largest channel)."""
    brightness = pixels.max(axis=2)
    lit = brightness > 12
    white = pixels.min(axis=2) >= 250
    share = float(np.mean(lit))
    return share, float(white[lit].mean()) if share else 0.0, float(brightness[lit].mean()) if share else 0.0


def assert_plausible(pixels: np.ndarray, what: str) -> None:
    """Lit and not blown out: a fair share of the frame lit, few of its pixels white, their mean in between."""
    lit, white, mean = picture_figures(pixels)
    assert lit > 0.15, f"{what}: only {lit:.0%} of the frame is lit"
    assert white < 0.05, f"{what}: {white:.0%} of the lit pixels are white"
    assert 30 < mean < 230, f"{what}: the lit pixels' mean is {mean:.1f} of 255"


def assert_exposed(result: ImportResult) -> None:
    """The note states the factor, and the brightest point of the ground is at a summed light of about 1."""
    assert result.intensity_scale is not None
    (note,) = [n for n in result.notes if "exposure" in n]
    assert f"x {result.intensity_scale:.3g}" in note
    assert brightest_ground_light(result.scene) == pytest.approx(1.0, rel=0.01)


# ------------------------------------------------------------------------------ foreign files

@pytest.mark.parametrize("suffix", [".glb"])
def test_gltf_transform_file_lands_where_gltf_transform_puts_it(transform_files: Path, suffix: str, renderer):
    expected = json.loads((transform_files / "expected.json").read_text())
    result = import_gltf(transform_files / f"transform{suffix}")
    scene = result.scene
    assert result.warnings == []  # KHR_node_visibility is required and honoured
    assert [light.name for light in scene.point_lights] == ["lamp", "reading", "ghost"]
    for light in scene.point_lights:
        want = expected["lights"][light.name]
        assert light.position == pytest.approx(want["position"], abs=1e-6)
        assert light.color == pytest.approx(want["color"])
        assert light.enabled == (light.name not in expected["hidden"])
    assert any("hidden by KHR_node_visibility, so imported muted: 'ghost'" in n for n in result.notes)
    assert scene.sun.direction == pytest.approx(expected["sun"]["direction"], abs=1e-6)
    cam = expected["camera"]
    assert scene.camera.position == pytest.approx(cam["position"], abs=1e-6)
    assert np.subtract(scene.camera.target, scene.camera.position) == pytest.approx(cam["forward"], abs=1e-6)
    assert scene.camera.up == pytest.approx(cam["up"], abs=1e-6)
    # the ground: the top of the floor mesh, 5 units below the lamps, over its extent (gltf-transform's bounds)
    low, high = expected["floor"]["min"], expected["floor"]["max"]
    assert scene.ground.origin == pytest.approx((low[0], high[1], low[2]), abs=1e-6)
    assert scene.ground.size == pytest.approx((high[0] - low[0], high[2] - low[2]), abs=1e-6)
    # the 20,000 lux sun: the exposure brings it down to a summed light of 1 on the ground
    assert_exposed(result)
    assert result.intensity_scale == pytest.approx(np.pi / (20000 * np.sqrt(0.5)), rel=0.01)
    assert_plausible(picture(renderer, scene), "gltf-transform's file")
    raw = import_gltf(transform_files / f"transform{suffix}", intensity_scale=1.0).scene
    _, white, _ = picture_figures(picture(renderer, raw))  # the file's numbers as the tutorial's factors
    assert white > 0.9  # flat white: what the issue saw


def test_pygltflib_file_lands_where_trimesh_puts_it(pygltflib_file: Path, renderer):
    result = import_gltf(pygltflib_file)
    scene = result.scene
    assert [light.name for light in scene.point_lights] == ["desk", "cone"]
    for light in scene.point_lights:
        assert light.position == pytest.approx(trimesh_world(pygltflib_file, light.name)[:3, 3], abs=1e-6)
    sun = trimesh_world(pygltflib_file, "sun")
    assert scene.sun.direction == pytest.approx(-sun[:3, 2], abs=1e-6)
    # trimesh keeps no camera node: the eye is a root node at (0, 3, 12) turned 10 degrees down about x
    assert scene.camera.position == pytest.approx((0.0, 3.0, 12.0))
    down = np.radians(10.0)
    assert np.subtract(scene.camera.target, scene.camera.position) == \
        pytest.approx((0.0, -np.sin(down), -np.cos(down)), abs=1e-6)
    assert scene.camera.fov_y == pytest.approx(np.degrees(0.9))
    assert result.warnings[0] == ("room.gltf: extensions ignored (optional, not read by lighteditor): "
                                  "KHR_materials_emissive_strength")
    assert any("spot light 'cone' imported as a point light" in w for w in result.warnings)
    floor = trimesh_world(pygltflib_file, "floor")  # the floor (the table is not flat): its top, its extent
    assert scene.ground.origin == pytest.approx((-8.0, floor[1, 3], -8.0))
    assert scene.ground.size == pytest.approx((16.0, 16.0))
    assert_exposed(result)
    assert_plausible(picture(renderer, scene), "pygltflib's file")


def test_three_js_file_is_exposed_and_plausible(three_files: Path, renderer):
    result = import_gltf(three_files / "three.glb")
    assert_exposed(result)
    assert_plausible(picture(renderer, result.scene), "three.js's file")


# ------------------------------------------------------------------------------ required extensions

def test_a_required_extension_not_honoured_is_refused_by_name(transform_files: Path, tmp_path: Path):
    from lighteditor.interop.container import GltfError, pack_glb, read_gltf

    gltf = read_gltf(transform_files / "transform.glb")
    document = gltf.document
    document["extensionsUsed"].append("KHR_draco_mesh_compression")
    document["extensionsRequired"].append("KHR_draco_mesh_compression")
    out = tmp_path / "draco.glb"
    out.write_bytes(pack_glb({k: v for k, v in document.items() if k != "buffers"}, gltf.buffers[0] or b""))
    with pytest.raises(GltfError, match="'KHR_draco_mesh_compression' is required, and lighteditor cannot honour it"):
        import_gltf(out)


# ------------------------------------------------------------------------------ our files through the tools

def _studio(tmp_path: Path, texture: bool = False) -> Scene:
    scene = with_light(load_preset(presets_dir() / "studio.json"), 1, enabled=False)  # a muted light: a node a
    # pruner could take for unused
    if texture:
        image = np.zeros((4, 8, 3), np.uint8)
        image[:, :4] = (255, 0, 0)
        Image.fromarray(image).save(tmp_path / "tiles.png")
        scene = with_part(scene, "ground", texture=(tmp_path / "tiles.png").resolve())
    return scene


def test_pygltflib_load_and_save_keeps_our_file_exact(tmp_path: Path):
    scene = _studio(tmp_path)  # studio's floor is plain white: a null texture, which pygltflib would drop
    for suffix in (".gltf", ".glb"):
        ours, theirs = tmp_path / f"ours{suffix}", tmp_path / f"theirs{suffix}"
        export_gltf(scene, ours)
        pygltflib.GLTF2().load(str(ours)).save(str(theirs))
        result = import_gltf(theirs)  # import puts back what pygltflib dropped, had there been anything
        assert (result.scene, result.warnings) == (scene, [])
    document = json.loads((tmp_path / "ours.gltf").read_text())
    holders = [*document["scenes"], *document["nodes"], *document["materials"]]
    assert "null" not in json.dumps([holder.get("extras") for holder in holders])  # nothing for a tool to drop


def test_gltf_transform_prune_keeps_the_muted_light(tmp_path: Path):
    scene = _studio(tmp_path)
    export_gltf(scene, tmp_path / "ours.glb")
    node_tools()
    transform("prune", tmp_path / "ours.glb", tmp_path / "pruned.glb")
    result = import_gltf(tmp_path / "pruned.glb")
    assert (result.scene, result.warnings) == (scene, [])


def test_gltf_transform_center_moves_every_part_together(tmp_path: Path):
    scene = _studio(tmp_path)
    export_gltf(scene, tmp_path / "ours.glb")
    node_tools()
    transform("center", tmp_path / "ours.glb", tmp_path / "centered.glb")
    result = import_gltf(tmp_path / "centered.glb")
    moved = result.scene
    # gltf-transform's own offset: the parent it added (or the roots' shift), read from its file
    shift = np.subtract(moved.point_lights[0].position, scene.point_lights[0].position)
    assert np.linalg.norm(shift) > 0.5
    for old, new in zip(scene.point_lights, moved.point_lights, strict=True):
        assert np.subtract(new.position, old.position) == pytest.approx(shift, abs=1e-5)
    assert np.subtract(moved.ground.origin, scene.ground.origin) == pytest.approx(shift, abs=1e-5)
    assert np.subtract(moved.camera.position, scene.camera.position) == pytest.approx(shift, abs=1e-5)
    assert np.subtract(moved.camera.target, scene.camera.target) == pytest.approx(shift, abs=1e-5)
    assert moved.sun == scene.sun and moved.material == scene.material
    (warning,) = result.warnings
    assert "moved since lighteditor wrote it" in warning and "the ground" in warning and "the camera" in warning
    # the same picture, the scene moved as one
    assert moved.ground.size == scene.ground.size


def test_gltf_transform_copy_to_gltf_keeps_our_file_and_finds_the_image_beside_it(tmp_path: Path):
    scene = _studio(tmp_path, texture=True)
    out = tmp_path / "out"
    out.mkdir()
    export_gltf(scene, out / "ours.glb")
    node_tools()
    transform("copy", out / "ours.glb", out / "copied.gltf")
    assert import_gltf(out / "copied.gltf").scene == scene
    png = (tmp_path / "tiles.png").read_bytes()
    (tmp_path / "tiles.png").unlink()  # the preset's texture is gone: the image gltf-transform wrote beside it
    images = json.loads((out / "copied.gltf").read_text())["images"]
    assert "uri" in images[0] and (out / images[0]["uri"]).is_file()
    result = import_gltf(out / "copied.gltf")
    (warning,) = result.warnings
    assert f"the glTF file's copy (the image {images[0]['uri']!r} beside it) is used" in warning
    assert np.array_equal(np.asarray(Image.open(__import__("io").BytesIO(result.texture_png))),
                          np.asarray(Image.open(__import__("io").BytesIO(png))))
    shutil.rmtree(out)


def test_trimesh_export_keeps_the_lights_and_the_scene_keeps_the_camera(tmp_path: Path):
    scene = _studio(tmp_path)
    export_gltf(scene, tmp_path / "ours.glb")
    (tmp_path / "trimesh.glb").write_bytes(trimesh.load(str(tmp_path / "ours.glb"), force="scene")
                                           .export(file_type="glb"))
    rewritten = json.loads(subprocess.run(
        ["node", "-e", "const fs=require('fs');const b=fs.readFileSync(process.argv[1]);"
         "const n=b.readUInt32LE(12);process.stdout.write(b.subarray(20,20+n))", str(tmp_path / "trimesh.glb")],
        capture_output=True, check=True).stdout)
    assert not any("camera" in node for node in rewritten["nodes"])  # trimesh drops the camera node
    result = import_gltf(tmp_path / "trimesh.glb")
    assert result.scene == scene
    assert result.warnings == []
    assert any("the camera node is gone" in note for note in result.notes)


def test_a_file_that_lost_some_entries_falls_back_per_part(tmp_path: Path):
    from lighteditor.interop.container import pack_glb
    from lighteditor.interop.gltf_export import gltf_document

    scene = _studio(tmp_path)
    document, binary = gltf_document(scene)
    del document["nodes"][3]["extras"]  # the first light's entry (a tool dropping unknown keys on that node)
    del document["nodes"][1]["extras"]  # the camera's: its glTF camera is used
    out = tmp_path / "partial.glb"
    out.write_bytes(pack_glb(document, binary))
    result = import_gltf(out)
    got = result.scene
    assert got.point_lights[1:] == scene.point_lights[1:] and got.ground == scene.ground
    key = got.point_lights[0]
    assert key.position == scene.point_lights[0].position and key.color == scene.point_lights[0].color
    assert key.enabled
    assert got.camera.position == pytest.approx(scene.camera.position)
    assert any("entries of 1 light(s) are lost: 'key'" in w for w in result.warnings)
    assert any("camera entry is lost" in w for w in result.warnings)


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_three_js_load_and_export_keeps_our_file_exact(suffix: str, tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")  # moving lights: an animation three.js writes back
    scene = with_light(scene, 1, enabled=False)
    export_gltf(scene, tmp_path / "ours.glb")
    run_node("three_rewrite.mjs", str(tmp_path / "ours.glb"), str(tmp_path / f"three{suffix}"))
    result = import_gltf(tmp_path / f"three{suffix}")  # the scene's entry is on the root node three.js adds
    assert (result.scene, result.warnings) == (scene, [])


def test_the_printed_exposure_given_back_gives_the_same_preset(three_files: Path, transform_files: Path,
                                                              pygltflib_file: Path):
    for path in (three_files / "three.glb", transform_files / "transform.glb", pygltflib_file):
        chosen = import_gltf(path)
        again = import_gltf(path, intensity_scale=float(f"{chosen.intensity_scale:.3g}"))  # as the note prints it
        assert again.scene == chosen.scene, path.name


def _floor_file(path: Path, camera_y: float, with_mesh: bool = True) -> None:
    """A floor mesh (bounds only: an accessor without a buffer reads as zeros, and import needs only min/max)
    at y = 0, a lamp 3 above it and a camera at camera_y."""
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2] if with_mesh else [1, 2]}],
        "nodes": [{"name": "floor", "mesh": 0},
                  {"name": "lamp", "translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
                  {"name": "eye", "camera": 0, "translation": [0, camera_y, 8]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3", "min": [-5, 0, -5], "max": [5, 0, 5]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 20, "range": 10}]}},
    }
    path.write_text(json.dumps(document))


@pytest.mark.parametrize(("camera_y", "where"), [(0.0, "in"), (-1.0, "below"), (2.0, None)])
def test_a_camera_in_or_below_the_files_floor_is_reported(camera_y: float, where: str | None, tmp_path: Path):
    _floor_file(tmp_path / "floor.gltf", camera_y)
    result = import_gltf(tmp_path / "floor.gltf")
    assert result.scene.ground.origin == (-5.0, 0.0, -5.0) and result.scene.ground.size == (10.0, 10.0)
    said = [w for w in result.warnings if "the camera is" in w]
    if where is None:
        assert said == []
    else:
        assert said == [f"floor.gltf: the camera is {where} the ground's plane (camera y = {camera_y:g}, ground "
                        "y = 0): the ground is not seen from above; move the camera up"]


def test_without_geometry_the_ground_is_made_under_the_lights_with_a_note(tmp_path: Path):
    _floor_file(tmp_path / "bare.gltf", 2.0, with_mesh=False)
    result = import_gltf(tmp_path / "bare.gltf")
    assert result.scene.ground.origin[1] == 2.0  # 1 unit below the lamp
    assert any("no mesh with bounds: the ground is a checker 1 unit below the lowest light" in n
               for n in result.notes)


@pytest.mark.parametrize("breakage", [
    {"meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}]},   # no such accessor
    {"accessors": [{"min": ["a", 0, 0], "max": [1, 1, 1], "count": 3, "type": "VEC3", "componentType": 5126}]},
    {"accessors": [{"min": [0, 0], "max": [1, 1], "count": 3, "type": "VEC2", "componentType": 5126}]},
    {"meshes": [{"primitives": "none"}]},
    {"meshes": ["mesh"]},
    {"nodes": [{"name": "floor", "mesh": 5},
               {"name": "lamp", "translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
               {"name": "eye", "camera": 0, "translation": [0, 2, 8]}]},
])
def test_broken_mesh_bounds_fall_back_to_the_lights_rule(breakage: dict, tmp_path: Path):
    _floor_file(tmp_path / "broken.gltf", 2.0)
    document = json.loads((tmp_path / "broken.gltf").read_text())
    (tmp_path / "broken.gltf").write_text(json.dumps({**document, **breakage}))
    result = import_gltf(tmp_path / "broken.gltf")
    assert result.scene.ground.origin[1] == 2.0  # 1 unit below the lamp, as without geometry
    assert any("no mesh with bounds" in n for n in result.notes)
