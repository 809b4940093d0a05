"""The web page's GLSL ES 3.00 is the desktop shader transformed at export time: it cannot drift from shaders/."""

from __future__ import annotations

import difflib
import json
import re
import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from scene_edits import with_light

from lighteditor.gpu.uniforms import COMMON_DEFINES
from lighteditor.interop import web_shaders
from lighteditor.interop.html_export import html_page, page_data, script_json
from lighteditor.interop.web_shaders import ShaderTransformError, expand_includes, to_gles
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir, shaders_dir

SNIPPET = (Path(web_shaders.__file__).parent / "web" / "ground_point.glsl").read_text().rstrip().splitlines()


def desktop_lines(name: str) -> list[str]:
    """The desktop program's text as the GL driver gets it (programs.load_source), less its #line directives."""
    from lighteditor.gpu.programs import load_source

    text = load_source(name, COMMON_DEFINES).text
    return [line for line in text.splitlines() if not line.lstrip().startswith("#line")]


@pytest.mark.parametrize("name", [web_shaders.VERTEX, web_shaders.FRAGMENT])
def test_the_web_shader_differs_from_the_desktop_one_only_as_documented(name: str):
    """Every line that differs is one of web_shaders.py's listed changes; everything else is the desktop's."""
    key = "vertex" if name == web_shaders.VERTEX else "fragment"
    web = web_shaders.web_shaders()[key].splitlines()
    desktop = desktop_lines(name)
    if key == "vertex":  # the desktop vertex program gets forward's defines too; the vertex shader reads none
        desktop = [line for line in desktop if not line.startswith("#define")]
    removed, added = [], []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, desktop, web, autojunk=False).get_opcodes():
        if tag != "equal":
            removed += desktop[i1:i2]
            added += web[j1:j2]
    allowed_added = {*web_shaders.PRECISION, web_shaders.ES_VERSION}
    if key == "fragment":
        allowed_added |= {"vec2 TexCoord0;", "vec3 WorldPos0;", "    GroundPoint();", "", *SNIPPET}
    # ES has no implicit int -> float: the only rewritten statements are comparisons of a float with 0
    floats = [line for line in added if line not in allowed_added]
    assert [re.sub(r"(\w) > 0\.0", r"\1 > 0", line) for line in floats] \
        == [line for line in removed if line.startswith(" ")], (removed, added)
    assert {line for line in removed if not line.startswith(" ")} <= {
        "#version 330 core", "in vec2 TexCoord0;", "in vec3 WorldPos0;"}
    if key == "fragment":
        assert len(floats) == 2 and all("Factor > 0.0" in line for line in floats)
        assert "FragColor = TextureLinear(gSampler, TexCoord0.xy) * TotalLight;" in "\n".join(web)


def test_an_edit_of_the_shaders_folder_reaches_the_next_page(tmp_path: Path):
    shaders = tmp_path / "shaders"
    shutil.copytree(shaders_dir(), shaders)
    lighting = shaders / "lighting.fs"
    lighting.write_text(lighting.read_text().replace("Light.Atten.Exp * Distance * Distance;",
                                                     "Light.Atten.Exp * Distance * Distance * 1.5;"))
    linear = shaders / "texture_linear.glsl"  # the included file too
    linear.write_text(linear.read_text().replace("return mix(Top, Bottom, Weight.y);",
                                                 "return mix(Top, Bottom, Weight.y) * 0.5;"))
    scene = load_preset(presets_dir() / "tutorial20.json")
    fragment = page_data(scene, shader_dir=shaders)["shaders"]["fragment"]
    assert "Distance * Distance * 1.5;" in fragment and "Weight.y) * 0.5;" in fragment
    assert "* 1.5;" not in page_data(scene)["shaders"]["fragment"]


def test_forward_common_defines_are_the_pages():
    assert web_shaders.DEFINES == COMMON_DEFINES


def test_a_shader_the_transform_cannot_carry_is_refused(tmp_path: Path):
    (tmp_path / "a.fs").write_text('#version 330 core\n#include "b.glsl"\n')
    (tmp_path / "b.glsl").write_text('#include "a.fs"\n')
    with pytest.raises(ShaderTransformError, match="includes itself"):
        expand_includes("a.fs", tmp_path)
    with pytest.raises(ShaderTransformError, match="#version 330"):
        to_gles("#version 450\nvoid main() {}\n")
    with pytest.raises(ShaderTransformError, match="TexCoord0"):
        web_shaders.with_ground_point(to_gles("#version 330 core\nvoid main()\n{\n}\n"), "")


def test_to_gles_makes_float_comparisons_float_and_leaves_ints():
    text = to_gles("#version 330 core\nfloat a = 1.0;\nint k = 2;\nbool x = a > 0 && k > 0 && 1 <= a && a == 2;\n")
    assert "bool x = a > 0.0 && k > 0 && 1.0 <= a && a == 2.0;" in text
    assert text.startswith("#version 300 es\nprecision highp float;")


HOSTILE = ["</script><script>alert(1)</script>", "<!--", "]]>", "\u2028\u2029", "lone \ud800", "nul \0",
           "\\\"'`${x}", "&amp;"]


def test_the_embedded_json_is_inert_in_a_script_element_and_reads_back_the_same():
    text = script_json({"names": HOSTILE})
    assert text.isascii() and not set(text) & set("<>&")
    assert json.loads(text) == {"names": HOSTILE}


def test_the_page_holds_no_preset_text_outside_its_data_block():
    scene = load_preset(presets_dir() / "tutorial20.json")
    scene = with_light(replace(scene, name=HOSTILE[0]), 0, name="<img src=x onerror=alert(1)>")
    page = html_page(scene)
    assert "<img" not in page and "alert(1)</script>" not in page
    assert page.count("<script") == 2 and page.count("</script>") == 2
