"""The autosave's JSON text made in pieces (lighteditor.util.json_text) is json.dumps's text, byte for byte."""

from __future__ import annotations

import json
import math

import pytest

from lighteditor.scene.generate import light_field
from lighteditor.scene.presets import parse_preset, scene_to_document
from lighteditor.util.json_text import PIECE_ITEMS, dumps_in_pieces


def test_a_many_light_document_is_json_dumps_text_and_loads_back():
    scene = light_field(2 * PIECE_ITEMS + 5, size=(20.0, 20.0))
    document = {"format": "lighteditor-recovery", "document": scene_to_document(scene)}
    text = dumps_in_pieces(document)
    assert text == json.dumps(document)
    assert parse_preset(json.dumps(json.loads(text)["document"])).point_lights == scene.point_lights


@pytest.mark.parametrize("value", [
    {"a": list(range(PIECE_ITEMS + 1)), "b": [[1, 2]] * (PIECE_ITEMS + 3), "c": {"d": (1.5, "é", None)}},
    {1: "an int key", "x": [0] * (PIECE_ITEMS + 1)},  # json.dumps writes the key as text: so must this
    [{"n": k} for k in range(PIECE_ITEMS + 2)],
    {"nan": math.nan, "inf": [math.inf] * (PIECE_ITEMS + 1)},
    "\ud7ff text", 3, None,
])
def test_odd_values_give_json_dumps_text(value):
    assert dumps_in_pieces(value) == json.dumps(value)
