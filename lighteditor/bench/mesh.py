"""`lighteditor bench --mesh`: vertices against worst error, the adaptive mesh (vertex:max_error=E) against the
uniform ones (vertex:cells=K), on the tutorial, studio and grid64 presets, against the float64 reference."""

from __future__ import annotations

import time

from lighteditor.maths.accuracy import compare
from lighteditor.maths.reference import render_reference
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

PRESETS = ("tutorial20", "studio", "grid64")
UNIFORM = (4, 16, 64, 256)
ADAPTIVE = (8.0, 4.0, 2.0, 1.0)
SIZE = (320, 200)
TIME = 1.3


def mesh_table() -> str:
    from lighteditor.gpu.headless import headless_renderer
    from lighteditor.gpu.options import RenderOptions

    renderer = headless_renderer()
    lines = [f"Vertices against worst error at {SIZE[0]}x{SIZE[1]}, t = {TIME} s, against the float64 reference "
             "(errors in 8-bit steps; 'met': every cell within E at its samples, else the depth cap stopped it)", "",
             "| preset | mesh | vertices | worst | RMSE | met | build ms |", "|---|---|---:|---:|---:|---|---:|"]
    for name in PRESETS:
        scene = load_preset(presets_dir() / f"{name}.json")
        reference, mask = render_reference(scene, SIZE, TIME)
        for method in [f"vertex:cells={k}" for k in UNIFORM] + [f"vertex:max_error={e:g}" for e in ADAPTIVE]:
            options = RenderOptions.parse(method)
            started = time.perf_counter()
            image = renderer.render(scene, SIZE, TIME, options)
            ms = 1000 * (time.perf_counter() - started)
            result = compare(image, reference, mask)
            if options.max_error > 0:
                mesh = renderer.method("vertex").last_mesh
                vertices, met, build = mesh.vertex_count, "yes" if mesh.met else "no", f"{ms:.0f}"
            else:
                vertices, met, build = (options.cells + 1) ** 2, "", ""
            lines.append(f"| {name} | {method} | {vertices} | {result.max_steps} | {result.rmse_steps:.2f} | {met} "
                         f"| {build} |")
    return "\n".join(lines)
