"""The light tree's compiled loops (numba): its build and refit (lighteditor.maths.light_tree) and the budget's walk
down it per tile (lighteditor.maths.budget). The bounds a node's lights share are budget_kernel.node_range, whose
formulas are the per-light bounds' own; this module only builds, refits and walks. Its kernels are nogil, as
budget_kernel's are (and for the same reasons).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core import config as numba_config

from lighteditor.maths import budget_kernel as bk
from lighteditor.maths.budget_kernel import (
    LIGHT_AMBIENT,
    LIGHT_CHANNEL,
    LIGHT_CONSTANT,
    LIGHT_DIFFUSE,
    LIGHT_EXP,
    LIGHT_LINEAR,
    LIGHT_RED,
    LIGHT_X,
    NODE_AMBIENT,
    NODE_COLUMNS,
    NODE_CONSTANT,
    NODE_CONSTANT_MAX,
    NODE_DIFFUSE,
    NODE_EXP,
    NODE_EXP_MAX,
    NODE_LINEAR,
    NODE_LINEAR_MAX,
    NODE_WEIGHT,
    NODE_X0,
    NODE_X1,
    SAFETY,
    approximated,
    cheapest_within,
    highlight_range,
    node_range,
)
from lighteditor.maths.kernel_cache import point_numba_at

# The compiled kernels live beside budget_kernel's (a folder named after its sources and falloff's, whose
# formulas node_range inlines); numba itself notices a change to this file.
_PREVIOUS_FOLDER = point_numba_at(bk.FOLDER)
CACHE = bk.CACHE
MORTON_BITS = 21  # per axis: 63 bits a code


@njit(cache=CACHE, error_model="numpy", nogil=True)
def _spread_bits(value: np.uint64) -> np.uint64:
    """The low 21 bits of value, two zero bits after each (the 3D Morton interleave)."""
    x = value & np.uint64(0x1FFFFF)
    x = (x | (x << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    x = (x | (x << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    x = (x | (x << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    x = (x | (x << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    x = (x | (x << np.uint64(2))) & np.uint64(0x1249249249249249)
    return x


@njit(cache=CACHE, error_model="numpy", nogil=True)
def morton_codes(positions: np.ndarray) -> np.ndarray:
    """Per light, the Morton code of its position in the lights' bounding cube (one scale for every axis, so
    that the few units of height of a wide field do not split it first)."""
    n = len(positions)
    codes = np.zeros(n, np.uint64)
    if n == 0:
        return codes
    low = np.empty(3)
    extent = 0.0
    for axis in range(3):
        low[axis] = positions[:, axis].min()
        extent = max(extent, positions[:, axis].max() - low[axis])
    scale = ((1 << MORTON_BITS) - 1) / extent if extent > 0.0 else 0.0
    for i in range(n):
        code = np.uint64(0)
        for axis in range(3):
            q = np.uint64(min(max(int((positions[i, axis] - low[axis]) * scale), 0), (1 << MORTON_BITS) - 1))
            code |= _spread_bits(q) << np.uint64(2 - axis)
        codes[i] = code
    return codes


@njit(cache=CACHE, error_model="numpy", nogil=True)
def _split(codes: np.ndarray, a: int, b: int) -> int:
    """Where [a, b) of the sorted codes splits: at the first code with the highest bit in which the range's
    codes differ (all before it have that bit clear), or in the middle where they are all equal."""
    difference = codes[a] ^ codes[b - 1]
    if difference == 0:
        return (a + b) // 2
    bit = np.uint64(63)
    while not (difference >> bit) & np.uint64(1):
        bit -= np.uint64(1)
    lo, hi = a, b - 1  # codes[hi] has the bit set, codes[a] does not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if (codes[mid] >> bit) & np.uint64(1):
            hi = mid
        else:
            lo = mid
    return hi


@njit(cache=CACHE, error_model="numpy", nogil=True)
def build_topology(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The binary tree over the sorted codes, top down (each range split by _split): per node its children
    (-1 at leaves), its first light in the sorted order and how many. Every node comes before its children, so
    a pass from the last node to the first meets children before their parent. 2n - 1 nodes."""
    n = len(codes)
    total = max(2 * n - 1, 0)
    children = np.full((total, 2), -1, np.int64)
    first = np.zeros(total, np.int64)
    count = np.zeros(total, np.int64)
    if n == 0:
        return children, first, count
    stack = np.empty(total, np.int64)
    stack[0] = 0
    top = 1
    count[0] = n
    made = 1
    while top:
        top -= 1
        k = stack[top]
        a, b = first[k], first[k] + count[k]
        if b - a == 1:
            continue
        s = _split(codes, a, b)
        left, right = made, made + 1
        made += 2
        children[k, 0], children[k, 1] = left, right
        first[left], count[left] = a, s - a
        first[right], count[right] = s, b - s
        stack[top], stack[top + 1] = left, right
        top += 2
    return children, first, count


