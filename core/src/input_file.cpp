#include "tubewalk/core/input_file.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "tubewalk/core/error.hpp"

namespace tubewalk::core {
namespace {

/// Length of the UTF-8 sequence starting at s[i] and its code point; 0 when invalid.
std::size_t utf8Sequence(std::string_view s, std::size_t i, char32_t& cp) {
  const auto b = static_cast<unsigned char>(s[i]);
  std::size_t len = 0;
  if (b < 0x80) {
    cp = b;
    return 1;
  }
  if (b >= 0xC2 && b <= 0xDF) {
    len = 2;
    cp = b & 0x1Fu;
  } else if (b >= 0xE0 && b <= 0xEF) {
    len = 3;
    cp = b & 0x0Fu;
  } else if (b >= 0xF0 && b <= 0xF4) {
    len = 4;
    cp = b & 0x07u;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    const auto c = static_cast<unsigned char>(s[i + k]);
    if ((c & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (c & 0x3Fu);
  }
  // Overlong forms, surrogates and values beyond U+10FFFF are invalid.
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
    return 0;
  return len;
}

bool isFormatControl(char32_t cp) {
  return (cp >= 0x80 && cp <= 0x9F) || (cp >= 0x200B && cp <= 0x200F) || (cp >= 0x202A && cp <= 0x202E) ||
         (cp >= 0x2066 && cp <= 0x2069) || cp == 0x2028 || cp == 0x2029 || cp == 0xFEFF;
}

}  // namespace

std::size_t firstInvalidUtf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t len = utf8Sequence(s, i, cp);
    if (len == 0) return i;
    i += len;
  }
  return std::string_view::npos;
}

bool isValidUtf8(std::string_view s) { return firstInvalidUtf8(s) == std::string_view::npos; }

int lineOfOffset(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

void requireUtf8(std::string_view text, const std::string& source) {
  const std::size_t bad = firstInvalidUtf8(text);
  if (bad == std::string_view::npos) return;
  char buf[8];
  std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(static_cast<unsigned char>(text[bad])));
  throw InputError("text", std::string("byte ") + buf, "is not UTF-8 (input files must be UTF-8 text)", source,
                   lineOfOffset(text, bad));
}

void checkYamlText(std::string_view text, const std::string& source) {
  requireUtf8(text, source);
  int line = 1, flow = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    // Start of a line: indentation and block-sequence markers.
    std::size_t col = 0;
    while (i < text.size()) {
      if (text[i] == ' ' || text[i] == '\t') {
        ++i, ++col;
      } else if ((text[i] == '-' || text[i] == '?' || text[i] == ':') && i + 1 < text.size() &&
                 (text[i + 1] == ' ' || text[i + 1] == '\t')) {
        i += 2, col += 2;
      } else {
        break;
      }
    }
    if (flow == 0 && col > static_cast<std::size_t>(4 * kMaxInputDepth) && i < text.size() && text[i] != '\n' &&
        text[i] != '#')
      throw InputError("(document)", "indentation of " + std::to_string(col) + " columns",
                       "nests too deep (at most " + std::to_string(4 * kMaxInputDepth) + " columns)", source, line);
    char quote = 0;
    for (; i < text.size() && text[i] != '\n'; ++i) {
      const char c = text[i];
      if (quote) {
        if (c == quote) quote = 0;
        continue;
      }
      const char prev = i == 0 ? '\n' : text[i - 1];
      const bool starts = prev == ' ' || prev == '\t' || prev == '\n' || prev == '[' || prev == '{' ||
                          prev == ',' || prev == ':' || prev == '-';
      if ((c == '"' || c == '\'') && starts) {
        quote = c;
      } else if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t')) {
        while (i < text.size() && text[i] != '\n') ++i;
        break;
      } else if (c == '[' || c == '{') {
        if (++flow > kMaxInputDepth)
          throw InputError("(document)", "nesting deeper than " + std::to_string(kMaxInputDepth),
                           "lists and mappings nest at most " + std::to_string(kMaxInputDepth) + " levels", source,
                           line);
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
    }
    if (i < text.size()) ++i;  // '\n'
    ++line;
  }
}

std::string printable(std::string_view s, std::size_t max) {
  std::string out;
  std::size_t i = 0;
  char buf[16];
  for (; i < s.size(); ) {
    if (out.size() >= max) break;
    char32_t cp = 0;
    const std::size_t len = utf8Sequence(s, i, cp);
    if (len == 0) {
      std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(static_cast<unsigned char>(s[i])));
      out += buf;
      ++i;
      continue;
    }
    if (cp < 0x20 || cp == 0x7F) {
      switch (cp) {
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        case '\r': out += "\\r"; break;
        default:
          std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(cp));
          out += buf;
      }
    } else if (isFormatControl(cp)) {
      std::snprintf(buf, sizeof buf, "\\u{%04X}", static_cast<unsigned>(cp));
      out += buf;
    } else {
      out.append(s.substr(i, len));
    }
    i += len;
  }
  if (i < s.size()) out += "… (" + std::to_string(s.size()) + " bytes)";
  return out;
}

std::string readInputFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    throw InputError("", "cannot read " + what, e == ENOENT ? "no such file" : std::strerror(e), path);
  }
  if (S_ISDIR(st.st_mode)) throw InputError("", "cannot read " + what, "is a directory", path);
  if (!S_ISREG(st.st_mode))
    throw InputError("", "cannot read " + what, "not a regular file (device, FIFO or socket)", path);
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    throw InputError("", std::to_string(st.st_size) + " bytes",
                     what + " is larger than the limit of " + std::to_string(max_bytes) + " bytes", path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("", "cannot read " + what, "cannot be opened", path);
  std::string text;
  text.resize(max_bytes + 1 < static_cast<std::size_t>(st.st_size) + 1 ? max_bytes + 1
                                                                        : static_cast<std::size_t>(st.st_size) + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError("", "cannot read " + what, "read error", path);
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_bytes)  // grew while being read
    throw InputError("", "more than " + std::to_string(max_bytes) + " bytes",
                     what + " is larger than the limit of " + std::to_string(max_bytes) + " bytes", path);
  return text;
}

std::optional<std::string> parseDecimal(std::string_view s, double& out) {
  if (s.empty()) return std::string("must be a number");
  std::size_t i = 0;
  if (s[i] == '+' || s[i] == '-') ++i;
  std::size_t digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) {
    std::string lower(s);
    for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos)
      return std::string("must be a finite number");
    return std::string("must be a number");
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t ed = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++ed;
    if (ed == 0) return std::string("must be a number");
  }
  if (i != s.size()) {
    if (s.size() > 1 && (s[1] == 'x' || s[1] == 'X' || (s.size() > 2 && (s[2] == 'x' || s[2] == 'X'))))
      return std::string("must be a decimal number (no hex)");
    return std::string("must be a number");
  }
  const std::string copy(s);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size()) return std::string("must be a number");
  if (!std::isfinite(v) || (errno == ERANGE && std::abs(v) > 1.0))
    return std::string("out of range of a double (|value| > 1.8e308)");
  out = v;
  return std::nullopt;
}

}  // namespace tubewalk::core
