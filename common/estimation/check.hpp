#pragma once
/// @file
/// Always-on invariant checks (error tier 1: a broken invariant is a bug and aborts).
/// Bad input is never checked with this macro; it throws InvalidInput (errors.hpp).

#include <cstdio>
#include <cstdlib>

namespace nextview::estimation::detail {
[[noreturn]] inline void CheckFailed(const char* condition, const char* file, int line, const char* message) {
  std::fprintf(stderr, "nextview::estimation invariant broken: %s (%s) at %s:%d\n", condition, message, file, line);
  std::abort();
}
}  // namespace nextview::estimation::detail

/// Aborts with a message when `condition` is false, in every build type.
#define NEXTVIEW_EST_CHECK(condition, message)                                                \
  do {                                                                                        \
    if (!(condition)) {                                                                       \
      ::nextview::estimation::detail::CheckFailed(#condition, __FILE__, __LINE__, (message)); \
    }                                                                                         \
  } while (false)
