// "Did you mean ...?": the valid name nearest a mistyped one, by edit distance, for the unknown
// keys of presets, sessions, --set and workbench scripts. METHOD: none (docs/ERRORS.md).
// Choices: optimal string alignment distance (a swap of two neighbours costs 1), bounded below.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace focal::io {

// Insertions, deletions, substitutions and swaps of two adjacent characters, each costing 1.
std::size_t editDistance(std::string_view a, std::string_view b);

// The candidate nearest `word`, when it is close enough to be what was meant: at most 1 edit for
// words of up to 3 characters, 2 up to 8, 3 beyond, and fewer edits than the word has
// characters. Ties go to the earlier candidate. nullopt when none is that close.
std::optional<std::string> nearestName(std::string_view word,
                                       const std::vector<std::string>& candidates);

// ", did you mean NAME?" when a candidate is close enough, else "".
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace focal::io
