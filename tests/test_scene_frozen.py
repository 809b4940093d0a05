"""Issue 22, item 3: scene data is frozen, so "a committed scene never changes" is enforced, not remembered: an
assignment to any field of a scene, its parts or a light raises, the light list cannot be appended to, and the
arrays a light table holds are read-only. Edits make new scenes (dataclasses.replace) that share what they
did not change, which is what lets an undo step at 10,000 lights cost a tuple of references."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lighteditor.editor.document import Document
from lighteditor.editor.state import EditorState
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Camera, Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset


def _committed() -> tuple[EditorState, Scene]:
    state = EditorState(Document.open(default_preset()))
    light = state.scene.point_lights[0]
    state.set_light(0, dataclasses.replace(light, diffuse_intensity=0.9))
    state.end_frame(interacting=False)
    return state, state.committed


@pytest.mark.parametrize("assign", [
    lambda s: setattr(s, "name", "changed"),
    lambda s: setattr(s, "point_lights", []),
    lambda s: setattr(s.camera, "fov_y", 10.0),
    lambda s: setattr(s.ground, "texture", None),
    lambda s: setattr(s.material, "specular_power", 2.0),
    lambda s: setattr(s.sun, "diffuse_intensity", 2.0),
    lambda s: setattr(s.point_lights[0], "diffuse_intensity", 2.0),
    lambda s: setattr(s.point_lights[0].attenuation, "constant", 0.0),
    lambda s: setattr(s.point_lights[1].motion, "speed", 9.0),
], ids=["name", "lights", "camera", "ground", "material", "sun", "light", "attenuation", "motion"])
def test_assigning_to_a_committed_scenes_field_raises(assign):
    state, committed = _committed()
    before = committed.point_lights[0].diffuse_intensity
    with pytest.raises(dataclasses.FrozenInstanceError):
        assign(committed)
    assert committed is state.committed and committed.point_lights[0].diffuse_intensity == before


def test_the_light_list_cannot_be_changed_in_place():
    _, committed = _committed()
    assert isinstance(committed.point_lights, tuple)
    with pytest.raises(AttributeError):
        committed.point_lights.append(committed.point_lights[0])  # type: ignore[attr-defined]
    with pytest.raises(TypeError):
        committed.point_lights[0] = committed.point_lights[1]  # type: ignore[index]
    assert isinstance(Scene(point_lights=[]).point_lights, tuple)  # a list given is taken as a tuple


def test_an_undo_step_shares_the_lights_an_edit_did_not_replace():
    state, committed = _committed()
    state.undo()
    assert state.scene.point_lights[1] is committed.point_lights[1]
    assert state.scene.point_lights[0] is not committed.point_lights[0]
    state.redo()
    assert state.scene is committed  # a step is the scene itself, not a copy


def test_a_light_tables_arrays_are_read_only():
    table = LightTable.from_scene(load_preset(default_preset()))
    for field in dataclasses.fields(table):
        column = getattr(table, field.name)
        assert isinstance(column, np.ndarray) and not column.flags.writeable, field.name
    with pytest.raises(ValueError, match="read-only"):
        table.diffuse_intensity[0] = 5.0
    assert not table.subset(np.asarray([0])).position.flags.writeable


def test_cameras_are_values_too():
    camera = Camera((0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    moved = dataclasses.replace(camera, position=(1.0, 1.0, 0.0))
    assert camera.position == (0.0, 1.0, 0.0) and moved != camera and hash(moved) != hash(camera)
