"""Colour entry as lighting people speak it, beside a light's colour picker: kelvin, hex and intensity.

The preset keeps RGB only: the kelvin shown is the one last set here for that light (view state for this
session, keyed by the light's identity, not its place in the list), since many colours have no temperature;
a colour never set by temperature shows none. The conversions are lighteditor.scene.colour's. Every field goes
through widgets' one input path: a value it cannot hold is refused with the reason under the field.
"""

from __future__ import annotations

from imgui_bundle import imgui

from lighteditor.editor.widgets import drag_number, refuse, text_input
from lighteditor.scene.colour import KELVIN_MAX, KELVIN_MIN, intensity, kelvin_to_rgb, parse_hex, to_hex, with_intensity

Vec3 = tuple[float, float, float]
START_KELVIN = 6504.0  # where a drag starts on a colour that has no temperature yet (D65's white)
MAX_INTENSITY = 1e30  # far past any light; well inside float32, so every channel stays finite


class ColourEntry:
    """The kelvin last set per colour (keyed by the caller, e.g. 'sun' or a light's index)."""

    def __init__(self) -> None:
        self.kelvin: dict[str, tuple[float, Vec3]] = {}  # key -> (kelvin set, the colour it made)

    def kelvin_of(self, key: str, color: Vec3) -> float | None:
        """The temperature last set for `key`, while its colour is still the one that temperature made."""
        kept = self.kelvin.get(key)
        if kept is None:
            return None
        kelvin, made = kept
        peak = max(intensity(made), 1e-12)
        scale = intensity(color) / peak
        same_hue = all(abs(c - m * scale) <= 1e-6 * max(1.0, abs(c)) for c, m in zip(color, made, strict=True))
        return kelvin if same_hue else None

    def draw(self, key: str, color: Vec3, widget_id: str | None = None) -> tuple[bool, Vec3]:
        """Kelvin, hex and intensity widgets for `color`; (changed, new colour). The widgets' ID is
        `colour entry {widget_id or key}`: the caller's ID stack already tells lights apart."""
        changed = False
        imgui.push_id(f"colour entry {widget_id or key}")
        width = imgui.calc_item_width()
        imgui.set_next_item_width(width * 0.34)
        kelvin = self.kelvin_of(key, color)
        moved, kelvin = drag_number("##kelvin", START_KELVIN if kelvin is None else kelvin, 20.0, KELVIN_MIN,
                                    KELVIN_MAX, "- K" if kelvin is None else "%.0f K",
                                    imgui.SliderFlags_.logarithmic)
        imgui.set_item_tooltip("Colour temperature: the colour C of a black body this hot (CIE 1931, sRGB "
                               f"primaries), at the same intensity max(C); {KELVIN_MIN:g} to {KELVIN_MAX:g} K. "
                               "'- K': this colour was not set by temperature. Ctrl+click to type.")
        if moved:
            color = with_intensity(kelvin_to_rgb(kelvin), max(intensity(color), 1e-6))
            self.kelvin[key] = (kelvin, color)
            changed = True
        imgui.same_line()
        imgui.set_next_item_width(width * 0.3)
        # While the field is being typed in, ImGui edits its own copy: what is passed is the colour now.
        entered, text = text_input("##hex", to_hex(color), imgui.InputTextFlags_.enter_returns_true)
        if entered:
            try:
                color = parse_hex(text)
                changed = True
            except ValueError as error:  # not a colour: the field shows the colour again and says why
                refuse("Hex", str(error))
        imgui.set_item_tooltip("#rrggbb or #rgb: the colour C as bytes, C * 255 (no gamma: the tutorial writes "
                               "its result to an 8-bit target as it is). Enter applies.")
        imgui.same_line()
        imgui.set_next_item_width(width * 0.3)
        strength = intensity(color)
        scaled, strength = drag_number("Kelvin, hex, x", strength, 0.01, 0.0, MAX_INTENSITY, "x %.3f")
        imgui.set_item_tooltip("Intensity of the colour, max(C): scales all three channels alike (the hue stays). "
                               "Above 1 brightens, as the format allows.")
        if scaled:
            color = with_intensity(color, strength)
            changed = True
        imgui.pop_id()
        return changed, color
