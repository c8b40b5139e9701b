#include "tubewalk/core/hash.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "tubewalk/core/error.hpp"

namespace tubewalk::core {

std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string hashHex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return buf;
}

std::string fileHashHex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("", path, "cannot be read", path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return hashHex(ss.str());
}

}  // namespace tubewalk::core
