"""auto:max_error=E: candidates from the guarantees, the cheapest by the calibrated model, the cache per GL,
the pick within E against the reference, `render --method auto -v`, and the choice remade in the background."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable

import moderngl
import pytest
from scene_edits import with_light

from lighteditor.gpu import auto
from lighteditor.gpu.context import renderer_name
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.accuracy import compare
from lighteditor.maths.reference import render_reference
from lighteditor.scene.generate import light_field, random_scene
from lighteditor.scene.light_table import LightTable
from lighteditor.util.resources import default_preset

SIZE = (96, 54)

CULLED = "culled:budget=0.75"  # what auto draws culled with at E = 1
# The tests' own preparation constants (a calibration of this machine's, fixed here): a recalibration of the
# fallback ones moves no test's figures
PREPARATION = {"kernels": [0.0], "binning16": [2.036, 0, 26.07], "binning32": [1.26, 2.251, 28.95],
               "binning_bilinear16": [2.6, 0, 34.0], "build": [234.1, 81.62, 1672], "lattice": [1.552, 143.6],
               "feature_rule": [0.0559], "leaves": [402, 190.5]}


def _model(name: str = "llvmpipe (a test's constants)", forward: float = 1.0, culled: float = 1.0) -> auto.CostModel:
    """ms per million evaluations for forward and culled (whose binning, measured, comes on top); the others dear."""
    constants = {f: [1e3, 1.0, 1e3] for f in auto.FAMILIES}  # a second a frame: never the pick
    constants["forward"] = [0.0, 0.0, forward]
    constants["culled16"] = [0.0, 0.0, culled]
    constants["vertex"] = [1e6, 0.0, 0.0]  # never the cheapest here
    # numba's load apart (kernels 0): these tests weigh the candidates' own work
    return auto.CostModel(name, constants, preparation={k: list(v) for k, v in PREPARATION.items()})


@pytest.fixture
def config(tmp_path, monkeypatch):
    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(tmp_path))
    return tmp_path


def test_the_candidates_follow_the_guarantees():
    methods = [m for _, m, _ in auto.candidates(1.0)]
    assert methods == [
        "forward", "culled:budget=0.75", "culled:budget=0.75,tile=32", "culled:budget=0.75,bilinear=true",
        "deferred:budget=0.75", "vertex:max_error=0.75", "vertex:cells=16", "vertex:cells=32", "vertex:cells=64",
        "vertex:cells=128"]
    assert [m for _, m, _ in auto.candidates(3.0)][1] == "culled:budget=2.75"
    assert [m for _, m, _ in auto.candidates(0.5)] == ["forward"]  # nothing guarantees less than a step


def test_auto_picks_the_cheapest_by_the_model_and_says_why():
    scene = light_field(128)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)
    cheap_culled = auto.choose(scene, frame, 1.0, _model(forward=1e4, culled=1.0))
    assert cheap_culled.method == CULLED
    assert "off by at most 0.75 steps" in cheap_culled.explain() and "forward" in cheap_culled.explain()
    cheap_forward = auto.choose(scene, frame, 1.0, _model(forward=0.001, culled=1.0))
    assert cheap_forward.method == "forward"
    # nothing could beat forward's whole job, so nothing was prepared: each says what it would have cost at least
    assert cheap_forward.prepared_kinds == () and cheap_forward.spent_ms == 0.0
    weighed = [c for c in cheap_forward.considered[1:] if "left out: 128 lights" not in c.error]
    assert weighed and all("not prepared: its whole job is at least" in c.error for c in weighed)


def test_bilinear_far_lights_are_picked_where_they_evaluate_fewer_lights_for_the_same_cost():
    from lighteditor.bench.tree_field import tree_field

    scene = tree_field(1000, "above")  # from above, the bilinear far light takes lights off the tiles' lists
    frame = frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)
    model = _model(forward=1e4, culled=1.0)
    model.constants["bilinear16"] = [0.0, 0.0, 1.0]  # the same cost an evaluation as culled's
    model.preparation["binning_bilinear16"] = list(model.preparation["binning16"])
    # a clip: the bins are made once and its frames evaluate fewer lights (for a still, culled's bins, made first
    # at the same floor, are paid already and draw it sooner than binning again)
    picked = auto.choose(scene, frame, 1.0, model, frames=60)
    assert picked.method == "culled:budget=0.75,bilinear=true", picked.explain()
    assert picked.prepared.bins.far_bilinear is not None  # its bins, handed to the render
    cost = {c.method: c.predicted_ms for c in picked.considered}
    assert cost[picked.method] < cost[CULLED]
    assert auto.choose(scene, frame, 1.0, model).method == CULLED  # the still
    # binning with the curvature priced dearer than the frames it saves: one light at a time's constants
    model.preparation["binning_bilinear16"][0] += 1e3
    assert auto.choose(scene, frame, 1.0, model, frames=60).method == CULLED


def test_what_choosing_made_is_paid_whichever_is_picked():
    """Once a candidate is prepared, its preparation is spent whatever is picked: the pick is the cheapest from
    there. Here culled's frames cost 0.8 of forward's and numba's load 0.3 of forward's whole job, so culled's whole
    job is dearer than forward's, yet once the kernels are loaded and the bins made, drawing with them is cheaper
    (before, auto drew forward and lost its preparation for nothing)."""
    scene = light_field(64)
    frame = frame_inputs(scene, LightTable.from_scene(scene), SIZE, 0.0)
    frames = 10
    first = auto.choose(scene, frame, 1.0, _model(forward=100.0), frames=frames)
    probe = {c.method: c.predicted_ms for c in first.considered}
    model = _model(forward=100.0, culled=0.8 * probe["forward"] / probe[CULLED])
    model.preparation["kernels"] = [0.3 * frames * probe["forward"]]
    picked = auto.choose(scene, frame, 1.0, model, frames=frames)
    job = {c.method: c.job_ms for c in picked.considered}
    assert picked.method == CULLED, picked.explain()
    assert job[CULLED] > job["forward"] and "paid whichever is picked: from here" in picked.reason
    assert picked.prepared is not None and picked.prepared.bins is not None  # drawn with the bins it made


@pytest.mark.gl
def test_a_bilinear_pick_draws_its_first_frame_from_the_bins_the_choice_made(renderer, config, gl_context):
    from lighteditor.bench.tree_field import tree_field

    model = _model(renderer_name(gl_context), forward=1e4, culled=1.0)
    model.constants["bilinear16"] = [0.0, 0.0, 1.0]
    model.preparation["binning_bilinear16"] = list(model.preparation["binning16"])
    auto.save_model(model)
    method, culled = renderer.method("auto"), renderer.method("culled")
    method.forget()
    binned, adopted, horizon = culled.binned, method.adopted, method.horizon
    method.horizon = 60  # a clip's first frame (the still would draw the one-light-at-a-time bins made first)
    try:
        renderer.render(tree_field(1000, "above"), (320, 180), 0.0, RenderOptions.parse("auto"))
    finally:
        method.horizon = horizon
    assert method.last_choice.method == "culled:budget=0.75,bilinear=true", method.last_choice.explain()
    assert method.adopted == adopted + 1 and culled.binned == binned  # the choice's bins, not binned again


def test_the_model_is_cached_per_gl_renderer(config):
    auto.save_model(_model("GL one", forward=2.0))
    auto.save_model(_model("GL two", forward=3.0))
    assert auto.load_model("GL one").constants["forward"] == [0.0, 0.0, 2.0]
    assert auto.load_model("GL two").constants["forward"] == [0.0, 0.0, 3.0]
    assert auto.load_model("GL three") is None
    (config / auto.CALIBRATION_FILE).write_text("{not json")
    assert auto.load_model("GL one") is None  # a damaged cache is recalibrated, never a crash


def test_reading_the_model_changes_nothing_on_disk(tmp_path, monkeypatch):
    """A first still reads the calibration: where there is none, no config folder is made for it; a model read is
    the caller's to change (the next read is the file's again)."""
    folder = tmp_path / "config" / "lighteditor"
    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(folder))
    assert auto.load_model("GL one") is None and not folder.exists()
    auto.save_model(_model("GL one", forward=2.0))
    read = auto.load_model("GL one")
    read.constants["forward"][2] = 9.0
    assert auto.load_model("GL one").constants["forward"] == [0.0, 0.0, 2.0]


@pytest.mark.gl
def test_the_choice_key_is_made_again_when_what_it_depends_on_changes(renderer):
    """auto keeps its choice's key while the lights' shading arrays are the same ones and nothing else changed (a
    clip's frames), and makes it again for other lights, another size or another job."""
    method = renderer.method("auto")
    scene = light_field(16)
    lights = LightTable.from_scene(scene)
    key = method._choice_key(scene, frame_inputs(scene, lights, SIZE, 0.0), 1.0)
    assert method._choice_key(scene, frame_inputs(scene, lights, SIZE, 0.5), 1.0) == key  # moved: the same
    assert method._choice_key(scene, frame_inputs(scene, lights, (64, 40), 0.0), 1.0) != key
    brighter = with_light(scene, 0, diffuse_intensity=0.9)
    assert method._choice_key(brighter, frame_inputs(brighter, LightTable.from_scene(brighter), SIZE, 0.0),
                              1.0) != key
    horizon = method.horizon
    method.horizon = 600
    try:
        assert method._choice_key(scene, frame_inputs(scene, lights, SIZE, 0.0), 1.0) != key
    finally:
        method.horizon = horizon
    # each key as the plain function makes it
    assert key == auto.choice_key(scene, frame_inputs(scene, lights, SIZE, 0.0), 1.0, horizon)
    # the renderer keeps a scene's light table while it draws that scene, and makes another for another scene
    assert renderer._lights_of(scene) is renderer._lights_of(scene)
    assert renderer._lights_of(brighter) is not renderer._lights_of(scene)


@pytest.mark.gl
def test_auto_stays_within_its_error_on_fields_and_random_scenes(renderer, config, gl_context):
    auto.save_model(_model(renderer_name(gl_context), forward=5.0, culled=1.0))
    method = renderer.method("auto")
    method.forget()  # read this test's cache
    scenes = [light_field(n) for n in (16, 1024)]
    import numpy as np

    rng = np.random.default_rng(5)
    scenes += [random_scene(rng, textured=True, max_lights=40) for _ in range(4)]
    for scene in scenes:
        reference, mask = render_reference(scene, SIZE)
        image = renderer.render(scene, SIZE, 0.0, RenderOptions.parse("auto"))
        result = compare(image, reference, mask)
        assert result.max_steps <= 1, (method.last_choice.method, result)
    assert method.last_choice is not None and method.last_choice.method != "auto"


def until_picked(method: auto.AutoMethod, done: Callable[[str | None], bool]) -> str | None:
    """Poll the background choice (as the editor does each frame) until done(pick), for at most two minutes."""
    deadline = time.monotonic() + 120.0
    while not done(method.poll()) and time.monotonic() < deadline:
        time.sleep(0.02)
    return method.poll()


def _background_auto(renderer, gl_context) -> auto.AutoMethod:
    """The renderer's auto choosing in the background (as the editor's), with constants that make forward the pick
    of a few lights and culled that of 1024: culled costs 50 ms a frame more, wide margins both ways (few lights:
    forward about 10 ms; 1024: about 2.5 s against 50 ms and its binning, both predicted)."""
    model = _model(renderer_name(gl_context), forward=1000.0, culled=1.0)
    model.constants["culled16"][0] = 50.0
    auto.save_model(model)
    method = renderer.method("auto")
    method.forget()
    method.background = True
    return method


@pytest.mark.gl
def test_the_choice_is_remade_in_the_background_when_lights_are_added(renderer, config, gl_context):
    method = _background_auto(renderer, gl_context)
    try:
        few = light_field(4)
        renderer.render(few, SIZE, 0.0, RenderOptions.parse("auto"))
        assert method.last_choice is None  # the first pick is worked out in the background; forward draws
        assert until_picked(method, lambda pick: pick is not None) == "forward"  # few lights: forward is cheapest
        many = light_field(1024)
        renderer.render(many, SIZE, 0.0, RenderOptions.parse("auto"))
        assert method.last_choice.method == "forward"  # the old pick draws while the new one is worked out
        # Waiting as the editor does (poll, every frame), not by drawing: a busy machine once starved the
        # background choice of 200 draws of 1024 lights.
        assert until_picked(method, lambda pick: pick != "forward") == CULLED
        renderer.render(many, SIZE, 0.0, RenderOptions.parse("auto"))
        assert method.last_choice.method == CULLED  # the next frame draws the new pick
    finally:
        method.background = False
        method.forget()


@pytest.mark.gl
def test_no_new_choice_while_the_hand_moves_one_when_it_stops(renderer, config, gl_context):
    """Issue 20 item 4: while a value or the view is dragged (the editor sets `hold`) auto asks for no new
    choice: the previous pick draws and says it is choosing; the one choice is made when the drag stops."""
    method = _background_auto(renderer, gl_context)
    asked: list[int] = []
    submit = method._worker.submit
    method._worker.submit = lambda *args: asked.append(len(args[3].lights)) or submit(*args)  # counts the asks
    try:
        renderer.render(light_field(4), SIZE, 0.0, RenderOptions.parse("auto"))
        assert until_picked(method, lambda pick: pick is not None) == "forward" and asked == [4]
        method.hold = True  # a drag: the scene changes every frame
        for count in (64, 256, 1024):
            renderer.render(light_field(count), SIZE, 0.0, RenderOptions.parse("auto"))
            assert method.last_choice.method == "forward" and method.choosing  # the last pick keeps drawing
        assert asked == [4] and not method._worker.busy  # nothing asked while the hand moved
        method.hold = False  # it stopped: one choice, for what is there now
        renderer.render(light_field(1024), SIZE, 0.0, RenderOptions.parse("auto"))
        renderer.render(light_field(1024), SIZE, 0.0, RenderOptions.parse("auto"))
        assert asked == [4, 1024]
        assert until_picked(method, lambda pick: pick != "forward") == CULLED
        renderer.render(light_field(1024), SIZE, 0.0, RenderOptions.parse("auto"))
        assert not method.choosing
    finally:
        method.background = False
        method.hold = False
        method.forget()


def test_render_method_auto_verbose_says_what_it_picked(tmp_path, config):
    from lighteditor.gpu.context import headless_context

    auto.save_model(_model(renderer_name(headless_context()), forward=1.0, culled=5.0))
    out = tmp_path / "auto.png"
    done = subprocess.run([sys.executable, "-m", "lighteditor", "render", str(default_preset()), "-o", str(out),
                           "--size", "64x40", "--method", "auto", "-v"], capture_output=True, text=True,
                          env={**os.environ, "LIGHTEDITOR_CONFIG_DIR": str(config)}, timeout=120)
    assert done.returncode == 0, done.stderr
    assert out.is_file()
    assert "auto:max_error=1 picked forward" in done.stderr
    assert f"{default_preset()}:" in done.stderr.splitlines()  # which preset (a batch explains each)
    assert "culled" in done.stderr and "not prepared: its whole job is at least" in done.stderr  # the others
    assert "for a still" in done.stderr and "prepare" in done.stderr and "whole job" in done.stderr  # the job
    assert "prepared while choosing: nothing" in done.stderr  # forward's job could not be beaten: nothing spent
    assert " 1 steps" not in done.stderr  # said as a person would
    pinned = subprocess.run([sys.executable, "-m", "lighteditor", "render", str(default_preset()), "-o", str(out),
                             "--size", "64x40", "--method", "vertex:cells=8", "-v"], capture_output=True, text=True,
                            env={**os.environ, "LIGHTEDITOR_CONFIG_DIR": str(config)}, timeout=120)
    # a pinned method prints a line too: a -v that prints nothing looks broken
    assert pinned.returncode == 0, pinned.stderr
    assert f"{default_preset()}: drew with vertex:cells=8, as --method gave" in pinned.stderr


@pytest.mark.gl
@pytest.mark.slow
def test_calibration_fits_non_negative_constants_and_is_cached(renderer, gl_context, config):
    model = auto.calibrate(gl_context, renderer_name(gl_context), repetitions=1)
    assert set(model.constants) == set(auto.FAMILIES)
    assert all(c >= 0 for values in model.constants.values() for c in values)
    assert model.predict("forward", auto.Workload(1e6, 1025e6)) > model.predict("forward", auto.Workload(1e6, 3e6))
    auto.save_model(model)
    assert json.loads((config / auto.CALIBRATION_FILE).read_text())["renderers"][model.renderer]


def test_an_uncalibrated_gl_other_than_llvmpipe_gets_the_safe_choice_not_llvmpipes_constants():
    scene = light_field(16)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)
    stranger = auto.CostModel("NVIDIA H100/PCIe/SSE2", {k: list(v) for k, v in auto.FALLBACK.items()},
                              calibrated=False)
    choice = auto.choose(scene, frame, 1.0, stranger)
    assert choice.method == "forward" and not choice.calibrated and "--calibrate" in choice.reason
    crowded = light_field(400)
    frame = frame_inputs(crowded, LightTable.from_scene(crowded), (320, 180), 0.0)
    assert auto.choose(crowded, frame, 1.0, stranger).method == "culled"  # budget 0.5: holds on any GL


