// The built-in abdominal phantom: deterministic bytes (seed, thread count), per-label value
// statistics, label fractions and noise sigma in the intended ranges, any dims.
// Sizes stay small (<= 128 x 128 x 30) so the suite is fast under ASan; ranges come from PhantomHu.
#include "renderer/synthetic/phantom.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace focal::synthetic {
namespace {

constexpr int kLabelCount = 8;

struct Stats {
    double count = 0.0;
    double sum = 0.0;
    double sum2 = 0.0;
    void add(double v) {
        count += 1.0;
        sum += v;
        sum2 += v * v;
    }
    double mean() const { return count > 0.0 ? sum / count : 0.0; }
    double sd() const {
        return count > 1.0 ? std::sqrt(std::max(0.0, sum2 / count - mean() * mean())) : 0.0;
    }
};

int labelAt(const Volume& labels, std::size_t at) {
    return labels.int16Voxels()[at];
}

// Voxels whose 6 neighbours carry the same label (away from every label boundary).
std::vector<bool> interiorMask(const Volume& labels) {
    const ivec3 n = labels.dims();
    std::vector<bool> inside(labels.voxelCount(), false);
    for (int k = 1; k + 1 < n.z; ++k) {
        for (int j = 1; j + 1 < n.y; ++j) {
            for (int i = 1; i + 1 < n.x; ++i) {
                const float l = labels.value(i, j, k);
                inside[labels.linearIndex(i, j, k)] =
                    labels.value(i - 1, j, k) == l && labels.value(i + 1, j, k) == l &&
                    labels.value(i, j - 1, k) == l && labels.value(i, j + 1, k) == l &&
                    labels.value(i, j, k - 1) == l && labels.value(i, j, k + 1) == l;
            }
        }
    }
    return inside;
}

// The 128 x 128 x 30 pair (noisy, noise-free; seed 5) is built once for the statistics tests.
const Phantom& medium(bool noise) {
    static const Phantom noisy =
        makeAbdominalPhantom(phantomOptionsForDims({128, 128, 30}, 5, true));
    static const Phantom clean =
        makeAbdominalPhantom(phantomOptionsForDims({128, 128, 30}, 5, false));
    return noise ? noisy : clean;
}

TEST(Phantom, SameSeedGivesSameBytes) {
    const auto a = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 7));
    const auto b = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 7));
    EXPECT_EQ(a.ct->int16Voxels(), b.ct->int16Voxels());
    EXPECT_EQ(a.labels->int16Voxels(), b.labels->int16Voxels());
    EXPECT_EQ(a.ct->contentHash(), b.ct->contentHash());
    EXPECT_EQ(a.labels->contentHash(), b.labels->contentHash());
}

TEST(Phantom, DifferentSeedChangesOnlyTheNoise) {
    const auto a = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 7));
    const auto b = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 8));
    EXPECT_NE(a.ct->contentHash(), b.ct->contentHash());
    std::size_t differing = 0;
    for (std::size_t v = 0; v < a.ct->voxelCount(); ++v) {
        differing += a.ct->int16Voxels()[v] != b.ct->int16Voxels()[v] ? 1U : 0U;
    }
    // sigma 12 HU: two independent draws agree after rounding in only a few % of voxels.
    EXPECT_GT(differing, a.ct->voxelCount() * 9 / 10);
    EXPECT_EQ(a.labels->int16Voxels(), b.labels->int16Voxels());
    const auto c = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 7, false));
    const auto d = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 8, false));
    EXPECT_EQ(c.ct->int16Voxels(), d.ct->int16Voxels());
}

TEST(Phantom, OneThreadAndEightThreadsGiveSameBytes) {
    const PhantomOptions options = phantomOptionsForDims({96, 80, 24}, 3);
    Phantom one;
    Phantom eight;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = makeAbdominalPhantom(options);
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 8);
        eight = makeAbdominalPhantom(options);
    }
    EXPECT_EQ(one.ct->int16Voxels(), eight.ct->int16Voxels());
    EXPECT_EQ(one.labels->int16Voxels(), eight.labels->int16Voxels());
}

TEST(Phantom, GeometryIsTheRequestedGrid) {
    const auto p = makeAbdominalPhantom(PhantomOptions{{40, 30, 10}, {1.0, 2.0, 3.0}, 1, true});
    for (const auto& v : {p.ct, p.labels}) {
        EXPECT_EQ(v->dims(), ivec3(40, 30, 10));
        EXPECT_EQ(v->spacingMm(), dvec3(1.0, 2.0, 3.0));
        EXPECT_EQ(v->voxelType(), VoxelType::Int16);
        EXPECT_NEAR(glm::length(v->centreWorld()), 0.0, 1e-9);
    }
    EXPECT_EQ(p.ct->info().modality, "CT");
    const PhantomOptions o = phantomOptionsForDims({64, 64, 16});
    EXPECT_DOUBLE_EQ(o.spacingMm.x * 64, 0.7 * 256);
    EXPECT_DOUBLE_EQ(o.spacingMm.z * 16, 2.5 * 60);
    const PhantomOptions def;
    EXPECT_EQ(def.dims, ivec3(256, 256, 60));
    EXPECT_EQ(phantomOptionsForDims(def.dims).spacingMm, def.spacingMm);
}

