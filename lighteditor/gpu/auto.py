"""`auto:max_error=E`: the cheapest registered method and setting whose error is known to stay within E steps, for
the whole job it draws.

Which methods qualify and why: lighteditor.gpu.choosing.guarantees. What each costs, its preparation and its
frames, from constants calibrated on this GL (`lighteditor bench --calibrate`; a GL without them uses this
project's machine's): lighteditor.gpu.choosing.cost_model and calibration. The choice, preparing only what can pay
for itself and never timing anything (the same pick on every run): lighteditor.gpu.choosing.choice. The method
here draws with the pick, hands the pick's preparation (culled's bins, the adaptive mesh) to the method that
draws its first frame, and remakes the choice when what it depends on changes (size, camera, material, light
count or their intensities and falloff; not when lights only move), in the background when `background` is set
(the editor keeps drawing the previous pick meanwhile). `horizon` is the job's frame count (a sequence's, a
clip's; None: a still, or the editor's horizon in the background).
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import moderngl

from lighteditor.gpu.choosing.choice import (
    EDITOR_HORIZON_FRAMES,
    INTERIM_FORWARD_LIGHTS,
    REBUILD_HORIZONS,
    Candidate,
    Choice,
    Prepared,
    choose,
    interim,
)
from lighteditor.gpu.choosing.cost_model import (
    BOUND_EVALUATIONS,
    CALIBRATION_FILE,
    CALIBRATION_VERSION,
    FALLBACK,
    FAMILIES,
    PLAIN_COST,
    PREPARATION_FALLBACK,
    PREPARATIONS,
    CostModel,
    SceneSample,
    Workload,
    calibration_path,
    fallback_model,
    load_model,
    save_model,
)
from lighteditor.gpu.choosing.guarantees import (
    FLOAT_MARGIN,
    UNIFORM_CELLS,
    VERTEX_LIGHT_LIMIT,
    candidates,
    is_llvmpipe,
    rounds_to_nearest,
    uniform_cells,
    whole_budget,
)
from lighteditor.gpu.frame import FrameInputs
from lighteditor.gpu.method import Method, MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.resources import GpuResources
from lighteditor.scene.light_table import digest
from lighteditor.scene.model import Scene
from lighteditor.util.background import Latest
from lighteditor.util.recent import Recent

__all__ = ["BOUND_EVALUATIONS", "CALIBRATION_FILE", "CALIBRATION_VERSION",
           "EDITOR_HORIZON_FRAMES", "FALLBACK", "FAMILIES", "FLOAT_MARGIN", "INTERIM_FORWARD_LIGHTS", "PLAIN_COST",
           "PREPARATIONS", "PREPARATION_FALLBACK", "REBUILD_HORIZONS", "UNIFORM_CELLS", "VERTEX_LIGHT_LIMIT",
           "AutoMethod", "Candidate", "Choice", "CostModel", "Prepared", "SceneSample", "Workload", "calibrate",
           "calibration_path", "candidates", "choice_key", "choose", "is_llvmpipe", "load_model",
           "rounds_to_nearest", "save_model", "uniform_cells", "whole_budget"]


def calibrate(ctx: moderngl.Context, renderer_name: str, repetitions: int = 3) -> CostModel:
    """lighteditor.gpu.choosing.calibration.calibrate, imported only by the few commands that calibrate."""
    from lighteditor.gpu.choosing import calibration

    return calibration.calibrate(ctx, renderer_name, repetitions)


def _choose_safely(key: str, scene: Scene, frame: FrameInputs, max_error: float, model: CostModel,
                   lights: int) -> tuple[str, Choice]:
    """choose() in the editor's background worker (plain data: a scene copy, the frame's arrays, the model), with
    the key it is made for: a failure there becomes the interim pick with its reason (the window goes on
    drawing; the status bar and `-v` say why). Any other exception the worker logs and says once."""
    try:
        return key, choose(scene, frame, max_error, model, interactive=True)
    except (ArithmeticError, MemoryError, ValueError) as error:
        method = interim(lights, max_error)
        return key, Choice(method, max_error, 0.0, f"choosing failed ({error}): {method}, the safe choice",
                           calibrated=model.calibrated)


@lru_cache(maxsize=64)
def _options(method: str, camera_relative: bool) -> RenderOptions:
    """A pick's options, parsed once (auto draws with them every frame)."""
    return replace(RenderOptions.parse(method), camera_relative=camera_relative)


