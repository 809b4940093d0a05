"""lighteditor bench: dispatch to the editor's frame times, the tutorial table or the method comparison."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from lighteditor.gpu.choosing.cost_model import CostModel


def run_bench(quick: bool, out: Path, tutorial_only: bool, smoke: bool = False, editor: bool = False,
              calibrate: bool = False, mesh: bool = False, oracle: list[str] | None = None,
              docs: Path | None = None, tree: bool = False, editor_lights: int | None = None) -> int:
    if editor and editor_lights:  # a window, not the headless context
        from lighteditor.bench.editor_frames import EDIT_VIEWPORT, activity_cost_table, edit_cost_table

        print(edit_cost_table(editor_lights) + "\n\n" + activity_cost_table(editor_lights, EDIT_VIEWPORT))
        return 0
    if editor:
        from lighteditor.bench.editor_frames import editor_table

        print(editor_table())
        return 0
    from lighteditor.gpu.context import headless_current

    with headless_current():
        if calibrate:
            return _calibrate()
        if mesh:
            from lighteditor.bench.mesh import mesh_table

            print(mesh_table())
            return 0
        if tree:
            from lighteditor.bench.tree import run_tree_bench

            return run_tree_bench("smoke" if smoke else "quick" if quick else "full")
        if oracle:
            from lighteditor.bench.methods import run_oracle

            return run_oracle(oracle, quick)
        return _run(quick, out, tutorial_only, smoke, docs)


def _calibrate() -> int:
    """auto's cost model, measured again on this GL and cached."""
    from lighteditor.gpu.auto import calibrate, calibration_path, save_model
    from lighteditor.gpu.context import headless_context, renderer_name

    ctx = headless_context()
    model = calibrate(ctx, renderer_name(ctx))
    save_model(model)
    print(f"auto's cost model for {model.renderer} ({model.seconds:.1f} s), written to {calibration_path()}:")
    print("  a frame's GPU share (ms per frame, per million pixels, per million evaluations) and its worst miss:")
    for family, constants in model.constants.items():
        print(f"  {family:<12} " + "  ".join(f"{c:10.4g}" for c in constants) + f"   {_miss(model, family)}")
    print("  preparations (cost_model.PREPARATIONS: ms, then per unit of each input) and their worst miss:")
    for kind, constants in model.preparation.items():
        print(f"  {kind:<12} " + "  ".join(f"{c:10.4g}" for c in constants) + f"   {_miss(model, kind)}")
    return 0


def _miss(model: CostModel, name: str) -> str:
    miss = model.misses.get(name)
    return "" if miss is None else f"off by at most {100 * miss:.0f}%"


def _run(quick: bool, out: Path, tutorial_only: bool, smoke: bool, docs: Path | None) -> int:
    if tutorial_only:
        from lighteditor.bench.tutorial import tutorial_table

        print(tutorial_table())
        return 0
    from lighteditor.bench.methods import run_methods
    from lighteditor.bench.plan import SMOKE

    return run_methods(quick=quick, out=out, plan=SMOKE if smoke else None, docs=docs)
