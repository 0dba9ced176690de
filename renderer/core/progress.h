// Progress reporting and cooperative cancellation for long stages (loading, feature extraction).
// A plain callback, no UI type: the CLI draws a bar, the GUI a progress widget.
// A stage calls report() at least every ~50 ms of work and stops with Cancelled when it returns
// false.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace focal {

// Returns false to ask the stage to stop. fraction is in [0, 1]; stage names what runs.
using ProgressCallback = std::function<bool(double fraction, const std::string& stage)>;

// Thrown by a stage that was cancelled through its ProgressCallback; everything it allocated is
// freed.
class Cancelled : public std::runtime_error {
public:
    Cancelled() : std::runtime_error("cancelled") {}
};

// Calls the callback (if any) and throws Cancelled when it asks to stop.
inline void reportProgress(const ProgressCallback& progress, double fraction,
                           const std::string& stage) {
    if (progress && !progress(fraction, stage)) {
        throw Cancelled();
    }
}

}  // namespace focal
