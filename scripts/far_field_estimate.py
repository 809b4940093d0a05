"""Estimate a ground-space multilevel far field on the bench's tree field (docs/light-tree.md, item 4).

Not a method yet: for ground points under random pixels of the view (or anywhere on the field), how many lights
lie within the near radius of the point's finest cell (a pixel would evaluate them), the proved bound of
interpolating every other light's ambient and diffuse terms bilinearly over nested aligned ground cells (each
light on the coarsest cell it is far enough from: budget_kernel.curvature_cost, times its largest channel), the
same bound with the highlight included, and what the far lights' highlights add at the point itself.

    .venv/bin/python scripts/far_field_estimate.py --lights 100000 --view horizon --cell 0.5 --near 4
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lighteditor.bench.tree_field import VIEWS, tree_field
from lighteditor.gpu.culled import bound_inputs
from lighteditor.gpu.frame import frame_inputs
from lighteditor.maths import budget_kernel as kernel
from lighteditor.maths.budget import BoundInputs, Boxes
from lighteditor.scene.light_table import LightTable

STEP = 255.0  # the bounds are in [0, 1] units of a channel: in 8-bit steps
LEFT_OUT = 0.1  # steps of far highlights a pixel may leave out (the rest it would evaluate)


def view_points(inputs: BoundInputs, view_projection: np.ndarray, lo: np.ndarray, hi: np.ndarray, count: int,
                rng: np.random.Generator) -> np.ndarray:
    """Ground points (x, z, frame coordinates) under random pixels of the view, within the field."""
    inverse = np.linalg.inv(view_projection)
    points: list[list[float]] = []
    while len(points) < count:
        nx, ny = rng.uniform(-1.0, 1.0, 2)
        near, far = inverse @ np.array([nx, ny, -1.0, 1.0]), inverse @ np.array([nx, ny, 1.0, 1.0])
        near, far = near[:3] / near[3], far[:3] / far[3]
        if (near[1] - inputs.plane_y) * (far[1] - inputs.plane_y) < 0.0:
            point = near + (inputs.plane_y - near[1]) / (far[1] - near[1]) * (far - near)
            if lo[0] <= point[0] <= hi[0] and lo[1] <= point[2] <= hi[1]:
                points.append([point[0], point[2]])
    return np.asarray(points)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lights", type=int, default=100_000)
    parser.add_argument("--view", choices=VIEWS, default="horizon")
    parser.add_argument("--cell", type=float, default=0.5, help="the finest cell's side (units)")
    parser.add_argument("--near", type=float, default=4.0, help="the finest cell's near radius (units)")
    parser.add_argument("--points", type=int, default=24)
    parser.add_argument("--anywhere", action="store_true", help="points anywhere on the field, not in view")
    args = parser.parse_args()

    scene = tree_field(args.lights, args.view)
    lights = LightTable.from_scene(scene)
    frame = frame_inputs(scene, lights, (1280, 720), 0.0)
    inputs = bound_inputs(scene, frame)
    packed = inputs.packed()
    specular, power, plane_y = inputs.material
    eye = np.asarray(inputs.eye, dtype=np.float64)
    dull = packed.copy()  # the same lights without a highlight (specular 0 below)
    xz = packed[:, [kernel.LIGHT_X, kernel.LIGHT_Z]]
    lo, hi = xz.min(axis=0) - 1.0, xz.max(axis=0) + 1.0
    extent = float((hi - lo).max())
    levels = int(np.ceil(np.log2(extent / args.cell))) + 1
    rng = np.random.default_rng(1)
    points = (lo + rng.random((args.points, 2)) * (hi - lo) if args.anywhere
              else view_points(inputs, frame.view_projection, lo, hi, args.points, rng))

    started = time.perf_counter()
    near_counts, bounds, bounds_lit, highlights, to_evaluate, per_level, interpolated = [], [], [], [], [], [], []
    for point in points:
        boxes, distance = [], []
        for level in range(levels):
            side = args.cell * 2 ** level
            corner = lo + np.floor((point - lo) / side) * side  # aligned cells: each lies in its parent
            boxes.append([corner[0], corner[1], corner[0] + side, corner[1] + side])
            dx = np.maximum(np.maximum(corner[0] - xz[:, 0], xz[:, 0] - corner[0] - side), 0.0)
            dz = np.maximum(np.maximum(corner[1] - xz[:, 1], xz[:, 1] - corner[1] - side), 0.0)
            distance.append(np.hypot(dx, dz))
        near = [d < args.near * 2 ** level for level, d in enumerate(distance)]
        level_of = np.full(len(packed), levels - 1)  # far from every cell: the coarsest
        for level in reversed(range(levels - 1)):
            level_of[~near[level] & near[level + 1]] = level  # far from its cell, near the cell's parent
        level_of[near[0]] = -1  # evaluated
        far = np.flatnonzero(level_of >= 0)
        cells = Boxes.of(np.asarray(boxes), inputs).packed
        channel = packed[far, kernel.LIGHT_CHANNEL]
        diffuse = kernel.curvature_costs(dull, cells, level_of[far], far, 0.0, power, plane_y, eye) * channel
        whole = kernel.curvature_costs(packed, cells, level_of[far], far, specular, power, plane_y, eye) * channel
        tiny = Boxes.of(np.asarray([[point[0] - 1e-4, point[1] - 1e-4, point[0] + 1e-4, point[1] + 1e-4]]),
                        inputs).packed
        _, highlight = kernel.highlight_ranges(packed, tiny, np.zeros(len(far), dtype=np.int64), far, specular,
                                               power, plane_y)
        highlight = np.sort(STEP * highlight * channel)
        near_counts.append(int(near[0].sum()))
        bounds.append(STEP * diffuse.sum())
        bounds_lit.append(STEP * whole.sum())
        per_level.append(np.bincount(level_of[far], weights=STEP * diffuse, minlength=levels))
        interpolated.append(np.bincount(level_of[far], minlength=levels))
        highlights.append(highlight.sum())
        to_evaluate.append(len(highlight) - int(np.searchsorted(np.cumsum(highlight), LEFT_OUT, side="right")))
    seconds = time.perf_counter() - started

    # every cell of every level evaluates its own lights (those its point would) at its four corners
    corners = sum(4.0 * (extent / (args.cell * 2 ** level)) ** 2 * count
                  for level, count in enumerate(np.mean(interpolated, axis=0)))
    print(f"{args.lights} lights, {args.view}, {'anywhere' if args.anywhere else 'in view'}: cells from "
          f"{args.cell} units, near radius {args.near}, {levels} levels, a field {extent:.0f} units across "
          f"({len(points)} points, {seconds:.1f} s)")
    print(f"lights near a point (evaluated): mean {np.mean(near_counts):.1f}, max {max(near_counts)}")
    print(f"ambient and diffuse of the rest, interpolated: bound mean {np.mean(bounds):.3f}, max {max(bounds):.3f} "
          f"steps; per level (mean) {np.round(np.mean(per_level, axis=0), 4).tolist()}")
    print(f"with their highlights interpolated too: bound mean {np.mean(bounds_lit):.2f}, max {max(bounds_lit):.2f}")
    print(f"far lights' highlights at the point: mean {np.mean(highlights):.3f}, max {max(highlights):.3f} steps; "
          f"to evaluate, leaving out {LEFT_OUT} steps: mean {np.mean(to_evaluate):.1f}, max {max(to_evaluate)}")
    print(f"preparing every cell of the field: about {corners:.2g} evaluations at cell corners")


if __name__ == "__main__":
    main()
