"""Ground texture images as numpy arrays (no GL): the built-in checker, PNG files, plain white."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lighteditor.scene.model import CHECKER, Ground
from lighteditor.util.images import ImageError, read_png

BROWN = (153, 102, 51)
CREAM = (255, 255, 204)
CHECKER_CELLS = 12
CHECKER_TEXELS_PER_CELL = 16


class TextureError(ImageError):
    """The ground's PNG cannot be used (missing, not a PNG, damaged, larger than images.MAX_SIDE)."""


def checker_image(cells: int = CHECKER_CELLS, texels_per_cell: int = CHECKER_TEXELS_PER_CELL) -> np.ndarray:
    """The tutorial's brown and cream checkerboard, `cells` x `cells`, as uint8 H x W x 3."""
    cell = np.arange(cells * texels_per_cell) // texels_per_cell
    odd = (cell[:, None] + cell[None, :]) % 2 == 1
    return np.where(odd[..., None], np.array(CREAM, np.uint8), np.array(BROWN, np.uint8))


def load_png(path: str | Path) -> np.ndarray:
    """A ground texture file as uint8 H x W x 3 (row 0 is the file's top row, sampled at v = 0)."""
    try:
        return read_png(path)
    except ImageError as error:
        raise TextureError(str(error)) from None


def ground_image(ground: Ground) -> np.ndarray:
    """The texels the ground is drawn with: uint8 H x W x 3."""
    if ground.texture is None:
        return np.full((1, 1, 3), 255, dtype=np.uint8)
    if ground.texture == CHECKER:
        return checker_image()
    return load_png(ground.texture)
