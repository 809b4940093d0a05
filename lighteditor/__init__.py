"""lighteditor: tune the lights of OGLDev tutorial 20 live, save them as presets, render them headlessly."""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy

    from lighteditor.scene.model import (
        Attenuation,
        Camera,
        DirectionalLight,
        Ground,
        Material,
        Motion,
        PointLight,
        Scene,
    )
    from lighteditor.scene.presets import PresetError, load_preset, save_preset

# The public names load on first use (PEP 562), not when any lighteditor module is imported: the command line's
# entry (lighteditor.cli.entry) must be running, with its Ctrl+C handling, before numpy and jsonschema load.
_LAZY = {**dict.fromkeys(("PresetError", "load_preset", "save_preset"), "lighteditor.scene.presets"),
         **dict.fromkeys(("Attenuation", "Camera", "DirectionalLight", "Ground", "Material", "Motion", "PointLight",
                          "Scene"), "lighteditor.scene.model")}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value  # once: later lookups are plain attributes
        return value
    raise AttributeError(f"module 'lighteditor' has no attribute {name!r}")


__version__ = "0.1.0"

__all__ = [
    "Attenuation",
    "Camera",
    "DirectionalLight",
    "Ground",
    "Material",
    "Motion",
    "PointLight",
    "PresetError",
    "Scene",
    "load_preset",
    "render",
    "render_linear",
    "save_preset",
]


def render(scene: Scene, size: tuple[int, int] = (1920, 1200), time: float = 0.0,
           method: str | None = None) -> numpy.ndarray:
    """The scene as an 8-bit target stores it: uint8 H x W x 3, top row first, on a headless context.

    method: None is auto:max_error=1 (lighteditor.gpu.options.DEFAULT_METHOD), the cheapest method within a step
    of the exact image; "forward" for the exact baseline (what render_linear draws by default).
    """
    from lighteditor.gpu.headless import headless
    from lighteditor.gpu.options import DEFAULT_METHOD, RenderOptions

    with headless() as renderer:
        return renderer.render(scene, size, time, RenderOptions.parse(method or DEFAULT_METHOD))


def render_linear(scene: Scene, size: tuple[int, int] = (1920, 1200), time: float = 0.0,
                  method: str = "forward") -> numpy.ndarray:
    """The same frame into a float32 target: unclamped linear colour, for accuracy work."""
    from lighteditor.gpu.headless import headless
    from lighteditor.gpu.options import RenderOptions

    with headless() as renderer:
        return renderer.render(scene, size, time, RenderOptions.parse(method), linear=True)
