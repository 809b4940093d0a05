"""glTF 2.0 (.gltf or .glb) with KHR_lights_punctual -> Scene; no GL, no UI.

- lighteditor's own files: the preset entries in `extras.lighteditor` give back an equal scene, exactly. One
  rule for every part (lights, ground, camera, sun): a node that no longer stands where our export put it (a
  tool added a parent, a user moved it) moves its part with it, with a warning. A part whose entry a tool
  dropped comes from the glTF data as a foreign file's would (its intensities times the intensity_scale the
  export stated), with a warning; the rest keeps its entries. Null members our export leaves out come back.
  `ground_like` still replaces their ground and material (asked for, it wins over the extras).
- any other file: the scene's nodes are walked from its roots with their transforms (matrix or TRS, nested
  parents, scale) applied. Point lights become point lights (conversion.point_from_gltf), spot lights too with
  a warning (the cone is dropped); the first directional light is the sun (conversion.sun_from_gltf; a later
  one is dropped with a warning naming it; no directional light: the sun is off); the first camera node the
  camera (position, -Z as the view, +Y as up; no zfar: far = 1000 * znear); the ground and the material from
  `ground_like`, else the ground from the file's meshes' bounds (module geometry: accessor min/max, no buffer
  read), else `fallback_ground`'s, else a checker quad 1 unit below the lowest light, 5 units beyond the lights
  each way (a note says which); a camera in or below the ground's plane is warned of. One exposure scales all
  the file's intensities (module exposure; `intensity_scale` sets it). A light under a node that
  KHR_node_visibility hides comes in muted (a note names it). Materials and animations are not read.
- extensions: KHR_lights_punctual and KHR_node_visibility are read; any other in extensionsRequired refuses the
  file in one line naming it; the optional ones ignored are named in one warning line.
Every problem raises GltfError (a PresetError): `FILE: where: problem`, one line.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any
from urllib.parse import unquote

import numpy as np

from lighteditor.interop.container import FLOAT32_MAX, GltfError, GltfFile, data_uri_bytes, read_gltf
from lighteditor.interop.conversion import GltfLight, point_from_gltf, sun_from_gltf
from lighteditor.interop.exposure import EXPOSURE_TARGET, exposure_for, scale_intensities
from lighteditor.interop.geometry import GeometryGround, ground_from_geometry, mesh_boxes
from lighteditor.interop.gltf_export import EXTRAS_KEY, ORDER_KEY, camera_placement, sun_placement
from lighteditor.interop.transforms import trs_matrix
from lighteditor.scene.model import CHECKER, Camera, DirectionalLight, Ground, Material, PointLight, Scene
from lighteditor.scene.presets import FORMAT, VERSION, PresetError, parse_preset, scene_to_document, validate_scene

FAR_PER_NEAR = 1000.0
GROUND_MARGIN = 5.0
MOVED_TOLERANCE = 1e-5  # float32 rounding by a tool that rewrites the file is no move


@dataclass(slots=True)
class ImportResult:
    scene: Scene
    warnings: list[str] = field(default_factory=list)
    texture_png: bytes | None = None
    """The file's copy of the ground image when lighteditor's extras name a texture file that is not there (then
    scene.ground.texture is None until the caller saves these bytes and points the ground at them)."""
    notes: list[str] = field(default_factory=list)
    """What the import did that the user should know and that is not a loss: the exposure, hidden lights."""
    intensity_scale: float | None = None
    """The factor the file's glTF intensities were multiplied by; None where every light came from our extras."""


def texture_beside(preset: Path, png: bytes) -> Path:
    """Where an import's embedded ground texture goes (ImportResult.texture_png): PRESET.ground.png, or the same
    file already there (a re-import), else the first free PRESET.ground-N.png; a file of that name with other
    bytes is the user's and is never written over. The caller writes the bytes where the path does not exist."""
    for n in range(1, 10_000):
        candidate = preset.with_name(f"{preset.stem}.ground{'' if n == 1 else f'-{n}'}.png")
        try:
            if not candidate.exists() or (candidate.is_file() and candidate.read_bytes() == png):
                return candidate
        except OSError:  # unreadable: not ours to replace either
            continue
    raise GltfError("ground.texture", f"no free name for the ground's texture beside {str(preset)!r}")


@dataclass(slots=True)
class _Node:
    index: int
    world: np.ndarray
    data: dict[str, Any]
    visible: bool = True
    """False under a node that KHR_node_visibility hides (it hides its descendants too)."""


