"""Small widgets the panels share: soft-range sliders, vectors, text, a draggable direction pad.

Every number and text field of the editor goes through these (the one input path), for three rules. A
value the field cannot hold is refused: a typed `nan` or `inf`, a number outside the field's range, a text
with a NUL or that is not valid UTF-8; the field keeps its last good value and says why, under itself for a
few seconds and in the status bar. The value kept is the shortest decimal that round-trips the float32 the
widget holds, so a typed 1.3 is saved as 1.3, not 1.2999999523162842 (ImGui's widgets are float32). And a
text field hands back only text that can be saved (presets.text_problem, the loader's own rule).
"""

from __future__ import annotations

import math
import time

import numpy as np
from imgui_bundle import imgui

from lighteditor.scene.presets import text_problem

Vec3 = tuple[float, float, float]

NOTE_SECONDS = 6.0
_notes: dict[int, tuple[str, float]] = {}  # widget ID -> (why it refused a value, shown until)
_refusals: list[str] = []  # for the status bar, taken by the app each frame
_fields: dict[int, tuple[str, str]] = {}  # widget ID -> ('number' or 'text', label): every field drawn here


def shortest(value: float) -> float:
    """The shortest decimal that round-trips the float32 `value` (a widget's value) as a float."""
    return float(str(np.float32(value)))


def forget_notes() -> None:
    """Drop every note and refusal: they belong to one editor session, and widget IDs repeat across
    sessions in one process, so a new editor would otherwise show the last one's notes under its fields."""
    _notes.clear()
    _refusals.clear()
    _fields.clear()


def refusal_notes() -> list[str]:
    """The notes shown (or about to be shown) under fields now."""
    return [text for text, _ in _notes.values()]


def notes_since(moment: float) -> list[str]:
    """The notes under fields set after the monotonic time `moment`."""
    return [text for text, until in _notes.values() if until - NOTE_SECONDS > moment]


def take_refusals() -> list[str]:
    """What the fields refused since the last call (the app shows the latest in the status bar)."""
    taken = list(_refusals)
    _refusals.clear()
    return taken


def _field_name(label: str) -> str:
    return label.split("##")[0] or label.lstrip("#") or "field"


def refuse(label: str, why: str) -> None:
    """The field just drawn refused a value: `why` shows under it and in the status bar."""
    text = f"{_field_name(label)}: {why}"
    _notes[imgui.get_item_id()] = (text, time.monotonic() + NOTE_SECONDS)
    _refusals.append(text)


def _refuse(label: str, typed: object, kept: object) -> None:
    # ImGui's fields are float32: a typed 1e39 arrives as inf, so say where an inf may have come from
    beyond = " (past 3.4e38, the largest float32, a typed number becomes inf)" if "inf" in str(typed) else ""
    refuse(label, f"{typed} is not a finite number{beyond}; kept {kept}")


def field_kind(item: int) -> tuple[str, str] | None:
    """('number' or 'text', label) of a field drawn through this module (by its ImGui ID), None for any other
    item: the hostile-input walk checks with it that every input item of the editor takes this one path."""
    return _fields.get(item)


def _note(kind: str = "number", label: str = "") -> None:
    """Under the field just drawn: why it refused the last value, while that is recent."""
    item = imgui.get_item_id()
    _fields[item] = (kind, label)
    note = _notes.get(item)
    if note is None:
        return
    if time.monotonic() > note[1]:
        del _notes[item]
        return
    imgui.text_colored(imgui.ImVec4(1.0, 0.6, 0.3, 1.0), note[0])


def _number_text(value: float) -> str:
    return f"{value:.6g}"


def _vector_text(value: Vec3) -> str:
    return "(" + ", ".join(_number_text(c) for c in value) + ")"


def finite_float(label: str, changed: bool, new: float, old: float, lo: float | None = None,
                 hi: float | None = None, above: float | None = None, why_above: str = "") -> tuple[bool, float]:
    """The common rule of every float field: refuse non-finite values, values outside [lo, hi] and not above
    `above` (where given; `why_above` says why), keep float32's shortest decimal."""
    if not changed:
        return False, old  # ImGui hands back a float32 copy: never let display round the scene
    if not math.isfinite(new):
        _refuse(label, new, _number_text(old))
        return False, old
    if above is not None and not new > above:
        refuse(label, f"{_number_text(new)} must be above {above:g}{why_above}; kept {_number_text(old)}")
        return False, old
    if (lo is not None and new < lo) or (hi is not None and new > hi):
        low = "-inf" if lo is None else f"{lo:g}"
        high = "inf" if hi is None else f"{hi:g}"
        refuse(label, f"{_number_text(new)} is outside {low} to {high}; kept {_number_text(old)}")
        return False, old
    return True, shortest(new)


