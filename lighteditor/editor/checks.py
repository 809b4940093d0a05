"""What would stop the scene from being saved, checked one changed light at a time (no GL, no UI).

Validating a whole 10,000-light scene takes seconds (the JSON Schema walks every value). Lights are
frozen (scene/model.py), so each light object is checked once, when it first appears in a
committed scene, with the same validate_scene the save uses: the scene without its lights, then each
new light in a scene of its own.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from lighteditor.scene.light_table import light_identities
from lighteditor.scene.model import PointLight, Scene
from lighteditor.scene.presets import PresetError, validate_scene

_FIRST_LIGHT = re.compile(r"^point_lights\[0\]")
_NONE = np.zeros(0, dtype=np.uint64)


class SceneChecker:
    def __init__(self) -> None:
        # id(light) -> (the light, None or the problem's field after "point_lights[i]", the problem)
        self._checked: dict[int, tuple[PointLight, tuple[str, str] | None]] = {}
        # The last scene's lights (held: their identities stay theirs), their identities, and the identities of
        # those with a problem: the next scene is looked at only where it holds other objects, and at those
        self._last: tuple[tuple[PointLight, ...], np.ndarray, np.ndarray] = ((), light_identities(()), _NONE)
        self._loaded: tuple[tuple[PointLight, ...], np.ndarray] = ((), _NONE)  # the opened lights, sorted ids

    def known_good(self, lights: list[PointLight]) -> None:
        """Lights that were just loaded from a validated preset: nothing to check again. They are the scene the
        next is compared with, and stay known (a deletion undone brings them back) by their sorted identities: a
        dict of every light checked took 0.35 s of opening 100,000."""
        lights = tuple(lights)
        self._checked = {}
        self._last = (lights, light_identities(lights), _NONE)
        self._loaded = (lights, np.sort(self._last[1]))

    def trust(self, lights: list[PointLight]) -> None:
        """More lights known to be good (read back from a validated document)."""
        self._checked.update((id(light), (light, None)) for light in lights)

    def problem(self, scene: Scene, base_dir: Path | None) -> str | None:
        """The first problem, as the save would report it (`point_lights[3].attenuation: ...`), or None."""
        try:
            validate_scene(replace(scene, point_lights=[]), base_dir)
        except PresetError as error:
            return str(error)
        lights = tuple(scene.point_lights)
        identities = light_identities(lights)
        last_lights, last_identities, last_problems = self._last
        if len(lights) == len(last_lights):  # an edit: a few lights replaced, at most
            moved = np.flatnonzero(identities != last_identities)
        else:  # lights added or deleted: the others moved
            moved = np.arange(len(lights))
        # a light the last scene held (in any place) was checked, or loaded: only the others are new
        other = moved[~_among(identities[moved], last_identities)]
        loaded, loaded_identities = self._loaded  # held: its identities stay its lights'
        if len(other) and len(loaded):
            other = other[~_among_sorted(identities[other], loaded_identities)]
        if len(last_problems):
            other = np.union1d(other, np.flatnonzero(_among(identities, last_problems)))
        looked_at = other.tolist()
        problems = []
        for i in looked_at:
            light = lights[i]
            entry = self._checked.get(id(light))
            if entry is None or entry[0] is not light:
                entry = (light, self._check(scene, light, base_dir))
                self._checked[id(light)] = entry
            if entry[1] is not None:
                problems.append(i)
        self._last = (lights, identities, identities[problems] if problems else _NONE)
        if problems:
            rest, problem = self._checked[id(lights[problems[0]])][1]
            return f"point_lights[{problems[0]}]{rest}: {problem}"
        if len(self._checked) > 2 * len(lights) + 1024:  # forget lights that left the scene and its history
            held = np.fromiter(self._checked, dtype=np.uint64, count=len(self._checked))
            self._checked = {key: self._checked[key] for key in held[np.isin(held, identities)].tolist()}
        return None

    @staticmethod
    def _check(scene: Scene, light: PointLight, base_dir: Path | None) -> tuple[str, str] | None:
        try:
            validate_scene(replace(scene, point_lights=[light]), base_dir)
        except PresetError as error:
            return _FIRST_LIGHT.sub("", error.field), error.problem
        return None


def _among(values: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """Which values are in pool (uint64 identities): np.isin took 60 ms for 100,000 against 100,000 here, a sort
    and a binary search 10; a few values are compared with the pool one by one, a few-value pool at once."""
    if len(values) <= 16:
        return np.asarray([bool((pool == value).any()) for value in values], dtype=bool).reshape(len(values))
    if len(pool) <= 16:
        return (values[:, None] == pool[None, :]).any(axis=1)
    return _among_sorted(values, np.sort(pool))


def _among_sorted(values: np.ndarray, ordered: np.ndarray) -> np.ndarray:
    """Which values are in `ordered` (sorted, not empty)."""
    places = np.minimum(np.searchsorted(ordered, values), len(ordered) - 1)
    return ordered[places] == values
