// The GL backend's feature passes (METHOD §2), one invocation a voxel, selected by FOCAL_PASS:
// 1 smoothing along one axis, 2 gradient and |g| (features/gradient.cpp GradientRowKernel and the
// magnitude of feature_volumes.cpp), 3 NMS boundary mask (features/boundary_mask.cpp), 4 int16
// quantisation of the gradient. Float throughout, in the CPU code's order of operations.

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

uniform ivec3 uDims;

#if FOCAL_PASS == 1
// Separable Gaussian (features/smoothing.cpp): taps normalised to 1, clamp-to-edge.
layout(binding = 0) uniform isampler3D uSourceI;
layout(binding = 1) uniform sampler3D uSourceF;
uniform int uSourceIsInt;
uniform int uAxis;
uniform int uRadius;
uniform float uTaps[64];
layout(r32f, binding = 0) uniform writeonly image3D uOut;
float source(ivec3 i) {
    return uSourceIsInt != 0 ? float(texelFetch(uSourceI, i, 0).r) : texelFetch(uSourceF, i, 0).r;
}
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, uDims))) {
        return;
    }
    precise float sum = 0.0;
    for (int t = -uRadius; t <= uRadius; ++t) {
        ivec3 q = v;
        q[uAxis] = clamp(v[uAxis] + t, 0, uDims[uAxis] - 1);
        sum += uTaps[t + uRadius] * source(q);
    }
    imageStore(uOut, v, vec4(sum));
}
#endif

#if FOCAL_PASS == 2
layout(binding = 0) uniform isampler3D uSourceI;
layout(binding = 1) uniform sampler3D uSourceF;
uniform int uSourceIsInt;
uniform vec3 uWeights;        // c0, c1, c2 (gradientWeightClasses)
uniform mat3 uWorldFromIndex; // (A^-1)^T in float
layout(rgba32f, binding = 0) uniform writeonly image3D uGradient;  // xyz world gradient, w |g|
float f(int i, int j, int k) {
    ivec3 q = ivec3(i, j, k);
    return uSourceIsInt != 0 ? float(texelFetch(uSourceI, q, 0).r) : texelFetch(uSourceF, q, 0).r;
}
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, uDims))) {
        return;
    }
    int i = v.x, j = v.y, k = v.z;
    int im = max(i - 1, 0), ip = min(i + 1, uDims.x - 1);
    int jm = max(j - 1, 0), jp = min(j + 1, uDims.y - 1);
    int km = max(k - 1, 0), kp = min(k + 1, uDims.z - 1);
    float invDenX = ip > im ? 1.0 / float(ip - im) : 0.0;
    float invDenY = jp > jm ? 1.0 / float(jp - jm) : 0.0;
    float invDenZ = kp > km ? 1.0 / float(kp - km) : 0.0;
    precise float dx11 = f(ip, j, k) - f(im, j, k);
    precise float dxEdge = (f(ip, jm, k) - f(im, jm, k)) + (f(ip, jp, k) - f(im, jp, k)) +
                           (f(ip, j, km) - f(im, j, km)) + (f(ip, j, kp) - f(im, j, kp));
    precise float dxCorner = (f(ip, jm, km) - f(im, jm, km)) + (f(ip, jm, kp) - f(im, jm, kp)) +
                             (f(ip, jp, km) - f(im, jp, km)) + (f(ip, jp, kp) - f(im, jp, kp));
    precise float dy11 = f(i, jp, k) - f(i, jm, k);
    precise float dyEdge = (f(im, jp, k) - f(im, jm, k)) + (f(ip, jp, k) - f(ip, jm, k)) +
                           (f(i, jp, km) - f(i, jm, km)) + (f(i, jp, kp) - f(i, jm, kp));
    precise float dyCorner = (f(im, jp, km) - f(im, jm, km)) + (f(ip, jp, km) - f(ip, jm, km)) +
                             (f(im, jp, kp) - f(im, jm, kp)) + (f(ip, jp, kp) - f(ip, jm, kp));
    precise float dz11 = f(i, j, kp) - f(i, j, km);
    precise float dzEdge = (f(im, j, kp) - f(im, j, km)) + (f(ip, j, kp) - f(ip, j, km)) +
                           (f(i, jm, kp) - f(i, jm, km)) + (f(i, jp, kp) - f(i, jp, km));
    precise float dzCorner = (f(im, jm, kp) - f(im, jm, km)) + (f(ip, jm, kp) - f(ip, jm, km)) +
                             (f(im, jp, kp) - f(im, jp, km)) + (f(ip, jp, kp) - f(ip, jp, km));
    precise float gxi = (uWeights.x * dx11 + uWeights.y * dxEdge + uWeights.z * dxCorner) * invDenX;
    precise float gyi = (uWeights.x * dy11 + uWeights.y * dyEdge + uWeights.z * dyCorner) * invDenY;
    precise float gzi = (uWeights.x * dz11 + uWeights.y * dzEdge + uWeights.z * dzCorner) * invDenZ;
    mat3 m = uWorldFromIndex;
    precise float gx = m[0][0] * gxi + m[1][0] * gyi + m[2][0] * gzi;
    precise float gy = m[0][1] * gxi + m[1][1] * gyi + m[2][1] * gzi;
    precise float gz = m[0][2] * gxi + m[1][2] * gyi + m[2][2] * gzi;
    precise float mag = sqrt(gx * gx + gy * gy + gz * gz);
    mag = mag <= 3.402823466e38 ? mag : 0.0;  // overflow or NaN: flat
    imageStore(uGradient, v, vec4(gx, gy, gz, mag));
}
#endif

