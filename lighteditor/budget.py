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

This is done coarse to fine (LEVELS), so that ten thousand lights cost little: big tiles leave out, within a
share of the budget, the lights that matter little over all of them; each smaller tile sees only what its parent
kept, with what its ancestors spent already taken from its budget. Coordinates are the frame's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lighteditor.culling import TileBins, tile_corners, tiles_for
from lighteditor.falloff import STEP_8BIT, contribution_bound
from lighteditor.light_table import LightTable

DEFAULT_BUDGET = 0.5  # steps: with the 8-bit rounding, within one step of the exact image
# (tile scale, share of the budget spendable down to that level), coarse to fine: a tile of scale k is k x k
# tiles; each level sees only what its parent kept, so ten thousand lights cost little.
LEVELS = ((16, 0.15), (4, 0.3), (2, 0.5), (1, 1.0))
SLACK = 1e-9  # added to every bound of s: float rounding stays on the safe side
SAFETY = 1.0 - 1e-9  # the budget as compared: cumulative sums are rounded too
LOW_SAFETY = 1.0 - 1e-9  # lower bounds are rounded down by as much
CHUNK = 1 << 15  # pairs bounded at a time


@dataclass(frozen=True, slots=True)
class Footprints:
    """Per tile of one size: the box (x0, z0, x1, z1) of the ground it can show, and whether it shows any."""

    tile: int
    box: np.ndarray  # rows x columns x 4, inside the ground's rectangle
    sees_ground: np.ndarray  # rows x columns bool


# The frustum's twelve edges as pairs of (corner y, corner x, near/far) indices.
_CORNERS = [(a, b, k) for a in (0, 1) for b in (0, 1) for k in (0, 1)]
_EDGES = [(p, q) for p in _CORNERS for q in _CORNERS if p < q and sum(i != j for i, j in zip(p, q, strict=True)) == 1]


def ground_footprints(view_projection: np.ndarray, ground_origin: np.ndarray, ground_size: tuple[float, float],
                      size: tuple[int, int], tile: int) -> Footprints:
    """Per tile, the box around where its frustum (widened by a pixel, near to far plane) meets the ground plane,
    cut to the ground's rectangle. The frustum is convex and bounded, so that region is the convex hull of the
    points where its edges cross the plane: exact and finite also for tiles over the horizon."""
    plane_y = float(ground_origin[1])
    corners = tile_corners(view_projection, size, tile)
    starts = np.stack([corners[:, :, a, b, k] for (a, b, k), _ in _EDGES], axis=2)  # rows x columns x 12 x 3
    ends = np.stack([corners[:, :, a, b, k] for _, (a, b, k) in _EDGES], axis=2)
    hs, he = starts[..., 1] - plane_y, ends[..., 1] - plane_y
    crosses = (hs <= 0.0) != (he <= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crosses, hs / (hs - he), 0.0)
    points = starts + t[..., None] * (ends - starts)
    on_plane = np.concatenate([crosses, hs == 0.0, he == 0.0], axis=2)
    xz = np.concatenate([points, starts, ends], axis=2)[..., [0, 2]]
    low = np.where(on_plane[..., None], xz, np.inf).min(axis=2)
    high = np.where(on_plane[..., None], xz, -np.inf).max(axis=2)
    rect = np.array([ground_origin[0], ground_origin[2], ground_origin[0] + ground_size[0],
                     ground_origin[2] + ground_size[1]])
    box = np.concatenate([np.maximum(low, rect[:2]), np.minimum(high, rect[2:])], axis=-1)
    sees = (box[..., 0] <= box[..., 2]) & (box[..., 1] <= box[..., 3])
    return Footprints(tile, np.where(sees[..., None], box, 0.0), sees)


@dataclass(frozen=True, slots=True)
class BoundInputs:
    """What pair_bounds reads of the lights, the material and the eye (the frame's coordinates)."""

    lights: LightTable
    positions: np.ndarray  # n x 3
    specular_intensity: float
    specular_power: float
    eye: np.ndarray
    plane_y: float

    @property
    def max_channel(self) -> np.ndarray:
        return self.lights.color.max(axis=1, initial=0.0)


