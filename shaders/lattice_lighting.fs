#version 330 core
// The vertex method's re-check (lighteditor/gpu/mesh_check.py): lighting.fs's light at points of the ground,
// one per fragment, lit as vertex_lighting.vs lights a vertex. The points come from a texture, not from
// rasterised geometry, so that the mesh's lattice is evaluated on the pixel pipeline's threads.

uniform sampler2D gLatticePoints;  // RG32F: ground-local (x, z) of one lattice point per texel
uniform mat4 gWorld;
// Two passes, by define. WITH_SUN: the sun and the lights that stay put, made once per eye (a define, not a
// uniform: llvmpipe evaluated the sun under a false uniform too). ADD_STATIC: the moving lights, every frame, added
// to what the first pass left in gLatticeStatic, so that the mesh and its bound read one texture. HIGHLIGHTS: true
// or false, whether the point lights' highlight is evaluated (the sun keeps the tutorial's call).
#ifdef ADD_STATIC
uniform sampler2D gLatticeStatic;
#endif

out vec4 FragColor;

vec3 WorldPos0;  // lighting.fs's functions read it: a global here, where vertex_lighting.vs has an output

#define LIGHTING_LIBRARY
#include "lighting.fs"

void main()
{
    vec2 Point = texelFetch(gLatticePoints, ivec2(gl_FragCoord.xy), 0).xy;
    WorldPos0 = (gWorld * vec4(Point.x, 0.0, Point.y, 1.0)).xyz;
    vec3 Normal0 = normalize((gWorld * vec4(0.0, 1.0, 0.0, 0.0)).xyz);
#if defined(WITH_SUN)
    vec4 TotalLight = CalcDirectionalLight(Normal0);
#elif defined(ADD_STATIC)
    vec4 TotalLight = texelFetch(gLatticeStatic, ivec2(gl_FragCoord.xy), 0);
#else
    vec4 TotalLight = vec4(0.0);
#endif
    for (int i = 0 ; i < gNumPointLights ; i++) {
        // HIGHLIGHTS is false where the material's Ks is 0, whose highlight is then exactly 0: llvmpipe worked it
        // out all the same under the uniform, a third of this pass.
        TotalLight += CalcPointLight(i, Normal0, HIGHLIGHTS);
    }
    FragColor = TotalLight;
}
