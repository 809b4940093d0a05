"""glTF 2.0 (.gltf or .glb) with KHR_lights_punctual -> Scene; no GL, no UI.

- lighteditor's own files: the preset entries in `extras.lighteditor` give back an equal scene, exactly. A
  light node moved since (its translation at t = 0 no longer where the extras put it) keeps the node's place.
  `ground_like` still replaces their ground and material (asked for, it wins over the extras).
- any other file: the scene's nodes are walked from its roots with their transforms (matrix or TRS, nested
  parents, scale) applied. Point lights become point lights (conversion.point_from_gltf), spot lights too with
  a warning (the cone is dropped); the first directional light is the sun (conversion.sun_from_gltf; a later
  one is dropped with a warning naming it; no directional light: the sun is off); the first camera node the
  camera (position, -Z as the view, +Y as up; no zfar: far = 1000 * znear); the ground and the material from
  `ground_like` or, without it, a checker quad 1 unit below the lowest light, 5 units beyond the lights each
  way. Meshes, materials and animations are not read.
Every problem raises GltfError (a PresetError): `FILE: where: problem`, one line.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lighteditor.interop.container import FLOAT32_MAX, GltfError, GltfFile, read_gltf
from lighteditor.interop.conversion import GltfLight, point_from_gltf, sun_from_gltf
from lighteditor.interop.gltf_export import EXTRAS_KEY
from lighteditor.interop.transforms import trs_matrix
from lighteditor.presets import FORMAT, PresetError, parse_preset, validate_scene
from lighteditor.scene import CHECKER, Camera, DirectionalLight, Ground, Material, PointLight, Scene

FAR_PER_NEAR = 1000.0
GROUND_MARGIN = 5.0
MOVED_TOLERANCE = 1e-6


@dataclass(slots=True)
class ImportResult:
    scene: Scene
    warnings: list[str] = field(default_factory=list)
    texture_png: bytes | None = None
    """The embedded ground image when lighteditor's extras name a texture file that is not there (then
    scene.ground.texture is None until the caller saves these bytes and points the ground at them)."""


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


def import_gltf(path: str | Path, ground_like: Scene | None = None,
                fallback_ground: Scene | None = None) -> ImportResult:
    """`ground_like` gives the ground and material to every file; `fallback_ground` only to files without our
    extras (the editor keeps the open scene's ground for a foreign file, and our own file's ground otherwise)."""
    path = Path(path)
    gltf = read_gltf(path)
    nodes = _walk_scene(gltf.document, path.name)
    if _own_extras(gltf.document) is not None:
        result = _import_own(gltf, nodes, path)
        if ground_like is not None:  # asked for on the command line: it wins over the file's own ground
            result.scene.ground, result.scene.material = ground_like.ground, ground_like.material
            result.texture_png = None
        return result
    return _import_foreign(gltf.document, nodes, path, ground_like or fallback_ground)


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

    def visit(index: Any, parent: np.ndarray, where: str) -> None:
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(nodes):
            raise GltfError(f"{name}: {where}", f"{index!r} is not a node index (0..{len(nodes) - 1})")
        if index in seen:
            raise GltfError(f"{name}: nodes[{index}]", "appears twice in the node tree (a cycle or a shared child)")
        seen.add(index)
        node = nodes[index]
        if not isinstance(node, dict):
            raise GltfError(f"{name}: nodes[{index}]", "must be an object")
        world = parent @ _local_matrix(node, f"{name}: nodes[{index}]")
        out.append(_Node(index, world, node))
        for k, child in enumerate(_numbers_list(node.get("children", []), f"{name}: nodes[{index}].children")):
            visit(child, world, f"nodes[{index}].children[{k}]")

    for k, root in enumerate(roots):
        visit(root, np.identity(4), f"scenes[{scene_index}].nodes[{k}]")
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
    scenes = document.get("scenes")
    if not isinstance(scenes, list) or not scenes or not isinstance(scenes[0], dict):
        return None
    extras = scenes[0].get("extras")
    own = extras.get(EXTRAS_KEY) if isinstance(extras, dict) else None
    return own if isinstance(own, dict) and own.get("format") == FORMAT else None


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


def _import_own(gltf: GltfFile, nodes: list[_Node], path: Path) -> ImportResult:
    document, name = gltf.document, path.name
    # Each node's entry says what it is by its keys (names are the user's: a light may be called "sun").
    pieces: dict[str, Any] = {"camera": None, "ground": None, "sun": None}
    lights = []
    for node in nodes:
        _node_gltf_light(document, node, name)  # the glTF's own light data must hold up, whatever the extras say
        entry = _entry(node.data)
        kind = _own_kind(entry)
        if kind == "light":
            lights.append((entry, node))
        elif kind is not None and pieces[kind] is None:
            pieces[kind] = entry
    materials = _list(document, "materials", name)
    material = _entry(materials[0]) if materials and isinstance(materials[0], dict) else None
    missing = [key for key, value in {**pieces, "material": material}.items() if value is None]
    if missing:
        raise GltfError(name, f"lighteditor's extras are incomplete: no {missing[0]} entry")
    warnings: list[str] = []
    preset = {**_own_extras(document), **pieces, "material": material,  # type: ignore[dict-item]
              "point_lights": [entry for entry, _ in lights]}
    result = ImportResult(Scene(), warnings)
    texture = pieces["ground"].get("texture")  # type: ignore[union-attr]
    if isinstance(texture, str) and texture != CHECKER and not (path.parent / texture).is_file():
        warnings.append(f"{name}: the ground's texture {texture!r} is not there; its embedded copy is used")
        result.texture_png = _embedded_image(gltf, name)
        preset["ground"] = {**pieces["ground"], "texture": None}  # type: ignore[dict-item]
    try:
        scene = parse_preset(json.dumps(preset), base_dir=path.parent, default_name=path.stem)
    except PresetError as error:
        raise GltfError(f"{name}: extras.{EXTRAS_KEY}", str(error)) from None
    for light, (_, node) in zip(scene.point_lights, lights, strict=True):
        moved = _position(node)
        if max(abs(a - b) for a, b in zip(moved, light.position_at(0.0), strict=True)) > MOVED_TOLERANCE:
            shift = [m - p for m, p in zip(moved, light.position_at(0.0), strict=True)]
            light.position = tuple(p + s for p, s in zip(light.position, shift, strict=True))  # type: ignore[assignment]
            warnings.append(f"{name}: light {light.name!r} was moved since lighteditor wrote it; "
                            "its position is the node's")
    result.scene = scene
    return result


def _embedded_image(gltf: GltfFile, name: str) -> bytes | None:
    images = _list(gltf.document, "images", name)
    views = _list(gltf.document, "bufferViews", name)
    try:
        view = views[images[0]["bufferView"]]
        data = gltf.buffers[view.get("buffer", 0)]
        start = view.get("byteOffset", 0)
        return None if data is None else data[start:start + view["byteLength"]]
    except (IndexError, KeyError, TypeError):
        return None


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


def _import_foreign(document: dict[str, Any], nodes: list[_Node], path: Path,
                    ground_like: Scene | None) -> ImportResult:
    name = path.name
    extensions = document.get("extensions")
    if not isinstance(extensions, dict) or "KHR_lights_punctual" not in extensions:
        raise GltfError(name, "no lights: the file does not use the KHR_lights_punctual extension")
    warnings: list[str] = []
    sun: DirectionalLight | None = None
    lights: list[PointLight] = []
    camera: Camera | None = None
    for node in nodes:
        found = _node_light(document, node, name)
        checked = _node_gltf_light(document, node, name)
        if found is not None and checked is not None:
            definition = found[0]
            kind, converted, where = checked
            label = definition.get("name") or node.data.get("name") or f"light {len(lights)}"
            if kind == "directional":
                if sun is None:
                    sun = sun_from_gltf(converted, _axis(node, (0.0, 0.0, -1.0), where))
                else:
                    warnings.append(f"{name}: directional light {label!r} dropped: lighteditor has one sun")
            elif kind in ("point", "spot"):
                if kind == "spot":
                    warnings.append(f"{name}: spot light {label!r} imported as a point light (its cone is dropped)")
                lights.append(point_from_gltf(converted, str(label), _position(node)))
                if not lights[-1].diffuse_intensity <= FLOAT32_MAX:
                    raise GltfError(f"{where}.intensity", f"{converted.intensity:g} is too large for lighteditor "
                                    f"(its diffuse intensity would pass {FLOAT32_MAX:g})")
        if camera is None and "camera" in node.data:
            camera = _camera(document, node, name, warnings)
    if not lights and sun is None:
        raise GltfError(name, "no lights: no node of the scene uses a KHR_lights_punctual light")
    if sun is None:
        warnings.append(f"{name}: no directional light: the sun is off")
        sun = DirectionalLight(color=(1.0, 1.0, 1.0), ambient_intensity=0.0, diffuse_intensity=0.0,
                               direction=(0.0, -1.0, 0.0))
    if document.get("animations"):
        warnings.append(f"{name}: animations are not imported (lights stand at their rest positions)")
    ground, material = (ground_like.ground, ground_like.material) if ground_like else (_ground(lights), Material())
    if camera is None:
        camera = ground_like.camera if ground_like else _default_camera(ground)
    scene_name = _scene_name(document) or path.stem
    scene = Scene(name=scene_name, camera=camera, ground=ground, material=material, sun=sun, point_lights=lights)
    try:
        validate_scene(scene)
    except PresetError as error:  # e.g. lights so far out that the ground made around them has no size in floats
        hint = "" if ground_like else "; give the ground and camera with --ground-like PRESET"
        raise GltfError(name, f"the scene made from it is not a valid preset ({error}){hint}") from None
    return ImportResult(scene, warnings)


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
