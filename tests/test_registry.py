"""The method registry: one entry names a method, its settings, marker and menu; everything else reads it."""

from __future__ import annotations

import numpy as np
import pytest

import lighteditor
from lighteditor.bench.chart import marker_styles
from lighteditor.cli.commands import main
from lighteditor.gpu.method import Method
from lighteditor.gpu.options import RenderOptions
from lighteditor.gpu.registry import REGISTRY, MethodSpec, choice, menu_entries, method_spec, register
from lighteditor.scene.generate import light_field


def test_every_registered_method_loads_a_method_class_and_its_menu_parses_back():
    assert list(REGISTRY) == ["forward", "vertex", "culled", "deferred", "auto"]
    for spec in REGISTRY.values():
        assert issubclass(spec.load(), Method)
        assert spec.menu and spec.menu[0] == spec.name
        for entry in spec.menu:
            assert RenderOptions.parse(entry).label() == entry
    assert menu_entries() == tuple(e for spec in REGISTRY.values() for e in spec.menu)


def test_the_editors_menu_and_the_charts_shapes_come_from_the_registry():
    from lighteditor.editor.app import METHOD_CHOICES

    assert menu_entries() == METHOD_CHOICES
    styles = marker_styles(["forward", "culled", "culled:eps=0.02", "deferred"])
    assert [styles[m]["marker"] for m in ("forward", "culled", "deferred")] == ["o", "^", "D"]
    assert styles["culled"]["fillstyle"] != styles["culled:eps=0.02"]["fillstyle"]


@pytest.mark.parametrize(("text", "message"), [
    ("culled:eps=0.001,eps=0.5", "eps is given twice"),
    ("culled:tile=8,tile=8", "tile is given twice"),
    ("forward:camera_relative=false,camera_relative=true", "camera_relative is given twice"),
    ("culled:cells=4", "culled has no setting 'cells'"),
    ("deferred:normal=u8", "did you mean 'normals'?"),
    ("culld", "did you mean 'culled'?"),
    ("vertex:cells=0", "cells must be a whole number in 1..4096, got 0"),
    ("vertex:cells=2.5", "cells='2.5' is not a whole number"),
    ("culled:eps=nan", "eps must be a number in 0..1, got nan"),
    ("culled:budget=-1", "budget must be a number in 0..255, got -1"),
    ("culled:eps", "needs a value"),
    ("deferred:position=f64", "position must be one of f16, f32, depth"),
    ("forward:camera_relative=maybe", "is not true or false"),
    # Alternatives given together are refused, naming both: resolving them one way would be a silent guess.
    ("culled:budget=0.5,eps=0.1", "culled: budget and eps are alternatives: give one"),
    ("culled:eps=0.1,tile=8,budget=2", "culled: budget and eps are alternatives: give one"),
    ("deferred:budget=1,eps=0.01", "deferred: budget and eps are alternatives: give one"),
    ("vertex:max_error=1,cells=8", "vertex: max_error and cells are alternatives: give one"),
    ("vertex:cells=1,max_error=2", "vertex: max_error and cells are alternatives: give one"),
    ("vertex:max_error=0", "max_error must be a number > 0, got 0 (leave max_error out for the uniform cells mesh)"),
    ("vertex:max_error=-1", "max_error must be a number > 0"),
])
def test_bad_method_strings_are_refused_in_one_line(text, message, capsys):
    with pytest.raises(ValueError) as raised:
        RenderOptions.parse(text)
    assert message in str(raised.value) and "\n" not in str(raised.value)
    assert main(["render", "presets/tutorial20.json", "-o", "never.png", "--method", text]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_settings_read_as_attributes_and_are_checked_from_python():
    options = RenderOptions.of("culled", eps=0.01)
    assert (options.eps, options.tile, options.camera_relative) == (0.01, 16, True)
    assert options == RenderOptions.parse("culled:eps=0.01")
    assert options.with_settings(tile=8).label() == "culled:eps=0.01,tile=8"
    assert options.with_method("vertex") == RenderOptions.parse("vertex")
    with pytest.raises(AttributeError, match="no setting 'cells'"):
        _ = options.cells
    with pytest.raises(ValueError, match="tile must be"):
        RenderOptions.of("culled", tile=0)
    with pytest.raises(ValueError, match="eps must be"):
        RenderOptions.of("culled", eps="small")


def test_alternatives_are_refused_from_python_too_and_each_alone_is_fine():
    with pytest.raises(ValueError, match="culled: budget and eps are alternatives"):
        RenderOptions.of("culled", budget=0.5, eps=0.1)
    with pytest.raises(ValueError, match="deferred: budget and eps are alternatives"):
        RenderOptions.parse("deferred:eps=0.01").with_settings(budget=1.0)
    with pytest.raises(ValueError, match="max_error must be a number > 0"):
        RenderOptions.of("vertex", max_error=0)
    with pytest.raises(ValueError, match="vertex: max_error and cells"):
        RenderOptions.parse("vertex:cells=16").with_settings(max_error=1.0)
    assert RenderOptions.parse("culled:eps=0.01").with_settings(eps=0.02, tile=8).label() == "culled:eps=0.02,tile=8"
    assert RenderOptions.of("vertex", max_error=0.5).label() == "vertex:max_error=0.5"
    assert RenderOptions.parse("vertex").max_error == 0.0  # left out: the uniform mesh of `cells`
    for text in ("culled:budget=2", "culled:eps=0.01", "deferred:budget=0", "vertex:cells=16", "vertex:max_error=1"):
        assert RenderOptions.parse(text).label() == text


class HandOnMethod(Method):
    """A method added as a new module would add it: it hands the frame to forward with a chosen upload."""

    def draw(self, scene, frame, target, options) -> None:
        self.methods("forward").draw(scene, frame, target, RenderOptions.of("forward", upload=options.via))


@pytest.fixture
def hand_on_method():
    spec = register(MethodSpec("handon", HandOnMethod,
                               (choice("via", ("block", "texture"), "texture", "the upload forward uses"),),
                               marker="P", menu=("handon", "handon:via=block"), summary="a test method"))
    yield spec
    del REGISTRY[spec.name]


@pytest.mark.gl
def test_one_registry_entry_adds_a_method_everywhere(hand_on_method, renderer):
    scene = light_field(6, seed=2)
    size = (48, 30)
    for via in ("block", "texture"):
        expected = renderer.render(scene, size, 0.0, RenderOptions.parse(f"forward:upload={via}"))
        image = renderer.render(scene, size, 0.0, RenderOptions.parse(f"handon:via={via}"))
        assert np.array_equal(image, expected)
        assert np.array_equal(lighteditor.render(scene, size, method=f"handon:via={via}"), expected)
    assert "handon:via=block" in menu_entries()
    assert marker_styles(["handon"])["handon"]["marker"] == "P"
    assert method_spec("handon").setting("via").default == "texture"


def test_a_method_is_registered_once():
    with pytest.raises(ValueError, match="registered twice"):
        register(REGISTRY["forward"])
