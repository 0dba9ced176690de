// The GL backend's ray caster, one invocation a pixel: the METHOD §1 lattice, §3 classification and
// step correction, §4 front-to-back compositing, §5 context modes boundary / dvr / dmip / off and
// §6 focal dvr / mip with the five shapes and the front treatments, each a transcription of the CPU
// code named beside it. Ray set-up and the lattice are double (as the CPU); samples are float.
// `precise` keeps the compiler from fusing a*b+c where the CPU rounds twice.

layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba32f, binding = 0) uniform writeonly image2D uOut;
// The first hit's t in mm (RayRecord::firstHitT, +inf where none) when the image has depth.
layout(r32f, binding = 1) uniform writeonly image2D uDepthOut;
uniform int uWriteDepth;

layout(binding = 0) uniform isampler3D uVolumeI;  // int16 voxels (R16I, exact)
layout(binding = 1) uniform sampler3D uVolumeF;   // float voxels (R32F), or R16_SNORM (option)
layout(binding = 2) uniform usampler3D uMask;     // boundary mask (R8UI)
layout(binding = 3) uniform isampler3D uGradient; // world gradient / scale (RGB16I)
layout(binding = 4) uniform isampler3D uLabels;   // label volume (R16I)
// Per brick (METHOD §7): 0 where the region's mode can see the brick, else the chessboard distance
// to the nearest such brick (features/brick_grid.h brickSkipDistances); context, focal.
layout(binding = 5) uniform usampler3D uSkipContext;
layout(binding = 6) uniform usampler3D uSkipFocal;
layout(binding = 7) uniform sampler3D uMagnitude;  // |g| (R32F), for the |g| debug view only
layout(binding = 8) uniform sampler3D uGradientF;  // the gradient as RGBA16_SNORM (option)

// Transfer functions (classify/transfer_function.cpp TransferFunction::evaluate): per region a
// header, its control points and its interval objects; label objects resolved per label.
struct TfHeader {
    int pointFirst, pointCount, objectFirst, objectCount;
    int outsideTransparent, labelFirst, hasLabels, pad;
};
struct TfPointG { vec4 rgba; vec4 value; };            // value.x = valueHu
struct TfObjectG { vec4 rgba; vec4 range; };           // rgba.w = opacity; range = lo, hi, soft, enabled
layout(std430, binding = 1) readonly buffer TfHeaders { TfHeader tfHeader[2]; };
layout(std430, binding = 2) readonly buffer TfPoints { TfPointG tfPoint[]; };
layout(std430, binding = 3) readonly buffer TfObjects { TfObjectG tfObject[]; };
layout(std430, binding = 4) readonly buffer TfLabels { vec4 tfLabel[]; };  // w < 0: no object; 2: disabled

uniform ivec2 uImageSize;
uniform ivec2 uRegionOrigin;
uniform ivec2 uRegionSize;
// Camera (core/camera.h CameraFrame).
uniform int uOrthographic;
uniform dvec3 uEye;
uniform dvec3 uForward;
uniform dvec3 uRight;
uniform dvec3 uUp;
uniform double uHalfWidth;
uniform double uHalfHeight;
uniform double uNearMm;
// Volume geometry (METHOD §0).
uniform ivec3 uDims;
uniform int uFloatVoxels;
uniform float uVolumeScale;   // 1, or 32767 for an R16_SNORM volume
uniform int uHardwareFilter;  // trilinear by the texture unit (GlRendererOptions)
uniform int uGradientSnorm;   // the gradient from uGradientF (RGBA16_SNORM)
uniform dvec3 uOriginMm;
uniform dmat3 uIndexFromWorld;      // A^-1
uniform dmat3 uGradWorldFromIndex;  // A^-T (central differences)
uniform double uZNear;
uniform double uZFar;
uniform dvec3 uViewAxis;
// Sampling.
uniform double uStepMm;
uniform int uJitter;
uniform uint uSeed;
uniform float uTerminationEps;
uniform float uGradEps;
uniform float uGradScale;
uniform int uHasGradient;
uniform int uHasMask;
uniform int uHasLabels;
uniform int uSkip[2];  // per region: walk the skip table
// Debug views (integrate/debug.cpp): 0 none, 1 first-hit depth, 2 |g| MIP, 3 mask MIP.
uniform int uDebug;
uniform double uInvMaxMagnitude;
uniform int uBrickSize;
uniform ivec3 uBrickCounts;
// Modes: context 0 boundary, 1 dmip, 2 iso, 3 dvr, 4 off; focal 0 dvr, 1 mip, 2 iso.
uniform int uContextMode;
uniform int uFront;  // resolved: 1 composite, 2 ghost, 3 cut
uniform float uGhost;
uniform int uContextShading;
uniform float uKn;
uniform float uKs;
uniform float uSilN;
uniform int uSoftMask;
uniform float uDmipKd;
uniform float uDmipLo;
uniform float uDmipHi;
uniform float uDmipOpacity;
uniform vec3 uDmipColourLo;
uniform vec3 uDmipColourHi;
uniform int uDmipMagnitude;  // dmip of |g| (features.contour_source: gradient)
uniform int uFocalOn;
uniform int uFocalMode;
uniform int uFocalShading;
uniform float uMipOpacity;
uniform float uHRef[2];  // context, focal
// iso (integrate/iso.cpp), per region: value, colour, opacity; the band within which the float
// decision f >= v is re-made in double (IsoSide), and the bisection tolerance in voxels.
uniform float uIsoValue[2];
uniform vec3 uIsoColour[2];
uniform float uIsoOpacity[2];
uniform float uIsoBand;
uniform double uIsoTolIndex;
// Focal shape (focal/focal_shape.cpp): kind 0 sphere, 1 ellipsoid, 2 box, 3 cylinder, 4 wedge.
uniform int uShapeKind;
uniform int uWedgePrism;
uniform dvec3 uShapeCentre;
uniform dmat3 uShapeLocalFromWorld;
uniform dvec3 uShapeInvHalf;
uniform double uWedgeCos;
uniform double uWedgeSin;
// Headlight (core/render_settings.h LightingSettings).
uniform float uAmbient;
uniform float uDiffuse;
uniform float uSpecular;
uniform float uShininess;

