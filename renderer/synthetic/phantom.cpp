// Procedural abdominal CT phantom: painter's model of smooth primitives + noise.
// METHOD §0 (HU, geometry). Partial volume: coverage = clamp(0.5 - d/w, 0, 1), w = sum |n_i| v_i.
// Noise: Irwin-Hall of 8 16-bit uniforms hashed from (voxel index, seed): integer-exact,
// order-free.
#include "renderer/synthetic/phantom.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "renderer/core/hash.h"
#include "renderer/synthetic/analytic_volumes.h"

namespace focal::synthetic {
namespace {

// The anatomy lives in a canonical frame of the default phantom's extent (mm), centred at 0:
// x to the patient's left, y posterior, z superior (LPS, as index axes with identity direction).
constexpr double kExtentX = 179.2;
constexpr double kExtentY = 179.2;
constexpr double kExtentZ = 150.0;
constexpr double kHalfZ = kExtentZ * 0.5;
constexpr double kFarMm = 1.0e6;
constexpr std::uint32_t kAnatomySeed = 0x5eed1234U;  // the anatomy never depends on options.seed

// Signed distance (mm, negative inside; exact on the surface, approximate away from it) and the
// unit outward normal there.
struct Sd {
    double d;
    dvec3 n;
};

Sd sdMax(const Sd& a, const Sd& b) {
    return a.d >= b.d ? a : b;
}

// Polynomial smooth union (radius k mm): blends two lobes without a crease.
Sd sdSmoothUnion(const Sd& a, const Sd& b, double k) {
    const double h = std::clamp(0.5 + 0.5 * (b.d - a.d) / k, 0.0, 1.0);
    const double d = b.d + h * (a.d - b.d) - k * h * (1.0 - h);
    return {d, safeNormalize(b.n + h * (a.n - b.n), dvec3(1.0, 0.0, 0.0))};
}

// Ellipse in the xy plane, first-order distance (G - 1) / |grad G| with G = |(x/a, y/b)|.
Sd sdEllipse(double x, double y, double a, double b) {
    const double qx = x / a;
    const double qy = y / b;
    const double g = std::sqrt(qx * qx + qy * qy);
    if (g < 1e-9) {
        return {-std::min(a, b), dvec3(1.0, 0.0, 0.0)};
    }
    const double gx = qx / (a * g);
    const double gy = qy / (b * g);
    const double len = std::sqrt(gx * gx + gy * gy);
    return {(g - 1.0) / len, dvec3(gx / len, gy / len, 0.0)};
}

Sd sdEllipsoid(const dvec3& p, const dvec3& centre, const dvec3& radii) {
    const dvec3 q = (p - centre) / radii;
    const double g = glm::length(q);
    if (g < 1e-9) {
        return {-std::min(radii.x, std::min(radii.y, radii.z)), dvec3(1.0, 0.0, 0.0)};
    }
    const dvec3 grad = q / (radii * g);
    const double len = glm::length(grad);
    return {(g - 1.0) / len, grad / len};
}

// Tapered capsule a -> b with radius ra -> rb (linear along the axis).
Sd sdCapsule(const dvec3& p, const dvec3& a, const dvec3& b, double ra, double rb) {
    const dvec3 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const dvec3 off = p - (a + t * ab);
    const double dist = glm::length(off);
    const double r = ra + t * (rb - ra);
    return {dist - r, dist > 1e-12 ? off / dist : dvec3(1.0, 0.0, 0.0)};
}

// Body cross-section at height z: an ellipse flattened at the back.
struct Section {
    double cy;
    double a;
    double b;
    double yBack;
};

Section bodySection(double z) {
    const double zn = z / kHalfZ;
    Section s{};
    s.cy = 4.0;
    s.a = 83.0 + 2.0 * zn - 3.0 * zn * zn;
    s.b = 64.0 + 1.5 * zn - 2.0 * zn * zn;
    s.yBack = s.cy + 0.95 * s.b;
    return s;
}

constexpr double kFatMm = 10.0;
constexpr double kMuscleMm = 7.0;

// The body outline shrunk by `insetMm` (0: skin; kFatMm: muscle wall; + kMuscleMm: cavity).
Sd sdBodyLayer(const dvec3& p, double insetMm) {
    const Section s = bodySection(p.z);
    const Sd e = sdEllipse(p.x, p.y - s.cy, s.a - insetMm, s.b - insetMm);
    const Sd back{p.y - (s.yBack - insetMm), dvec3(0.0, 1.0, 0.0)};
    return sdMax(e, back);
}

Sd sdCavity(const dvec3& p) {
    return sdBodyLayer(p, kFatMm + kMuscleMm);
}

// Liver: right lobe and left lobe, smoothly joined, kept 1.5 mm inside the cavity.
Sd sdLiver(const dvec3& p) {
    const Sd right = sdEllipsoid(p, dvec3(-28.0, -2.0, 15.0), dvec3(38.0, 42.0, 56.0));
    const Sd left = sdEllipsoid(p, dvec3(14.0, -24.0, 30.0), dvec3(32.0, 17.0, 34.0));
    Sd cav = sdCavity(p);
    cav.d += 1.5;
    return sdMax(sdSmoothUnion(right, left, 10.0), cav);
}

enum class PrimType : std::uint8_t { BodyLayer, Ellipsoid, Capsule, EllipticCylinder, Liver };
enum class Clip : std::uint8_t { None, Cavity, Liver };

struct Prim {
    PrimType type = PrimType::Ellipsoid;
    Clip clip = Clip::None;
    double hu = 0.0;
    PhantomLabel label = PhantomLabel::Air;
    dvec3 p0{0.0};  // centre / capsule start / cylinder (cx, cy, z0)
    dvec3 p1{0.0};  // capsule end / cylinder (., ., z1)
    dvec3 r{0.0};   // radii
    double r0 = 0.0;
    double r1 = 0.0;
    dvec3 lo{-kFarMm};  // geometric bounds, before the partial-volume margin
    dvec3 hi{kFarMm};
};

Sd evalPrim(const Prim& q, const dvec3& p) {
    Sd s{0.0, dvec3(1.0, 0.0, 0.0)};
    switch (q.type) {
        case PrimType::BodyLayer:
            s = sdBodyLayer(p, q.r0);
            break;
        case PrimType::Ellipsoid:
            s = sdEllipsoid(p, q.p0, q.r);
            break;
        case PrimType::Capsule:
            s = sdCapsule(p, q.p0, q.p1, q.r0, q.r1);
            break;
        case PrimType::EllipticCylinder: {
            const Sd e = sdEllipse(p.x - q.p0.x, p.y - q.p0.y, q.r.x, q.r.y);
            const double below = q.p0.z - p.z;
            const double above = p.z - q.p1.z;
            const Sd cap =
                below > above ? Sd{below, dvec3(0.0, 0.0, -1.0)} : Sd{above, dvec3(0.0, 0.0, 1.0)};
            s = sdMax(e, cap);
            break;
        }
        case PrimType::Liver:
            s = sdLiver(p);
            break;
    }
    switch (q.clip) {
        case Clip::None:
            break;
        case Clip::Cavity:
            s = sdMax(s, sdCavity(p));
            break;
        case Clip::Liver:
            s = sdMax(s, sdLiver(p));
            break;
    }
    return s;
}

Prim ellipsoid(dvec3 c, dvec3 r, double hu, PhantomLabel label, Clip clip = Clip::None) {
    Prim q;
    q.type = PrimType::Ellipsoid;
    q.clip = clip;
    q.hu = hu;
    q.label = label;
    q.p0 = c;
    q.r = r;
    q.lo = c - r;
    q.hi = c + r;
    return q;
}

Prim capsule(dvec3 a, dvec3 b, double ra, double rb, double hu, PhantomLabel label) {
    Prim q;
    q.type = PrimType::Capsule;
    q.hu = hu;
    q.label = label;
    q.p0 = a;
    q.p1 = b;
    q.r0 = ra;
    q.r1 = rb;
    const double rMax = std::max(ra, rb);
    q.lo = glm::min(a, b) - rMax;
    q.hi = glm::max(a, b) + rMax;
    return q;
}

Prim cylinder(double cx, double cy, double a, double b, double z0, double z1, double hu,
              PhantomLabel label) {
    Prim q;
    q.type = PrimType::EllipticCylinder;
    q.hu = hu;
    q.label = label;
    q.p0 = dvec3(cx, cy, z0);
    q.p1 = dvec3(cx, cy, z1);
    q.r = dvec3(a, b, 0.0);
    q.lo = dvec3(cx - a, cy - b, z0);
    q.hi = dvec3(cx + a, cy + b, z1);
    return q;
}

Prim bodyLayer(double insetMm, double hu, PhantomLabel label) {
    Prim q;
    q.type = PrimType::BodyLayer;
    q.hu = hu;
    q.label = label;
    q.r0 = insetMm;
    return q;
}

// Deterministic uniform [0, 1) sequence for the anatomy (vessel tree), independent of the seed.
class AnatomyRng {
public:
    double next() {
        const std::uint32_t h = lowbias32(kAnatomySeed + 0x9e3779b9U * m_counter++);
        return static_cast<double>(h >> 8) * (1.0 / 16777216.0);
    }

private:
    std::uint32_t m_counter = 0;
};

// A branching vessel tree: each segment splits in two, children turn 25-45 degrees about a
// random axis, lengths x0.8, radii x0.78; a segment that would leave the liver is shortened or
// dropped, so the tree stays inside the organ.
void growVessel(std::vector<Prim>& out, AnatomyRng& rng, dvec3 start, dvec3 dir, double lengthMm,
                double radiusMm, int generation, int maxGeneration) {
    const double endRadius = radiusMm * 0.78;
    // Bend towards the right lobe's centre, then shorten, until the end is well inside the liver.
    const dvec3 lobeCentre(-28.0, -2.0, 15.0);
    double len = lengthMm;
    dvec3 end = start + dir * len;
    for (int attempt = 0; attempt < 6 && sdLiver(end).d > -(endRadius + 1.5); ++attempt) {
        dir = glm::normalize(dir + 0.35 * glm::normalize(lobeCentre - end));
        len = attempt % 2 == 1 ? len * 0.8 : len;
        end = start + dir * len;
    }
    if (sdLiver(end).d > -(endRadius + 1.5)) {
        return;
    }
    out.push_back(
        capsule(start, end, radiusMm, endRadius, PhantomHu::kVessel, PhantomLabel::Vessel));
    if (generation >= maxGeneration) {
        return;
    }
    const dvec3 helper = std::abs(dir.z) < 0.9 ? dvec3(0.0, 0.0, 1.0) : dvec3(1.0, 0.0, 0.0);
    const dvec3 u = glm::normalize(glm::cross(dir, helper));
    const dvec3 v = glm::cross(dir, u);
    const double phi = rng.next() * 2.0 * std::numbers::pi;
    for (int c = 0; c < 2; ++c) {
        const double angle = (25.0 + 20.0 * rng.next()) * std::numbers::pi / 180.0;
        const double az = phi + std::numbers::pi * c;
        const dvec3 side = std::cos(az) * u + std::sin(az) * v;
        const dvec3 child = glm::normalize(std::cos(angle) * dir + std::sin(angle) * side);
        growVessel(out, rng, end, child, len * 0.8, endRadius, generation + 1, maxGeneration);
    }
}

std::vector<Prim> buildAnatomy() {
    using L = PhantomLabel;
    using H = PhantomHu;
    std::vector<Prim> prims;
    // Body wall: skin/subcutaneous fat, muscle, visceral fat in the cavity.
    prims.push_back(bodyLayer(0.0, H::kFat, L::Fat));
    prims.push_back(bodyLayer(kFatMm, H::kMuscle, L::Muscle));
    prims.push_back(bodyLayer(kFatMm + kMuscleMm, H::kFat, L::Fat));
    // Paraspinal and psoas muscles, the disc column (discs read as soft tissue of muscle density).
    for (const double side : {-1.0, 1.0}) {
        prims.push_back(
            cylinder(17.0 * side, 50.0, 11.0, 8.0, -kFarMm, kFarMm, H::kMuscle, L::Muscle));
        prims.push_back(capsule(dvec3(14.0 * side, 26.0, 5.0), dvec3(23.0 * side, 26.0, -90.0), 3.0,
                                9.0, H::kMuscle, L::Muscle));
    }
    prims.push_back(cylinder(0.0, 32.0, 12.5, 10.5, -kFarMm, kFarMm, H::kMuscle, L::Muscle));
    // Other soft-tissue organs in the cavity fat.
    prims.push_back(ellipsoid(dvec3(-40.0, 30.0, -28.0), dvec3(12.0, 15.0, 30.0), H::kKidney,
                              L::Body, Clip::Cavity));
    prims.push_back(ellipsoid(dvec3(40.0, 30.0, -32.0), dvec3(12.0, 15.0, 30.0), H::kKidney,
                              L::Body, Clip::Cavity));
    prims.push_back(ellipsoid(dvec3(45.0, 22.0, 35.0), dvec3(14.0, 21.0, 30.0), H::kSpleen, L::Body,
                              Clip::Cavity));
    prims.push_back(ellipsoid(dvec3(30.0, -18.0, 42.0), dvec3(16.0, 13.0, 20.0), H::kBowel, L::Body,
                              Clip::Cavity));
    prims.push_back(capsule(dvec3(20.0, -25.0, -62.0), dvec3(40.0, -18.0, -32.0), 8.0, 8.0,
                            H::kBowel, L::Body));
    prims.push_back(capsule(dvec3(-8.0, -30.0, -72.0), dvec3(24.0, -32.0, -50.0), 7.0, 7.0,
                            H::kBowel, L::Body));
    prims.push_back(
        capsule(dvec3(34.0, 2.0, -72.0), dvec3(46.0, -8.0, -42.0), 7.0, 7.0, H::kBowel, L::Body));
    // Small bowel: a meandering tube through the lower anterior cavity, layer by layer.
    {
        AnatomyRng bowelRng;
        dvec3 prev(0.0);
        bool first = true;
        for (int layer = 0; layer < 4; ++layer) {
            const double z = -64.0 + 16.0 * layer;
            for (int s = 0; s < 7; ++s) {
                const int col = layer % 2 == 0 ? s : 6 - s;
                const dvec3 p(-45.0 + 15.0 * col + 6.0 * (bowelRng.next() - 0.5),
                              (s % 2 == 0 ? -27.0 : -10.0) + 6.0 * (bowelRng.next() - 0.5),
                              z + (s % 2 == 0 ? -6.0 : 6.0) + 6.0 * (bowelRng.next() - 0.5));
                if (!first) {
                    Prim loop = capsule(prev, p, 6.0, 6.0, H::kBowel, L::Body);
                    loop.clip = Clip::Cavity;
                    prims.push_back(loop);
                }
                prev = p;
                first = false;
            }
        }
    }
    // Liver.
    Prim liver;
    liver.type = PrimType::Liver;
    liver.hu = H::kLiver;
    liver.label = L::Liver;
    liver.lo = dvec3(-66.0, -45.0, -45.0);
    liver.hi = dvec3(50.0, 42.0, 75.0);
    prims.push_back(liver);
    // Great vessels: aorta in front of the spine, IVC behind the liver up to the hepatic veins.
    prims.push_back(cylinder(5.0, 14.5, 6.5, 6.5, -kFarMm, kFarMm, H::kAorta, L::Vessel));
    prims.push_back(cylinder(-15.0, 11.0, 7.0, 6.0, -kFarMm, 56.0, H::kVessel, L::Vessel));
    // Portal vein: trunk from below into the hilum, right and left branches, then three more
    // generations; hepatic veins: three roots draining into the IVC top, three generations each.
    AnatomyRng rng;
    prims.push_back(capsule(dvec3(-2.0, 14.0, -34.0), dvec3(-10.0, 6.0, -4.0), 5.5, 5.0, H::kVessel,
                            L::Vessel));
    growVessel(prims, rng, dvec3(-10.0, 6.0, -4.0), glm::normalize(dvec3(-1.0, -0.15, 0.35)), 20.0,
               4.5, 0, 4);
    growVessel(prims, rng, dvec3(-10.0, 6.0, -4.0), glm::normalize(dvec3(0.8, -0.7, 0.45)), 22.0,
               4.0, 0, 4);
    const dvec3 ivcTop(-15.0, 11.0, 54.0);
    for (const dvec3 d : {dvec3(-1.0, -0.4, 0.1), dvec3(-0.3, -1.0, 0.05), dvec3(0.6, -1.0, 0.1)}) {
        growVessel(prims, rng, ivcTop, glm::normalize(d), 20.0, 4.0, 0, 3);
    }
    // Hypodense tumours, kept inside the liver.
    prims.push_back(ellipsoid(dvec3(-42.0, -8.0, 30.0), dvec3(9.0, 8.0, 8.0), H::kTumour, L::Tumour,
                              Clip::Liver));
    prims.push_back(ellipsoid(dvec3(-33.0, 20.0, 2.0), dvec3(6.0, 6.0, 5.0), H::kTumour, L::Tumour,
                              Clip::Liver));
    prims.push_back(ellipsoid(dvec3(18.0, -26.0, 38.0), dvec3(7.0, 6.0, 6.0), H::kTumour, L::Tumour,
                              Clip::Liver));
    // Spine: vertebrae of 19 mm with 6 mm discs; cortex 1.5 mm around cancellous bone; posterior
    // arch, spinal canal, spinous and transverse processes.
    for (int n = 0; n < 6; ++n) {
        const double zc = -kHalfZ + 12.5 + 25.0 * n;
        prims.push_back(cylinder(0.0, 32.0, 13.0, 11.0, zc - 9.5, zc + 9.5, H::kCortical, L::Bone));
        prims.push_back(
            cylinder(0.0, 32.0, 11.5, 9.5, zc - 8.0, zc + 8.0, H::kCancellous, L::Bone));
        prims.push_back(cylinder(0.0, 49.0, 10.0, 8.0, zc - 7.0, zc + 7.0, H::kCortical, L::Bone));
        prims.push_back(capsule(dvec3(0.0, 54.0, zc + 2.0), dvec3(0.0, 61.0, zc - 6.0), 2.5, 2.0,
                                H::kCortical, L::Bone));
        for (const double side : {-1.0, 1.0}) {
            prims.push_back(capsule(dvec3(6.0 * side, 47.0, zc), dvec3(20.0 * side, 45.0, zc + 1.0),
                                    2.5, 2.0, H::kCortical, L::Bone));
        }
    }
    prims.push_back(cylinder(0.0, 48.0, 5.5, 4.5, -kFarMm, kFarMm, H::kCanal, L::Body));
    // Ribs: arcs in the muscle wall from beside the spine round to the front, sloping down.
    constexpr int kRibSegments = 12;
    const double ribInset = kFatMm + 0.5 * kMuscleMm;
    for (int n = 0; n < 5; ++n) {
        const double zStart = 72.0 - 20.0 * n;
        for (const double side : {-1.0, 1.0}) {
            dvec3 prev(0.0);
            for (int s = 0; s <= kRibSegments; ++s) {
                const double f = static_cast<double>(s) / kRibSegments;
                const double theta = 0.55 + f * (2.25 - 0.55);
                const double z = zStart - 40.0 * f;
                const Section sec = bodySection(z);
                const double y =
                    std::min(sec.cy + (sec.b - ribInset) * std::cos(theta), sec.yBack - ribInset);
                const dvec3 p(side * (sec.a - ribInset) * std::sin(theta), y, z);
                if (s > 0) {
                    prims.push_back(capsule(prev, p, 2.8, 2.8, H::kRib, L::Bone));
                }
                prev = p;
            }
        }
    }
    return prims;
}

// Irwin-Hall of 8 uniform 16-bit integers, centred and scaled to unit variance; the key is the
// voxel's linear index, so the value does not depend on which thread computes it.
double noiseSample(std::uint64_t linear, std::uint32_t seedKey) {
    const auto lo = static_cast<std::uint32_t>(linear);
    const auto hi = static_cast<std::uint32_t>(linear >> 32);
    // All 64 index bits enter the key, so the noise has no period below 2^32 voxels.
    const std::uint32_t key = lowbias32(lo ^ lowbias32(hi ^ seedKey));
    std::uint32_t sum = 0;
    for (std::uint32_t m = 0; m < 4; ++m) {
        const std::uint32_t h = lowbias32(key + 0x9e3779b9U * (m + 1U));
        sum += (h & 0xffffU) + (h >> 16);
    }
    constexpr double kN = 65536.0;
    constexpr double kMean = 8.0 * (kN - 1.0) * 0.5;
    const double sd = std::sqrt(8.0 * (kN * kN - 1.0) / 12.0);
    return (static_cast<double>(sum) - kMean) / sd;
}

std::int16_t toInt16(double hu) {
    return static_cast<std::int16_t>(std::clamp(std::lround(hu), -32768L, 32767L));
}

}  // namespace

PhantomOptions phantomOptionsForDims(ivec3 dims, std::uint32_t seed, bool noise) {
    PhantomOptions o;
    o.dims = dims;
    o.spacingMm = dvec3(kExtentX / std::max(dims.x, 1), kExtentY / std::max(dims.y, 1),
                        kExtentZ / std::max(dims.z, 1));
    o.seed = seed;
    o.noise = noise;
    return o;
}

Phantom makeAbdominalPhantom(const PhantomOptions& options) {
    const ivec3 n = options.dims;
    for (int a = 0; a < 3; ++a) {
        if (n[a] < 1 || n[a] > 65536) {
            throw std::invalid_argument("makeAbdominalPhantom: dims must be 1..65536 per axis");
        }
        if (!(options.spacingMm[a] > 0.0) || !std::isfinite(options.spacingMm[a])) {
            throw std::invalid_argument("makeAbdominalPhantom: spacing must be finite and > 0 mm");
        }
    }
    const std::vector<Prim> prims = buildAnatomy();
    // Canonical voxel size and centre-of-voxel coordinates (anatomy fills the box for any dims).
    const dvec3 voxelMm(kExtentX / n.x, kExtentY / n.y, kExtentZ / n.z);
    const dvec3 centreIndex = (dvec3(n) - 1.0) * 0.5;
    const double margin = 2.0 * (voxelMm.x + voxelMm.y + voxelMm.z) + 3.0;  // >= w/2 + blend
    const std::uint32_t seedKey = lowbias32(options.seed * 0x9e3779b9U + 0x632be5abU);

    const std::size_t nx = static_cast<std::size_t>(n.x);
    const std::size_t sliceSize = nx * static_cast<std::size_t>(n.y);
    std::vector<std::int16_t> ct(sliceSize * static_cast<std::size_t>(n.z));
    std::vector<std::int16_t> labels(ct.size());

    tbb::parallel_for(tbb::blocked_range<int>(0, n.z), [&](const tbb::blocked_range<int>& range) {
        std::vector<std::size_t> slicePrims;
        std::vector<std::size_t> rowPrims;
        for (int k = range.begin(); k != range.end(); ++k) {
            const double z = (k - centreIndex.z) * voxelMm.z;
            slicePrims.clear();
            for (std::size_t q = 0; q < prims.size(); ++q) {
                if (z >= prims[q].lo.z - margin && z <= prims[q].hi.z + margin) {
                    slicePrims.push_back(q);
                }
            }
            for (int j = 0; j < n.y; ++j) {
                const double y = (j - centreIndex.y) * voxelMm.y;
                rowPrims.clear();
                for (const std::size_t q : slicePrims) {
                    if (y >= prims[q].lo.y - margin && y <= prims[q].hi.y + margin) {
                        rowPrims.push_back(q);
                    }
                }
                const std::size_t rowStart =
                    static_cast<std::size_t>(k) * sliceSize + static_cast<std::size_t>(j) * nx;
                for (int i = 0; i < n.x; ++i) {
                    const dvec3 p((i - centreIndex.x) * voxelMm.x, y, z);
                    double hu = PhantomHu::kAir;
                    PhantomLabel label = PhantomLabel::Air;
                    for (const std::size_t q : rowPrims) {
                        const Prim& prim = prims[q];
                        if (p.x < prim.lo.x - margin || p.x > prim.hi.x + margin) {
                            continue;
                        }
                        const Sd s = evalPrim(prim, p);
                        const double w = std::abs(s.n.x) * voxelMm.x + std::abs(s.n.y) * voxelMm.y +
                                         std::abs(s.n.z) * voxelMm.z;
                        const double coverage = std::clamp(0.5 - s.d / w, 0.0, 1.0);
                        if (coverage > 0.0) {
                            hu += coverage * (prim.hu - hu);
                        }
                        if (s.d <= 0.0) {
                            label = prim.label;
                        }
                    }
                    const std::size_t at = rowStart + static_cast<std::size_t>(i);
                    if (options.noise) {
                        hu += PhantomHu::kNoiseSigma * noiseSample(at, seedKey);
                    }
                    ct[at] = toInt16(hu);
                    labels[at] = static_cast<std::int16_t>(label);
                }
            }
        }
    });

    const VolumeGeometry geometry = centredGeometry(n, options.spacingMm);
    VolumeInfo ctInfo;
    ctInfo.modality = "CT";
    ctInfo.description = "built-in abdominal phantom (seed " + std::to_string(options.seed) +
                         (options.noise ? ")" : ", noise-free)");
    ctInfo.valueUnit = "HU";
    ctInfo.windowCenter = 40.0;
    ctInfo.windowWidth = 400.0;
    VolumeInfo labelInfo;
    labelInfo.description = "built-in abdominal phantom labels";
    labelInfo.valueUnit = "label";
    Phantom out;
    out.ct = Volume::fromInt16(geometry, std::move(ct), ctInfo);
    out.labels = Volume::fromInt16(geometry, std::move(labels), labelInfo);
    return out;
}

}  // namespace focal::synthetic
