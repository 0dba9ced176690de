// One ray -> at most three ordered segments: context in front of the focal region, the focal
// interval, context behind it (METHOD §6), with the front treatment applied (composite/ghost/cut).
// Choices: a ray that misses the focal region is one untreated Back segment; context Off yields no
// context segment; every interval is clipped to [max(0, box.t0), box.t1) (eyes inside the box).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "renderer/core/math.h"
#include "renderer/core/render_settings.h"

namespace focal {

enum class SegmentRole : std::uint8_t {
    Front,  // context before the focal interval (front treatment applies)
    Focal,  // the focal interval, drawn by the focal mode
    Back,   // context after the focal interval, or the whole ray when it misses the shape
};

struct Segment {
    SegmentRole role = SegmentRole::Back;
    double t0 = 0.0;  // [t0, t1) in mm along the ray
    double t1 = 0.0;
    float opacityFactor = 1.0f;  // gamma for a ghosted front segment, 1 otherwise
};

struct SegmentList {
    std::array<Segment, 3> items{};
    int count = 0;
    const Segment* begin() const { return items.data(); }
    const Segment* end() const { return items.data() + count; }
};

// box: the ray's interval inside the volume box (any order of t0/t1 -> empty when t1 <= t0).
// focal: the exact shape interval [f_in, f_out] (already clipped to t >= eye), if the ray meets it.
// front: the resolved front treatment (never Auto; Auto is treated as the mode's default).
SegmentList buildSegments(const DInterval& box, const std::optional<DInterval>& focal,
                          ContextMode mode, FrontTreatment front, float ghostFactor);

}  // namespace focal