def choice_key(scene: Scene, frame: FrameInputs, max_error: float, frames: int | None = None) -> str:
    """What a choice depends on: not where the lights are (moving lights keep the pick), but how many, how
    bright and how far they reach, and the view, the material, the size and the job's frames."""
    return digest(frame.lights.shading(), (frame.size, max_error, scene.camera, scene.material, scene.ground.origin,
                                           scene.ground.size, scene.has_motion, frames))


class AutoMethod(Method):
    """Draws with the pick of choose(). Where this GL has no cached constants it uses FALLBACK's (never a
    stall of seconds in a first render or the editor), unless calibrate_if_missing (the bench) is set."""

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        self.background = False  # the editor: remake the choice off the UI thread, keep drawing the last
        self.calibrate_if_missing = False
        self.horizon: int | None = None  # the job's frames (render sets it); None: a still, or the editor's
        self.adopted = 0  # picks whose preparation drew their first frame (tests)
        self.last_choice: Choice | None = None
        self.fell_back = False  # the last frame drew the safe pick: the picked mesh missed E there
        self._rechecked: tuple[str, bool] | None = None  # a uniform pick's last re-check: (mesh key, passed)
        self._known_keys: Recent[dict[tuple, str]] = Recent()  # _choice_key's: per shading arrays, the rest -> key
        self._key: str | None = None
        self._model: CostModel | None = None
        # The editor's background worker (lighteditor.util.background): the newest choice wins
        self._worker: Latest[tuple[str, Choice]] = Latest("auto")
        self._asked: str | None = None  # the key of the choice asked of the worker last
        self.hold = False  # the editor: a value or the view is being dragged; no new choice until it stops
        self.choosing = False  # a new choice is wanted (held, or worked out): the last pick draws meanwhile

    def forget(self) -> None:
        """Drop the model and the choice: the next frame reads the cache again and chooses afresh."""
        self._model, self.last_choice, self._key, self._asked = None, None, None, None
        self._worker.drop()  # a choice under way was made with what is forgotten
        self._rechecked = None

    def model(self) -> CostModel:
        if self._model is None:
            from lighteditor.gpu.context import renderer_name

            name = renderer_name(self.gpu.ctx)
            self._model = load_model(name)
            if self._model is None and self.calibrate_if_missing:
                self._model = calibrate(self.gpu.ctx, name)
                save_model(self._model)
            elif self._model is None:
                self._model = fallback_model(name)
        return self._model

    def _choice_key(self, scene: Scene, frame: FrameInputs, max_error: float) -> str:
        """choice_key, hashed again only when the lights' shading columns are other arrays (they are read-only:
        the same arrays hold the same values) or the rest differs: a clip's frames asked it every frame."""
        rest = (scene.camera, scene.material, scene.ground, scene.has_motion, frame.size, max_error, self.horizon)
        known = self._known_keys.get(frame.lights.shading(), dict)  # the few last tables': an undo's is among them
        if rest not in known:
            if len(known) >= 8:  # an orbit asks of one table with a new camera every frame
                known.clear()
            known[rest] = choice_key(scene, frame, max_error, self.horizon)
        return known[rest]

    def choice(self, scene: Scene, frame: FrameInputs, max_error: float) -> Choice | None:
        """The pick for this frame; in the background mode None until the first one is ready."""
        key = self._choice_key(scene, frame, max_error)
        if key == self._key and self.last_choice is not None:
            self.choosing = False
            return self.last_choice
        model = self.model()
        if not self.background:
            self.last_choice, self._key = choose(scene, frame, max_error, model, frames=self.horizon), key
            self._adopt(scene, frame, self.last_choice)
            return self.last_choice
        if self._take_pending() == key:
            self.choosing = False
            return self.last_choice
        self.choosing = True
        # The hand stops before the editor chooses: none while a value or the view is dragged (each would be
        # stale a frame later), one when it stops; a key whose choice failed is not asked again.
        if not self.hold and not self._worker.busy and key != self._asked:
            self._asked = key
            self._worker.submit(_choose_safely, key, scene.copy(), frame, max_error, model, len(frame.lights))
        return self.last_choice  # the previous pick until the new one is ready

    @staticmethod
    def interim(lights: int, max_error: float = 1.0) -> str:
        """What draws while the first pick is worked out (lighteditor.gpu.choosing.choice.interim)."""
        return interim(lights, max_error)

    def _adopt(self, scene: Scene, frame: FrameInputs, choice: Choice) -> None:
        """Hand what the choice prepared for its pick to the method that draws it: its first frame uses it."""
        prepared = choice.prepared
        if prepared is None:
            return
        options = _options(prepared.method, True)  # the frame was made camera-relative, as every draw makes it
        if prepared.bins is not None:
            self.methods("culled").adopt(prepared.frame_key, prepared.bins)
        elif prepared.mesh is not None:
            self.methods("vertex").adopt(prepared.mesh, prepared.frame_key, scene, frame, options)
        self.adopted += 1
        self.last_choice = replace(choice, prepared=None)  # handed on: not kept alive twice

    def poll(self) -> str | None:
        """Take a background choice that has finished; the current pick (None while the first is worked out).
        The editor calls it every frame and redraws when the answer changes."""
        self._take_pending()
        return None if self.last_choice is None else self.last_choice.method

    def _take_pending(self) -> str | None:
        """Take a finished background choice (the key it was made for), or None. What it prepared is not adopted:
        it was made for the frame the hand left, and the render draws the next."""
        found = self._worker.poll()
        if found is None:
            return None
        self._key, choice = found
        self.last_choice = replace(choice, prepared=None)
        return self._key

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        choice = self.choice(scene, frame, options.max_error)
        target.use()  # a first calibration drew elsewhere
        target.viewport = (0, 0, *frame.size)
        method = self.interim(len(frame.lights), options.max_error) if choice is None else choice.method
        picked = _options(method, options.camera_relative)
        safe = _options(self.interim(len(frame.lights), options.max_error), options.camera_relative)
        self.fell_back = False
        if choice is not None and uniform_cells(method) and not self._uniform_holds(scene, frame, choice):
            # The lights, the time or the eye moved where the checked uniform mesh misses E: this frame with what
            # is safe, and choose again next frame.
            self._key, self._asked, self.fell_back, picked = None, None, True, safe
        self.methods(picked.method).draw(scene, frame, target, picked)
        if picked.method == "vertex" and picked.max_error > 0.0:
            mesh = self.methods("vertex").last_mesh
            if mesh is not None and not mesh.met:
                # The lights moved where the mesh cannot meet E: this frame again with what is safe, and
                # choose again next frame.
                self._key, self.fell_back = None, True
                self.methods(safe.method).draw(scene, frame, target, safe)

    def _uniform_holds(self, scene: Scene, frame: FrameInputs, choice: Choice) -> bool:
        """Whether the picked uniform mesh's check passes for this frame's lights and eye (checked again only
        when they differ from the choice's or the last re-check's)."""
        from lighteditor.gpu.vertex import frozen_lights, mesh_key
        from lighteditor.maths.adaptive_mesh import check_uniform

        cells, budget = uniform_cells(choice.method), choice.budget
        key = mesh_key(scene, frame, ("cells", cells, budget))
        if key == choice.checked:
            return True
        if self._rechecked is None or self._rechecked[0] != key:
            self._rechecked = (key, check_uniform(scene, frozen_lights(frame), 0.0, cells, budget).met)
        return self._rechecked[1]

    def release(self) -> None:
        self._worker.drop()
        self._worker.join()
