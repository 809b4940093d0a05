"""Helpers of the web page's tests: export a scene, open it, read its canvas back."""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

from lighteditor.bench.browser import Page
from lighteditor.interop.html_export import html_page
from lighteditor.scene.model import Scene

READY = "window.lighteditorPage && lighteditorPage.ready"


def open_scene(page: Page, scene: Scene, folder: Path, fragment: str = "", name: str = "page.html",
               file_name: str = "preset.json") -> str:
    """Export `scene` to folder/name, load it with `fragment` and wait for its first frame; the page's URL."""
    path = folder / name
    path.write_text(html_page(scene, file_name=file_name), encoding="utf-8")
    url = path.resolve().as_uri() + fragment
    page.goto(url, READY)
    return url


def canvas_pixels(page: Page) -> np.ndarray:
    """The canvas drawn now and read back: H x W x 3 uint8, top row first (as Renderer.render gives)."""
    size = page.evaluate("[document.getElementById('view').width, document.getElementById('view').height]")
    raw = base64.b64decode(page.evaluate("lighteditorPage.pixels()"))
    return np.frombuffer(raw, np.uint8).reshape(size[1], size[0], 4)[::-1, :, :3].copy()
