// Adaptive interactive quality: the level rules and the per-backend time-per-ray average.
// METHOD: none (docs/GUI.md). A level is allowed while both sides of its image keep
// kAdaptiveMinSidePx; an unknown time per ray picks the coarsest allowed level.
#include "app/core/adaptive_quality.h"

#include <cmath>

#include "app/core/render_service.h"

namespace focal::app {

namespace {

bool allowed(int level, int width, int height) {
    return level == 1 ||
           (width / level >= kAdaptiveMinSidePx && height / level >= kAdaptiveMinSidePx);
}

bool known(double msPerRay) {
    return std::isfinite(msPerRay) && msPerRay > 0.0;
}

}  // namespace

std::int64_t raysAtLevel(int width, int height, int downscale) {
    return static_cast<std::int64_t>(width / downscale) *
           static_cast<std::int64_t>(height / downscale);
}

int interactiveLevel(double msPerRay, int width, int height, double targetMs) {
    int coarsest = 1;
    for (int level : kAdaptiveLevels) {
        if (allowed(level, width, height)) {
            coarsest = level;
        }
    }
    if (!known(msPerRay)) {
        return coarsest;
    }
    for (int level : kAdaptiveLevels) {
        if (allowed(level, width, height) &&
            msPerRay * static_cast<double>(raysAtLevel(width, height, level)) <= targetMs) {
            return level;
        }
    }
    return coarsest;
}

std::vector<int> settleLevels(bool gpu, double msPerRay, int width, int height, double targetMs) {
    if (!gpu || !known(msPerRay)) {
        return progressiveLevels(width, height);
    }
    const int level = interactiveLevel(msPerRay, width, height, targetMs);
    if (level == 1) {
        return {1};
    }
    return {level, 1};
}

void RayTimeEstimate::add(double frameMs, std::int64_t rays) {
    if (!(std::isfinite(frameMs) && frameMs > 0.0) || rays <= 0) {
        return;
    }
    const double sample = frameMs / static_cast<double>(rays);
    m_msPerRay = m_msPerRay > 0.0 ? kWeight * sample + (1.0 - kWeight) * m_msPerRay : sample;
}

}  // namespace focal::app
