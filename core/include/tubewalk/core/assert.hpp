#pragma once
/// @file assert.hpp
/// Two of the three error levels (STYLE.md): TUBEWALK_ASSERT is checked in debug builds only,
/// TUBEWALK_DEMAND always. Both abort with the condition, file and line: they guard invariants of
/// the code, never user input (user input gets tubewalk::InputError).
#include <cstdio>
#include <cstdlib>

namespace tubewalk::detail {
[[noreturn]] inline void failInvariant(const char* cond, const char* msg, const char* file, int line) noexcept {
  std::fprintf(stderr, "tubewalk: invariant violated: %s (%s) at %s:%d\n", cond, msg, file, line);
  std::abort();
}
}  // namespace tubewalk::detail

#define TUBEWALK_DEMAND(cond, msg) \
  ((cond) ? static_cast<void>(0) : ::tubewalk::detail::failInvariant(#cond, msg, __FILE__, __LINE__))

#ifdef NDEBUG
#define TUBEWALK_ASSERT(cond, msg) static_cast<void>(0)
#else
#define TUBEWALK_ASSERT(cond, msg) TUBEWALK_DEMAND(cond, msg)
#endif
