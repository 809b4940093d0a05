"""The viewport: the camera's zoom and saved view, and the radius rings and their labels."""

from __future__ import annotations

import math

import pytest
from gui_steps import pause


def test_zoom_stops_at_a_sane_distance_and_save_camera_stores_it(editor, drive):
    from lighteditor.editor.camera_control import zoom_limits

    app = editor("tutorial20-elevated.json")
    state = app.state

    def distance(camera):
        return math.dist(camera.position, camera.target)

    def test(ctx):
        pause(ctx)
        state.selected = None
        nearest, farthest = zoom_limits(state.scene)
        ctx.mouse_move("**/canvas")
        for _ in range(6):
            ctx.mouse_wheel_y(-10)  # 60 steps out: 1.5e15 units away before
        assert distance(state.view_camera) == pytest.approx(farthest)
        ctx.item_click("**/Save camera")
        assert distance(state.scene.camera) <= farthest * (1 + 1e-9)
        ctx.mouse_move("**/canvas")
        for _ in range(20):
            ctx.mouse_wheel_y(10)
        assert distance(state.view_camera) == pytest.approx(nearest)

    drive(app, test)


def test_the_radius_rings_say_what_they_mark(editor, drive):
    from lighteditor.scene.falloff import STEP_8BIT, VISIBLE_SHARE, light_radius, share_radius

    app = editor("torches.json")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        state.selected = 0
        ctx.yield_(3)
        kept["labels"] = list(app.viewport.ring_labels)

    drive(app, test)
    light, material = state.scene.point_lights[0], state.scene.material
    reach, pool = light_radius(light, material, STEP_8BIT), share_radius(light, material, VISIBLE_SHARE)
    assert pool < reach / 3  # the pool a user sees is far inside the 1/255 reach
    assert kept["labels"] == [f"1/255 reach {reach:.3g}", f"10% of peak {pool:.3g}"]


def test_the_ring_labels_never_overlap_when_the_rings_are_small(editor, drive):
    # Small rings (the view far from the light) leave little room between the labels: they must still not overlap.
    import dataclasses

    app = editor("torches.json")
    state = app.state
    kept = {}

    def test(ctx):
        pause(ctx)
        state.selected = 0
        camera = state.view_camera
        away = tuple(t + 16.0 * (p - t) for p, t in zip(camera.position, camera.target, strict=True))
        state.view_camera = dataclasses.replace(camera, position=away, far=camera.far * 40)
        ctx.yield_(3)
        kept["labels"] = list(app.viewport.ring_labels)
        kept["rects"] = list(app.viewport.ring_label_rects)

    drive(app, test)
    assert len(kept["rects"]) == 2, kept
    (x1, y1, w1, h1), (x2, y2, w2, h2) = kept["rects"]
    assert not (x1 < x2 + w2 and x2 < x1 + w1 and y1 < y2 + h2 and y2 < y1 + h1), kept
