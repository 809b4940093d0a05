"""auto's choice for a whole job: the candidate whose preparation plus frames x frame time is least from where the
choice stands (what it has prepared is paid), preparing only what can pay for itself.

A job is the frames that the pick will draw: 1 for a still, N for a sequence or a clip, EDITOR_HORIZON_FRAMES in the
editor (a choice there lasts until the view or the lights change). Forward needs no preparation and its frame is
predicted from the light count alone. Every other candidate has a floor, predicted before anything is spent on it
(its preparation at the least it can be, the GPU's share at the least its frame can evaluate: the sun alone, a mesh
as coarse as the foot rule allows). A candidate is prepared (binned, built, checked) only where its floor beats what
the best known so far still costs and, with what was spent preparing the others, its whole job still beats
forward's: so what choosing spends is at most what the pick saves against forward, as predicted when each
preparation was decided. What this choice has prepared (numba's kernels loaded, bins made) is paid whichever is
picked, so candidates are compared on what they still cost from there (_Option.ahead), not on whole jobs. Once
prepared, its frame is predicted from what the preparation found (the lights each pixel evaluates, the mesh's
vertices) and its preparation from the calibrated models (cost_model), never from a clock: the same inputs and
calibration file give the same pick on every run. What was prepared for the pick (culled's bins, the adaptive mesh)
is handed to the render (Choice.prepared), which draws its first frame with it instead of doing the work again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lighteditor.gpu.choosing.cost_model import (
    BINNED,
    BOUND_EVALUATIONS,
    PLAIN_COST,
    CostModel,
    SceneSample,
    Workload,
    binning_features,
    build_features,
    lattice_features,
    uniform_lattice_points,
)
from lighteditor.gpu.choosing.guarantees import (
    VERTEX_LIGHT_LIMIT,
    candidates,
    counted,
    is_llvmpipe,
    rounds_to_nearest,
    uniform_cells,
    whole_budget,
)
from lighteditor.gpu.frame import FrameInputs, frame_inputs, frozen_lights
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.budget import load_kernels, pixel_minimum
from lighteditor.scene.model import Scene

# What choosing may lose against forward's whole job where a preparation does not pay (its candidate fails its
# check or is dearer than its floor): a tenth, unless what the candidate can save at its floor is at least ODDS of
# what it risks. Nothing says beforehand whether a check passes, and a floor is the sun alone where binning finds
# a few lights a pixel (torches over 600 frames: 7.8 ms a frame at its floor, 11.8 once binned, 17 measured), so
# the most it can win must be half as much again as what it can lose.
REGRET = 0.1
ODDS = 1.5
EDITOR_HORIZON_FRAMES = 60  # the frames an editor's choice is weighed over: a second or two of work at a view
INTERIM_FORWARD_LIGHTS = 256  # beyond this, culled draws while the first pick is worked out
# A moving scene's adaptive mesh is re-checked every frame and rebuilt when the check fails: it is checked at these
# (seconds, frames) ahead, and taken to be rebuilt once in the frames of the last that it still meets, else every
# frame.
REBUILD_HORIZONS = ((0.1, 6), (0.5, 30), (1.0, 60))


def interim(lights: int, max_error: float = 1.0) -> str:
    """What draws while the first pick is worked out, and where choosing cannot: forward (exact) for a few hundred
    lights, beyond that culled under the budget (within E too, where forward would take seconds a frame; the budget
    that holds on any GL, since this is also the pick where the GL is unknown)."""
    if lights <= INTERIM_FORWARD_LIGHTS or max_error < 1.0:
        return "forward"
    return RenderOptions.of("culled", budget=whole_budget(max_error, nearest=False)).label()


@dataclass(frozen=True, slots=True)
class Candidate:
    method: str
    predicted_ms: float | None  # a frame's time; None where it does not qualify or was not prepared
    error: str  # why its error is within E, or why it was left out
    prepare_ms: float = 0.0  # its preparation, predicted (or its floor, where it was not prepared)
    job_ms: float | None = None  # preparation + frames x frame, where it was weighed


@dataclass(frozen=True, slots=True)
class Prepared:
    """What the choice prepared for its pick, for the render's first frame (lighteditor.gpu.auto hands it on)."""

    method: str
    frame_key: str  # the frame it was prepared for (culled.bins_key, vertex.mesh_key)
    bins: object = None  # culled: its frame_budget
    mesh: object = None  # the adaptive mesh