def test_a_fractional_error_is_held_in_whole_steps():
    # a float error below 1 step moves the rounded value by at most 1 (a quarter step kept for float32)
    assert auto.whole_budget(1.0) == 0.75 and auto.whole_budget(1.5) == 0.75 and auto.whole_budget(3.0) == 2.75
    assert [m for _, m, _ in auto.candidates(1.5)][1] == CULLED


def test_in_the_editor_a_mesh_re_checked_on_every_view_change_counts_its_check():
    scene = light_field(16)  # static lights: outside the editor its mesh is built once and never checked again
    frame = frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)
    model = _model(forward=1.0, culled=1e6)
    # a minute and more a frame (forward's evaluations at 1 ms a million: what the mesh's re-check costs)
    model.constants.update(forward=[1e5, 0.0, 1.0], deferred=[1e5, 0.0, 0.0], culled32=[1e5, 0.0, 0.0])
    model.constants["vertex"] = model.constants["adaptive"] = [0.0, 0.0, 0.0]
    still = auto.choose(scene, frame, 1.0, model)
    editing = auto.choose(scene, frame, 1.0, model, interactive=True)
    cost = {c.method: c.predicted_ms for c in still.considered}
    cost_editing = {c.method: c.predicted_ms for c in editing.considered}
    assert still.method == "vertex:max_error=0.75" and editing.frames == auto.EDITOR_HORIZON_FRAMES
    assert cost["vertex:max_error=0.75"] < 1.0  # drawn from the mesh built once
    assert cost_editing["vertex:max_error=0.75"] > 10.0  # the re-check a frame, ms
    assert "re-checked every frame" in editing.explain() and "built once" in still.explain()


