"""The bench's charts: a panel per scene, ms per frame against error with its Pareto front labelled by setting,
and a last panel of lights against ms. The PNG is matplotlib's (Agg, no display); the HTML beside it is the same
panels in plotly, one self-contained file whose points name their method, setting, ms and error on hover."""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

from lighteditor.bench.records import Results
from lighteditor.gpu.registry import REGISTRY

ERROR_FLOOR = 0.01  # RMSE steps drawn at least this high: a log axis cannot show 0
FILLS = ("full", "none", "left", "bottom", "right", "top")  # its setting, in the plan's order
# a colour per method family, the same in every panel and in both files (colour-blind safe, Dark2)
FAMILY_COLOURS = {"forward": "#1b9e77", "vertex": "#d95f02", "culled": "#7570b3", "deferred": "#e7298a",
                  "auto": "#222222"}
OTHER_COLOUR = "#a6761d"  # a family registered after these (a new method)
COLUMNS = 4  # panels a row
SCALING_TITLE = "lights against ms (light fields)"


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


@dataclass(frozen=True, slots=True)
class Point:
    """One measured case as both charts draw it."""

    scene: str
    lights: int
    method: str  # as the plan names it, e.g. culled:budget=2
    picked: str  # for auto, the setting it picked on this scene; else the method itself
    ms: float
    rmse: float  # steps, at least ERROR_FLOOR
    max_steps: int | None

    @property
    def family(self) -> str:
        return self.method.partition(":")[0]

    @property
    def setting(self) -> str:
        """What the panel labels a front point with: the settings after the family, or its pick for auto."""
        if self.family == "auto":
            return f"auto -> {self.picked}"
        return self.method.partition(":")[2] or "(defaults)"


def chart_points(results: Results) -> dict[str, list[Point]]:
    """The measured cases with an error, per scene, in the order the bench ran the scenes."""
    picks = {row.scene: row.auto_pick for row in results.oracle}
    panels: dict[str, list[Point]] = {}
    for row in results.rows:
        if row.rmse_steps is None:
            continue
        picked = picks.get(row.scene, "?") if row.method.startswith("auto") else row.method
        panels.setdefault(row.scene, []).append(Point(row.scene, row.lights, row.method, picked, row.median_ms,
                                                      max(row.rmse_steps, ERROR_FLOOR), row.max_steps))
    return panels


def front_points(points: list[Point]) -> list[Point]:
    """pareto_front over the points themselves, fastest first."""
    kept = {pair: None for pair in pareto_front([(p.ms, p.rmse) for p in points])}
    front, seen = [], set()
    for point in sorted(points, key=lambda p: (p.ms, p.rmse)):
        if (point.ms, point.rmse) in kept and (point.ms, point.rmse) not in seen:
            seen.add((point.ms, point.rmse))
            front.append(point)
    return front


def front_label(point: Point) -> str:
    """A front point's label: family and setting ("culled budget=0.75"), auto's as the setting it picked."""
    return point.setting if point.family == "auto" else f"{point.family} {point.setting}"


def family_colour(family: str) -> str:
    return FAMILY_COLOURS.get(family, OTHER_COLOUR)


def panel_title(scene: str, points: list[Point]) -> str:
    return f"{scene} ({points[0].lights} lights)"


def _grid(panels: int) -> tuple[int, int]:
    columns = min(COLUMNS, panels)
    return math.ceil(panels / columns), columns


