// Nearest valid name by edit distance (see the header). METHOD: none (docs/ERRORS.md).
// Choices: the bounds grow with the word so that short keys ("kn", "ks") only match one edit away
// and long dotted paths tolerate a typo per segment or two.
#include "io/nearest_name.h"

#include <algorithm>
#include <numeric>

namespace focal::io {

std::size_t editDistance(std::string_view a, std::string_view b) {
    // Three rows of the dynamic programme: the swap rule looks two rows back.
    std::vector<std::size_t> twoBack(b.size() + 1), prev(b.size() + 1), cur(b.size() + 1);
    std::iota(prev.begin(), prev.end(), std::size_t{0});
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
                cur[j] = std::min(cur[j], twoBack[j - 2] + 1);
            }
        }
        twoBack.swap(prev);
        prev.swap(cur);
    }
    return prev[b.size()];
}

std::optional<std::string> nearestName(std::string_view word,
                                       const std::vector<std::string>& candidates) {
    const std::size_t bound = word.size() <= 3 ? 1 : word.size() <= 8 ? 2 : 3;
    std::optional<std::string> best;
    std::size_t bestDistance = bound + 1;
    for (const std::string& c : candidates) {
        const std::size_t d = editDistance(word, c);
        if (d < bestDistance && d < word.size()) {
            best = c;
            bestDistance = d;
        }
    }
    return best;
}

std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates) {
    const std::optional<std::string> name = nearestName(word, candidates);
    return name ? ", did you mean " + *name + "?" : std::string();
}

}  // namespace focal::io