const double kMaxT = 1.0e30LF;
const double kInfD = 1.0e300LF;

// --- core/hash.h ---
uint lowbias32(uint x) {
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}
float pixelJitter(uint x, uint y) {
    uint w = uint(uImageSize.x), h = uint(uImageSize.y);
    uint key = x + w * y + uSeed * w * h;
    return float(lowbias32(key) >> 8u) * (1.0 / 16777216.0);
}

// --- core/trilinear.h, on the voxel textures ---
float voxel(ivec3 i) {
    return uFloatVoxels != 0 ? texelFetch(uVolumeF, i, 0).r * uVolumeScale
                             : float(texelFetch(uVolumeI, i, 0).r);
}
void corners(vec3 p, out ivec3 i0, out ivec3 i1, out vec3 f) {
    for (int a = 0; a < 3; ++a) {
        float hi = float(uDims[a] - 1);
        float c = !(p[a] >= 0.0) ? 0.0 : (p[a] > hi ? hi : p[a]);
        float fl = floor(c);
        i0[a] = int(fl);
        i1[a] = i0[a] + 1 < uDims[a] ? i0[a] + 1 : i0[a];
        f[a] = c - fl;
    }
}
float mixP(float a, float b, float t) {
    precise float d = b - a;
    precise float r = a + t * d;
    return r;
}
vec3 mixP3(vec3 a, vec3 b, float t) {
    precise vec3 d = b - a;
    precise vec3 r = a + t * d;
    return r;
}
// The nested lerps of core/trilinear.h over FETCH(ivec3) at the corners i0, i1 with fractions
// f: x pairs, then y, then z (one definition for every field the shader samples).
#define TRILINEAR_BLEND(T, MIX, FETCH)                                                   \
    T c00 = MIX(FETCH(ivec3(i0.x, i0.y, i0.z)), FETCH(ivec3(i1.x, i0.y, i0.z)), f.x); \
    T c10 = MIX(FETCH(ivec3(i0.x, i1.y, i0.z)), FETCH(ivec3(i1.x, i1.y, i0.z)), f.x); \
    T c01 = MIX(FETCH(ivec3(i0.x, i0.y, i1.z)), FETCH(ivec3(i1.x, i0.y, i1.z)), f.x); \
    T c11 = MIX(FETCH(ivec3(i0.x, i1.y, i1.z)), FETCH(ivec3(i1.x, i1.y, i1.z)), f.x); \
    return MIX(MIX(c00, c10, f.y), MIX(c01, c11, f.y), f.z)

