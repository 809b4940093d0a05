"""Shader sources: injected defines keep line numbers, includes name their file, reloads keep the last good."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from lighteditor.gpu.programs import ShaderError, ShaderLibrary, compile_program, load_source
from lighteditor.gpu.renderer import Renderer
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset, shaders_dir

pytestmark = pytest.mark.gl


@pytest.fixture
def shader_copy(tmp_path: Path) -> Path:
    shutil.copytree(shaders_dir(), tmp_path / "shaders")
    return tmp_path / "shaders"


def test_defines_go_after_the_version_line():
    text = load_source("lighting.fs", (("MAX_POINT_LIGHTS", "4"),)).text.splitlines()
    assert text[0] == "#version 330 core"
    assert text[1] == "#define MAX_POINT_LIGHTS 4"
    assert text[2] == "#line 2 0"


def test_an_error_names_the_file_and_its_line(renderer, shader_copy: Path):
    source = (shader_copy / "lighting.fs").read_text().splitlines()
    line = next(i for i, text in enumerate(source, start=1) if "FragColor = TextureLinear(" in text)
    source[line - 1] = source[line - 1].replace("TotalLight;", "TotalLight + undefined_thing;")
    (shader_copy / "lighting.fs").write_text("\n".join(source) + "\n")
    with pytest.raises(ShaderError) as caught:
        compile_program(renderer.ctx, "lighting.vs", "lighting.fs",
                        (("POINT_LIGHTS_IN_BLOCK", "1"), ("MAX_POINT_LIGHTS", "2"), ("ATTENUATION_FLOOR", "1e-6")),
                        ShaderLibrary(shader_copy))
    assert (caught.value.file, caught.value.line) == ("lighting.fs", line)
    assert caught.value.message.startswith(f"lighting.fs:{line}:") and "undefined_thing" in caught.value.message


def test_an_error_in_an_included_file_names_that_file(renderer, shader_copy: Path):
    (shader_copy / "helper.glsl").write_text("float Helper()\n{\n    return missing_value;\n}\n")
    (shader_copy / "probe.fs").write_text('#version 330 core\nout vec4 Colour;\n#include "helper.glsl"\n'
                                          "void main() { Colour = vec4(Helper()); }\n")
    with pytest.raises(ShaderError) as caught:
        compile_program(renderer.ctx, "lighting.vs", "probe.fs", (), ShaderLibrary(shader_copy))
    assert (caught.value.file, caught.value.line) == ("helper.glsl", 3)


def test_reload_swaps_programs_or_keeps_the_last_good(renderer, gl_context, shader_copy: Path):
    scene = load_preset(default_preset())
    scene = replace(scene, ground=replace(scene.ground, texture=None))
    own = Renderer(gl_context, shader_copy)
    try:
        before = own.render(scene, (64, 40), 1.0)
        fs = shader_copy / "lighting.fs"
        good = fs.read_text()
        fs.write_text(good.replace("* TotalLight;", "* TotalLight * 2.0 +;"))
        with pytest.raises(ShaderError):
            own.reload_shaders()
        assert np.array_equal(own.render(scene, (64, 40), 1.0), before)  # the last good program draws
        more = replace(scene, point_lights=[*scene.point_lights, scene.point_lights[0]])
        own.render(more, (64, 40), 1.0)  # a new light count needs a new program, compiled from the last good
        # sources, not the broken file
        fs.write_text(good.replace("* TotalLight;", "* TotalLight * 2.0;"))
        assert own.reload_shaders() >= 1
        after = own.render(scene, (64, 40), 1.0)
        lit = before > 2
        assert np.all(np.abs(after[lit].astype(int) - np.minimum(2 * before[lit].astype(int), 255)) <= 1)
    finally:
        own.release()
