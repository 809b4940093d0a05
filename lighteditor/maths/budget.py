"""Error budgets: which lights each screen tile may leave out so that the error of what it leaves out stays within B.

For a (light, tile) pair, `pair_interval` bounds the light's contribution at every ground point the tile can
show, before its colour and the texture (at most 1): above by the attenuation at the light's nearest distance to
the tile's footprint box, the diffuse factor at most h / d_min and s^p at most cos(gamma)^p, where gamma is the
smallest angle the view directions and the mirror directions over the box can make (each set lies in a cone of
half-angle asin(box radius / distance) around its centre's direction); below by the same at the farthest
distance, h / d_max and the largest angle. `pair_bounds` is the upper bound times the largest channel.

`budget_bins` then leaves out, per tile, lights cheapest first while the sum of what they cost stays within
B / 255. Skipped (approximate=False: deferred), a light costs its upper bound; approximated (culled), it is added
as a per-tile constant at the middle of its range and costs half the range's width times its largest channel.
Either way the light a pixel gets wrong, summed over every light its tile leaves out, is at most B / 255 in
every channel: the image is within B steps of the exact sum before the 8-bit rounding, whatever the light count.
A far light varies little over a tile, so approximating leaves out far more lights than skipping can.
Approximating, the finest tiles also leave out the highlights (specular terms) of lights they keep, cheapest
first, within HIGHLIGHT_SHARE of the budget and what leaving lights out did not spend: each such highlight is
added at the middle of its own range and costs half its width, so the sum above still holds.

This is done coarse to fine (LEVELS), so that ten thousand lights cost little: big tiles leave out, within a
share of the budget, the lights that matter little over all of them; each smaller tile sees only what its parent
kept, with what its ancestors spent already taken from its budget. Coordinates are the frame's. The loops over
(light, tile) pairs are compiled (lighteditor.maths.budget_kernel, which holds the bounds' formulas).
"""

from __future__ import annotations

import functools
import os
import threading
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from lighteditor.maths import culling
from lighteditor.maths.culling import TileBins, tile_edges, tiles_for
from lighteditor.maths.light_tree import LightTree
from lighteditor.scene.falloff import STEP_8BIT
from lighteditor.scene.light_table import LightTable


def _kernel() -> ModuleType:
    """lighteditor.maths.budget_kernel, imported on first use: numba takes a third of a second to import, which every
    command would pay (the registry reads DEFAULT_BUDGET from here)."""
    from lighteditor.maths import budget_kernel

    return budget_kernel


DEFAULT_BUDGET = 0.5  # steps: with the 8-bit rounding, within one step of the exact image
# (tile scale, share of the budget spendable down to that level), coarse to fine: a tile of scale k is k x k
# tiles; each level sees only what its parent kept, so ten thousand lights cost little.
LEVELS = ((16, 0.05), (4, 0.1), (2, 0.2), (1, 1.0))
# Approximating (culled), the finest tiles keep this share of the budget back from leaving lights out, to leave out
# the highlights of lights they keep instead: most kept lights' highlights cannot reach the tile, and a light
# evaluated without its specular term costs less (auto.PLAIN_COST). Nothing is kept back without highlights.
HIGHLIGHT_SHARE = 0.1
# With a light tree, a coarser tile opens its cut until the costs left add up to this many times what its
# descendants may still spend: a cut no finer than theirs will be, which they refine over their smaller boxes.
COARSE_GOAL = 1.0
# With bilinear far lights and split=k, a finest tile that would weigh more than SPLIT_FROM lights (a deep ground
# box, towards the horizon: every light in it varies over the tile by its whole value) is halved, and its halves
# again while they would, down to tile / k pixels, each deep tile bringing the spending up by DEEP_SHARE of what
# is left of the budget (_split_finest). Tried on the 10,000-light field towards the horizon at 1280x720, split=8
# (evaluations a ground pixel, binning): SPLIT_FROM 256 and DEEP_SHARE 0.5 88.6, 5.5 s; 64 and 0.5 74.7, 6.6 s;
# 64 and 0.3 23.6, 6.3 s; 64 and 0.2 16.7, 8.8 s; 64 and 0.1 12.4, 17.5 s; 32 and 0.3 22.4, 6.3 s. split=4 with
# 64 and 0.3: 73.3, 4.1 s.
SPLIT_FROM = 64
DEEP_SHARE = 0.3
PIECE_TILES = 64  # fewer tiles than this a core are not worth a thread


