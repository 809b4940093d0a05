"""`culled`: per-pixel like forward, but each pixel evaluates only the lights that can reach its screen tile.

The binning is lighteditor.maths.budget (compiled loops, every frame; lighteditor.maths.culling at eps); the tile ranges
and the index list reach the shader as integer textures, the lights as the uniform block (the texture beyond
its size), and lighting.fs's TILED_LIGHTS branch loops over them. Under a budget (the default) what a pixel
leaves out is off by at most `budget` steps together (lighteditor.maths.budget); with eps set, each skipped light is
beyond its effective radius at eps there, so it would have added less than eps to each channel (but any number
of them may be skipped).
"""

from __future__ import annotations

import moderngl
import numpy as np

from lighteditor.gpu.forward import draw_ground
from lighteditor.gpu.frame import FrameInputs
from lighteditor.gpu.light_storage import LightStorage, LightTexture, UniformBlock, block_holds
from lighteditor.gpu.method import Method, MethodLookup
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.resources import GpuResources
from lighteditor.gpu.uniforms import COMMON_DEFINES, set_value
from lighteditor.maths import culling
from lighteditor.maths.budget import BoundInputs, BudgetBins, budget_bins
from lighteditor.maths.culling import TileBins, bin_lights, screen_bounds
from lighteditor.maths.light_tree import LightTree, TreeCache
from lighteditor.scene.light_table import digest
from lighteditor.scene.model import Scene

INDEX_ROW = 4096  # light indices per row of the index texture
RANGES_UNIT = 2
INDICES_UNIT = 3
FAR_LIGHTS_UNIT = 4
# From this many lights a list part on average (mean_list), lighting.fs reads them four a fetch (TILE_LISTS_BY_FOUR):
# on llvmpipe about as fast as one a fetch on field-1024 (33 a list, a few percent either way), and far slower on
# short lists: 57 against 99 ms on field-128 (2 a list), 79 against 94 on random-0 (23).
BY_FOUR_FROM = 32.0


def frame_bins(scene: Scene, frame: FrameInputs, options: RenderOptions,
               trees: TreeCache | None = None) -> tuple[TileBins, np.ndarray | None]:
    """The frame's lights binned into tiles of options.tile pixels, and the far light per tile (None at eps):
    within options.budget, or at eps if set. With options.tree, through a light tree kept in `trees` (a new
    one each call without it). With options.bilinear the far light is BudgetBins.far_bilinear (rows x columns x
    5 x 4: each tile's box and its corners) instead of one value per tile (rows x columns x 4)."""
    if options.eps > 0.0:
        return eps_bins(scene, frame, options.eps, options.tile), None
    tree = None
    if options.tree:
        tree = (trees or TreeCache()).tree_for(bound_inputs(scene, frame).packed())
    bilinear = bool(options.bilinear)
    # split is a refinement of bilinear's binning: nothing without it, nor unless a power of two dividing the tile
    split = options.split
    split = split if bilinear and options.tile % split == 0 and not split & (split - 1) else 1
    budget = frame_budget(scene, frame, options.budget, options.tile, approximate=True, tree=tree, bilinear=bilinear,
                          split=split)
    return budget.bins, budget.far_bilinear if bilinear else budget.far_light


def bins_key(scene: Scene, frame: FrameInputs, options: RenderOptions) -> str:
    """What a frame's binning depends on: the lights where they are, the view, the size, the material (highlights)
    and the ground, and the budget or eps and tile."""
    return digest((frame.light_positions + frame.origin, frame.view_projection, frame.eye + frame.origin,
                   *frame.lights.shading()),
                  (frame.size, scene.material, scene.ground.origin, scene.ground.size, options.budget, options.eps,
                   options.tile, options.tree, options.bilinear, options.split, culling.CENTRE_MARGIN))


def eps_bins(scene: Scene, frame: FrameInputs, eps: float, tile: int) -> TileBins:
    """The frame's lights binned into tiles of `tile` pixels at threshold eps (each skipped light < eps)."""
    radii = frame.lights.radii(scene.material.specular_intensity, eps)
    bounds = screen_bounds(frame.view_projection, frame.ground_world[:3, 3], scene.ground.size,
                           frame.light_positions, radii, frame.size)
    return bin_lights(bounds, frame.size, tile, frame.view_projection, float(frame.ground_world[1, 3]))


def bound_inputs(scene: Scene, frame: FrameInputs) -> BoundInputs:
    return BoundInputs(frame.lights, frame.light_positions, scene.material.specular_intensity,
                       scene.material.specular_power, frame.eye, float(frame.ground_world[1, 3]))