@dataclass(frozen=True, slots=True)
class Choice:
    method: str
    max_error: float
    predicted_ms: float  # the pick's frame
    reason: str
    considered: tuple[Candidate, ...] = field(default=())
    calibrated: bool = True  # False: picked with FALLBACK's constants (or without a model: see reason)
    checked: str = ""  # a uniform mesh's pick: the vertex.mesh_key of the frame its check passed for
    budget: float = 0.0  # the budget its guarantee was worked out with (whole_budget)
    frames: int = 1  # the job it was weighed for
    prepared_kinds: tuple[str, ...] = ()  # what choosing prepared, in order ("binning at 16 pixels", ...)
    spent_ms: float = 0.0  # the predicted preparation of the candidates it did not pick
    prepared: Prepared | None = field(default=None, compare=False, repr=False)

    def explain(self) -> str:
        job = "a still" if self.frames == 1 else f"a job of {self.frames} frames"
        lines = [f"auto:max_error={self.max_error:g} picked {self.method} for {job}: {self.reason}",
                 f"  {'candidate':<34} {'prepare':>9} {'a frame':>9} {'whole job':>10}"]
        for c in self.considered:
            frame = "-" if c.predicted_ms is None else f"{c.predicted_ms:.1f} ms"
            job_ms = "-" if c.job_ms is None else f"{c.job_ms:.0f} ms"
            lines.append(f"  {c.method:<34} {c.prepare_ms:>6.0f} ms {frame:>9} {job_ms:>10}  {c.error}")
        prepared = ", ".join(self.prepared_kinds) or "nothing"
        lines.append(f"  prepared while choosing: {prepared}; predicted {self.spent_ms:.0f} ms on candidates not "
                     "picked")
        return "\n".join(lines)


@dataclass(slots=True)
class _Option:
    """A candidate being weighed: its floor until prepared, then its predicted preparation and frame."""

    family: str
    method: str
    why: str
    order: int
    prepare_ms: float = 0.0
    frame_ms: float = math.inf
    note: str = ""
    done: bool = False  # prepared (weighed) or left out
    left_out: str = ""
    prepared: Prepared | None = None

    made: bool = False  # prepared by this choice: its preparation is paid whichever candidate is picked

    def job(self, frames: int) -> float:
        return self.prepare_ms + frames * self.frame_ms

    def ahead(self, frames: int) -> float:
        """What picking it costs from here: its frames, and its preparation unless this choice made it already (a
        sunk cost: binned and then dropped, its bins would be paid for nothing)."""
        return frames * self.frame_ms + (0.0 if self.made else self.prepare_ms)


