"""Which scene times a clip or a frame sequence shows, and the period of a scene's motion (no GL).

A motion moves a light by cos(speed * t + phase), so it repeats every 2*pi/|speed| seconds. A scene
loops when one duration is a whole number of every motion's periods; `motion_period` finds the
shortest such duration (the common period), or says why there is none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from lighteditor.scene.model import Scene

# Speeds whose ratio is a fraction with a denominator up to this share a period (1.5 and 0.5 rad/s do);
# beyond it the common period would be so long that no user means it.
MAX_RATIO_DENOMINATOR = 64
# How close a speed ratio must be to that fraction: float noise in a preset, not a real mismatch.
RATIO_TOLERANCE = 1e-9


class LoopError(ValueError):
    """The scene's motion has no period a clip could loop on; str() is one line for the user."""


@dataclass(frozen=True, slots=True)
class Timeline:
    """Frame i shows the scene at start + i * step seconds; the clip plays at fps frames per second."""

    start: float
    step: float
    count: int
    fps: float

    def time(self, index: int) -> float:
        return self.start + index * self.step

    def times(self) -> list[float]:
        return [self.time(i) for i in range(self.count)]


def motion_period(scene: Scene) -> float:
    """The shortest duration after which every light is back where it started, in seconds.

    Lights without motion, or with speed or amplitude 0, stand still and do not constrain it.
    Raises LoopError when nothing moves or when the motions share no period.
    """
    moving = [(light.name, abs(light.motion.speed)) for light in scene.point_lights
              if light.enabled and light.motion is not None and light.motion.speed != 0
              and light.motion.amplitude != 0]
    if not moving:
        raise LoopError("--loop: nothing in the scene moves, so there is no period to loop over")
    reference_name, reference_speed = moving[0]
    multiple = 1  # the period is `multiple` periods of the reference light
    for name, speed in moving[1:]:
        ratio = speed / reference_speed
        fraction = Fraction(ratio).limit_denominator(MAX_RATIO_DENOMINATOR)
        if abs(float(fraction) - ratio) > RATIO_TOLERANCE * ratio:
            raise LoopError(
                f"--loop: the motions share no period: {reference_name!r} repeats every "
                f"{_describe_period(reference_speed)}, {name!r} every {_describe_period(speed)}; "
                "use --frames or --duration instead")
        multiple = math.lcm(multiple, fraction.denominator)
    return multiple * 2 * math.pi / reference_speed


def _describe_period(speed: float) -> str:
    return f"2*pi/{speed:g} = {2 * math.pi / speed:.4g} s"


def timeline(scene: Scene, fps: float, start: float = 0.0, frames: int | None = None,
             duration: float | None = None, loop: bool = False) -> Timeline:
    """The frames asked for by one of --frames, --duration or --loop (none: a single frame at `start`).

    A loop divides one period into N = round(period * fps) equal steps, so frame N would be frame 0
    again and the clip repeats without a jump; the step differs from 1/fps by less than half a frame
    over the whole period.
    """
    if fps <= 0 or not math.isfinite(fps):
        raise ValueError(f"fps must be a finite number > 0, got {fps}")
    if loop:
        period = motion_period(scene)
        count = max(1, round(period * fps))
        return Timeline(start, period / count, count, fps)
    if duration is not None:
        if duration <= 0 or not math.isfinite(duration):
            raise ValueError(f"--duration must be > 0 seconds, got {duration}")
        return Timeline(start, 1.0 / fps, max(1, round(duration * fps)), fps)
    return Timeline(start, 1.0 / fps, frames or 1, fps)
