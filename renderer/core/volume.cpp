// Volume construction, geometry and trilinear sampling (METHOD §0).
// Sampling clamps the index to [0, n-1] per axis (clamp-to-edge, as GL does) and uses nested lerp,
// so a constant or linear field is reproduced exactly where float allows.
#include "renderer/core/volume.h"

#include <cstring>
#include <stdexcept>

#include "renderer/core/trilinear.h"

namespace focal {
namespace {

void validateGeometry(const VolumeGeometry& g, std::size_t voxelCount) {
    for (int a = 0; a < 3; ++a) {
        if (g.dims[a] < 1) {
            throw std::invalid_argument("Volume: every dimension must be >= 1");
        }
        if (!(g.spacingMm[a] > 0.0) || !std::isfinite(g.spacingMm[a])) {
            throw std::invalid_argument("Volume: spacing must be finite and > 0 mm");
        }
        if (!std::isfinite(g.originMm[a])) {
            throw std::invalid_argument("Volume: origin must be finite");
        }
    }
    const double det = glm::determinant(g.direction);
    if (!std::isfinite(det) || std::abs(std::abs(det) - 1.0) > 1e-3) {
        throw std::invalid_argument("Volume: direction matrix must be orthonormal");
    }
    const std::size_t expected = static_cast<std::size_t>(g.dims.x) *
                                 static_cast<std::size_t>(g.dims.y) *
                                 static_cast<std::size_t>(g.dims.z);
    if (expected != voxelCount) {
        throw std::invalid_argument("Volume: voxel count does not match dims");
    }
}

// 64-bit multiply-xor hash over 8-byte words (splitmix64 finaliser per word), order-dependent.
std::uint64_t mix64(std::uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return x;
}

std::uint64_t hashBytes(const void* data, std::size_t bytes, std::uint64_t h) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + i, 8);
        h = mix64(h ^ w) + 0x9e3779b97f4a7c15ULL;
    }
    std::uint64_t tail = 0;
    std::memcpy(&tail, p + i, bytes - i);
    return mix64(h ^ tail ^ (static_cast<std::uint64_t>(bytes) << 1));
}

}  // namespace

std::shared_ptr<const Volume> Volume::fromInt16(const VolumeGeometry& geometry,
                                                std::vector<std::int16_t> voxels, VolumeInfo info) {
    validateGeometry(geometry, voxels.size());
    auto v = std::shared_ptr<Volume>(new Volume());
    v->m_geometry = geometry;
    v->m_info = std::move(info);
    v->m_type = VoxelType::Int16;
    v->m_i16 = std::move(voxels);
    v->finish();
    return v;
}

std::shared_ptr<const Volume> Volume::fromFloat(const VolumeGeometry& geometry,
                                                std::vector<float> voxels, VolumeInfo info) {
    validateGeometry(geometry, voxels.size());
    auto v = std::shared_ptr<Volume>(new Volume());
    v->m_geometry = geometry;
    v->m_info = std::move(info);
    v->m_type = VoxelType::Float32;
    v->m_f32 = std::move(voxels);
    v->finish();
    return v;
}

void Volume::finish() {
    const auto& g = m_geometry;
    m_count = m_type == VoxelType::Int16 ? m_i16.size() : m_f32.size();
    m_A = g.direction * dmat3(g.spacingMm.x, 0, 0, 0, g.spacingMm.y, 0, 0, 0, g.spacingMm.z);
    m_Ainv = glm::inverse(m_A);
    m_worldFromIndex = dmat4(m_A);
    m_worldFromIndex[3] = glm::dvec4(g.originMm, 1.0);
    m_indexFromWorld = glm::inverse(m_worldFromIndex);

    float lo = kInfinity;
    float hi = -kInfinity;
    for (std::size_t i = 0; i < m_count; ++i) {
        const float v = valueAt(i);
        if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    if (lo > hi) {  // no finite voxel at all
        lo = hi = 0.0f;
    }
    m_min = lo;
    m_max = hi;

    std::uint64_t h = 0x243f6a8885a308d3ULL;
    h = hashBytes(&g.dims, sizeof(g.dims), h);
    h = hashBytes(&g.spacingMm, sizeof(g.spacingMm), h);
    h = hashBytes(&g.originMm, sizeof(g.originMm), h);
    h = hashBytes(&g.direction, sizeof(g.direction), h);
    h = m_type == VoxelType::Int16 ? hashBytes(m_i16.data(), m_i16.size() * sizeof(std::int16_t), h)
                                   : hashBytes(m_f32.data(), m_f32.size() * sizeof(float), h ^ 1);
    m_hash = h;
}

double Volume::minSpacingMm() const {
    const auto& s = m_geometry.spacingMm;
    return std::min(s.x, std::min(s.y, s.z));
}

dvec3 Volume::worldFromIndex(const dvec3& index) const {
    return m_A * index + m_geometry.originMm;
}

dvec3 Volume::indexFromWorld(const dvec3& world) const {
    return m_Ainv * (world - m_geometry.originMm);
}

Box3 Volume::indexBox() const {
    const vec3 n(m_geometry.dims);
    return {vec3(-0.5f), n - vec3(0.5f)};
}

dvec3 Volume::centreWorld() const {
    return worldFromIndex((dvec3(m_geometry.dims) - 1.0) * 0.5);
}

double Volume::boundingRadiusMm() const {
    return 0.5 * glm::length(dvec3(m_geometry.dims) * m_geometry.spacingMm);
}

float Volume::valueClamped(int i, int j, int k) const {
    const ivec3 n = m_geometry.dims;
    return value(std::clamp(i, 0, n.x - 1), std::clamp(j, 0, n.y - 1), std::clamp(k, 0, n.z - 1));
}

namespace {

template <typename T, typename V>
T trilinear(const V* data, const ivec3& n, const glm::vec<3, T>& index) {
    const std::ptrdiff_t stride[3] = {1, n.x, static_cast<std::ptrdiff_t>(n.x) * n.y};
    const TrilinearCorners<T> k = trilinearCorners(index, n, stride);
    const V* base = data + k.base;
    return trilinearBlend(k, [base](std::ptrdiff_t o) { return static_cast<T>(base[o]); });
}

template <typename T>
T trilinear(const Volume& vol, const glm::vec<3, T>& index) {
    return vol.voxelType() == VoxelType::Int16
               ? trilinear(vol.int16Voxels().data(), vol.dims(), index)
               : trilinear(vol.floatVoxels().data(), vol.dims(), index);
}

}  // namespace

float Volume::sample(const vec3& index) const {
    return trilinear<float>(*this, index);
}

double Volume::sample(const dvec3& index) const {
    return trilinear<double>(*this, index);
}

}  // namespace focal
