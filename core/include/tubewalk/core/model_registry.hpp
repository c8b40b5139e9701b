#pragma once
/// @file model_registry.hpp
/// Models by name, for problem files: each registered model declares its parameters (kind,
/// default, allowed range) so loaders can validate them and report the rule.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tubewalk/core/model.hpp"

namespace tubewalk::core {

struct ParameterSpec {
  enum class Kind { kReal, kBool };
  std::string name;
  Kind kind = Kind::kReal;
  double default_value = 0.0;
  double min = -1e300;           ///< allowed range (inclusive), real parameters
  double max = 1e300;
  bool strictly_positive = false;  ///< value must be > 0 (instead of ≥ min)
  std::string unit;
  std::string description;
};

struct ModelSpec {
  std::string name;
  std::string description;
  std::vector<ParameterSpec> parameters;
  /// Builds the model from fully validated parameters (every spec'd name present).
  std::function<std::unique_ptr<ContinuousModel>(const std::map<std::string, double>&)> make;
};

/// Every registered model (crazyflie_longitudinal, pendulum, ...).
[[nodiscard]] const std::vector<ModelSpec>& modelRegistry();
/// Spec by name; throws InputError(field "model.name") listing the known names.
[[nodiscard]] const ModelSpec& findModel(const std::string& name);
/// Validates `params` against the spec (unknown names, range, bool-ness), fills defaults and
/// builds the model. Throws InputError with field "model.parameters.<name>".
[[nodiscard]] std::unique_ptr<ContinuousModel> makeModel(const std::string& name,
                                                         const std::map<std::string, double>& params);

}  // namespace tubewalk::core