float sampleValue(vec3 p) {
    if (uHardwareFilter != 0) {
        // GlRendererOptions::hardwareFilter: the texture unit's lerps at texel centres.
        vec3 c = clamp(p, vec3(0.0), vec3(uDims - 1));
        return texture(uVolumeF, (c + 0.5) / vec3(uDims)).r * uVolumeScale;
    }
    ivec3 i0, i1;
    vec3 f;
    corners(p, i0, i1, f);
    TRILINEAR_BLEND(float, mixP, voxel);
}
// The double path's f (VoxelSampler<V, double>), for iso's decisions near v.
double voxelD(ivec3 i) {
    return uFloatVoxels != 0 ? double(texelFetch(uVolumeF, i, 0).r * uVolumeScale)
                             : double(texelFetch(uVolumeI, i, 0).r);
}
double mixD(double a, double b, double t) {
    precise double r = a + t * (b - a);
    return r;
}
double sampleValueD(dvec3 p) {
    ivec3 i0, i1;
    dvec3 f;
    for (int a = 0; a < 3; ++a) {
        double hi = double(uDims[a] - 1);
        double c = !(p[a] >= 0.0LF) ? 0.0LF : (p[a] > hi ? hi : p[a]);
        double fl = floor(c);
        i0[a] = int(fl);
        i1[a] = i0[a] + 1 < uDims[a] ? i0[a] + 1 : i0[a];
        f[a] = c - fl;
    }
    TRILINEAR_BLEND(double, mixD, voxelD);
}
float maskVoxel(ivec3 i) { return float(texelFetch(uMask, i, 0).r != 0u ? 1.0 : 0.0); }
float softMask(vec3 p) {
    ivec3 i0, i1;
    vec3 f;
    corners(p, i0, i1, f);
    TRILINEAR_BLEND(float, mixP, maskVoxel);
}
// features/feature_volumes.h maskNearest: round half up, clamped.
int nearestIndex(float x, int n) {
    float c = !(x >= 0.0) ? 0.0 : min(x, float(n - 1));
    return int(c + 0.5);
}
ivec3 nearestVoxel(vec3 p) {
    return ivec3(nearestIndex(p.x, uDims.x), nearestIndex(p.y, uDims.y), nearestIndex(p.z, uDims.z));
}
bool hardMask(vec3 p) { return texelFetch(uMask, nearestVoxel(p), 0).r != 0u; }
vec3 gradVoxel(ivec3 i) {
    if (uGradientSnorm != 0) {
        precise vec3 q = texelFetch(uGradientF, i, 0).xyz * 32767.0;
        precise vec3 g = q * uGradScale;
        return g;
    }
    precise vec3 g = vec3(texelFetch(uGradient, i, 0).xyz) * uGradScale;
    return g;
}
vec3 featureGradient(vec3 p) {
    ivec3 i0, i1;
    vec3 f;
    corners(p, i0, i1, f);
    TRILINEAR_BLEND(vec3, mixP3, gradVoxel);
}
float magnitudeVoxel(ivec3 i) { return texelFetch(uMagnitude, i, 0).r; }
float sampleMagnitude(vec3 p) {
    ivec3 i0, i1;
    vec3 f;
    corners(p, i0, i1, f);
    TRILINEAR_BLEND(float, mixP, magnitudeVoxel);
}
// integrate/segment_context.h gradientWorld: the feature gradient, else central differences.
vec3 gradientWorld(vec3 p) {
    if (uHasGradient != 0) {
        return featureGradient(p);
    }
    vec3 gi;
    for (int a = 0; a < 3; ++a) {
        vec3 e = vec3(0.0);
        e[a] = 1.0;
        precise float d = sampleValue(p + e) - sampleValue(p - e);
        gi[a] = 0.5 * d;
    }
    return vec3(uGradWorldFromIndex * dvec3(gi));
}

// --- classify/transfer_function.cpp ---
float clamp01(float x) { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }
vec4 baseEval(TfHeader h, float v) {
    if (h.pointCount == 0) {
        return vec4(0.0);
    }
    int first = h.pointFirst, last = h.pointFirst + h.pointCount - 1;
    if (v < tfPoint[first].value.x) {
        return tfPoint[first].rgba;
    }
    if (v >= tfPoint[last].value.x) {
        return tfPoint[last].rgba;
    }
    int b = first + 1;
    for (; b < last; ++b) {
        if (v < tfPoint[b].value.x) {
            break;
        }
    }
    float xa = tfPoint[b - 1].value.x, xb = tfPoint[b].value.x;
    precise float t = (v - xa) / (xb - xa);
    vec4 ca = tfPoint[b - 1].rgba, cb = tfPoint[b].rgba;
    return vec4(mixP(ca.x, cb.x, t), mixP(ca.y, cb.y, t), mixP(ca.z, cb.z, t), mixP(ca.w, cb.w, t));
}
float objectWeight(TfObjectG o, float v) {
    float lo = o.range.x, hi = o.range.y, w = o.range.z;
    if (v >= lo && v <= hi) {
        return 1.0;
    }
    if (!(w > 0.0)) {
        return 0.0;
    }
    if (v < lo) {
        return v > lo - w ? 1.0 - (lo - v) / w : 0.0;
    }
    return v < hi + w ? 1.0 - (v - hi) / w : 0.0;
}
vec4 unpremultiply(vec4 p) {
    float a = clamp01(p.w);
    if (!(a > 0.0)) {
        return vec4(0.0);
    }
    return vec4(clamp01(p.x / a), clamp01(p.y / a), clamp01(p.z / a), a);
}
vec4 evaluateTf(int region, float v, vec3 p) {
    TfHeader h = tfHeader[region];
    if (h.hasLabels != 0 && uHasLabels != 0) {
        int label = texelFetch(uLabels, nearestVoxel(p), 0).r;
        if (label >= 0 && label <= 4095) {
            vec4 l = tfLabel[h.labelFirst + label];
            if (l.w >= 2.0) {
                return vec4(0.0);
            }
            if (l.w >= 0.0) {
                return l;
            }
        }
    }
    if (isnan(v)) {
        return vec4(0.0);
    }
    if (h.objectCount == 0) {
        return baseEval(h, v);  // the CPU's unpremultiply(premultiply(base)) up to rounding
    }
    vec4 acc = vec4(0.0);
    float remaining = 1.0;
    float disabledPass = 1.0;
    for (int i = 0; i < h.objectCount; ++i) {
        TfObjectG o = tfObject[h.objectFirst + i];
        float w = objectWeight(o, v);
        if (!(w > 0.0)) {
            continue;
        }
        if (o.range.w != 0.0) {
            if (remaining > 0.0) {
                float op = clamp01(o.rgba.w);
                acc += (remaining * w) * vec4(o.rgba.xyz * op, op);
                remaining *= 1.0 - w;
            }
        } else {
            disabledPass *= 1.0 - w;
        }
    }
    if (remaining > 0.0) {
        bool useBase = h.objectCount == 0 || h.outsideTransparent == 0;
        if (useBase && disabledPass > 0.0) {
            vec4 b = baseEval(h, v);
            float a = clamp01(b.w);
            acc += (remaining * disabledPass) * vec4(b.xyz * a, a);
        }
    }
    return unpremultiply(acc);
}

