// MPSTOPO_ASSERT(condition, why): a check at a boundary where a wrong call would corrupt memory or
// results (a bond table of another particle count, a design domain of another body). On where
// MPSTOPO_CHECKS is defined (the Debug build type and the sanitizer preset: CMake option
// MPSTOPO_CHECKS), off in release builds, where it costs nothing. A failed check prints the
// condition, why it matters and where, and aborts: it is a defect of the calling program, not
// of its input (input errors are InputError, engine/model/errors.h).
#pragma once

#include <cstdio>
#include <cstdlib>

namespace mpstopo::detail {

[[noreturn]] inline void assertion_failed(const char* condition, const char* why, const char* file,
                                          int line) {
  std::fprintf(stderr, "%s:%d: mpstopo: check failed: %s: %s\n", file, line, condition, why);
  std::abort();
}

}  // namespace mpstopo::detail

#ifdef MPSTOPO_CHECKS
#define MPSTOPO_ASSERT(condition, why) \
  ((condition) ? void(0) : ::mpstopo::detail::assertion_failed(#condition, why, __FILE__, __LINE__))
#else
#define MPSTOPO_ASSERT(condition, why) void(0)
#endif
