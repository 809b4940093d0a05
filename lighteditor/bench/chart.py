"""The bench's chart: ms per frame against error, and lights against ms (matplotlib, Agg, no display)."""

from __future__ import annotations

import io

from lighteditor.bench.records import Results, Row
from lighteditor.gpu.registry import REGISTRY

ERROR_FLOOR = 0.01  # RMSE steps drawn at least this high: a log axis cannot show 0
FILLS = ("full", "none", "left", "bottom", "right", "top")  # its setting, in the plan's order


def marker_styles(methods: list[str]) -> dict[str, dict[str, str]]:
    """A shape per method family and a fill style per setting within it (at most six settings each)."""
    styles: dict[str, dict[str, str]] = {}
    seen: dict[str, int] = {}
    for method in methods:
        family = method.partition(":")[0]
        index = seen.get(family, 0)
        seen[family] = index + 1
        spec = REGISTRY.get(family)
        styles[method] = {"marker": spec.marker if spec else "*", "fillstyle": FILLS[index % len(FILLS)]}
    return styles


def pareto_front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other point beats on both time and error (lower is better for both), fastest first."""
    front: list[tuple[float, float]] = []
    for ms, error in sorted(points):
        if not front or error < front[-1][1]:
            front.append((ms, error))
    return front


def _series_name(row: Row) -> str:
    return f"{row.lights} lights" + (f" ({row.scene})" if not row.scene.startswith("field-") else "")


def speed_vs_accuracy_png(results: Results) -> bytes:
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    rows = [r for r in results.rows if r.rmse_steps is not None]
    methods = list(dict.fromkeys(r.method for r in results.rows))
    style = marker_styles(methods)
    series = sorted({(r.lights, _series_name(r)) for r in rows})
    palette = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666")
    colour = {name: palette[i % len(palette)] for i, (_, name) in enumerate(series)}

    figure = Figure(figsize=(15, 7), dpi=100, layout="constrained")
    speed, scaling = figure.subplots(1, 2, width_ratios=(3, 2))
    for _, name in series:
        members = [r for r in rows if _series_name(r) == name]
        for r in members:
            speed.plot(r.median_ms, max(r.rmse_steps, ERROR_FLOOR), linestyle="", markersize=8,  # type: ignore[type-var]
                       color=colour[name], markeredgewidth=1.2, alpha=0.9, **style[r.method])
        front = pareto_front([(r.median_ms, max(r.rmse_steps, ERROR_FLOOR)) for r in members])  # type: ignore[type-var]
        xs, ys = zip(*front, strict=True)
        speed.step(xs, ys, where="post", color=colour[name], linewidth=1.0, linestyle="--", alpha=0.8)
        speed.scatter(xs, ys, s=170, facecolors="none", edgecolors=colour[name], linewidths=1.4)
    speed.set_xscale("log")
    speed.set_yscale("log")
    width, height = results.plan.timing_size
    speed.set_xlabel(f"ms per frame at {width}x{height} (median, wall clock after ctx.finish)")
    speed.set_ylabel(f"RMSE against the float64 reference, 8-bit steps (drawn at >= {ERROR_FLOOR})")
    speed.set_title("speed against accuracy: lower left is better; rings and dashes: Pareto front per light count")
    speed.grid(True, which="both", alpha=0.25)
    method_keys = [Line2D([], [], linestyle="", color="#333333", markersize=7, label=m, **style[m])
                   for m in methods if any(r.method == m for r in rows)]
    series_keys = [Line2D([], [], marker="o", linestyle="", color=colour[name], label=name) for _, name in series]
    first = speed.legend(handles=method_keys, title="method", fontsize=7, title_fontsize=8, loc="upper right")
    speed.add_artist(first)
    speed.legend(handles=series_keys, title="series", fontsize=8, title_fontsize=8, loc="lower left")

    others = False
    for method in methods:
        points = results.series("field-", method)
        if len(points) < 2:
            continue
        xs, ys = zip(*points, strict=True)
        if method in ("forward", "culled"):
            scaling.plot(xs, ys, linewidth=2.2, label=method, markersize=7, **style[method])
        else:
            scaling.plot(xs, ys, linewidth=0.8, alpha=0.45, color="#888888", markersize=5,
                         label=None if others else "other methods and settings", **style[method])
            others = True
        if method == "forward":
            scaling.plot(xs, [ys[0] * x / xs[0] for x in xs], linestyle=":", color="#444444",
                         label="proportional to the light count")
        spread = results.series("spread-", method)
        if len(spread) >= 2:
            xs, ys = zip(*spread, strict=True)
            scaling.plot(xs, ys, linestyle="--", linewidth=1.6, markersize=7,
                         label=f"{method}, ground grown to keep field-1024's density", **style[method])
    scaling.set_xscale("log")
    scaling.set_yscale("log")
    scaling.set_xlabel("point lights (light_field: range 2, bounded radii; solid: 40 x 40 ground)")
    scaling.set_ylabel("ms per frame")
    scaling.set_title("lights against ms: culled and forward in bold, the rest grey")
    scaling.grid(True, which="both", alpha=0.25)
    scaling.legend(fontsize=7)
    figure.suptitle(f"lighteditor bench ({results.plan.name}) on {results.renderer}")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()
