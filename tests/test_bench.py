"""`lighteditor bench`: a few-second run (the hidden --smoke plan) writes the three files with sane contents.

No test asserts a time: only that times were measured, and what the accuracy columns must hold.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import pytest
from PIL import Image

from lighteditor.bench.chart import pareto_front
from lighteditor.bench.measure import measure_uploads
from lighteditor.bench.plan import FULL, QUICK, SMOKE, UPLOADS, BenchPlan
from lighteditor.bench.report import CSV_COLUMNS
from lighteditor.cli import main
from lighteditor.gpu.auto import candidates
from lighteditor.gpu.context import headless_current, renderer_name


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
