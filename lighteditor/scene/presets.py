"""Preset files: JSON <-> Scene, validated with one clear message, saved atomically.

Validation runs in three steps, each naming the field at fault (`point_lights[1].attenuation`):
strict JSON (no NaN, no infinities, no duplicate keys), the published JSON Schema
(presets/lighteditor-preset.schema.json), then the checks a schema cannot express.

The schema is checked twice over when needed: jsonschema-rs (Rust, draft 2020-12) says whether a document is
valid, in a thirtieth of jsonschema's time (10,000 lights: about 0.2 s against 7); only a document it refuses
goes through jsonschema, whose best_match picks the message, and the document is refused only if jsonschema finds
an error too. The input is always parsed JSON (dicts, lists, str, int, float, bool, None: jsonschema-rs would also
take a tuple as an array); the property tests hold the two to the same verdict on random documents.
"""

from __future__ import annotations

import difflib
import gc
import json
import math
import os
import re
import stat
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jsonschema_rs

from lighteditor.scene.model import (
    CHECKER,
    Attenuation,
    Camera,
    DirectionalLight,
    Ground,
    Material,
    Motion,
    PointLight,
    Scene,
)
from lighteditor.util.atomic import write_atomically
from lighteditor.util.resources import schema_path

if TYPE_CHECKING:
    import jsonschema

FORMAT = "lighteditor-preset"
VERSION = 1
MAX_PRESET_BYTES = 256 * 2**20  # 10,000 lights take about 3 MiB; a larger file is not a preset (or /dev/zero)
MAX_DEPTH = 32  # objects and lists within each other; the format uses 4, the schema validator recurses
PARALLEL_TOLERANCE = 1e-9  # |sin| of the angle between up and the view below this is "parallel"


class PresetError(ValueError):
    """A preset is unusable; str() is `field: problem`."""

    def __init__(self, field: str, problem: str) -> None:
        # One line, always: a file name or an OS message can hold a line break.
        field, problem = (" ".join(part.split()) or "?" for part in (field, problem))
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.problem = problem


# ---------------------------------------------------------------------------------------- reading

def text_problem(text: str) -> str | None:
    """Why `text` cannot be a preset's text (a name, a path), or None: the one rule of the loader, the editor's
    text fields and the clipboard. A NUL ends a C string (ImGui, GL, file names); a lone surrogate (JSON's
    "\\ud800") is no character and cannot be written as UTF-8 (saving, glTF and the window title would fail)."""
    if "\0" in text:
        return "holds a NUL character (\\u0000), which no name or path may hold"
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as error:
        return (f"holds a lone surrogate (\\u{ord(text[error.start]):04x} at character {error.start}), "
                "which is not a character and cannot be saved as UTF-8")
    return None


def parse_json_text(text: str, what: str = "preset") -> Any:
    """JSON text under a preset file's limits (MAX_PRESET_BYTES, MAX_DEPTH, no duplicate keys, finite numbers
    named by their field): for text that does not come from a file (the clipboard) as for files."""
    if len(text) > MAX_PRESET_BYTES:  # characters: at least as many bytes in UTF-8
        raise PresetError(what, f"is larger than {MAX_PRESET_BYTES // 2**20} MiB: not a preset")
    try:
        document = _parse_json(text)
    except PresetError as error:
        raise PresetError(what if error.field == "preset" else error.field, error.problem) from None
    try:
        for _ in _walk(document, ""):  # the nesting limit, before anything recurses over the document
            pass
    except PresetError as error:
        raise PresetError(what, error.problem) from None
    return document


def json_problem(error: json.JSONDecodeError) -> str:
    """The decoder's complaint and where, in one line (its own messages may end in 'at': 'control character at')."""
    return f"not valid JSON: {error.msg.removesuffix(' at')} at line {error.lineno} column {error.colno}"


def load_preset(path: str | Path) -> Scene:
    """Read, validate and decode a preset file, its ground texture included: what loads also renders."""
    path = Path(path)
    return parse_preset(read_preset_text(path), base_dir=path.parent, default_name=path.stem)


