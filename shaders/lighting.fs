#version 330 core
// The tutorial's fragment shader. The renderer inserts #defines after the #version line (and restores
// the line numbers): MAX_POINT_LIGHTS, ATTENUATION_FLOOR, one POINT_LIGHTS_IN_* storage and, for the
// culled method, TILED_LIGHTS (and TILE_FAR_LIGHTS under a budget, TILE_LISTS_BY_FOUR for long lists). Other
// methods include this file with LIGHTING_LIBRARY defined.

#ifndef LIGHTING_LIBRARY
in vec2 TexCoord0;
in vec3 Normal0;
in vec3 WorldPos0;

out vec4 FragColor;
#endif

struct BaseLight
{
    vec3 Color;
    float AmbientIntensity;
    float DiffuseIntensity;
};

struct DirectionalLight
{
    BaseLight Base;
    vec3 Direction;
};

struct Attenuation
{
    float Constant;
    float Linear;
    float Exp;
};

struct PointLight
{
    BaseLight Base;
    vec3 Position;
    Attenuation Atten;
};

uniform int gNumPointLights;
uniform DirectionalLight gDirectionalLight;
uniform sampler2D gSampler;
uniform vec3 gEyeWorldPos;
uniform float gMatSpecularIntensity;
uniform float gSpecularPower;

// Where the point lights live; GetPointLight hides it (the tutorial indexed gPointLights directly).
#if defined(POINT_LIGHTS_IN_BLOCK)
// One buffer upload per frame, up to 64 KiB of lights.
layout (std140) uniform PointLightBlock
{
    PointLight gPointLights[MAX_POINT_LIGHTS];
};
PointLight GetPointLight(int Index) { return gPointLights[Index]; }

#elif defined(POINT_LIGHTS_IN_ARRAYS)
// The tutorial's method 2: one array per field, one upload call per field.
uniform vec3 gPointLightColor[MAX_POINT_LIGHTS];
uniform float gPointLightAmbientIntensity[MAX_POINT_LIGHTS];
uniform float gPointLightDiffuseIntensity[MAX_POINT_LIGHTS];
uniform vec3 gPointLightPosition[MAX_POINT_LIGHTS];
uniform float gPointLightConstant[MAX_POINT_LIGHTS];
uniform float gPointLightLinear[MAX_POINT_LIGHTS];
uniform float gPointLightExp[MAX_POINT_LIGHTS];
PointLight GetPointLight(int Index)
{
    PointLight Light;
    Light.Base.Color = gPointLightColor[Index];
    Light.Base.AmbientIntensity = gPointLightAmbientIntensity[Index];
    Light.Base.DiffuseIntensity = gPointLightDiffuseIntensity[Index];
    Light.Position = gPointLightPosition[Index];
    Light.Atten.Constant = gPointLightConstant[Index];
    Light.Atten.Linear = gPointLightLinear[Index];
    Light.Atten.Exp = gPointLightExp[Index];
    return Light;
}

#elif defined(POINT_LIGHTS_IN_TEXTURE)
// No size limit: three RGBA32F texels per light, LIGHTS_PER_ROW lights per texture row:
// (Color, AmbientIntensity), (Position, DiffuseIntensity), (Constant, Linear, Exp, unused).
uniform sampler2D gPointLightTexels;
PointLight GetPointLight(int Index)
{
    ivec2 First = ivec2(3 * (Index % LIGHTS_PER_ROW), Index / LIGHTS_PER_ROW);
    vec4 T0 = texelFetch(gPointLightTexels, First, 0);
    vec4 T1 = texelFetch(gPointLightTexels, First + ivec2(1, 0), 0);
    vec4 T2 = texelFetch(gPointLightTexels, First + ivec2(2, 0), 0);
    PointLight Light;
    Light.Base.Color = T0.rgb;
    Light.Base.AmbientIntensity = T0.a;
    Light.Base.DiffuseIntensity = T1.a;
    Light.Position = T1.xyz;
    Light.Atten.Constant = T2.x;
    Light.Atten.Linear = T2.y;
    Light.Atten.Exp = T2.z;
    return Light;
}

