// GL_LINEAR by hand, in float, for the ground texture (included by lighting.fs, vertex_lighting.fs and
// deferred_geometry.fs). Mesa's llvmpipe, like most GPUs, filters an 8-bit texture with 8-bit weights
// (truncated to 1/256) and rounds the result to 8 bits: up to ~1/255 off on the checker, which summed
// lighting above 1 multiplies past one output step. The convention is GL_LINEAR's with the ground's
// GL_CLAMP_TO_EDGE and no mipmaps (level 0 however minified): texel centres at (i + 0.5) / size, the same
// formula as lighteditor.reference.sample_linear in float64. Texels of an 8-bit texture fetch exactly.
vec4 TextureLinear(sampler2D Sampler, vec2 TexCoord)
{
    ivec2 Size = textureSize(Sampler, 0);
    vec2 Texel = TexCoord * vec2(Size) - 0.5;
    vec2 Corner = floor(Texel);
    vec2 Weight = Texel - Corner;
    ivec2 Low = clamp(ivec2(Corner), ivec2(0), Size - 1);
    ivec2 High = clamp(ivec2(Corner) + 1, ivec2(0), Size - 1);
    vec4 Top = mix(texelFetch(Sampler, Low, 0), texelFetch(Sampler, ivec2(High.x, Low.y), 0), Weight.x);
    vec4 Bottom = mix(texelFetch(Sampler, ivec2(Low.x, High.y), 0), texelFetch(Sampler, High, 0), Weight.x);
    return mix(Top, Bottom, Weight.y);
}