def read_preset_text(path: Path) -> str:
    """The file's text: a regular file of at most MAX_PRESET_BYTES, UTF-8 (a leading BOM is allowed)."""
    if "\0" in str(path):  # open() would raise ValueError before asking the system
        raise PresetError(repr(str(path)), "cannot read: the path holds a NUL character, which no path may hold")
    try:
        with path.open("rb") as file:
            if not stat.S_ISREG(os.fstat(file.fileno()).st_mode):
                raise PresetError(str(path), "cannot read: not a regular file")
            data = file.read(MAX_PRESET_BYTES + 1)
    except IsADirectoryError:
        raise PresetError(str(path), "cannot read: it is a folder, not a preset file") from None
    except OSError as error:
        raise PresetError(str(path), f"cannot read: {_os_reason(error)}") from None
    if len(data) > MAX_PRESET_BYTES:
        raise PresetError(str(path), f"is larger than {MAX_PRESET_BYTES // 2**20} MiB: not a preset")
    try:
        return data.decode("utf-8-sig")  # editors on Windows write a BOM; it carries no meaning
    except UnicodeDecodeError as error:
        raise PresetError(str(path), f"not UTF-8 text: byte 0x{data[error.start]:02x} at offset {error.start}") \
            from None


def parse_preset(text: str, base_dir: Path | None = None, default_name: str = "untitled",
                 decode_texture: bool = True) -> Scene:
    """A scene from a preset's text. With decode_texture the ground's PNG is decoded too (as render would),
    so a damaged or oversized texture is a PresetError of `ground.texture` here rather than at the first draw."""
    with _no_cycle_collection():
        scene = _parse_valid(text, base_dir, default_name)
        if scene is None:  # not valid, or not sure: the checked path decides and words the message
            document = _parse_json(text)
            check_document(document, base_dir)
            scene = _scene_from_document(document, base_dir, default_name)
    if decode_texture:
        check_texture_decodes(scene.ground)
    return scene