def _vertex_cheap(name: str = "llvmpipe (a test's constants)") -> auto.CostModel:
    """The others dear: the vertex family's picks differ by their CPU work (a rebuilt mesh, a re-checked one)."""
    model = _model(name)
    model.constants = {f: [1e3, 0.0, 0.0] for f in auto.FAMILIES}
    model.constants["vertex"] = [0.0, 0.0, 1.0]
    return model


@pytest.fixture
def dear_adaptive_build(monkeypatch):
    """The adaptive mesh's build predicted 0.1 s dearer than it is: a uniform pick wins on its predicted check (a few
    ms) against a rebuild, whatever the machine's load (no clock decides)."""
    from lighteditor.gpu.choosing import cost_model

    prepare = cost_model.CostModel.prepare

    def dearer(self, kind, inputs=None):
        return prepare(self, kind, inputs) + (100.0 if kind == "build" else 0.0)

    monkeypatch.setattr(cost_model.CostModel, "prepare", dearer)


def test_auto_weighs_the_coarsest_uniform_mesh_whose_check_passes_and_says_so(high_light, dear_adaptive_build):
    scene = high_light(8.0)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)
    why = {c.method: c for c in auto.choose(scene, frame, 1.0, _vertex_cheap()).considered}
    assert why["vertex:cells=16"].predicted_ms is None and "bound is 1.2" in why["vertex:cells=16"].error
    assert why["vertex:cells=32"].predicted_ms is not None  # the coarsest that passes ...
    assert why["vertex:cells=64"].predicted_ms is None and "not checked" in why["vertex:cells=64"].error
    # ... picked where its check (re-done every frame: the light moves; a few ms at 16 cells) costs less than
    # rebuilding the adaptive mesh (tens of ms)
    scene = high_light(16.0)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (320, 180), 0.0)
    choice = auto.choose(scene, frame, 1.0, _vertex_cheap())
    assert choice.method == "vertex:cells=16" and choice.checked
    assert "picked vertex:cells=16 for a still: every drawn triangle checked within 0.75 steps (lattice + curvature " \
        "bound)" in choice.explain()
    crowded = light_field(64)
    frame = frame_inputs(crowded, LightTable.from_scene(crowded), (320, 180), 0.0)
    left_out = {c.method: c for c in auto.choose(crowded, frame, 1.0, _vertex_cheap()).considered}
    assert left_out["vertex:cells=64"].predicted_ms is None and "64 lights" in left_out["vertex:cells=64"].error