@dataclass(frozen=True, slots=True)
class Boxes:
    """Ground boxes (x0, z0, x1, z1) with what the specular bound needs of each, computed once per box."""

    box: np.ndarray  # m x 4
    centre: np.ndarray  # m x 3, on the plane
    radius: np.ndarray  # m: half the diagonal
    eye_direction: np.ndarray  # m x 3: unit, from the centre towards the eye
    eye_cone: np.ndarray  # m x 2: sin and cos of the half-angle of the directions from the box towards the eye

    @classmethod
    def of(cls, box: np.ndarray, inputs: BoundInputs) -> Boxes:
        centre = np.stack([(box[:, 0] + box[:, 2]) * 0.5, np.full(len(box), inputs.plane_y),
                           (box[:, 1] + box[:, 3]) * 0.5], axis=1)
        radius = 0.5 * np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1])
        to_eye = inputs.eye[None, :] - centre
        distance = np.sqrt(np.einsum("ij,ij->i", to_eye, to_eye))
        with np.errstate(divide="ignore", invalid="ignore"):
            direction = np.nan_to_num(to_eye / distance[:, None])
            return cls(box, centre, radius, direction, _cone(radius, distance))


def _cone(radius: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """(sin, cos) of the half-angle a ball of `radius` subtends at `distance`: a right angle when within it."""
    with np.errstate(divide="ignore", invalid="ignore"):
        sine = np.where(radius < distance, radius / distance, 1.0)
    return np.stack([sine, np.sqrt(1.0 - sine * sine)], axis=-1)


def pair_bounds(inputs: BoundInputs, boxes: Boxes, box_of: np.ndarray, light_of: np.ndarray) -> np.ndarray:
    """Upper bound of light light_of[k]'s largest channel over box box_of[k]: see the module docstring."""
    return inputs.max_channel[light_of] * pair_interval(inputs, boxes, box_of, light_of, with_low=False)[1]


def pair_interval(inputs: BoundInputs, boxes: Boxes, box_of: np.ndarray, light_of: np.ndarray,
                  with_low: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(low, high): bounds of light light_of[k]'s (Ka + Kd * diffuse factor + Ks * s^p) / attenuation over box
    box_of[k], before its colour and the texture. The attenuation and the diffuse factor h / d are monotonic in
    the distance, so the box's nearest and farthest points bound them; s^p is bounded by the cones below.
    with_low=False leaves low at 0 (cheaper: the skip-only bound needs only high)."""
    position = inputs.positions[light_of]
    box = boxes.box[box_of]
    h = position[:, 1] - inputs.plane_y
    dx = np.maximum(np.maximum(box[:, 0] - position[:, 0], position[:, 0] - box[:, 2]), 0.0)
    dz = np.maximum(np.maximum(box[:, 1] - position[:, 2], position[:, 2] - box[:, 3]), 0.0)
    nearest = np.sqrt(dx * dx + dz * dz + h * h)
    on_light = nearest == 0.0  # the light on the surface: it shines straight down the normal
    with np.errstate(divide="ignore", invalid="ignore"):
        diffuse_high = np.where(on_light, 1.0, np.clip(h / nearest, 0.0, 1.0))
    if inputs.specular_intensity > 0.0:
        specular_low, specular_high = _specular_bound(inputs, boxes, box_of, position, h, with_low)
    else:
        specular_low = specular_high = np.zeros(len(light_of))
    lit = (h >= 0.0) | on_light  # below the plane only the ambient term reaches the ground
    lights = inputs.lights
    constant, linear, exp = lights.constant[light_of], lights.linear[light_of], lights.exp[light_of]
    ambient, diffuse = lights.ambient_intensity[light_of], lights.diffuse_intensity[light_of]
    high = contribution_bound(1.0, ambient, diffuse, inputs.specular_intensity, constant, linear, exp, nearest,
                              np.where(lit, diffuse_high, 0.0), np.where(lit, specular_high, 0.0))
    if not with_low:
        return np.zeros(len(light_of)), high
    farthest = pair_reach(inputs, box, light_of)
    with np.errstate(divide="ignore", invalid="ignore"):
        diffuse_low = np.where(h > 0.0, np.clip(h / farthest, 0.0, 1.0), 0.0)
    # The same formula at the far side with its factors at their least (no highlight where h <= 0: N.L <= 0).
    low = contribution_bound(1.0, ambient, diffuse, inputs.specular_intensity, constant, linear, exp, farthest,
                             diffuse_low, np.where(h > 0.0, specular_low, 0.0))
    return np.minimum(low * LOW_SAFETY, high), high


def _specular_bound(inputs: BoundInputs, boxes: Boxes, box_of: np.ndarray, position: np.ndarray,
                    h: np.ndarray, with_low: bool) -> tuple[np.ndarray, np.ndarray]:
    """(Least, largest) s^p over each box: s = dot(V, R), V towards the eye, R = the mirror image's ray through the
    point.

    Every point P of a box lies within `radius` of its centre c, so the direction from a point X to P is within
    beta = asin(radius / |c - X|) of the direction to c; where X is within the ball, every direction (s up to 1,
    down to 0). With theta the
    angle between V and R at the centre, every angle between a V and an R is at least theta - beta_eye -
    beta_light: s <= 1 where that is <= 0, else cos(theta - beta), and no highlight where it reaches 90 degrees.
    Likewise every angle is at most theta + beta: s >= cos(theta + beta) while that is below 90 degrees, else the
    least is 0. Worked with sines and cosines (no inverse trigonometry: this runs on millions of pairs).
    """
    centre = boxes.centre[box_of]
    # From the light's mirror image below the plane to the centre: R at the centre.
    rx, rz = centre[:, 0] - position[:, 0], centre[:, 2] - position[:, 2]
    distance = np.sqrt(rx * rx + h * h + rz * rz)
    eye = boxes.eye_direction[box_of]
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_theta = np.clip(np.nan_to_num((eye[:, 0] * rx + eye[:, 1] * h + eye[:, 2] * rz) / distance, nan=1.0),
                            -1.0, 1.0)
    sin_theta = np.sqrt(1.0 - cos_theta * cos_theta)
    light_cone = _cone(boxes.radius[box_of], distance)
    eye_cone = boxes.eye_cone[box_of]
    # beta = beta_eye + beta_light, in [0, pi]
    sin_beta = eye_cone[:, 0] * light_cone[:, 1] + eye_cone[:, 1] * light_cone[:, 0]
    cos_beta = eye_cone[:, 1] * light_cone[:, 1] - eye_cone[:, 0] * light_cone[:, 0]
    # The eye or the mirror image within the box's ball: the directions to the box go every way, not 90 degrees.
    anywhere = (eye_cone[:, 0] >= 1.0) | (light_cone[:, 0] >= 1.0)
    within = (cos_theta >= cos_beta) | anywhere  # theta <= beta: the cones overlap, s may reach 1
    s = np.where(within, 1.0, np.minimum(cos_theta * cos_beta + sin_theta * sin_beta + SLACK, 1.0))
    with np.errstate(over="ignore", under="ignore"):
        high = np.where(s > 0.0, _power(np.maximum(s, 0.0), inputs.specular_power), 0.0)
        if not with_low:
            return np.zeros(len(s)), high
        # theta + beta in [0, 90) degrees exactly where its cosine is > 0 and its sine >= 0
        cos_sum = cos_theta * cos_beta - sin_theta * sin_beta - SLACK
        sin_sum = sin_theta * cos_beta + cos_theta * sin_beta
        least = np.where((cos_sum > 0.0) & (sin_sum >= 0.0) & ~anywhere, cos_sum, 0.0)
        low = np.where(least > 0.0, _power(least, inputs.specular_power), 0.0)
    return low, high


def _power(base: np.ndarray, exponent: float) -> np.ndarray:
    """base ** exponent for bases in [0, 1]; by squaring where the exponent is a small whole number (the usual
    specular powers: several times faster than np.power on millions of pairs, and exact to a few ulps)."""
    if exponent == int(exponent) and 1 <= exponent <= 256:
        result, square, k = None, base, int(exponent)
        while k:
            if k & 1:
                result = square if result is None else result * square
            k >>= 1
            if k:
                square = square * square
        return result
    return np.power(base, exponent)


def pair_reach(inputs: BoundInputs, boxes: np.ndarray, light_of: np.ndarray) -> np.ndarray:
    """The farthest distance from light light_of[k] to box boxes[k]: how far a light volume must reach."""
    position = inputs.positions[light_of]
    dx = np.maximum(np.abs(boxes[:, 0] - position[:, 0]), np.abs(boxes[:, 2] - position[:, 0]))
    dz = np.maximum(np.abs(boxes[:, 1] - position[:, 2]), np.abs(boxes[:, 3] - position[:, 2]))
    h = position[:, 1] - inputs.plane_y
    return np.sqrt(dx * dx + dz * dz + h * h)


def skip_smallest(group: np.ndarray, bound: np.ndarray, allowance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per group, skip entries smallest bound first while their sum stays within allowance[group].

    Returns (skipped mask over the entries, the skipped sum per group). An entry above its group's allowance
    can never be skipped, so only the others are sorted (by one float key: group + b / (1 + b)).
    """
    skipped = np.zeros(len(group), dtype=bool)
    spent = np.zeros(len(allowance))
    limit = allowance * SAFETY
    candidates = np.flatnonzero(bound <= limit[group])
    if not len(candidates):
        return skipped, spent
    g, b = group[candidates], bound[candidates]
    order = np.argsort(g + b / (1.0 + b))
    g, b, candidates = g[order], b[order], candidates[order]
    total = np.cumsum(b)
    counts = np.bincount(g, minlength=len(allowance))
    before = np.concatenate([[0.0], total])[np.cumsum(counts) - counts]  # the running sum before each group
    chosen = total - before[g] <= limit[g]
    skipped[candidates[chosen]] = True
    spent = np.bincount(g, weights=np.where(chosen, b, 0.0), minlength=len(allowance))
    return skipped, spent


@dataclass(frozen=True, slots=True)
class BudgetBins:
    """The tiles' light lists under a budget, with what was left out and how far each light must reach."""

    bins: TileBins
    skipped_bound: np.ndarray  # rows x columns: per tile, the bound of the error of what it leaves out (linear)
    reach: np.ndarray  # per light: farthest distance to a tile that keeps it (0 where none does)
    # rows x columns x 4 (float32), with approximate=True: per tile, the RGB (and the colourless sum, as alpha)
    # of the lights it does not evaluate, each at the middle of its range over the tile; None when skipping
    far_light: np.ndarray | None = None


class _Level:
    """One level's pairs: the error each would cost if left out, and, approximating, what it would add."""

    def __init__(self, inputs: BoundInputs, boxes: Boxes, group: np.ndarray, light_of: np.ndarray,
                 approximate: bool) -> None:
        low, high = np.empty(len(group)), np.empty(len(group))
        for start in range(0, len(group), CHUNK):  # in pieces that stay in the cache: about twice as fast
            part = slice(start, start + CHUNK)
            low[part], high[part] = pair_interval(inputs, boxes, group[part], light_of[part], with_low=approximate)
        channel = inputs.max_channel[light_of]
        # Left out entirely, a light is off by up to high; added at the middle of [low, high], by half the width.
        self.cost = channel * ((high - low) * 0.5 if approximate else high)
        self.middle = (low + high) * 0.5 if approximate else None
        self.group, self.light_of = group, light_of

    def leave_out(self, allowance: np.ndarray, lights: LightTable,
                  groups: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(kept mask, error spent per group, far light per group: groups x 4 or None)."""
        left_out, spent = skip_smallest(self.group, self.cost, allowance)
        if self.middle is None:
            return ~left_out, spent, None
        g, m = self.group[left_out], self.middle[left_out]
        colour = lights.color[self.light_of[left_out]]
        far = np.stack([np.bincount(g, weights=m * colour[:, c], minlength=groups) for c in range(3)]
                       + [np.bincount(g, weights=m, minlength=groups)], axis=1)
        return ~left_out, spent, far


def budget_bins(inputs: BoundInputs, view_projection: np.ndarray, ground_origin: np.ndarray,
                ground_size: tuple[float, float], size: tuple[int, int], tile: int, budget_steps: float,
                with_reach: bool = False, approximate: bool = False) -> BudgetBins:
    """Per tile of `tile` pixels, the lights to evaluate so that what is left out costs at most budget_steps / 255.

    approximate=False skips the lights left out; approximate=True adds each at the middle of its range over the
    tile instead (far_light), which costs half its width there: far lights vary little over a tile, so many
    more of them can be left out. with_reach: also how far each light must reach (deferred's volumes).
    """
    budget = budget_steps * STEP_8BIT
    n = len(inputs.positions)
    columns, rows = tiles_for(size, tile)
    # Level by level, coarse to fine: each tile takes its parent's survivors (all lights at the top) and may
    # spend up to its level's share of the budget, less what its ancestors spent.
    parent_tiles, parent_columns, parent_scale = None, 1, 1
    light_of = np.arange(n)
    group = np.zeros(n, dtype=np.int64)
    spent = np.zeros(1)
    far = np.zeros((1, 4)) if approximate else None
    for scale, share in LEVELS:
        prints = ground_footprints(view_projection, ground_origin, ground_size, size, tile * scale)
        level_columns = prints.box.shape[1]
        ys, xs = np.nonzero(prints.sees_ground)
        tiles = ys * level_columns + xs
        if parent_tiles is None:
            parent = np.zeros(len(tiles), dtype=np.int64)
        else:
            up = parent_scale // scale
            parent = np.searchsorted(parent_tiles, (ys // up) * parent_columns + xs // up)
        per_parent = np.bincount(group, minlength=len(spent))
        first = np.cumsum(per_parent) - per_parent
        pairs = per_parent[parent]
        tile_of = np.repeat(np.arange(len(tiles)), pairs)
        offset = np.arange(len(tile_of)) - np.repeat(np.cumsum(pairs) - pairs, pairs)
        boxes = Boxes.of(prints.box.reshape(-1, 4)[tiles], inputs)
        level = _Level(inputs, boxes, tile_of, light_of[first[parent[tile_of]] + offset], approximate)
        inherited = spent[parent]
        kept, level_spent, level_far = level.leave_out(np.maximum(budget * share - inherited, 0.0), inputs.lights,
                                                       len(tiles))
        light_of, group = level.light_of[kept], level.group[kept]  # grouped by tile, as made
        spent = inherited + level_spent
        if far is not None:
            far = far[parent] + level_far
        parent_tiles, parent_columns, parent_scale = tiles, level_columns, scale
    fine_tiles, tile_of, fine_boxes = parent_tiles, group, boxes

    reach = np.zeros(0)
    if with_reach:
        reach = _max_per(light_of, pair_reach(inputs, fine_boxes.box[tile_of], light_of), n)
    skipped_bound = np.zeros((rows, columns))
    skipped_bound.ravel()[fine_tiles] = spent
    far_light = None
    if far is not None:
        far_light = np.zeros((rows * columns, 4), dtype=np.float32)
        far_light[fine_tiles] = far
        far_light = far_light.reshape(rows, columns, 4)
    return BudgetBins(_tile_bins(tile, rows, columns, fine_tiles[tile_of], light_of, n), skipped_bound, reach,
                      far_light)


def _max_per(index: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    """out[i] = max of values where index == i, 0 where none (np.maximum.at, without its slowness)."""
    out = np.zeros(n)
    if len(index):
        order = np.lexsort((values, index))
        last = np.flatnonzero(np.diff(index[order], append=-1))  # the largest value of each index comes last
        out[index[order][last]] = values[order][last]
    return out


def _tile_bins(tile: int, rows: int, columns: int, tile_id: np.ndarray, light_of: np.ndarray,
               n: int) -> TileBins:
    order = np.lexsort((light_of, tile_id))  # per tile in the scene's order
    counts = np.bincount(tile_id, minlength=rows * columns)
    first = np.cumsum(counts) - counts
    ranges = np.stack([first, counts], axis=1).reshape(rows, columns, 2).astype(np.int32)
    kept = np.zeros(n, dtype=bool)
    kept[light_of] = True
    return TileBins(tile, ranges, light_of[order].astype(np.int32), 0, kept)


def pixel_minimum(inputs: BoundInputs, points: np.ndarray, budget_steps: float, chunk: int = 256) -> np.ndarray:
    """Per ground point (k x 3): the fewest lights any method must evaluate there to stay within the budget
    with these bounds (the bound at a point is the light's contribution with texture 1): what is left after
    skipping smallest first at that point alone. The yardstick of budget_bins' work efficiency."""
    n = len(inputs.positions)
    out = np.zeros(len(points), dtype=np.int64)
    light_index = np.arange(n)
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk]
        group = np.repeat(np.arange(len(p)), n)
        boxes = Boxes.of(np.stack([p[:, 0], p[:, 2], p[:, 0], p[:, 2]], axis=1), inputs)
        bound = pair_bounds(inputs, boxes, group, np.tile(light_index, len(p)))
        skipped, _ = skip_smallest(group, bound, np.full(len(p), budget_steps * STEP_8BIT))
        out[start:start + chunk] = n - np.bincount(group, weights=skipped, minlength=len(p)).astype(np.int64)
    return out
