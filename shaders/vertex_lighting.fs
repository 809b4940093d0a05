#version 330 core
// The vertex method's fragment shader: the light was computed per vertex and arrives interpolated.

in vec2 TexCoord0;
in vec4 Light0;

uniform sampler2D gSampler;

out vec4 FragColor;

#include "texture_linear.glsl"

void main()
{
    // texture(), filtered in float: the driver's 8-bit filtering is up to a step off (texture_linear.glsl).
    FragColor = TextureLinear(gSampler, TexCoord0.xy) * Light0;
}
