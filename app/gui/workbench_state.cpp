// The workbench's messages: the status bar's line, and the errors of scripted and --frames runs
// (stderr) that set the process exit code.
// METHOD: none. The first non-zero exit code wins (a later error does not hide the first).
#include "app/gui/workbench_state.h"

#include <cstdio>
#include <string>

namespace focal::app {

void addMessage(Workbench& wb, const std::string& message) {
    addMessage(wb.state, message);
}

void fail(Workbench& wb, int code, const std::string& message) {
    std::fprintf(stderr, "focal: error: %s\n", message.c_str());
    if (wb.exitCode == 0) {
        wb.exitCode = code;
    }
}

}  // namespace focal::app
