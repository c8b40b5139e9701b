#pragma once
// Shared harness of the libFuzzer targets: a loader may only return or throw InputError (the
// CLI's exit 2). Anything else escaping it is a finding: abort so libFuzzer records the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "tubewalk/core/error.hpp"

namespace tubewalk::fuzz {

template <class F>
int runOne(const std::uint8_t* data, std::size_t size, F&& f) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    f(text);
  } catch (const InputError& e) {
    // The message contract: one line, bounded.
    const std::string m = e.what();
    if (m.size() > 2048 || m.find('\n') != std::string::npos) {
      std::fprintf(stderr, "unbounded or multi-line message (%zu bytes)\n", m.size());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "non-InputError exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace tubewalk::fuzz
