// Focal shapes (METHOD §6): the ray goes to the unit shape's frame (rotation^T, half extents) and
// is clipped there by quadrics and planes; unit-frame direction renormalised (huge/tiny sizes).
// Slabs divide instead of multiplying by 1/d (no 0 * inf); quadratics use closest approach.
#include "renderer/focal/focal_shape.h"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace focal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDegToRad = std::numbers::pi / 180.0;

// Parameter span [s0, s1] along the unit-frame ray P + s u.
struct Span {
    double s0 = -kInf;
    double s1 = kInf;
    bool valid() const { return s0 <= s1; }
};

// lo <= p + s d <= hi.
bool clipSlab(double p, double d, double lo, double hi, Span& span) {
    if (d == 0.0) {
        return p >= lo && p <= hi;
    }
    double a = (lo - p) / d;
    double b = (hi - p) / d;
    if (a > b) {
        std::swap(a, b);
    }
    span.s0 = std::max(span.s0, a);
    span.s1 = std::min(span.s1, b);
    return span.valid();
}

// n . (P + s u) <= 0 for a plane through the origin (n in the xy plane).
bool clipHalfSpace(double nx, double ny, const dvec3& p, const dvec3& u, double offset,
                   Span& span) {
    const double np = nx * p.x + ny * p.y - offset;
    const double nu = nx * u.x + ny * u.y;
    if (nu == 0.0) {
        return np <= 0.0;
    }
    const double s = -np / nu;
    if (nu > 0.0) {
        span.s1 = std::min(span.s1, s);
    } else {
        span.s0 = std::max(span.s0, s);
    }
    return span.valid();
}

// |P + s u| <= 1 with |u| = 1: closest approach q = P - (P.u) u, half chord sqrt(1 - |q|^2).
bool clipUnitSphere(const dvec3& p, const dvec3& u, Span& span) {
    const double b = glm::dot(p, u);
    const dvec3 q = p - b * u;
    const double disc = 1.0 - glm::dot(q, q);
    if (!(disc >= 0.0)) {
        return false;
    }
    const double r = std::sqrt(disc);
    span.s0 = std::max(span.s0, -b - r);
    span.s1 = std::min(span.s1, -b + r);
    return span.valid();
}

// x^2 + y^2 <= 1 for the ray's xy projection.
bool clipUnitDisc(const dvec3& p, const dvec3& u, Span& span) {
    const double len2 = u.x * u.x + u.y * u.y;
    if (len2 == 0.0) {
        return p.x * p.x + p.y * p.y <= 1.0;
    }
    const double len = std::sqrt(len2);
    const double wx = u.x / len;
    const double wy = u.y / len;
    const double b = p.x * wx + p.y * wy;
    const double qx = p.x - b * wx;
    const double qy = p.y - b * wy;
    const double disc = 1.0 - (qx * qx + qy * qy);
    if (!(disc >= 0.0)) {
        return false;
    }
    const double r = std::sqrt(disc);
    span.s0 = std::max(span.s0, (-b - r) / len);
    span.s1 = std::min(span.s1, (-b + r) / len);
    return span.valid();
}

