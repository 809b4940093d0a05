"""The scene as plain data: what the tutorial's shader consumes and no more.

No GL and no UI here: the renderer, the CPU reference, the presets and the editor all read these
objects. Everything is frozen (frozen dataclasses, tuples; an edit is dataclasses.replace): a scene handed
to the undo history, the autosave writer or a worker thread cannot change behind its back, and sharing
unchanged parts (10,000 lights across undo steps) is safe by construction, not by a rule to remember.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from operator import attrgetter
from pathlib import Path

import numpy as np

from lighteditor.util.recent import Recent

Vec3 = tuple[float, float, float]

CHECKER = "checker"
"""Ground.texture value for the built-in checkerboard in the tutorial's colours."""


@dataclass(frozen=True, slots=True)
class Camera:
    """A right-handed look-at camera with a vertical field of view in degrees."""

    position: Vec3
    target: Vec3
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y: float = 60.0
    near: float = 1.0
    far: float = 50.0


@dataclass(frozen=True, slots=True)
class Ground:
    """The tutorial's terrain: one quad on the plane y = origin.y, normal +y, uv 0..1 across it.

    texture is CHECKER, None (plain white) or the absolute path of a PNG file.
    """

    origin: Vec3 = (0.0, 0.0, 1.0)
    size: tuple[float, float] = (10.0, 20.0)
    texture: str | Path | None = CHECKER


@dataclass(frozen=True, slots=True)
class Material:
    specular_intensity: float = 0.0
    specular_power: float = 0.0

    @property
    def has_highlight(self) -> bool:
        """Whether the highlight term can be nonzero (Ks is at least 0: validated)."""
        return self.specular_intensity > 0.0


@dataclass(frozen=True, slots=True)
class DirectionalLight:
    """The sun: a direction (from the light towards the scene), no origin, no falloff."""

    color: Vec3 = (1.0, 1.0, 1.0)
    ambient_intensity: float = 0.0
    diffuse_intensity: float = 0.01
    direction: Vec3 = (-1.0, -1.0, 0.0)


@dataclass(frozen=True, slots=True)
class Attenuation:
    """The light is divided by constant + linear * d + exp * d^2 (the tutorial's names)."""

    constant: float = 1.0
    linear: float = 0.1
    exp: float = 0.0


@dataclass(frozen=True, slots=True)
class Motion:
    """position(t) = position + normalize(axis) * amplitude * cos(speed * t + phase), t in seconds."""

    axis: Vec3 = (0.0, 0.0, 1.0)
    amplitude: float = 1.0
    speed: float = 1.0
    phase: float = 0.0


@dataclass(frozen=True, slots=True)
class PointLight:
    name: str = "light"
    enabled: bool = True
    color: Vec3 = (1.0, 1.0, 1.0)
    ambient_intensity: float = 0.0
    diffuse_intensity: float = 0.5
    position: Vec3 = (5.0, 1.0, 10.0)
    attenuation: Attenuation = field(default_factory=Attenuation)
    motion: Motion | None = None

    def copy(self) -> PointLight:
        """The light itself: it is frozen, so a copy could never differ from it."""
        return self

    def position_at(self, time: float) -> Vec3:
        base = np.asarray([self.position], dtype=np.float64)
        if self.motion is None:
            return self.position
        m = self.motion
        moved = motion_positions(base, np.asarray([m.axis], dtype=np.float64), np.asarray([m.amplitude]),
                                 np.asarray([m.speed]), np.asarray([m.phase]), time)
        return (float(moved[0, 0]), float(moved[0, 1]), float(moved[0, 2]))


@dataclass(frozen=True, slots=True)
class Scene:
    name: str = "untitled"
    camera: Camera = field(default_factory=lambda: Camera((5.0, 1.0, -3.0), (5.0, 1.0, -2.0)))
    ground: Ground = field(default_factory=Ground)
    material: Material = field(default_factory=Material)
    sun: DirectionalLight = field(default_factory=DirectionalLight)
    point_lights: tuple[PointLight, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.point_lights, tuple):  # a list given is taken as a tuple: no one can append to it
            object.__setattr__(self, "point_lights", tuple(self.point_lights))

    def copy(self) -> Scene:
        """The scene itself: it is frozen, so a copy could never differ from it."""
        return self

    @property
    def has_motion(self) -> bool:
        # Answered once per tuple of lights: the editor asked a dozen times a frame, of scenes made by replace()
        # that share their lights (a pass over 100,000 of them each), and undo and redo go back and forth
        lights = self.point_lights
        return _motion_of.get((lights,), lambda: any(map(_MOTION, lights)))  # C speed: a Motion is true, None not


_motion_of: Recent[bool] = Recent()
_MOTION = attrgetter("motion")


def normalized(v: Vec3) -> Vec3:
    """v / |v|; the caller guarantees a non-zero vector (presets reject zero directions)."""
    length = math.sqrt(sum(c * c for c in v))
    return (v[0] / length, v[1] / length, v[2] / length)


def motion_positions(position: np.ndarray, axis: np.ndarray, amplitude: np.ndarray,
                     speed: np.ndarray, phase: np.ndarray, time: float) -> np.ndarray:
    """The one place motion is evaluated, for n lights at once (n x 3 arrays, float64).

    Lights without motion carry amplitude 0 and any non-zero axis.
    """
    unit_axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    offset = amplitude * np.cos(speed * time + phase)
    return position + unit_axis * offset[:, None]