// --- classify/compositing.h: step correction without expm1/log1p, as fastCorrectOpacity ---
float log2Series(float x) {
    uint bits = floatBitsToUint(x);
    int e = int(bits >> 23u) - 127;
    float m = uintBitsToFloat((bits & 0x007fffffu) | 0x3f800000u);
    if (m > 1.41421356) {
        m = m * 0.5;
        e = e + 1;
    }
    precise float s = (m - 1.0) / (m + 1.0);
    precise float s2 = s * s;
    precise float p = 1.0 / 9.0;
    p = p * s2 + 1.0 / 7.0;
    p = p * s2 + 1.0 / 5.0;
    p = p * s2 + 1.0 / 3.0;
    p = p * s2 + 1.0;
    precise float ln = 2.0 * s * p;
    precise float r = ln * 1.44269504 + float(e);
    return r;
}
float exp2Series(float z) {
    z = z < -126.0 ? -126.0 : z;
    float n = floor(z + 0.5);
    precise float f = z - n;
    // kExp2Taylor: (ln 2)^i / i!, rounded once to float.
    const float c[7] = float[7](1.0, 0.6931471805599453, 0.2402265069591007, 0.0555041086648216,
                                0.009618129107628475, 0.0013333558146428443,
                                0.00015403530393381608);
    precise float p = c[6];
    for (int i = 5; i >= 0; --i) {
        p = p * f + c[i];
    }
    precise float r = p * uintBitsToFloat(uint(int(n) + 127) << 23u);
    return r;
}
float correctOpacity(float a, float r) {
    if (!(a > 0.0) || !(r > 0.0)) {
        return 0.0;
    }
    a = a < 0.99999994 ? a : 0.99999994;
    if (a < 0.015625 && r <= 4.0) {
        precise float c1 = r;
        precise float c2 = c1 * (1.0 - r) * 0.5;
        precise float c3 = c2 * (2.0 - r) * (1.0 / 3.0);
        precise float c4 = c3 * (3.0 - r) * 0.25;
        precise float v = a * (c1 + a * (c2 + a * (c3 + a * c4)));
        return v;
    }
    precise float v = 1.0 - exp2Series(r * log2Series(1.0 - a));
    return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
}

// --- classify/shading.h ---
float powUnit(float x, float n) {
    if (n >= 0.0 && n <= 64.0 && n == floor(n)) {
        uint e = uint(n);
        precise float result = 1.0;
        precise float b = x;
        while (e != 0u) {
            if ((e & 1u) != 0u) {
                result *= b;
            }
            b *= b;
            e >>= 1u;
        }
        return result;
    }
    return pow(x, n);
}
float silhouetteTerm(vec3 g, vec3 viewDir) {
    precise float len = sqrt(dot(g, g));
    if (!(len >= uGradEps) || !(len > 0.0) || isinf(len)) {
        return uKn;
    }
    float c = clamp(abs(dot(g, viewDir) / len), 0.0, 1.0);
    precise float s = uKn + uKs * powUnit(1.0 - c, uSilN);
    return s;
}
float headlightCosine(vec3 g, vec3 viewDir) {
    float len = sqrt(dot(g, g));
    if (!(len >= uGradEps) || !(len > 0.0) || isinf(len)) {
        return 1.0;
    }
    return clamp(abs(dot(g, viewDir) / len), 0.0, 1.0);
}
vec3 shadeHeadlight(vec3 colour, float cosine) {
    precise float spec = uSpecular * powUnit(cosine, uShininess);
    precise vec3 lit = colour * (uAmbient + uDiffuse * cosine) + vec3(spec);
    return clamp(lit, vec3(0.0), vec3(1.0));
}

// --- sampling/ray_lattice.h, in double with 32-bit cell indices ---
double gJitter;
double tau(int k) { return (double(k) + gJitter) * uStepMm; }
int cellOf(double t) {
    double q = floor(t / uStepMm - gJitter);
    q = clamp(q, -2.0e9LF, 2.0e9LF);
    int k = int(q);
    while (tau(k) > t) {
        --k;
    }
    while (!(tau(k + 1) > t)) {
        ++k;
    }
    return k;
}

// The cells meeting [a, b) (RayLattice::cells): first contains a, last is the last with tau < b.
void cellRange(double a, double b, out int first, out int last) {
    first = cellOf(a);
    last = cellOf(b);
    if (!(tau(last) < b)) {
        --last;
    }
}
// Cell k clipped to [a, b) (RayLattice::cell): its midpoint and length; false when it is empty.
bool latticeCell(int k, double a, double b, out double mid, out double len) {
    double t0 = tau(k), t1 = tau(k + 1);
    if (t0 >= a && t1 <= b) {
        len = uStepMm;
        mid = (double(k) + 0.5LF + gJitter) * uStepMm;
    } else {
        double lo = t0 > a ? t0 : a;
        double hi = t1 < b ? t1 : b;
        len = hi - lo;
        mid = 0.5LF * (lo + hi);
    }
    return len > 0.0LF;
}

