"""What a candidate costs: a frame, from ms = a + b * ground pixels + c * evaluations (millions) per family, and its
preparation (binning, a mesh's build, a mesh's check, numba's kernels), each from a linear model of what it works
on. Both are calibrated on this GL (lighteditor.gpu.choosing.calibration), cached per GL renderer string in the
config folder; a GL without a calibration uses FALLBACK's and PREPARATION_FALLBACK's (this project's machine's).

Nothing here is timed: a choice made from these is a function of the scene, view, size, frame count, E and the
calibration file alone, the same on every run whatever else the machine is doing.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from lighteditor.gpu.frame import FrameInputs
from lighteditor.maths.reference import ground_hits
from lighteditor.scene.model import Scene
from lighteditor.util.atomic import write_atomically
from lighteditor.util.config import config_dir

CALIBRATION_FILE = "auto-calibration.json"
# 6: preparations are predicted from calibrated models, no longer timed while choosing; 7: culled with bilinear far
# lights is a candidate (family bilinear16, preparation binning_bilinear16)
CALIBRATION_VERSION = 7
FAMILIES = ("forward", "culled16", "culled32", "bilinear16", "deferred", "vertex", "adaptive")
# The culled families: their binning's tile, whether it has bilinear far lights, and its preparation's model
BINNED = {"culled16": (16, False, "binning16"), "culled32": (32, False, "binning32"),
          "bilinear16": (16, True, "binning_bilinear16")}
# What each preparation's model takes (a constant first): kernels, numba's import and its cached kernels' load
# (once a process); binning, a frame's binning at a tile size (lights, lights x tiles; binning_bilinear16 with
# bilinear far lights, which weighs each pair's curvature too); build, the adaptive mesh
# (leaves, lights x leaves); lattice, the float64 light and its bound at a mesh's lattice points (a uniform mesh's
# check, a moving mesh's look ahead: lights x points); feature_rule, the adaptive mesh's foot rule in a re-check.
# leaves (a count, not ms): the adaptive mesh's leaves expected for a light count, to price its build before it.
PREPARATIONS = {"kernels": 1, "binning16": 3, "binning32": 3, "binning_bilinear16": 3, "build": 3, "lattice": 2,
                "feature_rule": 1, "leaves": 2}
SAMPLE_SIZE = (96, 54)  # where the ground's coverage and the per-pixel work are sampled
SAMPLE_POINTS = 96
# What culled's evaluation of a light without its highlight costs against one with it (lighting.fs's WithSpecular
# false: no reflection, normalisations or pow; measured on llvmpipe at field-1024, 1280x720); the mesh re-check's
# lattice passes evaluate so for a material without a highlight (0.70 of the pass measured on random-2).
PLAIN_COST = 0.7
# What lattice_bounds.fs costs a triangle, in forward's evaluations (llvmpipe: 50 to 95 ns a triangle against
# about 8 ns an evaluation, on random-1, random-2 and studio's meshes).
BOUND_EVALUATIONS = 12


@dataclass(frozen=True, slots=True)
class Workload:
    """What one candidate's frame costs at this scene, view and size."""

    pixels: float  # ground pixels at the output size
    evaluations: float  # light evaluations a frame does: per ground pixel (per vertex for vertex), sun included
    cpu_ms: float = 0.0  # CPU work a frame does before drawing, predicted (culled's binning; a moving mesh's check)
    note: str = ""  # what auto says of it


@dataclass(frozen=True, slots=True)
class SceneSample:
    """The ground's coverage at the output size and sampled ground points (frame coordinates, pixel positions)."""

    pixels: float
    points: np.ndarray  # k x 3
    columns: np.ndarray  # k: the output pixel each point stands for
    rows: np.ndarray  # k, top row first

    @classmethod
    def of(cls, scene: Scene, frame: FrameInputs) -> SceneSample:
        hits = ground_hits(scene, SAMPLE_SIZE)
        pixels = float(hits.mask.mean() * frame.size[0] * frame.size[1])
        ys, xs = np.nonzero(hits.mask)
        pick = np.linspace(0, len(ys) - 1, min(SAMPLE_POINTS, len(ys))).astype(int) if len(ys) else ys
        scale_x, scale_y = frame.size[0] / SAMPLE_SIZE[0], frame.size[1] / SAMPLE_SIZE[1]
        columns = np.minimum(((xs[pick] + 0.5) * scale_x).astype(int), frame.size[0] - 1)
        rows = np.minimum(((ys[pick] + 0.5) * scale_y).astype(int), frame.size[1] - 1)
        return cls(pixels, hits.points[pick] - frame.origin, columns, rows)


