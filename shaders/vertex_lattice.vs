#version 330 core
// The vertex method with max_error: vertex_lighting.vs, with each vertex's light read from the lattice that
// lighteditor/gpu/mesh_check.py evaluates with lighting.fs's functions (every vertex is a lattice point). Why:
// llvmpipe runs vertex shaders on one thread, and this light is the one the mesh's re-check bounds.

layout (location = 0) in vec3 Position;
layout (location = 1) in vec2 TexCoord;

uniform mat4 gWVP;
uniform int gLatticeRow;  // lattice points per texture row
uniform sampler2D gLatticeLight;  // this frame's light at the lattice points

out vec2 TexCoord0;
out vec4 Light0;

void main()
{
    gl_Position = gWVP * vec4(Position, 1.0);
    TexCoord0   = TexCoord;
    ivec2 Texel = ivec2(gl_VertexID % gLatticeRow, gl_VertexID / gLatticeRow);  // indexed: the vertex's number
    Light0 = texelFetch(gLatticeLight, Texel, 0);
}
