// TF editing math (issue 6 item 5), window-free and unit-tested: plot mapping, point hit test,
// add/remove/move keeping points sorted, window/level-style shift+scale of the whole TF, log
// histogram bars. METHOD §3: alpha per h_ref mm; the log opacity axis spans 3 decades.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/math.h"
#include "renderer/transfer_function.h"

namespace focal::app {

enum class OpacityScale : std::uint8_t { Linear, Log };

// The plot: x in [0, widthPx) covers [loHu, hiHu]; y = 0 is the top (opacity 1).
struct TfPlot {
    float loHu = -1024.0f;
    float hiHu = 3071.0f;
    float widthPx = 400.0f;
    float heightPx = 150.0f;
    OpacityScale scale = OpacityScale::Linear;
    static constexpr float kLogFloor = 1e-3f;  // opacities below draw on the bottom line

    float xFromHu(float hu) const;
    float huFromX(float xPx) const;
    // Opacity <-> height above the bottom as a fraction of the plot, then pixels from the top.
    float yFromAlpha(float alpha) const;
    float alphaFromY(float yPx) const;
};

// The control point whose marker (at its plot position) lies within radiusPx of (xPx, yPx),
// the nearest one when several do; -1 when none.
int hitTestPoint(const TransferFunction& tf, const TfPlot& plot, float xPx, float yPx,
                 float radiusPx = 6.0f);

// Inserts a point at (hu, alpha) with the TF's colour there (kept sorted; a point at an equal
// value goes after the existing ones). Returns its index.
int addPoint(TransferFunction& tf, float hu, float alpha);
// Removes point i; false when i is out of range or the TF would be left with fewer than 2 points.
bool removePoint(TransferFunction& tf, int index);
// Moves point i to (hu, alpha), hu clamped between its neighbours so the order is kept, alpha to
// [0, 1]. Returns false when i is out of range.
bool movePoint(TransferFunction& tf, int index, float hu, float alpha);

// Window/level-style edit of the whole TF: every point value and interval object edge becomes
// centreHu + scale * (v - centreHu) + shiftHu (soft edges scale too). scale > 0.
void shiftScale(TransferFunction& tf, float shiftHu, float scale, float centreHu);
// The drag gesture: x moves the TF (HU per pixel of the plot), y up widens it (x1.01 per px).
struct ShiftScale {
    float shiftHu = 0.0f;
    float scale = 1.0f;
};
ShiftScale shiftScaleFromDrag(const TfPlot& plot, float dxPx, float dyPx);

// Bar heights in [0, 1] of a histogram on a log scale: log(1 + n) / log(1 + max n).
std::vector<float> logHistogramHeights(const std::vector<std::uint64_t>& counts);

// An HU-interval object over [loHu, hiHu] with a colour (named objects, METHOD §3).
TfObject makeIntervalObject(const std::string& name, float loHu, float hiHu, const vec3& colour,
                            float opacity);

}  // namespace focal::app