@contextmanager
def _no_cycle_collection() -> Iterator[None]:
    """The cyclic garbage collector paused: parsing and decoding make millions of objects and no cycles, and
    its passes over them took about half of a 100,000-light load."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _parse_valid(text: str, base_dir: Path | None, default_name: str) -> Scene | None:
    """The scene of a preset that passes every check, by a path about four times as fast as the checked one
    (100,000 lights: the checked path spent most of its 5 s building a field path for each of 2.5 million values
    and calling Python for each number): plain parsing that still refuses duplicate keys, jsonschema-rs on the
    text itself (no Python objects handed over), the checks beyond the schema, and the numbers' finiteness at
    once on the decoded scene. None wherever it is not sure (a NaN literal, 1e400, a refusal of any of these):
    then the checked path runs from the start, so that what is refused, and its message, stay as they were."""
    if _MAYBE_UNSAVABLE_TEXT.search(text):  # a NUL or a surrogate escape: text_problem on every string decides
        return None
    try:
        document = json.loads(text, object_pairs_hook=_unique_keys, parse_constant=_refuse_constant)
    except (ValueError, RecursionError):  # JSONDecodeError is a ValueError; so are _unique_keys' refusals
        return None
    if not isinstance(document, dict) or not schema_holds_text(text):
        return None
    try:
        for check in _SEMANTIC_CHECKS:
            check(document, base_dir)
        scene = _scene_from_document(document, base_dir, default_name)
    except (PresetError, ArithmeticError, ValueError):  # an inf slipped through the schema: the checked path
        return None
    return scene if _all_finite(document, scene) else None


# What text_problem could refuse in a decoded string can only come from these escapes (a raw NUL or control
# character is no valid JSON): their rare presets take the checked path.
_MAYBE_UNSAVABLE_TEXT = re.compile(r"\\u0000|\\u[dD][89a-fA-F]")


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result = dict(pairs)
    if len(result) != len(pairs):
        raise ValueError("a key appears twice in one object")
    return result


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def _all_finite(document: dict, scene: Scene) -> bool:
    """Whether every number of a schema-valid document is finite: the numbers outside point_lights one by one,
    the lights' as the scene's float arrays (a sum is finite where its terms are: each is at most 3.4e38, the
    schema's bound, and there are far fewer than 1e270 of them)."""
    outside = [value for key, part in document.items() if key != "point_lights" for _, value in _walk(part, key)]
    if not all(math.isfinite(v) for v in outside if isinstance(v, float)):
        return False
    total = 0.0
    for light in scene.point_lights:
        a, m = light.attenuation, light.motion
        total += (sum(light.color) + light.ambient_intensity + light.diffuse_intensity + sum(light.position)
                  + a.constant + a.linear + a.exp)
        if m is not None:
            total += sum(m.axis) + m.amplitude + m.speed + m.phase
    return math.isfinite(total)


def check_texture_decodes(ground: Ground) -> None:
    """PresetError of ground.texture if its PNG cannot be decoded or is larger than textures allow."""
    if ground.texture is None or ground.texture == CHECKER:
        return
    from lighteditor.scene.textures import TextureError, load_png

    try:
        load_png(ground.texture)
    except TextureError as error:
        raise PresetError("ground.texture", str(error)) from None


def check_document(document: Any, base_dir: Path | None = None) -> None:
    """Raise PresetError for the first problem of a parsed preset document."""
    if isinstance(document, dict) and isinstance(document.get("version"), int) \
            and not isinstance(document.get("version"), bool) and document["version"] > VERSION:
        raise PresetError("version", f"version {document['version']} is newer than this lighteditor "
                                     f"understands (up to {VERSION}); upgrade lighteditor")
    for field, value in _walk(document, ""):
        if isinstance(value, str) and (problem := text_problem(value)) is not None:
            raise PresetError(field, problem)
        if isinstance(value, dict):
            for key in value:
                if (problem := text_problem(key)) is not None:
                    raise PresetError(field, f"a key {problem}")
        if isinstance(value, float) and not math.isfinite(value):
            if isinstance(value, _TooLarge):  # 1e400 parses to inf: say what the file holds
                raise PresetError(field, f"{value.text} is out of range: numbers must be finite and fit a float32 "
                                         "(at most 3.4e38 in size)")
            raise PresetError(field, f"{_json_number(value)} is not allowed: numbers must be finite")
    if not schema_holds_fast(document):
        import jsonschema  # only for a document jsonschema-rs refuses: its message (a third of a second to import)

        error = jsonschema.exceptions.best_match(_validator().iter_errors(document), key=_error_rank)
        if error is not None:
            raise PresetError(_json_path(error.absolute_path), _describe(error))
    for check in _SEMANTIC_CHECKS:
        check(document, base_dir)


def _parse_json(text: str) -> Any:
    def reject_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        result: dict[str, Any] = {}
        for key, value in pairs:
            if key in result:
                raise PresetError("preset", f"key {key!r} appears twice in one object")
            result[key] = value
        return result

    try:
        # NaN and Infinity parse to floats here and are refused with their field's name by the walk.
        return json.loads(text, object_pairs_hook=reject_duplicates, parse_float=_parse_float)
    except json.JSONDecodeError as error:
        raise PresetError("preset", json_problem(error)) from None
    except RecursionError:
        raise PresetError("preset", "not valid JSON: nested too deeply") from None
    except PresetError:
        raise
    except ValueError as error:  # an integer of more than sys.get_int_max_str_digits() digits
        raise PresetError("preset", f"not valid JSON: {str(error).split(';')[0]}") from None


def _walk(value: Any, path: str) -> Iterator[tuple[str, Any]]:
    """Every value with its field path, depth first; a stack, not recursion. A document nested deeper than
    MAX_DEPTH is refused here, before the schema validator (which recurses) sees it."""
    stack = [(path, value, 0)]
    while stack:
        path, value, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise PresetError(path, f"nested more than {MAX_DEPTH} levels deep (a preset needs 4)")
        yield path or "preset", value
        if isinstance(value, dict):
            stack += reversed([(_child(path, key), item, depth + 1) for key, item in value.items()])
        elif isinstance(value, list):
            stack += reversed([(f"{path}[{i}]", item, depth + 1) for i, item in enumerate(value)])


@cache
def _schema() -> dict:
    return json.loads(schema_path().read_text(encoding="utf-8"))


@cache
def _validator() -> jsonschema.protocols.Validator:
    import jsonschema

    cls = jsonschema.validators.validator_for(_schema())
    cls.check_schema(_schema())
    return cls(_schema())


@cache
def _fast_validator() -> Any:
    return jsonschema_rs.validator_for(_schema())  # the draft the schema names, as jsonschema's validator_for


def schema_holds_fast(document: Any) -> bool:
    """jsonschema-rs's verdict: True only for a document it validates (a value it cannot convert is a False:
    jsonschema decides)."""
    try:
        return _fast_validator().is_valid(document)
    except Exception:  # whatever it cannot take, jsonschema judges
        return False


@cache
def _text_validator() -> Any:
    from lighteditor.scene.schema_refs import inline_refs

    return jsonschema_rs.JsonTextValidator(inline_refs(_schema()))  # the same verdicts, references written out


def schema_holds_text(text: str) -> bool:
    """jsonschema-rs's verdict on a document given as JSON text (parsed in Rust: several times faster than
    handing it Python objects at 100,000 lights); False for text it cannot parse (NaN, 1e400, too deep)."""
    try:
        return _text_validator().is_valid(text)
    except Exception:  # whatever it cannot take, the checked path judges
        return False


def schema_holds(document: Any) -> bool:
    """jsonschema's verdict on the published schema (what decides a document jsonschema-rs refuses)."""
    return _validator().is_valid(document)


def _json_path(parts: Any) -> str:
    out = ""
    for part in parts:
        out = f"{out}[{part}]" if isinstance(part, int) else _child(out, part)
    return out or "preset"


def _child(path: str, key: str) -> str:
    """`path.key`, or `path["odd key"]` for a key that is empty or not a plain name (a line break, a dot)."""
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key):
        return f"{path}.{key}" if path else key
    return f"{path or 'preset'}[{json.dumps(key)}]"


