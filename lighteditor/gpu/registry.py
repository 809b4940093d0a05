"""The one place that names a rendering method: its class, its settings, its chart marker and menu entries.

RenderOptions.parse/label (the `culled:eps=0.01` strings), the Renderer's dispatch, the bench chart's
shapes and the editor's Method menu all read REGISTRY. Adding a method is one module with a Method
subclass and one `register(MethodSpec(...))` below; importing this module loads no GL (classes are
named as `module:Class` and imported on first use).
"""

from __future__ import annotations

import difflib
import importlib
import math
from collections.abc import Iterable
from dataclasses import dataclass

from lighteditor.maths.budget import DEFAULT_BUDGET
from lighteditor.scene.falloff import CULL_THRESHOLD


@dataclass(frozen=True, slots=True)
class Setting:
    """One `name=value` of a method string: its type, default, allowed values and one line of help.

    kind is int, float, bool or str; str settings take one of `choices`; numbers lie in [low, high]
    (or (low, high) with open=True)."""

    name: str
    kind: type
    default: object
    help: str
    choices: tuple[str, ...] = ()
    low: float | None = None
    high: float | None = None
    open: bool = False
    unset: str = ""  # what leaving it out means, where the default is outside the range: giving it is refused

    def parse(self, text: str) -> object:
        """The value of `name=text`; ValueError with a one-line reason."""
        text = text.strip()
        try:
            if self.kind is bool:
                if text.lower() not in ("true", "false", "1", "0"):
                    raise ValueError
                value: object = text.lower() in ("true", "1")
            elif self.kind is int:
                value = int(text)
            elif self.kind is float:
                value = float(text)
            else:
                value = text
        except ValueError:
            raise ValueError(f"{self.name}={text!r} is not {self.describe()}") from None
        return self.check(value)

    def check(self, value: object, given: bool = True) -> object:
        """The value, normalised to the setting's kind, or ValueError naming the setting and its range.

        given=False accepts an `unset` setting's default (a normalised RenderOptions holds it)."""
        if self.unset and value == self.default and not isinstance(value, bool):
            if not given:
                return self.kind(value)
            raise ValueError(f"{self.name} must be {self.describe()}, got {self.format(value)} (leave {self.name} "
                             f"out for {self.unset})")
        if self.kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f"{self.name} must be true or false, got {value!r}")
            return value
        if self.kind is str:
            if value not in self.choices:
                raise ValueError(f"{self.name} must be one of {', '.join(self.choices)}; got {value!r}")
            return value
        number_types = (int,) if self.kind is int else (int, float)
        if isinstance(value, bool) or not isinstance(value, number_types) or not math.isfinite(value):
            raise ValueError(f"{self.name} must be {self.describe()}, got {value!r}")
        low_ok = self.low is None or (value > self.low if self.open else value >= self.low)
        high_ok = self.high is None or (value < self.high if self.open else value <= self.high)
        if not (low_ok and high_ok):
            raise ValueError(f"{self.name} must be {self.describe()}, got {value!r}")
        return self.kind(value)

    def describe(self) -> str:
        if self.kind is bool:
            return "true or false"
        if self.kind is str:
            return "one of " + ", ".join(self.choices)
        what = "a whole number" if self.kind is int else "a number"
        if self.low is not None and self.high is not None:
            left, right = ("(", ")") if self.open else ("", "")
            between = f"{left}{_number(self.low)}, {_number(self.high)}{right}" if self.open else \
                f"{_number(self.low)}..{_number(self.high)}"
            return f"{what} in {between}"
        if self.low is not None:
            return f"{what} {'>' if self.open else '>='} {_number(self.low)}"
        return what

    def format(self, value: object) -> str:
        if self.kind is bool:
            return "true" if value else "false"
        if self.kind is float:
            return _number(float(value))  # type: ignore[arg-type] - "max_error=1", not "1.0"
        return str(value)


def choice(name: str, choices: Iterable[str], default: str, help: str) -> Setting:
    return Setting(name, str, default, help, choices=tuple(choices))