// Front-to-back accumulation (classify/compositing.h AccumulatorT), and the first hit: the
// first t where T falls to 0.5 or below (RayRecord::firstHitT; an iso hit counts at once).
vec3 gColour;
float gT;
double gFirstHit;
void noteHit(double t) {
    if (gFirstHit >= kInfD && gT <= 0.5) {
        gFirstHit = t;
    }
}
void addSample(vec3 c, float alpha) {
    precise float w = gT * alpha;
    gColour += w * c;
    gT *= (1.0 - alpha);
}
void addLayer(vec4 layer) {
    gColour += gT * layer.rgb;
    gT *= (1.0 - layer.a);
}
bool terminated() { return gT <= uTerminationEps; }

// Rays in index space: p(t) = oIdx + t dIdx, t in world mm.
dvec3 gO;
dvec3 gD;
vec3 gViewDir;
double gDepthOffset;
double gDepthRate;

// Empty-space skipping as integrate/segment_context.h walkVisibleCells: the brick of a sample is
// floor((x + 0.5) / B) clamped (BrickWalk::brickAt, in float); a sample in a brick at skip
// distance d lies in a cube of radius d - 1 of bricks the mode cannot see, so every cell up to the
// ray's exit of that cube is removed whole. Only cells no mode can see are removed, and each brick
// covers a one-voxel apron, so the image is the one without skipping.
uint skipDistance(int region, vec3 p) {
    float invB = 1.0 / float(uBrickSize);
    ivec3 b;
    for (int a = 0; a < 3; ++a) {
        float c = (p[a] + 0.5) * invB;
        int last = uBrickCounts[a] - 1;
        b[a] = !(c >= 0.0) ? 0 : (c >= float(last) ? last : int(c));
    }
    return region == 0 ? texelFetch(uSkipContext, b, 0).r : texelFetch(uSkipFocal, b, 0).g;
}
// The first cell whose midpoint lies at or after the ray leaves bricks [b - r, b + r].
int cellAfterCube(vec3 p, int r) {
    float invB = 1.0 / float(uBrickSize);
    vec3 oF = vec3(gO);
    vec3 dF = vec3(gD);
    double tExit = kInfD;
    for (int a = 0; a < 3; ++a) {
        int last = uBrickCounts[a] - 1;
        float c = (p[a] + 0.5) * invB;
        int ba = !(c >= 0.0) ? 0 : (c >= float(last) ? last : int(c));
        double d = double(dF[a]);
        if (d == 0.0LF) {
            continue;
        }
        double inv = 1.0LF / d;
        int plane = inv > 0.0LF ? ba + r + 1 : ba - r;
        if (inv > 0.0LF ? plane > last : plane <= 0) {
            continue;
        }
        double t = (double(uBrickSize) * double(plane) - 0.5LF - double(oF[a])) * inv;
        tExit = t < tExit ? t : tExit;
    }
    if (!(tExit < kInfD)) {
        return 2147483647;
    }
    double q = ceil(tExit / uStepMm - 0.5LF - gJitter);
    return int(clamp(q, -2.0e9LF, 2.0e9LF));
}

// The emission-absorption loop of dvr and boundary (integrate/composite_loop.h, without the block
// cache: it changes only the rounding of the sum). boundary: mask and silhouette; region 0/1.
void compositeSegment(double a, double b, float factor, int region, bool boundary, bool shading) {
    if (!(factor > 0.0) || !(b > a)) {
        return;
    }
    int first, last;
    cellRange(a, b, first, last);
    double invHRef = 1.0LF / double(uHRef[region]);
    for (int k = first; k <= last; ++k) {
        double mid, len;
        if (!latticeCell(k, a, b, mid, len)) {
            continue;
        }
        vec3 p = vec3(gO + mid * gD);
        if (uSkip[region] != 0) {
            uint d = skipDistance(region, p);
            if (d != 0u) {
                int next = cellAfterCube(p, int(d) - 1);
                k = max(k, next - 1);  // the loop's ++k moves to `next`
                continue;
            }
        }
        float m = 1.0;
        if (boundary) {
            if (uSoftMask != 0) {
                m = softMask(p);
                if (!(m > 0.0)) {
                    continue;
                }
            } else if (!hardMask(p)) {
                continue;
            }
        }
        vec4 rgba = evaluateTf(region, sampleValue(p), p);
        if (!(rgba.w > 0.0)) {
            continue;
        }
        vec3 g = vec3(0.0);
        bool haveG = false;
        precise float ap = rgba.w * factor * m;
        if (boundary) {
            if (uHasGradient != 0) {
                g = featureGradient(p);
                haveG = true;
                ap *= silhouetteTerm(g, gViewDir);
            } else {
                ap *= uKn;
            }
        }
        ap = !(ap >= 0.0) ? 0.0 : (ap > 1.0 ? 1.0 : ap);
        float alpha = correctOpacity(ap, float(len * invHRef));
        if (!(alpha > 0.0)) {
            continue;
        }
        vec3 col = rgba.rgb;
        if (shading) {
            if (!haveG) {
                g = gradientWorld(p);
            }
            col = shadeHeadlight(col, headlightCosine(g, gViewDir));
        }
        addSample(col, alpha);
        noteHit(mid);
        if (terminated()) {
            return;
        }
    }
}