class _Weighing:
    """One choice's state: the frame's inputs, what has been prepared and paid for, and the options."""

    def __init__(self, scene: Scene, frame: FrameInputs, budget: float, model: CostModel, frames: int,
                 interactive: bool) -> None:
        self.scene, self.frame, self.budget, self.model, self.frames = scene, frame, budget, model, frames
        self.interactive = interactive
        self.moving = scene.has_motion or interactive  # work redone every frame rather than once
        self.sample = SceneSample.of(scene, frame)
        self.n = len(frame.lights)
        self.kernels_paid = False
        self.prepared_kinds: list[str] = []
        self.checked_key = ""
        self.uniform_passed = 0
        self.uniform_failed: tuple[int, float] = (0, 0.0)  # the finest uniform mesh whose check failed, its bound

    def narrow(self, cells: int) -> bool:
        from lighteditor.maths.adaptive_mesh import uniform_narrow

        return uniform_narrow(self.scene, frozen_lights(self.frame), 0.0, cells)

    # --- floors: what a candidate costs at the least, before anything is spent on it -----------------------

    def kernels_ms(self) -> float:
        """numba's kernels, once a process: every candidate but forward needs them, so each one's job counts them
        (all alike), and what choosing spent counts them once, where forward is picked after all. Charged even
        where this process has loaded them already (the editor after its first choice): the pick is a function of
        its inputs and the calibration file, not of what the process did before."""
        return self.model.prepare("kernels")

    def gpu_ms(self, family: str, evaluations: float) -> float:
        return self.model.predict(family, Workload(self.sample.pixels, evaluations))

    def binning_ms(self, family: str) -> float:
        """A culled family's binning (BINNED), predicted."""
        tile, _, kind = BINNED[family]
        return self.model.prepare(kind, binning_features(self.n, self.frame.size, tile))

    def floor(self, option: _Option) -> tuple[float, float]:
        """(preparation, frame) at the least, in ms."""
        pixels = self.sample.pixels
        if option.family in BINNED:
            binning = self.binning_ms(option.family)
            per_frame = binning if self.moving else 0.0
            return self.kernels_ms() + binning, per_frame + self.gpu_ms(option.family, pixels)
        if option.family == "deferred":
            return self.kernels_ms(), self.binning_ms("culled16") + self.gpu_ms("deferred", pixels)
        if option.family == "adaptive":
            from lighteditor.maths.adaptive_mesh import least_leaves

            # the leaves expected of this light count (calibrated), never fewer than the foot rule needs
            leaves = self.expected_leaves(least_leaves)
            build = self.model.prepare("build", build_features(self.n, leaves))
            # moving: its foot rule and lattice re-check every frame (as _adaptive_frame prices them, a lattice
            # point a leaf at the least) and a rebuild once in the longest horizon at the most
            check = (self.model.prepare("feature_rule") + self.model.constants["forward"][2] * 1e-6 * leaves * (
                self.n + 1.0) + build / REBUILD_HORIZONS[-1][1]) if self.moving else 0.0
            return self.kernels_ms() + build, check + self.gpu_ms("adaptive", leaves)
        cells = uniform_cells(option.method)
        check = self.model.prepare("lattice", lattice_features(self.n, uniform_lattice_points(cells)))
        draw = self.gpu_ms("vertex", (cells + 1) ** 2 * (self.n + 1.0))
        return self.kernels_ms() + check, draw + (check if self.moving else 0.0)

    def uniform_expected(self, option: _Option) -> float:
        """The bound a uniform mesh's check is expected to find, from a coarser one's failure: the bound divided
        by the ratio of the cells' areas (an estimate: on the bench's scenes halving the cell divided it by 3.1 to
        3.8, so this expects less than the check finds). 0 where no coarser check has failed."""
        cells, worst = self.uniform_failed
        finer = uniform_cells(option.method)
        return worst * (cells / finer) ** 2 if 0 < cells < finer else 0.0

    def expected_leaves(self, least_leaves: object) -> float:
        """The adaptive mesh's leaves expected of this light count (calibrated), never fewer than the foot rule
        needs at the frame's light positions."""
        least = least_leaves(self.scene, frozen_lights(self.frame))
        return max(float(least), self.model.prepare("leaves", np.array([1.0, self.n])))

    # --- preparing: the real work, priced by the models -------------------------------------------------------

    def prepare(self, option: _Option, best_ahead: float) -> None:
        """Prepare `option`, where it can still beat best_ahead, what the best so far costs from here (a mesh's
        build stops at the leaves it can afford)."""
        option.done = option.made = True
        kernels = self.kernels_ms()
        unpaid = 0.0 if self.kernels_paid else kernels  # what loading numba's kernels still costs this choice
        load_kernels()
        self.kernels_paid = True
        if option.family in BINNED:
            self._culled(option, kernels)
        elif option.family == "deferred":
            self._deferred(option, kernels)
        elif option.family == "adaptive":
            self._adaptive(option, kernels, self.affordable_leaves(unpaid, best_ahead))
        else:
            self._uniform(option, kernels)

    def _culled(self, option: _Option, kernels: float) -> None:
        from lighteditor.gpu.culled import bins_key, frame_budget

        tile, bilinear, _ = BINNED[option.family]
        budget = frame_budget(self.scene, self.frame, self.budget, tile, approximate=True, bilinear=bilinear)
        self.prepared_kinds.append(f"binning at {tile} pixels" + (" with bilinear far lights" if bilinear else ""))
        evaluations, mean, plain_mean = culled_evaluations(budget, self.sample, self.frame.size)
        binning = self.binning_ms(option.family)
        option.prepare_ms = kernels + binning  # done while choosing: the first frame draws with it
        option.frame_ms = self.model.predict(option.family, Workload(self.sample.pixels, evaluations,
                                                                     binning if self.moving else 0.0))
        option.note = (f"about {counted(mean, 'light')} a ground pixel ({plain_mean:.0f} without highlight), "
                       f"binning {binning:.0f} ms {'a frame' if self.moving else 'once'}")
        options = RenderOptions.parse(option.method)
        option.prepared = Prepared(option.method, bins_key(self.scene, self.frame, options), bins=budget)

    def _deferred(self, option: _Option, kernels: float) -> None:
        evaluations, least = deferred_evaluations(self.scene, self.frame, self.sample, self.budget)
        self.prepared_kinds.append("the fewest lights a pixel needs, at sampled points")
        option.prepare_ms = kernels
        option.frame_ms = self.model.predict("deferred", Workload(self.sample.pixels, evaluations,
                                                                  self.binning_ms("culled16")))
        option.note = f"at least {least:.0f} lights a ground pixel"

    def _adaptive(self, option: _Option, kernels: float, cap: int) -> None:
        from lighteditor.gpu.vertex import mesh_key
        from lighteditor.maths.adaptive_mesh import MAX_LEAVES, build_mesh, least_leaves

        if cap < self.expected_leaves(least_leaves):
            option.prepare_ms = kernels + self.model.prepare("build", build_features(self.n, cap))
            option.left_out = (f"not built: it pays for finding out only up to {cap} leaves, fewer than this scene "
                               "is expected to need")
            return
        mesh = build_mesh(self.scene, frozen_lights(self.frame), 0.0, self.budget, max_leaves=cap)
        self.prepared_kinds.append("the adaptive mesh" + ("" if cap == MAX_LEAVES else f" (to {cap} leaves)"))
        build = self.model.prepare("build", build_features(self.n, mesh.leaves))
        option.prepare_ms = kernels + build
        if not mesh.met:
            option.left_out = (f"left out: its mesh cannot meet {self.budget:g} steps within {cap} leaves (its worst "
                               f"triangle's bound is {mesh.worst_steps:.1f})" + (
                                   "" if cap == MAX_LEAVES else ": more would cost more than the best job so far"))
            return
        work, ahead = self._adaptive_frame(mesh, build)
        option.prepare_ms += ahead
        option.frame_ms = self.model.predict("adaptive", work)
        option.note = work.note
        options = RenderOptions.parse(option.method)
        option.prepared = Prepared(option.method, mesh_key(self.scene, self.frame, options.max_error), mesh=mesh)

    def affordable_leaves(self, kernels: float, best_job: float) -> int:
        """The most leaves at which the mesh pays for finding out: its build costs no more than what its job from
        here (numba's load where it is still to pay, the build, the frames, a vertex a leaf about) would save
        against best_job, what the best so far costs from here. The build stops there, so a mesh that cannot win
        loses at most what one that could would have saved."""
        from lighteditor.maths.adaptive_mesh import MAX_LEAVES

        def job(leaves: int) -> float:  # the build at risk twice (lost if it fails), numba's load once
            build = self.model.prepare("build", build_features(self.n, leaves))
            return kernels + 2.0 * build + self.frames * (self.gpu_ms("adaptive", leaves) + moving(leaves, build))

        def moving(leaves: int, build: float) -> float:
            """A moving mesh's least work a frame, as its floor counts it: the re-check, a rebuild once in the
            longest horizon."""
            if not self.moving:
                return 0.0
            return (self.model.prepare("feature_rule") + self.model.constants["forward"][2] * 1e-6 * leaves * (
                self.n + 1.0) + build / REBUILD_HORIZONS[-1][1])

        low, high = 1, MAX_LEAVES
        if job(high) < best_job:
            return high
        while high - low > 1:
            middle = (low + high) // 2
            low, high = (middle, high) if job(middle) < best_job else (low, middle)
        return low

    def _adaptive_frame(self, mesh: object, build_ms: float) -> tuple[Workload, float]:
        """The adaptive mesh's frame: drawing it (its vertices read their light), and where the lights move or the
        view changes (the editor) its re-check every frame (lighteditor.gpu.mesh_check: the lattice's light and the
        triangles' bounds on the GPU, at forward's cost per evaluation, PLAIN_COST of it for a material without a
        highlight, BOUND_EVALUATIONS a triangle; the foot rule on the CPU) and a rebuild when it fails: once in as
        many frames as it still holds for, looking REBUILD_HORIZONS ahead. Also what looking ahead costs."""
        from lighteditor.gpu.mesh_check import Lattice, moving
        from lighteditor.maths.adaptive_mesh import holds_for

        pixels = self.sample.pixels
        if not self.moving:
            return Workload(pixels, mesh.vertex_count, 0.0, f"{mesh.vertex_count} vertices, built once"), 0.0
        frame, scene = self.frame, self.scene
        lattice = Lattice.of(mesh, scene.ground.size)
        rows = moving(frame.lights)
        highlight = 1.0 if scene.material.has_highlight else PLAIN_COST
        evaluated = self.n * highlight + 1.0 if self.interactive else float(rows.sum()) * highlight
        check_ms = self.model.prepare("feature_rule") + self.model.constants["forward"][2] * 1e-6 * (
            len(lattice.local) * evaluated + len(mesh.triangles) * BOUND_EVALUATIONS)
        every, ahead = 1, 0.0
        horizons = REBUILD_HORIZONS if scene.has_motion else ()  # the editor's still lights: only the view moves
        if not scene.has_motion:
            every = REBUILD_HORIZONS[-1][1]
        for seconds, frames in horizons:
            later = frozen_lights(frame_inputs(scene, frame.lights, frame.size, frame.time + seconds))
            ahead += self.model.prepare("lattice", lattice_features(self.n, len(lattice.local)))
            if not holds_for(scene, later, mesh, self.budget):
                break
            every = frames
        rebuilt = (f"rebuilt about once in {every} frames ({build_ms:.0f} ms)" if every > 1
                   else f"rebuilt every frame ({build_ms:.0f} ms): it no longer holds {REBUILD_HORIZONS[0][0]:g} s "
                        "later")
        return Workload(pixels, mesh.vertex_count, check_ms + build_ms / every,
                        f"{mesh.vertex_count} vertices, {len(lattice.local)} lattice points re-checked every frame "
                        f"({check_ms:.1f} ms), {rebuilt}"), ahead

    def _uniform(self, option: _Option, kernels: float) -> None:
        from lighteditor.gpu.vertex import mesh_key
        from lighteditor.maths.adaptive_mesh import UniformChecker

        cells = uniform_cells(option.method)
        # its own lattice (what the model prices): the coarsest that passes is the pick, finer ones are not checked
        check = UniformChecker(self.scene, frozen_lights(self.frame), 0.0, cells).check(cells, self.budget)
        self.prepared_kinds.append(f"the check of {cells} x {cells} cells")
        check_ms = self.model.prepare("lattice", lattice_features(self.n, uniform_lattice_points(cells)))
        option.prepare_ms = kernels + check_ms  # a moving scene's first frame uses this check too
        if not check.met:
            failed = ("a cell holding a light's foot or highlight is wider than the light is high" if check.narrow
                      else f"its worst drawn triangle's bound is {check.worst_steps:.2f} steps")
            option.left_out = f"left out: {failed} (over {self.budget:g})"
            if not check.narrow:
                self.uniform_failed = max(self.uniform_failed, (cells, check.worst_steps))
            return
        self.uniform_passed = cells
        self.checked_key = mesh_key(self.scene, self.frame, ("cells", cells, self.budget))
        option.frame_ms = self.model.predict("vertex", Workload(self.sample.pixels, (cells + 1) ** 2 * (self.n + 1.0),
                                                                check_ms if self.moving else 0.0))
        when = f"re-checked every frame ({check_ms:.0f} ms)" if self.moving else f"checked once ({check_ms:.0f} ms)"
        option.why = f"{option.why}: worst {check.worst_steps:.2f}; {(cells + 1) ** 2} vertices, {when}"


