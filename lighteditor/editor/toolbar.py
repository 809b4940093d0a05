"""The viewport's toolbar: play and time, the rendering method, the camera buttons, overlay switches."""

from __future__ import annotations

from imgui_bundle import imgui

from lighteditor.editor.state import EditorState, Notice
from lighteditor.editor.widgets import plain_slider, text_input
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.registry import menu_entries

METHOD_CHOICES = menu_entries()  # every registered method's menu entries


class ViewportToolbar:
    def __init__(self) -> None:
        self.method_text = "culled:eps=0.001"  # the custom method field, until Enter applies it

    def draw(self, state: EditorState) -> None:
        if imgui.button("Pause" if state.playing else "Play"):
            state.playing = not state.playing
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_font_size() * 8)
        _, state.time = plain_slider("Time", state.time, 0.0, state.period, "%.2f s")
        imgui.same_line()
        self._method_menu(state)
        imgui.same_line()
        if imgui.button("Reset camera"):
            state.reset_camera()
        imgui.set_item_tooltip("Back to the preset's camera")
        imgui.same_line()
        if imgui.button("Save camera"):
            state.save_camera()
        imgui.set_item_tooltip("Store this view as the preset's camera")
        imgui.same_line()
        _, state.show_radius = imgui.checkbox("Radius", state.show_radius)
        imgui.set_item_tooltip("Draw the selected light's reach (1/255) on the ground")
        imgui.same_line()
        _, state.show_markers = imgui.checkbox("Markers", state.show_markers)
        imgui.set_item_tooltip("Draw a dot in its colour at every light (the selected one is always marked)")

    def _method_menu(self, state: EditorState) -> None:
        imgui.set_next_item_width(imgui.get_font_size() * 11)
        if not imgui.begin_combo("Method", state.options.label()):
            return
        for choice in METHOD_CHOICES:
            if imgui.selectable(choice, choice == state.options.label())[0]:
                state.options = RenderOptions.parse(choice)
        imgui.separator()
        imgui.set_next_item_width(imgui.get_font_size() * 14)
        entered, self.method_text = text_input("##custom", self.method_text, imgui.InputTextFlags_.enter_returns_true)
        imgui.set_item_tooltip("Any method and settings, e.g. culled:eps=0.001,tile=32 (Enter applies)")
        if entered:
            try:
                state.options = RenderOptions.parse(self.method_text)
                imgui.close_current_popup()
            except ValueError as error:
                state.notice = Notice(f"Method {self.method_text!r}: {error}")
        imgui.end_combo()
