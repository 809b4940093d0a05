"""A scene as one self-contained HTML page: the tutorial's forward shading in WebGL2, live and tweakable.

A data-level converter (a scene in, a document out) like the glTF and code exports: `lighteditor export --to html`
and the editor's File > Export web page both call `html_page`. The page (web/page.html, page.js, page.css) is
plain JavaScript with no framework and no build step; everything it needs is inside it:

- the preset's document (the format `lighteditor validate` reads; a PNG texture as an absolute path, since the
  downloaded copy lands in another folder), which the page edits and its "Download preset" button writes back;
- the ground's texels as a PNG data URI (the checker, white, or the preset's PNG);
- forward's shaders in GLSL ES 3.00, made now from shaders/ (web_shaders.py), so the page cannot drift from the
  desktop program.

Safety: the data goes into a `<script type="application/json">` block as JSON whose `<`, `>`, `&` and every
non-ASCII character (U+2028 and lone surrogates included) are \\u escapes, so no text of the preset can end the
block or be read as markup; the page puts names into textContent only. A Content-Security-Policy allows the page's
own script and style (by hash) and data: images, and nothing else: no fetch, no other script, no form.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
from pathlib import Path
from typing import Any

from lighteditor.interop.web_shaders import web_shaders
from lighteditor.scene.model import CHECKER, Scene
from lighteditor.scene.presets import PresetError, scene_to_document
from lighteditor.scene.textures import ground_image
from lighteditor.util.images import ImageError, encode_png

HTML_SUFFIXES = (".html", ".htm")
ASPECT = (1920, 1200)  # the canvas's shape where the URL pins no size: `lighteditor render`'s default size
CELLS = 1  # the ground's quads across: forward's one (ground_point.glsl makes the shading independent of it)
_WEB = Path(__file__).resolve().parent / "web"


def _asset(name: str) -> str:
    return (_WEB / name).read_text(encoding="utf-8")


def script_json(value: Any) -> str:
    """JSON that is inert inside a <script> element: ASCII only, and no `<`, `>` or `&` (so no `</script`, no
    `<!--`); JSON.parse reads it back to the same value, lone surrogates included."""
    text = json.dumps(value, ensure_ascii=True, allow_nan=False, separators=(",", ":"))
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _hash(text: str) -> str:
    return "'sha256-" + base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode() + "'"


def page_data(scene: Scene, file_name: str = "preset.json", shader_dir: Path | None = None) -> dict[str, Any]:
    """What the page embeds, before it is written into the HTML (the tests read it back from the page)."""
    document = scene_to_document(scene)
    texture = scene.ground.texture
    if texture is not None and texture != CHECKER:
        document["ground"]["texture"] = Path(texture).resolve().as_posix()
    try:
        png = encode_png(ground_image(scene.ground))
    except ImageError as error:
        raise PresetError("ground.texture", str(error)) from None
    try:
        shaders = web_shaders(shader_dir)
    except OSError as error:
        raise PresetError("shaders", f"cannot read the shaders: {error}") from None
    return {"preset": document, "texture": "data:image/png;base64," + base64.b64encode(png).decode("ascii"),
            "shaders": shaders, "aspect": list(ASPECT), "fileName": file_name, "cells": CELLS}


def html_page(scene: Scene, file_name: str = "preset.json", shader_dir: Path | None = None) -> str:
    """The page's text; `file_name` is what Download preset names its file."""
    script, style = _asset("page.js"), _asset("page.css")
    policy = (f"default-src 'none'; script-src {_hash(script)}; style-src {_hash(style)}; img-src data:; "
              "base-uri 'none'; form-action 'none'")
    values = {"CSP": policy, "STYLE": style, "SCRIPT": script,
              "DATA": script_json(page_data(scene, file_name, shader_dir))}
    # One pass over the template: no inserted text is searched for placeholders again.
    return re.sub(r"@([A-Z]+)@", lambda match: values[match.group(1)], _asset("page.html"))