def features(workload: Workload) -> np.ndarray:
    """The frame model's inputs (a constant first), in millions so that the constants read as ms per million."""
    return np.array([1.0, workload.pixels * 1e-6, workload.evaluations * 1e-6])


def tiles(size: tuple[int, int], tile: int) -> int:
    return math.ceil(size[0] / tile) * math.ceil(size[1] / tile)


def binning_features(lights: int, size: tuple[int, int], tile: int) -> np.ndarray:
    return np.array([1.0, lights * 1e-3, lights * tiles(size, tile) * 1e-6])


def build_features(lights: int, leaves: float) -> np.ndarray:
    # a leaf costs its bound's work whatever the lights, and each light's evaluation at its lattice on top
    return np.array([1.0, leaves * 1e-3, (lights + 1.0) * leaves * 1e-6])


def lattice_features(lights: int, points: float) -> np.ndarray:
    return np.array([1.0, (lights + 1.0) * points * 1e-6])


def uniform_lattice_points(cells: int) -> int:
    """The points a uniform mesh's check evaluates: its order-3 lattice over cells x cells (adaptive_mesh.LATTICE)."""
    return (3 * cells + 1) ** 2


@dataclass(slots=True)
class CostModel:
    renderer: str
    constants: dict[str, list[float]]  # per family: the frame's GPU share (features())
    seconds: float = 0.0  # what the calibration took
    calibrated: bool = True  # False: FALLBACK's constants, not this GL's
    preparation: dict[str, list[float]] = field(
        default_factory=lambda: {k: list(v) for k, v in PREPARATION_FALLBACK.items()})
    # from a calibration: each model's worst relative miss on the cases it was fitted to (not saved)
    misses: dict[str, float] = field(default_factory=dict, compare=False)

    def copy(self) -> CostModel:
        """A copy whose tables can be changed without changing this one (a deepcopy cost a still 0.25 ms)."""
        return replace(self, constants={k: list(v) for k, v in self.constants.items()},
                       preparation={k: list(v) for k, v in self.preparation.items()}, misses=dict(self.misses))

    def predict(self, family: str, workload: Workload) -> float:
        """The frame's time: its CPU work plus the GPU's share from this family's constants."""
        return max(workload.cpu_ms + float(np.dot(self.constants[family], features(workload))), 0.01)

    def prepare(self, kind: str, inputs: np.ndarray | None = None) -> float:
        """A preparation's predicted ms (PREPARATIONS says what `inputs` holds; None for a constant's)."""
        values = np.ones(1) if inputs is None else inputs
        return max(float(np.dot(self.preparation[kind], values)), 0.0)


def worst_miss(rows: list[tuple[np.ndarray, float]], coefficients: list[float]) -> float:
    """The fitted model's worst relative miss, |predicted - measured| / measured, over the rows it was fitted to."""
    return max((abs(float(np.dot(coefficients, x)) - ms) / max(ms, 0.05) for x, ms in rows), default=0.0)


def fit(rows: list[tuple[np.ndarray, float]]) -> list[float]:
    """Least squares of the relative error (a choice compares ratios), every constant >= 0: a negative one is
    dropped and the rest refitted."""
    x = np.array([r[0] for r in rows], dtype=float)
    y = np.array([max(r[1], 0.05) for r in rows])
    x, y = x / y[:, None], np.ones(len(y))
    active = np.ones(x.shape[1], dtype=bool) & (np.abs(x).max(axis=0) > 0)
    coefficients = np.zeros(x.shape[1])
    while active.any():
        solution, *_ = np.linalg.lstsq(x[:, active], y, rcond=None)
        if (solution >= 0).all():
            coefficients[active] = solution
            break
        active[np.flatnonzero(active)[np.argmin(solution)]] = False
    return coefficients.tolist()


