// Volume: the scalar field the renderer samples, with its patient-frame geometry (METHOD §0).
// worldFromIndex(i) = origin + D * diag(spacing) * i; voxel centres at integer index coordinates.
// Voxels are int16 when the source is integer within range, float otherwise. Immutable once built.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/core/math.h"

namespace focal {

enum class VoxelType : std::uint8_t { Int16, Float32 };

// Geometry of the voxel grid in the patient frame (LPS, mm), as ITK gives it.
struct VolumeGeometry {
    ivec3 dims{0};
    dvec3 spacingMm{1.0};
    dvec3 originMm{0.0};
    dmat3 direction{1.0};  // columns are the index axes' unit directions in world space
};

// One message a reader library (ITK, GDCM) printed during the load, and how often it came.
struct ReaderWarning {
    std::string text;
    std::uint64_t count = 0;
};

// Facts about where the data came from; never patient identifiers.
struct VolumeInfo {
    std::string modality;     // "CT", "MR", ... or empty
    std::string description;  // short: format, series description, source name
    std::string valueUnit = "HU";
    std::vector<std::string> warnings;    // tilt, spacing groups, NaN replacement, ...
    std::uint64_t nonFiniteReplaced = 0;  // NaN/Inf voxels replaced on load
    double windowCenter = 0.0;            // from the header, 0/0 when absent
    double windowWidth = 0.0;
    // What ITK and GDCM printed while loading, de-duplicated, first seen first (docs/IO.md).
    std::vector<ReaderWarning> readerWarnings;
};

class Volume {
public:
    // Throws std::invalid_argument when dims/spacing/direction are unusable or the voxel count
    // does not match: these are programmer errors here, io validates user data before calling.
    static std::shared_ptr<const Volume> fromInt16(const VolumeGeometry& geometry,
                                                   std::vector<std::int16_t> voxels,
                                                   VolumeInfo info = {});
    static std::shared_ptr<const Volume> fromFloat(const VolumeGeometry& geometry,
                                                   std::vector<float> voxels, VolumeInfo info = {});

    const VolumeGeometry& geometry() const { return m_geometry; }
    ivec3 dims() const { return m_geometry.dims; }
    dvec3 spacingMm() const { return m_geometry.spacingMm; }
    double minSpacingMm() const;  // s_min: "one voxel" in a setting
    const VolumeInfo& info() const { return m_info; }
    VoxelType voxelType() const { return m_type; }

    // A = D * diag(s); worldFromIndex = [A | o].
    const dmat4& worldFromIndex() const { return m_worldFromIndex; }
    const dmat4& indexFromWorld() const { return m_indexFromWorld; }
    const dmat3& worldFromIndexLinear() const { return m_A; }     // A
    const dmat3& indexFromWorldLinear() const { return m_Ainv; }  // A^-1
    dvec3 worldFromIndex(const dvec3& index) const;
    dvec3 indexFromWorld(const dvec3& world) const;

    // The ray domain [-0.5, n - 0.5] per axis, in index space.
    Box3 indexBox() const;
    // Centre of the index box in world mm (presets anchor positions relative to it).
    dvec3 centreWorld() const;
    // Half the box diagonal in world mm.
    double boundingRadiusMm() const;

    std::size_t voxelCount() const { return m_count; }
    std::size_t linearIndex(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(m_geometry.dims.x) *
                   (static_cast<std::size_t>(j) +
                    static_cast<std::size_t>(m_geometry.dims.y) * static_cast<std::size_t>(k));
    }
    // Voxel value at integer index (must be inside).
    float value(int i, int j, int k) const { return valueAt(linearIndex(i, j, k)); }
    float valueAt(std::size_t linear) const {
        return m_type == VoxelType::Int16 ? static_cast<float>(m_i16[linear]) : m_f32[linear];
    }
    // Voxel value with index clamped to the grid (clamp-to-edge).
    float valueClamped(int i, int j, int k) const;

    // f(x): trilinear at clamp(x, 0, n-1) per axis, nested lerp (METHOD §0). T = float or double.
    float sample(const vec3& index) const;
    double sample(const dvec3& index) const;

    // Raw storage; exactly one is non-empty.
    const std::vector<std::int16_t>& int16Voxels() const { return m_i16; }
    const std::vector<float>& floatVoxels() const { return m_f32; }

    // Range of the finite voxel values.
    float minValue() const { return m_min; }
    float maxValue() const { return m_max; }
    // 64-bit hash of geometry + voxels: the cache key for derived data and the sidecar's content
    // id.
    std::uint64_t contentHash() const { return m_hash; }

private:
    Volume() = default;
    void finish();

    VolumeGeometry m_geometry;
    VolumeInfo m_info;
    VoxelType m_type = VoxelType::Float32;
    std::vector<std::int16_t> m_i16;
    std::vector<float> m_f32;
    std::size_t m_count = 0;
    dmat3 m_A{1.0};
    dmat3 m_Ainv{1.0};
    dmat4 m_worldFromIndex{1.0};
    dmat4 m_indexFromWorld{1.0};
    float m_min = 0.0f;
    float m_max = 0.0f;
    std::uint64_t m_hash = 0;
};

using VolumePtr = std::shared_ptr<const Volume>;

}  // namespace focal
