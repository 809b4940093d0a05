"""The tutorial's uniforms other than the point lights, set from the scene and the frame."""

from __future__ import annotations

import moderngl

from lighteditor.gpu.frame import FrameInputs, gl_matrix
from lighteditor.scene.falloff import ATTENUATION_FLOOR
from lighteditor.scene.model import Scene

GROUND_TEXTURE_UNIT = 0
COMMON_DEFINES = (("ATTENUATION_FLOOR", repr(ATTENUATION_FLOOR)),)


def set_value(program: moderngl.Program, name: str, value: object) -> None:
    """Set a uniform the compiler may have removed (then there is nothing to set)."""
    uniform = program.get(name, None)
    if uniform is not None:
        uniform.value = value


def set_scene_uniforms(program: moderngl.Program, scene: Scene, frame: FrameInputs) -> None:
    for name, matrix in (("gWVP", frame.view_projection @ frame.ground_world), ("gWorld", frame.ground_world)):
        uniform = program.get(name, None)
        if uniform is not None:
            uniform.write(gl_matrix(matrix))
    sun = scene.sun
    set_value(program, "gDirectionalLight.Base.Color", tuple(sun.color))
    set_value(program, "gDirectionalLight.Base.AmbientIntensity", sun.ambient_intensity)
    set_value(program, "gDirectionalLight.Base.DiffuseIntensity", sun.diffuse_intensity)
    set_value(program, "gDirectionalLight.Direction", tuple(frame.sun_direction.tolist()))
    set_value(program, "gEyeWorldPos", tuple(frame.eye.tolist()))
    set_value(program, "gMatSpecularIntensity", scene.material.specular_intensity)
    set_value(program, "gSpecularPower", scene.material.specular_power)
    set_value(program, "gNumPointLights", len(frame.lights))
    set_value(program, "gSampler", GROUND_TEXTURE_UNIT)
