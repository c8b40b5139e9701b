#pragma once
/// @file input_file.hpp
/// Shared guards of every reader (YAML, JSON, CSV): regular files of bounded size only, one
/// number syntax, and values made safe to print in a one-line error message.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tubewalk::core {

/// Largest input file any reader accepts (64 MiB; the largest design artifact seen is ~3 MiB).
inline constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;
/// Deepest nesting of mappings/lists any reader accepts.
inline constexpr int kMaxInputDepth = 64;
/// Longest value (after escaping) an error message quotes; longer values are abbreviated.
inline constexpr std::size_t kMaxQuotedValue = 96;

/// Reads a whole input file. Throws InputError `FILE: value: rule` when the path does not exist,
/// is not a regular file (directory, device such as /dev/zero, FIFO, socket), cannot be read,
/// or is larger than `max_bytes`. `what` names the kind in the message ("problem file").
[[nodiscard]] std::string readInputFile(const std::string& path, const std::string& what,
                                        std::size_t max_bytes = kMaxInputBytes);

/// `s` made printable on one line: control characters, DEL, Unicode bidi/format controls
/// (U+200B–U+200F, U+202A–U+202E, U+2066–U+2069, U+FEFF) and bytes of invalid UTF-8 escaped as
/// \n, \t, \xNN or \u{XXXX}; then cut to `max` bytes (on a character boundary) with
/// "… (N bytes)" appended.
[[nodiscard]] std::string printable(std::string_view s, std::size_t max = kMaxQuotedValue);

/// True when `s` is valid UTF-8.
[[nodiscard]] bool isValidUtf8(std::string_view s);
/// Offset of the first byte of invalid UTF-8 in `s`, or std::string_view::npos.
[[nodiscard]] std::size_t firstInvalidUtf8(std::string_view s);
/// 1-based line of byte `offset` of `text`.
[[nodiscard]] int lineOfOffset(std::string_view text, std::size_t offset);
/// Throws InputError `source:LINE: text: invalid UTF-8 ...` when `text` is not UTF-8.
void requireUtf8(std::string_view text, const std::string& source);

/// Guards a YAML text before it reaches the (recursive) YAML parser: UTF-8 (requireUtf8), flow
/// nesting ([ and { outside quotes and comments) at most kMaxInputDepth, and block nesting (leading
/// indentation plus "- " markers) at most 4 × kMaxInputDepth columns. Throws InputError with the
/// line.
void checkYamlText(std::string_view text, const std::string& source);

/// The number syntax of every reader: optional sign, decimal digits with optional fraction and
/// exponent (no hex, no inf/nan, no spaces). Values that underflow (|v| < 2.2e-308, subnormal or
/// zero) are accepted as rounded by strtod. Returns the rule broken, or nullopt with `out` set.
[[nodiscard]] std::optional<std::string> parseDecimal(std::string_view s, double& out);

}  // namespace tubewalk::core