# One calibration of llvmpipe (LLVM 15, Mesa 22.3.6) on this project's quiet 2-core machine (`bench --calibrate`,
# 2026-12-25): what auto uses on a GL it has not calibrated (calibrating takes seconds of rendering and would stall
# a first render or the window).
FALLBACK = {"forward": [0.4705, 4.603, 5.917], "culled16": [1.457, 33.85, 6.425],
            "culled32": [1.299, 29.56, 5.857], "bilinear16": [1.365, 40.9, 6.932],
            "deferred": [0.6525, 0, 136.1], "vertex": [0.531, 5.985, 36.94],
            "adaptive": [0.2182, 4.385, 410.7]}
PREPARATION_FALLBACK = {"kernels": [1548], "binning16": [0.7633, 2.981, 15.65],
                        "binning32": [0.3729, 0, 63.87], "binning_bilinear16": [1.105, 6.529, 19],
                        "build": [231.4, 35.16, 2213], "lattice": [1.358, 120.5],
                        "feature_rule": [0.05567], "leaves": [402, 190.5]}


def calibration_path(create: bool = True) -> Path:
    """The calibration file's path; its folder made where create (the writer), not for a reader."""
    return config_dir(create) / CALIBRATION_FILE


def load_model(renderer_name: str) -> CostModel | None:
    """The cached constants for this GL renderer, or None (missing, damaged, older or another GL's). The file is
    read once a process while it does not change (each new renderer's auto asks: a bench's, the editor's)."""
    path = calibration_path(create=False)
    try:
        status = path.stat()
    except OSError:
        return None
    # save_model replaces the file (a new inode, most often) and changes its time: either tells a new file
    model = _read_model(path, (status.st_ino, status.st_mtime_ns, status.st_size), renderer_name)
    return None if model is None else model.copy()  # the caller's to change


@lru_cache(maxsize=8)
def _read_model(path: Path, _version: tuple[int, int, int], renderer_name: str) -> CostModel | None:
    try:
        data = json.loads(path.read_text())
        entry = data["renderers"][renderer_name]
        if data.get("version") != CALIBRATION_VERSION or set(entry["constants"]) != set(FAMILIES) \
                or set(entry["preparation"]) != set(PREPARATIONS):
            return None
        preparation = {k: [float(v) for v in entry["preparation"][k]] for k in PREPARATIONS}
        constants = {k: [float(v) for v in entry["constants"][k]] for k in FAMILIES}
        if any(len(preparation[k]) != n for k, n in PREPARATIONS.items()) or any(
                len(v) != 3 for v in constants.values()):
            return None
        values = [v for table in (preparation, constants) for row in table.values() for v in row]
        if not all(math.isfinite(v) and v >= 0.0 for v in values):  # json reads NaN and Infinity: a damaged file
            return None
        return CostModel(renderer_name, constants, float(entry.get("seconds", 0.0)), preparation=preparation)
    except (OSError, ValueError, KeyError, TypeError):
        return None


def save_model(model: CostModel) -> None:
    path = calibration_path()
    try:
        data = json.loads(path.read_text())
        if data.get("version") != CALIBRATION_VERSION:
            raise ValueError
    except (OSError, ValueError):
        data = {"version": CALIBRATION_VERSION, "renderers": {}}
    data["renderers"][model.renderer] = {"constants": model.constants, "preparation": model.preparation,
                                         "seconds": round(model.seconds, 2)}
    write_atomically(path, (json.dumps(data, indent=2) + "\n").encode())


def fallback_model(renderer_name: str) -> CostModel:
    return CostModel(renderer_name, {k: list(v) for k, v in FALLBACK.items()}, calibrated=False)
