// Invariant checks: FOCAL_CHECK is always on, FOCAL_DCHECK only in debug builds.
// For programmer errors only; user and data errors are exceptions at the io/preset boundary.
// Never used inside per-sample loops in release builds (FOCAL_DCHECK compiles away there).
#pragma once

namespace focal::detail {
[[noreturn]] void checkFailed(const char* expr, const char* file, int line, const char* message);
}  // namespace focal::detail

#define FOCAL_CHECK(expr, message)                                            \
    do {                                                                      \
        if (!(expr)) {                                                        \
            ::focal::detail::checkFailed(#expr, __FILE__, __LINE__, message); \
        }                                                                     \
    } while (false)

#ifdef NDEBUG
#define FOCAL_DCHECK(expr, message) \
    do {                            \
    } while (false)
#else
#define FOCAL_DCHECK(expr, message) FOCAL_CHECK(expr, message)
#endif
