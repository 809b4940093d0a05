"""Scene -> code for the tutorial's own program: C++ setting its variables, or a block of GLSL constants.

The C++ uses the fields, types and names of tutorial 20's lighting_technique.h: `DirectionalLight` and
`PointLight` (both from `BaseLight`: `Vector3f Color; float AmbientIntensity; float DiffuseIntensity;`, then
`Vector3f Direction;` or `Vector3f Position;` and `struct { float Constant; float Linear; float Exp; }
Attenuation;`). The motion becomes the tutorial's per-frame update: it advances `m_scale += 0.0057f` each frame
(60 frames per second, so 0.342 per second), and a light moving at `speed` radians per second is placed at
`Position + Axis * Amplitude * cosf(speed / 0.342 * m_scale + phase)`; `sinf(m_scale)` where that is what it is.

Values are in the tutorial's frame: its camera is left-handed, lighteditor's right-handed, so x is mirrored
about the ground's centre (x -> 2 * cx - x; the tutorial's 10 - x) and the tutorial draws the picture
lighteditor shows. Muted lights are left out (the tutorial has no such flag); the numbers are float32, written
so that they read back to the same float32.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from lighteditor.scene.model import Camera, Motion, PointLight, Scene, Vec3

SCALE_PER_FRAME = 0.0057
FRAMES_PER_SECOND = 60.0
SCALE_PER_SECOND = SCALE_PER_FRAME * FRAMES_PER_SECOND  # 0.342


@dataclass(frozen=True, slots=True)
class TutorialFrame:
    """Mirror of lighteditor's right-handed world into the tutorial's left-handed one: x -> 2 * cx - x."""

    center_x: float

    @classmethod
    def of(cls, scene: Scene) -> TutorialFrame:
        return cls(scene.ground.origin[0] + scene.ground.size[0] / 2.0)

    def point(self, p: Vec3) -> Vec3:
        return (2.0 * self.center_x - p[0], p[1], p[2])

    @staticmethod
    def vector(v: Vec3) -> Vec3:
        return (0.0 - v[0], v[1], v[2])  # 0.0 - x, not -x: no -0.0 in the output


GLSL_SUFFIXES = (".glsl", ".frag", ".fs")  # a file of GLSL constants
CPP_SUFFIXES = (".h", ".hpp", ".cpp", ".cc")  # C++ for the tutorial


def float_literal(value: float, suffix: str = "f") -> str:
    """The shortest decimal that reads back to the same float32, as C++ (1.0f) or GLSL (1.0) writes it."""
    if not abs(value) <= float(np.finfo(np.float32).max):
        raise ValueError(f"{value!r} does not fit a float32")
    single = np.float32(value)
    magnitude = abs(float(single))
    if magnitude != 0.0 and (magnitude >= 1e7 or magnitude < 1e-4):
        text = np.format_float_scientific(single, unique=True, trim="0")
    else:
        text = np.format_float_positional(single, unique=True, trim="0")
    return text + suffix


def _vec(v: Vec3, suffix: str, name: str) -> str:
    return f"{name}({', '.join(float_literal(c, suffix) for c in v)})"


def _moving(light: PointLight) -> bool:
    return light.motion is not None and light.motion.amplitude != 0.0


def _cosine_argument(motion: Motion, scale: str, suffix: str) -> tuple[str, str]:
    """(function, argument) with cos(speed * t + phase) at t = m_scale / 0.342; sin where phase is -pi/2."""
    k = motion.speed / SCALE_PER_SECOND
    term = scale if math.isclose(k, 1.0, rel_tol=1e-12) else f"{float_literal(k, suffix)} * {scale}"
    if math.isclose(motion.phase, -math.pi / 2, rel_tol=1e-12):
        return "sin", term
    if motion.phase == 0.0:
        return "cos", term
    sign = "-" if motion.phase < 0 else "+"
    return "cos", f"{term} {sign} {float_literal(abs(motion.phase), suffix)}"


def _position_expression(light: PointLight, frame: TutorialFrame, scale: str, suffix: str, vec: str,
                         func_suffix: str) -> str:
    rest = frame.point(light.position)
    if not _moving(light):
        return _vec(rest, suffix, vec)
    m = light.motion
    assert m is not None
    length = math.sqrt(sum(c * c for c in m.axis))
    axis = frame.vector(tuple(c / length for c in m.axis))  # type: ignore[arg-type]
    function, argument = _cosine_argument(m, scale, suffix)
    wave = f"{function}{func_suffix}({argument})"
    parts = []
    for base, direction in zip(rest, axis, strict=True):
        weight = m.amplitude * direction
        if weight == 0.0:
            parts.append(float_literal(base, suffix))
        else:
            parts.append(f"{float_literal(base, suffix)} + {float_literal(weight, suffix)} * {wave}")
    return f"{vec}({', '.join(parts)})"


def _comment_text(name: str) -> str:
    """A name as it may stand in a // comment: as typed where that is plain ASCII; otherwise quoted with JSON's
    escapes, since a newline would end the comment and a trailing backslash splices the next line into it
    (C++ and GLSL alike), and GLSL takes only ASCII."""
    if name.isascii() and name.isprintable() and "\\" not in name:
        return name
    return json.dumps(name)


def _header(scene: Scene) -> list[str]:
    return [f"// lighteditor: {_comment_text(scene.name)}",
            "// In the tutorial's left-handed frame (x mirrored about the ground's centre, "
            f"x -> {float_literal(2.0 * TutorialFrame.of(scene).center_x, '')} - x)."]


def _camera_lines(camera: Camera, frame: TutorialFrame, suffix: str, vec: str, declare: str) -> list[str]:
    target = tuple(t - p for t, p in zip(camera.target, camera.position, strict=True))
    length = math.sqrt(sum(c * c for c in target))
    direction = frame.vector(tuple(c / length for c in target))  # type: ignore[arg-type]
    return [f"{declare} {vec} CameraPos = {_vec(frame.point(camera.position), suffix, vec)};",
            f"{declare} {vec} CameraTarget = {_vec(direction, suffix, vec)};  "
            "// a direction, as the tutorial's Camera takes it",
            f"{declare} {vec} CameraUp = {_vec(frame.vector(camera.up), suffix, vec)};",
            f"{declare} float FieldOfView = {float_literal(camera.fov_y, suffix)};  // degrees, vertical",
            f"{declare} float ZNear = {float_literal(camera.near, suffix)};",
            f"{declare} float ZFar = {float_literal(camera.far, suffix)};"]


def _cpp_light_lines(light: PointLight, i: int, frame: TutorialFrame) -> list[str]:
    a = light.attenuation
    return [
        f"    // {_comment_text(light.name)}",
        f"    pl[{i}].Color = {_vec(light.color, 'f', 'Vector3f')};",
        f"    pl[{i}].AmbientIntensity = {float_literal(light.ambient_intensity)};",
        f"    pl[{i}].DiffuseIntensity = {float_literal(light.diffuse_intensity)};",
        f"    pl[{i}].Position = {_position_expression(light, frame, 'Scale', 'f', 'Vector3f', 'f')};",
        f"    pl[{i}].Attenuation.Constant = {float_literal(a.constant)};",
        f"    pl[{i}].Attenuation.Linear = {float_literal(a.linear)};",
        f"    pl[{i}].Attenuation.Exp = {float_literal(a.exp)};",
    ]


def cpp_light(scene: Scene, index: int) -> str:
    """One light's statements for SetPointLights (Copy as C++): pl[i] is its place among the lit lights."""
    light = scene.point_lights[index]
    slot = sum(other.enabled for other in scene.point_lights[:index])
    lines = [line[4:] for line in _cpp_light_lines(light, slot, TutorialFrame.of(scene))]
    if not light.enabled:
        lines.insert(0, "// muted in lighteditor")
    return "\n".join(lines) + "\n"