// integrate/dmip.cpp: the depth-cued maximum over mask cells, one layer.
void dmipSegment(double a, double b, float factor) {
    if (uHasMask == 0 || !(b > a)) {
        return;
    }
    int first, last;
    cellRange(a, b, first, last);
    float invWidth = 1.0 / (uDmipHi - uDmipLo);
    float best = 0.0;
    double bestT = kInfD;
    for (int k = first; k <= last; ++k) {
        double mid, len;
        if (!latticeCell(k, a, b, mid, len)) {
            continue;
        }
        vec3 p = vec3(gO + mid * gD);
        if (uSkip[0] != 0) {
            uint d = skipDistance(0, p);
            if (d != 0u) {
                int next = cellAfterCube(p, int(d) - 1);
                k = max(k, next - 1);
                continue;
            }
        }
        if (!hardMask(p)) {
            continue;
        }
        float f = uDmipMagnitude != 0 ? sampleMagnitude(p) : sampleValue(p);
        precise float wRaw = (f - uDmipLo) * invWidth;
        float w = !(wRaw >= 0.0) ? 0.0 : (wRaw > 1.0 ? 1.0 : wRaw);
        double dd = gDepthOffset + mid * gDepthRate;
        float depth = float(!(dd >= 0.0LF) ? 0.0LF : (dd > 1.0LF ? 1.0LF : dd));
        precise float val = w * (1.0 - uDmipKd * depth);
        if (val > best) {
            best = val;
            bestT = mid;
        }
    }
    if (!(best > 0.0)) {
        return;
    }
    vec3 colour = mix(uDmipColourLo, uDmipColourHi, best);
    float alpha = clamp(best * uDmipOpacity * factor, 0.0, 1.0);
    addLayer(vec4(alpha * clamp(colour, vec3(0.0), vec3(1.0)), alpha));
    noteHit(bestT);
}

// integrate/mip.cpp: the focal maximum, classified by the focal TF, one layer.
void mipSegment(double a, double b, float factor) {
    if (!(b > a)) {
        return;
    }
    int first, last;
    cellRange(a, b, first, last);
    float best = uintBitsToFloat(0xff800000u);  // -inf
    vec3 bestP = vec3(0.0);
    double bestT = kInfD;
    bool found = false;
    for (int k = first; k <= last; ++k) {
        double mid, len;
        if (!latticeCell(k, a, b, mid, len)) {
            continue;
        }
        vec3 p = vec3(gO + mid * gD);
        float f = sampleValue(p);
        if (f > best) {
            best = f;
            bestP = p;
            bestT = mid;
            found = true;
        }
    }
    if (!found) {
        return;
    }
    vec4 rgba = evaluateTf(1, best, bestP);
    float alpha = clamp(rgba.w * uMipOpacity * factor, 0.0, 1.0);
    addLayer(vec4(alpha * clamp(rgba.rgb, vec3(0.0), vec3(1.0)), alpha));
    noteHit(bestT);
}

// integrate/iso.cpp: sign changes of f - v between consecutive samples (the entry is sample -1,
// a hit when already above: a cap), refined by bisection on the sign, shaded by the headlight.
bool isoSide(double t, float v) {
    float f = sampleValue(vec3(gO + t * gD));
    if (abs(f - v) <= uIsoBand) {
        return sampleValueD(gO + t * gD) >= double(v);
    }
    return f >= v;
}
void isoHit(double t, int region, float opacity) {
    if (gFirstHit >= kInfD) {
        gFirstHit = t;
    }
    vec3 p = vec3(gO + t * gD);
    vec3 g = gradientWorld(p);
    vec3 c = shadeHeadlight(uIsoColour[region], headlightCosine(g, gViewDir));
    addLayer(vec4(opacity * clamp(c, vec3(0.0), vec3(1.0)), opacity));
}
void isoSegment(double a, double b, float factor, int region) {
    precise float o = uIsoOpacity[region] * factor;
    float opacity = min(max(o, 0.0), 1.0);
    if (!(opacity > 0.0) || !(b > a)) {
        return;
    }
    float v = uIsoValue[region];
    double tolT = uIsoTolIndex / max(length(gD), 1.0e-30LF);
    double prevT = a;
    bool prevSide = isoSide(a, v);
    if (prevSide) {
        isoHit(a, region, opacity);
        if (terminated()) {
            return;
        }
    }
    int first, last;
    cellRange(a, b, first, last);
    for (int k = first; k <= last; ++k) {
        double mid, len;
        if (!latticeCell(k, a, b, mid, len)) {
            continue;
        }
        bool side = isoSide(mid, v);
        if (side != prevSide) {
            double bl = prevT, bh = mid;
            for (int i = 0; i < 80 && bh - bl > tolT; ++i) {
                double m = 0.5LF * (bl + bh);
                if (isoSide(m, v) == prevSide) {
                    bl = m;
                } else {
                    bh = m;
                }
            }
            isoHit(0.5LF * (bl + bh), region, opacity);
            if (terminated()) {
                return;
            }
        }
        prevT = mid;
        prevSide = side;
    }
}

