"""`lighteditor edit`: open the editor, or say there is no display and render headlessly instead."""

from __future__ import annotations

import os
import sys
from pathlib import Path

FALLBACK_OUTPUT = Path("out")


def has_display() -> bool:
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def launch(preset: Path, screenshot: Path | None, frames: int) -> int:
    if not has_display() and screenshot is not None:
        print("lighteditor: edit --screenshot saves the editor's window and needs a display: try xvfb-run -a",
              file=sys.stderr)
        return 1
    if not has_display():
        return render_instead(preset, "no display (DISPLAY is not set)")
    from lighteditor.editor.app import WindowUnavailableError, run_editor

    try:
        return run_editor(preset, screenshot=screenshot, frames=frames)
    except WindowUnavailableError as error:
        return render_instead(preset, f"cannot open a window on DISPLAY={os.environ.get('DISPLAY', '')} ({error})")


def render_instead(preset: Path, reason: str) -> int:
    from lighteditor.gpu.headless import headless
    from lighteditor.scene.presets import load_preset
    from lighteditor.util.images import write_png

    scene = load_preset(preset)
    FALLBACK_OUTPUT.mkdir(exist_ok=True)
    out = FALLBACK_OUTPUT / f"{preset.stem}.png"
    print(f"lighteditor: {reason}, so the editor cannot open; rendering {preset} headlessly to {out} instead",
          file=sys.stderr)
    with headless() as renderer:
        pixels = renderer.render(scene, (1920, 1200))
    write_png(out, pixels)
    print(out)
    return 0
