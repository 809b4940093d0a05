// The web page's one addition to the tutorial's fragment shader (web_shaders.py puts it before main and calls it
// first): each pixel's point on the ground found as lighteditor.reference.ground_hits finds it, the pixel centre's
// ray met with the ground's plane, instead of TexCoord0 and WorldPos0 interpolated by the rasterizer. Chromium's
// software WebGL (SwiftShader) places vertices to 1/16 pixel (llvmpipe to 1/256): its interpolated TexCoord0 was
// up to 0.03 texel off, 4 to 8 steps across a checker edge. Camera-relative, as on the desktop: the eye is 0.
uniform vec2 gViewportSize;
uniform vec3 gRayForward;  // the view direction
uniform vec3 gRayRight;    // right * tan(fov_y / 2) * aspect: NDC x = 1
uniform vec3 gRayUp;       // up * tan(fov_y / 2): NDC y = 1
uniform vec3 gGroundCorner;  // ground.origin minus the eye
uniform vec2 gGroundSize;

void GroundPoint()
{
    vec2 Ndc = 2.0 * gl_FragCoord.xy / gViewportSize - 1.0;
    vec3 Ray = gRayForward + Ndc.x * gRayRight + Ndc.y * gRayUp;
    WorldPos0 = Ray * (gGroundCorner.y / Ray.y);
    TexCoord0 = (WorldPos0.xz - gGroundCorner.xz) / gGroundSize;
}