TEST(Phantom, LabelsArePresentWithPlausibleFractions) {
    const Phantom& p = medium(true);
    std::array<double, kLabelCount> fraction{};
    for (const std::int16_t l : p.labels->int16Voxels()) {
        ASSERT_GE(l, 0);
        ASSERT_LT(l, kLabelCount);
        fraction[static_cast<std::size_t>(l)] += 1.0 / static_cast<double>(p.labels->voxelCount());
    }
    struct Range {
        PhantomLabel label;
        double lo;
        double hi;
    };
    // Default-size fractions (measured): air 49.5 %, fat 27.6 %, muscle 8.5 %, liver 8.0 %,
    // body 3.2 %, bone 2.0 %, vessel 1.0 %, tumour 0.09 %.
    for (const Range& r :
         {Range{PhantomLabel::Air, 0.35, 0.65}, Range{PhantomLabel::Fat, 0.15, 0.40},
          Range{PhantomLabel::Muscle, 0.04, 0.15}, Range{PhantomLabel::Liver, 0.04, 0.15},
          Range{PhantomLabel::Body, 0.01, 0.08}, Range{PhantomLabel::Bone, 0.01, 0.05},
          Range{PhantomLabel::Vessel, 0.003, 0.03}, Range{PhantomLabel::Tumour, 0.0003, 0.005}}) {
        const double f = fraction[static_cast<std::size_t>(r.label)];
        EXPECT_GE(f, r.lo) << "label " << static_cast<int>(r.label);
        EXPECT_LE(f, r.hi) << "label " << static_cast<int>(r.label);
    }
    // Air surrounds the body: every corner column is air.
    const ivec3 n = p.labels->dims();
    for (int k = 0; k < n.z; ++k) {
        EXPECT_EQ(p.labels->value(0, 0, k), 0.0f);
        EXPECT_EQ(p.labels->value(n.x - 1, n.y - 1, k), 0.0f);
    }
}

TEST(Phantom, ValueStatisticsPerLabelAreInTheirRanges) {
    const Phantom& p = medium(true);
    const std::vector<bool> inside = interiorMask(*p.labels);
    std::array<Stats, kLabelCount> all{};
    std::array<Stats, kLabelCount> interior{};
    for (std::size_t v = 0; v < p.ct->voxelCount(); ++v) {
        const auto l = static_cast<std::size_t>(labelAt(*p.labels, v));
        all[l].add(p.ct->valueAt(v));
        if (inside[v]) {
            interior[l].add(p.ct->valueAt(v));
        }
    }
    struct Range {
        PhantomLabel label;
        double meanLo;
        double meanHi;
        double sdHi;  // spread over the label's interior voxels
    };
    using H = PhantomHu;
    for (const Range& r : {Range{PhantomLabel::Air, H::kAir - 2.0, H::kAir + 2.0, 14.0},
                           Range{PhantomLabel::Fat, H::kFat - 10.0, H::kFat + 10.0, 25.0},
                           Range{PhantomLabel::Muscle, H::kMuscle - 15.0, H::kMuscle + 15.0, 30.0},
                           Range{PhantomLabel::Liver, H::kLiver - 8.0, H::kLiver + 8.0, 20.0},
                           Range{PhantomLabel::Tumour, H::kTumour - 10.0, H::kTumour + 15.0, 25.0},
                           Range{PhantomLabel::Vessel, 170.0, 250.0, 40.0},
                           Range{PhantomLabel::Bone, 250.0, 750.0, 260.0},
                           Range{PhantomLabel::Body, 15.0, 170.0, 70.0}}) {
        const Stats& s = interior[static_cast<std::size_t>(r.label)];
        ASSERT_GT(s.count, 10.0) << "label " << static_cast<int>(r.label);
        EXPECT_GE(s.mean(), r.meanLo) << "label " << static_cast<int>(r.label);
        EXPECT_LE(s.mean(), r.meanHi) << "label " << static_cast<int>(r.label);
        EXPECT_LE(s.sd(), r.sdHi) << "label " << static_cast<int>(r.label);
    }
    // Whole labels (partial-volume edges included) keep their order: tumours are hypodense in
    // the liver, contrast-enhanced vessels are brighter than the liver, bone brightest.
    const auto mean = [&](PhantomLabel l) { return all[static_cast<std::size_t>(l)].mean(); };
    EXPECT_LT(mean(PhantomLabel::Tumour), mean(PhantomLabel::Liver) - 40.0);
    EXPECT_GT(mean(PhantomLabel::Vessel), mean(PhantomLabel::Liver) + 50.0);
    EXPECT_GT(mean(PhantomLabel::Bone), mean(PhantomLabel::Vessel) + 100.0);
    EXPECT_LT(mean(PhantomLabel::Fat), mean(PhantomLabel::Muscle) - 100.0);
    EXPECT_LT(mean(PhantomLabel::Air), -950.0);
}