@pytest.mark.gl
def test_a_checked_uniform_pick_is_within_E_and_falls_back_where_moved_lights_fail_its_check(renderer, config,
                                                                                            gl_context, high_light,
                                                                                            dear_adaptive_build):
    auto.save_model(_vertex_cheap(renderer_name(gl_context)))
    method = renderer.method("auto")
    method.forget()
    scene = high_light(16.0)
    try:
        for time_s in (0.0, 1.0):  # at 1.0 the light has moved: checked again, and still passes
            reference, mask = render_reference(scene, SIZE, time_s)
            image = renderer.render(scene, SIZE, time_s, RenderOptions.parse("auto"))
            assert method.last_choice.method == "vertex:cells=16" and not method.fell_back
            assert compare(image, reference, mask).max_steps <= 1
        assert method._rechecked is not None and method._rechecked[1]
        scene = with_light(scene, 0, position=(5.0, 2.0, 8.0))  # low: 16 cells are 19 steps off (the choice's key
        # holds)
        reference, mask = render_reference(scene, SIZE, 1.0)
        image = renderer.render(scene, SIZE, 1.0, RenderOptions.parse("auto"))
        assert method.fell_back and not method._rechecked[1]  # drawn with the safe pick instead
        assert compare(image, reference, mask).max_steps <= 1
        uniform = renderer.render(scene, SIZE, 1.0, RenderOptions.parse("vertex:cells=16"))
        assert compare(uniform, reference, mask).max_steps > 1  # what the fallback saved
        renderer.render(scene, SIZE, 1.0, RenderOptions.parse("auto"))  # chosen again
        assert method.last_choice.method != "vertex:cells=16" and not method.fell_back
    finally:
        method.forget()