def speed_vs_accuracy_png(results: Results) -> bytes:
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    panels = chart_points(results)
    rows, columns = _grid(len(panels) + 1)
    figure = Figure(figsize=(4.6 * columns, 3.9 * rows), dpi=100, layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False).ravel()
    methods = list(dict.fromkeys(r.method for r in results.rows))
    style = marker_styles(methods)
    for ax, (scene, points) in zip(axes, panels.items(), strict=False):
        for point in points:
            ax.plot(point.ms, point.rmse, linestyle="", markersize=6, color=family_colour(point.family),
                    markeredgewidth=1.0, alpha=0.6, **style[point.method])
        front = front_points(points)
        ax.step([p.ms for p in front], [p.rmse for p in front], where="post", color="#444444", linewidth=0.9,
                linestyle="--")
        for index, point in enumerate(front):
            ax.plot(point.ms, point.rmse, linestyle="", markersize=9, markerfacecolor="none",
                    markeredgecolor=family_colour(point.family), markeredgewidth=1.6, marker="o")
            # labels above and below in turn: neighbours on a staircase are close in both ms and error
            ax.annotate(front_label(point), (point.ms, point.rmse), xytext=(5, 4 if index % 2 == 0 else -10),
                        textcoords="offset points", fontsize=6.5, color=family_colour(point.family))
        _log_axes(ax)
        ax.set_title(panel_title(scene, points), fontsize=10)
        ax.set_xlabel("ms per frame", fontsize=7)
        ax.set_ylabel("RMSE, 8-bit steps", fontsize=7)
    _scaling_panel(axes[len(panels)], results, methods, style)
    for ax in axes[len(panels) + 1:]:
        ax.set_visible(False)
    width, height = results.plan.timing_size
    families = list(dict.fromkeys(m.partition(":")[0] for m in methods))
    keys = [Line2D([], [], linestyle="", marker=style[next(m for m in methods if m.startswith(f))]["marker"],
                   color=family_colour(f), label=f) for f in families]
    keys.append(Line2D([], [], linestyle="--", marker="o", markerfacecolor="none", color="#444444",
                       label="Pareto front: nothing else both faster and more accurate (labelled by setting)"))
    figure.legend(handles=keys, loc="outside lower center", ncols=len(keys), fontsize=9)
    figure.suptitle(f"lighteditor bench ({results.plan.name}) on {results.renderer}: lower left is better\n"
                    f"ms per frame at {width}x{height} (median, wall clock after ctx.finish) against RMSE from the "
                    f"float64 reference (drawn at >= {ERROR_FLOOR}), both log", fontsize=10)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def _scaling_panel(ax, results: Results, methods: list[str], style: dict[str, dict[str, str]]) -> None:  # noqa: ANN001 - a matplotlib Axes
    for method in ("forward", "culled"):
        points = results.series("field-", method)
        if len(points) >= 2:
            xs, ys = zip(*points, strict=True)
            ax.plot(xs, ys, linewidth=1.8, label=method, markersize=6, color=family_colour(method),
                    **style.get(method, {"marker": "o"}))
            if method == "forward":
                ax.plot(xs, [ys[0] * x / xs[0] for x in xs], linestyle=":", color="#444444",
                        label="proportional to the light count")
        spread = results.series("spread-", method)
        if len(spread) >= 2:
            xs, ys = zip(*spread, strict=True)
            ax.plot(xs, ys, linestyle="--", linewidth=1.4, markersize=6, color=family_colour(method),
                    label=f"{method}, field-1024's density", **style.get(method, {"marker": "o"}))
    _log_axes(ax)
    ax.set_title(SCALING_TITLE, fontsize=10)
    ax.set_xlabel("point lights", fontsize=8)
    ax.set_ylabel("ms per frame", fontsize=8)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)


def _log_axes(ax) -> None:  # noqa: ANN001 - a matplotlib Axes
    """Log axes labelled in plain numbers (0.5, 2, 10: a reader compares ms, not powers of ten), minor ticks at
    2 and 5 times a power of ten."""
    from matplotlib.ticker import FuncFormatter

    def plain(value: float, _position: int) -> str:
        return f"{value:g}"

    def two_and_five(value: float, _position: int) -> str:
        mantissa = round(value / 10 ** math.floor(math.log10(value)), 6) if value > 0 else 0
        return f"{value:g}" if mantissa in (2, 5) else ""

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(FuncFormatter(plain))
        axis.set_minor_formatter(FuncFormatter(two_and_five))
    ax.grid(True, which="both", alpha=0.25)
    ax.tick_params(which="both", labelsize=7)


