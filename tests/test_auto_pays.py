"""auto pays for itself: a still imports and prepares only what it uses, the pick is a function of its inputs
(no clock, whatever the machine's load), the default's bytes are the same from two processes, and what was
prepared for the pick draws its first frame."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading

import pytest

from lighteditor.gpu import auto
from lighteditor.gpu.choosing.cost_model import fallback_model
from lighteditor.gpu.frame import frame_inputs
from lighteditor.maths.budget import load_kernels
from lighteditor.scene.generate import light_field
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset, presets_dir

SHIPPED = sorted(p for p in presets_dir().glob("*.json") if "schema" not in p.name)
# What a still never needs: numba (unless a budget is binned), Ray, PyAV, the charts, the second JSON Schema
# validator (jsonschema-rs validates; jsonschema only words a refusal), the editor's libraries, the glTF test tools.
HEAVY = ("numba", "llvmlite", "ray", "av", "matplotlib", "plotly", "jsonschema", "imgui_bundle", "glfw",
         "pygltflib", "trimesh")
LIST_MODULES = """
import json, sys
from lighteditor.cli.commands import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted({name.split(".")[0] for name in sys.modules})}))
"""


@pytest.fixture
def uncalibrated(tmp_path, monkeypatch):
    """No calibration file: the fallback constants, as on a fresh machine."""
    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(tmp_path / "config"))
    return {**os.environ, "LIGHTEDITOR_CONFIG_DIR": str(tmp_path / "config")}


def _numba_loads_in(ms: float) -> None:
    """A calibration file in the config folder (the uncalibrated fixture's): the fallback constants, but numba's
    kernels loading in `ms` (a faster machine's), so that a 300-light still at 1920x1200 pays for binning and the
    tests of a culled pick stay seconds long."""
    from lighteditor.gpu.choosing.cost_model import CostModel, save_model
    from lighteditor.gpu.context import headless_current, renderer_name

    with headless_current() as ctx:
        name = renderer_name(ctx)
    model = fallback_model(name)
    save_model(CostModel(name, model.constants, preparation={**model.preparation, "kernels": [ms]}))


def _still(env: dict, *argv: str) -> dict:
    done = subprocess.run([sys.executable, "-c", LIST_MODULES, "render", *argv], capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.parametrize("method", [[], ["--method", "forward"]], ids=["default", "forward"])
def test_a_few_light_still_imports_only_what_it_uses(tmp_path, uncalibrated, method):
    result = _still(uncalibrated, str(default_preset()), "-o", str(tmp_path / "still.png"), *method)
    assert result["code"] == 0
    assert not set(HEAVY) & set(result["modules"]), set(HEAVY) & set(result["modules"])
    assert "jsonschema_rs" in result["modules"]  # one validator on the happy path


def test_a_binned_still_loads_numba_and_nothing_else_heavy(tmp_path, uncalibrated):
    result = _still(uncalibrated, str(default_preset()), "-o", str(tmp_path / "still.png"), "--method", "culled")
    assert "numba" in result["modules"]  # the budget is binned: its kernels are what it uses
    assert not (set(HEAVY) - {"numba", "llvmlite"}) & set(result["modules"])


@pytest.mark.parametrize("preset", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_still_of_each_shipped_preset_prepares_nothing_forward_does_not_need(preset, uncalibrated):
    scene = load_preset(preset)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (1920, 1200), 0.0)
    choice = auto.choose(scene, frame, 1.0, fallback_model("llvmpipe (LLVM 15.0.6, 256 bits)"))
    if choice.method == "forward":
        assert choice.prepared_kinds == () and choice.spent_ms == 0.0, choice.explain()
    else:  # where another pick wins a still, only its own preparation was made (and is handed to the render)
        assert choice.prepared is not None and choice.prepared.method == choice.method, choice.explain()
        assert choice.spent_ms == 0.0, choice.explain()
    assert "for a still" in choice.explain() and "prepare" in choice.explain()


@pytest.mark.parametrize("preset", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_still_that_forward_wins_at_any_coverage_is_picked_without_sampling_the_ground(preset, monkeypatch):
    """Where forward's whole job, the ground filling the frame, is under numba's kernels (which every other
    candidate needs), auto picks forward at once: the same pick the full weighing makes, without its sample."""
    from lighteditor.gpu.choosing import choice as choosing

    scene = load_preset(preset)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (1920, 1200), 0.0)
    model = fallback_model("llvmpipe (LLVM 15.0.6, 256 bits)")
    weighed = choosing._weigh(choosing._Weighing(scene, frame, auto.whole_budget(1.0), model, 1, False),
                              [choosing._Option(f, m, w, i) for i, (f, m, w) in enumerate(auto.candidates(1.0))],
                              1.0)

    def no_sample(*_: object) -> None:
        raise AssertionError("the ground was sampled")

    monkeypatch.setattr(choosing.SceneSample, "of", no_sample)
    at_once = auto.choose(scene, frame, 1.0, model)
    assert at_once.method == weighed.method == "forward", weighed.explain()
    assert at_once.prepared_kinds == () and "the whole frame taken as ground" in at_once.reason
    assert at_once.predicted_ms >= weighed.predicted_ms  # an upper bound on what the sample predicts
    # a longer job is weighed in full: forward's 600 frames cost more than the kernels
    monkeypatch.undo()
    assert "the whole frame taken as ground" not in auto.choose(scene, frame, 1.0, model, frames=600).reason


def _studio_choice(frames: int) -> auto.Choice:
    scene = load_preset(presets_dir() / "studio.json")
    frame = frame_inputs(scene, LightTable.from_scene(scene), (960, 600), 0.0)
    return auto.choose(scene, frame, 1.0, fallback_model("llvmpipe (LLVM 15.0.6, 256 bits)"), frames=frames)


def test_a_gamble_is_taken_only_where_it_can_win_more_than_it_risks():
    # studio over 350 frames (forward's job more than numba's load, so it is weighed in full): every mesh's check
    # risks numba's load and more than it could save at its floor
    choice = _studio_choice(350)
    assert choice.method == "forward" and choice.prepared_kinds == (), choice.explain()
    assert "at stake" in choice.explain()


def test_a_failed_uniform_check_spares_the_finer_meshes_expected_to_fail():
    # studio over 600 frames: 32 cells fail at about 65 steps, so 64 and 128 cells (about 16 and 4 expected,
    # over the budget) are not checked; without the estimate both checks would run and fail too
    choice = _studio_choice(600)
    assert "the check of 32 x 32 cells" in choice.prepared_kinds, choice.explain()
    assert not {"the check of 64 x 64 cells", "the check of 128 x 128 cells"} & set(choice.prepared_kinds)
    assert choice.explain().count("expected to fall as the cell's area") == 2, choice.explain()


def _busy(stop: threading.Event) -> None:
    x = 0
    while not stop.is_set():
        x = (x * 31 + 7) % 1000003  # a thread holding the GIL half the time: the clock of any timed step moves


@pytest.mark.parametrize("count,frames", [(2, 1), (16, 60), (128, 1), (128, 600)])
def test_the_same_pick_whatever_the_machine_is_doing(count, frames, uncalibrated, monkeypatch):
    scene = light_field(count)
    frame = frame_inputs(scene, LightTable.from_scene(scene), (640, 400), 0.0)
    model = fallback_model("llvmpipe (LLVM 15.0.6, 256 bits)")
    quiet = auto.choose(scene, frame, 1.0, model, frames=frames)  # numba's kernels loaded (or not) before: the same
    load_kernels()
    stop = threading.Event()
    threads = [threading.Thread(target=_busy, args=(stop,)) for _ in range(2)]
    for thread in threads:
        thread.start()
    try:
        busy = [auto.choose(scene, frame, 1.0, model, frames=frames) for _ in range(2)]
        import time

        def no_clock() -> float:
            raise AssertionError("a choice read the clock")

        for clock in ("perf_counter", "monotonic", "time", "process_time"):
            monkeypatch.setattr(time, clock, no_clock)
        clockless = auto.choose(scene, frame, 1.0, model, frames=frames)
        monkeypatch.undo()
    finally:
        stop.set()
        for thread in threads:
            thread.join()
    assert all(b == quiet for b in [*busy, clockless]), [b.explain() for b in busy]  # pick, costs, reasons
    assert all(b.explain() == quiet.explain() for b in busy)


def test_the_defaults_bytes_are_the_same_from_two_processes(tmp_path, uncalibrated):
    field = tmp_path / "field.json"
    from lighteditor.scene.presets import save_preset

    save_preset(light_field(300), field)  # culled is picked: binning, the kernels, the bins handed on
    _numba_loads_in(300.0)
    for preset in (default_preset(), field):
        outs = [tmp_path / f"{preset.stem}-{i}.png" for i in range(2)]
        for out in outs:
            done = subprocess.run([sys.executable, "-m", "lighteditor", "render", str(preset), "-o", str(out),
                                   "--size", "1920x1200", "-v"], capture_output=True, text=True, env=uncalibrated,
                                  timeout=300)
            assert done.returncode == 0, done.stderr
            picked = "forward" if preset == default_preset() else "culled"
            assert f"picked {picked}" in done.stderr, done.stderr  # each kind of pick, not two forwards
        assert outs[0].read_bytes() == outs[1].read_bytes()


@pytest.mark.gl
def test_what_was_prepared_for_the_pick_draws_its_first_frame(renderer, uncalibrated):
    from lighteditor.gpu.options import RenderOptions

    scene = light_field(300)
    _numba_loads_in(300.0)
    method = renderer.method("auto")
    method.forget()
    culled = renderer.method("culled")
    binned, adopted = culled.binned, method.adopted
    renderer.render(scene, (1920, 1200), 0.0, RenderOptions.parse("auto"))
    assert method.last_choice.method.startswith("culled"), method.last_choice.explain()
    assert method.adopted == adopted + 1 and culled.binned == binned  # the choice's bins, not binned again


@pytest.mark.gl
def test_bench_choice_tables_auto_against_the_best_pinned_job(renderer, uncalibrated, monkeypatch):
    from lighteditor.bench import choice
    from lighteditor.gpu.choosing import calibration

    # as a fresh process's, without starting one
    monkeypatch.setattr(calibration, "kernel_load_ms", lambda repetitions=3: 500.0)
    monkeypatch.setattr(choice, "SIZE", (64, 40))
    monkeypatch.setattr(choice, "ROUNDS", 1)
    monkeypatch.setattr(choice, "MAX_ROUNDS", 1)
    monkeypatch.setattr(choice, "STEADY_FRAMES", 1)
    monkeypatch.setattr(choice, "CHEAP_STEADY_FRAMES", 1)
    monkeypatch.setattr(choice, "STILL_PAIRS", 1)
    monkeypatch.setattr(choice, "STILL_SECONDS", 0.0)
    monkeypatch.setattr(choice, "JOB_PAIRS", 1)
    monkeypatch.setattr(choice, "DEAR_PAIRS", 1)
    monkeypatch.setattr(choice, "WARM_PAIRS", 1)
    monkeypatch.setattr(choice, "MOVING_FRAMES", 1)
    monkeypatch.setattr(choice, "choice_scenes", lambda: [("tutorial20", load_preset(default_preset()))])
    rows = choice.measure_choice(renderer.ctx, progress=lambda line: None)
    assert [r.frames for r in rows] == list(choice.JOBS)
    assert all(r.auto_pick == "forward" and r.best_ms > 0 and r.auto_ms > 0 for r in rows)
    table = choice.choice_table(rows)
    assert "| tutorial20 | 2 | 600 | forward |" in table and "jobs of 600 frames: worst" in table
