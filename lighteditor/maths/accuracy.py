"""Measuring a rendering against the float64 reference (numpy only, shared by tests and the bench)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lighteditor.maths.reference import to_8bit


def interior(mask: np.ndarray, margin: int = 2) -> np.ndarray:
    """The mask shrunk by `margin` pixels: where rasterisation of the ground's edges cannot differ."""
    inside = mask.copy()
    for _ in range(margin):
        shrunk = inside.copy()
        shrunk[1:, :] &= inside[:-1, :]
        shrunk[:-1, :] &= inside[1:, :]
        shrunk[:, 1:] &= inside[:, :-1]
        shrunk[:, :-1] &= inside[:, 1:]
        shrunk[[0, -1], :] = False
        shrunk[:, [0, -1]] = False
        inside = shrunk
    return inside


@dataclass(frozen=True, slots=True)
class Accuracy:
    pixels: int  # compared pixels
    max_steps: int  # worst |difference| of any channel, in 8-bit steps
    within_one_step: float  # fraction of pixels whose every channel is within 1 step
    rmse_steps: float  # root mean square difference of the 8-bit values, in steps
    non_finite: int  # pixels of the float result that are NaN or infinite (anywhere in the image)


def compare(image_8bit: np.ndarray, reference_linear: np.ndarray, mask: np.ndarray,
            image_linear: np.ndarray | None = None, margin: int = 2) -> Accuracy:
    """Compare an 8-bit render with the reference over the mask's interior."""
    inside = interior(mask, margin)
    diff = np.abs(image_8bit.astype(np.int32) - to_8bit(reference_linear).astype(np.int32))[inside]
    worst = diff.max(axis=1) if diff.size else np.zeros(0, dtype=np.int32)
    non_finite = 0 if image_linear is None else int((~np.isfinite(image_linear)).any(axis=-1).sum())
    return Accuracy(
        pixels=int(inside.sum()),
        max_steps=int(worst.max()) if worst.size else 0,
        within_one_step=float((worst <= 1).mean()) if worst.size else 1.0,
        rmse_steps=float(np.sqrt(np.mean(diff.astype(np.float64) ** 2))) if diff.size else 0.0,
        non_finite=non_finite,
    )
