"""A JSON Schema with its local `$ref`s written out in place, for the fast validator only: jsonschema-rs follows
a reference on every value it checks, and a 100,000-light preset holds 1.5 million numbers behind two of them
(a third of its validation time). The published schema stays the one source; this is derived from it and
accepts exactly what it accepts, or is the schema unchanged where that cannot be made sure."""

from __future__ import annotations

from typing import Any

_ANNOTATIONS = frozenset({"description", "title", "$comment", "examples", "deprecated", "readOnly", "writeOnly"})
_DATA = frozenset({"const", "enum", "default"})  # values, not schemas: copied as they are
_NAMED = frozenset({"properties", "patternProperties", "dependentSchemas"})  # names -> schemas
# Keywords that each judge an instance on their own (none reads another's result): a reference's sibling of
# these can join its definition's keywords. Any other sibling (properties beside additionalProperties, items
# beside prefixItems, if/then/else, unevaluated*, contains with its counts...) stays beside it in an allOf.
_ALONE = frozenset({"type", "const", "enum", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum",
                    "multipleOf", "minLength", "maxLength", "pattern", "format", "minItems", "maxItems",
                    "uniqueItems", "minProperties", "maxProperties", "required"})
_STRICTER = {"minimum": max, "exclusiveMinimum": max, "minItems": max, "minLength": max, "minProperties": max,
             "maximum": min, "exclusiveMaximum": min, "maxItems": min, "maxLength": min, "maxProperties": min}


def inline_refs(schema: dict) -> dict:
    """The schema with every `#/$defs/NAME` reference replaced by its definition (no `$defs` left).

    A reference's sibling keywords apply beside it (draft 2020-12): joined to the definition where that changes
    nothing (a keyword that judges on its own and that the definition lacks, or the stricter of two bounds),
    kept beside it in an `allOf` otherwise. The schema unchanged where a reference is not to a top-level
    definition, is recursive, or a `$defs` is nested."""
    definitions = schema.get("$defs", {})
    root = {k: v for k, v in schema.items() if k not in ("$defs", "$id")}  # the root's $id names the whole
    try:
        inlined = _inline(root, definitions, ())
    except _CannotInline:
        return schema
    return {"$id": schema["$id"], **inlined} if "$id" in schema else inlined


class _CannotInline(Exception):
    pass


def _inline(node: Any, definitions: dict, following: tuple[str, ...]) -> Any:
    """A subschema (an object or a boolean) with its references written out."""
    if isinstance(node, bool):
        return node
    if not isinstance(node, dict):
        raise _CannotInline(repr(node))
    out: dict[str, Any] = {}
    for key, value in node.items():
        if key in _ANNOTATIONS:
            continue
        if key in ("$defs", "definitions", "$id", "$anchor", "$dynamicRef", "$dynamicAnchor"):
            raise _CannotInline(key)  # nested definitions or anchors: references could mean something else
        if key in _DATA or not isinstance(value, (dict, list, bool)):
            out[key] = value
        elif key in _NAMED:
            out[key] = {name: _inline(part, definitions, following) for name, part in value.items()}
        elif isinstance(value, list):
            out[key] = [_inline(part, definitions, following) if isinstance(part, (dict, bool)) else part
                        for part in value]
        else:
            out[key] = _inline(value, definitions, following)
    reference = out.pop("$ref", None)
    if reference is None:
        return out
    name = reference.removeprefix("#/$defs/") if isinstance(reference, str) else ""
    if not name or name == reference or "/" in name or name not in definitions or name in following:
        raise _CannotInline(str(reference))
    return _merged(_inline(definitions[name], definitions, (*following, name)), out)


def _merged(target: Any, siblings: dict) -> Any:
    if not siblings:
        return target
    if not isinstance(target, dict) or not siblings.keys() <= _ALONE or not target.keys() <= _ALONE | {"items"}:
        return {"allOf": [target, siblings]}
    result = dict(target)
    for key, value in siblings.items():
        if key not in result or result[key] == value:
            result[key] = value
        elif key in _STRICTER and _numbers(result[key], value):
            result[key] = _STRICTER[key](result[key], value)
        else:
            return {"allOf": [target, siblings]}
    return result


def _numbers(*values: Any) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
