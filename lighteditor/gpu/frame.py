"""Per-frame inputs computed on the CPU in float64 and handed to the GPU as float32.

Camera-relative by default: the eye becomes the GPU's origin, so that a scene a million units from the
world origin keeps float32's precision where the pixels are. The shader is unchanged by this.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from lighteditor.scene.camera import view_projection
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene, normalized


@dataclass(frozen=True, slots=True)
class FrameInputs:
    size: tuple[int, int]
    origin: np.ndarray  # the world point that is (0,0,0) on the GPU
    view_projection: np.ndarray  # 4 x 4, world-minus-origin to clip space
    ground_world: np.ndarray  # 4 x 4, ground-local to world-minus-origin (the tutorial's gWorld)
    eye: np.ndarray  # the camera, relative to origin
    sun_direction: np.ndarray  # unit
    lights: LightTable
    light_positions: np.ndarray  # n x 3, relative to origin
    time: float = 0.0  # what light_positions are for (auto looks a second ahead: how long a mesh holds)


def frame_inputs(scene: Scene, lights: LightTable, size: tuple[int, int], time: float,
                 camera_relative: bool = True) -> FrameInputs:
    eye_world = np.asarray(scene.camera.position, dtype=np.float64)
    origin = eye_world if camera_relative else np.zeros(3)
    ground_world = np.identity(4)
    ground_world[:3, 3] = np.asarray(scene.ground.origin, dtype=np.float64) - origin
    return FrameInputs(
        size=size,
        origin=origin,
        view_projection=view_projection(scene.camera, size, origin),
        ground_world=ground_world,
        eye=eye_world - origin,
        sun_direction=np.asarray(normalized(scene.sun.direction)),
        lights=lights,
        light_positions=lights.positions_at(time) - origin,
        time=time,
    )


def frozen_lights(frame: FrameInputs) -> LightTable:
    """The frame's lights at rest where they are now, in world coordinates (the CPU lighting's input)."""
    lights = frame.lights
    return replace(lights, position=frame.light_positions + frame.origin,
                   motion_amplitude=np.zeros(len(lights)))


def gl_matrix(matrix: np.ndarray) -> bytes:
    """A row-major float64 numpy matrix as the column-major float32 bytes GL expects."""
    return np.ascontiguousarray(matrix.T, dtype=np.float32).tobytes()
