"""The editor's state without a window: undo steps, unsaved changes, light list edits."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from lighteditor.editor.camera_control import orbit, pan, zoom
from lighteditor.editor.document import Document
from lighteditor.editor.state import EditorState
from lighteditor.util.resources import default_preset


def fresh() -> EditorState:
    return EditorState(Document.open(default_preset()))


def edit_light(state: EditorState, index: int, **changes: object) -> None:
    """What a panel does: the light at `index` with some fields changed (scenes are frozen)."""
    state.set_light(index, replace(state.scene.point_lights[index], **changes))


def broken_constant(state: EditorState, index: int) -> None:
    light = state.scene.point_lights[index]
    edit_light(state, index, attenuation=replace(light.attenuation, constant=0.0))


def _count_checks(monkeypatch) -> list[str]:
    """The names of the lights the save check validates from now on, in order."""
    from lighteditor.editor import checks

    looked: list[str] = []
    real_check = checks.SceneChecker._check

    def counted(scene, light, base_dir):
        looked.append(light.name)
        return real_check(scene, light, base_dir)

    monkeypatch.setattr(checks.SceneChecker, "_check", staticmethod(counted))
    return looked


def test_a_drag_over_many_frames_is_one_undo_step():
    state = fresh()
    before = state.scene.point_lights[0].diffuse_intensity
    for value in (0.6, 0.7, 0.8):  # three frames of one drag: the slider is still active
        edit_light(state, 0, diffuse_intensity=value)
        state.touch()
        state.end_frame(interacting=True)
    assert not state.history.can_undo
    state.end_frame(interacting=False)  # released
    assert len(state.history) == 1
    state.undo()
    assert state.scene.point_lights[0].diffuse_intensity == before
    state.redo()
    assert state.scene.point_lights[0].diffuse_intensity == 0.8


def test_unsaved_changes_and_the_save_problem_follow_committed_edits():
    state = fresh()
    assert not state.dirty and state.problem is None
    broken_constant(state, 0)
    state.touch()
    assert state.dirty  # an edit in progress counts as unsaved
    state.end_frame(interacting=False)
    assert state.dirty and "constant: must be > 0, got 0.0" in state.problem
    state.undo()
    assert not state.dirty and state.problem is None


def test_add_duplicate_delete_keep_selection_and_solo_sensible():
    state = fresh()
    state.add_light()
    assert len(state.scene.point_lights) == 3 and state.selected == 2
    state.duplicate_light(0)
    assert state.scene.point_lights[1].name == "orange 1" and state.selected == 1
    state.solo = 3
    state.delete_light(1)
    assert state.solo == 2 and state.selected == 1
    state.delete_light(2)
    assert state.solo is None


def test_deleting_a_selection_removes_every_light_in_one_undo_step():
    state = fresh()
    for _ in range(3):
        state.add_light()  # five lights
    names = [light.name for light in state.scene.point_lights]
    state.commit()
    state.solo = 3
    state.delete_lights([4, 0, 2, 2])
    assert [light.name for light in state.scene.point_lights] == [names[1], names[3]]
    assert state.solo == 1 and state.selected == 0  # the soloed light kept its solo where it moved
    state.commit()
    state.undo()
    assert [light.name for light in state.scene.point_lights] == names
    state.delete_lights([])
    assert len(state.scene.point_lights) == 5
    state.delete_lights([7, -1])  # a selection left from before an undo: nothing to delete, no IndexError
    assert len(state.scene.point_lights) == 5


def test_the_view_camera_is_not_the_preset_until_saved():
    state = fresh()
    original = state.scene.camera
    state.view_camera = zoom(pan(orbit(state.view_camera, 0.5, 0.2), 0.1, 0.0), 2.0)
    assert state.scene.camera == original and not state.dirty
    state.save_camera()
    state.end_frame(interacting=False)
    assert state.scene.camera == state.view_camera and state.dirty
    state.undo()
    assert state.scene.camera == original


def test_undo_takes_the_view_back_with_the_camera_it_undoes_while_the_view_shows_it():
    state = fresh()  # as an import does: a new preset camera, the view reset to it
    original, imported = state.scene.camera, orbit(state.scene.camera, 1.0, 0.3)
    state.set_scene(replace(state.scene, camera=imported))
    state.reset_camera()
    state.end_frame(interacting=False)
    state.undo()
    assert state.scene.camera == original and state.view_camera == original  # it kept the imported view
    state.redo()
    assert state.view_camera == imported
    moved = orbit(imported, 0.2, 0.0)  # the user moved the view since: the view is theirs and stays
    state.view_camera = moved
    state.undo()
    assert state.scene.camera == original and state.view_camera == moved


def test_orbit_keeps_the_distance_and_stays_off_the_poles():
    state = fresh()
    camera = orbit(state.view_camera, 1.0, 10.0)  # far past the pole
    offset = [p - t for p, t in zip(camera.position, camera.target, strict=True)]
    before = [p - t for p, t in zip(state.view_camera.position, state.view_camera.target, strict=True)]
    assert math.dist(offset, (0, 0, 0)) == math.dist(before, (0, 0, 0))
    assert math.degrees(math.asin(offset[1] / math.dist(offset, (0, 0, 0)))) < 89.01


def test_the_animation_loops_over_the_slowest_period():
    state = fresh()
    assert state.playing  # the tutorial's chase plays when it opens
    assert state.period == 2 * math.pi / 0.342
    state.advance(state.period + 1.0)
    assert abs(state.time - 1.0) < 1e-9


def test_the_history_shares_the_lights_an_edit_did_not_change():
    state = fresh()
    before = state.committed
    edit_light(state, 1, diffuse_intensity=0.9)
    state.touch()
    state.end_frame(interacting=False)
    after = state.committed
    assert after.point_lights[0] is before.point_lights[0]  # untouched: one object, not a copy
    assert after.point_lights[1] is not before.point_lights[1]
    assert before.point_lights[1].diffuse_intensity == 0.5  # the history's copy never changed
    state.undo()
    assert state.scene.point_lights[1].diffuse_intensity == 0.5 and not state.dirty
    edit_light(state, 1, diffuse_intensity=0.7)  # an edit after an undo makes a new light again
    assert state.committed is before and before.point_lights[1].diffuse_intensity == 0.5


def test_the_save_check_names_the_light_by_its_place_now():
    state = fresh()
    broken_constant(state, 1)
    state.touch()
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[1].attenuation.constant: must be > 0")
    state.delete_light(0)  # the broken light moves up: the message follows it
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[0].attenuation.constant: must be > 0")
    state.delete_light(0)
    state.end_frame(interacting=False)
    assert state.problem is None


def test_the_save_check_looks_again_only_where_lights_were_replaced_and_keeps_what_it_found(monkeypatch):
    """The check after an edit of a few lights of many looks at those lights (and where a problem was), not at
    every light: the problem of an untouched light stays reported, a fixed one goes, a new one is found."""
    from lighteditor.scene.generate import light_field

    state = EditorState(Document.new())
    state.set_scene(replace(state.scene, point_lights=light_field(300).point_lights))
    state.end_frame(interacting=False)
    assert state.problem is None
    broken_constant(state, 200)
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[200].attenuation.constant")
    looked = _count_checks(monkeypatch)
    edit_light(state, 7, diffuse_intensity=0.25)  # another light: the broken one is untouched
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[200].attenuation.constant")
    assert looked == [state.scene.point_lights[7].name]  # one light checked, of 300
    broken_constant(state, 3)
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[3].attenuation.constant")  # the first in the list
    state.undo()
    state.undo()
    assert state.problem.startswith("point_lights[200].attenuation.constant")
    edit_light(state, 200, attenuation=replace(state.scene.point_lights[200].attenuation, constant=1.0))
    state.end_frame(interacting=False)
    assert state.problem is None


def test_a_lights_identity_survives_copies_commits_and_undo():
    state = fresh()
    key = state.light_key(state.scene.point_lights[1])
    edit_light(state, 1, name="renamed")
    state.touch()
    state.end_frame(interacting=False)
    state.delete_light(0)
    state.end_frame(interacting=False)
    assert state.light_key(state.scene.point_lights[0]) == key  # the same light, at another index now
    assert state.light_key(replace(state.scene.point_lights[0])) != key  # an equal light made anew is another


def test_autosave_writes_the_committed_edits_and_clears_them_when_saved(tmp_path, monkeypatch):
    import shutil

    from lighteditor.editor.autosave import Autosave, find_recovery, recovery_files

    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(tmp_path / "config"))
    preset = tmp_path / "tutorial20.json"
    shutil.copy(default_preset(), preset)
    state = EditorState(Document.open(preset))
    autosave = Autosave(interval=0.0)
    autosave.tick(state)
    assert recovery_files(preset) == []  # nothing unsaved
    edit_light(state, 0, diffuse_intensity=1.5)
    state.touch()
    autosave.tick(state)
    assert recovery_files(preset) == []  # still being dragged: not committed yet
    state.end_frame(interacting=False)
    autosave.tick(state)
    autosave.wait()
    assert autosave.holds(state.committed)
    assert recovery_files(preset) == [autosave.path(preset)]
    assert find_recovery(preset) is None  # this session lives: its file is no one else's to offer
    state.save()
    autosave.tick(state)
    assert recovery_files(preset) == []
    autosave.close()


def _session_with_edits(preset, name: str):
    from lighteditor.editor.autosave import Autosave

    state = EditorState(Document.open(preset) if preset else Document.new())
    state.add_light()
    edit_light(state, len(state.scene.point_lights) - 1, name=name)
    state.end_frame(interacting=False)
    autosave = Autosave(interval=0.0)
    autosave.tick(state)
    autosave.wait()
    assert autosave.holds(state.committed)
    return autosave


@pytest.mark.parametrize("untitled", [False, True], ids=["preset", "untitled"])
def test_two_sessions_of_one_document_never_offer_or_delete_each_others_recovery(tmp_path, monkeypatch,
                                                                                  untitled):
    """Issue 24: two editors of one preset shared one recovery file: the second offered the first's (still
    running) edits, its Discard deleted them and its autosave overwrote them. Untitled documents too."""
    import shutil

    from lighteditor.editor.autosave import find_recovery, recovery_files

    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(tmp_path / "config"))
    preset = None if untitled else tmp_path / "tutorial20.json"
    if preset:
        shutil.copy(default_preset(), preset)
    first, second = _session_with_edits(preset, "first's"), _session_with_edits(preset, "second's")
    assert sorted(recovery_files(preset)) == sorted([first.path(preset), second.path(preset)])
    assert first.find(preset) is None and second.find(preset) is None and find_recovery(preset) is None

    first.end_abruptly()  # killed: its file is offered now, to one editor at a time
    found = second.find(preset)
    assert found is not None and found.path == first.path(preset)
    assert found.scene.point_lights[-1].name == "first's"
    assert find_recovery(preset) is None  # claimed while the second editor asks about it
    second.discard(found)
    assert recovery_files(preset) == [second.path(preset)]  # only the killed session's file went
    second.close()
    assert recovery_files(preset) == [] and list((tmp_path / "config").glob("session-*")) == []


def test_a_restored_recovery_becomes_the_restoring_sessions_own(tmp_path, monkeypatch):
    import shutil

    from lighteditor.editor.autosave import Autosave, discard, find_recovery, recovery_files

    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(tmp_path / "config"))
    preset = tmp_path / "tutorial20.json"
    shutil.copy(default_preset(), preset)
    killed = _session_with_edits(preset, "kept")
    killed.end_abruptly()
    restorer = Autosave()
    found = restorer.find(preset)
    restorer.adopt(found)
    assert recovery_files(preset) == [restorer.path(preset)] and restorer.owns(restorer.path(preset))
    assert find_recovery(preset) is None  # the restoring session lives
    restorer.end_abruptly()  # killed in turn: its (restored) edits are offered to the next editor
    again = find_recovery(preset)
    assert again.scene.point_lights[-1].name == "kept"
    discard(again)
    assert recovery_files(preset) == []


def test_a_many_light_preset_drawn_with_forward_switches_to_culled():
    from lighteditor.editor.document import Document
    from lighteditor.editor.state import EditorState
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.scene.generate import light_field

    state = EditorState(Document(light_field(400), None))
    state.options = RenderOptions.parse("forward")
    state._suggest_method()
    assert state.options.method == "culled"
    assert state.notice is not None and "400 lights: drawing with culled" in state.notice.text



def test_a_selection_left_from_before_an_undo_names_only_lights_that_exist():
    from lighteditor.editor.multi_select import Selection

    state = fresh()
    state.commit()
    state.add_light()
    state.commit()  # three lights
    selection = Selection()
    selection.keep_valid(state)  # as the drawn list does, with three lights
    state.selected, selection.others = 0, {1, 2}
    assert selection.indices(state) == [0, 1, 2]
    state.undo()  # two again: the list (which rechecks) was not drawn in between
    assert selection.indices(state) == [0]
    state.delete_lights(selection.indices(state))
    assert len(state.scene.point_lights) == 1


def test_add_three_times_makes_three_lights_apart_not_a_stack():
    """Issue 24: Add three times stacked three lights on one spot."""
    state = EditorState(Document.open(default_preset()))
    for _ in range(3):
        state.add_light()
    new = [light.position for light in state.scene.point_lights[-3:]]
    assert len(set(new)) == 3
    spacing = min(math.dist(p, q) for k, p in enumerate(new) for q in new[k + 1:])
    assert spacing > 0.05
    old = [light.position for light in state.scene.point_lights[:-3]]
    assert all(math.dist(p, q) > 0.01 for p in new for q in old)


def test_a_preset_file_that_cannot_be_read_is_named_once(tmp_path):
    """Issue 24: 'x.json: x.json: cannot read' (compare's A from a preset file)."""
    from lighteditor.editor.inspect_views import InspectViews

    missing = tmp_path / "x.json"
    message = InspectViews().load_a(missing)
    assert message is not None and message.count(str(missing)) == 1 and "cannot read" in message
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "lighteditor-preset", "version": 1}')
    message = InspectViews().load_a(broken)
    assert message is not None and message.startswith(f"{broken}: ") and message.count(str(broken)) == 1


