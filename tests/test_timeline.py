"""Which times a clip shows, and the period of a scene's motion (no GL)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from scene_edits import with_light

from lighteditor.output.timeline import LoopError, motion_period, timeline
from lighteditor.scene.model import Motion, PointLight, Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir


def scene_with_speeds(*speeds: float) -> Scene:
    lights = [PointLight(f"l{i}", motion=Motion((0, 0, 1), 1.0, speed, 0.3 * i)) for i, speed in enumerate(speeds)]
    return Scene(point_lights=lights)


def test_the_tutorials_chase_repeats_every_2pi_over_0342():
    assert motion_period(load_preset(presets_dir() / "tutorial20.json")) == pytest.approx(2 * math.pi / 0.342)


def test_shipped_presets_with_one_speed():
    assert motion_period(load_preset(presets_dir() / "grid64.json")) == pytest.approx(2 * math.pi / 1.5)
    assert motion_period(load_preset(presets_dir() / "torches.json")) == pytest.approx(2 * math.pi / 9)


def test_commensurate_speeds_share_the_longer_common_period():
    # 1 and 1.5 rad/s: back together after 2 and 3 of their periods, 4*pi seconds.
    assert motion_period(scene_with_speeds(1.0, 1.5)) == pytest.approx(4 * math.pi)
    assert motion_period(scene_with_speeds(-2.0, 2.0)) == pytest.approx(math.pi)  # direction does not matter


def test_still_and_muted_lights_do_not_count():
    scene = scene_with_speeds(2.0, math.sqrt(2))
    scene = with_light(scene, 1, enabled=False)
    scene = replace(scene, point_lights=[*scene.point_lights, PointLight("still", motion=Motion((0, 1, 0), 0.0, 5.0,
                                                                                              0.0))])
    assert motion_period(scene) == pytest.approx(math.pi)


def test_speeds_without_a_common_period_say_which_lights():
    with pytest.raises(LoopError, match=r"share no period.*'l0'.*'l1'"):
        motion_period(scene_with_speeds(1.0, math.sqrt(2)))


def test_a_still_scene_cannot_loop():
    with pytest.raises(LoopError, match="nothing in the scene moves"):
        motion_period(Scene(point_lights=[PointLight()]))


def test_a_loop_divides_one_period_into_whole_frames():
    scene = load_preset(presets_dir() / "tutorial20.json")
    period = 2 * math.pi / 0.342
    frames = timeline(scene, fps=60, loop=True)
    assert frames.count == round(period * 60) == 1102
    assert frames.time(frames.count) == pytest.approx(period)  # frame N would be frame 0 again
    assert abs(frames.step - 1 / 60) < 0.5 / 60 / frames.count


def test_duration_and_frames():
    scene = Scene()
    assert timeline(scene, fps=24, duration=2.5).count == 60
    assert timeline(scene, fps=10, start=1.0, frames=3).times() == pytest.approx([1.0, 1.1, 1.2])
    assert timeline(scene, fps=10).count == 1
    with pytest.raises(ValueError, match="--duration"):
        timeline(scene, fps=10, duration=0)
