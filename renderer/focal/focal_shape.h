// FocalShape: the user-placed convex region of detail (METHOD §6): a pose plus one of five shapes,
// exact ray intersection [f_in, f_out] in the local frame, point containment and screen bounds.
// Choices: double internally, boundary inclusive, zero/non-finite size = empty shape, t in mm.
#pragma once

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <optional>
#include <string_view>
#include <variant>

#include "renderer/core/camera.h"
#include "renderer/core/math.h"

namespace focal {

// worldFromLocal = translate(centreMm) * rotation; the local axes are the shape's axes.
// sizeMm are the full extents along the local axes (a sphere uses sizeMm.x as its diameter).
struct Pose {
    dvec3 centreMm{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // (w, x, y, z), unit
    dvec3 sizeMm{20.0};
    bool operator==(const Pose&) const = default;
};

// Euler angles in degrees, (x, y, z): rotation = Rz(z) * Ry(y) * Rx(x) (rotate about the world x
// axis first, then y, then z). eulerDegFromRotation returns x, z in (-180, 180], y in [-90, 90].
glm::dquat rotationFromEulerDeg(const dvec3& xyzDeg);
dvec3 eulerDegFromRotation(const glm::dquat& rotation);

enum class ShapeKind : std::uint8_t { Sphere, Ellipsoid, Box, Cylinder, Wedge };
std::string_view toString(ShapeKind k);  // "sphere", "ellipsoid", "box", "cylinder", "wedge"
std::optional<ShapeKind> shapeKindFromString(std::string_view s);

// Wedge cross-sections in the local xy plane (the apex edge is the local z axis through the
// centre; the wedge opens towards local +x, symmetric about the xz plane):
// Sector: the part of the elliptic cylinder (semi-axes sizeMm.x/2, sizeMm.y/2) within the opening
// angle; Prism: the triangle of that sector's apex and its chord (a triangular prism).
enum class WedgeProfile : std::uint8_t { Sector, Prism };
std::string_view toString(WedgeProfile p);  // "sector", "prism"
std::optional<WedgeProfile> wedgeProfileFromString(std::string_view s);

struct Sphere {
    bool operator==(const Sphere&) const = default;
};
struct Ellipsoid {
    bool operator==(const Ellipsoid&) const = default;
};
struct Box {
    bool operator==(const Box&) const = default;
};
struct Cylinder {  // axis = local z, length sizeMm.z, elliptic section sizeMm.x by sizeMm.y
    bool operator==(const Cylinder&) const = default;
};
struct Wedge {
    double openingDeg = 90.0;  // clamped to [0, 180] so the shape stays convex; 0 is empty
    WedgeProfile profile = WedgeProfile::Sector;
    bool operator==(const Wedge&) const = default;
};
using ShapeParams = std::variant<Sphere, Ellipsoid, Box, Cylinder, Wedge>;

// The parameters of a shape of `kind`; `wedge` is used only when kind is Wedge.
ShapeParams shapeParamsFor(ShapeKind kind, const Wedge& wedge = {});

// Half-open pixel rectangle [x0, x1) x [y0, y1) (x right, y down, as Camera::generateRay).
struct PixelRect {
    int x0 = 0;
    int y0 = 0;
    int x1 = 0;
    int y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    int width() const { return empty() ? 0 : x1 - x0; }
    int height() const { return empty() ? 0 : y1 - y0; }
    bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

class FocalShape {
public:
    FocalShape();  // a 20 mm sphere at the origin
    FocalShape(const Pose& pose, const ShapeParams& params);

    const Pose& pose() const { return m_pose; }
    const ShapeParams& params() const { return m_params; }
    ShapeKind kind() const { return m_kind; }
    void setPose(const Pose& pose);
    void setParams(const ShapeParams& params);
    // True when the shape has no volume (a used size is zero, negative or not finite, a wedge
    // opening of 0, or a non-finite pose): it contains nothing and no ray meets it.
    bool isEmpty() const { return m_empty; }

    // The ray's parameter interval inside the shape, [max(f_in, 0), f_out] (an eye inside gives
    // t0 = 0), t in mm along ray.direction (which should be unit; any non-zero length works, t
    // then counts multiples of it). nullopt when the ray misses, only grazes (zero length), the
    // shape lies behind the origin or is empty. Both ends are finite (|t| <= kMaxT).
    std::optional<DInterval> intersect(const DRay& ray) const;
    std::optional<Interval> intersect(const Ray& ray) const;

    // Whether the world point (mm) lies in the closed shape.
    bool contains(const dvec3& worldMm) const;

    // Axis-aligned world box containing the shape (empty shape: lo = hi = centre).
    DBox3 worldBounds() const;

    // Every pixel of a width x height image whose generateRay() meets the shape lies inside the
    // returned rectangle (clamped to the image). Exact up to one pixel for a sphere; otherwise
    // the projection of the local bounding box; the whole image when the shape reaches behind a
    // perspective eye. Empty for an empty shape or one entirely off screen.
    PixelRect screenBounds(const Camera& camera, int width, int height) const;

    // Same pose and parameters (what a preset round trip must preserve).
    bool operator==(const FocalShape& o) const {
        return m_pose == o.m_pose && m_params == o.m_params;
    }

    static constexpr double kMaxT = 1.0e30;

    // The unit frame intersect() works in, for a backend that repeats it (renderer/gl): a world
    // point x maps to unitScale() * (localFromWorld() * (x - centre)); the wedge's half opening
    // as its cosine and sine.
    const dmat3& localFromWorld() const { return m_localFromWorld; }
    const dvec3& unitScale() const { return m_invHalf; }
    double wedgeHalfCos() const { return m_wedgeCos; }
    double wedgeHalfSin() const { return m_wedgeSin; }

private:
    void update();

    Pose m_pose;
    ShapeParams m_params;
    ShapeKind m_kind = ShapeKind::Sphere;
    bool m_empty = false;
    dmat3 m_localFromWorld{1.0};  // rotation^T
    dvec3 m_halfMm{10.0};         // the half extents the shape uses (sphere: radius x 3)
    dvec3 m_invHalf{0.1};
    double m_wedgeCos = 0.0;  // cos and sin of half the opening angle
    double m_wedgeSin = 1.0;
};

}  // namespace focal