#if FOCAL_PASS == 3
// features/boundary_mask.cpp nonMaximumSuppressionRow.
layout(binding = 0) uniform sampler3D uGradientTex;  // the pass-2 image (nearest, texelFetch)
uniform mat3 uIndexFromWorld;  // A^-1 in float
uniform float uTau;
uniform float uEpsilon;
uniform float uDelta;
layout(r8ui, binding = 0) uniform writeonly uimage3D uMask;
float magAt(ivec3 q) { return texelFetch(uGradientTex, q, 0).w; }
void clampAxis(float x, int n, out int i0, out int i1, out float t) {
    float c = !(x >= 0.0) ? 0.0 : min(x, float(n - 1));
    i0 = int(c);
    i1 = min(i0 + 1, n - 1);
    t = c - float(i0);
}
float mixP(float a, float b, float t) {
    precise float r = a + t * (b - a);
    return r;
}
// |g| on the grid plane of the dominant axis a: the bilinear lerp over the other two axes.
float onPlane(int a, vec3 p) {
    ivec3 c0, c1;
    vec3 t;
    for (int ax = 0; ax < 3; ++ax) {
        int i0, i1;
        float tt;
        clampAxis(p[ax], uDims[ax], i0, i1, tt);
        c0[ax] = i0;
        c1[ax] = i1;
        t[ax] = tt;
    }
    if (a == 0) {
        int i = c0.x;
        return mixP(mixP(magAt(ivec3(i, c0.y, c0.z)), magAt(ivec3(i, c1.y, c0.z)), t.y),
                    mixP(magAt(ivec3(i, c0.y, c1.z)), magAt(ivec3(i, c1.y, c1.z)), t.y), t.z);
    }
    if (a == 1) {
        int j = c0.y;
        return mixP(mixP(magAt(ivec3(c0.x, j, c0.z)), magAt(ivec3(c1.x, j, c0.z)), t.x),
                    mixP(magAt(ivec3(c0.x, j, c1.z)), magAt(ivec3(c1.x, j, c1.z)), t.x), t.z);
    }
    int k = c0.z;
    return mixP(mixP(magAt(ivec3(c0.x, c0.y, k)), magAt(ivec3(c1.x, c0.y, k)), t.x),
                mixP(magAt(ivec3(c0.x, c1.y, k)), magAt(ivec3(c1.x, c1.y, k)), t.x), t.y);
}
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, uDims))) {
        return;
    }
    vec4 gm = texelFetch(uGradientTex, v, 0);
    float g = gm.w;
    float threshold = max(uTau, uEpsilon);
    uint out_ = 0u;
    if (g >= threshold && g > 0.0) {
        vec3 nrm = gm.xyz / g;
        vec3 d = uIndexFromWorld * nrm;
        vec3 ad = abs(d);
        int a = ad.x >= ad.y ? (ad.x >= ad.z ? 0 : 2) : (ad.y >= ad.z ? 1 : 2);
        float dInf = ad[a];
        if (dInf > 0.0 && !isinf(dInf)) {
            vec3 u = d / dInf;
            vec3 pv = vec3(v);
            precise float tol = uDelta * g;
            precise float ahead = onPlane(a, pv + u) - tol;
            precise float behind = onPlane(a, pv - u) + tol;
            if (g >= ahead && g > behind) {
                out_ = 1u;
            }
        }
    }
    imageStore(uMask, v, uvec4(out_));
}
#endif

#if FOCAL_PASS == 4
// feature_volumes.cpp quantise: round half away from zero after clamping to +-32767.
layout(binding = 0) uniform sampler3D uGradientTex;
uniform float uInvScale;
layout(rgba16i, binding = 0) uniform writeonly iimage3D uQuantised;
int quantise(float g) {
    precise float q = g * uInvScale;
    q = q > 32767.0 ? 32767.0 : (q < -32767.0 ? -32767.0 : q);
    if (!(q == q)) {
        q = 0.0;
    }
    return int(q + (q >= 0.0 ? 0.5 : -0.5));
}
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, uDims))) {
        return;
    }
    vec4 g = texelFetch(uGradientTex, v, 0);
    imageStore(uQuantised, v, ivec4(quantise(g.x), quantise(g.y), quantise(g.z), 0));
}
#endif
