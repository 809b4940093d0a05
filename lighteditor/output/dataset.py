"""`lighteditor generate`: a folder of random, valid presets, reproducible by their seed (no GL)."""

from __future__ import annotations

from pathlib import Path

from lighteditor.scene.generate import dataset_scene
from lighteditor.scene.presets import save_preset


def write_dataset(folder: Path, count: int, seed: int, max_lights: int = 8) -> list[Path]:
    """scene_0000.json ... in `folder` (made if missing), each saved atomically; returns the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    digits = max(4, len(str(count - 1)))
    paths = []
    for index in range(count):
        path = folder / f"scene_{index:0{digits}d}.json"
        save_preset(dataset_scene(seed, index, max_lights), path)
        paths.append(path)
    return paths


def other_scenes(folder: Path, written: list[Path]) -> list[Path]:
    """scene_*.json in `folder` that this run did not write: an earlier, larger (or other-seeded) data set's,
    which a reader of the folder would take as this one's."""
    mine = {path.name for path in written}
    return sorted(path for path in folder.glob("scene_*.json") if path.name not in mine)
