// Workbench scripts (`focal --script FILE`, docs/GUI.md): one step per line, '#' comments.
// Steps: load PATH | set KEY VALUE | slice VIEW K | click-slice VIEW U V | place-focal-at-cursor |
// move-focal DX DY | context-off | screenshot PNG | frames N | export PNG | turntable N DIR |
// load-preset FILE | compare B.json OUT_PREFIX | wait-for FILE | ruler-point VIEW U V (two make a
// ruler of the Measurements panel). U, V in [0,1] of the view's image.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/sampling/slice_sampler.h"

namespace focal::app {

enum class ScriptOp {
    Load,                // text = path
    Set,                 // key, text = value
    Slice,               // view, count = K
    ClickSlice,          // view, a = u, b = v (fractions of the slice image)
    PlaceFocalAtCursor,  //
    MoveFocal,           // a = dx, b = dy in viewport pixels
    ContextOff,          //
    Screenshot,          // text = PNG path
    Frames,              // count = N frames to let pass (progressive refinement, animation)
    ExportView,          // text = PNG: the 3D view's image + its session sidecar
    Turntable,           // count = N frames, text = folder: one full turn as PNGs
    LoadPreset,          // text = preset or session JSON
    Compare,  // text = B preset, key = prefix: A/B view, PREFIX-{a,b}.session.json, metrics
    WaitFor,  // text = a file; frames run (input is processed) until it exists (real-input tests)
    RulerPoint,  // view, a = u, b = v: a ruler point on the view's slice, as a click in ruler mode
};
const char* toString(ScriptOp op);

struct ScriptStep {
    ScriptOp op = ScriptOp::Frames;
    int line = 0;
    std::string key;
    std::string text;
    SliceView view = SliceView::Axial;
    int count = 0;
    double a = 0.0;
    double b = 0.0;
};

// "NAME:LINE: problem".
class ScriptError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

std::vector<ScriptStep> parseScript(std::string_view text, const std::string& name);
// Reads and parses a file; a missing file is a ScriptError naming it.
std::vector<ScriptStep> loadScript(const std::string& path);

}  // namespace focal::app