def frame_budget(scene: Scene, frame: FrameInputs, budget: float, tile: int, with_reach: bool = False,
                 approximate: bool = False, tree: LightTree | None = None, bilinear: bool = False,
                 split: int = 1) -> BudgetBins:
    """The frame's lights per tile so that what a pixel leaves out is off by at most `budget` steps: skipped,
    or with approximate, added at the middle of its range over the tile (lighteditor.maths.budget; with a light tree
    over bound_inputs(scene, frame).packed(), whole clusters at once)."""
    return budget_bins(bound_inputs(scene, frame), frame.view_projection, frame.ground_world[:3, 3],
                       scene.ground.size, frame.size, tile, budget, with_reach, approximate, tree, bilinear, split)


class DataTexture:
    """A 32-bit integer or float texture read with texelFetch, rewritten every frame, remade when its size changes."""

    def __init__(self, ctx: moderngl.Context, components: int, dtype: str = "i4") -> None:
        self.ctx = ctx
        self.components = components
        self.dtype = dtype
        self.texture: moderngl.Texture | None = None

    def write(self, data: np.ndarray, unit: int) -> None:
        """data: rows x columns x components (or rows x columns), of this texture's type."""
        rows, columns = data.shape[:2]
        if self.texture is None or self.texture.size != (columns, rows):
            self.release()
            self.texture = self.ctx.texture((columns, rows), self.components, dtype=self.dtype)
            self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)  # integer textures cannot filter
        kind = np.int32 if self.dtype == "i4" else np.float32
        self.texture.write(np.ascontiguousarray(data, dtype=kind).tobytes())
        self.texture.use(unit)

    def use(self, unit: int) -> None:
        """Bind what was last written (nothing where nothing was)."""
        if self.texture is not None:
            self.texture.use(unit)

    def release(self) -> None:
        if self.texture is not None:
            self.texture.release()
            self.texture = None


class CulledMethod(Method):
    vertex_shader = "lighting.vs"
    fragment_shader = "lighting.fs"

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        super().__init__(gpu, methods)
        self.texture_lights = LightTexture(gpu.ctx)
        self.block_lights = UniformBlock(gpu.ctx)
        self.ranges = DataTexture(gpu.ctx, 4)  # (first, count) with highlights, (first, count) without
        self.indices = DataTexture(gpu.ctx, 4)  # four indices a texel: lighting.fs can fetch them four at once
        self.far_lights = DataTexture(gpu.ctx, 4, "f4")
        self.last_bins: TileBins | None = None  # what the last frame evaluated, for tests and the editor
        self._binned: tuple[str, TileBins, np.ndarray | None] | None = None  # the last frame's bins, by bins_key
        # the textures' lists: bins_key, the bins, kept lights, defines, mean list length; laid_out counts them
        self._laid_out: tuple[str, TileBins, np.ndarray, tuple, float] | None = None
        self.laid_out = 0
        self.binned = 0  # frames binned here (not kept, not adopted): tests count it
        self.trees = TreeCache()  # culled:tree=true's light tree, refitted as lights move

    def adopt(self, key: str, budget: BudgetBins) -> None:
        """Bins made elsewhere for the frame of bins_key `key` (auto's choice made them): drawn instead of binning
        that frame again."""
        self.keep_bins(key, budget.bins, budget.far_light if budget.far_bilinear is None else budget.far_bilinear)

    def keep_bins(self, key: str, bins: TileBins, far_lights: np.ndarray | None) -> None:
        """frame_bins' result for the frame of bins_key `key`, drawn instead of binning that frame again."""
        self._binned = (key, bins, far_lights)

    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        key = bins_key(scene, frame, options)
        if self._binned is not None and self._binned[0] == key:
            bins, far_lights = self._binned[1:]  # the same lights, view and size: the same bins
        else:
            bins, far_lights = frame_bins(scene, frame, options, self.trees)
            self.binned += 1
            self._binned = (key, bins, far_lights)
        self.last_bins = bins
        # by the bins themselves too: a tree's refit and rebuild give different valid bins for one key
        if self._laid_out is None or self._laid_out[0] != key or self._laid_out[1] is not bins:
            self._laid_out = (key, bins, *self._lay_out(bins, far_lights))  # and written to the textures
        else:  # the textures still hold this frame's lists: bound again, not rebuilt nor rewritten
            for texture, unit in ((self.indices, INDICES_UNIT), (self.ranges, RANGES_UNIT),
                                  (self.far_lights, FAR_LIGHTS_UNIT)):
                texture.use(unit)
        kept, defines, list_length = self._laid_out[2:]
        if list_length >= BY_FOUR_FROM:
            defines += (("TILE_LISTS_BY_FOUR", "1"),)
        lights = self.storage(len(kept))
        program = self.gpu.program(self.vertex_shader, self.fragment_shader, defines)
        lights.upload(program, frame.lights.subset(kept), frame.light_positions[kept])
        set_value(program, "gTileLightRanges", RANGES_UNIT)
        set_value(program, "gTileLightIndices", INDICES_UNIT)
        set_value(program, "gNumGlobalLights", bins.global_count)
        if far_lights is not None:
            set_value(program, "gTileFarLights", FAR_LIGHTS_UNIT)
        draw_ground(self.gpu, program, scene, frame, target)

    def _lay_out(self, bins: TileBins, far_lights: np.ndarray | None) -> tuple[np.ndarray, tuple, float]:
        """The GPU's lists of a frame's bins, written to the textures: the kept lights (the scene's order, only
        those that reach a tile), the program's defines and the lists' mean length. Kept with the bins: a frame
        drawn again with the same bins (a still view, the editor redrawing) lays nothing out again (at 10,000
        lights with split tiles, 46 ms of the 190 a frame took)."""
        kept = np.flatnonzero(bins.kept)
        renumber = np.zeros(len(bins.kept), dtype=np.int32)
        renumber[kept] = np.arange(len(kept), dtype=np.int32)
        ranges, indices = aligned_lists(bins.ranges, renumber[bins.indices], bins.global_count, bins.plain)
        self.indices.write(_rows(indices, INDEX_ROW * 4).reshape(-1, INDEX_ROW, 4), INDICES_UNIT)
        self.ranges.write(ranges, RANGES_UNIT)
        defines = (COMMON_DEFINES + self.storage(len(kept)).defines(len(kept))
                   + (("TILED_LIGHTS", "1"), ("TILE_SIZE", str(bins.tile)), ("INDEX_ROW", str(INDEX_ROW))))
        if far_lights is not None and far_lights.ndim == 4:  # bilinear: a tile's box and corners, five texels
            defines += (("TILE_FAR_BILINEAR", "1"),)
            self.far_lights.write(far_lights.reshape(far_lights.shape[0], -1, 4), FAR_LIGHTS_UNIT)
        elif far_lights is not None:
            defines += (("TILE_FAR_LIGHTS", "1"),)
            self.far_lights.write(far_lights, FAR_LIGHTS_UNIT)
        self.laid_out += 1
        return kept, defines, mean_list(ranges)

    def storage(self, count: int) -> LightStorage:
        """As forward's upload=auto: the uniform block while the lights fit in it, else the texture."""
        return self.block_lights if block_holds(self.block_lights, count) else self.texture_lights

    def release(self) -> None:
        for texture in (self.texture_lights, self.block_lights, self.ranges, self.indices, self.far_lights):
            texture.release()
        self._laid_out = None  # its textures are gone


