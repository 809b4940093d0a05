"""The tutorial's lights <-> glTF KHR_lights_punctual: the one place the conversion's maths lives.

The two models, for a surface facing the light (the largest colour channel, what the ground is multiplied by):

- tutorial: T(d) = max(C) * (Ka + Kd) / (Kc + Kl*d + Ke*d^2)  (falloff.attenuation_factor; specular aside)
- glTF:     G(d) = max(color) * (I / pi) * W(d) / d^2,  W(d) = clamp(1 - (d/range)^4, 0, 1)
  (KHR_lights_punctual's recommended window). I is in candela; a physically based viewer reflects
  albedo * E / pi from a Lambertian ground lit by illuminance E, hence the 1/pi: a glTF light of pi cd at
  1 unit shows the ground as brightly as the tutorial's factor 1 does.

Export (tutorial -> glTF), per point light:
- color = C / max(C) (glTF colours are 0..1; the strength goes into the intensity);
- range = the light's 1/255 reach, falloff.light_radius(light, material, STEP_8BIT) (ambient, diffuse and
  specular counted: the radius the editor's Falloff panel shows), so an engine cuts the light where
  lighteditor's reach ends; no range when the light never fades (linear = exp = 0) or never reaches 1/255;
- intensity I = pi * T(d_m) * d_m^2 / W(d_m): both models agree at the match distance d_m = min(d_ref, range/2),
  d_ref = 1 unit by default (the tutorial's lights hang 1 unit above its ground).
Sun: a directional light, color = C / max(C), illuminance (lux) = pi * max(C) * Kd.

Import (glTF -> tutorial), for a light without lighteditor's extras:
- point and spot lights: the physical law with a 0.1-unit core, Kc = CORE_CONSTANT = 0.01, Kl = 0, Ke = 1, Ka = 0,
  Kd = (I / pi) * W(d_m) * (Kc + d_m^2) / d_m^2 at export's match distance d_m = min(d_ref, range/2), so
  T(d_m) = G(d_m) (a range <= 2 units is matched inside it, never where its window is 0) and T(d) = G(d)
  within 1% for every d >= max(d_m, 1) up to where the window starts to bite;
- directional: Kd = lux / pi, Ka = 0.

What no conversion keeps (lighteditor's extras carry the exact values for its own files):
- the tutorial's attenuated ambient term (glTF has no ambient; it is folded into I at d_m) and the sun's
  ambient (dropped);
- the linear term: glTF falls as 1/d^2, so a light with linear falloff (the tutorial's: Kc = 1, Kl = 0.1)
  matches at d_m only and is darker beyond it (at 20 units about 150 times);
- the range window on import (the tutorial has no cut-off: past `range` the imported light keeps falling as
  1/d^2 instead of ending);
- Phong specular (the ground's roughness is an estimate: roughness = (2 / (p + 2))^(1/4), from Walter et al.'s
  Blinn-Phong to Beckmann alpha^2 = 2 / (p + 2) and glTF's alpha = roughness^2);
- the output transfer: the tutorial writes linear light into 8 bits, a glTF viewer encodes sRGB and tone maps.

Blender (glTF-Blender-IO, Lighting Mode "Standard"): a point or spot light of P watts is exported as
P * 683 / (4 pi) cd (54.35 cd per watt) and a sun of S W/m^2 as 683 * S lux; its importer divides back.
So the tutorial's orange light (I = 1.43 cd) reaches Blender as a 0.026 W point light, and a 100 W Blender bulb
arrives here with Kd = 1747: expose it down (or export from Blender in "Unitless" mode, cd = W / (4 pi)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lighteditor.scene.falloff import STEP_8BIT, attenuation_factor, light_radius, peak_intensity
from lighteditor.scene.model import Attenuation, DirectionalLight, Material, PointLight, Vec3

REFERENCE_DISTANCE = 1.0
"""d_ref: where exported intensities match the tutorial's (world units)."""

