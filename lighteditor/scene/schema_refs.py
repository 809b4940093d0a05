"""A JSON Schema with its local `$ref`s written out in place, for the fast validator only: jsonschema-rs follows
a reference on every value it checks, and a 100,000-light preset holds 1.5 million numbers behind two of them
(a third of its validation time). The published schema stays the one source; this is derived from it and
accepts exactly what it accepts."""

from __future__ import annotations

from typing import Any

_ANNOTATIONS = frozenset({"description", "title", "$comment", "examples"})  # no effect on what validates


def inline_refs(schema: dict) -> dict:
    """The schema with every `#/$defs/NAME` reference replaced by its definition (no `$defs` left).

    A reference's sibling keywords apply beside it (draft 2020-12): merged into the definition where that
    changes nothing (a keyword it lacks, the stricter of two `minimum`s or `maximum`s), kept beside it in an
    `allOf` otherwise. The schema unchanged where a reference is not local or is recursive."""
    definitions = schema.get("$defs", {})
    try:
        inlined = _inline({k: v for k, v in schema.items() if k != "$defs"}, definitions, ())
    except _CannotInline:
        return schema
    return inlined


class _CannotInline(Exception):
    pass


def _inline(node: Any, definitions: dict, following: tuple[str, ...]) -> Any:
    if isinstance(node, list):
        return [_inline(item, definitions, following) for item in node]
    if not isinstance(node, dict):
        return node
    out = {key: (value if key in ("properties", "$defs") else _inline(value, definitions, following))
           for key, value in node.items() if key not in _ANNOTATIONS}
    if "properties" in out:  # its keys are names, not keywords: inline each property's schema
        out["properties"] = {name: _inline(part, definitions, following) for name, part in node["properties"].items()}
    reference = out.pop("$ref", None)
    if reference is None:
        return out
    name = reference.removeprefix("#/$defs/")
    if name == reference or name not in definitions or name in following or "/" in name:
        raise _CannotInline(reference)
    return _merged(_inline(definitions[name], definitions, (*following, name)), out)


def _merged(target: dict, siblings: dict) -> dict:
    result = dict(target)
    for key, value in siblings.items():
        if key not in result or result[key] == value:
            result[key] = value
        elif key == "minimum" and _numbers(result[key], value):
            result[key] = max(result[key], value)
        elif key == "maximum" and _numbers(result[key], value):
            result[key] = min(result[key], value)
        else:
            return {"allOf": [target, siblings]}
    return result


def _numbers(*values: Any) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