ROUNDING_FRACTIONS = (0.2, 0.4, 0.45, 0.49, 0.51, 0.55, 0.6, 0.8)


@pytest.mark.gl
def test_this_gl_rounds_float_colours_to_the_nearest_8_bit_value(renderer):
    """auto's budget of E - 1/4 on llvmpipe rests on it (whole_budget): GL lets a conversion take either
    neighbour, which would need E - 1/2."""
    ctx = renderer.ctx
    assert auto.rounds_to_nearest(renderer_name(ctx))
    program = ctx.program(
        vertex_shader="#version 330\nvoid main() { gl_Position = vec4(vec2(gl_VertexID & 1, gl_VertexID >> 1) * 4.0"
                      " - 1.0, 0.0, 1.0); }",
        fragment_shader="#version 330\nuniform float Fractions[8]; out vec4 Colour;\nvoid main() {"
                        " float v = (100.0 + Fractions[int(gl_FragCoord.x)]) / 255.0; Colour = vec4(v, v, v, 1.0); }")
    program["Fractions"].value = ROUNDING_FRACTIONS
    target = ctx.simple_framebuffer((len(ROUNDING_FRACTIONS), 1), components=4)
    vao = ctx.vertex_array(program, [])
    try:
        target.use()
        target.clear()
        vao.render(mode=moderngl.TRIANGLES, vertices=3)
        values = list(target.read(components=1))
    finally:
        ctx.detect_framebuffer(0).use()  # moderngl re-binds the last framebuffer read: never one we delete
        for thing in (vao, target, program):
            thing.release()
    assert values == [100 + round(f) for f in ROUNDING_FRACTIONS]
    assert auto.whole_budget(1.0, nearest=False) == 0.5 and auto.candidates(1.0, nearest=False)[1][1] == \
        "culled"
