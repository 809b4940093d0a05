"""Attenuation maths, written once: shader uploads, culling, the falloff plot and the reference use it.

A point light's contribution is divided by constant + linear*d + exp*d^2 (the tutorial's names).
Functions take floats or numpy arrays alike.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from lighteditor.scene.model import Attenuation, Material, PointLight

ATTENUATION_FLOOR = 1e-6
"""Smallest divisor used by the shader and the reference.

The tutorial divides by zero when constant = 0 and a pixel sits on the light; presets reject that,
but scenes built in code may hold it, and the result must stay finite.
"""

STEP_8BIT = 1.0 / 255.0
VISIBLE_SHARE = 0.1
"""A tenth of a light's value at the light: about where its pool of light is seen to end (share_radius)."""
CULL_THRESHOLD = 1.0 / 512.0
"""Default eps for light culling: half an 8-bit step."""

# The Ogre / LearnOpenGL table: range -> (constant, linear, exp); about 1.2% of the light is left at range.
RANGE_TABLE: tuple[tuple[float, float, float, float], ...] = (
    (7, 1.0, 0.7, 1.8),
    (13, 1.0, 0.35, 0.44),
    (20, 1.0, 0.22, 0.20),
    (32, 1.0, 0.14, 0.07),
    (50, 1.0, 0.09, 0.032),
    (65, 1.0, 0.07, 0.017),
    (100, 1.0, 0.045, 0.0075),
    (160, 1.0, 0.027, 0.0028),
    (200, 1.0, 0.022, 0.0019),
    (325, 1.0, 0.014, 0.0007),
    (600, 1.0, 0.007, 0.0002),
    (3250, 1.0, 0.0014, 0.000007),
)


def attenuation_factor(constant: ArrayLike, linear: ArrayLike, exp: ArrayLike,
                       distance: ArrayLike) -> np.ndarray:
    """constant + linear*d + exp*d^2, floored at ATTENUATION_FLOOR (the shader does the same)."""
    d = np.asarray(distance, dtype=np.float64)
    return np.maximum(attenuation_polynomial(np.asarray(constant), np.asarray(linear), np.asarray(exp), d),
                      ATTENUATION_FLOOR)


def attenuation_polynomial(constant: ArrayLike, linear: ArrayLike, exp: ArrayLike, distance: ArrayLike) -> ArrayLike:
    """constant + linear*d + exp*d^2 in plain arithmetic: numpy calls it on arrays, budget_kernel compiles it."""
    return constant + linear * distance + exp * distance * distance


def peak_intensity(max_channel: ArrayLike, ambient: ArrayLike, diffuse: ArrayLike,
                   specular_intensity: ArrayLike) -> np.ndarray:
    """Largest contribution of one channel before attenuation: max(C) * (Ka + Kd + Ks).
    The texture, the diffuse factor and the specular factor are all at most 1.
    """
    return np.asarray(max_channel) * lit_sum(np.asarray(ambient), np.asarray(diffuse), 1.0,
                                             np.asarray(specular_intensity), 1.0)


def lit_sum(ambient: ArrayLike, diffuse: ArrayLike, diffuse_factor: ArrayLike, specular: ArrayLike,
            specular_factor: ArrayLike) -> ArrayLike:
    """Ka + Kd * diffuse factor + Ks * specular factor (per unit of colour, before the attenuation): the light's
    terms as lighting.fs adds them. Plain arithmetic: numpy calls it on arrays, budget_kernel compiles it."""
    return ambient + diffuse * diffuse_factor + specular * specular_factor


def light_peak(light: PointLight, material: Material) -> float:
    return float(peak_intensity(max(light.color), light.ambient_intensity, light.diffuse_intensity,
                                material.specular_intensity))


def intensity_at(light: PointLight, material: Material, distance: ArrayLike) -> np.ndarray:
    """Upper bound of the light's largest channel at a distance (what the falloff plot shows)."""
    a = light.attenuation
    return light_peak(light, material) / attenuation_factor(a.constant, a.linear, a.exp, distance)


def effective_radius(intensity: ArrayLike, constant: ArrayLike, linear: ArrayLike, exp: ArrayLike,
                     threshold: float) -> np.ndarray:
    """Distance beyond which intensity / attenuation stays below threshold.

    Solves exp*d^2 + linear*d + (constant - I/t) = 0 with the stable root 2c / (linear + sqrt(linear^2
    + 4*exp*c)), c = I/t - constant, which stays right when exp = 0. 0 where the light never exceeds t;
    inf where it never falls below it (linear = exp = 0).
    """
    i = np.asarray(intensity, dtype=np.float64)
    kc, kl, ke = (np.asarray(v, dtype=np.float64) for v in (constant, linear, exp))
    c = i / threshold - kc
    c_pos = np.maximum(c, 0.0)
    denominator = kl + np.sqrt(kl * kl + 4.0 * ke * c_pos)
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(denominator > 0.0, 2.0 * c_pos / denominator, np.inf)
    return np.where(c > 0.0, radius, 0.0)


def light_radius(light: PointLight, material: Material, threshold: float) -> float:
    a = light.attenuation
    return float(effective_radius(light_peak(light, material), a.constant, a.linear, a.exp, threshold))


def share_radius(light: PointLight, material: Material, share: float) -> float:
    """Distance where the light falls to `share` of its value at the light itself (d = 0, divided by the
    constant alone): where the pool a user sees ends (share 0.1), well inside the 1/255 reach."""
    a = light.attenuation
    at_light = light_peak(light, material) / max(a.constant, ATTENUATION_FLOOR)
    if not at_light > 0.0:
        return 0.0
    return light_radius(light, material, share * at_light)


def attenuation_for_range(light_range: float) -> Attenuation:
    """Constant/linear/exp for a light that should fade out at about `light_range` units.

    Exact at the table's rows, log-log interpolated between them; outside the table the rows' own trend
    (linear = 4.5/R, exp = 75/R^2) is scaled to meet the nearest row.
    """
    if not light_range > 0.0 or not math.isfinite(light_range):
        raise ValueError(f"range must be a positive number, got {light_range}")
    ranges = np.log([row[0] for row in RANGE_TABLE])
    r = math.log(light_range)
    linear = _loglog(r, ranges, [row[2] for row in RANGE_TABLE], slope=-1.0)
    exp = _loglog(r, ranges, [row[3] for row in RANGE_TABLE], slope=-2.0)
    return Attenuation(constant=1.0, linear=linear, exp=exp)


def _loglog(r: float, ranges: np.ndarray, values: list[float], slope: float) -> float:
    logs = np.log(values)
    if r <= ranges[0]:
        return float(math.exp(logs[0] + slope * (r - ranges[0])))
    if r >= ranges[-1]:
        return float(math.exp(logs[-1] + slope * (r - ranges[-1])))
    return float(math.exp(np.interp(r, ranges, logs)))
