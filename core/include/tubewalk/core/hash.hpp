#pragma once
/// @file hash.hpp
/// Content hashes for artifacts (problem_hash of a design): FNV-1a 64-bit, as 16 hex digits.
#include <cstdint>
#include <string>
#include <string_view>

namespace tubewalk::core {
[[nodiscard]] std::uint64_t fnv1a64(std::string_view bytes) noexcept;
[[nodiscard]] std::string hashHex(std::string_view bytes);
/// Hash of a file's bytes; throws InputError when it cannot be read.
[[nodiscard]] std::string fileHashHex(const std::string& path);
}  // namespace tubewalk::core
