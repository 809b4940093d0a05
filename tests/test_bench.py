"""`lighteditor bench`: a few-second run (the hidden --smoke plan) writes the three files with sane contents.

No test asserts a time: only that times were measured, and what the accuracy columns must hold.
"""

from __future__ import annotations

import csv
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from lighteditor.bench.chart import ERROR_FLOOR, SCALING_TITLE, chart_points, front_points, pareto_front
from lighteditor.bench.measure import measure_uploads
from lighteditor.bench.oracle import OracleRow, guaranteed_here, is_adaptive, job_mean_ms, oracle_scenes
from lighteditor.bench.plan import FULL, QUICK, SMOKE, UPLOADS, BenchPlan
from lighteditor.bench.records import Results, Row
from lighteditor.bench.report import CSV_COLUMNS, write_results
from lighteditor.cli.commands import main
from lighteditor.gpu.auto import candidates
from lighteditor.gpu.context import headless_current, renderer_name
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.accuracy import compare
from lighteditor.maths.reference import render_reference
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir


@pytest.mark.gl
def test_smoke_bench_writes_csv_markdown_and_chart(tmp_path: Path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", "--smoke", "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert "| target | measured | met |" in printed.out and "method 1" in printed.out
    # the culled-against-forward ratio from the oracle's rounds, where both took turns frame by frame
    assert "x in the same rounds (" in printed.out and "x timed apart (" in printed.out
    assert "bench" in printed.err  # the progress bar

    with (out / "results.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == CSV_COLUMNS
    timed_only = [r for r in rows if r["rmse_steps"] == ""]
    auto_rows = [r for r in rows if r["method"] == "auto"]
    oracle_rows = [r for r in rows if r["method"] != "auto" and not r["scene"].startswith("field-")]
    rows = [r for r in rows if r["scene"].startswith("field-") and r["method"] in SMOKE.methods]
    assert len(rows) == len(SMOKE.methods) * len(SMOKE.counts)
    assert {r["method"] for r in rows} == set(SMOKE.methods)
    assert timed_only == []  # the spread field's culled row is timed by the main table, measured by the oracle
    assert any(r["method"] == "culled" and r["scene"] == "spread-64" and r["max_steps"] != "" for r in oracle_rows)
    # auto on every scene of the oracle: the fields, the spread field, the preset, the random scene
    assert {r["scene"] for r in auto_rows} == {"field-2", "field-16", "spread-64", "tutorial20", "random-0"}
    assert all(int(r["max_steps"]) <= SMOKE.max_error for r in auto_rows)
    # the plan's oracle methods and what auto weighs (vertex:max_error only where few lights make it cheap)
    weighed = {m for _, m, _ in candidates(SMOKE.max_error)}
    measured = {r["method"] for r in oracle_rows if r["rmse_steps"]}
    assert set(SMOKE.oracle_methods) | weighed == measured
    for row in rows:
        assert float(row["median_ms"]) > 0 and float(row["cpu_ms"]) > 0
        assert int(row["reps"]) == SMOKE.repetitions
        assert row["size"] == "96x54" and row["accuracy_size"] == "64x36"
        assert int(row["non_finite"]) == 0
        assert 0.0 <= float(row["mean_flip"]) < 1.0
        assert 0.0 <= float(row["within_one"]) <= 1.0
        assert float(row["rmse_steps"]) >= 0.0
        if row["method"] in ("forward", "culled"):
            assert int(row["max_steps"]) <= 1, row

    markdown = (out / "results.md").read_text()
    with headless_current() as ctx:
        measured_on = renderer_name(ctx)
    assert f"\n- GL: {measured_on}\n" in markdown and "on " + measured_on in printed.out
    for heading in ("## Targets", "## Every case", "## Light upload, CPU per frame", "## auto against the oracle"):
        assert heading in markdown
    assert markdown.count("\n| deferred:normals=u8,position=depth |") == len(SMOKE.counts)
    assert "auto never exceeds E = 1" in markdown and "| tutorial20 | 2 |" in markdown
    # the oracle compares a frame's time, so auto is asked for a job of many frames (a still's pick would be
    # forward's); it is held to the settings it may draw, the oracle shown beside
    assert SMOKE.oracle_job_frames > 1 and FULL.oracle_job_frames == 600
    assert (f"auto (choosing for a job of {SMOKE.oracle_job_frames} frames) within 1.25x of the fastest setting it "
            "may draw (its error guaranteed on the scene)") in markdown
    assert "for comparison: auto within 1.25x of the oracle" in markdown

    with Image.open(out / "speed_vs_accuracy.png") as image:
        assert image.format == "PNG"
        assert image.size[0] >= 1000 and image.size[1] >= 500


def test_missing_packages_say_how_to_install_them(tmp_path: Path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "flip_evaluator", None)  # import flip_evaluator now raises ImportError
    out = tmp_path / "bench"
    assert main(["bench", "--smoke", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'lighteditor[bench]'" in err[0]
    assert not out.exists()


def test_bench_oracle_names_a_scene_it_does_not_have(capsys):
    assert main(["bench", "--oracle", "random-2,nosuch"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no scene nosuch" in err[0] and "random-2" in err[0]


def _random_2() -> Scene:
    return dict(oracle_scenes(replace(SMOKE, random_scenes=3)))["random-2"]


def test_the_oracle_holds_auto_to_the_settings_it_may_draw():
    """The fastest setting that met E on random-2 as measured, vertex:cells=64, has no guarantee there (its check
    fails), so the target is held against what auto may draw; eps and budgets other than E's are measured only."""
    scene = _random_2()
    lights = LightTable.from_scene(scene)
    may = {m: guaranteed_here(m, scene, lights, 1.0, True) for m in
           ("forward", "culled:budget=0.75", "vertex:max_error=0.75", "vertex:cells=64", "vertex:cells=128",
            "culled", "culled:eps=0.002")}
    assert may == {"forward": True, "culled:budget=0.75": True, "vertex:max_error=0.75": True,
                   "vertex:cells=64": False, "vertex:cells=128": True, "culled": False, "culled:eps=0.002": False}
    # beyond 32 lights auto builds and checks no mesh (the CPU would take seconds): none is held against it
    grid = load_preset(presets_dir() / "grid64.json")
    grid_lights = LightTable.from_scene(grid)
    assert [guaranteed_here(m, grid, grid_lights, 1.0, True) for m in
            ("vertex:max_error=0.75", "vertex:cells=128", "culled:budget=0.75")] == [False, False, True]


@pytest.mark.gl
def test_a_uniform_mesh_whose_check_fails_is_off_by_more_than_e_on_another_ground(renderer, tmp_path: Path):
    """Why the oracle's pick on random-2 is not aimed at: over the bench's checker vertex:cells=64 measures within
    one step, but the same lights over a plain ground of 209/255 (where the checker's filtered edges pass through
    values like it) put it two steps off, and the 128 cells whose check passes stay within one."""
    Image.fromarray(np.full((4, 4, 3), 209, np.uint8)).save(tmp_path / "grey.png")
    scene = _random_2()
    grey = replace(scene, ground=replace(scene.ground, texture=str(tmp_path / "grey.png")))
    size = (960, 600)
    steps = {}
    for name, drawn in (("checker", scene), ("grey", grey)):
        reference = render_reference(drawn, size)
        for method in ("vertex:cells=64", "vertex:cells=128"):
            image = renderer.render(drawn, size, 0.0, RenderOptions.parse(method))
            steps[name, method] = compare(image, *reference).max_steps
    assert steps == {("checker", "vertex:cells=64"): 1, ("checker", "vertex:cells=128"): 1,
                     ("grey", "vertex:cells=64"): 2, ("grey", "vertex:cells=128"): 1}


@pytest.mark.gl
def test_a_moving_scene_s_mesh_is_timed_over_the_job(renderer):
    """job_mean_ms draws the job's frames in a row on a renderer of its own: the mesh is built and rebuilt as
    the lights move, which the oracle's few frames near t = 0 do not show."""
    scene = _random_2()
    lights = LightTable.from_scene(scene)
    plan = replace(SMOKE, timing_size=(64, 40))
    assert scene.has_motion
    # its first mesh holds about five seconds, then its lights leave it: built again over six seconds of the job
    timing = job_mean_ms(renderer.ctx, plan, scene, lights, "vertex:max_error=0.75", 360)
    assert timing.mean_ms > 0.0 and timing.meshes_built > 1
    assert is_adaptive("vertex:max_error=0.75") and not is_adaptive("vertex:cells=64") and not is_adaptive("forward")


def test_bench_docs_belongs_to_the_main_run(tmp_path: Path, capsys):
    """--docs writes the page of the run that measures every method: with another bench it is one line, no file."""
    assert main(["bench", "--tutorial", "--docs", str(tmp_path / "docs")]) == 2  # a usage error
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--tutorial" in err[0] and "--docs" in err[0]
    assert not (tmp_path / "docs").exists()


def test_the_real_plans_cover_every_method_light_count_and_upload():
    for plan in (QUICK, FULL):
        assert plan.counts == (2, 16, 128, 1024) and plan.grid64
        assert plan.timing_size == (1280, 720)
        assert plan.repetitions >= 5 and plan.warmup >= 1
        assert {m.partition(":")[0] for m in plan.methods} == {"forward", "vertex", "culled", "deferred"}
        assert "forward" in plan.methods and "culled" in plan.methods  # the targets' rows
        assert plan.upload_counts == (2, 64, 1024)
    forward_uploads = {m.partition("upload=")[2] for m in FULL.methods if m.startswith("forward:upload=")}
    assert forward_uploads == {"uniforms", "arrays", "texture"}  # and `forward` itself is the block


@pytest.mark.gl
def test_method_1_and_2_compile_and_upload_1024_lights(renderer):
    """llvmpipe's 16384 fragment uniform components hold 1024 lights of method 1 and method 2."""

    class Bar:
        def set_postfix_str(self, _text: str) -> None:
            pass

        def update(self) -> None:
            pass

    plan = BenchPlan("one", methods=(), upload_counts=(1024,), upload_repetitions=3)
    rows = list(measure_uploads(renderer, plan, Bar()))
    assert [r.storage for r in rows] == list(UPLOADS)
    assert all(r.lights == r.requested == 1024 and not r.note and r.median_us > 0 for r in rows)


def test_pareto_front_keeps_the_points_nothing_beats():
    points = [(10.0, 1.0), (5.0, 2.0), (20.0, 0.5), (12.0, 1.5), (5.0, 3.0), (30.0, 0.5)]
    assert pareto_front(points) == [(5.0, 2.0), (10.0, 1.0), (20.0, 0.5)]


def _small_results() -> Results:
    """A bench result made by hand (no GL, no timing): two fields and a preset, every family and auto."""
    results = Results(SMOKE, "test GL 1.0")
    cases = {  # scene -> (lights, [(method, ms, rmse, worst)])
        "field-2": (2, [("forward", 2.0, 0.01, 1), ("vertex:cells=4", 0.5, 3.0, 20), ("culled", 3.0, 0.2, 1),
                        ("auto", 0.9, 0.3, 1)]),
        "field-16": (16, [("forward", 8.0, 0.0, 0), ("culled", 4.0, 0.4, 1), ("culled:eps=0.02", 3.5, 2.5, 4),
                          ("deferred:normals=u8,position=depth", 9.0, 0.5, 1), ("auto", 4.1, 0.4, 1)]),
        "tutorial20": (2, [("forward", 1.0, 0.02, 1), ("vertex:cells=4", 0.4, 5.0, 36), ("auto", 1.1, 0.02, 1)]),
    }
    for scene, (lights, rows) in cases.items():
        for method, ms, rmse, worst in rows:
            results.rows.append(Row(method, scene, lights, "96x54", ms, ms / 2, 1, "64x36", rmse, worst, 0.9,
                                    0.01, 0))
        pick = {"field-2": "vertex:max_error=0.75", "field-16": "culled:budget=0.75"}.get(scene, "forward")
        results.oracle.append(OracleRow(scene, lights, "forward", 1.0, 1, pick, 1.0, 1, 1.0, pick, 1.0,
                                        None, None, None))
    results.rows.append(Row("culled", "spread-64", 64, "96x54", 5.0, 2.0, 1))  # timed only: no error, no point
    return results


def test_the_charts_draw_a_panel_per_scene_and_hover_names_each_point(tmp_path: Path):
    results = _small_results()
    panels = chart_points(results)
    assert list(panels) == ["field-2", "field-16", "tutorial20"]  # the timed-only spread row has no error
    # field-2's front: vertex (fastest), auto, forward (most accurate); culled is beaten by forward on both
    assert [p.method for p in front_points(panels["field-2"])] == ["vertex:cells=4", "auto", "forward"]
    assert [p.setting for p in front_points(panels["field-2"])] == ["cells=4", "auto -> vertex:max_error=0.75",
                                                                     "(defaults)"]
    assert min(p.rmse for p in panels["field-16"]) == ERROR_FLOOR  # forward's 0 drawn on the log axis

    (tmp_path / "docs").mkdir()
    write_results(results, tmp_path, docs=tmp_path / "docs", command="lighteditor bench --docs docs")
    for folder in (tmp_path, tmp_path / "docs"):
        with Image.open(folder / "speed_vs_accuracy.png") as image:
            assert image.format == "PNG" and image.size[0] >= 1000 and image.size[1] >= 350  # 4 panels, 1 row
        html = (folder / "speed_vs_accuracy.html").read_text()
        assert "<script src=" not in html and "Plotly.newPlot" in html  # self-contained: plotly.js inlined
        traces = html.split("Plotly.newPlot(", 1)[1].split(",", 1)[1].lstrip()  # after the div's id
        figure, _ = json.JSONDecoder().raw_decode(traces)
        hovered = [trace for trace in figure if trace.get("customdata")]
        assert "customdata[1]" in hovered[0]["hovertemplate"] and "ms per frame" in hovered[0]["hovertemplate"]
        shown = {(p[3], p[0], p[1]) for trace in hovered for p in trace["customdata"]}
        assert ("field-16", "deferred", "normals=u8,position=depth") in shown
        assert ("field-16", "auto", "auto -> culled:budget=0.75") in shown
        assert len(shown) == sum(len(points) for points in panels.values())  # every point, once
        for title in ("field-2 (2 lights)", "field-16 (16 lights)", "tutorial20 (2 lights)", SCALING_TITLE):
            assert title in html
    page = (tmp_path / "docs" / "benchmarks.md").read_text()
    assert "- GL renderer: test GL 1.0\n" in page and "- command: `lighteditor bench --docs docs`" in page
    assert "](speed_vs_accuracy.html)" in page and "](speed_vs_accuracy.png)" in page
    assert "## Targets" in page and "| auto never exceeds E = 1" in page
