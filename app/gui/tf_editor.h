// Transfer function editor widget (issue 6 item 5): the volume's histogram (log scale) behind the
// TF's opacity curve and draggable control points; double-click adds, right-click removes,
// right-drag (or Ctrl+drag) shifts/scales the whole TF like window/level; named HU objects.
#pragma once

#include <string>

#include "app/core/tf_edit.h"
#include "renderer/slice_sampler.h"
#include "renderer/transfer_function.h"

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
};

// Returns true when `tf` changed. `histogram` may be empty (no volume).
bool drawTfEditor(const char* id, TransferFunction& tf, const Histogram& histogram,
                  TfEditorState& ui);

}  // namespace focal::app
