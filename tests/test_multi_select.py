"""Spreading one light's edit over a selection, and the list's name groups (no window)."""

from __future__ import annotations

import pytest

from lighteditor.editor.multi_select import matching, name_prefix, spread_edit
from lighteditor.scene.model import Attenuation, Motion, PointLight


def test_name_prefix_groups_by_the_name_without_its_numbers():
    assert [name_prefix(n) for n in ("grid 0-1", "grid 7-7", "torch 3", "key", "fill_2", "42")] == \
        ["grid", "grid", "torch", "key", "fill", "42"]
    names = ["grid 0-0", "grid 0-1", "torch 1", "grid 1-0"]
    assert matching(names, "", "grid") == [0, 1, 3]
    assert matching(names, "1", "") == [1, 2, 3]
    assert matching(names, "GRID 1", "grid") == [3]


def test_intensities_scale_positions_move_and_the_rest_is_set():
    before = PointLight("a", diffuse_intensity=0.5, ambient_intensity=0.0, position=(1.0, 1.0, 1.0),
                        attenuation=Attenuation(1.0, 0.1, 0.0))
    after = PointLight("renamed", diffuse_intensity=1.0, ambient_intensity=0.2, position=(2.0, 1.0, 0.0),
                       attenuation=Attenuation(1.0, 0.1, 0.3), color=(0.0, 0.5, 1.0))
    other = PointLight("b", diffuse_intensity=0.3, ambient_intensity=0.1, position=(5.0, 2.0, 5.0),
                       attenuation=Attenuation(2.0, 0.5, 0.0), motion=Motion())
    [other] = spread_edit(before, after, [other])
    assert other.name == "b"
    assert other.diffuse_intensity == pytest.approx(0.6)  # times 2, as the edited light
    assert other.ambient_intensity == pytest.approx(0.2)  # from 0 no factor exists: the new value
    assert other.position == pytest.approx((6.0, 2.0, 4.0))
    assert (other.attenuation.constant, other.attenuation.linear, other.attenuation.exp) == (2.0, 0.5, 0.3)
    assert other.color == (0.0, 0.5, 1.0) and other.motion == Motion()
