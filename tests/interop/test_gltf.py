"""glTF export and import: exact round trips, the Khronos validator, three.js's files, bad files."""

from __future__ import annotations

import base64
import json
import math
import struct
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scene_edits import with_each_light, with_light, with_part

from lighteditor.interop.container import GltfError, parse_gltf
from lighteditor.interop.conversion import gltf_window, point_to_gltf
from lighteditor.interop.gltf_export import SAMPLE_RATE, SMOOTH_KEYS, export_gltf, gltf_document
from lighteditor.interop.gltf_import import import_gltf
from lighteditor.scene.model import Motion, PointLight
from lighteditor.scene.presets import PresetError, dumps_preset, load_preset, save_preset
from lighteditor.util.resources import presets_dir

from .conftest import run_node, validate

PRESETS = sorted(p for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json"))


def _read_accessor(document: dict, binary: bytes, index: int) -> np.ndarray:
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[accessor["type"]]
    dtype = np.uint16 if accessor["componentType"] == 5123 else np.float32
    start = view["byteOffset"]
    data = np.frombuffer(binary[start:start + view["byteLength"]], dtype=dtype)
    return data.reshape(accessor["count"], width)


@pytest.mark.parametrize("preset", PRESETS, ids=lambda p: p.stem)
@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_own_files_come_back_exactly(preset: Path, suffix: str, tmp_path: Path):
    scene = load_preset(preset)
    out = tmp_path / f"{preset.stem}{suffix}"
    export_gltf(scene, out)
    result = import_gltf(out)
    assert result.warnings == []
    assert result.scene == scene
    assert dumps_preset(result.scene, presets_dir()) == preset.read_text(encoding="utf-8")


def test_the_validator_reports_nothing_for_any_shipped_preset(tmp_path: Path):
    files = []
    for preset in PRESETS:
        for suffix in (".gltf", ".glb"):
            files.append(tmp_path / f"{preset.stem}{suffix}")
            export_gltf(load_preset(preset), files[-1])
    reports = validate(files)
    assert len(reports) == len(files)
    for report in reports:
        assert (report["errors"], report["warnings"]) == (0, 0), report


def test_the_validator_does_catch_a_broken_file(tmp_path: Path):
    """The check above can fail: a quaternion that is not unit length is an error."""
    document, binary = gltf_document(load_preset(PRESETS[0]))
    document["nodes"][1]["rotation"] = [0.0, 2.0, 0.0, 0.0]
    from lighteditor.interop.container import pack_gltf

    broken = tmp_path / "broken.gltf"
    broken.write_bytes(pack_gltf(document, binary))
    assert validate([broken])[0]["errors"] > 0


def test_what_a_viewer_sees(tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")
    document, binary = gltf_document(scene)
    lights = document["extensions"]["KHR_lights_punctual"]["lights"]
    sun, orange = lights[0], lights[1]
    assert sun["type"] == "directional" and sun["intensity"] == pytest.approx(math.pi * 0.01)
    sun_node = document["nodes"][2]
    from lighteditor.interop.transforms import matrix_from_quaternion

    minus_z = matrix_from_quaternion(np.asarray(sun_node["rotation"])) @ [0, 0, -1]
    assert minus_z == pytest.approx(np.array([-1, -1, 0]) / math.sqrt(2))
    assert orange["type"] == "point" and orange["range"] == pytest.approx(1265.0)
    camera_node = document["nodes"][1]
    forward = matrix_from_quaternion(np.asarray(camera_node["rotation"])) @ [0, 0, -1]
    assert forward == pytest.approx([0, 0, 1]) and camera_node["translation"] == [5.0, 1.0, -3.0]
    assert document["cameras"][0]["perspective"] == {"yfov": pytest.approx(math.pi / 3), "znear": 1.0, "zfar": 50.0}
    # the ground: a quad facing +y with the checker embedded as PNG
    primitive = document["meshes"][0]["primitives"][0]
    positions = _read_accessor(document, binary, primitive["attributes"]["POSITION"])
    indices = _read_accessor(document, binary, primitive["indices"]).ravel()
    a, b, c = positions[indices[:3]]
    assert np.cross(b - a, c - a)[1] > 0  # counter-clockwise seen from above
    assert positions.max(axis=0) == pytest.approx([10, 0, 20])
    view = document["bufferViews"][document["images"][0]["bufferView"]]
    png = binary[view["byteOffset"]:view["byteOffset"] + view["byteLength"]]
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert document["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] == 0.0


def test_motion_is_a_linear_animation_over_one_period():
    scene = load_preset(presets_dir() / "tutorial20.json")
    document, binary = gltf_document(scene)
    animation = document["animations"][0]
    assert [c["target"] for c in animation["channels"]] == [{"node": 3, "path": "translation"},
                                                           {"node": 4, "path": "translation"}]
    sampler = animation["samplers"][1]
    assert sampler["interpolation"] == "LINEAR"
    times = _read_accessor(document, binary, sampler["input"]).ravel()
    period = 2 * math.pi / 0.342
    assert times[0] == 0.0 and times[-1] == pytest.approx(period, rel=1e-6)
    assert np.diff(times).max() <= 1 / SAMPLE_RATE + 1e-6
    keys = _read_accessor(document, binary, sampler["output"])
    blue = scene.point_lights[1]
    for k in (0, 137, len(times) - 1):
        assert keys[k] == pytest.approx(blue.position_at(float(times[k])), abs=1e-5)
    assert document["nodes"][4]["translation"] == list(blue.position_at(0.0))


def test_a_slow_motion_gets_at_most_max_keys_and_speeds_too_far_apart_are_refused(tmp_path: Path):
    # one period at 60 keys a second: speed 1e-4 wrote 105 MB, 1e-6 asked for 2.8 GB, 1e-30 raised from numpy
    for speed in (1e-4, 1e-30):
        scene = with_each_light(load_preset(presets_dir() / "tutorial20.json"),
                                lambda light: replace(light, motion=replace(light.motion, speed=speed)))  # noqa: B023
        document, binary = gltf_document(scene)
        times = _read_accessor(document, binary, document["animations"][0]["samplers"][0]["input"]).ravel()
        assert len(times) == SMOOTH_KEYS and times[-1] == pytest.approx(2 * math.pi / speed, rel=1e-6)
        export_gltf(scene, tmp_path / "slow.glb")
        assert dumps_preset(import_gltf(tmp_path / "slow.glb").scene) == dumps_preset(scene)  # the extras: exact
    out = tmp_path / "apart.glb"
    out.write_bytes(b"previous")
    scene = load_preset(presets_dir() / "tutorial20.json")
    motions = [light.motion for light in scene.point_lights]
    # a 10-minute drift beside a fast light: 32 keys a period of the fast one need 16,001 (this exported before,
    # and must still)
    scene = with_light(with_light(scene, 0, motion=replace(motions[0], speed=0.01)), 1,
                       motion=replace(motions[1], speed=5.0))
    document, binary = gltf_document(scene)
    assert len(_read_accessor(document, binary, document["animations"][0]["samplers"][0]["input"])) == 16_001
    scene = with_light(scene, 0, motion=replace(motions[0], speed=1e-5))  # 32 keys a period of the other: 16 million
    with pytest.raises(PresetError, match=r"^point_lights\[0\] \(orange\): one period of its motion .* at most "
                                          r"1,000,000 glTF keys"):
        export_gltf(scene, out)
    scene = with_light(scene, 0, motion=replace(motions[0], speed=1e-300))
    with pytest.raises(PresetError, match="past glTF's float32 key times"):
        export_gltf(scene, out)
    assert out.read_bytes() == b"previous"


def test_a_muted_light_is_kept_but_lights_nothing(tmp_path: Path):
    scene = with_light(load_preset(presets_dir() / "studio.json"), 1, enabled=False)
    document, _ = gltf_document(scene)
    node = document["nodes"][3 + 1]
    assert node["name"] == scene.point_lights[1].name
    # a light of intensity 0, not a node without one: gltf-transform prune deletes an empty node
    light = document["extensions"]["KHR_lights_punctual"]["lights"][node["extensions"]["KHR_lights_punctual"]["light"]]
    assert light["intensity"] == 0.0
    assert len(document["extensions"]["KHR_lights_punctual"]["lights"]) == 1 + 3
    export_gltf(scene, tmp_path / "muted.glb")
    assert import_gltf(tmp_path / "muted.glb").scene == scene


def test_a_textured_ground_keeps_its_reference_or_its_embedded_copy(tmp_path: Path):
    image = np.zeros((4, 8, 3), np.uint8)
    image[:, :4] = (255, 0, 0)
    Image.fromarray(image).save(tmp_path / "tiles.png")
    scene = with_part(load_preset(presets_dir() / "studio.json"), "ground", texture=(tmp_path / "tiles.png").resolve())
    out = tmp_path / "out" / "textured.gltf"
    out.parent.mkdir()
    export_gltf(scene, out)
    assert import_gltf(out).scene == scene
    (tmp_path / "tiles.png").unlink()
    result = import_gltf(out)
    assert "the glTF file's copy (embedded in its buffer) is used" in result.warnings[0]
    assert result.scene.ground.texture is None
    from io import BytesIO

    assert np.array_equal(np.asarray(Image.open(BytesIO(result.texture_png))), image)


def test_a_light_moved_elsewhere_keeps_its_new_place(tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")
    document, binary = gltf_document(scene)
    document["nodes"][3]["translation"][0] += 2.0
    from lighteditor.interop.container import pack_glb

    out = tmp_path / "moved.glb"
    out.write_bytes(pack_glb(document, binary))
    result = import_gltf(out)
    assert result.scene.point_lights[0].position == (9.0, 1.0, 10.0)
    assert result.scene.point_lights[0].motion == scene.point_lights[0].motion
    assert "moved" in result.warnings[0]


def test_a_light_named_like_the_sun_stays_a_light(tmp_path: Path):
    scene = load_preset(presets_dir() / "studio.json")
    scene = replace(scene, point_lights=[replace(light, name=name) for light, name in
                                         zip(scene.point_lights, ("sun", "camera", "ground"), strict=True)])
    export_gltf(scene, tmp_path / "names.gltf")
    assert import_gltf(tmp_path / "names.gltf").scene == scene


# ------------------------------------------------------------------------------ third-party files

@pytest.mark.parametrize(("name", "suffix"), [("tutorial20", ".glb"), ("torches", ".gltf")])
def test_three_js_loads_our_export_and_plays_the_chase(name: str, suffix: str, tmp_path: Path):
    scene = load_preset(presets_dir() / f"{name}.json")
    out = tmp_path / f"{name}{suffix}"
    export_gltf(scene, out)
    times = [0.0, 0.7, 2.5, 10.0]
    loaded = json.loads(run_node("three_load.mjs", str(out), *map(str, times)))
    lights = loaded["lights"]

    def three_name(light: PointLight) -> str:
        return light.name.replace(" ", "_")  # three.js's PropertyBinding.sanitizeNodeName

    assert [(light["name"], light["type"]) for light in lights] == [("sun", "DirectionalLight")] + [
        (three_name(light), "PointLight") for light in scene.point_lights]
    for light, seen in zip(scene.point_lights, lights[1:], strict=True):
        converted = point_to_gltf(light, scene.material)
        assert seen["intensity"] == pytest.approx(converted.intensity)
        assert (seen["distance"], seen["decay"]) == (pytest.approx(converted.range), 2)
    assert loaded["camera"]["fov"] == pytest.approx(scene.camera.fov_y)
    moving = [light for light in scene.point_lights if light.motion is not None]
    (clip,) = loaded["animations"]
    assert clip["duration"] == pytest.approx(2 * math.pi / min(light.motion.speed for light in moving), rel=1e-6)
    assert clip["tracks"] == [f"{three_name(light)}.position" for light in moving]
    for t, positions in zip(times, loaded["sampled"], strict=True):
        for light in scene.point_lights:  # LINEAR keys at 60 per second follow the motion closely
            assert positions[three_name(light)] == pytest.approx(light.position_at(t), abs=1e-3), (light.name, t)


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_three_js_files_import_with_the_stated_conversion(three_files: Path, suffix: str):
    expected = json.loads((three_files / "expected.json").read_text())
    result = import_gltf(three_files / f"three{suffix}", intensity_scale=1.0)  # the conversion, no exposure
    scene = result.scene
    assert [light.name for light in scene.point_lights] == ["bulb", "spot", "lamp"]
    for light in scene.point_lights:
        want = expected["lights"][light.name]
        assert light.position == pytest.approx(want["position"], abs=1e-9)  # nested, rotated, scaled nodes
        assert light.color == pytest.approx(want["color"])
        window = gltf_window(1.0, want["range"])
        assert light.diffuse_intensity == pytest.approx(want["intensity"] / math.pi * window * 1.01)
        assert (light.attenuation.constant, light.attenuation.linear, light.attenuation.exp) == (0.01, 0.0, 1.0)
    # bulb: 10 cd, range 30, in a rig scaled by 2 and turned 90 degrees about y: at (2, 4, 1)
    assert scene.point_lights[0].position == pytest.approx((2.0, 4.0, 1.0))
    assert scene.point_lights[0].diffuse_intensity == pytest.approx(10 / math.pi * (1 - (1 / 30) ** 4) * 1.01)
    sun = scene.sun
    assert sun.direction == pytest.approx(expected["sun"]["direction"])
    assert sun.diffuse_intensity == pytest.approx(3.0 / math.pi)
    assert sun.color == pytest.approx(expected["sun"]["color"])
    cam = expected["camera"]
    assert scene.camera.position == pytest.approx(cam["position"])
    view = np.subtract(scene.camera.target, scene.camera.position)
    assert view == pytest.approx(cam["forward"])
    assert scene.camera.up == pytest.approx(cam["up"])
    assert (scene.camera.fov_y, scene.camera.near, scene.camera.far) == pytest.approx((50.0, 0.1, 200.0))
    assert any("spot light 'spot'" in w for w in result.warnings)
    assert any("directional light 'fill' dropped" in w for w in result.warnings)
    # the ground is the top of the file's 20 x 0.1 x 20 floor box, from its accessor's bounds
    assert scene.ground.origin == pytest.approx((-10.0, 0.05, -10.0))
    assert scene.ground.size == pytest.approx((20.0, 20.0))


def test_three_js_import_saves_a_valid_preset_and_takes_a_ground(three_files: Path, tmp_path: Path):
    like = load_preset(presets_dir() / "studio.json")
    result = import_gltf(three_files / "three.glb", ground_like=like, intensity_scale=1.0)
    assert result.scene.ground == like.ground and result.scene.material == like.material
    save_preset(result.scene, tmp_path / "three.json")
    assert load_preset(tmp_path / "three.json") == result.scene
    # and our export of it is a light three.js would recognise: the same intensity back
    exported = point_to_gltf(result.scene.point_lights[2], result.scene.material)
    assert exported.intensity == pytest.approx(2.5, rel=1e-3)


# ------------------------------------------------------------------------------------- bad files

def _gltf_text(**document: object) -> bytes:
    return json.dumps({"asset": {"version": "2.0"}, **document}).encode()


BAD = {
    "truncated.glb": (lambda good: good[: len(good) // 2], "truncated GLB"),
    "magic.glb": (lambda good: b"glTX" + good[4:], "magic"),
    "version.glb": (lambda good: good[:4] + struct.pack("<I", 1) + good[8:], "version 1"),
    "tiny.glb": (lambda good: good[:10], "truncated"),
    "notjson.gltf": (lambda good: b"{ this is not json", "not valid JSON"),
    "notgltf.gltf": (lambda good: b'{"format": "lighteditor-preset"}', "not glTF"),
    "version.gltf": (lambda good: b'{"asset": {"version": "1.0"}}', "only glTF 2.0"),
    "binary.gltf": (lambda good: b"\xff\xfe\x00garbage", "neither GLB"),
    "nolights.gltf": (lambda good: _gltf_text(nodes=[{"name": "a"}], scenes=[{"nodes": [0]}]), "KHR_lights_punctual"),
    "nan.gltf": (lambda good: _gltf_text(nodes=[{"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}])
                 .replace(b"[1, 0, 0, 0, 0, 1", b"[NaN, 0, 0, 0, 0, 1"), "nodes[0].matrix[0]"),
    "shortmatrix.gltf": (lambda good: _gltf_text(nodes=[{"matrix": [1, 0, 0]}], scenes=[{"nodes": [0]}],
                                                 extensions={"KHR_lights_punctual": {"lights": []}}),
                         "nodes[0].matrix: must be a list of 16 numbers"),
    "badlight.gltf": (lambda good: _gltf_text(
        nodes=[{"extensions": {"KHR_lights_punctual": {"light": 3}}}], scenes=[{"nodes": [0]}],
        extensions={"KHR_lights_punctual": {"lights": [{"type": "point"}]}}), "3 is not one of the 1 lights"),
    "undeclared.gltf": (lambda good: _gltf_text(
        nodes=[{"extensions": {"KHR_lights_punctual": {"light": 0}}}], scenes=[{"nodes": [0]}],
        extensions={"OTHER": {}}), "KHR_lights_punctual"),
    "cycle.gltf": (lambda good: _gltf_text(nodes=[{"children": [1]}, {"children": [0]}], scenes=[{"nodes": [0]}],
                                           extensions={"KHR_lights_punctual": {"lights": []}}), "twice"),
    "area.gltf": (lambda good: _gltf_text(
        nodes=[{"extensions": {"KHR_lights_punctual": {"light": 0}}}], scenes=[{"nodes": [0]}],
        extensions={"KHR_lights_punctual": {"lights": [{"type": "area"}]}}), "'area' is not directional"),
    "negative.gltf": (lambda good: _gltf_text(
        nodes=[{"extensions": {"KHR_lights_punctual": {"light": 0}}}], scenes=[{"nodes": [0]}],
        extensions={"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": -1}]}}), "intensity"),
    "notype.gltf": (lambda good: _gltf_text(
        nodes=[{"extensions": {"KHR_lights_punctual": {"light": 0}}}], scenes=[{"nodes": [0]}],
        extensions={"KHR_lights_punctual": {"lights": [{"color": [1, 1, 1]}]}}), "type: is missing"),
    "extras.glb": (None, "extras.lighteditor"),
    # a light 1e300 out: the ground made around it has no size in floats (the message named no file, and a field
    # the user never wrote)
    "faraway.gltf": (lambda good: _gltf_text(
        nodes=[{"translation": [1e300, 0, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
        scenes=[{"nodes": [0]}], extensions={"KHR_lights_punctual": {"lights": [{"type": "point"}]}}),
        "not a valid preset (ground.size[0]: must be > 0, got 0.0); give the ground and camera with --ground-like"),
    # found by fuzzing: a level of the document that is not the object or list it should be
    "scenenodes.gltf": (lambda good: _gltf_text(scenes=[{"nodes": 5}], extensions={"KHR_lights_punctual": {}}),
                        "scenes[0].nodes: must be a list"),
    "lightsnumber.gltf": (lambda good: _gltf_text(
        nodes=[{"extensions": {"KHR_lights_punctual": {"light": 0}}}], scenes=[{"nodes": [0]}],
        extensions={"KHR_lights_punctual": 2.5}), "lights is missing"),
}


@pytest.fixture(scope="module")
def good_glb(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    out = tmp_path_factory.mktemp("good") / "good.glb"
    export_gltf(load_preset(presets_dir() / "tutorial20.json"), out)
    return out.read_bytes()


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_files_get_one_clean_line(name: str, good_glb: bytes, tmp_path: Path):
    make, words = BAD[name]
    if make is None:  # our own extras, tampered with: the preset checks still apply
        document, binary = gltf_document(load_preset(presets_dir() / "tutorial20.json"))
        document["nodes"][3]["extras"]["lighteditor"]["attenuation"]["constant"] = 0
        from lighteditor.interop.container import pack_glb

        data = pack_glb(document, binary)
    else:
        data = make(good_glb)
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(GltfError) as caught:
        import_gltf(path)
    assert isinstance(caught.value, PresetError)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(name) and words in message, message


def test_a_data_uri_that_is_not_base64_is_refused():
    document = {"asset": {"version": "2.0"},
                "buffers": [{"byteLength": 4, "uri": "data:application/octet-stream;base64,@@@"}]}
    with pytest.raises(GltfError, match=r"buffers\[0\].uri"):
        parse_gltf(json.dumps(document).encode(), "x.gltf")
    ok = {**document, "buffers": [{"byteLength": 3, "uri": "data:application/octet-stream;base64,"
                                   + base64.b64encode(b"abc").decode()}]}
    assert parse_gltf(json.dumps(ok).encode(), "x.gltf").buffers == [b"abc"]


def test_export_refuses_a_bad_name_and_keeps_the_old_file(tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")
    with pytest.raises(GltfError, match=r"must end in \.gltf or \.glb"):
        export_gltf(scene, tmp_path / "scene.obj")
    out = tmp_path / "scene.glb"
    out.write_bytes(b"previous")
    bad = PointLight(name="bad", motion=Motion(axis=(0.0, 0.0, 0.0)))
    scene = replace(scene, point_lights=[*scene.point_lights, bad])
    with pytest.raises(PresetError, match=r"motion\.axis"):
        export_gltf(scene, out)
    assert out.read_bytes() == b"previous"
    with pytest.raises(GltfError, match="cannot write"):
        export_gltf(load_preset(presets_dir() / "tutorial20.json"), tmp_path / "missing" / "scene.glb")


def test_export_refuses_an_intensity_past_float32_and_keeps_the_old_file(tmp_path: Path):
    # a diffuse of 3e38 (a valid preset) became a glTF intensity of 8.6e38, which no reader (ours neither) holds
    out = tmp_path / "scene.gltf"
    out.write_bytes(b"previous")
    scene = with_light(load_preset(presets_dir() / "tutorial20.json"), 1, diffuse_intensity=3e38)
    with pytest.raises(PresetError, match=rf"point_lights\[1\] \({scene.point_lights[1].name}\): its glTF intensity "
                                          r"8\.\d+e\+38 is past the largest float32"):
        export_gltf(scene, out)
    scene = with_part(load_preset(presets_dir() / "tutorial20.json"), "sun", diffuse_intensity=3e38)
    with pytest.raises(PresetError, match=r"^sun: its glTF intensity"):
        export_gltf(scene, out)
    assert out.read_bytes() == b"previous"


def _own_export_with(change: Callable[[dict, dict, dict], object]) -> tuple[dict, bytes]:
    document, binary = gltf_document(load_preset(presets_dir() / "tutorial20.json"))
    node = document["nodes"][3]  # the first point light
    change(document, node, document["extensions"]["KHR_lights_punctual"]["lights"][
        node["extensions"]["KHR_lights_punctual"]["light"]])
    return document, binary


OWN_BROKEN = {
    "index": (lambda doc, node, light: node["extensions"]["KHR_lights_punctual"].update(light=99),
              "nodes[3].extensions.KHR_lights_punctual.light: 99 is not one of"),
    "color": (lambda doc, node, light: light.update(color=[1, "x", 0]), ".color: must be a list of 3 numbers"),
    "type": (lambda doc, node, light: light.update(type="area"), ".type: 'area' is not directional"),
    "intensity": (lambda doc, node, light: light.update(intensity=-5), ".intensity: must be a number >= 0"),
}


@pytest.mark.parametrize("name", sorted(OWN_BROKEN))
def test_our_own_export_with_broken_gltf_lights_is_refused_despite_its_extras(name: str, tmp_path: Path):
    from lighteditor.interop.container import pack_glb

    change, words = OWN_BROKEN[name]
    out = tmp_path / "broken.glb"
    out.write_bytes(pack_glb(*_own_export_with(change)))
    with pytest.raises(GltfError) as caught:
        import_gltf(out)
    assert words in str(caught.value) and "\n" not in str(caught.value)
