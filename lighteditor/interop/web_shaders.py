"""The tutorial's shaders in GLSL ES 3.00 for WebGL2, made from the desktop files in shaders/ at export time.

One lighting formula: the web page's shaders are not kept by hand but transformed from lighting.vs and lighting.fs
(with texture_linear.glsl included) each time a page is written, so an edit of shaders/ reaches the page. What
differs between GLSL 3.30 core and GLSL ES 3.00, and is all this transform changes:

- the `#version` line, and ES's precision statements (highp: the desktop shader computes in 32-bit floats, and
  ES's default sampler precision is lowp);
- `#include`, which ES has not: the file's text goes in its place (programs.py does the same for the desktop);
- `#line`: dropped (the page reports the ES text's own line numbers);
- ES converts no int to float implicitly: an integer literal compared with a variable declared `float` becomes a
  float literal (`DiffuseFactor > 0` -> `DiffuseFactor > 0.0`), the only such mix in the files;
- the fragment shader's TexCoord0 and WorldPos0 become globals that web/ground_point.glsl sets first thing in main,
  from the pixel centre's ray (the browser's software rasterizer interpolates them too coarsely: see that file).

Defines go after the first line, as the desktop renderer inserts them (the page adds MAX_POINT_LIGHTS and the
light storage's, forward's COMMON_DEFINES are given here).
"""

from __future__ import annotations

import re
from pathlib import Path

from lighteditor.scene.falloff import ATTENUATION_FLOOR
from lighteditor.util.resources import shaders_dir

VERTEX = "lighting.vs"
FRAGMENT = "lighting.fs"
ES_VERSION = "#version 300 es"
PRECISION = ("precision highp float;", "precision highp int;", "precision highp sampler2D;")
# forward's defines that do not depend on the lights (lighteditor.gpu.uniforms.COMMON_DEFINES: a test checks)
DEFINES = (("ATTENUATION_FLOOR", repr(ATTENUATION_FLOOR)),)

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
_FLOAT_DECLARATION = re.compile(r"\bfloat\s+([A-Za-z_]\w*)")
_INT_LITERAL = r"(?<![\w.])(\d+)(?![\w.])"


class ShaderTransformError(ValueError):
    """A desktop shader the transform cannot carry over (no #version line, an include cycle)."""


def expand_includes(name: str, directory: Path, seen: tuple[str, ...] = ()) -> str:
    """The file's text with each `#include "x"` replaced by x's text (its #version line dropped)."""
    if name in seen:
        raise ShaderTransformError(f"{name} includes itself (through {' -> '.join(seen)})")
    out = []
    for line in (directory / name).read_text().splitlines():
        match = _INCLUDE.match(line)
        if match is None:
            out.append(line)
            continue
        included = expand_includes(match.group(1), directory, (*seen, name))
        if included.startswith("#version"):
            included = included.partition("\n")[2]
        out.append(included)
    return "\n".join(out)


def to_gles(desktop: str) -> str:
    """GLSL 3.30 core text (includes expanded) as GLSL ES 3.00: see the module's list of what changes."""
    version, _, body = desktop.partition("\n")
    if not version.startswith("#version 330"):
        raise ShaderTransformError(f"expected a '#version 330' first line, got {version!r}")
    floats = sorted(set(_FLOAT_DECLARATION.findall(body)), key=len, reverse=True)
    lines = []
    for line in body.splitlines():
        if line.lstrip().startswith("#line"):
            continue
        if floats and not line.lstrip().startswith("#"):
            names = "|".join(map(re.escape, floats))
            line = re.sub(rf"\b({names})(\s*(?:[<>]=?|[!=]=)\s*){_INT_LITERAL}", r"\1\g<2>\3.0", line)
            line = re.sub(rf"{_INT_LITERAL}(\s*(?:[<>]=?|[!=]=)\s*)({names})\b", r"\1.0\2\3", line)
        lines.append(line)
    return "\n".join((ES_VERSION, *PRECISION, *lines)) + "\n"


def with_ground_point(fragment: str, snippet: str) -> str:
    """The fragment shader with TexCoord0 and WorldPos0 found per pixel by `snippet`'s GroundPoint()."""
    for declaration in ("in vec2 TexCoord0;", "in vec3 WorldPos0;"):
        if fragment.count(declaration) != 1:
            raise ShaderTransformError(f"{FRAGMENT} should declare {declaration!r} once")
        fragment = fragment.replace(declaration, declaration.removeprefix("in "))
    main = re.search(r"^void main\(\)\s*\{\n", fragment, re.MULTILINE)
    if main is None:
        raise ShaderTransformError(f"{FRAGMENT} has no 'void main()' at the start of a line")
    return (fragment[: main.start()] + snippet.rstrip() + "\n\n" + fragment[main.start(): main.end()]
            + "    GroundPoint();\n" + fragment[main.end():])


def with_defines(source: str, defines: tuple[tuple[str, str], ...]) -> str:
    """#defines after the #version line (the page does the same for the lights' own in JavaScript)."""
    version, _, rest = source.partition("\n")
    return version + "\n" + "".join(f"#define {key} {value}\n" for key, value in defines) + rest


def web_shaders(directory: Path | None = None) -> dict[str, str]:
    """{"vertex", "fragment"}: forward's program in GLSL ES 3.00, read from `directory` (default: shaders/) now."""
    directory = directory or shaders_dir()
    snippet = (Path(__file__).resolve().parent / "web" / "ground_point.glsl").read_text(encoding="utf-8")
    fragment = with_ground_point(to_gles(expand_includes(FRAGMENT, directory)), snippet)
    return {"vertex": with_defines(to_gles(expand_includes(VERTEX, directory)), ()),
            "fragment": with_defines(fragment, DEFINES)}