TUTORIAL_MAX_POINT_LIGHTS = 2
"""lighting_technique.h's LightingTechnique::MAX_POINT_LIGHTS and lighting.fs's MAX_POINT_LIGHTS in tutorial 20."""


def _max_lights_lines(count: int) -> list[str]:
    """The compiler checks the tutorial's array is large enough: more lights than it holds do not build."""
    lines = []
    if count > TUTORIAL_MAX_POINT_LIGHTS:
        lines.append(f"// The tutorial holds {TUTORIAL_MAX_POINT_LIGHTS} point lights: set MAX_POINT_LIGHTS = {count} "
                     "in lighting_technique.h and in lighting.fs.")
    lines.append(f'static_assert(LightingTechnique::MAX_POINT_LIGHTS >= NUM_POINT_LIGHTS, "this preset has {count} '
                 f'point lights: set MAX_POINT_LIGHTS = {count} in lighting_technique.h and lighting.fs");')
    return lines


def cpp_code(scene: Scene) -> str:
    """C++ for tutorial20.cpp; needs lighting_technique.h (Vector3f, DirectionalLight, PointLight) and <cmath>."""
    frame = TutorialFrame.of(scene)
    lights = [light for light in scene.point_lights if light.enabled]
    muted = len(scene.point_lights) - len(lights)
    sun, material = scene.sun, scene.material
    lines = _header(scene)
    if muted:
        lines.append(f"// {muted} muted light(s) left out.")
    lines += [
        f"const unsigned int NUM_POINT_LIGHTS = {len(lights)};",
        *_max_lights_lines(len(lights)),
        "",
        *_camera_lines(scene.camera, frame, "f", "Vector3f", "const"),
        f"const float MatSpecularIntensity = {float_literal(material.specular_intensity)};  "
        "// m_pEffect->SetMatSpecularIntensity(MatSpecularIntensity);",
        f"const float MatSpecularPower = {float_literal(material.specular_power)};  "
        "// m_pEffect->SetMatSpecularPower(MatSpecularPower);",
        "",
        "// In Tutorial20's constructor: SetDirectionalLight(m_directionalLight);",
        "inline void SetDirectionalLight(DirectionalLight& Light)",
        "{",
        f"    Light.Color = {_vec(sun.color, 'f', 'Vector3f')};",
        f"    Light.AmbientIntensity = {float_literal(sun.ambient_intensity)};",
        f"    Light.DiffuseIntensity = {float_literal(sun.diffuse_intensity)};",
        f"    Light.Direction = {_vec(frame.vector(sun.direction), 'f', 'Vector3f')};",
        "}",
        "",
        "// In RenderSceneCB(), after the tutorial's m_scale += 0.0057f (0.342 per second at 60 frames/s):",
        "//     PointLight pl[NUM_POINT_LIGHTS];",
        "//     SetPointLights(pl, m_scale);",
        "//     m_pEffect->SetPointLights(NUM_POINT_LIGHTS, pl);",
        "inline void SetPointLights(PointLight* pl, float Scale)",
        "{",
    ]
    if not any(_moving(light) for light in lights):
        lines.append("    (void)Scale;  // nothing moves")
    for i, light in enumerate(lights):
        lines += _cpp_light_lines(light, i, frame)
    lines.append("}")
    return "\n".join(lines) + "\n"