def drag_number(label: str, value: float, speed: float, lo: float, hi: float, fmt: str,
                flags: int = 0) -> tuple[bool, float]:
    """A drag field over [lo, hi] (a typed value outside it is refused with the range, not clamped silently)."""
    changed, new = imgui.drag_float(label, value, speed, lo, hi, fmt, flags)
    result = finite_float(label, changed, new, value, lo, hi)
    _note("number", label)
    return result


def text_input(label: str, value: str, flags: int = 0, hint: str | None = None) -> tuple[bool, str]:
    """A text field that hands back only savable text: no NUL, valid UTF-8 (what presets.text_problem allows).

    ImGui keeps the bytes typed or pasted; one that is not UTF-8 cannot become a Python str (the binding
    raises), and a lone surrogate cannot be saved: either is refused here and the field keeps its text.
    """
    try:
        if hint is None:
            changed, new = imgui.input_text(label, value, flags)
        else:
            changed, new = imgui.input_text_with_hint(label, hint, value, flags)
    except UnicodeDecodeError:
        refuse(label, f"the text is not valid UTF-8; kept {_short(value)!r}")
        _note("text", label)
        return False, value
    if changed:
        problem = text_problem(new)
        if problem is not None:
            refuse(label, f"{problem}; kept {_short(value)!r}")
            changed, new = False, value
    _note("text", label)
    return changed, new


def _short(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


def plain_slider(label: str, value: float, lo: float, hi: float, fmt: str = "%.3f") -> tuple[bool, float]:
    changed, new = imgui.slider_float(label, value, lo, hi, fmt)
    result = finite_float(label, changed, new, value)
    _note("number", label)
    return result


def number_input(label: str, value: float, step: float, step_fast: float,
                 fmt: str = "%.6g", lo: float | None = None, hi: float | None = None) -> tuple[bool, float]:
    _fields[imgui.get_id(label)] = ("number", label)  # InputScalar's text field has its label's ID (its +/- come after)
    changed, new = imgui.input_float(label, value, step, step_fast, fmt)
    result = finite_float(label, changed, new, value, lo, hi)
    _note("number", label)
    return result


def soft_slider(label: str, value: float, soft_max: float, hard_min: float | None = 0.0,
                fmt: str = "%.3f", soft_min: float = 0.0, logarithmic: bool = False,
                above: float | None = None, why_above: str = "") -> tuple[bool, float]:
    """A slider over a soft range: Ctrl+click (or double-click) types any value, which is kept
    beyond the range; only `hard_min` and `above` (what the format forbids, such as negative intensities or
    an attenuation constant of 0) hold: a typed value beyond them is refused with the reason."""
    flags = imgui.SliderFlags_.logarithmic if logarithmic else 0
    changed, new = imgui.slider_float(label, value, soft_min, soft_max, fmt, flags)
    result = finite_float(label, changed, new, value, hard_min, above=above, why_above=why_above)
    _note("number", label)
    return result


def _vector(label: str, changed: bool, new: list[float], old: Vec3, floor: float | None = None,
            nonzero: bool = False) -> tuple[bool, Vec3]:
    if not changed:
        return False, old
    if not all(math.isfinite(c) for c in new):
        _refuse(label, _vector_text(tuple(new)), _vector_text(old))  # type: ignore[arg-type]
        return False, old
    # Only the components the user moved change: the others keep their exact (float64) values.
    out = tuple(old[k] if np.float32(new[k]) == np.float32(old[k]) else shortest(new[k]) for k in range(3))
    if floor is not None:
        out = tuple(max(floor, c) for c in out)
    if nonzero and not any(out):
        refuse(label, f"{_vector_text(out)} has no direction; kept {_vector_text(old)}")  # type: ignore[arg-type]
        return False, old
    return out != old, out  # type: ignore[return-value]


def _parts(label: str, names: tuple[str, ...] | range) -> None:
    """Register the fields ImGui draws inside a vector widget, under push_id(label) (their own IDs)."""
    imgui.push_id(label)
    for name in names:
        _fields[imgui.get_id(name)] = ("number", f"{label}[{name}]")
    imgui.pop_id()


def vec3_drag(label: str, value: Vec3, speed: float = 0.05, fmt: str = "%.3f",
              nonzero: bool = False) -> tuple[bool, Vec3]:
    """Three drags; `nonzero`: a direction, which (0, 0, 0) is not (refused with the reason)."""
    _parts(label, range(3))  # DragFloat3's components are ID(i) under its label
    changed, new = imgui.drag_float3(label, list(value), speed, 0.0, 0.0, fmt)
    result = _vector(label, changed, new, value, nonzero=nonzero)
    _note("number", label)
    return result


def color3(label: str, value: Vec3) -> tuple[bool, Vec3]:
    """Colour picker; channels stay >= 0 (values above 1 brighten, as the format allows)."""
    _parts(label, ("##X", "##Y", "##Z"))  # ColorEdit3's channel fields
    changed, new = imgui.color_edit3(label, list(value), imgui.ColorEditFlags_.float | imgui.ColorEditFlags_.hdr)
    result = _vector(label, changed, new, value, floor=0.0)
    _note("number", label)
    return result


def direction_to_angles(direction: Vec3) -> tuple[float, float]:
    """(azimuth, elevation) in degrees of the direction the light travels; elevation < 0 points down."""
    x, y, z = direction
    length = math.sqrt(x * x + y * y + z * z)
    return math.degrees(math.atan2(x, z)), math.degrees(math.asin(max(-1.0, min(1.0, y / length))))


def angles_to_direction(azimuth: float, elevation: float) -> Vec3:
    a, e = math.radians(azimuth), math.radians(elevation)
    return (math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a))