def speed_vs_accuracy_html(results: Results) -> str:
    """The same panels as one self-contained HTML page (plotly.js inlined: it opens offline)."""
    from plotly.subplots import make_subplots

    panels = chart_points(results)
    rows, columns = _grid(len(panels) + 1)
    titles = [panel_title(scene, points) for scene, points in panels.items()] + [SCALING_TITLE]
    figure = make_subplots(rows=rows, cols=columns, subplot_titles=titles, horizontal_spacing=0.07,
                           vertical_spacing=0.35 / rows)
    hover = ("<b>%{customdata[0]}</b><br>setting: %{customdata[1]}<br>%{x:.3g} ms per frame<br>"
             "RMSE %{y:.3g} steps, worst %{customdata[2]} steps<extra>%{customdata[3]}</extra>")
    legend_shown: set[str] = set()
    for index, points in enumerate(panels.values()):
        row, col = divmod(index, columns)
        for family in dict.fromkeys(p.family for p in points):
            members = [p for p in points if p.family == family]
            figure.add_scatter(
                x=[p.ms for p in members], y=[p.rmse for p in members], mode="markers", name=family,
                legendgroup=family, showlegend=family not in legend_shown,
                marker={"color": family_colour(family), "size": 8, "opacity": 0.7},
                customdata=[[p.family, p.setting, "-" if p.max_steps is None else p.max_steps, p.scene]
                            for p in members],
                hovertemplate=hover, row=row + 1, col=col + 1)
            legend_shown.add(family)
        front = front_points(points)
        figure.add_scatter(
            x=[p.ms for p in front], y=[p.rmse for p in front], mode="lines+markers+text",
            line={"shape": "hv", "dash": "dash", "color": "#444444", "width": 1}, name="Pareto front",
            legendgroup="front", showlegend="front" not in legend_shown,
            marker={"size": 12, "symbol": "circle-open", "color": "#444444"},
            text=[front_label(p) for p in front], textposition="top right", textfont={"size": 9},
            hoverinfo="skip", row=row + 1, col=col + 1)
        legend_shown.add("front")
    row, col = divmod(len(panels), columns)
    for method in ("forward", "culled"):
        for prefix, dash, ground in (("field-", "solid", "40 x 40 ground"),
                                     ("spread-", "dash", "field-1024's density")):
            series = results.series(prefix, method)
            if len(series) >= 2:
                figure.add_scatter(
                    x=[n for n, _ in series], y=[ms for _, ms in series], mode="lines+markers",
                    name=f"{method} ({ground})",
                    line={"color": family_colour(method), "dash": dash},
                    hovertemplate=f"{method}<br>%{{x}} lights<br>%{{y:.3g}} ms per frame<extra></extra>",
                    row=row + 1, col=col + 1)
    # log axes labelled at 1, 2 and 5 times a power of ten ("D2"), as the PNG's are, and titled in every panel
    figure.update_xaxes(type="log", dtick="D2", title={"text": "ms per frame", "font": {"size": 10}})
    figure.update_yaxes(type="log", dtick="D2", title={"text": "RMSE, 8-bit steps", "font": {"size": 10}})
    figure.update_xaxes(title={"text": "point lights"}, row=row + 1, col=col + 1)
    figure.update_yaxes(title={"text": "ms per frame"}, row=row + 1, col=col + 1)
    width, height = results.plan.timing_size
    figure.update_layout(
        title=(f"lighteditor bench ({results.plan.name}) on {results.renderer}: ms per frame at {width}x{height} "
               f"(x) against RMSE in 8-bit steps (y), lower left is better"),
        height=330 * rows + 120, width=360 * columns + 200, template="plotly_white")
    return figure.to_html(full_html=True, include_plotlyjs=True)
