// Workbench script parser (docs/GUI.md). Whitespace-separated words; the rest of the line after
// `load`, `screenshot` and `set KEY` is taken verbatim (paths may contain spaces).
// Numbers must parse completely and be finite; click fractions must lie in [0, 1].
#include "app/core/script.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace focal::app {

const char* toString(ScriptOp op) {
    switch (op) {
        case ScriptOp::Load:
            return "load";
        case ScriptOp::Set:
            return "set";
        case ScriptOp::Slice:
            return "slice";
        case ScriptOp::ClickSlice:
            return "click-slice";
        case ScriptOp::PlaceFocalAtCursor:
            return "place-focal-at-cursor";
        case ScriptOp::MoveFocal:
            return "move-focal";
        case ScriptOp::ContextOff:
            return "context-off";
        case ScriptOp::Screenshot:
            return "screenshot";
        case ScriptOp::Frames:
            return "frames";
        case ScriptOp::ExportView:
            return "export";
        case ScriptOp::Turntable:
            return "turntable";
        case ScriptOp::LoadPreset:
            return "load-preset";
        case ScriptOp::Compare:
            return "compare";
        case ScriptOp::WaitFor:
            return "wait-for";
        case ScriptOp::RulerPoint:
            return "ruler-point";
    }
    return "frames";
}

namespace {

std::string trim(std::string_view s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string_view::npos) {
        return "";
    }
    const auto e = s.find_last_not_of(" \t\r");
    return std::string(s.substr(b, e - b + 1));
}

struct LineParser {
    const std::string& name;
    int line;
    std::vector<std::string> words;

    [[noreturn]] void fail(const std::string& problem) const {
        throw ScriptError(name + ":" + std::to_string(line) + ": " + problem);
    }
    void expectWords(std::size_t n, const char* usage) const {
        if (words.size() != n) {
            fail(std::string("expected `") + usage + "`");
        }
    }
    double number(std::size_t i) const {
        const std::string& w = words[i];
        std::size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(w, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != w.size() || !std::isfinite(v)) {
            fail("`" + w + "` is not a finite number");
        }
        return v;
    }
    int integer(std::size_t i) const {
        const double v = number(i);
        if (v != std::floor(v) || std::abs(v) > 1e9) {
            fail("`" + words[i] + "` is not an integer");
        }
        return int(v);
    }
    SliceView view(std::size_t i) const {
        SliceView v = SliceView::Axial;
        if (!fromString(words[i], v)) {
            fail("unknown view `" + words[i] + "` (axial, coronal, sagittal)");
        }
        return v;
    }
};

}  // namespace

std::vector<ScriptStep> parseScript(std::string_view text, const std::string& name) {
    std::vector<ScriptStep> steps;
    std::istringstream in{std::string(text)};
    std::string raw;
    int lineNo = 0;
    while (std::getline(in, raw)) {
        ++lineNo;
        const auto hash = raw.find('#');
        const std::string line = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
        if (line.empty()) {
            continue;
        }
        LineParser p{name, lineNo, {}};
        std::istringstream words(line);
        for (std::string w; words >> w;) {
            p.words.push_back(w);
        }
        const std::string& cmd = p.words[0];
        const std::string rest = trim(line.substr(cmd.size()));
        ScriptStep step;
        step.line = lineNo;
        if (cmd == "load") {
            if (rest.empty()) {
                p.fail("expected `load PATH`");
            }
            step.op = ScriptOp::Load;
            step.text = rest;
        } else if (cmd == "set") {
            if (p.words.size() < 3) {
                p.fail("expected `set KEY VALUE`");
            }
            step.op = ScriptOp::Set;
            step.key = p.words[1];
            step.text = trim(rest.substr(step.key.size()));
        } else if (cmd == "slice") {
            p.expectWords(3, "slice VIEW K");
            step.op = ScriptOp::Slice;
            step.view = p.view(1);
            step.count = p.integer(2);
        } else if (cmd == "click-slice" || cmd == "ruler-point") {
            p.expectWords(4,
                          cmd == "click-slice" ? "click-slice VIEW U V" : "ruler-point VIEW U V");
            step.op = cmd == "click-slice" ? ScriptOp::ClickSlice : ScriptOp::RulerPoint;
            step.view = p.view(1);
            step.a = p.number(2);
            step.b = p.number(3);
            if (step.a < 0.0 || step.a > 1.0 || step.b < 0.0 || step.b > 1.0) {
                p.fail(cmd + " U and V are fractions of the image, in [0, 1]");
            }
        } else if (cmd == "place-focal-at-cursor") {
            p.expectWords(1, "place-focal-at-cursor");
            step.op = ScriptOp::PlaceFocalAtCursor;
        } else if (cmd == "move-focal") {
            p.expectWords(3, "move-focal DX DY");
            step.op = ScriptOp::MoveFocal;
            step.a = p.number(1);
            step.b = p.number(2);
        } else if (cmd == "context-off") {
            p.expectWords(1, "context-off");
            step.op = ScriptOp::ContextOff;
        } else if (cmd == "screenshot") {
            if (rest.empty()) {
                p.fail("expected `screenshot PNG`");
            }
            step.op = ScriptOp::Screenshot;
            step.text = rest;
        } else if (cmd == "frames") {
            p.expectWords(2, "frames N");
            step.op = ScriptOp::Frames;
            step.count = p.integer(1);
            if (step.count < 0) {
                p.fail("frames N needs N >= 0");
            }
        } else if (cmd == "compare") {
            p.expectWords(3, "compare B.json OUT_PREFIX");
            step.op = ScriptOp::Compare;
            step.text = p.words[1];
            step.key = p.words[2];
        } else if (cmd == "wait-for") {
            if (rest.empty()) {
                p.fail("expected `wait-for FILE`");
            }
            step.op = ScriptOp::WaitFor;
            step.text = rest;
        } else if (cmd == "export" || cmd == "load-preset") {
            if (rest.empty()) {
                p.fail("expected `" + cmd + (cmd == "export" ? " PNG`" : " FILE`"));
            }
            step.op = cmd == "export" ? ScriptOp::ExportView : ScriptOp::LoadPreset;
            step.text = rest;
        } else if (cmd == "turntable") {
            p.expectWords(3, "turntable N DIR");
            step.op = ScriptOp::Turntable;
            step.count = p.integer(1);
            step.text = p.words[2];
            if (step.count < 1 || step.count > 3600) {
                p.fail("turntable N needs 1 <= N <= 3600");
            }
        } else {
            p.fail("unknown step `" + cmd +
                   "` (load, set, slice, click-slice, place-focal-at-cursor, move-focal, "
                   "context-off, screenshot, frames, export, turntable, load-preset, compare, "
                   "wait-for, ruler-point)");
        }
        steps.push_back(std::move(step));
    }
    return steps;
}

std::vector<ScriptStep> loadScript(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        throw ScriptError(path + ": cannot open the script file");
    }
    std::ostringstream text;
    text << file.rdbuf();
    return parseScript(text.str(), path);
}

}  // namespace focal::app
