#pragma once
/// @file reference.hpp
/// A reference trajectory sampled at T_s with its walk (REF.csv): columns `t`, then
/// `x_ref_<state name>` for every state in model order, `u_ref_<input name>` for every input,
/// and `node`. The last sample's input is the steady-state input.
#include <string>
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

struct Reference {
  std::vector<std::string> state_names;
  std::vector<std::string> input_names;
  std::vector<double> t;     ///< sample times (s), uniformly spaced by T_s
  std::vector<VectorXd> x;   ///< x_ref(k), size n each
  std::vector<VectorXd> u;   ///< u_ref(k), size m each
  std::vector<int> node;     ///< walk σ(k)

  [[nodiscard]] int size() const { return static_cast<int>(t.size()); }
  /// Throws InputError if sizes disagree or times are not increasing.
  void validate(const std::string& source = "reference") const;
};

/// CSV text with the header above (full double precision).
[[nodiscard]] std::string toCsv(const Reference& r);
/// Parses REF.csv; checks the header against the expected names when given (non-empty).
/// Throws InputError naming `source`, the line and the column.
[[nodiscard]] Reference referenceFromCsv(const std::string& text, const std::string& source,
                                         const std::vector<std::string>& state_names = {},
                                         const std::vector<std::string>& input_names = {});
void writeReference(const Reference& r, const std::string& path);
[[nodiscard]] Reference readReference(const std::string& path, const std::vector<std::string>& state_names = {},
                                      const std::vector<std::string>& input_names = {});

}  // namespace tubewalk::core
