"""Which methods and settings auto may draw with at max_error = E, and why their error stays within E.

Forward is exact (within 1 step: float32 and the 8-bit rounding); culled and deferred with budget = E - 1/4 (on a
GL that rounds to nearest; E - 1/2 elsewhere) leave out at most that much, below E whole steps, so with the
rounding they are within E of the rounded reference (whole_budget); vertex with max_error = the same is checked
(its mesh reports whether every drawn triangle met it; a mesh that did not is dropped), and so is a uniform mesh
vertex:cells=K (UNIFORM_CELLS; the same check on the triangles it draws, lighteditor.maths.adaptive_mesh.check_uniform).
Below E = 1 nothing is guaranteed, and auto draws forward and says so.
"""

from __future__ import annotations

import math
from functools import cache

from lighteditor.gpu.options import RenderOptions

# The uniform meshes auto weighs (powers of two: their checks share one lattice). Below 16 cells no bench scene's
# light is smooth enough; 256 cells' check takes seconds and its drawing is dearer than forward's.
UNIFORM_CELLS = (16, 32, 64, 128)
VERTEX_LIGHT_LIMIT = 32  # beyond this the CPU lighting that builds or checks a mesh costs seconds
FLOAT_MARGIN = 0.25  # steps kept back from a whole step for the GPU's float32 sums (far less in practice)


def is_llvmpipe(renderer_name: str) -> bool:
    """The GL this project measures on: FALLBACK's constants are its, and it rounds float colours to the nearest
    8-bit value (tests/test_auto.py checks it)."""
    return "llvmpipe" in renderer_name


def rounds_to_nearest(renderer_name: str) -> bool:
    """Whether this GL is known to convert float colours to 8 bits by rounding to nearest. GL lets a conversion
    return either of the two nearest values ("rounding to nearest is preferred"); other GLs than llvmpipe get
    the budget that holds either way."""
    return is_llvmpipe(renderer_name)


def whole_budget(max_error: float, nearest: bool = True) -> float:
    """The budget that keeps an 8-bit image within max_error steps of the rounded reference: errors are whole
    steps, so E = 1.5 is held as 1 (k = floor(E)). Where the GL rounds to nearest, a float error below k steps
    changes the rounded value by at most k (round(x) - round(y) <= x - y + 1): k less FLOAT_MARGIN (0.75 for
    E = 1). Where it may take either neighbour, the output is within 1 of the float, so the float error must
    stay within k - 1/2 (the output is then less than k + 1 from the rounded reference)."""
    return round(math.floor(max_error + 1e-9) - (FLOAT_MARGIN if nearest else 0.5), 6)


def counted(count: float, noun: str) -> str:
    """'1 step', '3 steps': the count as shown, rounded to whole ones."""
    shown = f"{count:.0f}"
    return f"{shown} {noun}" if shown == "1" else f"{shown} {noun}s"


def candidates(max_error: float, nearest: bool = True) -> list[tuple[str, str, str]]:
    """(family, method string, why its error is within max_error) for every candidate that qualifies; nearest:
    whether the GL rounds to nearest (whole_budget)."""
    return list(_candidates(max_error, nearest))


@cache  # a few E and two roundings a process: their method strings parsed once, not on every choice
def _candidates(max_error: float, nearest: bool) -> tuple[tuple[str, str, str], ...]:
    if max_error < 1.0:
        return (("forward", "forward", "exact up to float32 and the 8-bit rounding (no method guarantees less "
                 "than 1 step)"),)
    budget = whole_budget(max_error, nearest)
    held = f"below {counted(math.floor(max_error + 1e-9), 'step')}, so after the 8-bit rounding within E"
    approximated = (f"what it leaves out (far lights and highlights at the middle of their range) is off by at "
                    f"most {budget:g} steps at any pixel: {held}")
    skipped = f"what it skips adds at most {budget:g} steps at any pixel: {held}"
    interpolated = (f"what it leaves out (far lights at the middle of their range or interpolated over the tile, "
                    f"highlights) is off by at most {budget:g} steps at any pixel: {held}")
    return (
        ("forward", "forward", "exact: within 1 step (float32 and the 8-bit rounding)"),
        ("culled16", RenderOptions.of("culled", budget=budget).label(), approximated),
        ("culled32", RenderOptions.of("culled", budget=budget, tile=32).label(), approximated),
        ("bilinear16", RenderOptions.of("culled", budget=budget, bilinear=True).label(), interpolated),
        ("deferred", RenderOptions.of("deferred", budget=budget).label(), skipped),
        ("adaptive", RenderOptions.of("vertex", max_error=budget).label(),
         f"mesh checked to {budget:g} steps on every drawn triangle (lattice and curvature bound): {held}"),
        *(("vertex", RenderOptions.of("vertex", cells=cells).label(),
           f"every drawn triangle checked within {budget:g} steps (lattice + curvature bound): {held}")
          for cells in UNIFORM_CELLS),
    )


@cache  # the choice asks for each candidate's on every turn of its loop
def uniform_cells(method: str) -> int:
    """K where the method string is the uniform mesh vertex:cells=K, else 0."""
    options = RenderOptions.parse(method)
    return options.cells if options.method == "vertex" and options.max_error <= 0.0 else 0
