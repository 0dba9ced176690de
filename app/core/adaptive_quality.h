// Adaptive interactive quality of the 3D view (docs/GUI.md, docs/GL.md): while the user drags, one
// downscale level a request, the finest whose predicted time fits the target frame time, predicted
// from the measured time per ray of the backend that draws. METHOD: none (docs/GUI.md).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace focal::app {

// The downscales an interactive frame may use, finest first; finer than progressiveLevels so that
// the level follows the target in smaller steps.
inline constexpr std::array<int, 6> kAdaptiveLevels{1, 2, 3, 4, 6, 8};

// The smallest image side a coarse level keeps (below it the picture says nothing).
inline constexpr int kAdaptiveMinSidePx = 16;

// Rays of a width x height view at downscale f, as the service sizes the image (w / f x h / f).
std::int64_t raysAtLevel(int width, int height, int downscale);

// The finest level of kAdaptiveLevels whose predicted time (msPerRay x its rays) is at most
// targetMs; the coarsest allowed level when none fits or msPerRay is unknown (<= 0, not finite).
// Levels that leave a side under kAdaptiveMinSidePx are not allowed (level 1 always is).
int interactiveLevel(double msPerRay, int width, int height, double targetMs);

// The levels of the frame that follows an interaction (or any request without one) when adaptive
// quality is on. The CPU keeps progressiveLevels. On the GPU: the full frame alone when its
// predicted time is at most targetMs, else interactiveLevel's level and then the full frame;
// progressiveLevels while msPerRay is unknown.
std::vector<int> settleLevels(bool gpu, double msPerRay, int width, int height, double targetMs);

// Measured time per ray of one backend: an exponential moving average over frames (weight
// kWeight for the newest), so one slow frame (a first-frame shader compile) fades within a few.
class RayTimeEstimate {
public:
    static constexpr double kWeight = 0.3;
    // A frame of `rays` rays that took frameMs; ignored when either is not positive or finite.
    void add(double frameMs, std::int64_t rays);
    void reset() { m_msPerRay = 0.0; }
    // 0 while nothing was measured.
    double msPerRay() const { return m_msPerRay; }

private:
    double m_msPerRay = 0.0;
};

}  // namespace focal::app
