"""Property tests of the preset loader (hypothesis): any document, any mutation of a shipped preset, either
loads or gives one PresetError line `field: problem`; whatever loads saves and loads back to an equal scene.

Bounded and deterministic in CI: the `ci` profile (tests/conftest.py) derandomises and keeps no database.
"""

from __future__ import annotations

import json
import math
import re
import tempfile
from pathlib import Path
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

from lighteditor.scene.presets import (
    MAX_DEPTH,
    PresetError,
    _parse_json,
    _parse_valid,
    _scene_from_document,
    check_document,
    dumps_preset,
    load_preset,
    parse_preset,
    schema_holds,
    schema_holds_fast,
)
from lighteditor.util.resources import presets_dir

SHIPPED = {p.stem: json.loads(p.read_text()) for p in sorted(presets_dir().glob("*.json"))
           if not p.name.endswith(".schema.json") and p.stem != "grid64"}  # grid64: 64 lights, slower per example
ONE_LINE = re.compile(r"^[^\n]+: [^\n]+$")
EXTREME_NUMBERS = [0, -0.0, 1, -1, 1e-320, 5e-324, 3.4028234e38, 3.5e38, -3.5e38, 1e308, -1e308, 2**53 + 1,
                   2**63, -(2**63), 10**39, 1e-45, 179.999999, 180, 1e-7]

json_scalars = (st.none() | st.booleans() | st.integers(min_value=-(10**40), max_value=10**40)
                | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12)
                | st.sampled_from(EXTREME_NUMBERS) | st.sampled_from(["checker", "x.png", "lighteditor-preset"]))
json_values = st.recursive(json_scalars, lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(st.text(max_size=10), inner, max_size=4), max_leaves=20)


def assert_loads_or_one_line(text: str, base_dir: Path | None = None) -> None:
    """The loader's contract: a scene that round-trips, or a PresetError whose message is `field: problem`.
    And the fast schema check (which spares valid documents jsonschema's time) agrees with jsonschema."""
    try:
        document = json.loads(text)
    except (ValueError, RecursionError):
        pass
    else:
        # deeper, or with a NaN or an infinity, is refused before either schema check runs
        if _nesting(document) <= MAX_DEPTH and _finite(document):
            assert schema_holds_fast(document) == schema_holds(document), text[:300]
    # The fast path (a valid document without the per-value walk) takes only what the checked path takes, and
    # makes the same scene of it.
    fast = _parse_valid(text, base_dir, "untitled")
    if fast is not None:
        document = _parse_json(text)
        check_document(document, base_dir)
        assert _scene_from_document(document, base_dir, "untitled") == fast
    try:
        scene = parse_preset(text, base_dir=base_dir)
    except PresetError as error:
        assert fast is None
        assert ONE_LINE.match(str(error)), repr(str(error))
        assert error.field and error.problem
        return
    again = parse_preset(dumps_preset(scene, base_dir), base_dir=base_dir, default_name=scene.name)
    assert again == scene


def _finite(document: Any) -> bool:
    stack = [document]
    while stack:
        node = stack.pop()
        if isinstance(node, float) and not math.isfinite(node):
            return False
        if isinstance(node, dict | list):
            stack += list(node.values() if isinstance(node, dict) else node)
    return True


def _nesting(document: Any) -> int:
    deepest, stack = 0, [(document, 0)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if isinstance(node, dict | list):
            stack += [(child, depth + 1) for child in (node.values() if isinstance(node, dict) else node)]
    return deepest


@given(json_values)
def test_any_json_document_loads_or_is_one_line(document):
    assert_loads_or_one_line(json.dumps(document))


@given(st.sampled_from(sorted(SHIPPED)), st.data())
def test_documents_shaped_like_presets(name, data):
    """A shipped preset with one top-level section replaced by anything: the checks reach deeper."""
    document = dict(SHIPPED[name])
    document[data.draw(st.sampled_from(sorted(document)), label="key")] = data.draw(json_values, label="value")
    assert_loads_or_one_line(json.dumps(document))


def _paths(node: Any, path: tuple = ()) -> list[tuple]:
    found = [path]
    if isinstance(node, dict):
        for key, value in node.items():
            found += _paths(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            found += _paths(value, (*path, i))
    return found


def _parent(document: Any, path: tuple) -> tuple[Any, Any]:
    node = document
    for part in path[:-1]:
        node = node[part]
    return node, path[-1]


DEEP = "__nested deeply__"  # stands for a value wrapped in thousands of lists, put into the text at the end


def _mutate(document: Any, data: st.DataObject, deep: list[tuple[int, str]]) -> Any:
    paths = [p for p in _paths(document) if p]
    path = data.draw(st.sampled_from(paths), label="path")
    parent, key = _parent(document, path)
    action = data.draw(st.sampled_from(["remove", "rename", "replace", "extreme", "nest", "huge string",
                                        "misspell"]), label="action")
    if action == "remove":
        parent.pop(key)
    elif action in ("rename", "misspell") and isinstance(parent, dict):
        new = data.draw(st.text(max_size=20), label="new key") if action == "rename" else \
            key[:-1] if len(key) > 1 else key + key
        value = parent.pop(key)
        parent[new] = value
    elif action == "extreme":
        parent[key] = data.draw(st.sampled_from(EXTREME_NUMBERS), label="number")
    elif action == "nest":
        deep.append((data.draw(st.integers(1, 5000), label="depth"), json.dumps(parent[key])))
        parent[key] = DEEP
    elif action == "huge string":
        parent[key] = "ß" * data.draw(st.sampled_from([10**4, 10**6]), label="length")
    else:
        parent[key] = data.draw(json_values, label="value")
    return document


@given(st.sampled_from(sorted(SHIPPED)), st.data())
def test_mutated_shipped_presets_load_or_are_one_line(name, data):
    document = json.loads(json.dumps(SHIPPED[name]))
    deep: list[tuple[int, str]] = []
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        if not isinstance(document, (dict, list)) or not document:
            break
        document = _mutate(document, data, deep)
    text = json.dumps(document)
    for depth, value in deep:
        text = text.replace(json.dumps(DEEP), "[" * depth + value + "]" * depth, 1)
    assert_loads_or_one_line(text)


@given(st.sampled_from(sorted(SHIPPED)), st.data())
def test_invalid_utf8_and_damaged_bytes_in_a_file_are_one_line(name, data):
    raw = bytearray(json.dumps(SHIPPED[name], ensure_ascii=False).encode())
    for _ in range(data.draw(st.integers(1, 4), label="damages")):
        at = data.draw(st.integers(0, len(raw)), label="offset")
        junk = data.draw(st.sampled_from([b"\xff", b"\xc3", b"\xe2\x82", b"\x00", b"\xed\xa0\x80", b"}", b"\""]))
        raw[at:at] = junk
    if data.draw(st.booleans(), label="truncate"):
        del raw[data.draw(st.integers(0, len(raw)), label="cut"):]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "damaged.json"
        path.write_bytes(bytes(raw))
        try:
            scene = load_preset(path)
        except PresetError as error:
            assert ONE_LINE.match(str(error)), repr(str(error))
        else:
            assert parse_preset(dumps_preset(scene, path.parent), path.parent, scene.name) == scene
