#pragma once
/// @file error.hpp
/// The user-facing error level: an exception that names where (file, line), what (field),
/// the offending value and the rule it breaks. what() is the one-line form
/// `FILE:LINE: field: value: rule` (parts that are unknown are left out).
#include <stdexcept>
#include <string>

namespace tubewalk {

class InputError : public std::runtime_error {
 public:
  /// @param field dotted path of the offending field, e.g. `partition.cells`
  /// @param value the value as the user wrote it
  /// @param rule  the rule it breaks, e.g. `must be >= 1`
  InputError(std::string field, std::string value, std::string rule, std::string file = {}, int line = 0);

  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }  ///< 1-based; 0 when unknown
  const std::string& field() const noexcept { return field_; }
  const std::string& value() const noexcept { return value_; }
  const std::string& rule() const noexcept { return rule_; }

  /// Copy with the location set (used by loaders that learn the file and line later).
  [[nodiscard]] InputError at(std::string file, int line) const;
  /// Copy with `prefix.` prepended to the field.
  [[nodiscard]] InputError within(const std::string& prefix) const;

 private:
  static std::string format(const std::string& file, int line, const std::string& field,
                            const std::string& value, const std::string& rule);
  std::string field_, value_, rule_, file_;
  int line_ = 0;
};

}  // namespace tubewalk