def _error_rank(error: jsonschema.ValidationError) -> tuple:
    # Prefer the deepest error, then a type error over a range error: the most specific message.
    import jsonschema

    return (-len(error.absolute_path), error.validator != "type", *jsonschema.exceptions.relevance(error))


class _TooLarge(float):
    """A JSON number past float64 (1e400), which parses to +-inf: keeps its text for the message."""

    text: str

    def __new__(cls, text: str) -> _TooLarge:
        number = super().__new__(cls, text)
        number.text = text
        return number


def _parse_float(text: str) -> float:
    number = float(text)
    return _TooLarge(text) if math.isinf(number) else number


def _json_number(value: float) -> str:
    return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")


def _type_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {value!r}"
    return {dict: "an object", list: "a list"}.get(type(value), type(value).__name__)


_TYPE_WORDS = {"number": "a number", "object": "an object", "array": "a list", "string": "a string",
               "boolean": "true or false", "null": "null"}


def _describe(error: jsonschema.ValidationError) -> str:
    kind, value, schema = error.validator, error.instance, error.schema
    if kind in ("required", "additionalProperties"):
        return _describe_keys(value, schema)
    if kind == "pattern" or (kind == "type" and error.path and error.path[-1] == "texture"):
        return f'expected "checker", null or a path to a .png file, got {_type_name(value)}'
    if kind == "type" and isinstance(error.validator_value, list):
        wanted = " or ".join(_TYPE_WORDS[t] for t in error.validator_value)
        return f"expected {wanted}, got {_type_name(value)}"
    if kind == "type":
        wanted = _TYPE_WORDS.get(str(error.validator_value), str(error.validator_value))
        return f"expected {wanted}, got {_type_name(value)}"
    if kind in ("minItems", "maxItems"):
        wanted = schema.get("minItems")
        return f"expected {wanted} values, got {len(value)}"
    if kind == "minimum":
        return f"must be >= {error.validator_value:g}, got {value}"
    if kind == "exclusiveMinimum" and list(error.path)[-2:] == ["attenuation", "constant"]:
        return (f"must be > 0, got {value}: the attenuation constant + linear*d + exp*d^2 would reach 0 at the "
                "light (a division by zero)")
    if kind == "exclusiveMinimum":
        return f"must be > {error.validator_value:g}, got {value}"
    if kind == "maximum":
        return f"must be <= {error.validator_value:g} (the largest float32), got {value}"
    if kind == "exclusiveMaximum":
        return f"must be < {error.validator_value:g}, got {value}"
    if kind == "const":
        return f"must be {json.dumps(error.validator_value)}, got {json.dumps(value)}"
    return error.message


