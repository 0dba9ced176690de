// The FOCAL_CHECK failure handler: print where and why, then abort (a programmer error, not input).
// Kept out of line so the macro stays small at every call site.
// METHOD: none (infrastructure).
#include "renderer/core/check.h"

#include <cstdio>
#include <cstdlib>

namespace focal::detail {

void checkFailed(const char* expr, const char* file, int line, const char* message) {
    std::fprintf(stderr, "focal: internal check failed: %s (%s) at %s:%d\n", message, expr, file,
                 line);
    std::abort();
}

}  // namespace focal::detail
