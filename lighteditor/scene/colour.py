"""Colour as lighting people give it: a colour temperature in kelvin, a hex code, an intensity (no GL, no UI).

Kelvin: the colour of a black body at that temperature, Planck's law summed against the CIE 1931 2-degree
colour-matching functions every 5 nm from 360 to 830 nm (CIE 15:2004, section 7), giving its chromaticity on
the Planckian locus; that chromaticity in the sRGB primaries with the D65 white (IEC 61966-2-1), scaled so the
largest channel is 1 (the light's strength stays in its intensities). The reddest temperatures lie a little
outside sRGB's gamut: the negative channel is cut to 0.

Hex: `#rrggbb` holds the preset's own numbers times 255, with no transfer curve, because the tutorial writes its
result to an 8-bit target without gamma: a light of colour c shows as c * 255, and so does ImGui's colour picker.

The intensity of a colour is its largest channel; setting it scales all three alike, so the hue stays.
"""

from __future__ import annotations

import math
import re

import numpy as np

from lighteditor.scene.cie1931 import CMF_1931_2DEG, FIRST_NM, STEP_NM

Vec3 = tuple[float, float, float]

KELVIN_MIN, KELVIN_MAX = 1000.0, 40000.0
SECOND_RADIATION_CONSTANT = 1.4388e-2  # c2 = h c / k in metre-kelvin (CODATA, as CIE 15:2004 uses)

# XYZ -> linear sRGB (IEC 61966-2-1:1999, D65 white).
XYZ_TO_SRGB = np.array([[3.2406, -1.5372, -0.4986],
                        [-0.9689, 1.8758, 0.0415],
                        [0.0557, -0.2040, 1.0570]])

_CMF = np.asarray(CMF_1931_2DEG, dtype=np.float64)
_WAVELENGTHS_M = (FIRST_NM + STEP_NM * np.arange(len(_CMF))) * 1e-9
_HEX = re.compile(r"#?([0-9a-fA-F]{6}|[0-9a-fA-F]{3})")


def planck_xyz(kelvin: float, c2: float = SECOND_RADIATION_CONSTANT) -> np.ndarray:
    """CIE XYZ of a black body at `kelvin`, scaled to Y = 1 (the spectral radiance's constant factor cancels)."""
    with np.errstate(over="ignore"):  # exp overflows to inf in the far blue at low temperatures: radiance 0
        radiance = 1.0 / (_WAVELENGTHS_M ** 5 * np.expm1(c2 / (_WAVELENGTHS_M * kelvin)))
    xyz = radiance @ _CMF
    return xyz / xyz[1]


def planck_xy(kelvin: float, c2: float = SECOND_RADIATION_CONSTANT) -> tuple[float, float]:
    """Chromaticity (x, y) of the Planckian locus at `kelvin`."""
    xyz = planck_xyz(kelvin, c2)
    total = xyz.sum()
    return float(xyz[0] / total), float(xyz[1] / total)


def kelvin_to_rgb(kelvin: float) -> Vec3:
    """Linear sRGB of a black body at `kelvin` (1000 to 40000 K), largest channel 1.

    Raises ValueError outside that range or for a value that is not finite.
    """
    if not math.isfinite(kelvin) or not KELVIN_MIN <= kelvin <= KELVIN_MAX:
        raise ValueError(f"colour temperature must be {KELVIN_MIN:g} to {KELVIN_MAX:g} K, got {kelvin:g}")
    rgb = np.maximum(XYZ_TO_SRGB @ planck_xyz(kelvin), 0.0)
    rgb /= rgb.max()
    return (float(rgb[0]), float(rgb[1]), float(rgb[2]))


def parse_hex(text: str) -> Vec3:
    """`#rrggbb` or CSS's short `#rgb` (the # optional, any case) to the colour whose channels are those
    bytes / 255.

    Raises ValueError naming what was wrong.
    """
    match = _HEX.fullmatch(text.strip())
    if match is None:
        if re.fullmatch(r"#?[0-9a-fA-F]{8}", text.strip()):
            raise ValueError(f"{text.strip()} has an alpha byte: a light's colour is #rrggbb, it has no alpha")
        raise ValueError(f"a hex colour is #rrggbb or #rgb (hex digits 0-9, a-f), got {text.strip()[:40]!r}")
    digits = match.group(1)
    if len(digits) == 3:
        digits = "".join(d * 2 for d in digits)
    return tuple(int(digits[i:i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


def to_hex(color: Vec3) -> str:
    """`#rrggbb` of a colour; channels beyond 0..1 are clamped (hex cannot say 'brighter than white'), and
    a NaN channel shows as 00 (no colour the editor keeps holds one: this only keeps drawing alive)."""
    return "#" + "".join(f"{round(min(max(c, 0.0), 1.0) * 255) if c == c else 0:02x}" for c in color)


def intensity(color: Vec3) -> float:
    """A colour's intensity: its largest channel."""
    return max(color)


def with_intensity(color: Vec3, value: float) -> Vec3:
    """The colour scaled so that its largest channel is `value` (>= 0): same hue, same saturation.

    Black has no hue to keep: it becomes grey of that intensity.
    """
    value = max(0.0, value)
    peak = intensity(color)
    if peak <= 0.0:
        return (value, value, value)
    return (color[0] * value / peak, color[1] * value / peak, color[2] * value / peak)