def _describe_keys(value: dict, schema: dict) -> str:
    """A missing or an unknown key; a misspelt one names both ("unknown key 'difuse_intensity' (did you mean
    'diffuse_intensity'?)"), since the user typed the unknown one."""
    known = list(schema.get("properties", {}))
    missing = [key for key in schema.get("required", ()) if key not in value]
    unknown = [key for key in value if key not in known] if schema.get("additionalProperties") is False else []
    for key in unknown:
        close = difflib.get_close_matches(key, missing or known, n=1, cutoff=0.6)
        if close:
            return f"unknown key {key!r} (did you mean {close[0]!r}?)"
    if unknown:
        also = f" (and missing required key {missing[0]!r})" if missing else ""
        return f"unknown key {unknown[0]!r} (expected one of: {', '.join(known)}){also}"
    return f"missing required key {missing[0]!r}"


# ------------------------------------------------------------------------- checks beyond the schema

def _length(v: list[float]) -> float:
    return math.sqrt(sum(c * c for c in v))


def _check_camera(doc: dict, _base: Path | None) -> None:
    cam = doc["camera"]
    view = [t - p for t, p in zip(cam["target"], cam["position"], strict=True)]
    if _length(view) == 0.0:
        raise PresetError("camera.target", "equals camera.position: the camera looks nowhere")
    if _length(cam["up"]) == 0.0:
        raise PresetError("camera.up", "is zero: it must give the screen's up direction")
    up = cam["up"]
    cross = (view[1] * up[2] - view[2] * up[1], view[2] * up[0] - view[0] * up[2],
             view[0] * up[1] - view[1] * up[0])
    if _length(cross) <= PARALLEL_TOLERANCE * _length(view) * _length(up):
        raise PresetError("camera.up", "is parallel to the view direction (target - position)")
    if cam["far"] <= cam["near"]:
        raise PresetError("camera.far", f"must be greater than near ({cam['near']}), got {cam['far']}")


def _check_directions(doc: dict, _base: Path | None) -> None:
    if _length(doc["sun"]["direction"]) == 0.0:
        raise PresetError("sun.direction", "is zero: a directional light needs a direction")
    for i, light in enumerate(doc["point_lights"]):
        motion = light.get("motion")
        if motion is not None and _length(motion["axis"]) == 0.0:
            raise PresetError(f"point_lights[{i}].motion.axis", "is zero: motion needs a direction")


def _check_texture(doc: dict, base: Path | None) -> None:
    texture = doc["ground"]["texture"]
    if texture is None or texture == CHECKER:
        return
    path = (base or Path.cwd()) / texture
    try:
        mode = path.stat().st_mode
    except (OSError, ValueError) as error:  # ValueError: a NUL in the path
        reason = "no such file" if isinstance(error, FileNotFoundError) else _os_reason(error)
        raise PresetError("ground.texture", f"{reason}: {str(path)!r}") from None
    if stat.S_ISDIR(mode):
        raise PresetError("ground.texture", f"{str(path)!r} is a folder, not a PNG file")
    if not stat.S_ISREG(mode):
        raise PresetError("ground.texture", f"{str(path)!r} is not a regular file")


_SEMANTIC_CHECKS: tuple[Callable[[dict, Path | None], None], ...] = (
    _check_camera, _check_directions, _check_texture)


def _vec3(values: list[float]) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def _scene_from_document(doc: dict, base_dir: Path | None, default_name: str) -> Scene:
    cam, ground, sun = doc["camera"], doc["ground"], doc["sun"]
    texture = ground["texture"]
    if texture not in (None, CHECKER):
        texture = ((base_dir or Path.cwd()) / texture).resolve()
    lights = []
    append = lights.append  # 100,000 lights: positional arguments and no helper calls halve this loop's time
    for i, light in enumerate(doc["point_lights"]):
        color, position, att, motion = light["color"], light["position"], light["attenuation"], light.get("motion")
        append(PointLight(
            light.get("name", f"light {i}"), light.get("enabled", True),
            (float(color[0]), float(color[1]), float(color[2])), float(light["ambient_intensity"]),
            float(light["diffuse_intensity"]), (float(position[0]), float(position[1]), float(position[2])),
            Attenuation(float(att["constant"]), float(att["linear"]), float(att["exp"])),
            None if motion is None else Motion(_vec3(motion["axis"]), float(motion["amplitude"]),
                                               float(motion["speed"]), float(motion["phase"]))))
    return Scene(
        name=doc.get("name", default_name),
        camera=Camera(_vec3(cam["position"]), _vec3(cam["target"]), _vec3(cam["up"]),
                      float(cam["fov_y"]), float(cam["near"]), float(cam["far"])),
        ground=Ground(_vec3(ground["origin"]), (float(ground["size"][0]), float(ground["size"][1])), texture),
        material=Material(float(doc["material"]["specular_intensity"]),
                          float(doc["material"]["specular_power"])),
        sun=DirectionalLight(_vec3(sun["color"]), float(sun["ambient_intensity"]),
                             float(sun["diffuse_intensity"]), _vec3(sun["direction"])),
        point_lights=lights,
    )