def test_compare_draws_a_with_a_method_fit_for_its_light_count():
    """Issue 24: a 10,000-light A was drawn with B's forward on the UI thread (about 30 frames in 38 s), and with
    auto, A's choice and B's would be remade in turn every frame."""
    from lighteditor.editor.inspect_views import options_for_a
    from lighteditor.gpu.options import RenderOptions

    forward = RenderOptions.parse("forward")
    assert options_for_a(forward, 12) == forward
    assert options_for_a(forward, 10_000).method == "culled"
    assert options_for_a(RenderOptions.parse("auto"), 10_000).method == "culled"
    assert options_for_a(RenderOptions.parse("auto"), 12).method == "forward"
    culled = RenderOptions.parse("culled:eps=0.01")
    assert options_for_a(culled, 10_000) == culled


def test_an_opened_scene_is_not_checked_again_when_lights_are_added_or_deleted(tmp_path, monkeypatch):
    """The lights of an opened preset were validated by the opening: adding or deleting a light later checks the
    new light alone (the others moved, and are the same objects), and a broken one is still found after it moved."""
    from lighteditor.scene.generate import light_field
    from lighteditor.scene.presets import dumps_preset, load_preset

    path = tmp_path / "many.json"
    path.write_text(dumps_preset(light_field(300)))
    state = EditorState(Document.open(path))
    looked = _count_checks(monkeypatch)
    assert state.problem is None and looked == []
    state.add_light()
    state.end_frame(interacting=False)
    assert state.problem is None and looked == [state.scene.point_lights[-1].name]
    broken_constant(state, 150)
    state.end_frame(interacting=False)
    state.delete_light(0)
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[149].attenuation.constant")  # it moved up; still found
    assert len(looked) == 2  # the added light and the broken one, of 301
    edit_light(state, 10, diffuse_intensity=0.2)  # with a problem present: the edited light alone
    state.end_frame(interacting=False)
    assert state.problem.startswith("point_lights[149]") and len(looked) == 3
    for _ in range(5):
        state.undo()  # back to the opened scene: its lights were loaded, none is checked again
    assert state.problem is None and len(looked) == 3
    state.delete_lights(list(range(0, 300, 2)))  # half of them, then back
    state.end_frame(interacting=False)
    assert state.problem is None
    state.undo()
    assert state.problem is None and len(looked) == 3
    state.restore_recovered(load_preset(path))  # other objects, trusted as read from a validated file
    assert state.problem is None
    state.undo()
    assert state.problem is None and len(looked) == 3


def test_identities_among_a_pool_agree_with_numpy():
    import numpy as np

    from lighteditor.editor.checks import _among

    rng = np.random.default_rng(3)
    pool = rng.integers(0, 2**62, 500).astype(np.uint64)
    values = np.concatenate([pool[::7], rng.integers(0, 2**62, 40).astype(np.uint64)])
    for some, among in ((values, pool), (values[:5], pool), (values, pool[:3]), (values[:0], pool), (values, pool[:0])):
        assert np.array_equal(_among(some, among), np.isin(some, among))