@njit(cache=CACHE, error_model="numpy", nogil=True)
def refit(lights: np.ndarray, children: np.ndarray, first: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Every node's bounds (budget_kernel.NODE_*) from its lights (packed as budget_kernel reads them), children
    before parents: a leaf's from its light, an inner node's from its two children's. O(nodes)."""
    total = len(children)
    nodes = np.zeros((total, NODE_COLUMNS))
    for k in range(total - 1, -1, -1):
        left, right = children[k, 0], children[k, 1]
        if left < 0:
            j = order[first[k]]
            for axis in range(3):
                nodes[k, NODE_X0 + axis] = nodes[k, NODE_X1 + axis] = lights[j, LIGHT_X + axis]
            for ch in range(4):
                colour = lights[j, LIGHT_RED + ch] if ch < 3 else 1.0
                nodes[k, NODE_WEIGHT + ch] = colour
                nodes[k, NODE_AMBIENT + ch] = colour * lights[j, LIGHT_AMBIENT]
                nodes[k, NODE_DIFFUSE + ch] = colour * lights[j, LIGHT_DIFFUSE]
            nodes[k, NODE_CONSTANT] = nodes[k, NODE_CONSTANT_MAX] = lights[j, LIGHT_CONSTANT]
            nodes[k, NODE_LINEAR] = nodes[k, NODE_LINEAR_MAX] = lights[j, LIGHT_LINEAR]
            nodes[k, NODE_EXP] = nodes[k, NODE_EXP_MAX] = lights[j, LIGHT_EXP]
            continue
        for axis in range(3):
            nodes[k, NODE_X0 + axis] = min(nodes[left, NODE_X0 + axis], nodes[right, NODE_X0 + axis])
            nodes[k, NODE_X1 + axis] = max(nodes[left, NODE_X1 + axis], nodes[right, NODE_X1 + axis])
        for column in range(NODE_WEIGHT, NODE_DIFFUSE + 4):
            nodes[k, column] = nodes[left, column] + nodes[right, column]
        for column in (NODE_CONSTANT, NODE_LINEAR, NODE_EXP):
            nodes[k, column] = min(nodes[left, column], nodes[right, column])
        for column in (NODE_CONSTANT_MAX, NODE_LINEAR_MAX, NODE_EXP_MAX):
            nodes[k, column] = max(nodes[left, column], nodes[right, column])
    return nodes


@njit(cache=CACHE, error_model="numpy", inline="always")
def _push(cost: np.ndarray, node: np.ndarray, middle: np.ndarray, size: int, value: float, k: int,
          low: np.ndarray, high: np.ndarray) -> int:
    """Adds (value, k, the middle of [low, high]) to the max-heap of `size` entries; returns the new size."""
    i = size
    while i > 0:
        up = (i - 1) // 2
        if cost[up] >= value:
            break
        cost[i], node[i] = cost[up], node[up]
        for ch in range(4):
            middle[i, ch] = middle[up, ch]
        i = up
    cost[i], node[i] = value, k
    for ch in range(4):
        middle[i, ch] = (low[ch] + high[ch]) * 0.5
    return size + 1


@njit(cache=CACHE, error_model="numpy", inline="always")
def _pop(cost: np.ndarray, node: np.ndarray, middle: np.ndarray, size: int) -> int:
    """Removes the heap's dearest entry (read it at [0] first); returns the new size."""
    size -= 1
    value, k = cost[size], node[size]
    m0, m1, m2, m3 = middle[size, 0], middle[size, 1], middle[size, 2], middle[size, 3]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and cost[child + 1] > cost[child]:
            child += 1
        if cost[child] <= value:
            break
        cost[i], node[i] = cost[child], node[child]
        for ch in range(4):
            middle[i, ch] = middle[child, ch]
        i = child
    if size > 0:
        cost[i], node[i] = value, k
        middle[i, 0], middle[i, 1], middle[i, 2], middle[i, 3] = m0, m1, m2, m3
    return size


@njit(cache=CACHE, error_model="numpy", inline="always")
def _append(out: np.ndarray, used: int, value: int) -> np.ndarray:
    if used == len(out):
        grown = np.empty(2 * len(out), np.int64)
        grown[:used] = out[:used]
        out = grown
    out[used] = value
    return out


@njit(cache=CACHE, error_model="numpy", nogil=True)
def walk(nodes: np.ndarray, children: np.ndarray, leaf_light: np.ndarray, lights: np.ndarray, boxes: np.ndarray,
         parent_of: np.ndarray, parent_start: np.ndarray, parent_count: np.ndarray, parent_items: np.ndarray,
         allowance: np.ndarray, goal: np.ndarray, held_back: float, specular: float, power: float, plane_y: float,
         finest: bool, split: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per box c, the cut through the light tree below its parent's (parent_items[parent_start[p]:][:
    parent_count[p]], p = parent_of[c], node numbers): the dearest node (node_range's cost over the box) is
    opened first while the cut's costs add up to more than goal[c] (finest: allowance[c] less held_back); a leaf
    opened is a light to evaluate (finest) or handed down as it is (coarser).

    finest: every node left in the cut is added at the middle of its range (far, spent); then, with split, of
    the lights evaluated the highlights of the cheapest are left out while all costs stay within allowance[c]
    (leave_out's rule). Returns per box the (start, count) of its lights (the ones without their highlight last,
    `plain` of them), the lights, plain, spent and far, as budget_kernel.leave_out does.
    Coarser: of the cut, the cheapest nodes are added at the middle while their costs fit allowance[c]; the
    rest (and the leaves met) are the box's items for its children, node numbers in place of lights.
    """
    m = len(parent_of)
    capacity = len(nodes) + 1  # a cut holds at most as many nodes as there are lights
    heap_cost, heap_node = np.empty(capacity), np.empty(capacity, np.int64)
    heap_middle = np.empty((capacity, 4))
    low, high = np.empty(4), np.empty(4)
    scratch, chosen = np.empty(capacity), np.empty(capacity, np.bool_)
    opened = np.empty(capacity, np.int64)
    kept_cost, kept_middle = np.empty(capacity), np.empty(capacity)
    start, count, plain = np.zeros(m, np.int64), np.zeros(m, np.int64), np.zeros(m, np.int64)
    spent, far = np.zeros(m), np.zeros((m, 4))
    out = np.empty(max(16, 2 * m), np.int64)
    used_out = 0
    for c in range(m):
        p = parent_of[c]
        size, total = 0, 0.0
        for i in range(parent_count[p]):
            k = parent_items[parent_start[p] + i]
            cost = node_range(nodes, k, boxes, c, specular, power, plane_y, low, high)
            size = _push(heap_cost, heap_node, heap_middle, size, cost, k, low, high)
            total += cost
        limit = allowance[c] * SAFETY
        target = limit - held_back if finest else goal[c] * SAFETY
        n_open = 0
        while True:
            while total > target and size > 0:
                cost, k = heap_cost[0], heap_node[0]
                size = _pop(heap_cost, heap_node, heap_middle, size)
                total -= cost
                if children[k, 0] < 0:
                    opened[n_open] = k
                    n_open += 1
                    continue
                for side in range(2):
                    child = children[k, side]
                    cost = node_range(nodes, child, boxes, c, specular, power, plane_y, low, high)
                    size = _push(heap_cost, heap_node, heap_middle, size, cost, child, low, high)
                    total += cost
            total = 0.0  # the running sum drifts with its additions and subtractions: the exact one decides
            for i in range(size):
                total += heap_cost[i]
            if total <= target or size == 0:
                break
        start[c] = used_out
        if finest:
            used = total
            for i in range(size):
                for ch in range(4):
                    far[c, ch] += heap_middle[i, ch]
            evaluated = np.sort(leaf_light[opened[:n_open]])
            without = np.zeros(n_open, np.bool_)
            if split:
                for q in range(n_open):
                    j = evaluated[q]
                    low_h, high_h = highlight_range(lights, j, boxes, c, specular, power, plane_y)
                    kept_cost[q], kept_middle[q] = approximated(lights[j, LIGHT_CHANNEL], low_h, high_h)
                used += cheapest_within(kept_cost, n_open, limit - used, scratch, without)
            for q in range(n_open):
                if without[q]:
                    j = evaluated[q]
                    for ch in range(3):
                        far[c, ch] += kept_middle[q] * lights[j, LIGHT_RED + ch]
                    far[c, 3] += kept_middle[q]
            for q in range(n_open):
                if not without[q]:
                    out = _append(out, used_out, evaluated[q])
                    used_out += 1
            for q in range(n_open):
                if without[q]:
                    out = _append(out, used_out, evaluated[q])
                    used_out += 1
                    plain[c] += 1
            spent[c] = used
        else:
            spent[c] = cheapest_within(heap_cost, size, limit, scratch, chosen)
            for i in range(size):
                if chosen[i]:
                    for ch in range(4):
                        far[c, ch] += heap_middle[i, ch]
                else:
                    out = _append(out, used_out, heap_node[i])
                    used_out += 1
            for q in range(n_open):
                out = _append(out, used_out, opened[q])
                used_out += 1
        count[c] = used_out - start[c]
    return start, count, out[:used_out].copy(), plain, spent, far


numba_config.CACHE_DIR = _PREVIOUS_FOLDER  # every kernel above holds its cache's path already


def warm() -> None:
    """Compile (or load from numba's cache) every kernel once, on tiny inputs."""
    lights = np.zeros((1, bk.LIGHT_COLUMNS))
    lights[0, LIGHT_CONSTANT] = 1.0
    codes = morton_codes(lights[:, :3])
    children, first, _ = build_topology(codes)
    order = np.zeros(1, np.int64)
    nodes = refit(lights, children, first, order)
    one = np.zeros(1, np.int64)
    for finest in (False, True):
        walk(nodes, children, order, lights, np.zeros((1, bk.BOX_COLUMNS)), one, one, np.ones(1, np.int64), one,
             np.ones(1), np.ones(1), 0.0, 0.5, 16.0, 0.0, finest, finest)
