// Transfer function editor widget (docs/GUI.md): histogram (log scale) behind the opacity
// curve and draggable points; double-click adds, right-click removes, right-drag (or Ctrl+drag)
// shifts/scales the whole TF like window/level; named HU-interval and label objects.
#pragma once

#include <string>
#include <vector>

#include "app/core/tf_edit.h"
#include "renderer/classify/transfer_function.h"
#include "renderer/sampling/slice_sampler.h"

namespace focal::app {

struct TfEditorState {
    int selected = -1;  // control point index
    int dragging = -1;
    bool shiftScaleDrag = false;
    OpacityScale scale = OpacityScale::Log;
    float viewLoHu = -1024.0f;  // plotted HU range
    float viewHiHu = 1500.0f;
    bool rangeFromHistogram = true;  // first draw fits the range to the volume's values
    char newObjectName[32] = "object";
    // The label object being made: picked from the labels present, with name, colour, opacity.
    int newLabelPick = 0;        // index into the labels present
    int newLabelFor = -1;        // the label value the fields below were filled for
    char newLabelName[32] = "";  // defaults to the label's name ("liver", "label 7")
    vec3 newLabelColour{1.0f};
    float newLabelOpacity = 0.8f;
    bool newLabelEnabled = true;
};

// Returns true when `tf` changed. `histogram` may be empty (no volume); `labels` is null when no
// label volume is loaded (label objects can then only be listed and removed).
bool drawTfEditor(const char* id, TransferFunction& tf, const Histogram& histogram,
                  const std::vector<LabelCount>* labels, TfEditorState& ui);

}  // namespace focal::app
