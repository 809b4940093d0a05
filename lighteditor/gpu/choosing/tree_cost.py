"""What auto needs to price issue 23's culled options, for lighteditor.gpu.choosing to wire as candidates (not wired
here: the choosing code was being reworked alongside). Nothing here is timed; the constants come from issue 23's
runs on this project's 2-core machine (docs/light-tree.md) and are to be replaced by calibrated ones.

* `culled:bilinear=true` (tile 16): bins like culled16 (the real binning gives its evaluations, as auto's culled
  candidates do now) and draws like it, plus the bilinear far light's five texel fetches a pixel. Its binning
  costs BILINEAR_BINNING times culled16's model at the same lights and size (1.0 to 1.5 measured).
* `culled:bilinear=true,split=4`: the same, its binning SPLIT_BINNING times culled16's where the view holds deep
  tiles (towards the horizon; about 7 measured), as bilinear where none splits. Worth it for still views only:
  a moving one pays the binning every frame.
* `culled:tree=true`: bins 1.7 to 3 times culled16 and evaluates 1.0 to 1.7 times as much: never cheaper on the
  fields measured, so auto should not offer it until the tree's walk is (docs/light-tree.md).

Wiring, in choosing.choice's terms: a family "culled16b" whose _culled preparation calls
frame_budget(..., approximate=True, bilinear=True), counts evaluations with culled_evaluations and adds
far_light_evaluations(pixels); its preparation is bilinear_binning_ms(binning16 model's ms, ...); its frame model
the culled16 constants (or its own, calibrated with the same features).
"""

from __future__ import annotations

BILINEAR_BINNING = 1.3  # culled:bilinear=true's binning against culled16's, same lights, size and budget
SPLIT_BINNING = 7.0  # culled:bilinear=true,split=4's where most tiles split (10,000 lights towards the horizon)
# The bilinear far light's five texel fetches and three mixes a pixel, in light evaluations (an evaluation is
# about three fetches and fifty operations; a guess until calibrated: it moves a frame by a percent or two).
FAR_FETCH_EVALUATIONS = 0.3


def far_light_evaluations(pixels: float) -> float:
    """The bilinear far light's per-pixel work a frame, in evaluations, to add to culled_evaluations'."""
    return pixels * FAR_FETCH_EVALUATIONS


def bilinear_binning_ms(culled16_binning_ms: float, split: int = 1, split_share: float = 1.0) -> float:
    """A frame's binning with bilinear far lights, from culled16's predicted binning at the same inputs; with
    split > 1, split_share is the share of the finest tiles expected to split (those whose parent keeps more
    than budget.SPLIT_FROM lights: after binning, the share of sub-tile lists among the tiles)."""
    if split <= 1:
        return culled16_binning_ms * BILINEAR_BINNING
    share = min(max(split_share, 0.0), 1.0)
    return culled16_binning_ms * (BILINEAR_BINNING + share * (SPLIT_BINNING - BILINEAR_BINNING))
