#version 330 core
// The vertex method's re-check on the GPU (lighteditor/gpu/mesh_check.py): lighteditor.adaptive_mesh's bound for
// one drawn triangle per fragment, from the light lattice_lighting.fs evaluated at its lattice, so that what is
// read back is one float per triangle, not the lattice's light. The CPU's copy of this formula is
// budget_kernel.lattice_bounds (the build's); tests/test_mesh_check.py holds the two together.
// mesh_check._LATTICE_DEFINES defines the lattice (adaptive_mesh's constants): LATTICE_POINTS, LATTICE_WEIGHTS
// (each point's weights of the corners a, b, c), LATTICE_CORNERS (the corners' points), SECOND_DIFFERENCES and
// their (before, at, after, direction) rows, SECOND_DIFFERENCE_ROWS.

uniform isampler2D gTrianglePoints;  // RGBA32I: per triangle, three texels holding its points' lattice rows
uniform sampler2D gTriangleSteps;  // RGBA32F: per triangle, its squared lattice steps per direction, the longest
uniform int gTriangleRow;  // triangles per row of the two textures above and of the target
uniform int gNumTriangles;
uniform sampler2D gLatticeLight;  // this frame's light at the lattice points, as vertex_lattice.vs reads it
uniform int gLatticeRow;  // lattice points per texture row
uniform float gSafety;

out vec4 FragColor;  // .r: the triangle's bound (light units; 1e30 for a light that is not finite)

const vec3 Weights[LATTICE_POINTS] = vec3[](LATTICE_WEIGHTS);
const int Corners[3] = int[](LATTICE_CORNERS);
const ivec4 Triples[SECOND_DIFFERENCES] = ivec4[](SECOND_DIFFERENCE_ROWS);

vec3 LatticeLight(int Row)
{
    return texelFetch(gLatticeLight, ivec2(Row % gLatticeRow, Row / gLatticeRow), 0).rgb;
}

float Largest(vec3 Value)
{
    return max(Value.r, max(Value.g, Value.b));
}

void main()
{
    int Triangle = int(gl_FragCoord.y) * gTriangleRow + int(gl_FragCoord.x);
    if (Triangle >= gNumTriangles) {
        FragColor = vec4(0.0);
        return;
    }
    ivec2 First = ivec2(3 * (Triangle % gTriangleRow), Triangle / gTriangleRow);
    ivec4 Rows[3] = ivec4[](texelFetch(gTrianglePoints, First, 0), texelFetch(gTrianglePoints, First + ivec2(1, 0), 0),
                            texelFetch(gTrianglePoints, First + ivec2(2, 0), 0));
    vec3 Light[LATTICE_POINTS];
    float Brightest = 0.0;
    bool Finite = true;
    for (int q = 0 ; q < LATTICE_POINTS ; q++) {
        Light[q] = LatticeLight(Rows[q / 4][q % 4]);
        Finite = Finite && !any(isnan(Light[q])) && !any(isinf(Light[q]));
        Brightest = max(Brightest, Largest(abs(Light[q])));
    }
    float Sampled = 0.0;
    for (int q = 0 ; q < LATTICE_POINTS ; q++) {
        vec3 Interpolated = Weights[q].x * Light[Corners[0]] + Weights[q].y * Light[Corners[1]] +
                            Weights[q].z * Light[Corners[2]];
        Sampled = max(Sampled, Largest(abs(Light[q] - Interpolated)));
    }
    vec4 Steps = texelFetch(gTriangleSteps, ivec2(Triangle % gTriangleRow, Triangle / gTriangleRow), 0);
    float Curvature = 0.0;
    for (int m = 0 ; m < SECOND_DIFFERENCES ; m++) {
        ivec4 Triple = Triples[m];
        vec3 Second = abs(Light[Triple.x] - 2.0 * Light[Triple.y] + Light[Triple.z]);
        Curvature = max(Curvature, Largest(Second) / Steps[Triple.w]);
    }
    // float32's rounding in the sums above: at most about 23 units in the last place (2^-24 each) of the
    // brightest value, 1.4e-6 of it (interpolation 5, curvature term 13, the sums 5); 4e-6 of it covers them.
    float Bound = Sampled + gSafety * Curvature * Steps.w / 8.0 + 4e-6 * Brightest;
    FragColor = vec4(Finite ? Bound : 1e30, 0.0, 0.0, 0.0);
}