#else
// The tutorial's method 1: one uniform per field per light.
uniform PointLight gPointLights[MAX_POINT_LIGHTS];
PointLight GetPointLight(int Index) { return gPointLights[Index]; }
#endif

// WithSpecular is new: culled leaves out the highlights its budget covers (its far light holds their share).
vec4 CalcLightInternal(BaseLight Light, vec3 LightDirection, vec3 Normal, bool WithSpecular)
{
    vec4 AmbientColor = vec4(Light.Color, 1.0) * Light.AmbientIntensity;
    float DiffuseFactor = dot(Normal, -LightDirection);

    vec4 DiffuseColor  = vec4(0, 0, 0, 0);
    vec4 SpecularColor = vec4(0, 0, 0, 0);

    if (DiffuseFactor > 0) {
        DiffuseColor = vec4(Light.Color, 1.0) * Light.DiffuseIntensity * DiffuseFactor;

        if (WithSpecular) {
            vec3 VertexToEye = gEyeWorldPos - WorldPos0;
            // normalize(0) is undefined: with the eye on the surface there is no highlight.
            VertexToEye = length(VertexToEye) > 0.0 ? normalize(VertexToEye) : vec3(0.0);
            vec3 LightReflect = normalize(reflect(LightDirection, Normal));
            float SpecularFactor = dot(VertexToEye, LightReflect);
            // pow is undefined for a base <= 0: the tutorial took it before this test, we take it after.
            if (SpecularFactor > 0) {
                SpecularFactor = pow(SpecularFactor, gSpecularPower);
                SpecularColor = vec4(Light.Color, 1.0) * gMatSpecularIntensity * SpecularFactor;
            }
        }
    }

    return (AmbientColor + DiffuseColor + SpecularColor);
}

// The tutorial's signature: every term.
vec4 CalcLightInternal(BaseLight Light, vec3 LightDirection, vec3 Normal)
{
    return CalcLightInternal(Light, LightDirection, Normal, true);
}

vec4 CalcDirectionalLight(vec3 Normal)
{
    return CalcLightInternal(gDirectionalLight.Base, gDirectionalLight.Direction, Normal);
}

vec4 CalcPointLight(int Index, vec3 Normal, bool WithSpecular)
{
    PointLight Light = GetPointLight(Index);
    vec3 LightDirection = WorldPos0 - Light.Position;
    float Distance = length(LightDirection);
    // normalize(0) is undefined: a light on the surface shines straight down the normal (the limit from above).
    LightDirection = Distance > 0.0 ? normalize(LightDirection) : -Normal;

    vec4 Color = CalcLightInternal(Light.Base, LightDirection, Normal, WithSpecular);
    // Not named Attenuation: a local of that name shadowed the struct and broke some compilers.
    float AttenuationFactor = Light.Atten.Constant +
                              Light.Atten.Linear * Distance +
                              Light.Atten.Exp * Distance * Distance;

    // The tutorial divides by zero when Constant = 0 at the light: the divisor is floored.
    return Color / max(AttenuationFactor, ATTENUATION_FLOOR);
}

// The tutorial's signature: every term.
vec4 CalcPointLight(int Index, vec3 Normal)
{
    return CalcPointLight(Index, Normal, true);
}

#ifndef LIGHTING_LIBRARY
#include "texture_linear.glsl"

#ifdef TILED_LIGHTS
// Culled method: per screen tile, (first, count) of the lights with their highlight and (first, count) of those
// without, into a list of light indices four per texel and INDEX_ROW texels per row; each part starts at a
// multiple of four.
uniform isampler2D gTileLightRanges;
uniform isampler2D gTileLightIndices;
// Lights that reach every tile are listed once, first, rather than once per tile.
uniform int gNumGlobalLights;

// The texel holding index k, and the three after it where k is a multiple of four.
ivec4 TileLightIndices(int k)
{
    int Texel = k / 4;
    return texelFetch(gTileLightIndices, ivec2(Texel % INDEX_ROW, Texel / INDEX_ROW), 0);
}