// --- focal/focal_shape.cpp FocalShape::intersect, in the shape's unit frame ---
bool clipSlab(double p, double d, double lo, double hi, inout dvec2 span) {
    if (d == 0.0LF) {
        return p >= lo && p <= hi;
    }
    double a = (lo - p) / d;
    double b = (hi - p) / d;
    if (a > b) {
        double t = a;
        a = b;
        b = t;
    }
    span.x = max(span.x, a);
    span.y = min(span.y, b);
    return span.x <= span.y;
}
bool clipHalfSpace(double nx, double ny, dvec3 p, dvec3 u, double offset, inout dvec2 span) {
    double np = nx * p.x + ny * p.y - offset;
    double nu = nx * u.x + ny * u.y;
    if (nu == 0.0LF) {
        return np <= 0.0LF;
    }
    double s = -np / nu;
    if (nu > 0.0LF) {
        span.y = min(span.y, s);
    } else {
        span.x = max(span.x, s);
    }
    return span.x <= span.y;
}
bool clipUnitSphere(dvec3 p, dvec3 u, inout dvec2 span) {
    double b = dot(p, u);
    dvec3 q = p - b * u;
    double disc = 1.0LF - dot(q, q);
    if (!(disc >= 0.0LF)) {
        return false;
    }
    double r = sqrt(disc);
    span.x = max(span.x, -b - r);
    span.y = min(span.y, -b + r);
    return span.x <= span.y;
}
bool clipUnitDisc(dvec3 p, dvec3 u, inout dvec2 span) {
    double len2 = u.x * u.x + u.y * u.y;
    if (len2 == 0.0LF) {
        return p.x * p.x + p.y * p.y <= 1.0LF;
    }
    double len = sqrt(len2);
    double wx = u.x / len, wy = u.y / len;
    double b = p.x * wx + p.y * wy;
    double qx = p.x - b * wx, qy = p.y - b * wy;
    double disc = 1.0LF - (qx * qx + qy * qy);
    if (!(disc >= 0.0LF)) {
        return false;
    }
    double r = sqrt(disc);
    span.x = max(span.x, (-b - r) / len);
    span.y = min(span.y, (-b + r) / len);
    return span.x <= span.y;
}
bool intersectShape(dvec3 origin, dvec3 dir, out dvec2 interval) {
    interval = dvec2(0.0LF);
    if (uFocalOn == 0) {
        return false;
    }
    dvec3 p = uShapeInvHalf * (uShapeLocalFromWorld * (origin - uShapeCentre));
    dvec3 d = uShapeInvHalf * (uShapeLocalFromWorld * dir);
    double k = length(d);
    if (!(k > 0.0LF) || k > kInfD) {
        return false;
    }
    dvec3 u = d / k;
    dvec2 span = dvec2(-kInfD, kInfD);
    bool hit = false;
    if (uShapeKind <= 1) {
        hit = clipUnitSphere(p, u, span);
    } else if (uShapeKind == 2) {
        hit = clipSlab(p.x, u.x, -1.0LF, 1.0LF, span) && clipSlab(p.y, u.y, -1.0LF, 1.0LF, span) &&
              clipSlab(p.z, u.z, -1.0LF, 1.0LF, span);
    } else if (uShapeKind == 3) {
        hit = clipSlab(p.z, u.z, -1.0LF, 1.0LF, span) && clipUnitDisc(p, u, span);
    } else {
        hit = clipSlab(p.z, u.z, -1.0LF, 1.0LF, span) &&
              clipHalfSpace(-uWedgeSin, uWedgeCos, p, u, 0.0LF, span) &&
              clipHalfSpace(-uWedgeSin, -uWedgeCos, p, u, 0.0LF, span) &&
              (uWedgePrism != 0 ? clipHalfSpace(1.0LF, 0.0LF, p, u, uWedgeCos, span)
                                : clipUnitDisc(p, u, span));
    }
    if (!hit) {
        return false;
    }
    double t0 = clamp(span.x / k, -kMaxT, kMaxT);
    double t1 = clamp(span.y / k, -kMaxT, kMaxT);
    interval = dvec2(max(t0, 0.0LF), t1);
    return interval.y > interval.x;
}

// core/math.h clipRayToBox on the index box [-0.5, n - 0.5].
dvec2 clipBox(dvec3 o, dvec3 d) {
    double t0 = -kInfD, t1 = kInfD;
    for (int a = 0; a < 3; ++a) {
        double lo = -0.5LF, hi = double(uDims[a]) - 0.5LF;
        if (d[a] == 0.0LF) {
            if (o[a] < lo || o[a] > hi) {
                return dvec2(0.0LF);
            }
            continue;
        }
        double inv = 1.0LF / d[a];
        double tn = (lo - o[a]) * inv, tf = (hi - o[a]) * inv;
        if (tn > tf) {
            double t = tn;
            tn = tf;
            tf = t;
        }
        t0 = max(t0, tn);
        t1 = min(t1, tf);
    }
    if (!(t1 > t0)) {
        return dvec2(0.0LF);
    }
    return dvec2(t0, t1);
}

// The |g| or mask MIP of a segment (integrate/debug.cpp), every cell, stopping at 1.
float debugMip(double a, double b, float best) {
    if (!(b > a)) {
        return best;
    }
    int first, last;
    cellRange(a, b, first, last);
    for (int k = first; k <= last && best < 1.0; ++k) {
        double mid, len;
        if (!latticeCell(k, a, b, mid, len)) {
            continue;
        }
        vec3 p = vec3(gO + mid * gD);
        float v = 0.0;
        if (uDebug == 2) {
            v = float(double(sampleMagnitude(p)) * uInvMaxMagnitude);
        } else {
            v = hardMask(p) ? 1.0 : 0.0;
        }
        best = max(best, v);
    }
    return best;
}