def culled_evaluations(budget: object, sample: SceneSample, size: tuple[int, int]) -> tuple[float, float, float]:
    """culled's evaluations a frame from its bins (budget: a BudgetBins), in evaluations with the highlight's cost,
    sun included; and the mean lights a ground pixel evaluates, and of those without their highlight."""
    if len(sample.rows):
        per_pixel = budget.bins.lights_per_pixel(size)[sample.rows, sample.columns]
        plain = budget.bins.plain_per_pixel(size)[sample.rows, sample.columns]
    else:
        per_pixel = plain = np.zeros(1)
    mean, plain_mean = float(per_pixel.mean()), float(plain.mean())
    return sample.pixels * (mean - (1.0 - PLAIN_COST) * plain_mean + 1.0), mean, plain_mean


def deferred_evaluations(scene: Scene, frame: FrameInputs, sample: SceneSample, budget: float) -> tuple[float, float]:
    """Deferred skips what it leaves out (its budget has no far-light term): each pixel evaluates at least the
    fewest lights skipping allows there (sampled). Its evaluations a frame, sun included, and that mean."""
    from lighteditor.gpu.culled import bound_inputs  # here: a still drawn with forward needs none of culled

    least = 0.0
    if len(frame.lights) and len(sample.points):
        least = float(pixel_minimum(bound_inputs(scene, frame), sample.points, budget).mean())
    return sample.pixels * (least + 1.0), least


