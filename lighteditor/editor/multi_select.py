"""Several lights at once: a selection around the editor's one `selected` light, edits spread over it, and the
light list's filter box and name-prefix groups.

An edit made in the selected light's fields is spread to the other selected lights in the same edit, so the
app's end-of-interaction commit records all of it as one undo step. Intensities change relatively (each light
keeps its own, times the same factor); a position moves by the same offset; other fields take the new value.
The name is never spread.
"""

from __future__ import annotations

import re
from dataclasses import fields, replace

from imgui_bundle import imgui

from lighteditor.editor.state import EditorState
from lighteditor.editor.widgets import text_input
from lighteditor.scene.model import PointLight

RELATIVE = ("ambient_intensity", "diffuse_intensity")
_PREFIX = re.compile(r"^(.*?)[\s\d._:#-]*$")


def name_prefix(name: str) -> str:
    """The group a light's name belongs to: the name without its trailing numbers ('grid 0-1' -> 'grid')."""
    match = _PREFIX.match(name.strip())
    return (match.group(1) if match else name).strip() or name.strip()


def spread_edit(before: PointLight, after: PointLight, others: list[PointLight]) -> list[PointLight]:
    """`others` with the change that turned `before` into `after` (one light's fields) applied to each."""
    changed = {}
    for f in fields(PointLight):
        old, new = getattr(before, f.name), getattr(after, f.name)
        if old != new and f.name != "name":
            changed[f.name] = (old, new)
    return [_spread(light, changed) for light in others]


def _spread(light: PointLight, changed: dict[str, tuple[object, object]]) -> PointLight:
    values = {}
    for name, (old, new) in changed.items():
        if name in RELATIVE:
            values[name] = getattr(light, name) * new / old if old > 0 else new  # type: ignore[operator]
        elif name == "position":
            values[name] = tuple(p + n - o for p, n, o in zip(light.position, new, old, strict=True))  # type: ignore
        elif name in ("attenuation", "motion") and old is not None and new is not None \
                and getattr(light, name) is not None:
            parts = {sub.name: getattr(new, sub.name) for sub in fields(new)  # type: ignore[arg-type]
                     if getattr(old, sub.name) != getattr(new, sub.name)}
            values[name] = replace(getattr(light, name), **parts)
        else:
            values[name] = new  # frozen: shared safely
    return replace(light, **values)


def matching(names: list[str], text: str, group: str) -> list[int]:
    """Indices of the names in `group` (any when empty) that contain `text` (case-insensitive)."""
    text = text.strip().lower()
    return [i for i, name in enumerate(names)
            if (not group or name_prefix(name) == group) and (not text or text in name.lower())]


class Selection:
    """The other selected lights (besides state.selected), the list's filter and group, and their caches."""

    def __init__(self) -> None:
        self.others: set[int] = set()
        self.filter = ""
        self.group = ""
        self._count = -1
        self._shown: tuple[tuple, list[int]] | None = None
        self._groups: tuple[int, list[tuple[str, int]]] | None = None

    def indices(self, state: EditorState) -> list[int]:
        """Every selected light, in the scene's order (the Delete key asks while the list may not be drawn, after
        an undo that added or removed lights: checked here too)."""
        self.keep_valid(state)
        chosen = set(self.others)
        if state.selected is not None:
            chosen.add(state.selected)
        return sorted(chosen)

    def others_of(self, state: EditorState) -> list[int]:
        """The indices of the other selected lights."""
        count = len(state.scene.point_lights)
        return [i for i in sorted(self.others) if i != state.selected and i < count]

    def keep_valid(self, state: EditorState) -> None:
        """Lights were added or deleted: indices moved, so the selection is the selected light alone."""
        count = len(state.scene.point_lights)
        if count != self._count:
            self._count = count
            self.others.clear()

    def click(self, state: EditorState, index: int, ctrl: bool, shift: bool, shown: list[int]) -> None:
        if shift and state.selected is not None and state.selected in shown and index in shown:
            a, b = sorted((shown.index(state.selected), shown.index(index)))
            self.others |= set(shown[a:b + 1])
        elif ctrl:
            if index == state.selected:
                state.selected = min(self.others) if self.others else None
                self.others.discard(state.selected)
                return
            if index in self.others:
                self.others.discard(index)
                return
            if state.selected is not None:
                self.others.add(state.selected)
        else:
            self.others.clear()
        state.selected = index
        self.others.discard(index)

    def select_all(self, state: EditorState) -> None:
        """Every light the list shows (all of them, or the filtered group)."""
        shown = self.shown(state)
        if shown:
            state.selected = state.selected if state.selected in shown else shown[0]
            self.others = set(shown) - {state.selected}

    def shown(self, state: EditorState) -> list[int]:
        key = (state.revision, self.filter, self.group, len(state.scene.point_lights))
        if self._shown is None or self._shown[0] != key:
            if not self.filter.strip() and not self.group:  # every light: no names to read (10 ms at 100,000)
                self._shown = (key, list(range(len(state.scene.point_lights))))
            else:
                names = [light.name for light in state.scene.point_lights]
                self._shown = (key, matching(names, self.filter, self.group))
        return self._shown[1]

    def groups(self, state: EditorState) -> list[tuple[str, int]]:
        if self._groups is None or self._groups[0] != state.revision:
            counts: dict[str, int] = {}
            for light in state.scene.point_lights:
                prefix = name_prefix(light.name)
                counts[prefix] = counts.get(prefix, 0) + 1
            self._groups = (state.revision, sorted(counts.items()))
        return self._groups[1]

    def draw_filter(self, state: EditorState) -> None:
        """The filter box and the group menu above the list."""
        imgui.set_next_item_width(imgui.calc_item_width() * 0.5)
        _, self.filter = text_input("##filter", self.filter, hint="filter by name")
        imgui.set_item_tooltip("Show only the lights whose name contains this")
        imgui.same_line()
        imgui.set_next_item_width(imgui.calc_item_width() * 0.5)
        label = self.group or "all groups"
        if imgui.begin_combo("Group", label):
            if imgui.selectable("all groups", not self.group)[0]:
                self.group = ""
            for prefix, count in self.groups(state):
                if imgui.selectable(f"{prefix} ({count})", prefix == self.group)[0]:
                    self.group = prefix
            imgui.end_combo()
        imgui.set_item_tooltip("Lights grouped by the name without its trailing numbers ('grid 0-1' is in 'grid')")
        _same_line_if_it_fits("Select shown")  # else on the next line: cut off at the panel's default width
        if imgui.small_button("Select shown"):
            self.select_all(state)
        imgui.set_item_tooltip("Select every light the list shows (Ctrl+A); edits then apply to all of them")
        selected = len(self.indices(state))
        if selected > 1:
            _same_line_if_it_fits(f"{selected} selected")
            imgui.text_disabled(f"{selected} selected")


def _same_line_if_it_fits(text: str) -> None:
    """Continue the line when `text` (a small button or a label) fits in what is left of it."""
    style = imgui.get_style()
    imgui.same_line()
    needed = imgui.calc_text_size(text).x + 2 * style.frame_padding.x
    if imgui.get_content_region_avail().x < needed:
        imgui.new_line()
