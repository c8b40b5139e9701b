#include "tubewalk/core/error.hpp"

#include <sstream>

#include "tubewalk/core/input_file.hpp"

namespace tubewalk {

InputError::InputError(std::string field, std::string value, std::string rule, std::string file, int line)
    : std::runtime_error(format(file, line, field, value, rule)),
      field_(std::move(field)),
      value_(std::move(value)),
      rule_(std::move(rule)),
      file_(std::move(file)),
      line_(line) {}

std::string InputError::format(const std::string& file, int line, const std::string& field,
                               const std::string& value, const std::string& rule) {
  std::ostringstream s;  // (ostringstream: GCC 12 -Wrestrict false positive on string +)
  // Every part is escaped (control and bidi characters, invalid UTF-8) and bounded, so a message
  // is one line of at most ~1.5 kB whatever the input holds.
  if (!file.empty()) {
    s << core::printable(file, 256);
    if (line > 0) s << ':' << line;
    s << ": ";
  }
  if (!field.empty()) s << core::printable(field, 160) << ": ";
  s << (value.empty() ? std::string("(empty)") : core::printable(value, core::kMaxQuotedValue)) << ": "
    << core::printable(rule, 800);
  return s.str();
}

InputError InputError::at(std::string file, int line) const {
  return InputError(field_, value_, rule_, std::move(file), line);
}

InputError InputError::within(const std::string& prefix) const {
  // A field already under `prefix` (e.g. partition[0].boundaries within partition) keeps its name.
  const bool under = field_.rfind(prefix, 0) == 0 &&
                     (field_.size() == prefix.size() || field_[prefix.size()] == '.' || field_[prefix.size()] == '[');
  return InputError(prefix.empty() || under ? field_ : (field_.empty() ? prefix : prefix + "." + field_), value_,
                    rule_, file_, line_);
}

}  // namespace tubewalk