@functools.cache
def load_kernels() -> None:
    """Every kernel compiled or loaded from numba's cache, once a process (numba's import and the cached kernels'
    load: about 1.5 s on this project's machine).
    The light tree's kernels too (tree_kernel imports budget_kernel, so budget_kernel cannot warm them)."""
    from lighteditor.maths import tree_kernel

    _kernel().warm()
    tree_kernel.warm()


@dataclass(frozen=True, slots=True)
class Footprints:
    """Per tile of one size: the box (x0, z0, x1, z1) of the ground it can show, and whether it shows any."""

    tile: int
    box: np.ndarray  # rows x columns x 4, inside the ground's rectangle
    sees_ground: np.ndarray  # rows x columns bool


def ground_footprints(view_projection: np.ndarray, ground_origin: np.ndarray, ground_size: tuple[float, float],
                      size: tuple[int, int], tile: int, centre_margin: float | None = None,
                      snap: float | None = None) -> Footprints:
    """Per tile, the box around where its frustum (widened by a pixel, near to far plane) meets the ground plane,
    cut to the ground's rectangle grown by how far beyond it a fragment may be shaded (culling.edge_reach for a
    subpixel step of `snap`, CENTRE_MARGIN by default), then widened by the float32 rounding of the ground's
    coordinates (culling.WORLD_ROUNDING; read-only arrays); centre_margin as culling.tile_edges'. The frustum is
    convex and bounded, so that region is the convex hull of the points where its edges cross the plane: exact
    and finite also for tiles over the horizon (budget_kernel.grid_plane_boxes).

    Kept for the last few views: they depend on the view, the ground and the size only, and a clip of moving lights
    seen from a still camera bins every frame at the same view (half of a few lights' binning, about 4 ms a frame
    at 960x600 on torches)."""
    view_projection = np.asarray(view_projection, dtype=np.float64)
    snap = culling.CENTRE_MARGIN if snap is None else snap
    key = (view_projection.tobytes(), tuple(map(float, ground_origin)), tuple(map(float, ground_size)),
           tuple(size), tile, centre_margin, snap, culling.WORLD_ROUNDING)
    with _footprints_lock:
        kept = _footprints.get(key)
        if kept is not None:
            _footprints.move_to_end(key)
            return kept
    prints = _ground_footprints(view_projection, ground_origin, ground_size, size, tile, centre_margin, snap)
    prints.box.setflags(write=False)
    prints.sees_ground.setflags(write=False)
    with _footprints_lock:
        _footprints[key] = prints
        while len(_footprints) > FOOTPRINTS_KEPT:
            _footprints.popitem(last=False)
    return prints


FOOTPRINTS_KEPT = 16  # a view's levels (LEVELS) at two tile sizes, for two views (the editor's and a compare's)
_footprints: OrderedDict[tuple, Footprints] = OrderedDict()
_footprints_lock = threading.Lock()  # the editor bins in more than one worker


def _ground_footprints(view_projection: np.ndarray, ground_origin: np.ndarray, ground_size: tuple[float, float],
                       size: tuple[int, int], tile: int, centre_margin: float | None, snap: float) -> Footprints:
    rect = np.array([ground_origin[0], ground_origin[2], ground_origin[0] + ground_size[0],
                     ground_origin[2] + ground_size[1]], dtype=np.float64)
    x_ndc, y_ndc = tile_edges(size, tile, centre_margin)
    # Fragments just outside the rectangle's projection are shaded off it (edge_reach): the cut is that much
    # wider, the same for every tile, so that a tile's box still lies within its parent's.
    reach = culling.edge_reach(view_projection, ground_origin, ground_size, size, snap)
    cut = rect + np.array([-reach, -reach, reach, reach])
    # A near so small against far that float64 cannot unproject the frustum's corners (w rounds to 0): such a
    # tile may see any of the ground, so the kernel gives it all of it.
    box, sees = _kernel().grid_plane_boxes(np.linalg.inv(view_projection), x_ndc, y_ndc, float(ground_origin[1]),
                                           cut)
    # Every box grows alike, so a tile's still lies within its parent's.
    corners = np.array([[x, ground_origin[1], z] for x in rect[::2] for z in rect[1::2]])
    rounding = culling.WORLD_ROUNDING * float(np.sqrt((corners * corners).sum(axis=1)).max())
    box[sees] += np.array([-rounding, -rounding, rounding, rounding])
    return Footprints(tile, box, sees)


