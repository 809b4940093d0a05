"""The conversion's figures: each shipped light's intensity at 1, 5 and 20 units in both models, and the plot.

    python -m lighteditor.interop.figures                       # the table
    python -m lighteditor.interop.figures --plot OUT.png        # and docs/interop.md's plot (needs matplotlib)

Lights with the same curve (the same max(C)*(Ka+Kd) and attenuation) share a row; a preset with more than
MAX_ROWS different curves (grid64) gets one row of ranges, min to max, and its brightest and dimmest curves in the
plot (--every-light lists them all).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lighteditor.interop.conversion import (
    GltfLight,
    gltf_falloff,
    point_from_gltf,
    point_to_gltf,
    tutorial_falloff,
)
from lighteditor.scene.model import PointLight
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

DISTANCES = (1.0, 5.0, 20.0)
MAX_ROWS = 4


@dataclass(slots=True)
class Curve:
    preset: str
    names: list[str]
    light: PointLight
    gltf: GltfLight


def shipped_curves() -> list[list[Curve]]:
    """Per shipped preset, its lights grouped by curve."""
    presets: list[list[Curve]] = []
    for path in sorted(p for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json")):
        scene = load_preset(path)
        groups: dict[tuple, Curve] = {}
        for light in scene.point_lights:
            a = light.attenuation
            key = (max(light.color) * (light.ambient_intensity + light.diffuse_intensity), light.ambient_intensity,
                   a.constant, a.linear, a.exp)
            if key not in groups:
                groups[key] = Curve(path.stem, [], light, point_to_gltf(light, scene.material))
            groups[key].names.append(light.name)
        presets.append(sorted(groups.values(), key=lambda c: -tutorial_falloff(c.light, 1.0)))
    return presets


def _label(names: list[str]) -> str:
    return names[0] if len(names) == 1 else f"{names[0]} (+{len(names) - 1} alike)"


def _columns(c: Curve) -> list[float]:
    values = [c.gltf.intensity, c.gltf.range or float("inf")]
    for d in DISTANCES:
        values += [tutorial_falloff(c.light, d), gltf_falloff(c.gltf, d)]
    return values


def table(presets: list[list[Curve]], every_light: bool = False) -> str:
    header = ["preset", "light", "cd", "range"] + [f"{m} @{d:g}" for d in DISTANCES for m in ("tutorial", "glTF")]
    rows = [header, ["---"] * len(header)]
    for curves in presets:
        if len(curves) > MAX_ROWS and not every_light:
            columns = np.array([_columns(c) for c in curves])
            count = sum(len(c.names) for c in curves)
            rows.append([curves[0].preset, f"{count} lights, min-max",
                         *(f"{lo:.4g}-{hi:.4g}" for lo, hi in zip(columns.min(axis=0), columns.max(axis=0),
                                                                  strict=True))])
            continue
        for c in curves:
            rows.append([c.preset, _label(c.names), *(f"{v:.4g}" for v in _columns(c))])
    return "\n".join("| " + " | ".join(row) + " |" for row in rows).replace("| inf |", "| none |")


def _finish(ax: Any, title: str) -> None:
    ax.axhline(1 / 255, color="0.6", linewidth=0.8, linestyle=":")
    ax.axvline(1.0, color="0.6", linewidth=0.8, linestyle=":")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("distance (units)", fontsize=8)
    ax.set_ylim(1e-5, 1e2)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="lower left")


def plot(presets: list[list[Curve]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = 3
    rows = (len(presets) + 1 + columns - 1) // columns  # one more panel: the import direction
    fig, grid = plt.subplots(rows, columns, figsize=(4.0 * columns, 3.0 * rows), sharey=True, squeeze=False)
    axes = list(grid.ravel())
    for ax, curves in zip(axes, presets, strict=False):
        shown = curves if len(curves) <= MAX_ROWS else [curves[0], curves[-1]]  # the brightest and the dimmest
        for k, c in enumerate(shown):
            reach = c.gltf.range or 2000.0
            d = np.geomspace(0.1, min(reach * 1.2, 2000.0), 300)
            ax.loglog(d, [tutorial_falloff(c.light, x) for x in d], color=f"C{k}", label=_label(c.names))
            ax.loglog(d, [max(gltf_falloff(c.gltf, x), 1e-12) for x in d], color=f"C{k}", linestyle="--")
        _finish(ax, curves[0].preset)
    ax = axes[len(presets)]
    for k, (intensity, light_range) in enumerate(((math.pi, None), (4 * math.pi, 10.0))):
        gltf = GltfLight((1.0, 1.0, 1.0), intensity, light_range)
        imported = point_from_gltf(gltf, "imported", (0.0, 0.0, 0.0))
        d = np.geomspace(0.1, 2000.0, 300)
        label = f"glTF {intensity / math.pi:g}π cd, range {light_range or 'none'}"
        ax.loglog(d, [tutorial_falloff(imported, x) for x in d], color=f"C{k}", label=f"imported from {label}")
        ax.loglog(d, [max(gltf_falloff(gltf, x), 1e-12) for x in d], color=f"C{k}", linestyle="--")
    _finish(ax, "import: Kd / (0.01 + d^2)")
    for ax in axes[len(presets) + 1:]:
        ax.set_visible(False)
    for row in grid:
        row[0].set_ylabel("light on a facing surface", fontsize=8)
    fig.suptitle("tutorial (solid) against glTF KHR_lights_punctual (dashed): matched at 1 unit, "
                 "range at the 1/255 reach (dotted: 1/255)", fontsize=9)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lighteditor.interop.figures", description=__doc__.splitlines()[0])
    parser.add_argument("--plot", type=Path, default=None, metavar="OUT.png", help="also draw the falloff plot")
    parser.add_argument("--every-light", action="store_true", help="one row per distinct light, grid64's too")
    args = parser.parse_args(argv)
    presets = shipped_curves()
    print(table(presets, args.every_light))
    if args.plot is not None:
        plot(presets, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
