// Captures what ITK (its output window) and GDCM (gdcm::Trace) print during one load, so that io
// never writes to stderr: the messages travel as VolumeInfo::readerWarnings. No ITK type here.
// METHOD: none (docs/IO.md, "Reader messages"); one load at a time (a process-wide mutex).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/core/volume.h"

namespace focal::io::detail {

// While alive: holds the load mutex, sends GDCM's debug/warning/error streams and ITK's output
// window to a buffer and turns ITK's warning display on; the destructor restores what was set.
class ReaderMessageCapture {
public:
    ReaderMessageCapture();
    ~ReaderMessageCapture();
    ReaderMessageCapture(const ReaderMessageCapture&) = delete;
    ReaderMessageCapture& operator=(const ReaderMessageCapture&) = delete;

    // The messages so far, de-duplicated (first seen first, with counts); the buffer is emptied.
    std::vector<ReaderWarning> take();

private:
    struct State;
    std::unique_ptr<State> m_state;
};

// Moves the messages of the capture alive on this thread, if any, into `info`. Called by
// finish(), the last step of every reader, so that the volume carries them.
void attachReaderWarnings(VolumeInfo& info);

// Splits what GDCM and ITK wrote into one message each: their "Warning: In FILE, line N" and
// "WARNING: In FILE, line N" headers and ITK's "Class (0x...): " prefixes are dropped, runs of
// white space become one space. Then merges equal messages, counting them.
std::vector<ReaderWarning> parseReaderText(const std::string& text);

}  // namespace focal::io::detail
