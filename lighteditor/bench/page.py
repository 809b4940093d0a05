"""docs/benchmarks.md as `lighteditor bench --docs DIR` writes it: what the bench measures and how to read it
(fixed text, below), then one run's figures with its date, machine and GL renderer. Never edited by hand: a rerun
replaces the page and both charts together, so the figures and the pictures always come from the same run."""

from __future__ import annotations

import os
import platform
from datetime import UTC, datetime
from pathlib import Path

from lighteditor.bench.records import Results

GENERATED_NOTE = "<!-- written by `lighteditor bench --docs`; rerun it rather than editing this page -->"

INTRO = """\
`lighteditor bench [--quick] [--out DIR] [--docs DIR]` runs every method and setting over light fields of 2, 16,
128 and 1024 small lights (range 2, on a 40 x 40 ground), grid64, and (full run) 4096 and 10,000 lights at the 1024
field's density. Per case: median ms per frame at 1280x720 (after warm-up, `ctx.finish()` and a wall clock, at least
5 frames), the CPU-side ms until the draw call returned, and, at 320x180 against the float64 reference, RMSE and
worst error in 8-bit steps and mean FLIP (`flip-evaluator`). It writes `results.csv`, `results.md` and the charts
into `--out` (default `bench-results/`; the editor's *Accuracy* window shows the latest chart there), and with
`--docs DIR` this page and its charts into DIR. The full run takes about 15 minutes on a quiet 2-core machine (the
oracle's references of 4096 and 10,000 lights are most of it), `--quick` about 3 (without the spread fields).
Its plotting and FLIP packages are the `bench` extra: `bash scripts/setup bench && .venv/bin/lighteditor bench
--quick` (`scripts/test` installs them too). The bench calibrates auto first when this GL has no cached constants.

Then, for every bench scene (the fields, the spread fields, grid64, tutorial20, studio, torches and seeded random
scenes), auto against the oracle (`lighteditor/bench/oracle.py`): the oracle is the fastest setting measured there
that met E = 1, "guaranteed" the fastest of the settings auto weighs (those with a guarantee), then auto's pick
with its measured time and error, and the culled budget's work efficiency (evaluations done against the least a
method that skips must do: below 1 where approximating far lights does better than any skipping). There every
setting and auto take turns frame by frame (so the machine's load drifts alike over all of them), 15 rounds where
a round is quick, ranked by **mean** frame time (a clip costs a frame's average; a median hides a frame that is
dear once in a few, such as a mesh rebuilt every few frames), and errors are measured at the timing size (1280x720)
for scenes of up to 64 lights, at 320x180 beyond. Above 2000 lights forward and deferred are not timed, and above
128 lights deferred under a budget is not (minutes a frame), though auto weighs them.

Timings drift 20% and more between runs on a shared machine: compare within one run, as ratios.

Other benches print their table and write no file: `lighteditor bench --tutorial` (GPU forward against the numpy
reference on the tutorial preset at 1920x1200), `--mesh` (adaptive against uniform meshes: vertices, worst error,
RMSE, met, build ms), `--oracle random-2,tutorial20` (auto against the oracle on those scenes only), `--calibrate`
(auto's cost model, measured on this GL and cached), `--output` (frames per second to PNG: the plain loop, the
overlapped pipeline with zlib's default and RLE strategies, and the render-and-read-back ceiling; `--jobs` 1 against
2 on a batch) and `xvfb-run -a lighteditor bench --editor` (the editor's frame times against an empty hello_imgui
window measured first and last in the same run, per preset and interaction, wall clock and CPU, the idle editor's
CPU use, and at 10,000 lights what a committed edit, an undo and a redo cost on the UI thread).

## Reading the chart

A panel per scene: ms per frame (x) against RMSE in 8-bit steps (y), both on log axes, so lower left is better. The
colour is the method family, the shape's fill its setting; the ringed points on the dashed staircase are the scene's
Pareto front (no other setting is both faster and more accurate), each labelled with its setting, auto's as the
setting it picked. The last panel is lights against ms on the light fields: the dotted line is "proportional to the
light count"; forward follows it, culled stays far below it. [The interactive chart](speed_vs_accuracy.html) holds
the same panels (one self-contained HTML file): hover a point for its method, setting, ms and error.

## Which method when

Say the error you accept and let auto pick; it is the default. With E = 1 it takes the adaptive vertex mesh where
few lights make its mesh cheap and every drawn triangle meets E - 1/4 (still lights, and moving ones where the kept
mesh holds for a while, re-checked every frame on the GPU); culled under the budget from a few dozen lights to
thousands (tiles of 32 pixels for a few dozen, 16 beyond); and forward or culled at 32 pixels, whichever its model
predicts cheaper, for a few lights that move fast (the tutorial, torches: their mesh holds a tenth of a second, and
its rebuild costs more than it saves). By hand: `forward` for the exact baseline and bit-identical output;
`culled:budget=B` for many lights with real falloff at a stated error; `vertex:cells=K` for a quick preview (auto
weighs K = 16 to 128 only where its check passes); `culled:eps=X` bounds each skipped light, not their sum;
`deferred` is there to measure the G-buffer's precision trade-offs, not to win on a CPU rasteriser.
"""


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.partition(":")[2].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_line() -> str:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "unknown"
    return (f"{cpu_model()}, {os.cpu_count()} CPUs, {platform.system()} {platform.release()}, Python "
            f"{platform.python_version()}; load average (1, 5, 15 min) {load} at the end of the run")


def benchmarks_page(results: Results, command: str, run_markdown: str) -> str:
    """The page: the fixed text, then the run (run_markdown: report.markdown's sections without its heading)."""
    header = [
        "# Benchmarks",
        "",
        GENERATED_NOTE,
        "",
        INTRO,
        "## This run",
        "",
        f"- command: `{command}`",
        f"- date: {datetime.now(UTC):%Y-%m-%d %H:%M} UTC",
        f"- machine: {machine_line()}",
        f"- GL renderer: {results.renderer}",
        "",
        *([] if results.plan.name == "full" else [
            f"This page is from the {results.plan.name} plan, a smaller run than the full one (its sizes and "
            "frame counts are below): its figures show the shape of the results, not their size. `lighteditor "
            "bench --docs docs` writes the full run's page.", ""]),
        "![Speed against accuracy, a panel per scene, from this run](speed_vs_accuracy.png)",
        "",
        "[Interactive version](speed_vs_accuracy.html) (hover for method, setting, ms and error).",
        "",
    ]
    return "\n".join(header) + "\n" + run_markdown
