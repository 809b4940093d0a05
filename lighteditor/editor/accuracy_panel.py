"""The Accuracy window: the current view against the float64 reference, and the latest bench chart.

The GPU half of a measurement runs on the UI thread (GL lives there); the numpy reference runs in the
editor's background worker (lighteditor.util.background: plain data in, latest wins, a failure is the
measurement's error and the status bar's), so the editor keeps answering while it computes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np
from imgui_bundle import imgui

from lighteditor.editor.panel import LOWER_SIDE_SPACE, Panel
from lighteditor.editor.state import EditorState
from lighteditor.gpu.renderer import Renderer
from lighteditor.maths.accuracy import Accuracy, compare
from lighteditor.maths.reference import render_reference
from lighteditor.scene.light_table import as_lit
from lighteditor.scene.model import Scene
from lighteditor.util.background import Latest

MEASURE_WIDTH = 320  # the reference is numpy: a reduced size keeps it to a second or two
BENCH_CHART = Path("bench-results") / "speed_vs_accuracy.png"


@dataclass
class Measurement:
    label: str
    size: tuple[int, int]
    view: tuple  # what was measured (see view_key): a later edit makes the result stale
    result: Accuracy | None = None
    error: str | None = None


def view_key(state: EditorState) -> tuple:
    """Everything a measurement depends on: the scene's revision, the view, the time, method and solo."""
    return (state.revision, state.view_camera, state.time, state.options, state.solo)


def against_reference(scene: Scene, size: tuple[int, int], image: np.ndarray, linear: np.ndarray,
                      time: float) -> Accuracy:
    """The worker's job, on plain data: the view's 8-bit and linear pictures against the float64 reference."""
    reference, mask = render_reference(scene, size, time)
    return compare(image, reference, mask, linear)


class AccuracyPanel(Panel):
    title = "Accuracy"
    dock_space = LOWER_SIDE_SPACE

    def __init__(self, aspect: Callable[[], float] = lambda: 16 / 9) -> None:
        self.aspect = aspect  # the viewport's width / height: the measurement renders the same view
        self.ctx: moderngl.Context | None = None
        self.renderer: Renderer | None = None
        self.measurement: Measurement | None = None
        self._worker: Latest[Accuracy] = Latest("accuracy")
        self._chart: moderngl.Texture | None = None
        self._chart_mtime: int | None = None
        self.chart_path = BENCH_CHART
        self.shown_text = ""
        self.result_rect = (0.0, 0.0)

    def start(self, ctx: moderngl.Context, renderer: Renderer) -> None:
        self.ctx = ctx
        self.renderer = renderer

    @property
    def busy(self) -> bool:
        return self._worker.busy

    def measure(self, state: EditorState, aspect: float) -> None:
        """Render the view on the GPU now; compare it with the reference in the background."""
        assert self.ctx is not None and self.renderer is not None
        size = (MEASURE_WIDTH, max(1, round(MEASURE_WIDTH / max(aspect, 1e-3))))
        scene = as_lit(state.view_scene(), state.solo)  # the lights the viewport draws (a soloed one only)
        measurement = Measurement(state.options.label(), size, view_key(state))
        try:
            image = self.renderer.render(scene, size, state.time, state.options)
            linear = self.renderer.render(scene, size, state.time, state.options, linear=True)
        except Exception as error:  # a method that cannot draw this scene says why
            measurement.error = str(error)
            self.measurement = measurement
            return
        finally:
            self.ctx.screen.use()
        self.measurement = measurement
        self._worker.submit(against_reference, scene, measurement.size, image, linear, state.time)

    def _take(self) -> None:
        """The worker's result (or failure) into the measurement it was made for: the newest."""
        result = self._worker.poll()
        m = self.measurement
        if m is None:
            return
        if result is not None:
            m.result = result
        elif m.result is None and m.error is None and not self._worker.busy and self._worker.error:
            m.error = self._worker.error

    def wait(self) -> None:
        self._worker.join()
        self._take()

    def draw(self, state: EditorState) -> None:
        if self.ctx is None:
            return
        self._take()
        imgui.begin_disabled(self.busy)
        if imgui.button("Measure error"):
            self.measure(state, self.aspect())
        imgui.end_disabled()
        imgui.set_item_tooltip(f"Render this view at {MEASURE_WIDTH} px wide and compare it with the float64 "
                               "reference (ground pixels, 2 px from the edges)")
        self._draw_result(state)
        imgui.separator_text("Latest bench (lighteditor bench)")
        self._draw_chart()

    def stale(self, state: EditorState) -> bool:
        """The scene, view, time or method changed since the last measurement."""
        return self.measurement is not None and self.measurement.view != view_key(state)

    def result_text(self) -> str:
        m = self.measurement
        if m is None:
            return "not measured yet"
        if m.error:
            return m.error
        if m.result is None:
            return f"measuring {m.label} at {m.size[0]}x{m.size[1]}..."
        r = m.result
        return (f"{m.label} at {m.size[0]}x{m.size[1]}: worst {r.max_steps} steps, RMSE {r.rmse_steps:.3f}, "
                f"{100 * r.within_one_step:.2f}% within 1 step, {r.non_finite} non-finite ({r.pixels} px)")

    def _draw_result(self, state: EditorState) -> None:
        m = self.measurement
        right_edge = imgui.get_cursor_screen_pos().x + imgui.get_content_region_avail().x
        imgui.push_text_wrap_pos(0.0)  # wrap at the window's edge: the whole result stays readable
        self.shown_text = self.result_text()
        if m is None:
            imgui.text_disabled(self.shown_text)
        elif self.stale(state) and m.result is not None:
            self.shown_text = f"Stale (the view changed since; measure again): {self.shown_text}"
            imgui.text_disabled(self.shown_text)
        elif m.error:
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.4, 1.0), self.shown_text)
        else:
            imgui.text(self.shown_text)
        imgui.pop_text_wrap_pos()
        self.result_rect = (imgui.get_item_rect_max().x, right_edge)  # for tests: drawn inside the window

    def _draw_chart(self) -> None:
        try:
            mtime = self.chart_path.stat().st_mtime_ns
        except OSError:
            imgui.push_text_wrap_pos(0.0)
            imgui.text_disabled(f"no chart yet: run 'lighteditor bench' to make {self.chart_path}")
            imgui.pop_text_wrap_pos()
            return
        if mtime != self._chart_mtime:
            self._load_chart(mtime)
        if self._chart is None:
            return
        width = imgui.get_content_region_avail().x
        w, h = self._chart.size
        imgui.image(imgui.ImTextureRef(self._chart.glo), (width, width * h / w))

    def _load_chart(self, mtime: int) -> None:
        from PIL import Image

        self._chart_mtime = mtime
        try:
            with Image.open(self.chart_path) as image:
                pixels = np.asarray(image.convert("RGBA"))
        except OSError:
            return
        self.release()
        assert self.ctx is not None
        self._chart = self.ctx.texture((pixels.shape[1], pixels.shape[0]), 4, pixels.tobytes())

    def release(self) -> None:
        if self._chart is not None:
            self._chart.release()
            self._chart = None
