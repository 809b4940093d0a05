"""Scene -> glTF 2.0 (.gltf with embedded buffers, or .glb), with KHR_lights_punctual; no GL, no UI.

What the asset holds:
- the ground: one quad mesh (normal +y, uv 0..1 as lighteditor samples it), its texture embedded as PNG (the
  checker or the preset's own; none when the ground is plain white), linear filtering without mipmaps, clamped;
  a material with metallic 0 and the roughness conversion.roughness_from_power gives;
- the camera: a perspective camera node (yfov, znear, zfar; no aspect ratio, the viewer's own) placed by the
  preset's look-at;
- the sun: a directional light whose node's -Z is the sun's direction; every point light a point light node
  (conversion.point_to_gltf); a muted light is a point light of intensity 0, so no viewer lights it and no tool
  deletes its node as unused (gltf-transform prune removes a node with neither mesh, camera, light nor child);
- intensities: the tutorial's factors through conversion's mapping, divided by `intensity_scale` (the exposure
  an import chose, to give a file its own units back); the scene's extras state it, and an import that has to
  fall back to the glTF lights multiplies by it, so export then import gives back the same preset exactly;
- motion: one animation, "motion", LINEAR translation keys for every moving light, sampled at SAMPLE_RATE
  (the tutorial's 60 frames per second up to SMOOTH_KEYS, at least MIN_SAMPLES per period of the fastest) over
  one period, 2 pi / speed, of the slowest moving light; node translations are the positions at t = 0;
- lighteditor's exact values in `extras.lighteditor` (the scene: format, version, name and intensity_scale, and
  copies of the camera's and material's entries; the camera, ground, sun and light nodes; the material: their
  preset entries, less null members, which tools such as pygltflib drop), which glTF readers keep and ignore
  and gltf_import reads back to an equal scene.

Why hand-written JSON and numpy buffers rather than pygltflib: the asset is small and fixed (one mesh, one
image, one animation), pygltflib would add a dependency and still leave the layout and the checks to us, and
the Khronos validator checks what we write in the tests.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import numpy as np

import lighteditor
from lighteditor.interop.container import FLOAT32_MAX, GltfError, pack_glb, pack_gltf
from lighteditor.interop.conversion import REFERENCE_DISTANCE, point_to_gltf, roughness_from_power, sun_to_gltf
from lighteditor.interop.transforms import quaternion_from_matrix, rotation_looking_along
from lighteditor.scene.model import Camera, Scene, motion_positions, normalized
from lighteditor.scene.presets import PresetError, scene_to_document, validate_scene
from lighteditor.scene.textures import ground_image
from lighteditor.util.atomic import write_atomically

EXTRAS_KEY = "lighteditor"
ORDER_KEY = "lighteditor_index"
"""Beside a light node's entry: its place in the preset's list, which tools that reorder nodes (trimesh) lose."""
SAMPLE_RATE = 60.0
MIN_SAMPLES = 32
# Keys a light: 60 a second over a slow motion's period made a 105 MB file (or asked for 2.8 GB), so that rule
# stops at SMOOTH_KEYS; more only where the fastest light needs MIN_SAMPLES a period, up to MAX_KEYS (12 MB a light).
SMOOTH_KEYS = 10_000
MAX_KEYS = 1_000_000
FLOAT, UNSIGNED_SHORT = 5126, 5123
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
LINEAR_FILTER, CLAMP_TO_EDGE = 9729, 33071


class _Binary:
    """The one buffer: bufferViews and accessors appended to it, each 4-byte aligned."""

    def __init__(self, document: dict[str, Any]) -> None:
        self.data = bytearray()
        self.document = document

    def view(self, data: bytes, target: int | None = None) -> int:
        self.data += b"\0" * (-len(self.data) % 4)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.data += data
        views = self.document.setdefault("bufferViews", [])
        views.append(view)
        return len(views) - 1

    def accessor(self, array: np.ndarray, kind: str, target: int | None = None, bounds: bool = False) -> int:
        component = UNSIGNED_SHORT if array.dtype == np.uint16 else FLOAT
        accessor: dict[str, Any] = {"bufferView": self.view(array.tobytes(), target), "componentType": component,
                                    "count": len(array), "type": kind}
        if bounds:
            flat = array.reshape(len(array), -1)
            accessor["min"] = [float(v) for v in flat.min(axis=0)]
            accessor["max"] = [float(v) for v in flat.max(axis=0)]
        accessors = self.document.setdefault("accessors", [])
        accessors.append(accessor)
        return len(accessors) - 1


def _extras(value: Any) -> dict[str, Any]:
    return {EXTRAS_KEY: without_nulls(value)}


def without_nulls(value: Any) -> Any:
    """The entry less its null members (a plain white ground's texture): gltf_import puts them back."""
    if isinstance(value, dict):
        return {key: without_nulls(item) for key, item in value.items() if item is not None}
    if isinstance(value, list):
        return [without_nulls(item) for item in value]
    return value


def camera_placement(camera: Camera) -> tuple[list[float], list[float]]:
    """The camera node's translation and rotation: at the eye, -Z towards the target, +Y up."""
    forward = tuple(t - p for t, p in zip(camera.target, camera.position, strict=True))
    return list(camera.position), _rotation(forward, camera.up)  # type: ignore[arg-type]


def sun_placement(scene: Scene) -> tuple[list[float], list[float]]:
    """The sun node's translation (above the ground's centre, where a viewer draws its icon; a sun has no
    position) and rotation (-Z along the sun's direction)."""
    ground = scene.ground
    above = [ground.origin[0] + ground.size[0] / 2, ground.origin[1] + max(ground.size) / 2,
             ground.origin[2] + ground.size[1] / 2]
    return above, _rotation(normalized(scene.sun.direction), (0.0, 1.0, 0.0))


def _png(pixels: np.ndarray) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="PNG")
    return out.getvalue()