bool finite3(const dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

glm::dquat rotationFromEulerDeg(const dvec3& xyzDeg) {
    const glm::dquat qx = glm::angleAxis(xyzDeg.x * kDegToRad, dvec3(1.0, 0.0, 0.0));
    const glm::dquat qy = glm::angleAxis(xyzDeg.y * kDegToRad, dvec3(0.0, 1.0, 0.0));
    const glm::dquat qz = glm::angleAxis(xyzDeg.z * kDegToRad, dvec3(0.0, 0.0, 1.0));
    return glm::normalize(qz * qy * qx);
}

dvec3 eulerDegFromRotation(const glm::dquat& rotation) {
    // m[col][row]; R = Rz(c) Ry(b) Rx(a): R(2,0) = -sin b, R(2,1) = cos b sin a,
    // R(2,2) = cos b cos a, R(1,0) = sin c cos b, R(0,0) = cos c cos b.
    const dmat3 m = glm::mat3_cast(glm::normalize(rotation));
    const double cb = std::hypot(m[0][0], m[0][1]);
    const double b = std::atan2(-m[0][2], cb);  // stable near +-90 deg, unlike asin
    double a = 0.0;
    double c = 0.0;
    if (cb > 1e-12) {
        a = std::atan2(m[1][2], m[2][2]);
        c = std::atan2(m[0][1], m[0][0]);
    } else {
        // Gimbal lock: only a -/+ c is defined; put it all in c. R(0,1) = -sin c, R(1,1) = cos c
        // when a = 0.
        c = std::atan2(-m[1][0], m[1][1]);
    }
    return dvec3(a, b, c) / kDegToRad;
}

std::string_view toString(ShapeKind k) {
    switch (k) {
        case ShapeKind::Sphere:
            return "sphere";
        case ShapeKind::Ellipsoid:
            return "ellipsoid";
        case ShapeKind::Box:
            return "box";
        case ShapeKind::Cylinder:
            return "cylinder";
        case ShapeKind::Wedge:
            return "wedge";
    }
    return "sphere";
}

ShapeParams shapeParamsFor(ShapeKind kind, const Wedge& wedge) {
    switch (kind) {
        case ShapeKind::Sphere:
            return Sphere{};
        case ShapeKind::Ellipsoid:
            return Ellipsoid{};
        case ShapeKind::Box:
            return Box{};
        case ShapeKind::Cylinder:
            return Cylinder{};
        case ShapeKind::Wedge:
            break;
    }
    return wedge;
}

std::optional<ShapeKind> shapeKindFromString(std::string_view s) {
    for (const ShapeKind k : {ShapeKind::Sphere, ShapeKind::Ellipsoid, ShapeKind::Box,
                              ShapeKind::Cylinder, ShapeKind::Wedge}) {
        if (toString(k) == s) {
            return k;
        }
    }
    return std::nullopt;
}

std::string_view toString(WedgeProfile p) {
    return p == WedgeProfile::Prism ? "prism" : "sector";
}

std::optional<WedgeProfile> wedgeProfileFromString(std::string_view s) {
    if (s == "sector") {
        return WedgeProfile::Sector;
    }
    if (s == "prism") {
        return WedgeProfile::Prism;
    }
    return std::nullopt;
}

FocalShape::FocalShape() {
    update();
}

FocalShape::FocalShape(const Pose& pose, const ShapeParams& params)
    : m_pose(pose), m_params(params) {
    update();
}

void FocalShape::setPose(const Pose& pose) {
    m_pose = pose;
    update();
}

void FocalShape::setParams(const ShapeParams& params) {
    m_params = params;
    update();
}

void FocalShape::update() {
    m_kind = static_cast<ShapeKind>(m_params.index());
    const dvec3 half = m_pose.sizeMm * 0.5;
    m_halfMm = m_kind == ShapeKind::Sphere ? dvec3(half.x) : half;
    m_empty = false;
    for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / m_halfMm[a];
        if (!(m_halfMm[a] > 0.0) || !std::isfinite(m_halfMm[a]) || !std::isfinite(inv)) {
            m_empty = true;
        }
        m_invHalf[a] = std::isfinite(inv) ? inv : 0.0;
    }
    const glm::dquat q = m_pose.rotation;
    const double qn = glm::dot(q, q);
    if (!finite3(m_pose.centreMm) || !std::isfinite(qn) || !(qn > 0.0)) {
        m_empty = true;
        m_localFromWorld = dmat3(1.0);
    } else {
        m_localFromWorld = glm::transpose(glm::mat3_cast(glm::normalize(q)));
    }
    m_wedgeCos = 0.0;
    m_wedgeSin = 1.0;
    if (const Wedge* w = std::get_if<Wedge>(&m_params)) {
        const double opening =
            std::isfinite(w->openingDeg) ? std::clamp(w->openingDeg, 0.0, 180.0) : 0.0;
        const double halfRad = 0.5 * opening * kDegToRad;
        m_wedgeCos = std::cos(halfRad);
        m_wedgeSin = std::sin(halfRad);
        const double area = w->profile == WedgeProfile::Prism ? m_wedgeSin * m_wedgeCos : halfRad;
        if (!(area > 1e-12)) {
            m_empty = true;
        }
    }
}