def choose(scene: Scene, frame: FrameInputs, max_error: float, model: CostModel, interactive: bool = False,
           frames: int | None = None) -> Choice:
    """The candidate whose error is within max_error with the least predicted cost from here: frames x frame, and its
    preparation unless this choice made it already (module docstring). frames: the job's length (1 for a still;
    None: 1, or EDITOR_HORIZON_FRAMES when interactive). interactive (the editor): the view and the lights change
    under the user's hand, so a mesh's re-check counts every frame, moving lights or not."""
    frames = max(1, frames if frames is not None else EDITOR_HORIZON_FRAMES if interactive else 1)
    nearest = rounds_to_nearest(model.renderer)
    options = candidates(max_error, nearest)
    if len(options) == 1:
        _, method, why = options[0]
        return Choice(method, max_error, 0.0, why, (Candidate(method, None, why),), frames=frames)
    if not model.calibrated and not is_llvmpipe(model.renderer):
        # FALLBACK's constants are llvmpipe's: on another GL they would weigh CPU binning against a far faster GPU
        method = interim(len(frame.lights), max_error)
        why = (f"not calibrated on this GL ({model.renderer}): {method}, the safe choice for "
               f"{len(frame.lights)} lights; `lighteditor bench --calibrate` measures this GL")
        return Choice(method, max_error, 0.0, why, (Candidate(method, None, why),), calibrated=False, frames=frames)
    at_once = _forward_at_once(options, frame, max_error, model, frames)
    if at_once is not None:
        return at_once
    weighing = _Weighing(scene, frame, whole_budget(max_error, nearest), model, frames, interactive)
    return _weigh(weighing, [_Option(f, m, w, i) for i, (f, m, w) in enumerate(options)], max_error)


