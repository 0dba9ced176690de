// The fixed per-ray sample lattice of METHOD §1: tau_k = (k + j) * h from the integer k, cells
// [tau_k, tau_k+1) ∩ [a, b) with one midpoint sample and length dt_k in (0, h].
// Lattice arithmetic is double for every precision (k reaches 1e7 at h = 1e-4 voxel, where float
// k + j would lose j); cells of zero or negative computed length are dropped, never sampled.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace focal {

// One clipped cell: [lo, hi), its midpoint sample and length (all in mm along the ray).
struct LatticeCell {
    double lo = 0.0;
    double hi = 0.0;
    double mid = 0.0;
    double length = 0.0;
};

// Inclusive range of cell indices [first, last]; empty when last < first.
struct CellRange {
    std::int64_t first = 0;
    std::int64_t last = -1;
    bool empty() const { return last < first; }
    std::int64_t count() const { return empty() ? 0 : last - first + 1; }
};

class RayLattice {
public:
    // h > 0 (mm), jitter in [0, 1).
    RayLattice(double stepMm, double jitter) : m_h(stepMm), m_invH(1.0 / stepMm), m_j(jitter) {}

    double step() const { return m_h; }
    double jitter() const { return m_j; }

    // tau_k = (k + j) * h, from the integer k every time (never by repeated addition).
    double tau(std::int64_t k) const { return (static_cast<double>(k) + m_j) * m_h; }

    // The k with tau_k <= t < tau_k+1 (rounding of the division corrected exactly).
    std::int64_t cellOf(double t) const {
        constexpr double kLimit = 4.0e18;
        double q = std::floor(t * m_invH - m_j);  // estimate; corrected exactly below
        if (!(q > -kLimit)) {
            q = -kLimit;  // also NaN
        }
        if (q > kLimit) {
            q = kLimit;
        }
        std::int64_t k = static_cast<std::int64_t>(q);
        while (k > -static_cast<std::int64_t>(kLimit) && tau(k) > t) {
            --k;
        }
        while (k < static_cast<std::int64_t>(kLimit) && !(tau(k + 1) > t)) {
            ++k;
        }
        return k;
    }

    // The smallest k whose interior midpoint (k + 1/2 + j) h is >= t, for the brick walk's run
    // ends. Monotone in t (so runs never overlap or leave gaps); not corrected to the last ulp,
    // which the bricks' one-voxel apron absorbs (METHOD §7). Saturates for |t| beyond 2^62 h.
    std::int64_t firstMidAtOrAfter(double t) const {
        constexpr double kLimit = 4.0e18;
        double q = std::ceil(t * m_invH - 0.5 - m_j);
        q = !(q > -kLimit) ? -kLimit : (q > kLimit ? kLimit : q);  // also NaN
        return static_cast<std::int64_t>(q);
    }

    // The cells that meet [a, b): first contains a, last is the last with tau_k < b.
    CellRange cells(double a, double b) const {
        if (!(b > a) || !std::isfinite(a) || !std::isfinite(b)) {
            return {};
        }
        CellRange r;
        r.first = cellOf(a);
        r.last = cellOf(b);
        if (!(tau(r.last) < b)) {
            --r.last;
        }
        return r;
    }

    // Cell k clipped to [a, b). length <= 0 means "drop it". An interior cell (not cut by a or b)
    // has length exactly h and its midpoint (k + 1/2 + j) h; a cut cell the clipped ones.
    LatticeCell cell(std::int64_t k, double a, double b) const {
        LatticeCell c;
        const double t0 = tau(k);
        const double t1 = tau(k + 1);
        if (t0 >= a && t1 <= b) {
            c.lo = t0;
            c.hi = t1;
            c.length = m_h;
            c.mid = (static_cast<double>(k) + 0.5 + m_j) * m_h;
            return c;
        }
        c.lo = t0 > a ? t0 : a;  // compares, not fmax/fmin: these are libm calls without fast-math
        c.hi = t1 < b ? t1 : b;
        c.length = c.hi - c.lo;
        c.mid = 0.5 * (c.lo + c.hi);
        return c;
    }

private:
    double m_h;
    double m_invH;
    double m_j;
};

}  // namespace focal
