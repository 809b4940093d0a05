"""How many point lights each pixel evaluates under a method, from the data that method draws with.

No GL calls: the culled method's tile lists (culled.frame_bins) and the deferred method's light volumes
(DeferredMethod.light_instances) are computed for the frame as the methods compute them, then counted by
lighteditor.maths.inspection. Forward and vertex evaluate every lit light wherever there is ground; auto counts
as the method it picked.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from lighteditor.gpu.culled import frame_bins
from lighteditor.gpu.deferred import VOLUME_INDICES, VOLUME_VERTICES
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.renderer import Renderer
from lighteditor.maths.inspection import lights_everywhere, volume_coverage
from lighteditor.maths.reference import ground_hits
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene


def lights_per_pixel(renderer: Renderer, scene: Scene, lights: LightTable, size: tuple[int, int],
                     time: float, options: RenderOptions) -> np.ndarray:
    """H x W int32, top row first: the point lights evaluated at each ground pixel (0 off the ground)."""
    return lights_per_pixel_job(renderer, scene, lights, size, time, options)()


def lights_per_pixel_job(renderer: Renderer, scene: Scene, lights: LightTable, size: tuple[int, int],
                         time: float, options: RenderOptions) -> Callable[[], np.ndarray]:
    """lights_per_pixel in two halves: what needs the renderer (auto's pick, the deferred method's volumes), now,
    on the caller's thread; and the counting, returned as a job on plain data for a background worker."""
    if options.method == "auto":  # count what auto drew with: its last pick (forward until it has one)
        choice = renderer.method("auto").last_choice
        picked = RenderOptions.parse("forward" if choice is None else choice.method)
        options = replace(picked, camera_relative=options.camera_relative)
    if options.method == "culled":
        def culled() -> np.ndarray:
            frame = frame_inputs(scene, lights, size, time, options.camera_relative)
            counts = frame_bins(scene, frame, options)[0].lights_per_pixel(size)
            return np.where(ground_hits(scene, size).mask, counts, 0).astype(np.int32)

        return culled
    if options.method == "deferred":
        frame = frame_inputs(scene, lights, size, time, options.camera_relative)
        volumes, full_screen, _, _ = renderer.method("deferred").light_instances(scene, frame, options)
        centres = volumes["sphere"][:, :3].astype(np.float64) + frame.origin
        radii = volumes["sphere"][:, 3].astype(np.float64)

        def deferred() -> np.ndarray:
            covered = volume_coverage(scene, size, centres, radii, VOLUME_VERTICES, VOLUME_INDICES)
            return covered + lights_everywhere(scene, size, full_screen)

        return deferred
    count = len(lights)
    return lambda: lights_everywhere(scene, size, count)
