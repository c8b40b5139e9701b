#pragma once
/// @file model_registry.hpp
/// Models by name, for problem files: each registered model declares its parameters (kind,
/// default, allowed range) so loaders can validate them and report the rule.
///
/// The registry is open: the compiled models (crazyflie_longitudinal, pendulum) are always
/// there, C++ users add their own ModelBase with registerModel, and YAML models
/// (expression_model.hpp) register themselves when a problem or design names them. Every
/// module that rebuilds a model by name (design, planning, runtime, missions) goes through it.
/// Register before the threads that use the models start; lookups are thread-safe.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tubewalk/core/model.hpp"

namespace tubewalk::core {

struct ModelDefinition;  // expression_model.hpp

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
  /// Set for YAML models: the definition (embedded in the design artifact so other processes
  /// can rebuild the model) and its fingerprint (identical re-registration is a no-op).
  std::shared_ptr<const ModelDefinition> definition;
  std::string fingerprint;
};

/// Adds a model. Throws InputError (field model.name) when the name is empty, not an
/// identifier, or taken by another model (a YAML model with the same fingerprint is the same
/// model: no-op), and std::invalid_argument when `make` is empty.
void registerModel(ModelSpec spec);

/// Every registered model (crazyflie_longitudinal, pendulum, then registration order): a copy.
[[nodiscard]] std::vector<ModelSpec> modelRegistry();
/// Spec by name; throws InputError(field "model.name") listing the known names. The reference
/// stays valid for the life of the process.
[[nodiscard]] const ModelSpec& findModel(const std::string& name);
/// Validates `params` against the spec (unknown names, range, bool-ness), fills defaults and
/// builds the model. Throws InputError with field "model.parameters.<name>".
[[nodiscard]] std::unique_ptr<ContinuousModel> makeModel(const std::string& name,
                                                         const std::map<std::string, double>& params);

}  // namespace tubewalk::core
