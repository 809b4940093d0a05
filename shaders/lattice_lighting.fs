#version 330 core
// The vertex method's re-check (lighteditor/gpu/mesh_check.py): lighting.fs's light at points of the ground,
// one per fragment, lit as vertex_lighting.vs lights a vertex. The points come from a texture, not from
// rasterised geometry, so that the mesh's lattice is evaluated on the pixel pipeline's threads.

uniform sampler2D gLatticePoints;  // RG32F: ground-local (x, z) of one lattice point per texel
uniform mat4 gWorld;
uniform bool gWithSun;  // false: the point lights only (the lights that stay put are evaluated once)

out vec4 FragColor;

vec3 WorldPos0;  // lighting.fs's functions read it: a global here, where vertex_lighting.vs has an output

#define LIGHTING_LIBRARY
#include "lighting.fs"

void main()
{
    vec2 Point = texelFetch(gLatticePoints, ivec2(gl_FragCoord.xy), 0).xy;
    WorldPos0 = (gWorld * vec4(Point.x, 0.0, Point.y, 1.0)).xyz;
    vec3 Normal0 = normalize((gWorld * vec4(0.0, 1.0, 0.0, 0.0)).xyz);
    vec4 TotalLight = gWithSun ? CalcDirectionalLight(Normal0) : vec4(0.0);
    for (int i = 0 ; i < gNumPointLights ; i++) {
        TotalLight += CalcPointLight(i, Normal0);
    }
    FragColor = TotalLight;
}
