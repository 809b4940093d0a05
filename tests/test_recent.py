"""What the editor keeps per tuple of lights (util.recent) and the scene facts read through it."""

from dataclasses import replace

import numpy as np

from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Motion, PointLight, Scene
from lighteditor.util.recent import Recent


def test_a_value_is_kept_for_the_same_objects_not_for_equal_ones():
    recent: Recent[int] = Recent(size=2)
    made = []

    def make(value: int):
        return lambda: made.append(value) or value

    a, b = (1.0, 2.0), tuple([1.0, 2.0])  # equal, not the same tuple
    assert recent.get((a, 3), make(1)) == 1
    assert recent.get((a, 3), make(2)) == 1  # the same object and an equal scalar: kept
    assert recent.get((b, 3), make(3)) == 3  # an equal tuple is another object: made again
    assert recent.get((a, 4), make(4)) == 4  # another scalar
    assert recent.get((a, 3), make(5)) == 5  # pushed out by the two newer
    assert made == [1, 3, 4, 5] and recent.latest() == 5
    one: Recent[int] = Recent(size=1)
    for value in range(3):
        one.get((value,), make(value))
    assert len(one._entries) == 1 and one.get((1,), make(9)) == 9  # one kept: the newest
    four: Recent[int] = Recent(size=4)
    keys = [(float(value),) for value in range(6)]
    for key in keys:
        four.get(key, make(0))
    assert [four.get(key, make(-1)) for key in keys[2:]] == [0, 0, 0, 0]  # the newest four, all kept


def test_has_motion_follows_the_lights_through_undo_and_redo():
    still = Scene(point_lights=(PointLight(), PointLight(position=(1.0, 1.0, 1.0))))
    moving = replace(still, point_lights=(*still.point_lights, PointLight(motion=Motion())))
    for _ in range(3):  # back and forth, as an undo and a redo go
        assert not still.has_motion and moving.has_motion
        assert not replace(still, name="other").has_motion  # shares the tuple: the kept answer


def test_positions_of_lights_that_do_not_move_are_a_copy_of_where_they_rest():
    lights = LightTable.from_scene(Scene(point_lights=(PointLight(position=(1.0, 2.0, 3.0)),)))
    at = lights.positions_at(5.0)
    assert np.array_equal(at, lights.position)
    at[0, 0] = 9.0  # the caller's to change
    assert lights.position[0, 0] == 1.0
    moving = LightTable.from_scene(Scene(point_lights=(PointLight(motion=Motion(amplitude=2.0)),)))
    assert not np.array_equal(moving.positions_at(1.0), moving.position)


def test_a_tuples_identities_are_read_once_and_shared_read_only():
    from lighteditor.scene.light_table import light_identities

    lights = (PointLight(), PointLight(position=(1.0, 1.0, 1.0)))
    first = light_identities(lights)
    assert light_identities(lights) is first and not first.flags.writeable
    assert list(first) == [id(light) for light in lights]
    edited = (lights[0], replace(lights[1], diffuse_intensity=0.1))
    assert list(light_identities(edited) != first) == [False, True]  # which light an edit replaced
    assert light_identities(list(lights)) is not first  # a list may change: read each time