def import_gltf(path: str | Path, ground_like: Scene | None = None, fallback_ground: Scene | None = None,
                intensity_scale: float | None = None) -> ImportResult:
    """`ground_like` gives the ground and material to every file; `fallback_ground` only to files without our
    extras (the editor keeps the open scene's ground for a foreign file, and our own file's ground otherwise).
    intensity_scale: the factor for the file's glTF intensities; None chooses one (module exposure) for a
    foreign file, and takes the one our export stated for what our extras lost."""
    path = Path(path)
    if intensity_scale is not None and not 0.0 < intensity_scale < math.inf:
        raise GltfError("--intensity-scale", f"must be a finite number > 0, got {intensity_scale!r}")
    gltf = read_gltf(path)
    warnings: list[str] = []
    _check_extensions(gltf.document, path.name, warnings)
    nodes = _walk_scene(gltf.document, path.name)
    if _own_extras(gltf.document) is not None or any(_own_kind(_entry(node.data)) for node in nodes):
        result = _import_own(gltf, nodes, path, intensity_scale)
        if ground_like is not None:  # asked for on the command line: it wins over the file's own ground
            result.scene = replace(result.scene, ground=ground_like.ground, material=ground_like.material)
            result.texture_png = None
    else:
        result = _import_foreign(gltf.document, nodes, path, ground_like, fallback_ground, intensity_scale)
    result.warnings[:0] = warnings
    return result


HONOURED_EXTENSIONS = ("KHR_lights_punctual", "KHR_node_visibility")
"""What import reads; every other extension is ignored (refused where the file requires it)."""


def _check_extensions(document: dict[str, Any], name: str, warnings: list[str]) -> None:
    required = [e for e in _list(document, "extensionsRequired", name) if e not in HONOURED_EXTENSIONS]
    if required:
        raise GltfError(f"{name}: extensionsRequired", f"{', '.join(map(repr, required))} "
                        f"{'is' if len(required) == 1 else 'are'} required, and lighteditor cannot honour "
                        f"{'it' if len(required) == 1 else 'them'} (it reads {', '.join(HONOURED_EXTENSIONS)})")
    ignored = [e for e in _list(document, "extensionsUsed", name) if e not in HONOURED_EXTENSIONS]
    if ignored:
        warnings.append(f"{name}: extensions ignored (optional, not read by lighteditor): "
                        f"{', '.join(map(str, ignored))}")


# ------------------------------------------------------------------------------------ the node tree

def _list(document: dict[str, Any], key: str, name: str) -> list[Any]:
    value = document.get(key, [])
    if not isinstance(value, list):
        raise GltfError(f"{name}: {key}", "must be a list")
    return value