@dataclass(frozen=True, slots=True)
class BoundInputs:
    """What the bounds read of the lights, the material and the eye (the frame's coordinates)."""

    lights: LightTable
    positions: np.ndarray  # n x 3
    specular_intensity: float
    specular_power: float
    eye: np.ndarray
    plane_y: float

    @property
    def max_channel(self) -> np.ndarray:
        return self.lights.color.max(axis=1, initial=0.0)

    def packed(self) -> np.ndarray:
        """n x LIGHT_COLUMNS float64: the lights as budget_kernel reads them."""
        kernel = _kernel()
        lights = self.lights
        rows = np.zeros((len(self.positions), kernel.LIGHT_COLUMNS))
        rows[:, kernel.LIGHT_X:kernel.LIGHT_Z + 1] = self.positions
        rows[:, kernel.LIGHT_CONSTANT] = lights.constant
        rows[:, kernel.LIGHT_LINEAR] = lights.linear
        rows[:, kernel.LIGHT_EXP] = lights.exp
        rows[:, kernel.LIGHT_AMBIENT] = lights.ambient_intensity
        rows[:, kernel.LIGHT_DIFFUSE] = lights.diffuse_intensity
        rows[:, kernel.LIGHT_CHANNEL] = self.max_channel
        rows[:, kernel.LIGHT_RED:kernel.LIGHT_RED + 3] = lights.color
        return rows

    @property
    def material(self) -> tuple[float, float, float]:
        """The kernel's scalar arguments: specular intensity and power, the plane's height."""
        return float(self.specular_intensity), float(self.specular_power), float(self.plane_y)


@dataclass(frozen=True, slots=True)
class Boxes:
    """Ground boxes (x0, z0, x1, z1), packed with what the specular bound needs of each (budget_kernel.BOX_*):
    the centre, half the diagonal, the direction towards the eye and the eye's cone, computed once per box."""

    packed: np.ndarray  # m x BOX_COLUMNS

    @classmethod
    def of(cls, box: np.ndarray, inputs: BoundInputs) -> Boxes:
        kernel = _kernel()
        rows = np.zeros((len(box), kernel.BOX_COLUMNS))
        rows[:, :4] = box
        centre = np.stack([(box[:, 0] + box[:, 2]) * 0.5, np.full(len(box), inputs.plane_y),
                           (box[:, 1] + box[:, 3]) * 0.5], axis=1)
        rows[:, kernel.BOX_CX:kernel.BOX_CZ + 1] = centre
        radius = 0.5 * np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1])
        rows[:, kernel.BOX_RADIUS] = radius
        to_eye = inputs.eye[None, :] - centre
        distance = np.sqrt(np.einsum("ij,ij->i", to_eye, to_eye))
        with np.errstate(divide="ignore", invalid="ignore"):
            rows[:, kernel.BOX_EYE_X:kernel.BOX_EYE_Z + 1] = np.nan_to_num(to_eye / distance[:, None])
        sine = kernel.cone_sines(radius, distance)
        rows[:, kernel.BOX_EYE_SIN] = sine
        rows[:, kernel.BOX_EYE_COS] = np.sqrt(1.0 - sine * sine)
        return cls(rows)


def pair_bounds(inputs: BoundInputs, boxes: Boxes, box_of: np.ndarray, light_of: np.ndarray) -> np.ndarray:
    """Upper bound of light light_of[k]'s largest channel over box box_of[k]: see the module docstring."""
    return inputs.max_channel[light_of] * pair_interval(inputs, boxes, box_of, light_of, with_low=False)[1]