def _forward_at_once(options: list[tuple[str, str, str]], frame: FrameInputs, max_error: float, model: CostModel,
                     frames: int) -> Choice | None:
    """forward, without sampling the ground, where its whole job is less than numba's kernels alone even if the
    ground filled the frame: every other candidate needs the kernels, so _weigh would pick forward too (it stops
    once no candidate's floor is below forward's job). A still of a few lights: the choice costs a tenth of a
    millisecond instead of a millisecond (the ground sample is most of it)."""
    n = len(frame.lights)
    pixels = float(frame.size[0] * frame.size[1])
    upper = model.predict("forward", Workload(pixels, pixels * (n + 1.0)))  # the constants are >= 0 (fit)
    kernels = model.prepare("kernels")
    if frames * upper > kernels:
        return None
    _, method, why = options[0]
    left_out = (f"not prepared: its whole job is at least {kernels:.0f} ms (numba's kernels alone) against "
                f"{method}'s {frames * upper:.0f} ms at the most")
    considered = (Candidate(method, upper, f"{why}; {counted(n, 'light')} at every ground pixel", 0.0, frames * upper),
                  *(Candidate(m, None, left_out, kernels) for _, m, _ in options[1:]))
    job = "" if frames == 1 else f", {frames * upper:.0f} ms for {frames} frames"
    reason = (f"{why}; predicted at most {upper:.1f} ms a frame{job} ({n} lights, the whole frame taken as ground): "
              f"less than numba's kernels ({kernels:.0f} ms), which every other candidate needs")
    if not model.calibrated:
        reason += "; default constants: `lighteditor bench --calibrate` measures this GL"
    return Choice(method, max_error, upper, reason, considered, model.calibrated, "", 0.0, frames)


