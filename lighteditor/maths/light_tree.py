"""A binary tree of light clusters for the error budget (culled:tree=true; lighteditor.maths.budget walks it).

Built in O(n log n): the lights sorted by the Morton code of their position, each range of the order split
where its codes first differ (a linear BVH), 2n - 1 nodes. Each node holds what the bounds of its lights need
(budget_kernel.NODE_*): their position box, per channel the sums of colour, colour x ambient and colour x
diffuse intensity, and the smallest and largest attenuation coefficients. When lights move and nothing else of
them changes, the tree is refitted (the same topology, the bounds recomputed children first: O(n)); any other
change rebuilds it. A refitted node's box may be larger than a rebuilt one's (its lights drifted apart), which
loosens its bounds but never breaks them; past REBUILD_GROWTH the tree is rebuilt.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, slots=True)
class LightTree:
    """nodes: N x budget_kernel.NODE_COLUMNS; children: N x 2 (-1 at leaves); node k holds the lights
    order[first[k]:first[k] + count[k]]; node 0 is the root."""

    nodes: np.ndarray
    children: np.ndarray
    first: np.ndarray
    count: np.ndarray
    order: np.ndarray
    leaf_light: np.ndarray  # per node: its light where it is a leaf, else -1

    @classmethod
    def build(cls, lights: np.ndarray) -> LightTree:
        """The tree over lights packed as budget_kernel reads them (budget.BoundInputs.packed)."""
        from lighteditor.maths import tree_kernel  # numba: imported on first use, as budget's kernels are

        codes = tree_kernel.morton_codes(np.ascontiguousarray(lights[:, :3]))
        order = np.argsort(codes, kind="stable").astype(np.int64)
        children, first, count = tree_kernel.build_topology(codes[order])
        return cls._with(lights, children, first, count, order)

    def refit(self, lights: np.ndarray) -> LightTree:
        """The same clusters over the lights' new values (same count, same order): their bounds recomputed."""
        if len(lights) != len(self.order):
            raise ValueError(f"a tree of {len(self.order)} lights cannot be refitted to {len(lights)}")
        return self._with(lights, self.children, self.first, self.count, self.order)

    @classmethod
    def _with(cls, lights: np.ndarray, children: np.ndarray, first: np.ndarray, count: np.ndarray,
              order: np.ndarray) -> LightTree:
        from lighteditor.maths import tree_kernel

        nodes = tree_kernel.refit(np.ascontiguousarray(lights, dtype=np.float64), children, first, order)
        leaf_light = np.where(children[:, 0] < 0, order[first], -1) if len(order) else np.zeros(0, np.int64)
        return cls(nodes, children, first, count, order, leaf_light)

    def extent(self) -> float:
        """The sum over nodes of their boxes' edges (x + y + z): how loose a refit has made the tree, against
        the same sum when it was built (TreeCache rebuilds past REBUILD_GROWTH)."""
        from lighteditor.maths.budget_kernel import NODE_X0, NODE_X1, NODE_Z0, NODE_Z1

        return float((self.nodes[:, NODE_X1:NODE_Z1 + 1] - self.nodes[:, NODE_X0:NODE_Z0 + 1]).sum())

    def lights_of(self, k: int) -> np.ndarray:
        return self.order[self.first[k]:self.first[k] + self.count[k]]

    def depth(self) -> int:
        """The longest path from the root to a leaf, in nodes."""
        depth = np.zeros(len(self.children), dtype=np.int64)
        if not len(depth):
            return 0
        depth[0] = 1
        for k in range(len(self.children)):  # parents come before their children
            for child in self.children[k]:
                if child >= 0:
                    depth[child] = depth[k] + 1
        return int(depth.max())


# Columns of a packed light row other than its position: what a refit keeps and a rebuild is for.
_POSITION = slice(0, 3)
# A refitted tree whose nodes' boxes add up to more than this many times its build's is rebuilt: its clusters no
# longer group near lights (a light dragged across the field widens every ancestor). At 100,000 lights a build
# costs 1.4 to 2.4 refits (67 against 47 ms on this machine loaded, 28 against 12 less so), so a loosened tree
# is not kept far past the point where rebuilding pays.
REBUILD_GROWTH = 1.5


@dataclass
class TreeCache:
    """One renderer's tree, kept from frame to frame: reused while its lights are unchanged, refitted where
    only their positions changed (moving lights, or a camera-relative frame whose eye moved) unless the refit
    loosened it past REBUILD_GROWTH, else rebuilt.
    last_action and last_seconds say what the last frame did, and how long it took (auto's preparation cost)."""

    tree: LightTree | None = None
    lights: np.ndarray | None = None
    built_extent: float = 0.0  # the tree's extent() when it was built
    last_action: str = ""
    last_seconds: float = 0.0
    builds: int = field(default=0)

    def tree_for(self, lights: np.ndarray) -> LightTree:
        began = time.perf_counter()
        previous, tree = self.lights, None
        if self.tree is not None and previous is not None and previous.shape == lights.shape \
                and np.array_equal(np.delete(previous, _POSITION, axis=1), np.delete(lights, _POSITION, axis=1)):
            if np.array_equal(previous[:, _POSITION], lights[:, _POSITION]):
                tree, self.last_action = self.tree, "reused"
            else:
                refitted = self.tree.refit(lights)
                if refitted.extent() <= REBUILD_GROWTH * self.built_extent:
                    tree, self.last_action = refitted, "refitted"
        if tree is None:
            tree, self.last_action = LightTree.build(lights), "built"
            self.built_extent = tree.extent()
            self.builds += 1
        self.tree, self.lights = tree, lights.copy()
        self.last_seconds = time.perf_counter() - began
        return tree
