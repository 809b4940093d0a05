"""The Lights window, top to bottom as it appears: sun, material, point lights, falloff.

Each widget's change makes a new scene (the scene is frozen: dataclasses.replace) and hands it to the state
(set_scene, set_light); the app turns a finished interaction into one undo step.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from imgui_bundle import imgui, implot

from lighteditor.editor.colour_widgets import ColourEntry
from lighteditor.editor.multi_select import Selection, spread_edit
from lighteditor.editor.panel import SIDE_SPACE, Panel
from lighteditor.editor.state import EditorState
from lighteditor.editor.widgets import (
    angles_to_direction,
    color3,
    direction_pad,
    direction_to_angles,
    help_marker,
    number_input,
    plain_slider,
    soft_slider,
    text_input,
    vec3_drag,
)
from lighteditor.scene.falloff import (
    STEP_8BIT,
    VISIBLE_SHARE,
    attenuation_for_range,
    intensity_at,
    light_radius,
    share_radius,
)
from lighteditor.scene.light_table import is_lit
from lighteditor.scene.model import Motion, PointLight, normalized

RADIUS_THRESHOLD = STEP_8BIT  # the editor's outer ring: where the largest channel falls below 1/255


class PanelState:
    """Widget-only state that is not part of the scene (what is being typed, not yet applied)."""

    def __init__(self) -> None:
        self.range_text = 13.0
        # A light's motion while switched off, by the light's identity (state.light_key: not its place
        # in the list, which changes), forgotten when another file is opened.
        self.stashed_motion: dict[int, Motion] = {}
        self._document: object = None
        self.colour_entry = ColourEntry()  # kelvin, hex and intensity beside each colour picker
        self.selection = Selection()  # more lights selected besides state.selected; the list's filter

    def follow(self, state: EditorState) -> None:
        if state.document is not self._document:
            self._document = state.document
            self.stashed_motion.clear()
            self.selection.others.clear()  # another file's lights, even where as many


class LightsPanel(Panel):
    title = "Lights"
    dock_space = SIDE_SPACE

    def __init__(self) -> None:
        self.panel = PanelState()

    def draw(self, state: EditorState) -> None:
        self.panel.follow(state)
        # The point lights first: the selected light's fields are in view without scrolling.
        if imgui.collapsing_header("Point lights", imgui.TreeNodeFlags_.default_open):
            draw_light_list(state, self.panel)
            if state.selected is not None:
                imgui.separator()
                imgui.push_id(f"light{state.selected}")
                draw_selected_light(state, self.panel, state.selected)
                imgui.pop_id()
        if imgui.collapsing_header("Sun (directional light)", imgui.TreeNodeFlags_.default_open):
            imgui.push_id("sun")
            draw_sun(state, self.panel)
            imgui.pop_id()
        if imgui.collapsing_header("Material", imgui.TreeNodeFlags_.default_open):
            draw_material(state)


def draw_sun(state: EditorState, panel: PanelState) -> None:
    sun = state.scene.sun
    changed, color = color3("Colour", sun.color)
    imgui.set_item_tooltip("C, the sun's colour: ambient = C * Ka, diffuse = C * Kd * dot(N, -L), "
                           "specular = C * Ks * dot(V, R)^p")
    c_entry, color = panel.colour_entry.draw("sun", color)
    changed |= c_entry
    c2, ambient = soft_slider("Ambient", sun.ambient_intensity, 1.0)
    imgui.set_item_tooltip("Ka: ambient = C * Ka, added at every pixel whatever the direction")
    c3, diffuse = soft_slider("Diffuse", sun.diffuse_intensity, 1.0)
    imgui.set_item_tooltip("Kd: diffuse = C * Kd * dot(N, -L) where the ground faces the sun")
    direction = sun.direction
    azimuth, elevation = direction_to_angles(direction)
    c4, azimuth = plain_slider("Azimuth", azimuth, -180.0, 180.0, "%.1f deg")
    imgui.set_item_tooltip("L, the sun's direction, turned about the vertical (diffuse uses dot(N, -L))")
    c5, elevation = plain_slider("Elevation", elevation, -90.0, 90.0, "%.1f deg")
    imgui.set_item_tooltip("L's angle above the horizon: -90 shines straight down (dot(N, -L) = 1)")
    if c4 or c5:
        direction = angles_to_direction(azimuth, max(-90.0, min(90.0, elevation)))
    c6, vector = vec3_drag("Direction", direction, 0.01, nonzero=True)
    imgui.set_item_tooltip("L as a vector, from the sun towards the scene; normalised on use as the tutorial does")
    if c6 and any(vector):
        direction = normalized(vector)  # kept normalised, as the tutorial does on the CPU
    help_marker("From the sun towards the scene. Elevation -90 shines straight down.")
    c7, pad = direction_pad("Direction pad", direction, imgui.get_frame_height() * 5)
    if c7:
        direction = normalized(pad)
    if changed or c2 or c3 or c4 or c5 or c6 or c7:
        state.set_scene(replace(state.scene, sun=replace(sun, color=color, ambient_intensity=ambient,
                                                         diffuse_intensity=diffuse, direction=direction)))


def draw_material(state: EditorState) -> None:
    material = state.scene.material
    c1, intensity = soft_slider("Specular intensity", material.specular_intensity, 2.0)
    imgui.set_item_tooltip("Ks: specular = C * Ks * dot(V, R)^p for the sun and every point light")
    c2, power = soft_slider("Specular power", material.specular_power, 256.0, fmt="%.1f", logarithmic=True)
    imgui.set_item_tooltip("p, the Phong exponent of dot(V, R)^p: higher is a smaller, sharper highlight")
    if c1 or c2:
        state.set_scene(replace(state.scene, material=replace(material, specular_intensity=intensity,
                                                              specular_power=power)))


def draw_light_list(state: EditorState, panel: PanelState) -> None:
    lights = state.scene.point_lights
    selection = panel.selection
    selection.keep_valid(state)
    if imgui.button("Add"):
        state.add_light()
    imgui.same_line()
    imgui.begin_disabled(state.selected is None)
    if imgui.button("Duplicate"):
        state.duplicate_light(state.selected)
    imgui.same_line()
    if imgui.button("Delete"):
        state.delete_lights(selection.indices(state))
    imgui.set_item_tooltip("Delete the selected lights (Delete)")
    imgui.end_disabled()
    imgui.same_line()
    imgui.text_disabled(f"{state.lit_count} of {len(lights)} lit")
    selection.draw_filter(state)
    shown = selection.shown(state)

    height = min(len(lights), 8) * imgui.get_frame_height_with_spacing() + imgui.get_style().window_padding.y
    if imgui.begin_child("light list", (0, max(height, imgui.get_frame_height())), imgui.ChildFlags_.borders):
        clipper = imgui.ListClipper()  # only the visible rows: a scene may hold thousands of lights
        clipper.begin(len(shown))
        while clipper.step():
            for row in range(clipper.display_start, clipper.display_end):
                _draw_light_row(state, shown[row], lights[shown[row]], selection, shown)
    imgui.end_child()


def _draw_light_row(state: EditorState, i: int, light: PointLight, selection: Selection, shown: list[int]) -> None:
    imgui.push_id(f"row{i}")
    toggled, enabled = imgui.checkbox("##enabled", light.enabled)
    imgui.set_item_tooltip("Enabled (unchecked: muted, still saved)")
    imgui.same_line()
    soloed = state.solo == i
    if imgui.selectable("S##solo", soloed, 0, (imgui.calc_text_size("S").x, 0))[0]:
        state.solo = None if soloed else i  # a view state: no undo step, not saved
    imgui.set_item_tooltip("Solo: light only this one (not saved)")
    imgui.same_line()
    swatch = (*(min(c, 1.0) for c in light.color), 1.0)
    imgui.color_button("##swatch", imgui.ImVec4(*swatch), imgui.ColorEditFlags_.no_tooltip,
                       (imgui.get_text_line_height(), imgui.get_text_line_height()))
    imgui.same_line()
    lit = is_lit(light, i, state.solo)
    if not lit:  # muted, or another light is soloed
        imgui.push_style_color(imgui.Col_.text, imgui.get_style_color_vec4(imgui.Col_.text_disabled))
    if imgui.selectable(light.name or f"(light {i})", state.selected == i or i in selection.others)[0]:
        io = imgui.get_io()
        selection.click(state, i, io.key_ctrl, io.key_shift, shown)
    if not lit:
        imgui.pop_style_color()
    if toggled:
        state.set_light(i, replace(light, enabled=enabled))
    imgui.pop_id()


def draw_selected_light(state: EditorState, panel: PanelState, index: int) -> None:
    before = state.scene.point_lights[index]  # what an edit changed is spread to the other selected lights
    key = state.light_key(before)
    changed, name = text_input("Name", before.name)
    imgui.set_item_tooltip("The light's name in the list and the preset (groups use it without its trailing numbers)")
    c_colour, color = color3("Colour", before.color)
    imgui.set_item_tooltip("C, the light's colour: (ambient + diffuse + specular) / attenuation, each times C")
    c_entry, color = panel.colour_entry.draw(f"light {key}", color, "light")
    c_colour |= c_entry
    c_amb, ambient = soft_slider("Ambient", before.ambient_intensity, 1.0)
    imgui.set_item_tooltip("Ka: C * Ka, then divided by the attenuation")
    c_dif, diffuse = soft_slider("Diffuse", before.diffuse_intensity, 2.0)
    imgui.set_item_tooltip("Kd: C * Kd * dot(N, -L), L = normalize(P - position), divided by the attenuation")
    c_pos, position = vec3_drag("Position", before.position)
    imgui.set_item_tooltip("The light's origin: L = normalize(P - position), d = |P - position|")
    help_marker("Position at rest; drag the gizmo in the viewport too.")
    edited = changed or c_colour or c_amb or c_dif or c_pos
    imgui.separator_text("Attenuation: constant + linear*d + exp*d^2")
    att = before.attenuation
    c1, constant = soft_slider("Constant", att.constant, 2.0, fmt="%.4f", hard_min=None, above=0.0,
                               why_above=" (the divisor Kc + Kl*d + Ke*d^2 would be 0 at the light)")
    imgui.set_item_tooltip("Kc in the divisor Kc + Kl*d + Ke*d^2 (1: full strength at the light; must be > 0)")
    c2, linear = soft_slider("Linear", att.linear, 1.0, fmt="%.4f")
    imgui.set_item_tooltip("Kl in the divisor Kc + Kl*d + Ke*d^2: fading in proportion to the distance")
    c3, exp = soft_slider("Exp", att.exp, 2.0, fmt="%.5f", logarithmic=True)
    imgui.set_item_tooltip("Ke in the divisor Kc + Kl*d + Ke*d^2: the physical 1/d^2 falloff")
    edited |= c1 or c2 or c3
    attenuation = replace(att, constant=constant, linear=linear, exp=exp) if c1 or c2 or c3 else att
    imgui.set_next_item_width(imgui.calc_item_width() * 0.5)
    _, panel.range_text = number_input("Range", panel.range_text, 1.0, 10.0, lo=1e-6)
    imgui.set_item_tooltip("A reach in world units for 'Set from range' (the Ogre / LearnOpenGL table)")
    imgui.same_line()
    if imgui.button("Set from range") and panel.range_text > 0 and math.isfinite(panel.range_text):
        attenuation = attenuation_for_range(panel.range_text)
        edited = True
    help_marker("Constant, linear and exp for a light that fades out at this range "
                "(the Ogre / LearnOpenGL table, interpolated)")
    c_motion, motion = draw_motion(panel, before.motion, key)
    light = before
    if edited or c_motion:
        light = replace(before, name=name, color=color, ambient_intensity=ambient, diffuse_intensity=diffuse,
                        position=position, attenuation=attenuation, motion=motion)
        others = panel.selection.others_of(state)
        spread = spread_edit(before, light, [state.scene.point_lights[i] for i in others])
        state.set_lights({index: light, **dict(zip(others, spread, strict=True))})
    draw_falloff(state, light)


def draw_motion(panel: PanelState, motion: Motion | None, key: int) -> tuple[bool, Motion | None]:
    """The motion fields of a light (its identity `key`); whether they changed, and the motion now."""
    moving = motion is not None
    toggled, moving = imgui.checkbox("Motion", moving)
    help_marker("position + normalize(axis) * amplitude * cos(speed * t + phase)")
    if toggled:
        if moving:
            motion = panel.stashed_motion.pop(key, None) or Motion((0.0, 0.0, 1.0), 2.0, 1.0, 0.0)
        else:
            panel.stashed_motion[key] = motion  # type: ignore[assignment]
            motion = None
    if motion is None:
        return toggled, None
    c1, axis = vec3_drag("Axis", motion.axis, 0.01, nonzero=True)
    imgui.set_item_tooltip("axis in position(t) = position + normalize(axis) * amplitude * cos(speed * t + phase)")
    if not (c1 and any(axis)):
        axis = motion.axis
    c2, amplitude = soft_slider("Amplitude", motion.amplitude, 20.0, hard_min=None)
    imgui.set_item_tooltip("amplitude (world units) in position + normalize(axis) * amplitude * cos(speed * t + phase)")
    c3, speed = soft_slider("Speed", motion.speed, 5.0, hard_min=None, soft_min=-5.0, fmt="%.3f rad/s")
    imgui.set_item_tooltip("speed (radians per second) in cos(speed * t + phase)")
    c4, phase = soft_slider("Phase", motion.phase, math.pi, hard_min=None, soft_min=-math.pi, fmt="%.4f rad")
    imgui.set_item_tooltip("phase (radians) in cos(speed * t + phase)")
    changed = toggled or c1 or c2 or c3 or c4
    if c1 or c2 or c3 or c4:
        motion = Motion(axis, amplitude, speed, phase)
    return changed, motion


def draw_falloff(state: EditorState, light: PointLight) -> None:
    radius = light_radius(light, state.scene.material, RADIUS_THRESHOLD)
    pool = share_radius(light, state.scene.material, VISIBLE_SHARE)
    reach = "never falls below 1/255" if math.isinf(radius) else f"{radius:.3f}"
    imgui.text(f"1/255 reach: {reach}   {VISIBLE_SHARE:.0%} of peak: {pool:.3f}")
    help_marker("1/255 reach: where the light's largest channel, max(colour) * (ambient + diffuse + specular), "
                "divided by the attenuation, falls below 1/255 (the stable root of the quadratic): beyond it "
                "the light changes no 8-bit pixel. 10% of peak: where it falls to a tenth of its value at the "
                "light, about where its pool of light is seen to end. The viewport's rings mark both.")
    extent = radius * 1.25 if math.isfinite(radius) and radius > 0 else 50.0
    distances = np.linspace(0.0, max(extent, 1e-3), 256)
    values = np.asarray(intensity_at(light, state.scene.material, distances), dtype=np.float64)
    if implot.begin_plot("Falloff", (-1, imgui.get_frame_height() * 8)):
        implot.setup_axes("distance", "intensity")
        implot.setup_axes_limits(0.0, float(distances[-1]), 0.0, max(float(values.max()) * 1.05, 2 * RADIUS_THRESHOLD),
                                 imgui.Cond_.always)
        implot.plot_line("light", distances, values)
        horizontal = implot.Spec(flags=implot.InfLinesFlags_.horizontal)
        implot.plot_inf_lines("1/255", np.array([RADIUS_THRESHOLD]), horizontal)
        if math.isfinite(radius) and radius > 0:
            implot.plot_inf_lines("1/255 reach", np.array([radius]))
        if pool > 0:
            implot.plot_inf_lines("10% of peak", np.array([pool]))
        implot.end_plot()