def _weigh(w: _Weighing, options: list[_Option], max_error: float) -> Choice:
    n = w.n
    forward = options[0]
    forward.frame_ms = w.model.predict("forward", Workload(w.sample.pixels, w.sample.pixels * (n + 1.0)))
    forward.note, forward.done = f"{counted(n, 'light')} at every ground pixel", True
    for option in options[1:]:
        if option.family in ("adaptive", "vertex") and not 0 < n <= VERTEX_LIGHT_LIMIT:
            option.done = True
            option.left_out = (f"left out: {n} lights (the CPU {'builds' if option.family == 'adaptive' else 'checks'}"
                               f" its mesh; at most {VERTEX_LIGHT_LIMIT})")
    best, forward_job, spent = forward, forward.job(w.frames), 0.0  # spent: the losers' own work, kernels apart
    while True:
        waiting = [o for o in options if not o.done]
        if not waiting:
            break
        floors = {id(o): w.floor(o) for o in waiting}
        option = min(waiting, key=lambda o: (floors[id(o)][0] + w.frames * floors[id(o)][1], o.order))
        prepare, frame = floors[id(option)]
        floor_job = prepare + w.frames * frame
        # from here: numba's kernels, once loaded by this choice, are paid whichever is picked
        floor_ahead = floor_job - (w.kernels_ms() if w.kernels_paid else 0.0)
        best_ahead = best.ahead(w.frames)
        if w.uniform_passed and option.family == "vertex":
            option.done, option.left_out = True, f"not checked: cells={w.uniform_passed} passed, and finer costs more"
            continue
        if option.family == "vertex" and (expected := w.uniform_expected(option)) > w.budget:
            option.done = True
            option.left_out = (f"not checked: cells={w.uniform_failed[0]} failed at {w.uniform_failed[1]:.2f} steps, "
                               f"and the bound is expected to fall as the cell's area: to about {expected:.2f} here")
            continue
        risked = spent + prepare - w.kernels_ms() + (0.0 if w.kernels_paid else w.kernels_ms())
        if risked > REGRET * forward_job and best_ahead - floor_ahead < ODDS * risked \
                and floor_ahead < best_ahead and spent + floor_job < forward_job:
            option.done, option.prepare_ms = True, prepare  # too much at stake for what it can save: this one only
            option.left_out = (f"not prepared: {risked:.0f} ms at stake (its preparation, with what choosing spent) "
                               f"to save at most {best_ahead - floor_ahead:.0f} ms against {best.method}'s "
                               f"{best_ahead:.0f} ms" + (" from here" if w.kernels_paid else ""))
            continue
        if floor_ahead >= best_ahead or spent + floor_job >= forward_job:
            # Every candidate still waiting costs at least as much: none is prepared.
            paid = w.kernels_ms() if w.kernels_paid else 0.0  # numba's kernels, loaded: paid whichever is picked
            for o in waiting:
                o_prepare, o_frame = floors[id(o)]
                o.done, o.prepare_ms = True, o_prepare
                o.left_out = (f"not prepared: its whole job is at least {o_prepare + w.frames * o_frame:.0f} ms "
                              f"({o_prepare:.0f} ms to prepare, {o_frame:.1f} ms a frame) against {best.method}'s "
                              f"{best.job(w.frames):.0f} ms")
                if paid or best.made:
                    o.left_out += (f"; from here {o_prepare - paid + w.frames * o_frame:.0f} ms against "
                                   f"{best_ahead:.0f} ms")
            break
        if option.family == "vertex" and w.narrow(uniform_cells(option.method)):
            option.done = True  # the foot rule fails it whatever its check would find: nothing spent
            option.left_out = ("left out before its check: a cell holding a light's foot or highlight is wider than "
                               "the light is high")
            continue
        w.prepare(option, best_ahead)
        if not option.left_out and option.ahead(w.frames) < best.ahead(w.frames):
            spent += best.prepare_ms - w.kernels_ms() if best is not forward else 0.0
            best = option
        else:
            spent += option.prepare_ms - w.kernels_ms()
    if best is forward and w.kernels_paid:
        spent += w.kernels_ms()
    considered = tuple(_candidate(o, w.frames) for o in options)
    others = sorted(o.ahead(w.frames) for o in options if not o.left_out and o is not best)
    margin = f"; next {others[0]:.0f} ms from here" if others and w.kernels_paid else (
        f"; next {others[0]:.0f} ms" if others else "")
    job = "" if w.frames == 1 else f", {best.job(w.frames):.0f} ms for {w.frames} frames"
    reason = (f"{best.why}; predicted {best.frame_ms:.1f} ms a frame{job}{margin} ({n} lights, "
              f"{w.sample.pixels / 1e3:.0f}k ground pixels)")
    if best.job(w.frames) > forward_job:
        reason += (f"; its preparation, made while choosing, is paid whichever is picked: from here "
                   f"{best.ahead(w.frames):.0f} ms against forward's {forward_job:.0f} ms")
    if not w.model.calibrated:
        reason += "; default constants: `lighteditor bench --calibrate` measures this GL"
    return Choice(best.method, max_error, best.frame_ms, reason, considered, w.model.calibrated,
                  w.checked_key if uniform_cells(best.method) else "", w.budget, w.frames, tuple(w.prepared_kinds),
                  spent, best.prepared)


def _candidate(option: _Option, frames: int) -> Candidate:
    if option.left_out:
        return Candidate(option.method, None, option.left_out, option.prepare_ms)
    why = f"{option.why}; {option.note}" if option.note else option.why
    return Candidate(option.method, option.frame_ms, why, option.prepare_ms, option.job(frames))