void contextSegment(double a, double b, float factor) {
    if (uContextMode == 0) {
        compositeSegment(a, b, factor, 0, true, uContextShading != 0);
    } else if (uContextMode == 1) {
        dmipSegment(a, b, factor);
    } else if (uContextMode == 2) {
        isoSegment(a, b, factor, 0);
    } else if (uContextMode == 3) {
        compositeSegment(a, b, factor, 0, false, uContextShading != 0);
    }
}

void main() {
    ivec2 local = ivec2(gl_GlobalInvocationID.xy);
    if (local.x >= uRegionSize.x || local.y >= uRegionSize.y) {
        return;
    }
    ivec2 px = uRegionOrigin + local;
    // core/camera.h CameraFrame::rayD.
    double sx = 2.0LF * (double(px.x) + 0.5LF) / double(uImageSize.x) - 1.0LF;
    double sy = 1.0LF - 2.0LF * (double(px.y) + 0.5LF) / double(uImageSize.y);
    dvec3 origin, dir;
    if (uOrthographic != 0) {
        origin = uEye + uNearMm * uForward + (sx * uHalfWidth) * uRight + (sy * uHalfHeight) * uUp;
        dir = uForward;
    } else {
        origin = uEye;
        dir = normalize(uForward + (sx * uHalfWidth) * uRight + (sy * uHalfHeight) * uUp);
    }
    gO = uIndexFromWorld * (origin - uOriginMm);
    gD = uIndexFromWorld * dir;
    gViewDir = vec3(dir);
    double range = uZFar - uZNear;
    gDepthOffset = (dot(origin - uEye, uViewAxis) - uZNear) / range;
    gDepthRate = dot(dir, uViewAxis) / range;
    gJitter = uJitter != 0 ? double(pixelJitter(uint(px.x), uint(px.y))) : 0.0LF;
    gColour = vec3(0.0);
    gT = 1.0;
    gFirstHit = kInfD;
    int segments = 0;
    float debugBest = 0.0;

    // focal/segments.cpp buildSegments.
    dvec2 box = clipBox(gO, gD);
    double a = max(box.x, 0.0LF), b = box.y;
    if (b > a) {
        dvec2 f;
        bool context = uContextMode != 4;
        bool hasFocal = false;
        double fIn = 0.0LF, fOut = 0.0LF;
        if (intersectShape(origin, dir, f)) {
            fIn = max(f.x, a);
            fOut = min(f.y, b);
            hasFocal = fOut > fIn;
        }
        bool mipView = uDebug == 2 || uDebug == 3;
        if (!hasFocal) {
            if (context) {
                ++segments;
                if (mipView) {
                    debugBest = debugMip(a, b, debugBest);
                } else {
                    contextSegment(a, b, 1.0);
                }
            }
        } else {
            if (context && uFront != 3 && fIn > a) {
                ++segments;
                if (mipView) {
                    debugBest = debugMip(a, fIn, debugBest);
                } else {
                    contextSegment(a, fIn, uFront == 2 ? clamp(uGhost, 0.0, 1.0) : 1.0);
                }
            }
            ++segments;
            if (mipView) {
                debugBest = debugMip(fIn, fOut, debugBest);
            } else if (!terminated() && fOut > fIn) {
                if (uFocalMode == 0) {
                    compositeSegment(fIn, fOut, 1.0, 1, false, uFocalShading != 0);
                } else if (uFocalMode == 1) {
                    mipSegment(fIn, fOut, 1.0);
                } else {
                    isoSegment(fIn, fOut, 1.0, 1);
                }
            }
            if (context && b > fOut) {
                ++segments;
                if (mipView) {
                    debugBest = debugMip(fOut, b, debugBest);
                } else if (!terminated()) {
                    contextSegment(fOut, b, 1.0);
                }
            }
        }
    }
    if (uDebug != 0) {
        // An opaque grey level (integrate/debug.cpp); transparent where the ray has no segment
        // (or, for depth, no hit).
        float grey = -1.0;
        if (uDebug == 1 && gFirstHit < kInfD) {
            double dd = gDepthOffset + gFirstHit * gDepthRate;
            double depth = !(dd >= 0.0LF) ? 0.0LF : (dd > 1.0LF ? 1.0LF : dd);
            grey = float(1.0LF - depth);
        } else if (uDebug != 1 && segments > 0) {
            grey = debugBest;
        }
        vec4 outDebug = grey >= 0.0 ? vec4(vec3(clamp(grey, 0.0, 1.0)), 1.0) : vec4(0.0);
        imageStore(uOut, local, outDebug);
        if (uWriteDepth != 0) {
            imageStore(uDepthOut, local, vec4(float(gFirstHit)));
        }
        return;
    }
    // AccumulatorT::result: 0 <= C <= 1 - T.
    float t = clamp(gT, 0.0, 1.0);
    float alphaOut = 1.0 - t;
    vec3 c = clamp(gColour, vec3(0.0), vec3(alphaOut));
    imageStore(uOut, local, vec4(c, alphaOut));
    if (uWriteDepth != 0) {
        imageStore(uDepthOut, local, vec4(float(gFirstHit)));
    }
}