TEST(Phantom, NoiseIsCenteredWithItsSigmaInHomogeneousRegions) {
    const Phantom& a = medium(true);
    const Phantom& b = medium(false);
    const std::vector<bool> inside = interiorMask(*b.labels);
    Stats difference;
    Stats liver;
    Stats air;
    for (std::size_t v = 0; v < a.ct->voxelCount(); ++v) {
        difference.add(a.ct->valueAt(v) - b.ct->valueAt(v));
        // Homogeneous: noise-free value is the material's nominal HU and no label edge is near.
        if (inside[v] && b.ct->valueAt(v) == static_cast<float>(PhantomHu::kLiver)) {
            liver.add(a.ct->valueAt(v));
        }
        if (inside[v] && b.ct->valueAt(v) == static_cast<float>(PhantomHu::kAir)) {
            air.add(a.ct->valueAt(v));
        }
    }
    EXPECT_NEAR(difference.mean(), 0.0, 0.1);
    EXPECT_NEAR(difference.sd(), PhantomHu::kNoiseSigma, 0.3);
    ASSERT_GT(liver.count, 1000.0);
    EXPECT_NEAR(liver.mean(), PhantomHu::kLiver, 0.5);
    EXPECT_NEAR(liver.sd(), PhantomHu::kNoiseSigma, 0.5);
    ASSERT_GT(air.count, 1000.0);
    EXPECT_NEAR(air.sd(), PhantomHu::kNoiseSigma, 0.5);
    // The noise-free phantom is piecewise constant away from label edges: the liver interior
    // carries exactly its nominal value in most voxels.
    Stats cleanLiver;
    for (std::size_t v = 0; v < b.ct->voxelCount(); ++v) {
        if (inside[v] && labelAt(*b.labels, v) == static_cast<int>(PhantomLabel::Liver)) {
            cleanLiver.add(b.ct->valueAt(v) == static_cast<float>(PhantomHu::kLiver) ? 1.0 : 0.0);
        }
    }
    EXPECT_GT(cleanLiver.mean(), 0.8);
}

TEST(Phantom, SmallAndOddDimsWork) {
    for (const ivec3 dims :
         {ivec3(64, 64, 16), ivec3(8, 8, 2), ivec3(1, 1, 1), ivec3(3, 50, 1), ivec3(17, 9, 5)}) {
        const auto p = makeAbdominalPhantom(phantomOptionsForDims(dims, 2));
        ASSERT_EQ(p.ct->dims(), dims);
        EXPECT_GE(p.ct->minValue(), -1100.0f);
        EXPECT_LE(p.ct->maxValue(), 800.0f);
        EXPECT_GE(p.labels->minValue(), 0.0f);
        EXPECT_LT(p.labels->maxValue(), static_cast<float>(kLabelCount));
    }
    // At 64 x 64 x 16 the anatomy is still there: liver, bone and vessels are labelled.
    const auto small = makeAbdominalPhantom(phantomOptionsForDims({64, 64, 16}, 2));
    std::array<int, kLabelCount> count{};
    for (const std::int16_t l : small.labels->int16Voxels()) {
        ++count[static_cast<std::size_t>(l)];
    }
    for (int l = 0; l < kLabelCount; ++l) {
        EXPECT_GT(count[static_cast<std::size_t>(l)], 0) << "label " << l;
    }
}

TEST(Phantom, RejectsUnusableOptions) {
    EXPECT_THROW(makeAbdominalPhantom(PhantomOptions{{0, 8, 8}, {1.0, 1.0, 1.0}, 1, true}),
                 std::invalid_argument);
    EXPECT_THROW(makeAbdominalPhantom(PhantomOptions{{8, 8, 8}, {1.0, -1.0, 1.0}, 1, true}),
                 std::invalid_argument);
    EXPECT_THROW(makeAbdominalPhantom(PhantomOptions{{8, 8, 8}, {1.0, 1.0, NAN}, 1, true}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace focal::synthetic
