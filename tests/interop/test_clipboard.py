"""A light as clipboard text and back; one light's C++ (the editor's Copy light, Paste light, Copy as C++)."""

from __future__ import annotations

import json

import pytest
from scene_edits import with_light

from lighteditor.interop.clipboard import light_from_text, light_to_text
from lighteditor.interop.code_export import cpp_code, cpp_light
from lighteditor.scene.presets import PresetError, load_preset
from lighteditor.util.resources import presets_dir


@pytest.mark.parametrize("name", ["tutorial20", "torches", "studio"])
def test_every_light_comes_back_exactly(name):
    for light in load_preset(presets_dir() / f"{name}.json").point_lights:
        text = light_to_text(light)
        assert json.loads(text)["name"] == light.name  # a preset's point_lights entry
        assert light_from_text(text) == light


@pytest.mark.parametrize(("text", "words"), [
    ("hello", "not JSON"),
    ("[1, 2]", "not a JSON object"),
    ('{"color": [1, 1, 1]}', "missing required key"),
    ("{}", "missing required key"),
])
def test_text_that_is_not_a_light_is_refused_in_one_line(text, words):
    with pytest.raises(PresetError) as caught:
        light_from_text(text)
    assert str(caught.value).startswith("light") and words in str(caught.value)


def test_a_hand_edited_light_is_checked_like_a_preset():
    light = load_preset(presets_dir() / "tutorial20.json").point_lights[0]
    entry = json.loads(light_to_text(light))
    entry["attenuation"]["constant"] = 0
    with pytest.raises(PresetError, match=r"^light\.attenuation\.constant: must be > 0, got 0: "):
        light_from_text(json.dumps(entry))
    entry["attenuation"]["constant"] = 2
    entry["colour"] = [1, 1, 1]
    with pytest.raises(PresetError, match="unknown key 'colour'"):
        light_from_text(json.dumps(entry))


def test_one_lights_cpp_is_its_part_of_the_whole():
    scene = with_light(load_preset(presets_dir() / "studio.json"), 0, enabled=False)
    whole = cpp_code(scene)
    one = cpp_light(scene, 2)
    assert one.startswith(f"// {scene.point_lights[2].name}\npl[1].Color")  # the second lit light
    for line in one.splitlines():
        assert f"    {line}" in whole
    assert cpp_light(scene, 0).startswith("// muted in lighteditor")