CORE_CONSTANT = 0.01
"""Imported lights follow Kd / (0.01 + d^2): the physical law with a 0.1-unit core, finite at the light."""

BLENDER_CANDELA_PER_WATT = 683.0 / (4.0 * math.pi)
"""glTF-Blender-IO's Standard lighting mode for point and spot lights (W -> cd)."""


@dataclass(frozen=True, slots=True)
class GltfLight:
    """A KHR_lights_punctual light's photometric values: color in 0..1, intensity in cd (lux if directional)."""

    color: Vec3
    intensity: float
    range: float | None = None


def gltf_window(distance: float, light_range: float | None) -> float:
    """KHR_lights_punctual's recommended range window, clamp(1 - (d/range)^4, 0, 1); 1 without a range."""
    if light_range is None:
        return 1.0
    return min(max(1.0 - (distance / light_range) ** 4, 0.0), 1.0)


def gltf_falloff(light: GltfLight, distance: float) -> float:
    """G(d): the largest channel's light factor at a distance, as a physically based viewer shows it."""
    return max(light.color) * light.intensity / math.pi * gltf_window(distance, light.range) / distance ** 2


def tutorial_falloff(light: PointLight, distance: float) -> float:
    """T(d): the tutorial's largest channel at a distance, ambient and diffuse at normal incidence."""
    a = light.attenuation
    peak = peak_intensity(max(light.color), light.ambient_intensity, light.diffuse_intensity, 0.0)
    return float(peak / attenuation_factor(a.constant, a.linear, a.exp, distance))


def _unit_color(color: Vec3) -> tuple[Vec3, float]:
    peak = max(color)
    if peak <= 0.0:
        return (0.0, 0.0, 0.0), 0.0
    return (color[0] / peak, color[1] / peak, color[2] / peak), peak


def match_distance(light_range: float | None, reference: float = REFERENCE_DISTANCE) -> float:
    """d_m: the reference distance, or half the range where the range is shorter than twice it."""
    return reference if light_range is None else min(reference, light_range / 2.0)


def point_to_gltf(light: PointLight, material: Material, reference: float = REFERENCE_DISTANCE) -> GltfLight:
    color, _ = _unit_color(light.color)
    reach = light_radius(light, material, STEP_8BIT)
    light_range = reach if math.isfinite(reach) and reach > 0.0 else None
    d = match_distance(light_range, reference)
    if max(color) == 0.0:
        return GltfLight(color, 0.0, light_range)
    intensity = math.pi * tutorial_falloff(light, d) * d * d / gltf_window(d, light_range)
    return GltfLight(color, intensity, light_range)


def sun_to_gltf(sun: DirectionalLight) -> GltfLight:
    color, peak = _unit_color(sun.color)
    return GltfLight(color, math.pi * peak * sun.diffuse_intensity)


def point_from_gltf(light: GltfLight, name: str, position: Vec3,
                    reference: float = REFERENCE_DISTANCE) -> PointLight:
    """Matched at export's distance, match_distance(range): at 1 unit the window of a range <= 1 is 0 (black)."""
    constant = CORE_CONSTANT
    d = match_distance(light.range, reference)
    diffuse = light.intensity / math.pi * gltf_window(d, light.range) * (constant + d * d) / (d * d)
    return PointLight(name=name, color=light.color, ambient_intensity=0.0, diffuse_intensity=diffuse,
                      position=position, attenuation=Attenuation(constant, 0.0, 1.0), motion=None)


def sun_from_gltf(light: GltfLight, direction: Vec3) -> DirectionalLight:
    return DirectionalLight(color=light.color, ambient_intensity=0.0,
                            diffuse_intensity=light.intensity / math.pi, direction=direction)


def roughness_from_power(specular_power: float) -> float:
    """The glTF roughness closest to a Phong exponent p: (2 / (p + 2))^(1/4); 1 for p = 0."""
    return (2.0 / (max(specular_power, 0.0) + 2.0)) ** 0.25
