"""Where the shipped shaders, presets and schema live: in the wheel, or at the top of a checkout."""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent.parent  # lighteditor/, above util/


@cache
def _data_dir(name: str) -> Path:
    # A built wheel carries the folders inside the package; a checkout has them beside it.
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"lighteditor's {name}/ folder is missing (looked in {_PACKAGE} and its parent)")


def shaders_dir() -> Path:
    return _data_dir("shaders")


def presets_dir() -> Path:
    return _data_dir("presets")


def schema_path() -> Path:
    return presets_dir() / "lighteditor-preset.schema.json"


def default_preset() -> Path:
    return presets_dir() / "tutorial20.json"
