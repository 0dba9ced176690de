// The per-ray lattice of METHOD §1: tau_k from the integer k, cells that tile [a, b) exactly with
// lengths in (0, h], midpoints inside their cells, and a lattice that does not depend on how the
// ray is split into segments (so segments and skipping never move a sample).
#include "renderer/sampling/ray_lattice.h"

#include <gtest/gtest.h>

#include <random>

#include "renderer/focal/segments.h"

namespace focal {
namespace {

TEST(RayLattice, TauComesFromTheIntegerNotFromRepeatedAddition) {
    const RayLattice lat(0.046, 0.25);
    EXPECT_DOUBLE_EQ(lat.tau(12000), (12000 + 0.25) * 0.046);
    // Repeated float addition drifts; tau does not.
    float t = static_cast<float>(lat.tau(0));
    for (int k = 0; k < 12000; ++k) {
        t += 0.046f;
    }
    EXPECT_GT(std::abs(static_cast<double>(t) - lat.tau(12000)), 1e-3);
}

TEST(RayLattice, CellsTileTheSegmentExactly) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int trial = 0; trial < 500; ++trial) {
        const double h = 0.01 + 2.0 * u(rng);
        const RayLattice lat(h, u(rng));
        const double a = 500.0 * u(rng) - 100.0;
        const double b = a + 300.0 * u(rng) * u(rng);
        const CellRange r = lat.cells(a, b);
        double sum = 0.0;
        double prevHi = a;
        for (std::int64_t k = r.first; k <= r.last; ++k) {
            const LatticeCell c = lat.cell(k, a, b);
            ASSERT_GT(c.length, 0.0);
            ASSERT_LE(c.length, h + 1e-12 * (1.0 + std::abs(c.hi)));  // rounding of tau only
            ASSERT_EQ(c.lo, prevHi);  // consecutive cells share their border exactly
            ASSERT_GE(c.mid, c.lo);
            ASSERT_LT(c.mid, c.hi);
            prevHi = c.hi;
            sum += c.length;
        }
        if (b > a) {
            ASSERT_EQ(prevHi, b);
            ASSERT_NEAR(sum, b - a, 1e-9 * (1.0 + std::abs(b)));
        } else {
            ASSERT_TRUE(r.empty());
        }
    }
}

TEST(RayLattice, SplittingASegmentKeepsTheLatticePoints) {
    // Cells of [a, c) and [c, b) are the cells of [a, b) cut at c: interior samples do not move.
    const RayLattice lat(0.37, 0.61);
    const double a = 10.05, c = 31.3, b = 57.9;
    const CellRange whole = lat.cells(a, b);
    const CellRange left = lat.cells(a, c);
    const CellRange right = lat.cells(c, b);
    EXPECT_EQ(left.first, whole.first);
    EXPECT_EQ(right.last, whole.last);
    EXPECT_TRUE(left.last == right.first || left.last + 1 == right.first);
    for (std::int64_t k = whole.first + 1; k < left.last; ++k) {
        EXPECT_EQ(lat.cell(k, a, c).mid, lat.cell(k, a, b).mid);
    }
}

TEST(RayLattice, CellOfIsExactAtLatticePoints) {
    const RayLattice lat(0.1, 0.0);
    for (std::int64_t k = -1000; k < 1000; k += 7) {
        EXPECT_EQ(lat.cellOf(lat.tau(k)), k);
    }
    EXPECT_TRUE(lat.cells(5.0, 5.0).empty());
    EXPECT_TRUE(lat.cells(std::nan(""), 5.0).empty());
}

TEST(Segments, FrontTreatmentsAndOrder) {
    const DInterval box{0.0, 100.0};
    const std::optional<DInterval> focal = DInterval{40.0, 60.0};
    SegmentList s = buildSegments(box, focal, ContextMode::Boundary, FrontTreatment::Auto, 0.3f);
    ASSERT_EQ(s.count, 3);
    EXPECT_EQ(s.items[0].role, SegmentRole::Front);
    EXPECT_EQ(s.items[0].t1, 40.0);
    EXPECT_EQ(s.items[0].opacityFactor, 1.0f);  // boundary's default: composite
    EXPECT_EQ(s.items[1].role, SegmentRole::Focal);
    EXPECT_EQ(s.items[2].t0, 60.0);
    s = buildSegments(box, focal, ContextMode::Iso, FrontTreatment::Auto, 0.3f);
    ASSERT_EQ(s.count, 2);  // iso's default: cut
    EXPECT_EQ(s.items[0].role, SegmentRole::Focal);
    s = buildSegments(box, focal, ContextMode::Dvr, FrontTreatment::Ghost, 0.3f);
    ASSERT_EQ(s.count, 3);
    EXPECT_EQ(s.items[0].opacityFactor, 0.3f);
    s = buildSegments(box, focal, ContextMode::Off, FrontTreatment::Auto, 0.3f);
    ASSERT_EQ(s.count, 1);
    EXPECT_EQ(s.items[0].role, SegmentRole::Focal);
    s = buildSegments(box, std::nullopt, ContextMode::Off, FrontTreatment::Auto, 0.3f);
    EXPECT_EQ(s.count, 0);
    s = buildSegments(DInterval{-5.0, 20.0}, std::nullopt, ContextMode::Dmip, FrontTreatment::Auto,
                      0.3f);
    ASSERT_EQ(s.count, 1);
    EXPECT_EQ(s.items[0].t0, 0.0);  // the eye is inside the box
    // A focal interval that ends before the box contributes nothing.
    s = buildSegments(box, DInterval{-20.0, -10.0}, ContextMode::Dvr, FrontTreatment::Cut, 0.3f);
    ASSERT_EQ(s.count, 1);
    EXPECT_EQ(s.items[0].role, SegmentRole::Back);
}

}  // namespace
}  // namespace focal
