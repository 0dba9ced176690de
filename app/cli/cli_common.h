// Helpers shared by the subcommands: a terminal progress bar, load-with-report, formatting, the
// session sidecar's volume check and the label volume its record names (the record itself is io's:
// io::SessionLabels). METHOD: none (docs/GUI.md for the sidecar).
#pragma once

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/preset_io.h"
#include "io/volume_loader.h"

namespace focal::cli {

// A ProgressCallback that draws a bar on stderr when it is a terminal, and nothing otherwise.
ProgressCallback terminalProgress();

// What ITK and GDCM printed while `volume` loaded (VolumeInfo::readerWarnings), to `out`, each
// line after `prefix`: one summary line, or with `verbose` every message with its count. Nothing
// when there were none. Every command that loads calls it, so the reader noise reads the same.
void printReaderWarnings(std::FILE* out, const Volume& volume, bool verbose, const char* prefix);

// Peak resident set size of this process in MiB (from /proc/self/status VmHWM).
double peakRssMiB();

// When `preset` is a session sidecar that records a volume content hash other than `volume`'s:
// one warning line naming the sidecar file, the expected and the actual hash, and what follows
// (the render goes on; the picture will not be the screenshot's). "" when the hashes agree or
// the preset records none.
std::string sessionVolumeWarning(const std::string& presetPath, const io::Preset& preset,
                                 const std::string& volumePath, const Volume& volume);

// ---- The label volume a session records (io::SessionInfo::labels, "session.label_volume") ----

// The built-in phantom's spellings and its labels are app::isBuiltInPhantom and
// app::builtInPhantomLabels (app/core/load_task.h): the workbench makes them the same way.

// The file a File record names (io::sessionLabelFile: relative paths, as hand-written sidecars
// have, from the sidecar's folder). IoError(presetPath, "session.label_volume.path: ...") naming
// it when it is missing.
std::filesystem::path requireSessionLabelFile(const std::string& presetPath,
                                              const io::SessionLabels& recorded);

// The record of a preset, if any (preset.session->labels).
std::optional<io::SessionLabels> recordedLabels(const io::Preset& preset);

// The label volume `focal render` and `focal compare` render a preset with: `labelsOption`
// (--labels FILE or phantom) when given, else what the session recorded, else none. A recorded
// file whose content hash differs adds a warning with both hashes (the render goes on); a missing
// file, or phantom labels for a volume that is not the phantom, is an IoError naming the sidecar,
// the field and the file.
VolumePtr resolveSessionLabels(const std::string& labelsOption, const std::string& presetPath,
                               const std::optional<io::SessionLabels>& recorded,
                               const std::string& volumePath, const Volume& volume,
                               std::vector<std::string>& warnings);

// JSON text of a number (%.9g; null for NaN and infinities) and of a string (quoted, escaped).
std::string jsonNumber(double v);
std::string jsonString(const std::string& s);

}  // namespace focal::cli
