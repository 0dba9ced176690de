// The convergence study of `focal bench` (METHOD §8): the midpoint rule on a linear-ramp
// extinction with a closed form has fitted order 2 +- 0.2 over h = s_min * {2, 1, 1/2, 1/4, 1/8};
// a constant medium is exact for every h (1e-6); the order fit and the Pareto marking are right.
// Choices: the double path (exact TF) so that float noise cannot flatten the smallest steps.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "app/cli/bench_report.h"

namespace focal::cli {
namespace {

const std::vector<double> kSteps = {2.0, 1.0, 0.5, 0.25, 0.125};

TEST(BenchConvergence, MidpointRuleIsSecondOrderOnALinearRampExtinction) {
    const ConvergenceResult r =
        runConvergence(ConvergenceScene::LinearRampExtinction, true, kSteps);
    ASSERT_EQ(r.errors.size(), kSteps.size());
    for (std::size_t i = 0; i + 1 < r.errors.size(); ++i) {
        EXPECT_GT(r.errors[i], r.errors[i + 1]) << "error must fall with h, i = " << i;
    }
    EXPECT_NEAR(r.fittedOrder, 2.0, 0.2);
    EXPECT_GT(r.exactAlpha, 0.1);
    EXPECT_LT(r.exactAlpha, 0.99);
}

TEST(BenchConvergence, ConstantMediumIsExactForEveryStep) {
    for (bool dbl : {true, false}) {
        const ConvergenceResult r = runConvergence(ConvergenceScene::ConstantMedium, dbl, kSteps);
        for (double e : r.errors) {
            EXPECT_LT(e, 1e-6) << (dbl ? "double" : "float");
        }
    }
}

TEST(BenchConvergence, FitOrderRecoversAPowerLaw) {
    std::vector<double> e;
    for (double h : kSteps) {
        e.push_back(0.3 * std::pow(h, 1.5));
    }
    EXPECT_NEAR(fitOrder(kSteps, e), 1.5, 1e-12);
    EXPECT_TRUE(std::isnan(fitOrder({1.0}, {0.1})));
}

TEST(BenchReport, ParetoKeepsOnlyUndominatedPointsPerPreset) {
    std::vector<BenchPoint> pts(4);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        pts[i].preset = std::string(i < 3 ? "a" : "b");
    }
    pts[0].frameMs = 10;
    pts[0].rmse = 0.01;
    pts[1].frameMs = 20;
    pts[1].rmse = 0.001;
    pts[2].frameMs = 25;
    pts[2].rmse = 0.002;  // dominated by pts[1]
    pts[3].frameMs = 100;
    pts[3].rmse = 0.1;  // alone in its preset
    markPareto(pts);
    EXPECT_TRUE(pts[0].pareto);
    EXPECT_TRUE(pts[1].pareto);
    EXPECT_FALSE(pts[2].pareto);
    EXPECT_TRUE(pts[3].pareto);
    const std::string csv = benchCsv(pts);
    EXPECT_NE(csv.find("frame_ms"), std::string::npos);
    EXPECT_NE(csv.find("rmse"), std::string::npos);
    const std::string svg = benchSvg(pts, "t");
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

}  // namespace
}  // namespace focal::cli