def pair_interval(inputs: BoundInputs, boxes: Boxes, box_of: np.ndarray, light_of: np.ndarray,
                  with_low: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(low, high): bounds of light light_of[k]'s (Ka + Kd * diffuse factor + Ks * s^p) / attenuation over box
    box_of[k], before its colour and the texture (budget_kernel.light_range). with_low=False leaves low at 0."""
    kernel = _kernel()
    return kernel.pair_ranges(inputs.packed(), boxes.packed, np.asarray(box_of, dtype=np.int64),
                              np.asarray(light_of, dtype=np.int64), *inputs.material, with_low)


def highlight_interval(inputs: BoundInputs, boxes: Boxes, box_of: np.ndarray,
                       light_of: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(low, high): bounds of light light_of[k]'s highlight alone, Ks * s^p / attenuation, over box box_of[k]
    (budget_kernel.highlight_range: what leaving out a kept light's specular term costs)."""
    return _kernel().highlight_ranges(inputs.packed(), boxes.packed, np.asarray(box_of, dtype=np.int64),
                                      np.asarray(light_of, dtype=np.int64), *inputs.material)


@dataclass(frozen=True, slots=True)
class BudgetBins:
    """The tiles' light lists under a budget, with what was left out and how far each light must reach."""

    bins: TileBins
    skipped_bound: np.ndarray  # rows x columns: per tile, the bound of the error of what it leaves out (linear)
    reach: np.ndarray  # per light: farthest distance to a tile that keeps it (0 where none does)
    # rows x columns x 4 (float32), with approximate=True: per tile, the RGB (and the colourless sum, as alpha)
    # of the lights it does not evaluate and of the highlights it leaves out, each at the middle of its range over
    # the tile; None when skipping or bilinear
    far_light: np.ndarray | None = None
    # rows x columns x 5 x 4 (float32), with bilinear=True instead of far_light: per tile its ground box (x0, z0,
    # x1, z1) and the far light's RGB and colourless sum at the box's corners (x0, z0), (x1, z0), (x0, z1),
    # (x1, z1), interpolated bilinearly in between (lighting.fs's TILE_FAR_BILINEAR); None otherwise
    far_bilinear: np.ndarray | None = None


def budget_bins(inputs: BoundInputs, view_projection: np.ndarray, ground_origin: np.ndarray,
                ground_size: tuple[float, float], size: tuple[int, int], tile: int, budget_steps: float,
                with_reach: bool = False, approximate: bool = False, tree: LightTree | None = None,
                bilinear: bool = False, split_by: int = 1) -> BudgetBins:
    """Per tile of `tile` pixels, the lights to evaluate so that what is left out costs at most budget_steps / 255.

    approximate=False skips the lights left out; approximate=True adds each at the middle of its range over the
    tile instead (far_light), which costs half its width there: far lights vary little over a tile, so many
    more of them can be left out. with_reach: also how far each light must reach (deferred's volumes).
    tree (with approximate): a light tree over these lights (inputs.packed()); each tile then walks it instead
    of weighing its parent's lights one by one (_walk_tree): whole clusters are added at the middle of their
    range, so a tile's work follows its cut through the tree, not the light count.
    bilinear (with approximate, one light at a time): a light left out may instead be added through its exact
    values at the tile's ground box's corners, interpolated bilinearly, which costs its curvature bound there
    (budget_kernel.curvature_cost) instead of half its range: far lights vary smoothly, so coarse tiles leave
    out far more of them and their children weigh fewer (far_bilinear instead of far_light).
    split_by (with bilinear, a power of two): finest tiles that would weigh more than SPLIT_FROM lights are
    halved, again while they would, down to tile / split_by pixels (_split_finest); the bins are then at
    tile / split_by pixels. With bilinear every tile's ground box is that of its pixels' centres (the points they
    shade, widened by culling.CENTRE_MARGIN), not of its frustum widened by a pixel: a small tile towards the
    horizon sees a strip of the ground a few pixels deep, not one as deep as its rows and two more.
    """
    kernel = _kernel()
    budget = budget_steps * STEP_8BIT
    n = len(inputs.positions)
    lights = inputs.packed()
    columns, rows = tiles_for(size, tile)
    if tree is not None and not approximate:
        raise ValueError("a light tree's clusters are added at the middle of their range: it needs approximate")
    if bilinear and (tree is not None or not approximate):
        raise ValueError("a bilinear far light is one light at a time, approximating (no tree, approximate)")
    if split_by != 1 and (not bilinear or split_by < 1 or tile % split_by or split_by & (split_by - 1)):
        raise ValueError(f"split={split_by} needs bilinear far lights and a power of two that divides the tile "
                         f"({tile})")
    if tree is not None and len(tree.order) != n:
        raise ValueError(f"the light tree holds {len(tree.order)} lights, the frame {n}")
    # Level by level, coarse to fine: each tile takes its parent's survivors (all lights at the top; with a tree,
    # its cut: the root at the top) and may spend up to its level's share of the budget, less what its ancestors
    # spent.
    parent_tiles, parent_columns, parent_scale = None, 1, 1
    start, count, kept = np.zeros(1, dtype=np.int64), np.array([n], dtype=np.int64), np.arange(n, dtype=np.int64)
    if tree is not None:
        count, kept = np.array([min(n, 1)], dtype=np.int64), np.zeros(min(n, 1), dtype=np.int64)
    spent, far = np.zeros(1), np.zeros((1, 4))
    corners, corner_box = np.zeros((1, 4, 4)), np.zeros((1, 4))  # bilinear: per tile, the far light's corners
    eye = np.asarray(inputs.eye, dtype=np.float64)
    # bilinear: the ground box of the pixels' centres (the points they shade), a sub-tile's within its tile's; the
    # margin read once, so that every level of this binning has the same (another context may widen it meanwhile)
    snap = culling.CENTRE_MARGIN
    centre_margin = snap if bilinear else None
    for scale, share in LEVELS:
        finest = scale == LEVELS[-1][0]
        prints = ground_footprints(view_projection, ground_origin, ground_size, size, tile * scale, centre_margin,
                                   snap)
        level_columns = prints.box.shape[1]
        ys, xs = np.nonzero(prints.sees_ground)
        tiles = ys * level_columns + xs
        if parent_tiles is None:
            parent = np.zeros(len(tiles), dtype=np.int64)
        else:
            up = parent_scale // scale
            wanted = (ys // up) * parent_columns + xs // up
            parent = np.searchsorted(parent_tiles, wanted)
            # A tile's footprint lies within its parent's, so a parent sees ground wherever a child does; the
            # kernel reads parents unchecked, so make sure rather than read past the list.
            if len(wanted) and (parent.max() >= len(parent_tiles) or (parent_tiles[parent] != wanted).any()):
                raise RuntimeError(f"budget binning: a {tile * scale}-pixel tile sees ground its parent does not")
        level_box = prints.box.reshape(-1, 4)[tiles]
        boxes = Boxes.of(level_box, inputs)
        inherited = spent[parent]
        allowance = np.maximum(budget * share - inherited, 0.0)
        split = finest and approximate  # the highlights of what the finest tiles keep
        shiny = inputs.specular_intensity > 0.0  # else every highlight is 0: leaving it out costs nothing
        held_back = budget * HIGHLIGHT_SHARE if split and shiny else 0.0
        if finest and split_by > 1 and (count[parent] > SPLIT_FROM).any():
            return _split_finest(inputs, view_projection, ground_origin, ground_size, size, tile, split_by, budget,
                                 lights, centre_margin,
                                 prints, tiles, level_box, boxes, parent, start, count, kept, inherited, held_back,
                                 corners[parent], corner_box[parent], n)
        if tree is None:
            start, count, kept, plain, level_spent, level_far, level_corners = _leave_out(
                lights, boxes.packed, parent, start, count, kept, allowance, held_back, inputs.material,
                approximate, split, bilinear, eye)
        else:
            goal = np.maximum(budget - inherited, 0.0) * COARSE_GOAL
            start, count, kept, plain, level_spent, level_far, level_corners = _walk_tree(
                tree, lights, boxes.packed, parent, start, count, kept, allowance, goal, held_back, inputs.material,
                finest, split)
        spent, far = inherited + level_spent, far[parent] + level_far
        if bilinear:
            corners = far_corners(corner_box[parent], corners[parent], level_box, level_corners, level_far)
            corner_box = level_box
        parent_tiles, parent_columns, parent_scale = tiles, level_columns, scale

    reach = kernel.farthest_reach(lights, boxes.packed, start, count, kept, n) if with_reach else np.zeros(0)
    skipped_bound = np.zeros((rows, columns))
    skipped_bound.ravel()[parent_tiles] = spent
    far_light = None
    if approximate:
        far_light = np.zeros((rows * columns, 4), dtype=np.float32)
        far_light[parent_tiles] = far
        far_light = far_light.reshape(rows, columns, 4)
    far_bilinear = None
    if bilinear:
        far_light = None
        far_bilinear = np.zeros((rows * columns, 5, 4), dtype=np.float32)
        far_bilinear[parent_tiles, 0] = corner_box
        far_bilinear[parent_tiles, 1:] = corners
        far_bilinear = far_bilinear.reshape(rows, columns, 5, 4)
    return BudgetBins(_tile_bins(tile, rows, columns, parent_tiles, start, count, kept, plain, n), skipped_bound,
                      reach, far_light, far_bilinear)


def _split_finest(inputs: BoundInputs, view_projection: np.ndarray, ground_origin: np.ndarray,
                  ground_size: tuple[float, float], size: tuple[int, int], tile: int, split_by: int, budget: float,
                  lights: np.ndarray, centre_margin: float, prints: Footprints, tiles: np.ndarray,
                  level_box: np.ndarray, boxes: Boxes,
                  parent: np.ndarray, start: np.ndarray, count: np.ndarray, kept: np.ndarray,
                  inherited: np.ndarray, held_back: float, up_corners: np.ndarray, up_box: np.ndarray,
                  n: int) -> BudgetBins:
    """The finest level with bilinear far lights where some tiles would weigh more than SPLIT_FROM lights (their
    ground box is deep: towards the horizon), halving such tiles down to tile / split_by pixels. At each size a
    tile that would weigh more than SPLIT_FROM lights acts as a coarser level (each such level may bring the
    spending up to a further DEEP_SHARE of what is left of the budget: 0.3, then 0.51, then 0.66 of it, ...)
    and its four half-size sub-tiles (the ground box of their pixels' centres) weigh only what it kept; every
    other tile is a finest tile, its list and far light shared by the cells of the smallest size it covers. The
    guarantee is argued as for any level: a sub-tile's pixels are among its tile's, so its box lies within its
    tile's, whose spending and far light it inherits."""
    material, eye = inputs.material, np.asarray(inputs.eye, dtype=np.float64)
    final = tile // split_by
    grid_columns, grid_rows = tiles_for(size, final)
    list_of = np.full(grid_rows * grid_columns, -1, dtype=np.int64)
    lists: list[tuple[np.ndarray, ...]] = []  # per size: start, count, kept, plain, spent, far light (m x 5 x 4)

    def listed(at: np.ndarray, columns: int, cells: int, result: tuple[np.ndarray, ...], spent_before: np.ndarray,
               box: np.ndarray, corners: np.ndarray) -> None:
        """Finest tiles `at` (of a grid `columns` wide, each `cells` x `cells` cells of the smallest size)."""
        first_id = sum(len(part[1]) for part in lists)
        far = np.concatenate([box[:, None], corners], axis=1)
        lists.append((result[0], result[1], result[2], result[3], spent_before + result[4], far))
        rows_at, columns_at, ids = at // columns, at % columns, first_id + np.arange(len(at))
        for dy in range(cells):
            for dx in range(cells):
                y, x = rows_at * cells + dy, columns_at * cells + dx
                inside = (y < grid_rows) & (x < grid_columns)
                list_of[y[inside] * grid_columns + x[inside]] = ids[inside]

    here, columns, pixels, spent_share, sees = tiles, prints.box.shape[1], tile, 0.0, prints.sees_ground.ravel()
    while True:
        deep = count[parent] > SPLIT_FROM if pixels > final else np.zeros(len(here), dtype=bool)
        finest = np.flatnonzero(~deep)
        if len(finest):
            result = _leave_out(lights, boxes.packed[finest], parent[finest], start, count, kept,
                                np.maximum(budget - inherited[finest], 0.0), held_back, material, True, True, True,
                                eye)
            corners = far_corners(up_box[finest], up_corners[finest], level_box[finest], result[6], result[5])
            listed(here[finest], columns, pixels // final, result, inherited[finest], level_box[finest], corners)
        split = np.flatnonzero(deep)
        if not len(split):
            break
        spent_share = 1.0 - (1.0 - spent_share) * (1.0 - DEEP_SHARE)
        result = _leave_out(lights, boxes.packed[split], parent[split], start, count, kept,
                            np.maximum(budget * spent_share - inherited[split], 0.0), 0.0, material, True, False,
                            True, eye)
        split_corners = far_corners(up_box[split], up_corners[split], level_box[split], result[6], result[5])
        # the half-size tiles below the deep ones
        pixels //= 2
        sub_prints = ground_footprints(view_projection, ground_origin, ground_size, size, pixels, centre_margin,
                                       centre_margin)
        sub_columns = sub_prints.box.shape[1]
        ys, xs = np.nonzero(sub_prints.sees_ground)
        above = (ys // 2) * columns + xs // 2  # the tile each sub-tile lies in
        if not sees[above].all():  # as budget_bins checks each level: never a silent miss
            raise RuntimeError(f"budget binning: a {pixels}-pixel tile sees ground its parent does not")
        sees = sub_prints.sees_ground.ravel()
        deep_tiles = here[split]
        at = np.searchsorted(deep_tiles, above)
        below = (at < len(deep_tiles)) & (deep_tiles[np.minimum(at, len(deep_tiles) - 1)] == above)
        sub_parent = at[below]
        up_box, up_corners = level_box[split][sub_parent], split_corners[sub_parent]
        inherited = (inherited[split] + result[4])[sub_parent]
        here, columns = ys[below] * sub_columns + xs[below], sub_columns
        level_box = sub_prints.box.reshape(-1, 4)[here]
        boxes = Boxes.of(level_box, inputs)
        parent, start, count, kept = sub_parent, result[0], result[1], result[2]

    offsets = np.cumsum([0] + [len(part[2]) for part in lists])[:-1]
    lists_start = np.concatenate([part[0] + offset for part, offset in zip(lists, offsets, strict=True)])
    lists_count, all_kept, lists_plain, lists_spent, lists_far = (
        np.concatenate([part[k] for part in lists]) for k in (1, 2, 3, 4, 5))
    bins = _shared_tile_bins(final, grid_rows, grid_columns, list_of, lists_start, lists_count, all_kept,
                             lists_plain, n)
    has = list_of >= 0
    skipped_bound = np.zeros(grid_rows * grid_columns)
    skipped_bound[has] = lists_spent[list_of[has]]
    far_bilinear = np.zeros((grid_rows * grid_columns, 5, 4), dtype=np.float32)
    far_bilinear[has] = lists_far[list_of[has]]
    return BudgetBins(bins, skipped_bound.reshape(grid_rows, grid_columns), np.zeros(0), None,
                      far_bilinear.reshape(grid_rows, grid_columns, 5, 4))


def _shared_tile_bins(tile: int, rows: int, columns: int, list_of: np.ndarray, start: np.ndarray,
                      count: np.ndarray, kept: np.ndarray, plain: np.ndarray, n: int) -> TileBins:
    """TileBins where several tiles share one list: list_of[tile] (-1: none) into the lists (start, count) of
    `kept`, laid out once each (the last plain[k] of list k without their highlight)."""
    first = np.cumsum(count) - count
    indices = kept[np.repeat(start - first, count) + np.arange(int(count.sum()))]
    ranges = np.zeros((rows * columns, 2), dtype=np.int32)
    without = np.zeros(rows * columns, dtype=np.int32)
    has = list_of >= 0
    ranges[has, 0], ranges[has, 1] = first[list_of[has]], count[list_of[has]]
    without[has] = plain[list_of[has]]
    used = np.zeros(n, dtype=bool)
    used[indices] = True
    return TileBins(tile, ranges.reshape(rows, columns, 2), indices.astype(np.int32), 0, used,
                    without.reshape(rows, columns))


def far_corners(parent_box: np.ndarray, parent_corners: np.ndarray, box: np.ndarray, own_corners: np.ndarray,
                own_constant: np.ndarray) -> np.ndarray:
    """Per tile, its bilinear far light at its box's corners (m x 4 corners x 4): its parent's restricted to the
    box, plus what it interpolates itself (own_corners) and what it adds as a constant (own_constant, m x 4)."""
    return inherit_corners(parent_box, parent_corners, box) + own_corners + own_constant[:, None, :]


def inherit_corners(parent_box: np.ndarray, parent_corners: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Per tile, its parent's bilinear far light (parent_corners, m x 4 corners x 4, over parent_box) at the
    corners of its own box (m x 4): a bilinear function restricted to a smaller box is the bilinear
    interpolation of its values at that box's corners, so the child reproduces its parent's exactly. The box
    lies within its parent's (a tile's frustum within its parent's); the clip only keeps float rounding there."""
    out = np.empty_like(parent_corners)
    width = parent_box[:, 2] - parent_box[:, 0]
    depth = parent_box[:, 3] - parent_box[:, 1]
    for corner in range(4):
        x = box[:, 2] if corner & 1 else box[:, 0]
        z = box[:, 3] if corner & 2 else box[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip(np.where(width > 0, (x - parent_box[:, 0]) / width, 0.0), 0.0, 1.0)[:, None]
            u = np.clip(np.where(depth > 0, (z - parent_box[:, 1]) / depth, 0.0), 0.0, 1.0)[:, None]
        out[:, corner] = ((1 - t) * (1 - u) * parent_corners[:, 0] + t * (1 - u) * parent_corners[:, 1]
                          + (1 - t) * u * parent_corners[:, 2] + t * u * parent_corners[:, 3])
    return out


def _leave_out(lights: np.ndarray, boxes: np.ndarray, parent: np.ndarray, start: np.ndarray, count: np.ndarray,
               kept: np.ndarray, allowance: np.ndarray, held_back: float, material: tuple[float, float, float],
               approximate: bool, split: bool, bilinear: bool, eye: np.ndarray) -> tuple[np.ndarray, ...]:
    """kernel.leave_out over the tiles, in pieces (_in_pieces)."""
    kernel = _kernel()

    def run(part: slice) -> tuple[np.ndarray, ...]:
        return kernel.leave_out(lights, boxes[part], parent[part], start, count, kept, allowance[part],
                                held_back, *material, approximate, split, bilinear, eye)

    return _in_pieces(parent, count, run)


def _walk_tree(tree: LightTree, lights: np.ndarray, boxes: np.ndarray, parent: np.ndarray, start: np.ndarray,
               count: np.ndarray, kept: np.ndarray, allowance: np.ndarray, goal: np.ndarray, held_back: float,
               material: tuple[float, float, float], finest: bool, split: bool) -> tuple[np.ndarray, ...]:
    """tree_kernel.walk over the tiles, in pieces (_in_pieces): the finest level's lists are lights, a
    coarser level's the nodes its children start from."""
    from lighteditor.maths import tree_kernel

    def run(part: slice) -> tuple[np.ndarray, ...]:
        walked = tree_kernel.walk(tree.nodes, tree.children, tree.leaf_light, lights, boxes[part], parent[part],
                                  start, count, kept, allowance[part], goal[part], held_back, *material, finest,
                                  split)
        return (*walked, np.zeros((0, 4, 4)))  # no bilinear corners

    return _in_pieces(parent, count, run)


def _in_pieces(parent: np.ndarray, count: np.ndarray,
               run: Callable[[slice], tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """A kernel over the tiles in one piece per core (the kernels let go of the GIL; each piece is serial, so
    no parallel runtime is needed), joined in order: run(tiles) gives (start, count, list, and per tile plain,
    spent, far, and bilinear corners)."""
    pieces = min(_cores(), max(1, len(parent) // PIECE_TILES))
    # Pieces of equal work: tiles near the horizon keep many more lights than those at the bottom.
    work = np.cumsum(count[parent])
    bounds = np.searchsorted(work, np.linspace(0, work[-1] if len(work) else 0, pieces + 1)[1:-1])
    bounds = np.concatenate([[0], bounds, [len(parent)]])

    def piece(k: int) -> tuple[np.ndarray, ...]:
        return run(slice(bounds[k], bounds[k + 1]))

    results = list(_pool().map(piece, range(pieces))) if pieces > 1 else [piece(0)]
    offsets = np.cumsum([0] + [len(r[2]) for r in results[:-1]])
    return (np.concatenate([r[0] + offset for r, offset in zip(results, offsets, strict=True)]),
            *(np.concatenate([r[k] for r in results]) for k in range(1, 7)))


def _cores() -> int:
    """The cores this process may run on (its affinity, where the OS says: a container's share, a --jobs
    worker's), else all."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@functools.cache
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=_cores(), thread_name_prefix="budget")


def _tile_bins(tile: int, rows: int, columns: int, tiles: np.ndarray, start: np.ndarray, count: np.ndarray,
               kept: np.ndarray, plain: np.ndarray, n: int) -> TileBins:
    """TileBins from each tile's (start, count) into `kept` (each list as made: in the scene's order, the plain
    lights last), the last plain[k] of tile k's evaluated without their highlight."""
    first = np.cumsum(count) - count
    indices = kept[np.repeat(start - first, count) + np.arange(int(count.sum()))]
    ranges = np.zeros((rows * columns, 2), dtype=np.int32)
    ranges[tiles, 0], ranges[tiles, 1] = first, count
    used = np.zeros(n, dtype=bool)
    used[indices] = True
    without = np.zeros(rows * columns, dtype=np.int32)
    without[tiles] = plain
    return TileBins(tile, ranges.reshape(rows, columns, 2), indices.astype(np.int32), 0, used,
                    without.reshape(rows, columns))


def pixel_minimum(inputs: BoundInputs, points: np.ndarray, budget_steps: float) -> np.ndarray:
    """Per ground point (k x 3): the fewest lights any method must evaluate there to stay within the budget
    with these bounds (the bound at a point is the light's contribution with texture 1): what is left after
    skipping smallest first at that point alone. The yardstick of budget_bins' work efficiency."""
    kernel = _kernel()
    n = len(inputs.positions)
    boxes = Boxes.of(np.stack([points[:, 0], points[:, 2], points[:, 0], points[:, 2]], axis=1), inputs)
    _, count, _, _, _, _, _ = kernel.leave_out(
        inputs.packed(), boxes.packed, np.zeros(len(points), dtype=np.int64), np.zeros(1, dtype=np.int64),
        np.array([n], dtype=np.int64), np.arange(n, dtype=np.int64), np.full(len(points), budget_steps * STEP_8BIT),
        0.0, *inputs.material, False, False, False, np.asarray(inputs.eye, dtype=np.float64))
    return count
