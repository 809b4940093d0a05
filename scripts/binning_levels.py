"""Where a frame's binning goes, level by level, on the bench's tree field (docs/light-tree.md).

For each call of the kernel (a level of tiles, coarse to fine; with split, each size's finest tiles, then its deep
ones): how many tiles, whether they are finest (their lists are drawn) or coarser (their children weigh what they
keep), how many lights a tile weighs on average (its parent's kept list), how many it keeps, and the time.
Binning only, no GL.

    .venv/bin/python scripts/binning_levels.py --lights 100000 --view horizon --method culled:budget=0.5,bilinear=true
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lighteditor.bench.tree_field import VIEWS, tree_field
from lighteditor.gpu.culled import frame_bins
from lighteditor.gpu.frame import frame_inputs
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths import budget
from lighteditor.maths.reference import ground_hits
from lighteditor.scene.light_table import LightTable


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lights", type=int, default=100_000)
    parser.add_argument("--view", choices=VIEWS, default="horizon")
    parser.add_argument("--method", default="culled:budget=0.5,bilinear=true")
    parser.add_argument("--size", default="1280x720")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))

    scene = tree_field(args.lights, args.view)
    frame = frame_inputs(scene, LightTable.from_scene(scene), size, 0.0)
    options = RenderOptions.parse(args.method)
    budget.load_kernels()
    levels = []
    leave_out = budget._leave_out

    def timed(lights: np.ndarray, boxes: np.ndarray, parent: np.ndarray, start: np.ndarray, count: np.ndarray,
              *rest: object) -> tuple[np.ndarray, ...]:
        began = time.perf_counter()
        result = leave_out(lights, boxes, parent, start, count, *rest)
        kind = "finest" if rest[5] else "coarser"  # rest: kept, allowance, held back, material, approximate, split
        levels.append((kind, len(parent), float(count[parent].mean()) if len(parent) else 0.0,
                       float(result[1].mean()) if len(parent) else 0.0, time.perf_counter() - began))
        return result

    budget._leave_out = timed
    began = time.perf_counter()
    bins, _ = frame_bins(scene, frame, options)
    total = time.perf_counter() - began
    budget._leave_out = leave_out
    hits = ground_hits(scene, size)
    evaluations = bins.lights_per_pixel(size)[hits.mask]
    print(f"{args.lights} lights, {args.view}, {args.method}, {args.size}: binning {total:.2f} s, "
          f"evaluations a ground pixel {evaluations.mean():.1f} (p99 {np.percentile(evaluations, 99):.0f})")
    print("| call | tiles | kind | lights weighed a tile | kept a tile | s |")
    print("|---:|---:|---|---:|---:|---:|")
    for k, (kind, tiles, weighed, kept, seconds) in enumerate(levels):
        print(f"| {k} | {tiles:,} | {kind} | {weighed:,.0f} | {kept:,.0f} | {seconds:.2f} |")


if __name__ == "__main__":
    main()
