"""One point light as text and back, for the clipboard (no GL, no UI).

The text is the light's entry of a preset file, as JSON: it pastes into another editor window, into a text
editor, or into a preset's `point_lights` list. Reading it back runs the preset checks, so a light edited by hand
is refused with the field at fault.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from lighteditor.scene.model import PointLight, Scene
from lighteditor.scene.presets import PresetError, parse_json_text, parse_preset, scene_to_document


def light_to_text(light: PointLight) -> str:
    entry = scene_to_document(replace(Scene(), point_lights=[light]))["point_lights"][0]
    return json.dumps(entry, indent=2) + "\n"


def light_from_text(text: str, base_dir: Path | None = None) -> PointLight:
    """The light a clipboard text holds; PresetError `light...: problem` when it is not one."""
    try:
        entry = parse_json_text(text, "light")  # a preset file's limits: size, nesting, duplicate keys
    except PresetError as error:
        if error.problem.startswith("not valid JSON") and "nested" not in error.problem:
            raise PresetError("light", "the clipboard does not hold a light (not JSON)") from None
        raise
    if not isinstance(entry, dict):
        raise PresetError("light", "the clipboard does not hold a light (not a JSON object)")
    document = scene_to_document(Scene(), base_dir)
    document["point_lights"] = [entry]
    try:
        scene = parse_preset(json.dumps(document), base_dir)
    except PresetError as error:
        field = error.field.replace("point_lights[0]", "light", 1)
        raise PresetError(field if field.startswith("light") else "light", error.problem) from None
    return scene.point_lights[0]
