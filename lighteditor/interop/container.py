"""glTF's two containers, as bytes (no GL): .gltf (JSON, buffers as base64 data URIs) and .glb (binary chunks).

Also the one error every converter raises: GltfError, a PresetError, so the command line and the editor report
it in one line like any bad preset.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import unquote

from lighteditor.scene.presets import PresetError, json_problem

GLB_MAGIC = b"glTF"
GLB_VERSION = 2
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942
OCTET_STREAM_URI = "data:application/octet-stream;base64,"
FLOAT32_MAX = 3.4028234663852886e38  # glTF's numbers are float32, and so are a preset's (and the GPU's)


class GltfError(PresetError):
    """A glTF file that cannot be read or written; str() is `FILE: where: problem` (one line)."""


@dataclass(slots=True)
class GltfFile:
    """A parsed glTF asset: its JSON document and the bytes of each buffer it holds (None if external)."""

    document: dict[str, Any]
    buffers: list[bytes | None]


def _pad(data: bytes, filler: bytes) -> bytes:
    return data + filler * (-len(data) % 4)


def pack_gltf(document: dict[str, Any], binary: bytes) -> bytes:
    """A .gltf: the one buffer embedded as a base64 data URI."""
    document = {**document, "buffers": [{"byteLength": len(binary),
                                         "uri": OCTET_STREAM_URI + base64.b64encode(binary).decode("ascii")}]}
    return (json.dumps(document, indent=1, ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")


def pack_glb(document: dict[str, Any], binary: bytes) -> bytes:
    """A .glb: 12-byte header, the JSON chunk padded with spaces, the BIN chunk padded with zeros."""
    document = {**document, "buffers": [{"byteLength": len(binary)}]}
    json_chunk = _pad(json.dumps(document, separators=(",", ":"), ensure_ascii=False,
                                 allow_nan=False).encode("utf-8"), b" ")
    bin_chunk = _pad(binary, b"\0")
    length = 12 + 8 + len(json_chunk) + 8 + len(bin_chunk)
    return b"".join([GLB_MAGIC, struct.pack("<II", GLB_VERSION, length),
                     struct.pack("<II", len(json_chunk), CHUNK_JSON), json_chunk,
                     struct.pack("<II", len(bin_chunk), CHUNK_BIN), bin_chunk])


def read_gltf(path: Path) -> GltfFile:
    """Parse a .gltf or .glb file; GltfError names the file and the first problem. Buffers in files beside it
    (gltf-transform copy x.glb y.gltf writes y.bin) are read where they are there."""
    try:
        data = path.read_bytes()
    except OSError as error:
        raise GltfError(path.name, f"cannot read: {error.strerror or error}") from None
    return parse_gltf(data, path.name, path.parent)


def data_uri_bytes(uri: str) -> bytes | None:
    """The bytes of a base64 data URI; None for any other URI or bad base64."""
    if not (uri.startswith("data:") and ";base64," in uri):
        return None
    try:
        return base64.b64decode(uri.split(";base64,", 1)[1], validate=True)
    except ValueError:
        return None


def parse_gltf(data: bytes, name: str, base_dir: Path | None = None) -> GltfFile:
    if data[:4] == GLB_MAGIC:
        document, binary = _unpack_glb(data, name)
    elif name.lower().endswith(".glb"):
        raise GltfError(name, f"not a GLB file: it starts with {data[:4]!r}, not the magic b'glTF'")
    else:
        document, binary = _parse_json(data, name), None
    _check_gltf(document, name)
    return GltfFile(document, _buffers(document, binary, name, base_dir))


def _unpack_glb(data: bytes, name: str) -> tuple[dict[str, Any], bytes | None]:
    if len(data) < 20:
        raise GltfError(name, f"truncated GLB: {len(data)} bytes, less than a header and one chunk")
    version, length = struct.unpack_from("<II", data, 4)
    if version != GLB_VERSION:
        raise GltfError(name, f"GLB version {version}; only version 2 (glTF 2.0) is read")
    if length > len(data):
        raise GltfError(name, f"truncated GLB: the header says {length} bytes, the file has {len(data)}")
    chunks = list(_chunks(data[:length], name))
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise GltfError(name, "GLB: the first chunk is not the JSON chunk")
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == CHUNK_BIN else None
    return _parse_json(chunks[0][1], name), binary


def _chunks(data: bytes, name: str) -> Iterator[tuple[int, bytes]]:
    offset = 12
    while offset < len(data):
        if offset + 8 > len(data):
            raise GltfError(name, f"truncated GLB: a chunk header at byte {offset} is cut off")
        size, kind = struct.unpack_from("<II", data, offset)
        if offset + 8 + size > len(data):
            raise GltfError(name, f"truncated GLB: the chunk at byte {offset} needs {size} bytes, "
                                  f"{len(data) - offset - 8} are left")
        yield kind, data[offset + 8:offset + 8 + size]
        offset += 8 + size


def _parse_json(data: bytes, name: str) -> Any:
    try:
        # NaN and Infinity are not JSON; they parse to floats here and are refused by field below.
        return json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise GltfError(name, "not a glTF file: neither GLB (magic b'glTF') nor UTF-8 JSON") from None
    except json.JSONDecodeError as error:
        raise GltfError(name, json_problem(error)) from None
    except RecursionError:
        raise GltfError(name, "not valid JSON: nested too deeply") from None


def _walk(value: Any, path: str) -> Iterator[tuple[str, Any]]:
    yield path, value
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _walk(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _walk(item, f"{path}[{i}]")


def _check_gltf(document: Any, name: str) -> None:
    if not isinstance(document, dict) or not isinstance(document.get("asset"), dict):
        raise GltfError(name, "not glTF: JSON without an 'asset' object")
    version = document["asset"].get("version")
    if not isinstance(version, str) or not version.startswith("2."):
        raise GltfError(name, f"asset.version is {version!r}: only glTF 2.0 is read")
    for field, value in _walk(document, ""):
        if isinstance(value, float) and not math.isfinite(value):
            word = "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
            raise GltfError(f"{name}: {field}", f"{word} is not a number (JSON has no {word})")


def _buffers(document: dict[str, Any], binary: bytes | None, name: str,
             base_dir: Path | None) -> list[bytes | None]:
    buffers = document.get("buffers", [])
    if not isinstance(buffers, list):
        raise GltfError(f"{name}: buffers", "must be a list")
    out: list[bytes | None] = []
    for i, buffer in enumerate(buffers):
        uri = buffer.get("uri") if isinstance(buffer, dict) else None
        if uri is None:
            out.append(binary if i == 0 else None)
        elif isinstance(uri, str) and uri.startswith("data:") and ";base64," in uri:
            try:
                out.append(base64.b64decode(uri.split(";base64,", 1)[1], validate=True))
            except ValueError:
                raise GltfError(f"{name}: buffers[{i}].uri", "is not valid base64") from None
        elif isinstance(uri, str) and base_dir is not None and not uri.startswith("data:"):
            out.append(_beside(base_dir, uri))
        else:
            out.append(None)  # lights, cameras and nodes do not need it
    return out


def _beside(base_dir: Path, uri: str) -> bytes | None:
    """An external buffer's bytes (a relative URI, percent-encoded); None where it is not there."""
    try:
        return (base_dir / unquote(uri)).read_bytes()
    except (OSError, ValueError):
        return None
