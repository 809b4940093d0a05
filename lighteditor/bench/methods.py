"""`lighteditor bench`: every method and setting, speed against accuracy, on scenes made for it.

Per case: the median wall-clock ms per frame at the plan's timing size (ctx.finish() after each frame, after
warm-up), the CPU-side ms (until the draw call returned), and the accuracy of one frame at the accuracy size
against the float64 reference: RMSE and worst error in 8-bit steps, the fraction within one step, mean FLIP over
the ground, and the count of non-finite float pixels. Also the CPU cost of each light upload per frame.

bench.plan says what runs, bench.measure measures it, bench.report (with bench.chart) writes results.csv,
results.md and the charts (speed_vs_accuracy.png and .html), and with --docs the docs page (bench.page). All
figures come from one run on one machine: compare them as ratios
(timings on shared machines drift by 20% run to run).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from lighteditor.bench.measure import measure_plan
from lighteditor.bench.plan import FULL, QUICK, SMOKE, BenchPlan
from lighteditor.bench.report import CHART_HTML, CHART_PNG, PAGE, summary_text, write_results

INSTALL_HINT = "the bench needs matplotlib, plotly and flip-evaluator: pip install 'lighteditor[bench]'"


class BenchDependencyError(RuntimeError):
    """matplotlib, plotly or flip-evaluator is missing; the message says how to install them."""


def run_methods(quick: bool, out: Path, plan: BenchPlan | None = None, docs: Path | None = None) -> int:
    """The command: run the plan, write the files, print the targets and the upload table."""
    flip = _require_dependencies()
    plan = plan or (QUICK if quick else FULL)
    out.mkdir(parents=True, exist_ok=True)
    if docs is not None:
        docs.mkdir(parents=True, exist_ok=True)
    results = measure_plan(plan, flip)
    flags = {FULL.name: "", QUICK.name: " --quick", SMOKE.name: " --smoke"}
    command = "lighteditor bench" + flags.get(plan.name, f" (plan {plan.name})")
    write_results(results, out, docs, command + (f" --docs {docs}" if docs is not None else ""))
    print(summary_text(results))
    written = [out / name for name in ("results.csv", "results.md", CHART_PNG, CHART_HTML)]
    if docs is not None:
        written += [docs / name for name in (PAGE, CHART_PNG, CHART_HTML)]
    print(f"\nwrote {', '.join(map(str, written))} in {results.seconds:.0f} s")
    return 0


def run_oracle(names: list[str], quick: bool) -> int:
    """`bench --oracle NAMES`: auto against the oracle on those of the plan's oracle scenes only; its table."""
    import sys

    from tqdm import tqdm

    from lighteditor.bench.measure import accuracy_case, time_case
    from lighteditor.bench.oracle import measure_oracle, oracle_scenes, oracle_table
    from lighteditor.bench.records import Results
    from lighteditor.gpu.context import renderer_name
    from lighteditor.gpu.headless import headless_renderer

    flip = _require_dependencies()
    plan = QUICK if quick else FULL
    known = [name for name, _ in oracle_scenes(plan)]
    unknown = [name for name in names if name not in known]
    if unknown:
        print(f"bench --oracle: no scene {', '.join(unknown)} (the scenes: {', '.join(known)})", file=sys.stderr)
        return 1
    renderer = headless_renderer()
    results = Results(plan, renderer_name(renderer.ctx))
    with tqdm(total=len(names), desc="oracle", unit="scene", file=sys.stderr, dynamic_ncols=True) as bar:
        measure_oracle(renderer, plan, flip, results, bar, time_case, accuracy_case, only=names)
    print("\n".join(oracle_table(results.oracle, plan.max_error)))
    for name in (r.scene for r in results.oracle):  # every setting timed there: ms (max steps)
        rows = sorted((r for r in results.rows if r.scene == name), key=lambda r: r.median_ms)
        print(f"{name}: " + ", ".join(f"{r.method} {r.median_ms:.1f} ({r.max_steps})" for r in rows))
    return 0


def _require_dependencies() -> Callable:
    try:
        import flip_evaluator
        import matplotlib  # noqa: F401
        import plotly  # noqa: F401
    except ImportError as error:
        raise BenchDependencyError(f"{INSTALL_HINT} ({error})") from None
    return flip_evaluator.evaluate


