"""What `lighteditor bench` reports: results.csv, results.md (targets, every case, the upload table), the charts
(PNG and interactive HTML), the docs page (bench.page) and the summary it prints. Reads the measured records;
measures nothing."""

from __future__ import annotations

import csv
import io
import os
import platform
from dataclasses import asdict
from datetime import UTC, datetime
from pathlib import Path

from lighteditor.bench.chart import speed_vs_accuracy_html, speed_vs_accuracy_png
from lighteditor.bench.page import benchmarks_page
from lighteditor.bench.plan import UPLOADS
from lighteditor.bench.records import Results
from lighteditor.scene.falloff import CULL_THRESHOLD
from lighteditor.util.atomic import write_atomically

CSV_COLUMNS = ("method", "lights", "scene", "size", "median_ms", "cpu_ms", "reps", "accuracy_size",
               "rmse_steps", "max_steps", "within_one", "mean_flip", "non_finite")


CHART_PNG, CHART_HTML, PAGE = "speed_vs_accuracy.png", "speed_vs_accuracy.html", "benchmarks.md"


def write_results(results: Results, out: Path, docs: Path | None = None, command: str = "lighteditor bench") -> None:
    """results.csv, results.md and both charts into out; with docs, also the docs page and both charts there."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in results.rows:
        writer.writerow({k: _csv_value(v) for k, v in asdict(row).items()})
    write_atomically(out / "results.csv", buffer.getvalue().encode())
    write_atomically(out / "results.md", markdown(results).encode())
    png, html = speed_vs_accuracy_png(results), speed_vs_accuracy_html(results).encode()
    for folder in (out, docs) if docs is not None else (out,):
        write_atomically(folder / CHART_PNG, png)
        write_atomically(folder / CHART_HTML, html)
    if docs is not None:
        write_atomically(docs / PAGE, benchmarks_page(results, command, run_sections(results)).encode())


def _csv_value(value: object) -> object:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return value


def _fmt(value: float | int | None, digits: int = 2) -> str:
    if value is None:
        return "-"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}f}"


def markdown(results: Results) -> str:
    return "\n".join([
        f"# lighteditor bench ({results.plan.name})",
        "",
        f"- GL: {results.renderer}",
        f"- machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC",
        run_sections(results),
    ])


def run_sections(results: Results) -> str:
    """The run's figures as markdown: how it was measured, the targets, auto against the oracle, every case and
    the upload table (results.md and the docs page share them)."""
    plan = results.plan
    lines = [
        f"- plan: {plan.name}",
        f"- timing at {plan.timing_size[0]}x{plan.timing_size[1]}: median of {plan.repetitions} frames after "
        f"{plan.warmup} warm-up, ctx.finish() and a wall clock; CPU ms = until the draw call returned",
        f"- accuracy at {plan.accuracy_size[0]}x{plan.accuracy_size[1]} against the float64 reference, over the "
        "ground's interior; errors in 8-bit steps; FLIP = mean LDR FLIP over the ground",
        f"- run time {results.seconds:.0f} s",
        "",
        "## Targets",
        "",
        *targets_table(results),
        "",
        *_oracle_section(results),
        "## Every case",
        "",
        "| method | scene | lights | ms/frame | CPU ms | reps | RMSE | max | within 1 | FLIP | non-finite |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results.rows:
        lines.append(f"| {r.method} | {r.scene} | {r.lights} | {r.median_ms:.1f} | {r.cpu_ms:.2f} | {r.reps} "
                     f"| {_fmt(r.rmse_steps, 3)} | {_fmt(r.max_steps)} | {_fmt(r.within_one, 4)} "
                     f"| {_fmt(r.mean_flip, 4)} | {_fmt(r.non_finite)} |")
    lines += ["", "## Light upload, CPU per frame", "", *upload_table(results), ""]
    return "\n".join(lines)


def _oracle_section(results: Results) -> list[str]:
    if not results.oracle:
        return []
    from lighteditor.bench.oracle import oracle_table

    return ["## auto against the oracle", "",
            "The oracle is the fastest setting measured on the scene in this run whose worst error met E; "
            f"auto's pick is made at the timing size for a job of {results.plan.oracle_job_frames} frames (a frame's "
            "time is what is compared; a moving scene's adaptive mesh is timed over such a job, its rebuilds "
            "counted), its error measured at the accuracy size. auto is held to the fastest setting it may draw "
            "(\"fastest guaranteed\"): the oracle can be a setting whose error nothing bounds.", "",
            *oracle_table(results.oracle, results.plan.max_error), ""]


def upload_table(results: Results) -> list[str]:
    counts = sorted({u.requested for u in results.uploads})
    lines = ["| upload | " + " | ".join(f"{n} lights (µs)" for n in counts) + " |",
             "|---|" + "---:|" * len(counts)]
    names = {"uniforms": "method 1: uniform per field per light", "arrays": "method 2: array per field",
             "block": "uniform block (std140)", "texture": "texture (RGBA32F)"}
    for storage in UPLOADS:
        cells = []
        for n in counts:
            row = next((u for u in results.uploads if u.storage == storage and u.requested == n), None)
            cells.append("-" if row is None else f"{row.median_us:.1f}" + ("" if row.lights == n else
                                                                        f" (at {row.lights})"))
        lines.append(f"| {names[storage]} | " + " | ".join(cells) + " |")
    lines += [f"\n{u.storage}: {u.note}" for u in results.uploads if u.note]
    return lines


def targets_table(results: Results) -> list[str]:
    """The issue's targets, computed from this run's rows (a dash where the plan did not measure it)."""
    rows = []
    forward = [r for r in results.rows if r.method.startswith("forward") and r.max_steps is not None]
    if forward:
        worst = max(r.max_steps for r in forward)  # type: ignore[type-var]
        rows.append(("forward: worst error <= 1 step (every upload, every scene)", f"{worst} steps", worst <= 1))
    grid = results.find("culled", "grid64")
    if grid is not None and grid.max_steps is not None:
        rows.append(("culled (budget 0.5): worst error <= 1 step on grid64", f"{grid.max_steps} steps",
                     grid.max_steps <= 1))
    fields = [r for r in results.rows if r.method == "culled" and r.max_steps is not None
              and r.scene.startswith(("field-", "spread-"))]
    if fields:
        worst_field = max(fields, key=lambda r: r.max_steps or 0)
        largest = max(r.lights for r in fields)
        rows.append((f"culled:budget=0.5 worst <= 1 step on every field up to {largest} lights",
                     f"{worst_field.max_steps} steps (worst: {worst_field.scene})", (worst_field.max_steps or 0) <= 1))
    eps = results.find(f"culled:eps={CULL_THRESHOLD}", f"field-{max(results.plan.counts, default=0)}")
    if eps is not None and eps.max_steps is not None:
        rows.append((f"for comparison: culled at eps = 1/{round(1 / CULL_THRESHOLD)} on {eps.scene} (bounds each "
                     "skipped light, not their sum)", f"{eps.max_steps} steps", True))
    biggest = max(results.plan.counts, default=0)
    fwd, cul = results.find("forward", f"field-{biggest}"), results.find("culled", f"field-{biggest}")
    if fwd is not None and cul is not None:
        scene = f"field-{biggest}"
        apart = fwd.median_ms / cul.median_ms
        text = f"{apart:.1f}x timed apart ({fwd.median_ms:.0f} vs {cul.median_ms:.0f} ms)"
        ratio = apart
        together = results.together.get(("forward", scene)), results.together.get(("culled", scene))
        if None not in together:  # the oracle timed both in the same rounds: that ratio decides
            ratio = together[0] / together[1]
            text = (f"{ratio:.1f}x in the same rounds ({together[0]:.0f} vs {together[1]:.0f} ms); "
                    f"{text}")
        rows.append((f"culled (budget 0.5) >= 10x faster than forward, {biggest} small lights at {fwd.size}",
                     text, ratio >= 10))
    for prefix, what in (("field-", "on field-N's 40 x 40 ground"), ("spread-", "at field-1024's density")):
        series = results.series(prefix)
        if len(series) >= 2:
            (n0, ms0), (n1, ms1) = series[0], series[-1]
            growth = (ms1 / ms0) / (n1 / n0)
            text = ", ".join(f"{n}: {ms:.0f}" for n, ms in series)
            rows.append((f"culled ms grows far slower than the light count, {what} (ms ratio / light ratio)",
                         f"{growth:.3f} ({text} ms)", growth < 0.25))
    from lighteditor.bench.oracle import oracle_targets

    rows += oracle_targets(results)
    block = next((u for u in results.uploads if u.storage == "block" and u.requested == 1024), None)
    method1 = next((u for u in results.uploads if u.storage == "uniforms" and u.requested == 1024), None)
    if block is not None and method1 is not None:
        ratio = method1.median_us / block.median_us
        rows.append(("upload at 1024 lights: block >= 20x cheaper than method 1",
                     f"{ratio:.0f}x ({method1.median_us:.0f} vs {block.median_us:.1f} µs)", ratio >= 20))
    lines = ["| target | measured | met |", "|---|---|---|"]
    lines += [f"| {what} | {value} | {'yes' if ok else 'NO'} |" for what, value, ok in rows]
    return lines



def summary_text(results: Results) -> str:
    from lighteditor.bench.oracle import oracle_table

    lines = [f"lighteditor bench ({results.plan.name}) on {results.renderer}", "", *targets_table(results), "",
             "Light upload, CPU per frame:", "", *upload_table(results)]
    if results.oracle:
        lines += ["", "auto against the oracle:", "", *oracle_table(results.oracle, results.plan.max_error)]
    return "\n".join(lines)
