"""`lighteditor bench --web`: the exported web page's frame time in headless Chromium against forward's, and
the page's size per shipped preset; `--screenshot` also keeps a picture of the page as the browser shows it.

Both sides are timed in one run, frame by frame, each frame waited for: the page's draw followed by a one-pixel
readPixels (which waits for SwiftShader, Chromium's software WebGL2), forward's draw followed by ctx.finish() on
Mesa's llvmpipe. The browser's frame includes its GPU process round trip; neither includes presenting.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from lighteditor.bench.browser import Browser, Page
from lighteditor.bench.timing import time_frames
from lighteditor.gpu.context import renderer_name
from lighteditor.gpu.headless import headless
from lighteditor.gpu.options import RenderOptions
from lighteditor.interop.html_export import html_page
from lighteditor.scene.generate import light_field
from lighteditor.scene.light_table import LightTable
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir

SIZE = (1280, 720)
TIME = 2.0
READY = "window.lighteditorPage && lighteditorPage.ready"


def bench_scenes() -> list[tuple[str, Scene]]:
    return [("tutorial20", load_preset(presets_dir() / "tutorial20.json")),
            ("grid64", load_preset(presets_dir() / "grid64.json")),
            ("256-light field", light_field(256, seed=0))]


def shipped_presets() -> list[Path]:
    return sorted(p for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json"))


def open_page(page: Page, scene: Scene, folder: Path, fragment: str) -> None:
    path = folder / "page.html"
    path.write_text(html_page(scene), encoding="utf-8")
    page.goto(path.resolve().as_uri() + fragment, READY)
    error = page.evaluate("lighteditorPage.error")
    if error:
        raise RuntimeError(f"the page failed: {error}")


BUDGET_MS = 8000.0  # per scene and side: software GL takes seconds a frame for hundreds of lights at 1280x720


def repetitions(one_ms: float, frames: int) -> int:
    """As many of `frames` as fit the budget after one frame took `one_ms`, at least 3 (a median of 3)."""
    return max(3, min(frames, int(BUDGET_MS / max(one_ms, 1e-3))))


def page_frame_ms(page: Page, frames: int) -> tuple[float, int]:
    """(median ms, frames timed): the first frame (it compiles) is not counted."""
    one = page.evaluate("lighteditorPage.frameTimes(1)", timeout=600)[0]  # compiles too: an upper bound
    count = repetitions(one, frames)
    return statistics.median(page.evaluate(f"lighteditorPage.frameTimes({count})", timeout=600)), count


def forward_frame_ms(scene: Scene, frames: int) -> tuple[float, int, str]:
    with headless() as renderer:
        target = renderer.offscreen_target(SIZE, linear=False)
        lights = LightTable.from_scene(scene)
        options = RenderOptions.of("forward")

        def draw() -> None:
            renderer.draw(scene, target, TIME, options, lights)

        one = time_frames(draw, renderer.ctx.finish, warmup=1, repetitions=1).median_ms
        count = repetitions(one, frames)
        timing = time_frames(draw, renderer.ctx.finish, warmup=0, repetitions=count)
        return timing.median_ms, count, renderer_name(renderer.ctx)


def screenshot(out: Path, preset: Path | None = None) -> None:
    """The page of the torches preset at t = 2 in a 1100 x 600 window, as the browser draws it (panel included)."""
    scene = load_preset(preset or presets_dir() / "torches.json")
    with tempfile.TemporaryDirectory() as folder, Browser() as browser:
        page = browser.page(1100, 600)
        open_page(page, scene, Path(folder), "#t=2&size=800x500&paused")
        out.write_bytes(page.screenshot())


def run_web_bench(frames: int = 10, screenshot_to: Path | None = None, smoke: bool = False) -> int:
    """Prints the two tables; `smoke` (the tests'): tutorial20 only."""
    rows = []
    with tempfile.TemporaryDirectory() as folder, Browser() as browser:
        page = browser.page(SIZE[0] + 400, SIZE[1] + 200)
        webgl = None
        for name, scene in bench_scenes()[: 1 if smoke else None]:
            open_page(page, scene, Path(folder), f"#t={TIME:g}&size={SIZE[0]}x{SIZE[1]}&paused")
            webgl = webgl or page.evaluate("(() => { const gl = document.createElement('canvas').getContext("
                                           "'webgl2'); const d = gl.getExtension('WEBGL_debug_renderer_info');"
                                           " return d ? gl.getParameter(d.UNMASKED_RENDERER_WEBGL) : '?'; })()")
            web, web_frames = page_frame_ms(page, frames)
            desktop, desktop_frames, gl_name = forward_frame_ms(scene, frames)
            rows.append(f"| {name} | {len(scene.point_lights)} | {web:.1f} ({web_frames}) | {desktop:.1f} "
                        f"({desktop_frames}) | {web / desktop:.1f}x |")
    print(f"web page against forward at {SIZE[0]}x{SIZE[1]}, t = {TIME:g}: median ms a frame, each waited for "
          f"(frames timed)\npage: headless Chromium, {webgl}\nforward: {gl_name}\n")
    print("| scene | lights | page ms | forward ms | page / forward |\n|---|---:|---:|---:|---:|")
    print("\n".join(rows))
    print("\n| preset | page bytes |\n|---|---:|")
    for path in shipped_presets():
        print(f"| {path.stem} | {len(html_page(load_preset(path)).encode('utf-8')):,} |")
    if screenshot_to is not None:
        screenshot(screenshot_to)
        print(f"\nthe page's screenshot: {screenshot_to}")
    return 0
