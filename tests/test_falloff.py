"""The attenuation maths that the shader, culling, the plot and the reference share."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from lighteditor.scene.falloff import (
    ATTENUATION_FLOOR,
    RANGE_TABLE,
    attenuation_factor,
    attenuation_for_range,
    effective_radius,
    intensity_at,
    light_radius,
)
from lighteditor.scene.model import Attenuation, Material, PointLight


def test_radius_solves_the_quadratic():
    for kc, kl, ke in [(1, 0.1, 0), (1, 0.35, 0.44), (0.5, 0, 2), (1, 0.007, 0.0002), (2, 1, 1)]:
        r = float(effective_radius(1.0, kc, kl, ke, 1 / 255))
        assert kc + kl * r + ke * r * r == pytest.approx(255.0, rel=1e-12)


def test_radius_with_exp_zero_is_linear():
    assert float(effective_radius(1.0, 1.0, 0.1, 0.0, 1 / 256)) == pytest.approx((256 - 1) / 0.1)


def test_radius_stays_accurate_where_the_textbook_formula_cancels():
    # exp tiny, linear large: (-Kl + sqrt(Kl^2 + 4 Ke c)) / (2 Ke) loses every digit here.
    kc, kl, ke, t = 1.0, 1.0, 1e-18, 1 / 255
    c = 1 / t - kc
    stable = float(effective_radius(1.0, kc, kl, ke, t))
    textbook = (-kl + math.sqrt(kl * kl + 4 * ke * c)) / (2 * ke)
    assert stable == pytest.approx(c / kl, rel=1e-12)
    assert abs(textbook - c / kl) > 1.0  # the cancellation the stable root avoids


def test_radius_edge_cases():
    assert float(effective_radius(0.001, 1.0, 0.1, 0.0, 1 / 255)) == 0.0  # never reaches the threshold
    assert math.isinf(float(effective_radius(1.0, 1.0, 0.0, 0.0, 1 / 255)))  # never falls off
    radii = effective_radius(np.array([1.0, 0.0, 2.0]), 1.0, np.array([0.1, 0.1, 0.0]), 0.0, 0.5)
    assert radii.tolist() == [10.0, 0.0, math.inf]


def test_the_tutorial_light_reaches_one_256th_at_about_1270_units():
    light = PointLight(color=(1, 0.5, 0), ambient_intensity=0, diffuse_intensity=0.5,
                       attenuation=Attenuation(1, 0.1, 0))
    assert light_radius(light, Material(0, 0), 1 / 256) == pytest.approx(1270, abs=1)
    assert float(intensity_at(light, Material(0, 0), 1270.0)) == pytest.approx(1 / 256, rel=1e-3)


def test_range_helper_is_exact_on_the_table_rows():
    for light_range, kc, kl, ke in RANGE_TABLE:
        att = attenuation_for_range(light_range)
        assert (att.constant, att.linear, att.exp) == pytest.approx((kc, kl, ke), rel=1e-9)


def test_range_helper_is_monotonic_and_extrapolates():
    ranges = np.geomspace(1, 10000, 60)
    linear = [attenuation_for_range(r).linear for r in ranges]
    exp = [attenuation_for_range(r).exp for r in ranges]
    assert all(a > b for a, b in itertools.pairwise(linear))
    assert all(a > b for a, b in itertools.pairwise(exp))
    # At the range itself about 1.2% of the light is left, as the table says.
    for r in (7, 50, 3250, 10000, 3):
        att = attenuation_for_range(r)
        left = 1 / float(attenuation_factor(att.constant, att.linear, att.exp, r))
        assert 0.005 < left < 0.03
    with pytest.raises(ValueError):
        attenuation_for_range(0)


def test_attenuation_is_floored():
    assert float(attenuation_factor(0.0, 0.1, 0.0, 0.0)) == ATTENUATION_FLOOR
    assert float(attenuation_factor(1.0, 0.1, 0.0, 10.0)) == 2.0
