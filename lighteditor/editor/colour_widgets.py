"""Colour entry as lighting people speak it, beside a light's colour picker: kelvin, hex and intensity.

The preset keeps RGB only: the kelvin shown is the one last set here for that light (view state for this
session), since many colours have no temperature. The conversions are lighteditor.colour's.
"""

from __future__ import annotations

from imgui_bundle import imgui

from lighteditor.colour import KELVIN_MAX, KELVIN_MIN, intensity, kelvin_to_rgb, parse_hex, to_hex, with_intensity

Vec3 = tuple[float, float, float]
DEFAULT_KELVIN = 6504.0


class ColourEntry:
    """The kelvin last set per colour (keyed by the caller, e.g. 'sun' or a light's index)."""

    def __init__(self) -> None:
        self.kelvin: dict[str, float] = {}

    def draw(self, key: str, color: Vec3) -> tuple[bool, Vec3]:
        """Kelvin, hex and intensity widgets for `color`; (changed, new colour)."""
        changed = False
        imgui.push_id(f"colour entry {key}")
        width = imgui.calc_item_width()
        imgui.set_next_item_width(width * 0.34)
        kelvin = self.kelvin.get(key, DEFAULT_KELVIN)
        moved, kelvin = imgui.drag_float("##kelvin", kelvin, 20.0, KELVIN_MIN, KELVIN_MAX, "%.0f K",
                                         imgui.SliderFlags_.always_clamp | imgui.SliderFlags_.logarithmic)
        imgui.set_item_tooltip("Colour temperature: the colour C of a black body this hot (CIE 1931, sRGB "
                               "primaries), at the same intensity max(C). Ctrl+click to type.")
        if moved:
            self.kelvin[key] = kelvin
            color = with_intensity(kelvin_to_rgb(kelvin), max(intensity(color), 1e-6))
            changed = True
        imgui.same_line()
        imgui.set_next_item_width(width * 0.3)
        # While the field is being typed in, ImGui edits its own copy: what is passed is the colour now.
        entered, text = imgui.input_text("##hex", to_hex(color), imgui.InputTextFlags_.enter_returns_true)
        imgui.set_item_tooltip("#rrggbb: the colour C as bytes, C * 255 (no gamma: the tutorial writes its "
                               "result to an 8-bit target as it is). Enter applies.")
        if entered:
            try:
                color = parse_hex(text)
                changed = True
            except ValueError:
                pass  # not a colour: the field shows the colour again, which did not change
        imgui.same_line()
        imgui.set_next_item_width(width * 0.3)
        strength = intensity(color)
        scaled, strength = imgui.drag_float("Kelvin, hex, x", strength, 0.01, 0.0, 1000.0, "x %.3f")
        imgui.set_item_tooltip("Intensity of the colour, max(C): scales all three channels alike (the hue stays). "
                               "Above 1 brightens, as the format allows.")
        if scaled:
            color = with_intensity(color, strength)
            changed = True
        imgui.pop_id()
        return changed, color
