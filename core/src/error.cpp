#include "tubewalk/core/error.hpp"

#include <sstream>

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
  if (!file.empty()) {
    s << file;
    if (line > 0) s << ':' << line;
    s << ": ";
  }
  if (!field.empty()) s << field << ": ";
  s << (value.empty() ? std::string("(empty)") : value) << ": " << rule;
  return s.str();
}

InputError InputError::at(std::string file, int line) const {
  return InputError(field_, value_, rule_, std::move(file), line);
}

InputError InputError::within(const std::string& prefix) const {
  return InputError(prefix.empty() ? field_ : (field_.empty() ? prefix : prefix + "." + field_), value_, rule_,
                    file_, line_);
}

}  // namespace tubewalk