std::optional<DInterval> FocalShape::intersect(const DRay& ray) const {
    if (m_empty) {
        return std::nullopt;
    }
    const dvec3 p = m_invHalf * (m_localFromWorld * (ray.origin - m_pose.centreMm));
    const dvec3 d = m_invHalf * (m_localFromWorld * ray.direction);
    const double k = glm::length(d);  // unit-frame length per mm of t
    if (!finite3(p) || !(k > 0.0) || !std::isfinite(k)) {
        return std::nullopt;
    }
    const dvec3 u = d / k;
    Span span;
    bool hit = false;
    switch (m_kind) {
        case ShapeKind::Sphere:
        case ShapeKind::Ellipsoid:
            hit = clipUnitSphere(p, u, span);
            break;
        case ShapeKind::Box:
            hit = clipSlab(p.x, u.x, -1.0, 1.0, span) && clipSlab(p.y, u.y, -1.0, 1.0, span) &&
                  clipSlab(p.z, u.z, -1.0, 1.0, span);
            break;
        case ShapeKind::Cylinder:
            hit = clipSlab(p.z, u.z, -1.0, 1.0, span) && clipUnitDisc(p, u, span);
            break;
        case ShapeKind::Wedge: {
            const bool prism = std::get<Wedge>(m_params).profile == WedgeProfile::Prism;
            hit = clipSlab(p.z, u.z, -1.0, 1.0, span) &&
                  clipHalfSpace(-m_wedgeSin, m_wedgeCos, p, u, 0.0, span) &&
                  clipHalfSpace(-m_wedgeSin, -m_wedgeCos, p, u, 0.0, span) &&
                  (prism ? clipHalfSpace(1.0, 0.0, p, u, m_wedgeCos, span)
                         : clipUnitDisc(p, u, span));
            break;
        }
    }
    if (!hit) {
        return std::nullopt;
    }
    const double t0 = std::clamp(span.s0 / k, -kMaxT, kMaxT);
    const double t1 = std::clamp(span.s1 / k, -kMaxT, kMaxT);
    DInterval out{std::max(t0, 0.0), t1};
    if (!(out.t1 > out.t0)) {
        return std::nullopt;
    }
    return out;
}

std::optional<Interval> FocalShape::intersect(const Ray& ray) const {
    const std::optional<DInterval> d = intersect(DRay{dvec3(ray.origin), dvec3(ray.direction)});
    if (!d) {
        return std::nullopt;
    }
    const Interval f{static_cast<float>(d->t0), static_cast<float>(d->t1)};
    if (f.empty()) {
        return std::nullopt;
    }
    return f;
}

bool FocalShape::contains(const dvec3& worldMm) const {
    if (m_empty) {
        return false;
    }
    const dvec3 q = m_invHalf * (m_localFromWorld * (worldMm - m_pose.centreMm));
    if (!finite3(q)) {
        return false;
    }
    switch (m_kind) {
        case ShapeKind::Sphere:
        case ShapeKind::Ellipsoid:
            return glm::dot(q, q) <= 1.0;
        case ShapeKind::Box:
            return std::abs(q.x) <= 1.0 && std::abs(q.y) <= 1.0 && std::abs(q.z) <= 1.0;
        case ShapeKind::Cylinder:
            return std::abs(q.z) <= 1.0 && q.x * q.x + q.y * q.y <= 1.0;
        case ShapeKind::Wedge: {
            const bool prism = std::get<Wedge>(m_params).profile == WedgeProfile::Prism;
            const bool sides = -m_wedgeSin * q.x + m_wedgeCos * q.y <= 0.0 &&
                               -m_wedgeSin * q.x - m_wedgeCos * q.y <= 0.0;
            const bool outer = prism ? q.x <= m_wedgeCos : q.x * q.x + q.y * q.y <= 1.0;
            return std::abs(q.z) <= 1.0 && sides && outer;
        }
    }
    return false;
}

DBox3 FocalShape::worldBounds() const {
    if (m_empty) {
        return {m_pose.centreMm, m_pose.centreMm};
    }
    // Row i of worldFromLocal = column i of localFromWorld; |R| * half bounds the oriented box.
    dvec3 extent(0.0);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            extent[i] += std::abs(m_localFromWorld[i][j]) * m_halfMm[j];
        }
    }
    if (m_kind == ShapeKind::Sphere) {
        extent = m_halfMm;
    }
    return {m_pose.centreMm - extent, m_pose.centreMm + extent};
}