def whole(name: str, default: int, low: int, high: int | None, help: str) -> Setting:
    return Setting(name, int, default, help, low=low, high=high)


def real(name: str, default: float, low: float | None, high: float | None, help: str,
         open: bool = True, unset: str = "") -> Setting:
    return Setting(name, float, default, help, low=low, high=high, open=open, unset=unset)


def flag(name: str, default: bool, help: str) -> Setting:
    return Setting(name, bool, default, help)


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else str(value)


@dataclass(frozen=True, slots=True)
class MethodSpec:
    """A method: `name` in method strings, the Method subclass as `module:Class`, its settings (in label order),
    the bench chart's marker (a matplotlib marker) and the strings the editor's Method menu offers.
    alternatives: pairs of settings that choose between two ways of doing one thing (culled's budget or
    eps): a method string that gives both is refused."""

    name: str
    # "module:Class", imported on first use, or the class itself: a Method subclass, typed as `type` because
    # method.py sits above this module (its annotations name RenderOptions, which imports this registry)
    loader: str | type
    settings: tuple[Setting, ...]
    marker: str
    menu: tuple[str, ...]
    summary: str
    alternatives: tuple[tuple[str, str, str], ...] = ()  # (setting, setting, what choosing the first does)

    def check_given(self, names: Iterable[str]) -> None:
        """ValueError in one line where the settings given explicitly include both of a pair of alternatives."""
        given = set(names)
        for first, second, why in self.alternatives:
            if first in given and second in given:
                raise ValueError(f"{self.name}: {first} and {second} are alternatives: give one ({why})")

    def load(self) -> type:
        if not isinstance(self.loader, str):
            return self.loader
        module, _, attribute = self.loader.partition(":")
        return getattr(importlib.import_module(module), attribute)

    def setting(self, name: str) -> Setting:
        for setting in (*self.settings, *COMMON_SETTINGS):
            if setting.name == name:
                return setting
        known = [s.name for s in (*self.settings, *COMMON_SETTINGS)]
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ValueError(f"{self.name} has no setting {name!r} ({hint}its settings: {', '.join(known)})")


# Settings every method takes (the Renderer reads them, not the method).
COMMON_SETTINGS = (
    flag("camera_relative", True, "the eye is the GPU's origin (float64 on the CPU); false to compare"),
)

REGISTRY: dict[str, MethodSpec] = {}


def register(spec: MethodSpec) -> MethodSpec:
    if spec.name in REGISTRY:
        raise ValueError(f"method {spec.name!r} is registered twice")
    names = [s.name for s in (*spec.settings, *COMMON_SETTINGS)]
    if len(set(names)) != len(names):
        raise ValueError(f"method {spec.name!r} names a setting twice: {names}")
    for first, second, _ in spec.alternatives:
        if first not in names or second not in names:
            raise ValueError(f"method {spec.name!r}: alternatives {first}/{second} are not both its settings")
    REGISTRY[spec.name] = spec
    return spec


