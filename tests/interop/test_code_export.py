"""Code for the tutorial: the C++ compiled with g++ against the tutorial's structs and run; the GLSL compiled on
the GL driver and read back through transform feedback. Every printed value is compared with the preset."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scene_edits import with_light

from lighteditor.interop.code_export import cpp_code, float_literal, glsl_code
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import presets_dir, shaders_dir

PRESETS = sorted(p for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json"))
AWKWARD = "awkward-names"  # a scene whose names would break a // comment if written as typed


def awkward_names() -> Scene:
    """tutorial20 named with a trailing backslash (it spliced the next line into the comment: the light went black),
    a line break (it ended the comment) and non-ASCII (GLSL takes only ASCII)."""
    scene = replace(load_preset(presets_dir() / "tutorial20.json"), name="C:\\lights\\")
    scene = with_light(scene, 0, name="C:\\lights\\")
    return with_light(scene, 1, name="deux\nlignes, lumière */")


def scene_for(preset: Path | str) -> Scene:
    return awkward_names() if preset == AWKWARD else load_preset(preset)
SCALES = (0.0, 0.0057 * 100, 3.1, 17.0)  # m_scale after 0, 100, ... frames

# tutorial 20's math_3d.h and lighting_technique.h, as far as the lights go: the fields, types and names
TUTORIAL_HEADER = """
#include <cmath>
struct Vector3f
{
    float x;
    float y;
    float z;
    Vector3f() {}
    Vector3f(float _x, float _y, float _z) { x = _x; y = _y; z = _z; }
};
struct BaseLight
{
    Vector3f Color;
    float AmbientIntensity;
    float DiffuseIntensity;
    BaseLight() { Color = Vector3f(0.0f, 0.0f, 0.0f); AmbientIntensity = 0.0f; DiffuseIntensity = 0.0f; }
};
struct DirectionalLight : public BaseLight
{
    Vector3f Direction;
    DirectionalLight() { Direction = Vector3f(0.0f, 0.0f, 0.0f); }
};
struct PointLight : public BaseLight
{
    Vector3f Position;
    struct
    {
        float Constant;
        float Linear;
        float Exp;
    } Attenuation;
    PointLight()
    {
        Position = Vector3f(0.0f, 0.0f, 0.0f);
        Attenuation.Constant = 1.0f;
        Attenuation.Linear = 0.0f;
        Attenuation.Exp = 0.0f;
    }
};
struct LightingTechnique
{
    static const unsigned int MAX_POINT_LIGHTS = MAX_LIGHTS;  // the tutorial's 2, or raised as the code asks
};
"""

PRINTER = """
#include <cstdio>
static void put(const char* key, float v) { std::printf("%s %.9g\\n", key, v); }
static void put(const char* key, const Vector3f& v) { std::printf("%s %.9g %.9g %.9g\\n", key, v.x, v.y, v.z); }
"""


def expected_values(scene: Scene, prefix: str) -> dict[str, list[float]]:
    """What the tutorial's variables must hold: the preset with x mirrored about the ground's centre."""
    cx = scene.ground.origin[0] + scene.ground.size[0] / 2
    sun, cam, material = scene.sun, scene.camera, scene.material
    view = np.subtract(cam.target, cam.position)
    view /= np.linalg.norm(view)
    out = {"sun.Color": list(sun.color), "sun.AmbientIntensity": [sun.ambient_intensity],
           "sun.DiffuseIntensity": [sun.diffuse_intensity],
           "sun.Direction": [-sun.direction[0], sun.direction[1], sun.direction[2]],
           "CameraPos": [2 * cx - cam.position[0], cam.position[1], cam.position[2]],
           "CameraTarget": [-view[0], view[1], view[2]], "CameraUp": [-cam.up[0], cam.up[1], cam.up[2]],
           "FieldOfView": [cam.fov_y], "ZNear": [cam.near], "ZFar": [cam.far],
           "MatSpecularIntensity": [material.specular_intensity], "MatSpecularPower": [material.specular_power],
           "NUM_POINT_LIGHTS": [sum(light.enabled for light in scene.point_lights)]}
    lights = [light for light in scene.point_lights if light.enabled]
    for s, scale in enumerate(SCALES):
        for i, light in enumerate(lights):
            p = light.position_at(scale / 0.342)  # m_scale grows 0.342 per second
            key = f"pl{s}[{i}]"
            out[f"{key}.Position"] = [2 * cx - p[0], p[1], p[2]]
            if s == 0:
                out[f"{key}.Color"] = list(light.color)
                out[f"{key}.AmbientIntensity"] = [light.ambient_intensity]
                out[f"{key}.DiffuseIntensity"] = [light.diffuse_intensity]
                a = light.attenuation
                out[f"{key}.Attenuation"] = [a.constant, a.linear, a.exp]
    return {f"{prefix}{k}": v for k, v in out.items()}


def cpp_main(namespaces: list[tuple[str, Scene]]) -> str:
    body = []
    for ns, scene in namespaces:
        count = sum(light.enabled for light in scene.point_lights)
        body += [f"{{ using namespace {ns}; DirectionalLight sun; SetDirectionalLight(sun);",
                 f'put("{ns}.sun.Color", sun.Color); put("{ns}.sun.AmbientIntensity", sun.AmbientIntensity);',
                 f'put("{ns}.sun.DiffuseIntensity", sun.DiffuseIntensity); put("{ns}.sun.Direction", sun.Direction);',
                 *[f'put("{ns}.{name}", {name});' for name in
                   ("CameraPos", "CameraTarget", "CameraUp", "FieldOfView", "ZNear", "ZFar",
                    "MatSpecularIntensity", "MatSpecularPower")],
                 f'put("{ns}.NUM_POINT_LIGHTS", (float)NUM_POINT_LIGHTS);']
        for s, scale in enumerate(SCALES):
            body.append(f"{{ PointLight pl[{max(count, 1)}]; SetPointLights(pl, {float_literal(scale)});")
            for i in range(count):
                key = f"{ns}.pl{s}[{i}]"
                body.append(f'put("{key}.Position", pl[{i}].Position);')
                if s == 0:
                    body += [f'put("{key}.Color", pl[{i}].Color);',
                             f'put("{key}.AmbientIntensity", pl[{i}].AmbientIntensity);',
                             f'put("{key}.DiffuseIntensity", pl[{i}].DiffuseIntensity);',
                             f'std::printf("{key}.Attenuation %.9g %.9g %.9g\\n", pl[{i}].Attenuation.Constant, '
                             f'pl[{i}].Attenuation.Linear, pl[{i}].Attenuation.Exp);']
            body.append("}")
        body.append("}")
    return "int main()\n{\n" + "\n".join(body) + "\nreturn 0;\n}\n"


def parse_printed(text: str) -> dict[str, list[float]]:
    out = {}
    for line in text.splitlines():
        key, *values = line.split()
        out[key] = [float(v) for v in values]
    return out


def assert_same(printed: dict[str, list[float]], expected: dict[str, list[float]]) -> None:
    assert printed.keys() == expected.keys()
    for key, want in expected.items():
        # float32 values; positions go through cosf of a float argument
        assert printed[key] == pytest.approx(want, rel=2e-6, abs=2e-5), key


def test_cpp_compiles_against_the_tutorials_structs_and_holds_every_value(tmp_path: Path):
    compiler = shutil.which("g++")
    assert compiler, "g++ is needed for this test (Debian: apt-get install g++); scripts/test checks for it"
    scenes = [(f"preset{i}", scene_for(path)) for i, path in enumerate([*PRESETS, AWKWARD])]
    source = [TUTORIAL_HEADER, PRINTER]
    for ns, scene in scenes:
        source += [f"namespace {ns} {{", cpp_code(scene), "}"]
    source.append(cpp_main(scenes))
    (tmp_path / "lights.cpp").write_text("\n".join(source))
    most = max(sum(light.enabled for light in scene.point_lights) for _, scene in scenes)
    build = _compile(tmp_path / "lights.cpp", most)  # MAX_POINT_LIGHTS raised as the code asks
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(tmp_path / "lights")], capture_output=True, text=True, timeout=60, check=True)
    expected = {}
    for ns, scene in scenes:
        expected.update(expected_values(scene, f"{ns}."))
    assert_same(parse_printed(run.stdout), expected)


def _compile(source: Path, max_lights: int) -> subprocess.CompletedProcess:
    compiler = shutil.which("g++")
    assert compiler, "g++ is needed for this test (Debian: apt-get install g++); scripts/test checks for it"
    flags = ["-std=c++11", "-Wall", "-Wextra", "-pedantic", "-Werror", f"-DMAX_LIGHTS={max_lights}"]
    return subprocess.run([compiler, *flags, "-o", str(source.with_suffix("")), str(source)],
                          capture_output=True, text=True, timeout=300)


def test_more_lights_than_the_tutorials_two_do_not_build_until_max_point_lights_is_raised(tmp_path: Path):
    scene = load_preset(presets_dir() / "studio.json")
    lit = sum(light.enabled for light in scene.point_lights)
    assert lit > 2
    code = cpp_code(scene)
    assert f"set MAX_POINT_LIGHTS = {lit} in lighting_technique.h and in lighting.fs" in code
    source = tmp_path / "studio.cpp"
    source.write_text("\n".join([TUTORIAL_HEADER, code, "int main() { return 0; }"]))
    refused = _compile(source, 2)  # the tutorial's own header
    assert refused.returncode != 0 and f"this preset has {lit} point lights" in refused.stderr
    assert _compile(source, lit).returncode == 0
    two = load_preset(presets_dir() / "tutorial20.json")
    source.write_text("\n".join([TUTORIAL_HEADER, cpp_code(two), "int main() { return 0; }"]))
    assert _compile(source, 2).returncode == 0 and "The tutorial holds" not in cpp_code(two)


def test_cpp_reads_like_the_tutorial():
    code = cpp_code(load_preset(presets_dir() / "tutorial20.json"))
    assert "pl[0].Position = Vector3f(3.0f, 1.0f, 10.0f + 10.0f * cosf(Scale));" in code
    assert "pl[1].Position = Vector3f(7.0f, 1.0f, 10.0f + 10.0f * sinf(Scale));" in code
    assert "Light.Direction = Vector3f(1.0f, -1.0f, 0.0f);" in code
    assert "pl[0].Attenuation.Linear = 0.1f;" in code
    assert "-0.0" not in code


def test_muted_lights_are_left_out_of_the_code():
    scene = with_light(load_preset(presets_dir() / "studio.json"), 0, enabled=False)
    code = cpp_code(scene)
    assert "NUM_POINT_LIGHTS = 2;" in code and "pl[2]" not in code and "1 muted light(s) left out" in code


def test_float_literals_read_back_to_the_same_float32():
    for value in (0.1, 1.0, 0.342, 1e-7, 3.4e38, 12345678.0, -2.5, 0.0, math.pi):
        text = float_literal(value)
        assert text.endswith("f") and ("." in text)
        assert np.float32(float(text[:-1])) == np.float32(value)
    with pytest.raises(ValueError):
        float_literal(1e40)


STRUCTS = re.compile(r"struct BaseLight.*?struct PointLight\s*\{.*?\};", re.S)


def glsl_values(scene: Scene) -> tuple[list[str], list[str]]:
    """GLSL expressions, and the keys of expected_values they match, for one flat readback."""
    count = sum(light.enabled for light in scene.point_lights)
    items = [("sun.Color", "DirectionalLightValue.Base.Color"),
             ("sun.AmbientIntensity", "DirectionalLightValue.Base.AmbientIntensity"),
             ("sun.DiffuseIntensity", "DirectionalLightValue.Base.DiffuseIntensity"),
             ("sun.Direction", "DirectionalLightValue.Direction"),
             *[(name, name) for name in ("CameraPos", "CameraTarget", "CameraUp", "FieldOfView", "ZNear", "ZFar",
                                         "MatSpecularIntensity", "MatSpecularPower")],
             ("NUM_POINT_LIGHTS", "float(NUM_POINT_LIGHTS)")]
    for s, scale in enumerate(SCALES):
        t = float_literal(scale / 0.342, "")
        for i in range(count):
            key, light = f"pl{s}[{i}]", f"PointLightValues[{i}]"
            items.append((f"{key}.Position", f"{light}.Position + MotionAxis[{i}] * MotionAmplitude[{i}] * "
                                             f"cos(MotionSpeed[{i}] * {t} + MotionPhase[{i}])"))
            if s == 0:
                items += [(f"{key}.Color", f"{light}.Base.Color"),
                          (f"{key}.AmbientIntensity", f"{light}.Base.AmbientIntensity"),
                          (f"{key}.DiffuseIntensity", f"{light}.Base.DiffuseIntensity"),
                          (f"{key}.Attenuation", f"vec3({light}.Atten.Constant, {light}.Atten.Linear, "
                                                 f"{light}.Atten.Exp)")]
    return [key for key, _ in items], [expression for _, expression in items]


@pytest.mark.gl
@pytest.mark.parametrize("preset", [*PRESETS, AWKWARD], ids=lambda p: getattr(p, "stem", p))
def test_glsl_compiles_after_the_tutorials_structs_and_holds_every_value(preset: Path | str, renderer):
    import moderngl

    scene = scene_for(preset)
    structs = STRUCTS.search((shaders_dir() / "lighting.fs").read_text()).group(0)
    keys, expressions = glsl_values(scene)
    # every value widened to a vec3, one vertex each, read back through transform feedback
    widened = [f"vec3({e})" if not any(k.endswith(s) for s in ("Color", "Direction", "Pos", "Target", "Up",
                                                               "Position", "Attenuation")) else e
               for k, e in zip(keys, expressions, strict=True)]
    shader = "\n".join(["#version 330", structs, glsl_code(scene), "out vec3 value;", "void main()", "{",
                        f"    vec3 values[{len(widened)}] = vec3[{len(widened)}](" + ", ".join(widened) + ");",
                        "    value = values[gl_VertexID];", "}"])
    ctx = renderer.ctx
    program = ctx.program(vertex_shader=shader, varyings=["value"])
    buffer = ctx.buffer(reserve=len(keys) * 12)
    vao = ctx.vertex_array(program, [])
    target = ctx.simple_framebuffer((1, 1))  # a standalone context has no default framebuffer to bind
    with ctx.scope(target):
        vao.transform(buffer, mode=moderngl.POINTS, vertices=len(keys))
    values = np.frombuffer(buffer.read(), dtype=np.float32).reshape(-1, 3)
    for handle in (vao, buffer, program, target):
        handle.release()
    expected = expected_values(scene, "")
    printed = {key: (list(map(float, row)) if len(expected[key]) == 3 else [float(row[0])])
               for key, row in zip(keys, values, strict=True)}
    assert_same(printed, expected)
