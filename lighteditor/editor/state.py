"""Everything the editor knows besides the widgets: the document, the view and the history (no GL, no UI).

Scenes are frozen (scene/model.py): panels edit by putting a new scene in place (`set_light`, `set_scene`,
which call `touch()`); `end_frame()` turns a finished interaction into one undo step. The view camera is
editor state, not part of the preset, until "Save camera".

The edited scene shares every light it did not replace with the undo history (history.py), so a committed
edit, an undo or a redo costs a tuple of references whatever the light count.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lighteditor.editor.camera_control import free_position, seen_position, zoom, zoom_limits
from lighteditor.editor.checks import SceneChecker
from lighteditor.editor.document import Document
from lighteditor.editor.history import History, Snapshot
from lighteditor.gpu.options import DEFAULT_METHOD, RenderOptions
from lighteditor.scene.light_table import lit_indices
from lighteditor.scene.model import Camera, PointLight, Scene
from lighteditor.scene.presets import PresetError
from lighteditor.util.recent import Recent

DEFAULT_PERIOD = 60.0  # animation slider length when no light moves
# Above this many lit lights forward (every light at every pixel) takes seconds a frame on a CPU
# rasteriser: the editor opens such a scene with a method made for many lights, and says so.
MANY_LIGHTS = 256
MANY_LIGHTS_METHOD = "culled"


@dataclass
class Notice:
    """A message for the user: an error keeps the window's attention until dismissed; the rest show in
    the status bar (a warning in orange)."""

    text: str
    error: bool = True
    warning: bool = False


@dataclass
class EditorState:
    document: Document
    view_camera: Camera = field(init=False)
    selected: int | None = None
    solo: int | None = None  # a view state: not saved, not undone
    show_radius: bool = True
    show_markers: bool = True
    view_aspect: float = 16 / 9  # the viewport's width / height, kept up to date by the viewport
    playing: bool = False
    time: float = 0.0
    options: RenderOptions = field(default_factory=lambda: RenderOptions.parse(DEFAULT_METHOD))
    revision: int = 0  # bumped by every change of the scene
    settled: int = 0  # bumped when an edit is committed (or the scene is replaced): the slow checks key on it
    notice: Notice | None = None
    history: History = field(default_factory=History)
    _committed: Snapshot = field(init=False)
    _pending: bool = False
    _problem_cache: tuple[int, str | None] = (-1, None)
    _dirty_cache: tuple[int, bool] = (-1, False)
    _period_cache: tuple[int, float] = (-1, DEFAULT_PERIOD)
    _keys: dict[int, tuple[PointLight, int]] = field(default_factory=dict)  # a light's identity (light_key)
    _checker: SceneChecker = field(default_factory=SceneChecker)
    _next_key: int = 0

    def __post_init__(self) -> None:
        self._reset_for(self.document)

    # ------------------------------------------------------------------------------ the document

    @property
    def scene(self) -> Scene:
        return self.document.scene

    def _reset_for(self, document: Document) -> None:
        self.document = document
        self.view_camera = copy.copy(document.scene.camera)
        self.selected = 0 if document.scene.point_lights else None
        self.solo = None
        self.time = 0.0
        self.playing = document.scene.has_motion  # the tutorial's chase plays when it opens
        self.history.clear()
        self._committed = Snapshot(document.saved, self.selected)
        self._keys.clear()
        self._checker.known_good(document.saved.point_lights)  # loaded, so validated
        self._pending = False
        self.revision += 1
        self.settled += 1
        self._suggest_method()

    def _suggest_method(self) -> None:
        lit = len(lit_indices(self.scene.point_lights))
        if lit <= MANY_LIGHTS:
            return
        self.show_markers = False  # thousands of dots hide the picture (and cost a frame's time)
        if self.options.method == "forward":
            self.options = RenderOptions.parse(MANY_LIGHTS_METHOD)
            self.notice = Notice(f"{lit} lights: drawing with {MANY_LIGHTS_METHOD}, which skips lights that "
                                 "cannot reach a pixel (forward would take seconds a frame); the Method menu "
                                 "switches back. Markers off (the toolbar turns them on)",
                                 error=False, warning=True)
        else:
            self.notice = Notice(f"{lit} lights: markers off (the toolbar turns them on)", error=False, warning=True)

    def replace_document(self, document: Document) -> None:
        self._reset_for(document)

    def open(self, path: Path) -> bool:
        """Open a preset; a broken one shows its error and changes nothing."""
        try:
            document = Document.open(path)
        except PresetError as error:
            self.notice = Notice(f"Cannot open {Path(path).name}:\n{error}")  # the error names the whole path
            return False
        self.notice = None
        self._reset_for(document)
        return True

    def save(self, path: Path | None = None) -> bool:
        self.commit()
        try:
            self.document.save(self._committed.scene, path)
        except PresetError as error:
            self.notice = Notice(f"Not saved:\n{error}")
            return False
        self.revision += 1  # the title's unsaved mark changes
        self.settled += 1
        self.notice = Notice(f"Saved {self.document.path}", error=False)
        return True

    def reload_from_disk(self) -> bool:
        try:
            self.document.reload()
        except PresetError as error:
            self.notice = Notice(f"{self.document.title} changed on disk and is broken now; kept your copy:\n{error}")
            return False
        self._reset_for(self.document)
        self.notice = Notice(f"Reloaded {self.document.title}: it changed on disk", error=False)
        return True

    @property
    def dirty(self) -> bool:
        """Unsaved changes: an edit in progress counts; otherwise the committed scene is compared with
        the saved one once per commit (cheap: unchanged lights are the same objects)."""
        if self._pending:
            return True
        if self._dirty_cache[0] != self.settled:
            self._dirty_cache = (self.settled, self._committed.scene != self.document.saved)
        return self._dirty_cache[1]

    @property
    def editing(self) -> bool:
        """An edit is in progress (a drag, say): it is committed when the interaction ends."""
        return self._pending

    def restore_recovered(self, scene: Scene) -> None:
        """Bring back edits an earlier session autosaved (autosave.py), as one undoable step."""
        self.commit()
        self.history.record(self._committed)
        self._checker.trust(scene.point_lights)  # loaded, so validated
        self._committed = Snapshot(scene, self.selected)
        self.document.scene = scene
        lights = len(scene.point_lights)
        if self.selected is not None and self.selected >= lights:
            self.selected = 0 if lights else None
        self.solo = None
        self.revision += 1
        self.settled += 1

    @property
    def committed(self) -> Scene:
        """The scene as of the last committed edit: never changed afterwards (autosave reads it)."""
        return self._committed.scene

    @property
    def problem(self) -> str | None:
        """What would stop the scene from being saved, checked once per committed edit and only for
        the lights that changed (checks.py)."""
        if self._problem_cache[0] != self.settled:
            base = self.document.path.parent if self.document.path else None
            self._problem_cache = (self.settled, self._checker.problem(self._committed.scene, base))
        return self._problem_cache[1]

    # ------------------------------------------------------------------------------ edits and undo

    def touch(self) -> None:
        """The scene was just changed by an edit."""
        self.revision += 1
        self._pending = True

    def set_scene(self, scene: Scene) -> None:
        """An edit: `scene` (made from this one by dataclasses.replace) is the edited scene from now."""
        self.document.scene = scene
        self.touch()

    def set_lights(self, changed: dict[int, PointLight]) -> None:
        """An edit of some lights: index -> the light that takes that place (made by dataclasses.replace from the
        one there: it keeps that light's identity, light_key). The other lights stay the same objects."""
        if not changed:
            return
        lights = list(self.scene.point_lights)
        committed = self._committed.scene.point_lights
        for index, light in changed.items():
            old = lights[index]
            key = self._keys.get(id(old))
            if key is not None and key[0] is old and light is not old:
                self._keys[id(light)] = (light, key[1])  # the edited light is the same light
                if index >= len(committed) or committed[index] is not old:
                    del self._keys[id(old)]  # one frame of a drag, in no undo step: forgotten
            lights[index] = light
        self.set_scene(replace(self.scene, point_lights=tuple(lights)))

    def set_light(self, index: int, light: PointLight) -> None:
        """An edit of one light (see set_lights)."""
        self.set_lights({index: light})

    def light_key(self, light: PointLight) -> int:
        """A number that names this light while it is edited, copied and undone (not its list index)."""
        key = self._keys.get(id(light))
        if key is None or key[0] is not light:
            self._next_key += 1
            key = (light, self._next_key)
            self._keys[id(light)] = key
        return key[1]

    def snapshot(self) -> Snapshot:
        """The scene as it is now, for the history (the scene itself: it is frozen)."""
        return Snapshot(self.scene, self.selected)

    def end_frame(self, interacting: bool) -> None:
        """Commit the finished interaction as one undo step (one slider drag = one step)."""
        if self._pending and not interacting:
            self.commit()

    def commit(self) -> None:
        if self._pending:
            self.history.record(self._committed)
            self._committed = self.snapshot()
            self._pending = False
            self.settled += 1

    def undo(self) -> None:
        self.commit()
        self._restore(self.history.undo(self._committed))

    def redo(self) -> None:
        self.commit()
        self._restore(self.history.redo(self._committed))

    def _restore(self, snapshot: Snapshot | None) -> None:
        if snapshot is None:
            return
        if self.view_camera == self.scene.camera:  # the view shows the preset's camera: it follows it back
            self.view_camera = copy.copy(snapshot.scene.camera)
        self.document.scene = snapshot.scene
        lights = len(self.scene.point_lights)
        self.selected = snapshot.selected if snapshot.selected is None or snapshot.selected < lights else None
        if self.solo is not None and self.solo >= lights:
            self.solo = None
        self._committed = snapshot
        self.revision += 1
        self.settled += 1

    # ------------------------------------------------------------------------------ point lights

    def add_light(self) -> None:
        """A new light where it is seen: above the visible ground in front of the view."""
        lights = self.scene.point_lights
        position = seen_position(self.view_camera, self.scene.ground, self.view_aspect)
        position = free_position(self.view_camera, position, [light.position for light in lights])
        light = PointLight(name=unique_name("light", lights), position=position)
        self.selected = len(lights)
        self.set_scene(replace(self.scene, point_lights=(*lights, light)))

    def deselect(self) -> None:
        self.selected = None

    def duplicate_light(self, index: int) -> None:
        lights = self.scene.point_lights
        twin = replace(lights[index], name=unique_name(lights[index].name, lights))  # a light of its own
        self.selected = index + 1
        self.set_scene(replace(self.scene, point_lights=(*lights[:index + 1], twin, *lights[index + 1:])))

    def delete_light(self, index: int) -> None:
        self.delete_lights([index])

    def delete_lights(self, indices: Iterable[int]) -> None:
        """Delete these lights (the selection) as one edit; the light that takes the first one's place is
        selected, and a soloed light keeps its solo where it stays."""
        lights = self.scene.point_lights
        doomed = sorted({index for index in indices if 0 <= index < len(lights)})  # a stale selection: no crash
        if not doomed:
            return
        gone = set(doomed)
        lights = tuple(light for index, light in enumerate(lights) if index not in gone)
        self.document.scene = replace(self.scene, point_lights=lights)
        self.selected = min(doomed[0], len(lights) - 1) if lights else None
        if self.solo in doomed:
            self.solo = None
        elif self.solo is not None:
            self.solo -= sum(1 for index in doomed if index < self.solo)
        self.touch()

    # ------------------------------------------------------------------------------ view

    def reset_camera(self) -> None:
        self.view_camera = copy.copy(self.scene.camera)

    def zoom_view(self, steps: float) -> None:
        """Wheel zoom, within a sane range of the scene's size (so Save camera stores a sane view too)."""
        self.view_camera = zoom(self.view_camera, steps, zoom_limits(self.scene))

    def save_camera(self) -> None:
        self.set_scene(replace(self.scene, camera=self.view_camera))

    def view_scene(self) -> Scene:
        """The scene as the viewport draws it: the view camera in place of the preset's."""
        return replace(self.scene, camera=self.view_camera)

    @property
    def period(self) -> float:
        """Length of the time slider: the slowest moving light's period (once per scene change)."""
        if self._period_cache[0] != self.revision:
            speeds = [abs(light.motion.speed) for light in self.scene.point_lights
                      if light.motion is not None and light.motion.speed != 0]
            self._period_cache = (self.revision, 2 * math.pi / min(speeds) if speeds else DEFAULT_PERIOD)
        return self._period_cache[1]

    @property
    def lit_rows(self) -> np.ndarray:
        """The lit lights' positions (light_table.lit_indices), once per scene change or solo: the widgets' count
        and the viewport's table both read them (6 ms at 100,000 lights; read-only)."""
        lights, solo = self.scene.point_lights, self.solo
        return _lit_rows.get((lights, solo), lambda: _read_only(lit_indices(lights, solo)))

    @property
    def lit_count(self) -> int:
        """How many lights are lit (light_table.is_lit): several widgets show it every frame."""
        return len(self.lit_rows)

    @property
    def has_motion(self) -> bool:
        """Whether a light moves (the picture's key asks every frame; the scene answers once per tuple of lights)."""
        return self.scene.has_motion

    def advance(self, seconds: float) -> None:
        if self.playing:
            self.time = (self.time + seconds) % self.period


def unique_name(base: str, lights: Iterable[PointLight]) -> str:
    names = {light.name for light in lights}
    stem = base.rstrip("0123456789 ").strip() or "light"
    n = 1
    while f"{stem} {n}" in names:
        n += 1
    return f"{stem} {n}"


# The lit rows of the last few tuples of lights (by identity) and solos: an undo at 100,000 lights finds its own
_lit_rows: Recent[np.ndarray] = Recent()


def _read_only(rows: np.ndarray) -> np.ndarray:
    rows.flags.writeable = False  # shared by every reader
    return rows
