// `focal bench` results and their writers (CSV, Markdown, SVG time-vs-error plot with the Pareto
// front per mode) and the convergence study on the analytic scenes with a closed form.
// METHOD §4 (errors vs the reference over covered pixels), §8 (order of the midpoint rule).
// Choices: Pareto per preset on (frame_ms, rmse), both minimised; the fitted order is the least
// squares slope of log(error) on log(h); the error per h is the mean |alpha - exact| over rays
// with stratified jitter (r + 0.5) / R.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace focal::cli {

struct BenchPoint {
    std::string volume;
    std::string preset;
    std::string mode;   // context mode (+ focal mode when a focal region is on)
    std::string sweep;  // "default", "step", "termination", "skipping", "jitter", ...
    std::string value;  // the swept setting's value, as text
    double stepMm = 0.0;
    double stepVoxels = 0.0;
    double terminationEps = 0.0;
    bool skipping = true;
    bool jitter = true;
    int threads = 0;
    int width = 0;
    int height = 0;
    std::string gradientOperator = "zh";
    std::string precision = "float";
    std::string backend = "cpu";  // "cpu" or "gl"
    double frameMs = 0.0;         // median over the views' timed frames, warm-up excluded
    double rmse = 0.0;            // pooled over the views: sqrt(mean of per-view rmse^2)
    double maxAbs = 0.0;          // max over the views
    double psnrDb = 0.0;          // from the pooled rmse (+inf: identical)
    double ssim = 0.0;            // mean over the views (NaN when the image is < 11 x 11)
    double alphaRmse = 0.0;
    double alphaMaxAbs = 0.0;
    std::uint64_t cellsSampled = 0;  // first view, last frame
    bool pareto = false;
    bool isDefault = false;
};

// Marks the points that no other point of the same preset beats in both frame_ms and rmse.
void markPareto(std::vector<BenchPoint>& points);

std::string benchCsv(const std::vector<BenchPoint>& points);
std::string benchMarkdown(const std::vector<BenchPoint>& points);
// Log-log time (x) vs RMSE (y), one colour per preset, Pareto points ringed and joined, the
// 1/255 line drawn. Points with rmse 0 sit on the bottom axis.
std::string benchSvg(const std::vector<BenchPoint>& points, const std::string& title);

// ---- Convergence on analytic scenes (METHOD §8) ----
enum class ConvergenceScene {
    ConstantMedium,        // f constant, alpha 0.3 per mm: alpha = 1 - 0.7^(L / h_ref)
    LinearRampExtinction,  // f = x, alpha_tf linear 0 -> 0.6, h_ref 5 mm: closed-form integral
};
const char* toString(ConvergenceScene s);

struct ConvergenceResult {
    ConvergenceScene scene = ConvergenceScene::ConstantMedium;
    bool doublePrecision = true;
    double exactAlpha = 0.0;
    std::vector<double> stepsVoxels;  // h / s_min
    std::vector<double> errors;       // mean |alpha - exact| (and |colour - exact|, the max)
    double fittedOrder = 0.0;         // slope of log error on log h
};

// The error of the midpoint rule on one analytic scene over h = s_min * stepsVoxels, through
// CpuRenderer::traceRay (double: the exact TF; float: the LUT path).
ConvergenceResult runConvergence(ConvergenceScene scene, bool doublePrecision,
                                 const std::vector<double>& stepsVoxels, int rays = 16);
// Least-squares slope of log(errors) on log(steps); NaN when fewer than 2 positive errors.
double fitOrder(const std::vector<double>& steps, const std::vector<double>& errors);
std::string convergenceMarkdown(const std::vector<ConvergenceResult>& results);

}  // namespace focal::cli
