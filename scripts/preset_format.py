"""Write docs/preset-format.md from the preset format's JSON Schema (presets/lighteditor-preset.schema.json).

    python scripts/preset_format.py            # rewrite the page
    python scripts/preset_format.py --check    # exit 1 if the page is not what the schema gives (CI, tests)

The table of keys comes from the schema (its descriptions, types, bounds and required lists), so the page cannot
drift from what the loader enforces; the prose around it (the checks a schema cannot express, how files are read
and written) and the shipped presets' one-line descriptions are below. Only the standard library: the script runs
before anything is installed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCHEMA = ROOT / "presets" / "lighteditor-preset.schema.json"
PAGE = ROOT / "docs" / "preset-format.md"

# What each shipped preset shows. A preset added to presets/ without a line here fails the generator (and so the
# test), so the list stays whole.
SHIPPED = {
    "tutorial20": "the tutorial itself: camera (5, 1, -3) looking along +z, the two lights chasing each other along "
                  "z at 0.342 rad/s (the tutorial's 0.0057 per frame at 60 frames/s). The tutorial's camera is "
                  "left-handed; the preset mirrors x (x -> 10 - x), which gives the tutorial's own picture",
    "tutorial20-elevated": "the same chase from 15 units up",
    "torches": "eight warm torches along two walls, strong falloff (the Ogre table's ranges 7 to 13), one flickering",
    "studio": "key, fill and rim lights over a white floor, specular intensity 0.8 and power 32",
    "grid64": "64 short-reach coloured lights on a grid, bobbing",
}

INTRO = """\
A preset is a JSON object. The format is published as a JSON Schema,
[`presets/lighteditor-preset.schema.json`](../presets/lighteditor-preset.schema.json); lighteditor validates with
it (jsonschema-rs says whether a document is valid, fast; jsonschema's best match names the problem of one that is
not) and then makes the checks a schema cannot express. Every number must be finite and fit a float32 (`NaN`,
`Infinity` and `1e400` are refused); unknown keys are refused, so a typo never passes silently. The first problem
is reported as `field: problem`, for example `point_lights[1].attenuation.constant: must be > 0, got 0: the
attenuation constant + linear*d + exp*d^2 would reach 0 at the light (a division by zero)`.
"""

BEYOND_THE_SCHEMA = """\
## Checks beyond the schema

- `camera.target` must differ from `camera.position`; `camera.up` is not zero and not parallel to
  `target - position`; `0 < near < far`.
- `sun.direction` and `motion.axis` are not zero (both are normalised on use).
- `attenuation.constant` is > 0, since with 0 the divisor `constant + linear*d + exp*d^2` reaches 0 at the light.
- A preset's `version` newer than the program knows is refused with a message that says so.