def mean_list(ranges: np.ndarray) -> float:
    """The mean length of the list parts that are not empty (with highlights and without: each is a loop), of
    aligned_lists' ranges."""
    counts = ranges[..., 1::2].ravel()
    return float(counts[counts > 0].mean()) if (counts > 0).any() else 0.0


def aligned_lists(ranges: np.ndarray, indices: np.ndarray, global_count: int,
                  plain: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The tiles' (first, count) of the lights with their highlight and (first, count) of those without it (the
    last `plain` of each tile's list), and the index list laid out so that the global lights and both parts of
    every tile's list start at a multiple of four (lighting.fs may read four indices a fetch); the gaps are never
    read."""
    # Tiles may share a list (bilinear far lights' split tiles: every sub-tile of a tile not split): each distinct
    # list is laid out once.
    rows_of = np.stack([ranges[..., 0].ravel(), ranges[..., 1].ravel(),
                        np.zeros(ranges[..., 0].size, np.int32) if plain is None else plain.ravel()], axis=1)
    distinct, inverse = np.unique(rows_of, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    old_first, counts, without = (distinct[:, k].astype(np.int64) for k in range(3))
    full = counts - without
    padded_full = -(-full // 4) * 4
    padded = padded_full + -(-without // 4) * 4
    start = -(-global_count // 4) * 4
    first = start + np.cumsum(padded) - padded
    out = np.zeros(start + int(padded.sum()), dtype=np.int32)
    out[:global_count] = indices[:global_count]
    within = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    gap = np.where(within >= np.repeat(full, counts), np.repeat(padded_full - full, counts), 0)
    out[np.repeat(first, counts) + within + gap] = indices[np.repeat(old_first, counts) + within]
    parts = np.stack([first, full, first + padded_full, without], axis=1)[inverse]
    return parts.reshape(*ranges.shape[:-1], 4).astype(np.int32), out


def _rows(values: np.ndarray, width: int) -> np.ndarray:
    """A flat int32 list as rows of `width`, padded; the row count is a power of two to limit reallocation."""
    needed = max(1, -(-len(values) // width))
    rows = 1 << (needed - 1).bit_length()
    out = np.zeros(rows * width, dtype=np.int32)
    out[: len(values)] = values
    return out.reshape(rows, width)
