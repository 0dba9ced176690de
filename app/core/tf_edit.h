// TF editing math (docs/GUI.md), window-free and unit-tested: plot mapping, point hit test,
// add/remove/move keeping points sorted, window/level-style shift+scale of the whole TF, log
// histogram bars, label objects from the labels present. METHOD §3: alpha per h_ref mm.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/math.h"
#include "renderer/core/volume.h"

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

// One label value present in a label volume, with its voxel count and a display name ("" when the
// volume's source names none; the panels then show "label N").
struct LabelCount {
    int label = 0;
    std::uint64_t voxels = 0;
    std::string name;
};
// The label values present in `labels`, ascending, with voxel counts. Only values a label object
// can name (0 ... TransferFunction::kMaxLabel) are listed; a float volume lists nothing (io
// refuses non-integer label volumes, so this only guards a programmer error).
std::vector<LabelCount> labelsPresent(const Volume& labels);
// "liver" or, for an unnamed label, "label 7": the default name of a new label object.
std::string labelDisplayName(const LabelCount& label);
// A fixed, well separated colour per label value (linear RGB), the default of a new object.
vec3 defaultLabelColour(int label);

// A label object (METHOD §3: it contains the samples whose nearest label voxel is `label`; label
// objects are tested before the HU intervals). Colour clamped to [0, 1], opacity to [0, 1].
// Throws std::invalid_argument when label is outside 0 ... TransferFunction::kMaxLabel.
TfObject makeLabelObject(const std::string& name, int label, const vec3& colour, float opacity,
                         bool enabled = true);
// Appends `object` to tf.objects and returns its index. Label objects are classified before the
// interval objects whatever their list position, so appending never changes another object's
// result; among label objects the first enabled one with a label wins, so a second object for an
// already used label only matters once the first is disabled or removed.
int addObject(TransferFunction& tf, TfObject object);
// Removes object i; false when i is out of range.
bool removeObject(TransferFunction& tf, int index);
// The index of the first label object for `label`, or -1.
int findLabelObject(const TransferFunction& tf, int label);

}  // namespace focal::app