def direction_pad(label: str, direction: Vec3, size: float) -> tuple[bool, Vec3]:
    """Drag a dot on a disc: the disc is the lower hemisphere seen from above (centre = straight down),
    so the dot is where the light travels to. A normalised direction comes back."""
    draw = imgui.get_window_draw_list()
    origin = imgui.get_cursor_screen_pos()
    imgui.invisible_button(label, (size, size))
    radius = size / 2 - 4
    centre = imgui.ImVec2(origin.x + size / 2, origin.y + size / 2)
    changed = False
    if imgui.is_item_active():
        mouse = imgui.get_io().mouse_pos
        dx, dz = (mouse.x - centre.x) / radius, (mouse.y - centre.y) / radius
        r = math.hypot(dx, dz)
        if r > 1.0:
            dx, dz, r = dx / r, dz / r, 1.0
        # Screen right = +x, screen down = +z (seen from above, looking down -y).
        new = (dx, -math.sqrt(max(0.0, 1.0 - r * r)), dz)
        changed = new != direction
        direction = new if changed else direction
    length = math.sqrt(sum(c * c for c in direction))
    dot_x = centre.x + direction[0] / length * radius
    dot_y = centre.y + direction[2] / length * radius
    draw.add_circle_filled(centre, radius, imgui.get_color_u32(imgui.Col_.frame_bg), 48)
    draw.add_circle(centre, radius, imgui.get_color_u32(imgui.Col_.border), 48)
    draw.add_line(centre, imgui.ImVec2(dot_x, dot_y), imgui.get_color_u32(imgui.Col_.text_disabled))
    upward = direction[1] > 0  # light from below: drawn hollow
    colour = imgui.get_color_u32(imgui.Col_.slider_grab_active if imgui.is_item_active() else imgui.Col_.slider_grab)
    if upward:
        draw.add_circle(imgui.ImVec2(dot_x, dot_y), 5, colour, 12, 2.0)
    else:
        draw.add_circle_filled(imgui.ImVec2(dot_x, dot_y), 5, colour)
    if imgui.is_item_hovered():
        imgui.set_item_tooltip("Drag: where the sunlight goes, seen from above (centre = straight down)")
    return changed, direction


def help_marker(text: str) -> None:
    imgui.same_line()
    imgui.text_disabled("(?)")
    imgui.set_item_tooltip(text)