def method_spec(name: str) -> MethodSpec:
    """The registered method called `name`; ValueError naming the known ones (and the closest) otherwise."""
    spec = REGISTRY.get(name)
    if spec is None:
        close = difflib.get_close_matches(name, list(REGISTRY), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(f"method must be one of {', '.join(REGISTRY)}; got {name!r}{hint}")
    return spec


def menu_entries() -> tuple[str, ...]:
    """The editor's Method menu: every method's entries, in registration order."""
    return tuple(entry for spec in REGISTRY.values() for entry in spec.menu)


# ------------------------------------------------------------------------------------------ the methods

UPLOADS = ("auto", "uniforms", "arrays", "block", "texture")  # lighteditor.gpu.light_storage.STORAGES, and auto
UPLOAD = choice("upload", UPLOADS, "auto",
                "how lights reach the shader: uniforms (tutorial's method 1), arrays (method 2), block, texture; "
                "auto = block while the lights fit, else texture")
# A budget bounds what the lights a pixel skips add together (lighteditor.maths.budget); eps > 0 instead ends each
# light's reach where it adds less than eps (any number of such lights may be skipped): kept to compare.
BUDGET = real("budget", DEFAULT_BUDGET, 0.0, 255.0,
              "the lights a pixel skips add at most this many 8-bit steps together (unless eps is set)", open=False)
EPS = real("eps", 0.0, 0.0, 1.0, f"> 0: a light's reach ends where it adds less than eps to a channel "
           f"(1/{round(1 / CULL_THRESHOLD)} was the default; bounds each skipped light, not their sum); "
           "0: use the budget", open=False)
BUDGET_OR_EPS = ("budget", "eps", "budget bounds the sum of what a pixel skips, eps each skipped light")

register(MethodSpec(
    "forward", "lighteditor.gpu.forward:ForwardMethod", (UPLOAD,), marker="o",
    menu=("forward", "forward:upload=uniforms", "forward:upload=arrays", "forward:upload=texture"),
    summary="the tutorial's per-pixel shading: every lit light at every pixel (exact)",
))
register(MethodSpec(
    "vertex", "lighteditor.gpu.vertex:VertexMethod",
    (whole("cells", 1, 1, 4096, "the ground in cells x cells quads (1 = the tutorial's quad)"), UPLOAD,
     real("max_error", 0.0, 0.0, None, "an adaptive mesh instead of cells, refined until the lighting between "
          "its vertices is within this many 8-bit steps (up to a depth cap)", unset="the uniform cells mesh")),
    marker="s",
    menu=("vertex", "vertex:cells=16", "vertex:cells=128"),
    summary="lighting per vertex (Gouraud) on a tessellated ground: fastest, a preview",
    alternatives=(("max_error", "cells", "max_error builds its own mesh; cells is a uniform one"),),
))
register(MethodSpec(
    "culled", "lighteditor.gpu.culled:CulledMethod",
    (BUDGET, EPS, whole("tile", 16, 1, 256, "screen tile edge in pixels"),
     flag("tree", False, "under the budget, tiles walk a light tree: whole clusters of lights are added as one "
          "constant where they vary little over the tile (binning follows the tree's cut, not the light count)"),
     flag("bilinear", False, "under the budget, a light left out may be added as the bilinear interpolation of "
          "its exact values at the corners of the tile's ground box, charged its curvature bound: far lights "
          "vary smoothly, so coarse tiles leave out many more and binning and evaluations fall"),
     whole("split", 1, 1, 16, "with bilinear: a tile that would weigh many lights (a deep ground box, towards the "
           "horizon) is halved, again while its halves would, down to tile / split pixels, each with its own "
           "list: fewer evaluations, more binning (1: none; ignored without bilinear or unless a power of two "
           "that divides tile)")),
    marker="^",
    menu=("culled", "culled:eps=0.02"),
    summary="per pixel, only the lights its screen tile cannot skip within the error budget (or at eps)",
    alternatives=(BUDGET_OR_EPS, ("eps", "tree", "the tree's clusters are weighed under the budget, not at eps"),
                  ("eps", "bilinear", "the bilinear far light is weighed under the budget, not at eps"),
                  ("tree", "bilinear", "the bilinear far light is one light at a time, not yet the tree's"),),
))
register(MethodSpec(
    "deferred", "lighteditor.gpu.deferred:DeferredMethod",
    (choice("normals", ("u8", "f16", "f32"), "f32", "format of the G-buffer's normal and albedo targets"),
     choice("position", ("f16", "f32", "depth"), "f32", "stored position format, or rebuilt from depth"),
     BUDGET, EPS), marker="D",
    menu=("deferred", "deferred:normals=u8,position=f16", "deferred:position=depth"),
    summary="a G-buffer, then one light volume per point light (OGLDev's deferred shading)",
    alternatives=(BUDGET_OR_EPS,),
))
register(MethodSpec(
    "auto", "lighteditor.gpu.auto:AutoMethod",
    (real("max_error", 1.0, 0.0, 255.0, "the largest error accepted, in 8-bit steps against the float64 "
          "reference; auto picks the cheapest method and setting known to stay within it", open=False),),
    marker="*",
    menu=("auto",),
    summary="the cheapest registered method and setting whose error is known to stay within max_error",
))