# ---------------------------------------------------------------------------------------- writing

def scene_to_document(scene: Scene, base_dir: Path | None = None) -> dict[str, Any]:
    """The preset document in the format's key order; a PNG texture is written relative to base_dir."""
    cam, ground, sun, material = scene.camera, scene.ground, scene.sun, scene.material
    texture: str | None
    if ground.texture is None or ground.texture == CHECKER:
        texture = ground.texture  # type: ignore[assignment]
    else:
        texture = Path(os.path.relpath(Path(ground.texture).resolve(), (base_dir or Path.cwd()).resolve())).as_posix()
    lights = []
    for light in scene.point_lights:
        entry: dict[str, Any] = {
            "name": light.name,
            "enabled": light.enabled,
            "color": list(light.color),
            "ambient_intensity": light.ambient_intensity,
            "diffuse_intensity": light.diffuse_intensity,
            "position": list(light.position),
            "attenuation": {"constant": light.attenuation.constant, "linear": light.attenuation.linear,
                            "exp": light.attenuation.exp},
        }
        if light.motion is not None:
            m = light.motion
            entry["motion"] = {"axis": list(m.axis), "amplitude": m.amplitude, "speed": m.speed,
                               "phase": m.phase}
        lights.append(entry)
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": scene.name,
        "camera": {"position": list(cam.position), "target": list(cam.target), "up": list(cam.up),
                   "fov_y": cam.fov_y, "near": cam.near, "far": cam.far},
        "ground": {"origin": list(ground.origin), "size": list(ground.size), "texture": texture},
        "material": {"specular_intensity": material.specular_intensity,
                     "specular_power": material.specular_power},
        "sun": {"color": list(sun.color), "ambient_intensity": sun.ambient_intensity,
                "diffuse_intensity": sun.diffuse_intensity, "direction": list(sun.direction)},
        "point_lights": lights,
    }


def validate_scene(scene: Scene, base_dir: Path | None = None) -> None:
    """The checks a loaded preset passes, for a scene made or edited in memory."""
    check_document(scene_to_document(scene, base_dir), base_dir)


def dumps_preset(scene: Scene, base_dir: Path | None = None) -> str:
    """Stable, diff-friendly text: fixed key order, 2-space indent, number lists on one line."""
    return _format(scene_to_document(scene, base_dir), 0) + "\n"


def _format(value: Any, indent: int) -> str:
    pad, inner = " " * indent, " " * (indent + 2)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {_format(v, indent + 2)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list):
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return "[" + ", ".join(_number(v) for v in value) + "]"
        if not value:
            return "[]"
        return "[\n" + ",\n".join(inner + _format(v, indent + 2) for v in value) + "\n" + pad + "]"
    if isinstance(value, float):
        return _number(value)
    return json.dumps(value, ensure_ascii=False)


def _number(value: float) -> str:
    if isinstance(value, bool) or not math.isfinite(value):
        raise ValueError(f"cannot write {value!r} into a preset")
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(float(value))


def save_preset(scene: Scene, path: str | Path) -> None:
    """Validate, then write atomically: a failure at any point leaves the previous file as it was."""
    path = Path(path)
    validate_scene(scene, path.parent)
    text = dumps_preset(scene, path.parent)
    try:
        write_atomically(path, text.encode("utf-8"))
    except OSError as error:
        raise PresetError(str(path), f"cannot write: {_os_reason(error)}") from None


def _os_reason(error: Exception) -> str:
    return getattr(error, "strerror", None) or str(error)
