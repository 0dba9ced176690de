// buildSegments (METHOD §6): the ordered context-front / focal / context-back split of one ray.
// Empty pieces are dropped; a cut front is dropped; a ghost front carries gamma as its opacity
// factor. Nothing here samples the volume, so it is shared by every mode and backend.
#include "renderer/focal/segments.h"

#include <cmath>

namespace focal {

SegmentList buildSegments(const DInterval& box, const std::optional<DInterval>& focal,
                          ContextMode mode, FrontTreatment front, float ghostFactor) {
    SegmentList out;
    const double a = std::fmax(box.t0, 0.0);
    const double b = box.t1;
    if (!(b > a)) {
        return out;
    }
    const bool context = mode != ContextMode::Off;
    auto push = [&out](SegmentRole role, double t0, double t1, float factor) {
        if (t1 > t0) {
            out.items[static_cast<std::size_t>(out.count++)] = Segment{role, t0, t1, factor};
        }
    };
    double fIn = 0.0;
    double fOut = 0.0;
    bool hasFocal = false;
    if (focal) {
        fIn = std::fmax(focal->t0, a);
        fOut = std::fmin(focal->t1, b);
        hasFocal = fOut > fIn;
    }
    if (!hasFocal) {
        if (context) {
            push(SegmentRole::Back, a, b, 1.0f);
        }
        return out;
    }
    const FrontTreatment f = resolveFront(mode, front);
    if (context && f != FrontTreatment::Cut) {
        const float gamma =
            f == FrontTreatment::Ghost ? std::fmin(std::fmax(ghostFactor, 0.0f), 1.0f) : 1.0f;
        push(SegmentRole::Front, a, fIn, std::isfinite(gamma) ? gamma : 0.0f);
    }
    push(SegmentRole::Focal, fIn, fOut, 1.0f);
    if (context) {
        push(SegmentRole::Back, fOut, b, 1.0f);
    }
    return out;
}

}  // namespace focal