PixelRect FocalShape::screenBounds(const Camera& camera, int width, int height) const {
    PixelRect none;
    if (m_empty || width <= 0 || height <= 0) {
        return none;
    }
    const PixelRect all{0, 0, width, height};
    const CameraFrame f = cameraFrame(camera, width, height);
    // Continuous screen range [u0, u1] x [v0, v1] (pixel centre i at i + 0.5).
    double u0 = kInf;
    double u1 = -kInf;
    double v0 = kInf;
    double v1 = -kInf;
    if (m_kind == ShapeKind::Sphere) {
        const dvec3 rel = m_pose.centreMm - f.eyeMm;
        const double r = m_halfMm.x;
        const double x = glm::dot(rel, f.right);
        const double y = glm::dot(rel, f.upOrtho);
        if (f.projection == Projection::Orthographic) {
            const double pxPerMmX = 0.5 * width / f.halfWidth;
            const double pxPerMmY = 0.5 * height / f.halfHeight;
            const double cu = 0.5 * (x / f.halfWidth + 1.0) * width;
            const double cv = 0.5 * (1.0 - y / f.halfHeight) * height;
            u0 = cu - r * pxPerMmX;
            u1 = cu + r * pxPerMmX;
            v0 = cv - r * pxPerMmY;
            v1 = cv + r * pxPerMmY;
        } else {
            const double z = glm::dot(rel, f.forward);
            if (z <= -r) {
                return none;  // behind the eye: every ray has a positive forward component
            }
            if (!(z > r)) {
                return all;  // reaches the eye plane: no finite bound from the tangent planes
            }
            // Planes through the eye containing the up (right) axis and tangent to the sphere.
            const auto tangents = [r, z](double c, double& lo, double& hi) {
                const double dist = std::sqrt(c * c + z * z);
                const double phi = std::atan2(c, z);
                const double spread = std::asin(std::min(1.0, r / dist));
                lo = std::tan(phi - spread);
                hi = std::tan(phi + spread);
            };
            double xlo = 0.0;
            double xhi = 0.0;
            double ylo = 0.0;
            double yhi = 0.0;
            tangents(x, xlo, xhi);
            tangents(y, ylo, yhi);
            u0 = 0.5 * (xlo / f.halfWidth + 1.0) * width;
            u1 = 0.5 * (xhi / f.halfWidth + 1.0) * width;
            v0 = 0.5 * (1.0 - yhi / f.halfHeight) * height;
            v1 = 0.5 * (1.0 - ylo / f.halfHeight) * height;
        }
    } else {
        const dmat3 worldFromLocal = glm::transpose(m_localFromWorld);
        int behind = 0;
        for (int c = 0; c < 8; ++c) {
            const dvec3 local((c & 1) != 0 ? 1.0 : -1.0, (c & 2) != 0 ? 1.0 : -1.0,
                              (c & 4) != 0 ? 1.0 : -1.0);
            const dvec3 world = m_pose.centreMm + worldFromLocal * (local * m_halfMm);
            const ProjectedPoint pp = project(camera, world, width, height);
            if (f.projection == Projection::Perspective && !pp.inFront) {
                ++behind;
                continue;
            }
            u0 = std::min(u0, pp.pixel.x);
            u1 = std::max(u1, pp.pixel.x);
            v0 = std::min(v0, pp.pixel.y);
            v1 = std::max(v1, pp.pixel.y);
        }
        if (behind == 8) {
            return none;  // the convex shape lies in its box, entirely behind the eye plane
        }
        if (behind > 0) {
            return all;
        }
    }
    if (!std::isfinite(u0) || !std::isfinite(u1) || !std::isfinite(v0) || !std::isfinite(v1)) {
        return all;
    }
    // Pixel i is inside when its centre i + 0.5 is in [u0, u1]; one pixel of slack for rounding
    // (float rays, the tangent formula).
    const auto lo = [](double a, int n) {
        return static_cast<int>(std::clamp(std::floor(a - 0.5), 0.0, static_cast<double>(n)));
    };
    const auto hi = [](double a, int n) {
        return static_cast<int>(std::clamp(std::floor(a - 0.5) + 2.0, 0.0, static_cast<double>(n)));
    };
    PixelRect rect{lo(u0, width), lo(v0, height), hi(u1, width), hi(v1, height)};
    if (rect.empty()) {
        return none;
    }
    return rect;
}

}  // namespace focal
