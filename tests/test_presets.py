"""Preset files: round trips, every class of bad input, atomic saving."""

from __future__ import annotations

import copy
import dataclasses
import json
import os
from pathlib import Path

import pytest

from lighteditor.scene import presets
from lighteditor.scene.presets import PresetError, dumps_preset, load_preset, parse_preset, save_preset
from lighteditor.util.resources import default_preset, presets_dir, schema_path

SHIPPED_PRESETS = sorted(p for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json"))
TUTORIAL = json.loads(default_preset().read_text())


def with_change(path: str, value: object, document: dict | None = None) -> str:
    """The tutorial preset's text with one value replaced (path like 'point_lights.0.color'), or deleted."""
    doc = copy.deepcopy(document or TUTORIAL)
    *parents, last = path.split(".")
    node = doc
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    key = int(last) if isinstance(node, list) else last
    if value is DELETE:
        del node[key]
    else:
        node[key] = value
    return json.dumps(doc)


class _Delete:
    def __repr__(self) -> str:  # a stable test id
        return "DELETE"


DELETE = _Delete()


@pytest.mark.parametrize("path", SHIPPED_PRESETS, ids=lambda p: p.stem)
def test_shipped_presets_round_trip_exactly(path: Path, tmp_path: Path):
    scene = load_preset(path)
    copy_path = tmp_path / path.name
    save_preset(scene, copy_path)
    assert load_preset(copy_path) == scene
    # The shipped files are written in the canonical form: saving changes nothing.
    assert copy_path.read_text() == path.read_text()


def test_output_is_stable_and_diff_friendly(tmp_path: Path):
    scene = load_preset(default_preset())
    text = dumps_preset(scene)
    assert text.endswith("}\n") and not text.endswith("\n\n")
    assert '\n  "camera": {\n    "position": [5, 1, -3],' in text  # 2-space indent, vectors on one line
    keys = list(json.loads(text))
    assert keys == ["format", "version", "name", "camera", "ground", "material", "sun", "point_lights"]
    assert dumps_preset(parse_preset(text)) == text


def test_tutorial_preset_has_the_tutorial_numbers():
    scene = load_preset(default_preset())
    orange, blue = scene.point_lights
    assert scene.camera.position == (5, 1, -3) and scene.camera.target == (5, 1, -2)
    assert (scene.camera.fov_y, scene.camera.near, scene.camera.far) == (60, 1, 50)
    assert scene.ground.origin == (0, 0, 1) and scene.ground.size == (10, 20)
    assert scene.sun.direction == (-1, -1, 0) and scene.sun.diffuse_intensity == 0.01
    assert orange.color == (1, 0.5, 0) and blue.color == (0, 0.5, 1)
    # The tutorial: z = 20 * (cos s + 1) / 2 for the orange light at x = 10 - 3, sin s for the blue at 10 - 7,
    # s growing by 0.0057 per frame at 60 frames per second.
    for frame in (0, 1, 250, 1102):
        s = 0.0057 * frame
        t = frame / 60.0
        assert orange.position_at(t) == pytest.approx((7, 1, 20 * (__import__("math").cos(s) + 1) / 2))
        assert blue.position_at(t) == pytest.approx((3, 1, 20 * (__import__("math").sin(s) + 1) / 2))


def test_optional_keys_take_their_defaults():
    doc = copy.deepcopy(TUTORIAL)
    for light in doc["point_lights"]:
        del light["name"], light["enabled"], light["motion"]
    del doc["name"]
    scene = parse_preset(json.dumps(doc), default_name="mine")
    assert scene.name == "mine"
    assert [light.name for light in scene.point_lights] == ["light 0", "light 1"]
    assert all(light.enabled and light.motion is None for light in scene.point_lights)


BAD_INPUTS = [
    # (change to the tutorial preset, field in the message, words in the message)
    (("camera", DELETE), "preset", "missing required key 'camera'"),
    (("camera.fov_y", DELETE), "camera", "missing required key 'fov_y'"),
    (("point_lights.0.attenuation.exp", DELETE), "point_lights[0].attenuation", "missing required key 'exp'"),
    (("sun.colour", [1, 1, 1]), "sun", "unknown key 'colour'"),
    (("point_lights.1.attenuation.quadratic", 0.1), "point_lights[1].attenuation", "unknown key 'quadratic'"),
    (("extra", 1), "preset", "unknown key 'extra'"),
    (("sun.color", "white"), "sun.color", "expected a list, got the string 'white'"),
    (("sun.color", [1, 1]), "sun.color", "expected 3 values, got 2"),
    (("point_lights.0.position", [1, 2, 3, 4]), "point_lights[0].position", "expected 3 values, got 4"),
    (("point_lights.0.color.1", "0.5"), "point_lights[0].color[1]", "expected a number, got the string '0.5'"),
    (("point_lights.0.diffuse_intensity", True), "point_lights[0].diffuse_intensity", "expected a number"),
    (("point_lights.0.enabled", "yes"), "point_lights[0].enabled", "expected true or false"),
    (("point_lights", {}), "point_lights", "expected a list"),
    (("point_lights.0.diffuse_intensity", -0.5), "point_lights[0].diffuse_intensity", "must be >= 0, got -0.5"),
    (("sun.ambient_intensity", -1), "sun.ambient_intensity", "must be >= 0"),
    (("point_lights.1.attenuation.linear", -0.1), "point_lights[1].attenuation.linear", "must be >= 0"),
    (("material.specular_power", -2), "material.specular_power", "must be >= 0"),
    (("point_lights.1.attenuation", {"constant": 0, "linear": 0, "exp": 0}), "point_lights[1].attenuation.constant",
     "must be > 0, got 0: the attenuation constant + linear*d + exp*d^2 would reach 0 at the light"),
    (("point_lights.0.attenuation.constant", 0.0), "point_lights[0].attenuation.constant",
     "must be > 0, got 0.0"),
    (("point_lights.0.attenuation.constant", -1), "point_lights[0].attenuation.constant", "must be >= 0, got -1"),
    (("sun.direction", [0, 0, 0]), "sun.direction", "is zero"),
    (("point_lights.0.motion.axis", [0, 0, 0]), "point_lights[0].motion.axis", "is zero"),
    (("point_lights.0.motion.speed", "fast"), "point_lights[0].motion.speed", "expected a number"),
    (("point_lights.0.motion.spin", 1), "point_lights[0].motion", "unknown key 'spin'"),
    (("camera.target", [5, 1, -3]), "camera.target", "equals camera.position"),
    (("camera.up", [0, 0, 2]), "camera.up", "parallel to the view"),
    (("camera.up", [0, 0, 0]), "camera.up", "is zero"),
    (("camera.fov_y", 0), "camera.fov_y", "must be > 0"),
    (("camera.fov_y", 180), "camera.fov_y", "must be < 180"),
    (("camera.near", 0), "camera.near", "must be > 0"),
    (("camera.near", -1), "camera.near", "must be > 0"),
    (("camera.far", 1), "camera.far", "must be greater than near (1)"),
    (("camera.far", 0.5), "camera.far", "must be greater than near"),
    (("ground.size", [10, 0]), "ground.size[1]", "must be > 0"),
    (("ground.texture", 3), "ground.texture", 'expected "checker", null or a path to a .png file'),
    (("ground.texture", "floor.jpg"), "ground.texture", "a path to a .png file"),
    (("ground.texture", "missing.png"), "ground.texture", "no such file"),
    (("version", 2), "version", "version 2 is newer than this lighteditor understands"),
    (("version", "1"), "version", "must be 1"),
    (("format", "other"), "format", 'must be "lighteditor-preset"'),
    (("point_lights.0.position.0", 1e39), "point_lights[0].position[0]", "largest float32"),
    (("name", 5), "name", "expected a string"),
]


@pytest.mark.parametrize(("change", "field", "words"), BAD_INPUTS,
                         ids=[f"{c[0]}={c[1]!r}"[:60] for c, _, _ in BAD_INPUTS])
def test_bad_input_names_the_field_and_the_problem(change, field, words, tmp_path):
    text = with_change(*change)
    with pytest.raises(PresetError) as caught:
        parse_preset(text, base_dir=tmp_path)
    assert caught.value.field == field
    assert words in caught.value.problem
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize(("literal", "said"), [
    ("NaN", "NaN is not allowed"), ("Infinity", "Infinity is not allowed"), ("-Infinity", "-Infinity is not allowed"),
    # past float64 they parse to inf: the message named an Infinity the file does not hold
    ("1e400", "1e400 is out of range: numbers must be finite and fit a float32"), ("-2.5E999", "-2.5E999 is out")])
def test_non_finite_numbers_are_refused_with_their_field(literal, said):
    text = json.dumps(TUTORIAL).replace('"diffuse_intensity": 0.01', f'"diffuse_intensity": {literal}')
    with pytest.raises(PresetError) as caught:
        parse_preset(text)
    assert caught.value.field == "sun.diffuse_intensity"
    assert caught.value.problem.startswith(said)


@pytest.mark.parametrize(("text", "words"), [
    ("", "not valid JSON"),
    ('{"format": "lighteditor-preset",', "not valid JSON"),
    ("[1, 2]", "expected an object"),
    ('{"version": 1, "version": 1}', "appears twice"),
    ("[" * 100000, "not valid JSON"),
])
def test_malformed_documents(text, words):
    with pytest.raises(PresetError) as caught:
        parse_preset(text)
    assert words in str(caught.value)


def test_unreadable_files_are_errors_not_crashes(tmp_path: Path):
    with pytest.raises(PresetError, match="cannot read"):
        load_preset(tmp_path / "absent.json")
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(PresetError, match="not UTF-8 text: byte 0xff at offset 0"):
        load_preset(binary)
    with pytest.raises(PresetError, match="cannot read"):
        load_preset(tmp_path)


def test_png_texture_paths_are_relative_to_the_preset(tmp_path: Path):
    from PIL import Image

    (tmp_path / "textures").mkdir()
    Image.new("RGB", (4, 4), (10, 20, 30)).save(tmp_path / "textures" / "floor.png")
    (tmp_path / "scenes").mkdir()
    preset = tmp_path / "scenes" / "a.json"
    preset.write_text(with_change("ground.texture", "../textures/floor.png"))
    scene = load_preset(preset)
    assert Path(scene.ground.texture) == (tmp_path / "textures" / "floor.png").resolve()
    # Saved elsewhere, the path is rewritten relative to the new file, and still loads.
    moved = tmp_path / "b.json"
    save_preset(scene, moved)
    assert json.loads(moved.read_text())["ground"]["texture"] == "textures/floor.png"
    assert load_preset(moved) == scene


def test_schema_is_valid_and_accepts_every_shipped_preset():
    import jsonschema

    schema = json.loads(schema_path().read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    for path in SHIPPED_PRESETS:
        jsonschema.validate(json.loads(path.read_text()), schema)


def test_save_refuses_an_invalid_scene_and_keeps_the_old_file(tmp_path: Path):
    target = tmp_path / "keep.json"
    target.write_text("old contents")
    scene = load_preset(default_preset())
    light = scene.point_lights[0]
    scene = dataclasses.replace(scene, point_lights=[
        dataclasses.replace(light, attenuation=dataclasses.replace(light.attenuation, constant=0.0)),
        *scene.point_lights[1:]])
    with pytest.raises(PresetError, match=r"point_lights\[0\].attenuation"):
        save_preset(scene, target)
    assert target.read_text() == "old contents"
    assert os.listdir(tmp_path) == ["keep.json"]


def test_a_failure_while_writing_leaves_the_previous_file(tmp_path: Path, monkeypatch):
    target = tmp_path / "scene.json"
    original = load_preset(default_preset())
    save_preset(original, target)
    before = target.read_bytes()
    changed = dataclasses.replace(original, name="changed")

    def disk_full(fd: int) -> None:
        raise OSError(28, "No space left on device")

    # A full disk shows up at fsync at the latest: fail there, after the data was written.
    monkeypatch.setattr(os, "fsync", disk_full)
    with pytest.raises(PresetError, match="No space left on device"):
        save_preset(changed, target)
    monkeypatch.undo()
    assert target.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["scene.json"]  # no temporary file left behind
    save_preset(changed, target)
    assert load_preset(target).name == "changed"


def test_save_where_the_rename_fails_leaves_no_trace(tmp_path: Path):
    scene = load_preset(default_preset())
    occupied = tmp_path / "folder.json"
    occupied.mkdir()
    (occupied / "inside").write_text("kept")
    with pytest.raises(PresetError, match="cannot write"):
        save_preset(scene, occupied)  # a folder stands where the file would go
    assert (occupied / "inside").read_text() == "kept"
    assert sorted(os.listdir(tmp_path)) == ["folder.json"]
    with pytest.raises(PresetError, match="cannot write"):
        save_preset(scene, tmp_path / "no-such-folder" / "x.json")


def test_saving_keeps_the_file_permissions(tmp_path: Path):
    target = tmp_path / "p.json"
    target.write_text("{}")
    target.chmod(0o640)
    save_preset(load_preset(default_preset()), target)
    assert target.stat().st_mode & 0o777 == 0o640


def test_format_constant_matches_schema():
    schema = json.loads(schema_path().read_text())
    assert schema["properties"]["format"]["const"] == presets.FORMAT
    assert schema["properties"]["version"]["const"] == presets.VERSION


def test_new_files_get_the_usual_permissions(tmp_path: Path):
    old = os.umask(0o022)
    try:
        save_preset(load_preset(default_preset()), tmp_path / "new.json")
    finally:
        os.umask(old)
    assert (tmp_path / "new.json").stat().st_mode & 0o777 == 0o644


def _field_text(count: int) -> str:
    from lighteditor.bench.tree_field import tree_field

    return dumps_preset(tree_field(count, "above"))


def test_a_valid_preset_takes_the_fast_path_and_decodes_as_the_checked_path_does():
    text = _field_text(300)
    fast = presets._parse_valid(text, None, "field")
    assert fast is not None
    document = presets._parse_json(text)
    presets.check_document(document)
    assert presets._scene_from_document(document, None, "field") == fast == parse_preset(text, None, "field")


@pytest.mark.parametrize("change, field", [
    (lambda t: t.replace('"ambient_intensity": 0,', '"ambient_intensity": NaN,', 1), "point_lights[0]"),
    (lambda t: t.replace('"ambient_intensity": 0,', '"ambient_intensity": 1e400,', 1), "point_lights[0]"),
    (lambda t: t.replace('"enabled": true,', '"enabled": true, "enabled": false,', 1), "preset"),
    (lambda t: t.replace('"ambient_intensity": 0,', '"ambient_intensity": -1,', 1), "point_lights[0]"),
    (lambda t: t.replace('"ambient_intensity": 0,', '"ambient_intensity": 3.5e38,', 1), "point_lights[0]"),
])
def test_what_the_fast_path_cannot_vouch_for_goes_the_checked_way_with_its_message(change, field):
    text = change(_field_text(20))
    assert presets._parse_valid(text, None, "field") is None
    with pytest.raises(PresetError) as error:
        parse_preset(text)
    assert error.value.field.startswith(field)


def test_a_load_leaves_the_garbage_collector_as_it_found_it():
    import gc

    text = _field_text(20)
    assert gc.isenabled()
    parse_preset(text)
    with pytest.raises(PresetError):
        parse_preset(text.replace('"near": 0.5', '"near": "near"'))
    assert gc.isenabled()
    gc.disable()
    try:
        parse_preset(text)
        assert not gc.isenabled()
    finally:
        gc.enable()


@pytest.mark.parametrize("change", [
    lambda t: t.replace('"enabled": true,', '"enabled": true, "enabled": true,', 1),  # the same value twice
    lambda t: t.replace('"name": "light 3",', '"name": "a:b", "name": "light 3",', 1),  # a lost colon too
    lambda t: t.replace('"constant": 1,', '"constant": 1, "constant": 1,', 1),
    lambda t: t.replace('"fov_y": 60,', '"fov_y": 60, "fov_y": 60,', 1),
    lambda t: t.replace('"version": 1,', '"version": 1, "version": 1,', 1),
    lambda t: t.replace('"attenuation": {', '"attenuation": {"constant": 1}, "attenuation": {', 1),
])
def test_a_repeated_key_anywhere_is_refused_by_the_fast_path_too(change):
    text = change(_field_text(20))
    assert text != _field_text(20)
    assert presets._parse_valid(text, None, "field") is None
    with pytest.raises(PresetError, match="appears twice"):
        parse_preset(text)


def test_names_with_colons_and_escapes_keep_the_fast_path():
    text = _field_text(20).replace('"name": "light 3"', '"name": "light: 3 : a"', 1)
    text = text.replace('"name": "light 4"', '"name": "light\\u003a 4"', 1)
    scene = presets._parse_valid(text, None, "field")
    assert scene is not None and scene == parse_preset(text, None, "field")
    assert [light.name for light in scene.point_lights[3:5]] == ["light: 3 : a", "light: 4"]

def test_a_new_files_mode_follows_the_umask_without_ever_setting_it(tmp_path, monkeypatch):
    """Issue 24: learning the umask set it to 0 for a moment, which any other thread creating a file then got."""
    import os

    from lighteditor.util import atomic

    old = os.umask(0o027)
    try:
        calls = []
        real = os.umask
        monkeypatch.setattr(os, "umask", lambda mask: calls.append(mask) or real(mask))
        atomic.write_atomically(tmp_path / "new.json", b"{}")
        assert calls == [] and (tmp_path / "new.json").stat().st_mode & 0o777 == 0o640
    finally:
        os.umask(old)


def test_the_fast_validators_schema_with_its_references_written_out_gives_the_same_verdicts():
    """schema_refs.inline_refs (what jsonschema-rs checks a preset's text against) against the published schema,
    on every shipped preset and on documents each broken in one place a reference's siblings decide."""
    import jsonschema_rs

    from lighteditor.scene.presets import _schema
    from lighteditor.scene.schema_refs import inline_refs

    inlined = inline_refs(_schema())
    assert "$ref" not in json.dumps(inlined) and "$defs" not in inlined
    published, written_out = jsonschema_rs.validator_for(_schema()), jsonschema_rs.validator_for(inlined)
    base = json.loads(default_preset().read_text(encoding="utf-8"))
    light = base["point_lights"][0]
    breaks = [("ambient_intensity", -0.1), ("diffuse_intensity", 3.5e38), ("color", [1, -1, 0]),
              ("position", [0, 1]), ("position", [0, 1, 2, 3]), ("attenuation", {"constant": 0, "linear": 0, "exp": 0}),
              ("attenuation", {"constant": 1, "linear": -1, "exp": 0}), ("motion", None), ("spin", 1),
              ("motion", {"axis": [0, 1, 0], "amplitude": 1, "speed": 1, "phase": "0"})]
    documents = [json.loads(path.read_text(encoding="utf-8")) for path in SHIPPED_PRESETS]
    for key, value in breaks:
        document = copy.deepcopy(base)
        document["point_lights"][0] = {**light, key: value}
        documents.append(document)
    verdicts = [published.is_valid(d) for d in documents]
    assert [written_out.is_valid(d) for d in documents] == verdicts
    assert verdicts.count(False) == len(breaks) - 1  # each break refused (a null motion is allowed)


def test_references_are_written_out_only_where_the_verdicts_cannot_change():
    from lighteditor.scene.schema_refs import inline_refs

    definitions = {"n": {"type": "number", "minimum": -5}, "o": {"type": "object", "additionalProperties": False},
                   "loop": {"items": {"$ref": "#/$defs/loop"}}}
    # a bound beside a reference: the stricter one joins the definition
    assert inline_refs({"$defs": definitions, "items": {"$ref": "#/$defs/n", "minimum": 0}}) == \
        {"items": {"type": "number", "minimum": 0}}
    # properties beside additionalProperties: false would change what it allows: kept apart
    assert inline_refs({"$defs": definitions, "items": {"$ref": "#/$defs/o", "properties": {"a": True}}}) == \
        {"items": {"allOf": [{"type": "object", "additionalProperties": False}, {"properties": {"a": True}}]}}
    # data is data, booleans are schemas
    kept = {"$defs": definitions, "const": {"$ref": "#/$defs/n"}, "not": False, "items": {"$ref": "#/$defs/n"}}
    assert inline_refs(kept) == {"const": {"$ref": "#/$defs/n"}, "not": False, "items": definitions["n"]}
    # recursive, remote or nested definitions: the schema as it is
    for unchanged in ({"$defs": definitions, "items": {"$ref": "#/$defs/loop"}},
                      {"$defs": definitions, "items": {"$ref": "other.json#/$defs/n"}},
                      {"$defs": definitions, "items": {"$defs": {"m": {}}, "$ref": "#/$defs/n"}}):
        assert inline_refs(unchanged) is unchanged