def gltf_document(scene: Scene, base_dir: Path | None = None, reference: float = REFERENCE_DISTANCE,
                  intensity_scale: float = 1.0) -> tuple[dict[str, Any], bytes]:
    """The glTF JSON (without `buffers`) and its one binary buffer. base_dir: where a texture path is relative to;
    intensity_scale: glTF intensities are the converted ones divided by it."""
    validate_scene(scene, base_dir)
    if not 0.0 < intensity_scale < math.inf:
        raise PresetError("intensity_scale", f"must be a finite number > 0, got {intensity_scale!r}")
    preset = scene_to_document(scene, base_dir)
    document: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": f"lighteditor {lighteditor.__version__}"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"name": scene.name, "nodes": [], "extras": _extras(
            {"format": preset["format"], "version": preset["version"], "name": preset["name"],
             "intensity_scale": intensity_scale,
             # copies for tools that drop the camera node or rewrite the materials (trimesh does both) and
             # keep the scene's extras: import uses them only where the node's or material's entry is gone
             "camera": preset["camera"], "material": preset["material"]})}],
        "nodes": [],
    }
    binary = _Binary(document)
    lights: list[dict[str, Any]] = []
    nodes: list[dict[str, Any]] = document["nodes"]
    nodes.append(_ground(scene, preset, document, binary))
    nodes.append(_camera(scene, preset, document))
    nodes.append(_sun(scene, preset, lights, intensity_scale))
    first_light = len(nodes)
    for i, (light, entry) in enumerate(zip(scene.point_lights, preset["point_lights"], strict=True)):
        node: dict[str, Any] = {"name": light.name, "translation": list(light.position_at(0.0)),
                                "extras": {**_extras(entry), ORDER_KEY: i}}
        converted = point_to_gltf(light, scene.material, reference)
        intensity = converted.intensity / intensity_scale if light.enabled else 0.0
        _fits_float32(f"point_lights[{i}] ({light.name})", intensity)
        definition: dict[str, Any] = {"name": light.name, "type": "point", "color": list(converted.color),
                                      "intensity": intensity}
        if converted.range is not None:
            definition["range"] = converted.range
        lights.append(definition)
        node["extensions"] = {"KHR_lights_punctual": {"light": len(lights) - 1}}
        nodes.append(node)
    document["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
    _motion(scene, first_light, document, binary)
    document["scenes"][0]["nodes"] = list(range(len(nodes)))
    return document, bytes(binary.data)


def _ground(scene: Scene, preset: dict[str, Any], document: dict[str, Any], binary: _Binary) -> dict[str, Any]:
    width, depth = scene.ground.size
    positions = np.array([[0, 0, 0], [0, 0, depth], [width, 0, depth], [width, 0, 0]], dtype=np.float32)
    normals = np.tile(np.array([0, 1, 0], dtype=np.float32), (4, 1))
    uvs = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], dtype=np.float32)  # u along +x, v along +z
    indices = np.array([0, 1, 2, 0, 2, 3], dtype=np.uint16)  # counter-clockwise seen from +y
    attributes = {"POSITION": binary.accessor(positions, "VEC3", ARRAY_BUFFER, bounds=True),
                  "NORMAL": binary.accessor(normals, "VEC3", ARRAY_BUFFER),
                  "TEXCOORD_0": binary.accessor(uvs, "VEC2", ARRAY_BUFFER)}
    primitive = {"attributes": attributes, "indices": binary.accessor(indices, "SCALAR", ELEMENT_ARRAY_BUFFER),
                 "material": 0}
    pbr: dict[str, Any] = {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                           "roughnessFactor": roughness_from_power(scene.material.specular_power)}
    if scene.ground.texture is not None:
        image = binary.view(_png(ground_image(scene.ground)))
        document["images"] = [{"name": "ground", "bufferView": image, "mimeType": "image/png"}]
        document["samplers"] = [{"magFilter": LINEAR_FILTER, "minFilter": LINEAR_FILTER,
                                 "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE}]
        document["textures"] = [{"sampler": 0, "source": 0}]
        pbr["baseColorTexture"] = {"index": 0}
    document["materials"] = [{"name": "ground", "pbrMetallicRoughness": pbr,
                              "extras": _extras(preset["material"])}]
    document["meshes"] = [{"name": "ground", "primitives": [primitive]}]
    return {"name": "ground", "mesh": 0, "translation": list(scene.ground.origin),
            "extras": _extras(preset["ground"])}


def _rotation(forward: tuple[float, float, float], up: tuple[float, float, float]) -> list[float]:
    return [float(v) for v in quaternion_from_matrix(rotation_looking_along(np.asarray(forward), np.asarray(up)))]


def _camera(scene: Scene, preset: dict[str, Any], document: dict[str, Any]) -> dict[str, Any]:
    cam = scene.camera
    document["cameras"] = [{"name": "camera", "type": "perspective", "perspective": {
        "yfov": math.radians(cam.fov_y), "znear": cam.near, "zfar": cam.far}}]
    translation, rotation = camera_placement(cam)
    return {"name": "camera", "camera": 0, "translation": translation, "rotation": rotation,
            "extras": _extras(preset["camera"])}


def _fits_float32(where: str, intensity: float) -> None:
    """A glTF reader (ours too) holds float32: a larger intensity would not read back."""
    if not intensity <= FLOAT32_MAX:
        raise PresetError(where, f"its glTF intensity {intensity:.4g} is past the largest float32 "
                                 f"({FLOAT32_MAX:.4g}); lower its intensities")


def _sun(scene: Scene, preset: dict[str, Any], lights: list[dict[str, Any]], intensity_scale: float) -> dict[str, Any]:
    converted = sun_to_gltf(scene.sun)
    intensity = converted.intensity / intensity_scale
    _fits_float32("sun", intensity)
    lights.append({"name": "sun", "type": "directional", "color": list(converted.color), "intensity": intensity})
    translation, rotation = sun_placement(scene)
    return {"name": "sun", "translation": translation, "rotation": rotation,
            "extensions": {"KHR_lights_punctual": {"light": len(lights) - 1}}, "extras": _extras(preset["sun"])}


def _motion(scene: Scene, first_node: int, document: dict[str, Any], binary: _Binary) -> None:
    moving = [i for i, light in enumerate(scene.point_lights)
              if light.motion is not None and light.motion.speed != 0.0 and light.motion.amplitude != 0.0]
    if not moving:
        return
    speeds = [abs(scene.point_lights[i].motion.speed) for i in moving]  # type: ignore[union-attr]
    span = 2.0 * math.pi / min(speeds)
    slowest = moving[speeds.index(min(speeds))]
    least = math.ceil(MIN_SAMPLES * max(speeds) / min(speeds)) + 1  # MIN_SAMPLES a period of the fastest
    where = f"point_lights[{slowest}] ({scene.point_lights[slowest].name})"
    if not span <= FLOAT32_MAX:
        raise PresetError(where, f"one period of its motion ({span:.3g} s, at speed {min(speeds):.3g}) is past "
                                 "glTF's float32 key times; a light that slow stands still: give it speed 0")
    if least > MAX_KEYS:
        raise PresetError(where, f"one period of its motion ({span:.3g} s, at speed {min(speeds):.3g}) cannot be "
                                 f"sampled in at most {MAX_KEYS:,} glTF keys with {MIN_SAMPLES} a period of the "
                                 f"fastest light (speed {max(speeds):.3g}); bring the speeds closer together")
    # 60 a second up to SMOOTH_KEYS; never under MIN_SAMPLES a period of the fastest
    count = max(min(math.ceil(span * SAMPLE_RATE) + 1, SMOOTH_KEYS), least)
    times = np.linspace(0.0, span, count)
    motions = [scene.point_lights[i].motion for i in moving]
    position = np.asarray([scene.point_lights[i].position for i in moving], dtype=np.float64)
    axis, amplitude, speed, phase = (np.asarray([getattr(m, key) for m in motions], dtype=np.float64)
                                     for key in ("axis", "amplitude", "speed", "phase"))
    # lights x times x 3, from the one motion formula
    tracks = np.stack([motion_positions(position, axis, amplitude, speed, phase, float(t)) for t in times], axis=1)
    input_accessor = binary.accessor(times.astype(np.float32), "SCALAR", bounds=True)
    samplers, channels = [], []
    for k, i in enumerate(moving):
        samplers.append({"input": input_accessor, "interpolation": "LINEAR",
                         "output": binary.accessor(tracks[k].astype(np.float32), "VEC3")})
        channels.append({"sampler": k, "target": {"node": first_node + i, "path": "translation"}})
    document["animations"] = [{"name": "motion", "samplers": samplers, "channels": channels}]


def export_gltf(scene: Scene, path: str | Path, reference: float = REFERENCE_DISTANCE,
                intensity_scale: float = 1.0) -> None:
    """Write OUT.gltf or OUT.glb atomically (the previous file survives any failure)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gltf", ".glb"):
        raise GltfError(str(path), "the output must end in .gltf or .glb")
    document, binary = gltf_document(scene, path.parent, reference, intensity_scale)
    data = pack_glb(document, binary) if suffix == ".glb" else pack_gltf(document, binary)
    try:
        write_atomically(path, data)
    except OSError as error:
        raise GltfError(str(path), f"cannot write: {error.strerror or error}") from None
