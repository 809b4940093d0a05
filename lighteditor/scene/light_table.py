"""The point lights a frame draws, flattened into numpy columns (no GL).

The renderer builds one table when the scene changes and evaluates positions per frame from it, so
that per-frame work is a few vectorised operations whatever the light count.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields, replace
from operator import attrgetter

import numpy as np

from lighteditor.scene.falloff import effective_radius, peak_intensity
from lighteditor.scene.model import PointLight, Scene, motion_positions
from lighteditor.util.recent import Recent


def is_lit(light: PointLight, index: int, solo: int | None) -> bool:
    """The one definition of a lit light: while a light is soloed only that one (muted or not), else
    every enabled one. The renderer's table, the editor's light list, markers and status bar use it."""
    return index == solo if solo is not None else light.enabled


def as_lit(scene: Scene, solo: int | None) -> Scene:
    """A copy of `scene` with only its lit lights (is_lit) enabled: what the viewport draws, as a plain scene for
    what else must see the same lights (the float64 reference, a measurement)."""
    lights = [light if light.enabled == is_lit(light, index, solo) else replace(light, enabled=not light.enabled)
              for index, light in enumerate(scene.point_lights)]
    return replace(scene, point_lights=lights)


def lit_indices(lights: Sequence[PointLight], solo: int | None = None) -> np.ndarray:
    """The positions of the lit lights (is_lit), int64; read at C speed (a few ms at 100,000 lights)."""
    if solo is not None:
        return np.array([solo] if 0 <= solo < len(lights) else [], dtype=np.int64)
    return np.flatnonzero(np.fromiter(map(_ENABLED, lights), dtype=bool, count=len(lights)))


_ENABLED = attrgetter("enabled")


def light_identities(lights: Sequence[PointLight]) -> np.ndarray:
    """Each light's object identity (id), as uint64, read-only. Lights are frozen, so the same object is the same
    light: two tuples' identities compared say which lights an edit replaced, at C speed. Valid while something
    holds the older tuple (a freed light's id may be reused). A tuple's are read once (7 ms at 100,000 lights:
    the editor's table and its save check both ask after every edit)."""
    if isinstance(lights, tuple):
        return _identities.get((lights,), lambda: _read_identities(lights))
    return _read_identities(lights)


def _read_identities(lights: Sequence[PointLight]) -> np.ndarray:
    identities = np.fromiter(map(id, lights), dtype=np.uint64, count=len(lights))
    identities.flags.writeable = False  # shared by every reader
    return identities


_identities: Recent[np.ndarray] = Recent()


@dataclass(frozen=True, slots=True)
class LightTable:
    """Struct-of-arrays view of the lit point lights: n rows, float64."""

    index: np.ndarray  # position of each row's light in scene.point_lights
    color: np.ndarray  # n x 3
    ambient_intensity: np.ndarray
    diffuse_intensity: np.ndarray
    position: np.ndarray  # n x 3, at rest
    constant: np.ndarray
    linear: np.ndarray
    exp: np.ndarray
    motion_axis: np.ndarray  # n x 3, (0,0,1) where there is no motion
    motion_amplitude: np.ndarray  # 0 where there is no motion
    motion_speed: np.ndarray
    motion_phase: np.ndarray

    def __post_init__(self) -> None:
        # Read-only, as the scene it comes from: a table is shared by the viewport, the painter and the workers
        for f in fields(self):
            getattr(self, f.name).flags.writeable = False

    @classmethod
    def from_scene(cls, scene: Scene, solo: int | None = None) -> LightTable:
        """The lit lights (see is_lit): the enabled ones, or only light `solo`, a view state of the editor."""
        index = lit_indices(scene.point_lights, solo)
        return cls.from_lights(index, [scene.point_lights[i] for i in index])

    @classmethod
    def from_lights(cls, index: list[int], lights: list[PointLight]) -> LightTable:
        def column(values: list, width: int = 0) -> np.ndarray:
            shape = (len(values), width) if width else (len(values),)
            return np.asarray(values, dtype=np.float64).reshape(shape)

        motions = [light.motion for light in lights]
        return cls(
            index=np.asarray(index, dtype=np.int64),
            color=column([light.color for light in lights], 3),
            ambient_intensity=column([light.ambient_intensity for light in lights]),
            diffuse_intensity=column([light.diffuse_intensity for light in lights]),
            position=column([light.position for light in lights], 3),
            constant=column([light.attenuation.constant for light in lights]),
            linear=column([light.attenuation.linear for light in lights]),
            exp=column([light.attenuation.exp for light in lights]),
            motion_axis=column([m.axis if m else (0.0, 0.0, 1.0) for m in motions], 3),
            motion_amplitude=column([m.amplitude if m else 0.0 for m in motions]),
            motion_speed=column([m.speed if m else 0.0 for m in motions]),
            motion_phase=column([m.phase if m else 0.0 for m in motions]),
        )

    def __len__(self) -> int:
        return len(self.index)

    def subset(self, rows: np.ndarray) -> LightTable:
        """The table of the given rows (indices or a boolean mask), in that order."""
        return LightTable(**{f.name: getattr(self, f.name)[rows] for f in fields(self)})

    def shading(self) -> tuple[np.ndarray, ...]:
        """The columns a light's shading depends on besides where it is: colour, intensities, attenuation."""
        return (self.color, self.ambient_intensity, self.diffuse_intensity, self.constant, self.linear, self.exp)

    def positions_at(self, time: float) -> np.ndarray:
        if not self.motion_amplitude.any():  # none moves: 100,000 lights' motion cost the editor 10 ms a frame
            return self.position.copy()
        return motion_positions(self.position, self.motion_axis, self.motion_amplitude,
                                self.motion_speed, self.motion_phase, time)

    def radii(self, specular_intensity: float, threshold: float) -> np.ndarray:
        """Distance beyond which each light adds less than `threshold` to any channel."""
        peak = peak_intensity(self.color.max(axis=1, initial=0.0), self.ambient_intensity,
                              self.diffuse_intensity, specular_intensity)
        return effective_radius(peak, self.constant, self.linear, self.exp, threshold)


def digest(arrays: Iterable[np.ndarray], extra: object) -> str:
    """A short hash of the arrays' values and repr(extra): the keys that tell whether a frame's result can be kept."""
    # sha1 over the arrays' own memory: a key, not a signature; the CPU's SHA instructions hash 100,000 lights'
    # shading columns in 4 ms, blake2b in 9 (auto's key of an edit at 100,000 lights on the editor's UI thread)
    hashed = hashlib.sha1(usedforsecurity=False)
    for array in arrays:
        hashed.update(np.ascontiguousarray(array).data)
    hashed.update(repr(extra).encode())
    return hashed.hexdigest()[:32]
