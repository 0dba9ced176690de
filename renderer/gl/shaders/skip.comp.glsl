// The GL backend's skip tables (METHOD §7), one invocation a brick, selected by FOCAL_PASS:
// 1 visibility of each brick to the context and focal classification (GlRenderer's rule, the
// CPU's), 2 one axis of the exact Chebyshev distance to the nearest visible brick (separable).

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

uniform ivec3 uCounts;  // bricks per axis

#if FOCAL_PASS == 1
// Per brick: r min value, g max value (finite voxels; min > max: none), b bit 0 any mask, bit 1
// all finite.
layout(binding = 0) uniform sampler3D uBricks;
// The ranges where each region's TF has positive opacity (TfLut::positiveRanges), context first.
layout(std430, binding = 5) readonly buffer Ranges { vec2 ranges[]; };
uniform int uContextRanges;
uniform int uFocalRanges;
uniform int uDmip;      // the context is dmip: its own rule
uniform float uDmipLo;  // dmip's window L
uniform int uNeedMask;  // boundary on a grid with a mask: bricks without one are invisible
// 0 visible, 255 not: what the distance passes start from.
layout(rg8ui, binding = 0) uniform writeonly uimage3D uOut;

// TfLut::transparentOver: no positive range meets [lo, hi]; NaN ends are not transparent.
bool transparentOver(float lo, float hi, int first, int count) {
    if (isnan(lo) || isnan(hi)) {
        return false;
    }
    for (int i = first; i < first + count; ++i) {
        if (ranges[i].x <= hi && ranges[i].y >= lo) {
            return false;
        }
    }
    return true;
}

void main() {
    ivec3 b = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(b, uCounts))) {
        return;
    }
    vec4 info = texelFetch(uBricks, b, 0);
    int flags = int(info.b);
    bool anyMask = (flags & 1) != 0;
    bool allFinite = (flags & 2) != 0;
    bool finite = info.r <= info.g;
    bool context;
    if (uDmip != 0) {
        context = anyMask && (!allFinite || info.g > uDmipLo);
    } else {
        context = finite && !transparentOver(info.r, info.g, 0, uContextRanges) &&
                  (uNeedMask == 0 || anyMask);
    }
    bool focal = finite && !transparentOver(info.r, info.g, uContextRanges, uFocalRanges);
    imageStore(uOut, b, uvec4(context ? 0u : 255u, focal ? 0u : 255u, 0u, 0u));
}
#endif

#if FOCAL_PASS == 2
// out(b) = min over t of max(|b_a - t|, in(b with b_a = t)) along axis uAxis: after the x, y and
// z passes, min(Chebyshev distance to a visible brick, 255) for both channels, which is what
// brickSkipDistances' two raster passes give.
layout(binding = 0) uniform usampler3D uIn;
uniform int uAxis;
layout(rg8ui, binding = 0) uniform writeonly uimage3D uOut;

void main() {
    ivec3 b = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(b, uCounts))) {
        return;
    }
    uvec2 best = texelFetch(uIn, b, 0).rg;
    ivec3 q = b;
    for (int t = 0; t < uCounts[uAxis]; ++t) {
        q[uAxis] = t;
        uint d = uint(abs(b[uAxis] - t));
        uvec2 v = max(texelFetch(uIn, q, 0).rg, uvec2(d));
        best = min(best, v);
    }
    imageStore(uOut, b, uvec4(min(best, uvec2(255u)), 0u, 0u));
}
#endif