// The lights First to First + Count - 1 of the list, in their order (First is a multiple of four): four a fetch
// where the lists are long (TILE_LISTS_BY_FOUR), else one a fetch (on llvmpipe a masked-off light of a group of
// four costs about as much as one evaluated: short lists are cheaper one by one).
void AddTileLights(int First, int Count, bool WithSpecular, vec3 Normal, inout vec4 TotalLight)
{
    int End = First + Count;
#ifdef TILE_LISTS_BY_FOUR
    for (int k = First ; k < End ; k += 4) {
        ivec4 Index = TileLightIndices(k);
        TotalLight += CalcPointLight(Index.x, Normal, WithSpecular);
        if (k + 1 < End) TotalLight += CalcPointLight(Index.y, Normal, WithSpecular);
        if (k + 2 < End) TotalLight += CalcPointLight(Index.z, Normal, WithSpecular);
        if (k + 3 < End) TotalLight += CalcPointLight(Index.w, Normal, WithSpecular);
    }
#else
    for (int k = First ; k < End ; k++) {
        TotalLight += CalcPointLight(TileLightIndices(k)[k % 4], Normal, WithSpecular);
    }
#endif
}
#ifdef TILE_FAR_LIGHTS
// Under a budget, the lights and highlights a tile leaves out, summed at the middle of each one's range over it.
uniform sampler2D gTileFarLights;
#endif
#ifdef TILE_FAR_BILINEAR
// culled:bilinear=true: per tile five texels, its ground box (x0, z0, x1, z1) then the far light at the box's
// corners (x0, z0), (x1, z0), (x0, z1), (x1, z1); in between it is their bilinear interpolation over the frame's
// ground coordinates (each fragment's point lies in its tile's box; the clamp only keeps float rounding there).
uniform sampler2D gTileFarLights;
vec4 TileFarLight(ivec2 Tile)
{
    ivec2 At = ivec2(5 * Tile.x, Tile.y);
    vec4 Box = texelFetch(gTileFarLights, At, 0);
    vec2 Size = Box.zw - Box.xy;
    vec2 T = vec2(Size.x > 0.0 ? clamp((WorldPos0.x - Box.x) / Size.x, 0.0, 1.0) : 0.0,
                  Size.y > 0.0 ? clamp((WorldPos0.z - Box.y) / Size.y, 0.0, 1.0) : 0.0);
    vec4 Near = mix(texelFetch(gTileFarLights, At + ivec2(1, 0), 0), texelFetch(gTileFarLights, At + ivec2(2, 0), 0), T.x);
    vec4 Far = mix(texelFetch(gTileFarLights, At + ivec2(3, 0), 0), texelFetch(gTileFarLights, At + ivec2(4, 0), 0), T.x);
    return mix(Near, Far, T.y);
}
#endif
#endif

void main()
{
    vec3 Normal = normalize(Normal0);
    vec4 TotalLight = CalcDirectionalLight(Normal);

#ifdef TILED_LIGHTS
    AddTileLights(0, gNumGlobalLights, true, Normal, TotalLight);
    ivec2 Tile = ivec2(gl_FragCoord.xy) / TILE_SIZE;
    ivec4 Range = texelFetch(gTileLightRanges, Tile, 0);
#ifdef TILE_FAR_LIGHTS
    TotalLight += texelFetch(gTileFarLights, Tile, 0);
#endif
#ifdef TILE_FAR_BILINEAR
    TotalLight += TileFarLight(Tile);
#endif
    AddTileLights(Range.x, Range.y, true, Normal, TotalLight);
    AddTileLights(Range.z, Range.w, false, Normal, TotalLight);
#else
    for (int i = 0 ; i < gNumPointLights ; i++) {
        TotalLight += CalcPointLight(i, Normal);
    }
#endif

    // The tutorial's texture2D, filtered in float: the driver's 8-bit filtering is up to a step off (texture_linear.glsl).
    FragColor = TextureLinear(gSampler, TexCoord0.xy) * TotalLight;
}
#endif