def _numbers(value: Any, count: int, where: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != count or \
            not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise GltfError(where, f"must be a list of {count} numbers")
    return np.asarray(value, dtype=np.float64)


def _local_matrix(node: dict[str, Any], where: str) -> np.ndarray:
    if "matrix" in node:
        return _numbers(node["matrix"], 16, f"{where}.matrix").reshape(4, 4).T  # glTF is column-major
    rotation = _numbers(node.get("rotation", [0, 0, 0, 1]), 4, f"{where}.rotation")
    if np.linalg.norm(rotation) == 0.0:
        raise GltfError(f"{where}.rotation", "is a zero quaternion")
    return trs_matrix(_numbers(node.get("translation", [0, 0, 0]), 3, f"{where}.translation"), rotation,
                      _numbers(node.get("scale", [1, 1, 1]), 3, f"{where}.scale"))


def _walk_scene(document: dict[str, Any], name: str) -> list[_Node]:
    """Every node of the default scene (or of all root nodes), depth first, with its world matrix."""
    nodes = _list(document, "nodes", name)
    scenes = _list(document, "scenes", name)
    scene_index = document.get("scene", 0)
    if scenes:
        if not isinstance(scene_index, int) or not 0 <= scene_index < len(scenes):
            raise GltfError(f"{name}: scene", f"{scene_index!r} is not one of the {len(scenes)} scenes")
        scene = scenes[scene_index]
        roots = _numbers_list(scene.get("nodes", []) if isinstance(scene, dict) else [],
                              f"{name}: scenes[{scene_index}].nodes")
    else:
        children = {c for i, n in enumerate(nodes) if isinstance(n, dict)
                    for c in _numbers_list(n.get("children", []), f"{name}: nodes[{i}].children")
                    if isinstance(c, int)}
        roots = [i for i in range(len(nodes)) if i not in children]
    out: list[_Node] = []
    seen: set[int] = set()

    def visit(index: Any, parent: np.ndarray, shown: bool, where: str) -> None:
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(nodes):
            raise GltfError(f"{name}: {where}", f"{index!r} is not a node index (0..{len(nodes) - 1})")
        if index in seen:
            raise GltfError(f"{name}: nodes[{index}]", "appears twice in the node tree (a cycle or a shared child)")
        seen.add(index)
        node = nodes[index]
        if not isinstance(node, dict):
            raise GltfError(f"{name}: nodes[{index}]", "must be an object")
        world = parent @ _local_matrix(node, f"{name}: nodes[{index}]")
        visible = shown and _member(node, "extensions", "KHR_node_visibility", "visible") is not False
        out.append(_Node(index, world, node, visible))
        for k, child in enumerate(_numbers_list(node.get("children", []), f"{name}: nodes[{index}].children")):
            visit(child, world, visible, f"nodes[{index}].children[{k}]")

    for k, root in enumerate(roots):
        visit(root, np.identity(4), True, f"scenes[{scene_index}].nodes[{k}]")
    return out


def _numbers_list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise GltfError(where, "must be a list of node indices")
    return value


def _node_light(document: dict[str, Any], node: _Node, name: str) -> tuple[dict[str, Any], str] | None:
    extension = _member(node.data, "extensions", "KHR_lights_punctual")
    if extension is None:
        return None
    lights = _member(document, "extensions", "KHR_lights_punctual", "lights")
    if not isinstance(lights, list):
        raise GltfError(f"{name}: nodes[{node.index}]", "uses a KHR_lights_punctual light, but the file's "
                                                        "extensions.KHR_lights_punctual.lights is missing")
    index = extension.get("light") if isinstance(extension, dict) else None
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(lights) \
            or not isinstance(lights[index], dict):
        raise GltfError(f"{name}: nodes[{node.index}].extensions.KHR_lights_punctual.light",
                        f"{index!r} is not one of the {len(lights)} lights")
    return lights[index], f"{name}: extensions.KHR_lights_punctual.lights[{index}]"


def _member(value: Any, *keys: str) -> Any:
    """value[k1][k2]...; None where a level is missing or not an object."""
    for key in keys:
        if not isinstance(value, dict):
            return None
        value = value.get(key)
    return value


def _position(node: _Node) -> tuple[float, float, float]:
    return (float(node.world[0, 3]), float(node.world[1, 3]), float(node.world[2, 3]))


def _axis(node: _Node, local: tuple[float, float, float], where: str) -> tuple[float, float, float]:
    v = node.world[:3, :3] @ np.asarray(local)
    length = np.linalg.norm(v)
    if not length > 0.0:
        raise GltfError(where, "the node's transform collapses its axes (a zero scale)")
    return (float(v[0] / length), float(v[1] / length), float(v[2] / length))


# --------------------------------------------------------------------------------- lighteditor's own

def _own_extras(document: dict[str, Any]) -> dict[str, Any] | None:
    """The scene's lighteditor entry: on the scene, or on a node (three.js's GLTFExporter writes the scene it
    loaded as a root node carrying the scene's extras)."""
    scenes = document.get("scenes")
    nodes = document.get("nodes")
    holders = [scenes[0]] if isinstance(scenes, list) and scenes else []
    holders += nodes if isinstance(nodes, list) else []
    for holder in holders:
        own = _entry(holder) if isinstance(holder, dict) else None
        if isinstance(own, dict) and own.get("format") == FORMAT:
            return own
    return None


def _entry(data: dict[str, Any]) -> Any:
    extras = data.get("extras")
    return extras.get(EXTRAS_KEY) if isinstance(extras, dict) else None


_OWN_KINDS = (("attenuation", "light"), ("fov_y", "camera"), ("size", "ground"), ("direction", "sun"))


def _own_kind(entry: Any) -> str | None:
    if isinstance(entry, dict):
        for key, kind in _OWN_KINDS:
            if key in entry:
                return kind
    return None


def _stated_scale(stated: dict[str, Any], name: str) -> float:
    """The intensity_scale our export states (1 where the file is older than it, or the entry is lost)."""
    scale = stated.get("intensity_scale", 1.0)
    if not isinstance(scale, (int, float)) or isinstance(scale, bool) or not 0.0 < scale < math.inf:
        raise GltfError(f"{name}: scenes[0].extras.{EXTRAS_KEY}.intensity_scale",
                        f"must be a finite number > 0, got {scale!r}")
    return float(scale)


@dataclass(slots=True)
class _GltfPart:
    """A light, sun or camera node whose entry in our extras is lost: it comes from the glTF data."""

    node: _Node
    light: GltfLight | None = None
    label: str = ""


def _import_own(gltf: GltfFile, nodes: list[_Node], path: Path, intensity_scale: float | None) -> ImportResult:
    document, name = gltf.document, path.name
    stated = _own_extras(document)
    scale = intensity_scale if intensity_scale is not None else _stated_scale(stated or {}, name)
    warnings: list[str] = []
    notes: list[str] = []
    # Each node's entry says what it is by its keys (names are the user's: a light may be called "sun").
    pieces: dict[str, tuple[dict[str, Any], _Node | None] | None] = {"camera": None, "ground": None, "sun": None}
    lights: list[tuple[dict[str, Any], _Node] | _GltfPart] = []
    lost_sun: _GltfPart | None = None
    lost_camera: _Node | None = None
    for node in nodes:
        checked = _node_gltf_light(document, node, name)  # the glTF's own light data must hold up, whatever
        entry = _entry(node.data)                          # the extras say
        kind = _own_kind(entry)
        if kind == "light":
            lights.append((entry, node))
        elif kind is not None:
            if pieces[kind] is None:
                pieces[kind] = (entry, node)
        elif checked is not None:
            label = str(_light_label(document, node, len(lights)))
            if checked[0] != "directional":
                lights.append(_GltfPart(node, checked[1], label))
            elif lost_sun is None:
                lost_sun = _GltfPart(node, checked[1], label)
        elif "camera" in node.data and lost_camera is None:
            lost_camera = node
    # The preset's order, which a tool may not keep (trimesh writes the nodes in another order).
    walk = {id(part): k for k, part in enumerate(lights)}
    lights.sort(key=lambda part: _light_order(part.node if isinstance(part, _GltfPart) else part[1], walk[id(part)]))
    materials = _list(document, "materials", name)
    material = _entry(materials[0]) if materials and isinstance(materials[0], dict) else None
    placeholder = scene_to_document(Scene(point_lights=[_lost_light(part, scale) for part in lights
                                                        if isinstance(part, _GltfPart)]))
    kept = stated or {}
    if material is None and isinstance(kept.get("material"), dict):
        material = kept["material"]  # the scene's copy: a tool rewrote the materials (trimesh)
    camera_copy = kept.get("camera") if pieces["camera"] is None and lost_camera is None else None
    if isinstance(camera_copy, dict):  # the camera node is gone (trimesh drops it): the scene's copy
        pieces["camera"] = (camera_copy, None)
        notes.append(f"{name}: the camera node is gone (a tool dropped it): the camera is the copy in the "
                     "scene's lighteditor entry")
    lost = [key for key, value in {**pieces, "material": material}.items() if value is None]
    ground_entry = pieces["ground"]
    preset = {"format": FORMAT, "version": (stated or {}).get("version", VERSION),
              "name": (stated or {}).get("name", _scene_name(document) or path.stem),
              **{key: placeholder[key] if value is None else value[0] for key, value in pieces.items()},
              "material": placeholder["material"] if material is None else material}
    if ground_entry is not None:  # our export leaves out null members (a plain white ground's texture)
        preset["ground"] = {"texture": None, **ground_entry[0]}
    lost_lights = iter(placeholder["point_lights"])
    preset["point_lights"] = [next(lost_lights) if isinstance(part, _GltfPart) else part[0] for part in lights]
    result = ImportResult(Scene(), warnings, notes=notes)
    texture = preset["ground"].get("texture") if isinstance(preset["ground"], dict) else None
    if isinstance(texture, str) and texture != CHECKER and not (path.parent / texture).is_file():
        result.texture_png, source = _file_image(gltf, path)
        preset["ground"] = {**preset["ground"], "texture": None}
        warnings.append(f"{name}: the ground's texture {texture!r} is not there; " + (
            f"the glTF file's copy ({source}) is used" if result.texture_png is not None else
            f"the glTF file's copy is not there either ({source}): the ground is plain white"))
    try:
        scene = parse_preset(json.dumps(preset), base_dir=path.parent, default_name=path.stem)
    except PresetError as error:
        raise GltfError(f"{name}: extras.{EXTRAS_KEY}", str(error)) from None
    if stated is None:
        warnings.append(f"{name}: the scene's lighteditor entry is lost: the name is the file's")
    scene = _moved(scene, pieces, [(i, part[1]) for i, part in enumerate(lights) if not isinstance(part, _GltfPart)],
           name, warnings)
    scene = _fill_lost(scene, lost, document, nodes, lost_sun, lost_camera, scale, name, warnings)
    from_gltf = [part.label for part in lights if isinstance(part, _GltfPart)]
    if from_gltf:
        warnings.append(f"{name}: lighteditor's entries of {len(from_gltf)} light(s) are lost: "
                        f"{', '.join(map(repr, from_gltf))} come from their glTF lights (intensities x {scale:g})")
    if from_gltf or "sun" in lost:
        result.intensity_scale = scale
    elif intensity_scale is not None:  # said, so that the flag is not thought to have done something
        notes.append(f"{name}: --intensity-scale is not applied: lighteditor's entries hold the preset's own "
                     "intensities (it applies to lights whose entries a tool dropped)")
    scene = _mute_hidden(scene, [part.node if isinstance(part, _GltfPart) else part[1] for part in lights], name,
                 result.notes)
    _check_camera(scene, name, warnings)
    result.scene = scene
    return result


def _light_label(document: dict[str, Any], node: _Node, count: int) -> Any:
    found = _node_light(document, node, "")
    definition = found[0] if found is not None else {}
    return definition.get("name") or node.data.get("name") or f"light {count}"


def _lost_light(part: _GltfPart, scale: float) -> PointLight:
    assert part.light is not None
    light = point_from_gltf(part.light, part.label, _position(part.node))
    # our export writes a muted light as intensity 0
    return replace(light, enabled=part.light.intensity > 0.0, diffuse_intensity=light.diffuse_intensity * scale)


def _fill_lost(scene: Scene, lost: list[str], document: dict[str, Any], nodes: list[_Node],
               lost_sun: _GltfPart | None, lost_camera: _Node | None, scale: float, name: str,
               warnings: list[str]) -> Scene:
    """The scene with the parts whose entries a tool dropped, from the glTF data as a foreign file's are."""
    if "ground" in lost:
        found = _file_ground(document, nodes, scene.point_lights)
        scene = replace(scene, ground=found.ground if found else _ground(scene.point_lights))
        warnings.append(f"{name}: lighteditor's ground entry is lost: the ground is "
                        f"{found.how if found else 'made around the lights'}, with the checker")
    if "material" in lost:
        scene = replace(scene, material=Material())
        warnings.append(f"{name}: lighteditor's material entry is lost: the material has no highlight")
    if "sun" in lost:
        if lost_sun is not None and lost_sun.light is not None:
            sun = sun_from_gltf(lost_sun.light, _axis(lost_sun.node, (0.0, 0.0, -1.0), name))
            scene = replace(scene, sun=scale_intensities(Scene(sun=sun), scale).sun)
            warnings.append(f"{name}: lighteditor's sun entry is lost: the sun is the directional light "
                            f"{lost_sun.label!r}")
        else:
            scene = replace(scene, sun=_no_sun())
            warnings.append(f"{name}: lighteditor's sun entry and the directional light are lost: the sun is off")
    if "camera" in lost:
        if lost_camera is not None:
            scene = replace(scene, camera=_camera(document, lost_camera, name, warnings))
            warnings.append(f"{name}: lighteditor's camera entry is lost: the camera is the glTF camera node")
        else:
            scene = replace(scene, camera=_default_camera(scene.ground))
            warnings.append(f"{name}: lighteditor's camera entry and the camera node are lost: the camera "
                            "looks at the ground's centre from above its front edge")
    return scene


def _light_order(node: _Node, walked: int) -> int:
    """The light's place in the preset, as our export states it beside the entry; else its place in the walk."""
    extras = node.data.get("extras")
    index = extras.get(ORDER_KEY) if isinstance(extras, dict) else None
    return index if isinstance(index, int) and not isinstance(index, bool) else walked


def _expected_placements(scene: Scene, lights: list[tuple[int, _Node]]) -> dict[str, np.ndarray]:
    """Where our export put each part's node (its matrix), from the scene the extras describe; lights: (index in
    scene.point_lights, node) of the lights whose entries are there."""
    unit = np.array([0.0, 0.0, 0.0, 1.0])
    placed = {"ground": trs_matrix(np.asarray(scene.ground.origin), unit, np.ones(3)),
              "camera": trs_matrix(*map(np.asarray, camera_placement(scene.camera)), np.ones(3)),
              "sun": trs_matrix(*map(np.asarray, sun_placement(scene)), np.ones(3))}
    for i, _ in lights:
        placed[f"light {i}"] = trs_matrix(np.asarray(scene.point_lights[i].position_at(0.0)), unit, np.ones(3))
    return placed


def _moved(scene: Scene, pieces: dict[str, tuple[dict[str, Any], _Node | None] | None],
           lights: list[tuple[int, _Node]], name: str, warnings: list[str]) -> Scene:
    """One rule for every part of our file: where its node no longer stands where our export put it (a tool
    added a parent, a user moved it), the part goes where the node is, moved as the node moved. The scene so moved."""
    expected = _expected_placements(scene, lights)
    light_of = {id(node): i for i, node in lights}
    nodes = {key: value[1] for key, value in pieces.items() if value is not None and value[1] is not None}
    for i, node in lights:
        nodes[f"light {i}"] = node
    moved, kept = [], []
    for key, node in nodes.items():
        delta = node.world @ np.linalg.inv(expected[key])
        size = max(1.0, float(np.abs(expected[key][:3, 3]).max()), float(np.abs(node.world[:3, 3]).max()))
        if np.allclose(delta[:3, :3], np.identity(3), atol=MOVED_TOLERANCE) and \
                np.allclose(delta[:3, 3], 0.0, atol=MOVED_TOLERANCE * size):
            continue
        linear = delta[:3, :3]
        shifted_only = np.allclose(linear, np.identity(3), atol=MOVED_TOLERANCE)
        if key == "ground":
            if not shifted_only:
                kept.append("the ground (its node is turned or scaled, and lighteditor's ground is a level, "
                            "axis-aligned quad: it stays where the extras put it)")
                continue
            scene = replace(scene, ground=replace(scene.ground, origin=_moved_point(delta, scene.ground.origin)))
            moved.append("the ground")
        elif key == "camera":
            cam = scene.camera
            scene = replace(scene, camera=replace(cam, position=_moved_point(delta, cam.position),
                                                  target=_moved_point(delta, cam.target),
                                                  up=_unit(linear @ np.asarray(cam.up))))
            moved.append("the camera")
        elif key == "sun":
            if shifted_only:  # a sun has no position: only a turn changes it
                continue
            scene = replace(scene, sun=replace(scene.sun, direction=_unit(linear @ np.asarray(scene.sun.direction))))
            moved.append("the sun")
        else:
            index = light_of[id(node)]
            light = scene.point_lights[index]
            light = replace(light, position=_moved_point(delta, light.position))
            if light.motion is not None and not shifted_only:
                axis = linear @ np.asarray(light.motion.axis)
                stretch = float(np.linalg.norm(axis) / np.linalg.norm(light.motion.axis))
                light = replace(light, motion=replace(light.motion, axis=_unit(axis),
                                                      amplitude=light.motion.amplitude * stretch))
            scene = replace(scene, point_lights=(*scene.point_lights[:index], light, *scene.point_lights[index + 1:]))
            moved.append(f"light {light.name!r}")
    if moved:
        warnings.append(f"{name}: moved since lighteditor wrote it, so placed where its node is now: "
                        f"{', '.join(moved)}")
    for why in kept:
        warnings.append(f"{name}: not moved with its node: {why}")
    return scene


def _moved_point(delta: np.ndarray, point: tuple[float, float, float]) -> tuple[float, float, float]:
    p = delta @ np.array([*point, 1.0])
    return (float(p[0]), float(p[1]), float(p[2]))


def _unit(v: np.ndarray) -> tuple[float, float, float]:
    v = v / np.linalg.norm(v)
    return (float(v[0]), float(v[1]), float(v[2]))


def _mute_hidden(scene: Scene, light_nodes: list[_Node], name: str, notes: list[str]) -> Scene:
    """The scene with the lights hidden by KHR_node_visibility muted."""
    muted = [not node.visible and light.enabled for light, node in zip(scene.point_lights, light_nodes, strict=True)]
    if any(muted):
        hidden = [light for light, mute in zip(scene.point_lights, muted, strict=True) if mute]
        scene = replace(scene, point_lights=[replace(light, enabled=False) if mute else light
                                             for light, mute in zip(scene.point_lights, muted, strict=True)])
        notes.append(f"{name}: hidden by KHR_node_visibility, so imported muted: "
                     f"{', '.join(repr(light.name) for light in hidden)}")
    return scene


def _file_image(gltf: GltfFile, path: Path) -> tuple[bytes | None, str]:
    """The first image's bytes, in a buffer, a data URI or a file beside the .gltf (gltf-transform copy writes
    it there), and where they were looked for, for the warning."""
    images = _list(gltf.document, "images", path.name)
    image = images[0] if images and isinstance(images[0], dict) else {}
    uri = image.get("uri")
    if isinstance(uri, str):
        if uri.startswith("data:"):
            return data_uri_bytes(uri), "a data URI"
        try:
            return (path.parent / unquote(uri)).read_bytes(), f"the image {uri!r} beside it"
        except (OSError, ValueError):
            return None, f"the image {uri!r} beside it"
    views = _list(gltf.document, "bufferViews", path.name)
    try:
        view = views[image["bufferView"]]
        data = gltf.buffers[view.get("buffer", 0)]
        start = view.get("byteOffset", 0)
        return (None if data is None else data[start:start + view["byteLength"]]), "embedded in its buffer"
    except (IndexError, KeyError, TypeError, AttributeError):
        return None, "no image in the file"


# ------------------------------------------------------------------------------- any other writer

def _gltf_light(definition: dict[str, Any], where: str) -> GltfLight:
    color = _numbers(definition.get("color", [1.0, 1.0, 1.0]), 3, f"{where}.color")
    if (color < 0).any():
        raise GltfError(f"{where}.color", "must not be negative")
    if not (color <= FLOAT32_MAX).all():  # said here, where the user can find it, not of the converted preset
        raise GltfError(f"{where}.color", f"must be <= {FLOAT32_MAX:g} (the largest float32)")
    intensity = definition.get("intensity", 1.0)
    if not isinstance(intensity, (int, float)) or isinstance(intensity, bool) or intensity < 0:
        raise GltfError(f"{where}.intensity", f"must be a number >= 0, got {intensity!r}")
    if not intensity <= FLOAT32_MAX:
        raise GltfError(f"{where}.intensity", f"must be <= {FLOAT32_MAX:g} (the largest float32), got {intensity!r}")
    light_range = definition.get("range")
    if light_range is not None and (not isinstance(light_range, (int, float)) or isinstance(light_range, bool)
                                    or not light_range > 0):
        raise GltfError(f"{where}.range", f"must be a number > 0, got {light_range!r}")
    return GltfLight((float(color[0]), float(color[1]), float(color[2])), float(intensity),
                     None if light_range is None else float(light_range))


def _node_gltf_light(document: dict[str, Any], node: _Node, name: str) -> tuple[str, GltfLight, str] | None:
    """The node's KHR_lights_punctual light checked: (type, light, where), or None for a node without one."""
    found = _node_light(document, node, name)
    if found is None:
        return None
    definition, where = found
    kind = definition.get("type")
    converted = _gltf_light(definition, where)
    if kind is None:  # required by KHR_lights_punctual (absent, or null)
        raise GltfError(f"{where}.type", "is missing: a light's type must be directional, point or spot")
    if kind not in ("directional", "point", "spot"):
        raise GltfError(f"{where}.type", f"{kind!r} is not directional, point or spot")
    return kind, converted, where


def _import_foreign(document: dict[str, Any], nodes: list[_Node], path: Path, ground_like: Scene | None,
                    fallback_ground: Scene | None, intensity_scale: float | None) -> ImportResult:
    name = path.name
    extensions = document.get("extensions")
    if not isinstance(extensions, dict) or "KHR_lights_punctual" not in extensions:
        raise GltfError(name, "no lights: the file does not use the KHR_lights_punctual extension")
    result = ImportResult(Scene())
    warnings, notes = result.warnings, result.notes
    sun: DirectionalLight | None = None
    lights: list[PointLight] = []
    light_nodes: list[_Node] = []
    sources: list[str] = []
    camera: Camera | None = None
    for node in nodes:
        checked = _node_gltf_light(document, node, name)
        if checked is not None:
            kind, converted, where = checked
            label = _light_label(document, node, len(lights))
            if kind == "directional":
                if not node.visible:
                    notes.append(f"{name}: directional light {label!r} is hidden by KHR_node_visibility: "
                                 "not the sun")
                elif sun is None:
                    sun = sun_from_gltf(converted, _axis(node, (0.0, 0.0, -1.0), where))
                else:
                    warnings.append(f"{name}: directional light {label!r} dropped: lighteditor has one sun")
            else:
                if kind == "spot":
                    warnings.append(f"{name}: spot light {label!r} imported as a point light (its cone is dropped)")
                lights.append(point_from_gltf(converted, str(label), _position(node)))
                light_nodes.append(node)
                sources.append(where)
        if camera is None and "camera" in node.data:
            camera = _camera(document, node, name, warnings)
    if not lights and sun is None:
        raise GltfError(name, "no lights: no node of the scene uses a KHR_lights_punctual light")
    if sun is None:
        warnings.append(f"{name}: no directional light: the sun is off")
        sun = _no_sun()
    if document.get("animations"):
        warnings.append(f"{name}: animations are not imported (lights stand at their rest positions)")
    found = None if ground_like else _file_ground(document, nodes, lights)
    if ground_like:
        ground, material = ground_like.ground, ground_like.material
    elif found:  # the file's own floor wins over the open scene's (fallback_ground): it is where its lights are
        ground, material = found.ground, fallback_ground.material if fallback_ground else Material()
        notes.append(f"{name}: the ground is {found.how}")
    elif fallback_ground:
        ground, material = fallback_ground.ground, fallback_ground.material
        notes.append(f"{name}: no mesh with bounds: the open scene's ground is kept")
    else:
        ground, material = _ground(lights), Material()
        notes.append(f"{name}: no mesh with bounds: the ground is a checker 1 unit below the lowest light, "
                     f"{GROUND_MARGIN:g} units beyond the lights")
    if camera is None:
        given = ground_like or (None if found else fallback_ground)  # its camera looks at its own ground
        camera = given.camera if given else _default_camera(ground)
    scene = Scene(name=_scene_name(document) or path.stem, camera=camera, ground=ground, material=material,
                  sun=sun, point_lights=lights)
    scene = _mute_hidden(scene, light_nodes, name, notes)
    scene = _expose(scene, intensity_scale, name, result)
    for light, where in zip(scene.point_lights, sources, strict=True):
        if not light.diffuse_intensity <= FLOAT32_MAX:
            raise GltfError(f"{where}.intensity", f"is too large for lighteditor (its diffuse intensity "
                            f"{light.diffuse_intensity:g} would pass {FLOAT32_MAX:g})")
    _check_camera(scene, name, warnings)
    try:
        validate_scene(scene)
    except PresetError as error:  # e.g. lights so far out that the ground made around them has no size in floats
        hint = "" if ground_like or fallback_ground else "; give the ground and camera with --ground-like PRESET"
        raise GltfError(name, f"the scene made from it is not a valid preset ({error}){hint}") from None
    result.scene = scene
    return result


def _expose(scene: Scene, intensity_scale: float | None, name: str, result: ImportResult) -> Scene:
    """One factor for all the file's intensities (module exposure), or the one asked for."""
    if intensity_scale is not None:
        factor = intensity_scale
        result.notes.append(f"{name}: intensities x {factor:g} (--intensity-scale)")
    else:
        chosen = exposure_for(scene)
        factor = 1.0 if chosen is None else chosen
        result.notes.append(
            f"{name}: exposure: the file's intensities x {factor:.3g}, which brings the brightest point of the "
            f"ground to a summed light of {EXPOSURE_TARGET:g} (--intensity-scale S sets it; 1 keeps the file's "
            "numbers)" if chosen is not None else
            f"{name}: exposure: no light reaches the ground: the file's intensities are kept (x 1)")
    result.intensity_scale = factor
    return scale_intensities(scene, factor)


def _file_ground(document: dict[str, Any], nodes: list[_Node], lights: list[PointLight]) -> GeometryGround | None:
    """The ground from the file's visible meshes' bounds (module geometry)."""
    boxes = mesh_boxes(document, [(node.world, node.data) for node in nodes if node.visible])
    points = np.asarray([light.position for light in lights], dtype=np.float64).reshape(-1, 3)
    return ground_from_geometry(boxes, points, GROUND_MARGIN)


def _check_camera(scene: Scene, name: str, warnings: list[str]) -> None:
    """A camera in or below the ground's plane sees it edge-on or from behind: a black picture."""
    height = scene.camera.position[1] - scene.ground.origin[1]
    if height <= MOVED_TOLERANCE * max(1.0, abs(scene.ground.origin[1])):
        where = "in" if abs(height) <= MOVED_TOLERANCE * max(1.0, abs(scene.ground.origin[1])) else "below"
        warnings.append(f"{name}: the camera is {where} the ground's plane (camera y = "
                        f"{scene.camera.position[1]:g}, ground y = {scene.ground.origin[1]:g}): "
                        "the ground is not seen from above; move the camera up")


def _no_sun() -> DirectionalLight:
    return DirectionalLight(color=(1.0, 1.0, 1.0), ambient_intensity=0.0, diffuse_intensity=0.0,
                            direction=(0.0, -1.0, 0.0))


def _scene_name(document: dict[str, Any]) -> str | None:
    scenes = document.get("scenes")
    if isinstance(scenes, list) and scenes and isinstance(scenes[0], dict):
        scene_name = scenes[0].get("name")
        return scene_name if isinstance(scene_name, str) and scene_name else None
    return None


def _camera(document: dict[str, Any], node: _Node, name: str, warnings: list[str]) -> Camera:
    cameras = _list(document, "cameras", name)
    index = node.data["camera"]
    where = f"{name}: nodes[{node.index}].camera"
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(cameras) \
            or not isinstance(cameras[index], dict):
        raise GltfError(where, f"{index!r} is not one of the {len(cameras)} cameras")
    definition = cameras[index]
    position = _position(node)
    forward = _axis(node, (0.0, 0.0, -1.0), where)
    up = _axis(node, (0.0, 1.0, 0.0), where)
    target = (position[0] + forward[0], position[1] + forward[1], position[2] + forward[2])
    perspective = definition.get("perspective")
    if definition.get("type") != "perspective" or not isinstance(perspective, dict):
        warnings.append(f"{name}: camera {index} is not perspective: placed as it is, with a 60 degree view")
        return Camera(position, target, up)
    where = f"{name}: cameras[{index}].perspective"
    yfov, near = perspective.get("yfov"), perspective.get("znear")
    if not isinstance(yfov, (int, float)) or not 0 < yfov < math.pi:
        raise GltfError(f"{where}.yfov", f"must be an angle in (0, pi) radians, got {yfov!r}")
    if not isinstance(near, (int, float)) or not near > 0:
        raise GltfError(f"{where}.znear", f"must be a number > 0, got {near!r}")
    far = perspective.get("zfar", FAR_PER_NEAR * near)
    if not isinstance(far, (int, float)) or not far > near:
        raise GltfError(f"{where}.zfar", f"must be a number > znear ({near}), got {far!r}")
    return Camera(position, target, up, math.degrees(yfov), float(near), float(far))


def _ground(lights: list[PointLight]) -> Ground:
    """A checker quad 1 unit below the lowest light, GROUND_MARGIN beyond the lights in x and z."""
    points = np.asarray([light.position for light in lights] or [(0.0, 1.0, 0.0)])
    low = points.min(axis=0) - GROUND_MARGIN
    high = points.max(axis=0) + GROUND_MARGIN
    return Ground(origin=(float(low[0]), float(points[:, 1].min() - 1.0), float(low[2])),
                  size=(float(high[0] - low[0]), float(high[2] - low[2])), texture=CHECKER)


def _default_camera(ground: Ground) -> Camera:
    """Above and in front of the ground, looking at its centre."""
    cx, cz = ground.origin[0] + ground.size[0] / 2, ground.origin[2] + ground.size[1] / 2
    extent = max(ground.size)
    return Camera(position=(cx, ground.origin[1] + 0.75 * extent, ground.origin[2] - 0.25 * extent),
                  target=(cx, ground.origin[1], cz), far=4.0 * extent)
