// Helpers shared by the subcommands: a terminal progress bar, load-with-report, formatting.
// Progress goes to stderr (so stdout stays parseable); the bar redraws at most every 100 ms.
// METHOD: none.
#pragma once

#include <string>

#include "io/volume_loader.h"

namespace focal::cli {

// A ProgressCallback that draws a bar on stderr when it is a terminal, and nothing otherwise.
ProgressCallback terminalProgress();

// Peak resident set size of this process in MiB (from /proc/self/status VmHWM).
double peakRssMiB();

}  // namespace focal::cli
