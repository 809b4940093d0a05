#version 330 core
// Deferred shading, geometry pass (after OGLDev's deferred-shading tutorials): lighting.vs's outputs
// are stored per pixel in the G-buffer instead of being lit. The renderer defines NORMALS_UNORM for an
// 8-bit unsigned normal target and POSITION_IN_GBUFFER when the position is stored (not rebuilt from depth).

in vec2 TexCoord0;
in vec3 Normal0;
in vec3 WorldPos0;

uniform sampler2D gSampler;

layout (location = 0) out vec4 AlbedoOut;  // the filtered texture colour; alpha 1 marks the ground
layout (location = 1) out vec4 NormalOut;
#ifdef POSITION_IN_GBUFFER
layout (location = 2) out vec4 WorldPosOut;
#endif

#include "texture_linear.glsl"

void main()
{
    // The tutorial's texture2D, filtered in float: the driver's 8-bit filtering is up to a step off (texture_linear.glsl).
    AlbedoOut = vec4(TextureLinear(gSampler, TexCoord0.xy).rgb, 1.0);
    vec3 Normal = normalize(Normal0);
#ifdef NORMALS_UNORM
    // An unsigned 8-bit target holds k/255 only: map -1..1 to 1..255 as SNORM8 does, so that 0 (and the
    // ground's normal) is exact; the usual n * 0.5 + 0.5 stores 0 as 128/255 and tilts the normal.
    NormalOut = vec4((Normal * 127.0 + 128.0) / 255.0, 0.0);
#else
    NormalOut = vec4(Normal, 0.0);
#endif
#ifdef POSITION_IN_GBUFFER
    WorldPosOut = vec4(WorldPos0, 1.0);
#endif
}
