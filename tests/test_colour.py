"""Colour temperature, hex and intensity (lighteditor.scene.colour) against published values."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from lighteditor.scene.colour import (
    kelvin_to_rgb,
    parse_hex,
    planck_xy,
    to_hex,
    with_intensity,
)


def kim_xy(kelvin: float) -> tuple[float, float]:
    """The Planckian locus by Kim et al.'s cubic spline, valid 1667 to 25000 K (Kim, Kim, Lee, Chang, "Design of
    advanced color temperature control system for HDTV applications", J. Korean Phys. Soc. 41(6), 2002; the
    coefficients as reproduced in the Wikipedia article "Planckian locus")."""
    t = kelvin
    if t <= 4000:
        x = -0.2661239e9 / t**3 - 0.2343589e6 / t**2 + 0.8776956e3 / t + 0.179910
    else:
        x = -3.0258469e9 / t**3 + 2.1070379e6 / t**2 + 0.2226347e3 / t + 0.240390
    if t <= 2222:
        y = -1.1063814 * x**3 - 1.34811020 * x**2 + 2.18555832 * x - 0.20219683
    elif t <= 4000:
        y = -0.9549476 * x**3 - 1.37418593 * x**2 + 2.09137015 * x - 0.16748867
    else:
        y = 3.0817580 * x**3 - 5.87338670 * x**2 + 3.75112997 * x - 0.37001483
    return x, y


def test_illuminant_a_is_the_cie_published_chromaticity():
    # CIE 15:2004 Table T.3: illuminant A, 2-degree observer, x = 0.44757, y = 0.40745. A is defined as a black
    # body at 2848 K with the old c2 = 1.435e-2 m K, the same spectrum as 2856 K with today's 1.4388e-2.
    for xy in (planck_xy(2848.0, c2=1.435e-2), planck_xy(2856.0)):
        assert xy == pytest.approx((0.44757, 0.40745), abs=1e-4)


@pytest.mark.parametrize("kelvin", [1667, 2000, 2222, 2700, 3200, 4000, 5000, 6504, 9300, 15000, 25000])
def test_the_locus_agrees_with_kim_et_al_cubic_spline(kelvin):
    assert planck_xy(kelvin) == pytest.approx(kim_xy(kelvin), abs=1e-3)


def test_kelvin_in_srgb_warm_to_cold():
    warm, candle, daylight, sky = (kelvin_to_rgb(k) for k in (1000.0, 1900.0, 6504.0, 40000.0))
    for rgb in (warm, candle, daylight, sky):
        assert max(rgb) == pytest.approx(1.0) and min(rgb) >= 0.0
    assert warm[0] == 1.0 and warm[1] < 0.05 and warm[2] == 0.0  # deep red, just outside the gamut: blue cut
    assert candle[0] > candle[1] > candle[2]
    assert min(daylight) > 0.94  # a black body at 6504 K is close to (not exactly) sRGB's D65 white
    assert sky[2] == 1.0 and sky[0] < sky[1] < 1.0  # the bluest end
    blues = [kelvin_to_rgb(k)[2] for k in np.linspace(1000, 6500, 30)]
    assert all(b >= a for a, b in itertools.pairwise(blues))  # blue only grows as it gets hotter


@pytest.mark.parametrize("bad", [999.0, 40001.0, math.nan, math.inf, -5000.0])
def test_kelvin_outside_the_range_is_refused(bad):
    with pytest.raises(ValueError, match="1000 to 40000 K"):
        kelvin_to_rgb(bad)


def test_hex_round_trip_and_errors():
    assert parse_hex("#ff8000") == pytest.approx((1.0, 128 / 255, 0.0))
    assert parse_hex("FF8000") == parse_hex("#ff8000")
    assert to_hex((1.0, 128 / 255, 0.0)) == "#ff8000"
    assert to_hex((2.0, -1.0, 0.5)) == "#ff0080"  # clamped: hex cannot say brighter than white
    for bad in ("#ff80", "#gg8000", "ff80001", ""):
        with pytest.raises(ValueError, match="#rrggbb"):
            parse_hex(bad)


def test_intensity_keeps_the_hue():
    colour = (1.0, 0.5, 0.25)
    brighter = with_intensity(colour, 3.0)
    assert brighter == pytest.approx((3.0, 1.5, 0.75))
    assert with_intensity(brighter, 1.0) == pytest.approx(colour)
    assert with_intensity((0.0, 0.0, 0.0), 0.5) == (0.5, 0.5, 0.5)
    assert with_intensity(colour, -1.0) == (0.0, 0.0, 0.0)
