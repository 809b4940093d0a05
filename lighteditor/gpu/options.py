"""A method and its settings, named by short strings such as `deferred:normals=u8`.

The same string selects a method in the Python API, on the command line (--method), in the editor
and in the bench's tables. Which methods and settings exist is lighteditor.gpu.registry's business.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from lighteditor.gpu.registry import COMMON_SETTINGS, MethodSpec, method_spec

DEFAULT_METHOD = "auto:max_error=1"
"""What `lighteditor render`, lighteditor.render() and the editor draw with unless told: the cheapest method
that guarantees 1 step (docs/methods.md, "auto"). `forward` is the exact baseline, one --method away."""


@dataclass(frozen=True, slots=True)
class RenderOptions:
    """A registered method with a value for each of its settings (missing ones take the defaults).

    A setting reads as an attribute: `options.eps`, `options.cells`; reading one the method does not have
    is an AttributeError. Build them with parse("culled:eps=0.01") or of("culled", eps=0.01).
    """

    method: str = "forward"
    settings: tuple[tuple[str, Any], ...] = ()  # normalised: every setting of the method, in its spec's order
    camera_relative: bool = True  # the eye is the GPU's origin

    def __post_init__(self) -> None:
        spec = method_spec(self.method)
        given = dict(self.settings)
        if len(given) != len(self.settings):
            raise ValueError(f"{self.method}: a setting is given twice")
        for name in given:
            if spec.setting(name) in COMMON_SETTINGS:
                raise ValueError(f"{name} is an option of its own, not a setting of {self.method}")
        # given=False: a normalised RenderOptions holds every default, `unset` ones too (parse and of check
        # what the caller gave explicitly).
        values = tuple((s.name, s.check(given.get(s.name, s.default), given=False)) for s in spec.settings)
        object.__setattr__(self, "settings", values)
        object.__setattr__(self, "camera_relative", COMMON_SETTINGS[0].check(self.camera_relative))

    def __getattr__(self, name: str) -> Any:
        # Only called when the normal lookup fails; the guard keeps copy/pickle (and a half-built object) sane.
        if name.startswith("_") or name == "settings":
            raise AttributeError(name)
        for key, value in self.settings:
            if key == name:
                return value
        raise AttributeError(f"method {self.method!r} has no setting {name!r}")

    @property
    def spec(self) -> MethodSpec:
        return method_spec(self.method)

    @classmethod
    def of(cls, method: str, camera_relative: bool = True, **settings: Any) -> RenderOptions:
        _check_given(method_spec(method), settings, set(settings))
        return cls(method, tuple(settings.items()), camera_relative)

    @classmethod
    def parse(cls, text: str) -> RenderOptions:
        """`method[:key=value,...]`, for example `vertex:cells=16` or `culled:eps=0.01,tile=32`.

        ValueError with one line naming the problem: an unknown method or setting (with the closest
        name), a value of the wrong type or out of range, a setting given twice, two alternatives given
        together (culled's budget and eps)."""
        method, _, settings = text.strip().partition(":")
        spec = method_spec(method.strip())
        values: dict[str, Any] = {}
        for item in filter(None, (s.strip() for s in settings.split(","))):
            key, eq, raw = item.partition("=")
            key = key.strip()
            if not eq:
                raise ValueError(f"method setting {item!r} needs a value: {key}=VALUE")
            setting = spec.setting(key)
            if key in values:
                raise ValueError(f"{text.strip()!r}: {key} is given twice")
            values[key] = setting.parse(raw)
        spec.check_given(values)
        relative = values.pop("camera_relative", True)
        return cls(spec.name, tuple(values.items()), relative)

    def label(self) -> str:
        """The shortest string that parse() turns back into these options (settings in the spec's order)."""
        spec = self.spec
        parts = [f"{s.name}={s.format(value)}" for s, (_, value) in zip(spec.settings, self.settings, strict=True)
                 if value != s.default]
        if not self.camera_relative:
            parts.append("camera_relative=false")
        return self.method + (":" + ",".join(parts) if parts else "")

    def with_method(self, method: str) -> RenderOptions:
        """Another method with its default settings, keeping camera_relative."""
        return RenderOptions(method, (), self.camera_relative)

    def with_settings(self, **settings: Any) -> RenderOptions:
        """The same method with some settings changed (checked as parse checks them: a setting whose
        alternative is set here already is refused)."""
        spec = self.spec
        already = {k for (k, v), s in zip(self.settings, spec.settings, strict=True) if v != s.default}
        _check_given(spec, settings, already | set(settings))
        return replace(self, settings=(*((k, v) for k, v in self.settings if k not in settings), *settings.items()))


def _check_given(spec: MethodSpec, settings: dict[str, Any], chosen: set[str]) -> None:
    """What a caller gives explicitly is checked strictly (an `unset` setting's default is refused), and the
    settings chosen may not hold both of a pair of alternatives."""
    for name, value in settings.items():
        spec.setting(name).check(value)
    spec.check_given(chosen)