def glsl_code(scene: Scene) -> str:
    """Constants for the tutorial's lighting.fs (GLSL 330): its struct names, after their declarations.

    Positions are at rest; a moving light's motion is in the arrays beside them:
    Position + MotionAxis * MotionAmplitude * cos(MotionSpeed * t + MotionPhase), t in seconds.
    """
    frame = TutorialFrame.of(scene)
    lights = [light for light in scene.point_lights if light.enabled]
    sun, material = scene.sun, scene.material
    count = max(len(lights), 1)  # GLSL has no empty arrays; NUM_POINT_LIGHTS says how many are real
    lines = [*_header(scene), "// Paste after the struct declarations of lighting.fs.",
             f"const int NUM_POINT_LIGHTS = {len(lights)};",
             *_camera_lines(scene.camera, frame, "", "vec3", "const"),
             f"const float MatSpecularIntensity = {float_literal(material.specular_intensity, '')};",
             f"const float MatSpecularPower = {float_literal(material.specular_power, '')};",
             "const DirectionalLight DirectionalLightValue = DirectionalLight(BaseLight("
             f"{_vec(sun.color, '', 'vec3')}, {float_literal(sun.ambient_intensity, '')}, "
             f"{float_literal(sun.diffuse_intensity, '')}), {_vec(frame.vector(sun.direction), '', 'vec3')});"]
    entries, axes, amplitudes, speeds, phases = [], [], [], [], []
    for light in lights:
        a = light.attenuation
        entries.append(f"    // {_comment_text(light.name)}\n    PointLight(BaseLight({_vec(light.color, '', 'vec3')}, "
                       f"{float_literal(light.ambient_intensity, '')}, {float_literal(light.diffuse_intensity, '')}), "
                       f"{_vec(frame.point(light.position), '', 'vec3')}, Attenuation({float_literal(a.constant, '')}, "
                       f"{float_literal(a.linear, '')}, {float_literal(a.exp, '')}))")
        m = light.motion if _moving(light) else None
        length = math.sqrt(sum(c * c for c in m.axis)) if m else 1.0
        axes.append(_vec(frame.vector(tuple(c / length for c in m.axis)) if m else (0.0, 0.0, 0.0),  # type: ignore[arg-type]
                         "", "vec3"))
        amplitudes.append(float_literal(m.amplitude if m else 0.0, ""))
        speeds.append(float_literal(m.speed if m else 0.0, ""))
        phases.append(float_literal(m.phase if m else 0.0, ""))
    if not lights:
        entries = ["    PointLight(BaseLight(vec3(0.0), 0.0, 0.0), vec3(0.0), Attenuation(1.0, 0.0, 0.0))  // none"]
        axes, amplitudes, speeds, phases = ["vec3(0.0)"], ["0.0"], ["0.0"], ["0.0"]
    lines += [f"const PointLight PointLightValues[{count}] = PointLight[{count}](", ",\n".join(entries), ");",
              f"const vec3 MotionAxis[{count}] = vec3[{count}]({', '.join(axes)});",
              f"const float MotionAmplitude[{count}] = float[{count}]({', '.join(amplitudes)});",
              f"const float MotionSpeed[{count}] = float[{count}]({', '.join(speeds)});  // radians per second",
              f"const float MotionPhase[{count}] = float[{count}]({', '.join(phases)});"]
    return "\n".join(lines) + "\n"