**Ground textures** may be PNGs of any colour type and bit depth (grey, palette, RGB, with alpha, 1 to 16 bits):
they become 8-bit RGB (16-bit samples scaled, alpha ignored: the shader multiplies the light by the texture's rgb).
`"checker"` is the built-in 12 x 12 checkerboard in the tutorial's brown (153,102,51) and cream (255,255,204), and
`null` is plain white; every texture is sampled with linear filtering, no mipmaps, clamped at the edges. A texture
is at most **8192 pixels a side**: every OpenGL 3.3 driver takes that (llvmpipe and most GPUs take 16384), 8192 x
8192 RGB is already 192 MiB, and a ground drawn without mipmaps at 1920x1200 shows no more detail from a larger
one. The size is read from the PNG header before any pixel is decoded, so a small file that would decode to
gigabytes (a decompression bomb: 40000 x 40000 of 1 bit is 190 KB) is refused in one line at once; Pillow's own
limit is set to the same. `lighteditor validate` and loading a preset decode the texture, so a damaged or truncated
PNG is reported as `ground.texture: cannot decode ...` before any render.

## Reading and writing files

A preset file is read as UTF-8 (a leading byte-order mark is allowed), at most 256 MiB and nested at most 32
levels deep; anything else (a folder, a device such as `/dev/zero`, Latin-1 text, a 5000-digit number) is one line
naming the file. A key the format does not know is named with the closest one it does:
`point_lights[0]: unknown key 'difuse_intensity' (did you mean 'diffuse_intensity'?)`.

Files are written in a stable, diff-friendly form: the key order of the table above, 2-space indent, number lists
on one line, a final newline; load, save, load gives an identical scene. Saving is atomic (a temporary file in the
same folder, flush, fsync, rename, fsync of the folder), so a crash or a full disk never leaves a half-written
preset and never harms the previous file.
"""


def _resolve(node: dict, defs: dict) -> dict:
    """The node with its $ref chain merged in (the node's own keys win, as they narrow the definition)."""
    merged: dict = {}
    chain = [node]
    while "$ref" in chain[-1]:
        chain.append(defs[chain[-1]["$ref"].rsplit("/", 1)[1]])
    for part in reversed(chain):
        merged.update({k: v for k, v in part.items() if k != "$ref"})
    return merged


def _bounds(node: dict) -> str:
    parts = []
    if "minimum" in node and node["minimum"] > -1e38 and node.get("exclusiveMinimum", node["minimum"] - 1) < node[
            "minimum"]:
        parts.append(f">= {node['minimum']:g}")
    if "exclusiveMinimum" in node:
        parts.append(f"> {node['exclusiveMinimum']:g}")
    if "maximum" in node and node["maximum"] < 1e38:
        parts.append(f"<= {node['maximum']:g}")
    if "exclusiveMaximum" in node:
        parts.append(f"< {node['exclusiveMaximum']:g}")
    return ", ".join(parts)


VECTOR_NAMES = {2: "[w, d]", 3: "[x, y, z]", "color": "[r, g, b]"}


def type_text(node: dict, defs: dict) -> str:
    """A key's type as the page writes it: a constant, a vector with its items' bounds, a number with its bounds."""
    colour = node.get("$ref", "").endswith("/color")
    node = _resolve(node, defs)
    if "const" in node:
        return f"`{json.dumps(node['const'])}`"
    kinds = node.get("type")
    kinds = kinds if isinstance(kinds, list) else [kinds]
    if "array" in kinds and "minItems" in node and node.get("minItems") == node.get("maxItems"):
        items = _resolve(node.get("items", {}), defs)
        bound = _bounds(items)
        count = "color" if colour else node["minItems"]
        return f"`{VECTOR_NAMES.get(count, f'{count} numbers')}`" + (f", each {bound}" if bound else "")
    names = {"number": "number", "string": "string", "boolean": "bool", "null": "`null`", "object": "object",
             "array": "list"}
    text = " or ".join(names.get(kind, str(kind)) for kind in kinds if kind)
    bound = _bounds(node)
    return f"{text} {bound}" if bound else text


def _description(node: dict, defs: dict) -> str:
    """The key's own description, else its definition's; never the plain number's, which the page states once."""
    if "description" in node:
        return node["description"]
    described = _resolve(node, defs).get("description", "")
    return "" if described == defs.get("number", {}).get("description") else described


def rows(node: dict, defs: dict, path: str = "", in_list: bool = False) -> list[tuple[str, str, str, str]]:
    """(key, type, required or optional, meaning) for every key under node, parents before their children."""
    node = _resolve(node, defs)
    out = []
    required = set(node.get("required", ()))
    for name, child in node.get("properties", {}).items():
        key = f"{path}.{name}" if path or in_list else name
        child_resolved = _resolve(child, defs)
        need = "required" if name in required else "optional"
        out.append((f"`{key}`", type_text(child, defs), need, _description(child, defs)))
        kinds = child_resolved.get("type")
        kinds = kinds if isinstance(kinds, list) else [kinds]
        if "object" in kinds:
            out += rows(child_resolved, defs, key)
        elif "array" in kinds and _resolve(child_resolved.get("items", {}), defs).get("type") == "object":
            out += rows(child_resolved["items"], defs, "", in_list=True)  # a list's items: `.name` and so on
    return out


def _shipped_table() -> list[str]:
    names = sorted(p.stem for p in (ROOT / "presets").glob("*.json") if not p.name.endswith(".schema.json"))
    missing = [name for name in names if name not in SHIPPED]
    if missing:
        raise SystemExit(f"scripts/preset_format.py: say in SHIPPED what {', '.join(missing)} shows")
    return ["| preset | shows |", "|---|---|", *(f"| `{name}.json` | {SHIPPED[name]} |" for name in names)]


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def page(schema: dict) -> str:
    defs = schema.get("$defs", {})
    version = schema["properties"]["version"]["const"]
    lines = [
        f"# The preset format (version {version})",
        "",
        "<!-- generated by `python scripts/preset_format.py` from presets/lighteditor-preset.schema.json: edit the "
        "schema's descriptions or the script, then rerun it -->",
        "",
        INTRO,
        "## Keys",
        "",
        f"{schema.get('description', '')}",
        "",
        "| key | type | | meaning |",
        "|---|---|---|---|",
    ]
    lines += [f"| {key} | {kind} | {need} | {_cell(meaning)} |" for key, kind, need, meaning in rows(schema, defs)]
    number = defs.get("number", {}).get("description")
    if number:
        lines += ["", f"Every number: {number[0].lower()}{number[1:]}"]
    lines += ["", BEYOND_THE_SCHEMA, "## The shipped presets", "", *_shipped_table(), ""]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    text = page(json.loads(SCHEMA.read_text(encoding="utf-8")))
    if argv[1:] == ["--check"]:
        if not PAGE.exists() or PAGE.read_text(encoding="utf-8") != text:
            print(f"{PAGE.relative_to(ROOT)} is out of date: run python scripts/preset_format.py", file=sys.stderr)
            return 1
        return 0
    if argv[1:]:
        print(__doc__, file=sys.stderr)
        return 2
    PAGE.write_text(text, encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
