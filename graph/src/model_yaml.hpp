#pragma once
// Private: the hook of problem.cpp (and the mission loader) into the YAML model reader.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "tubewalk/core/expression_model.hpp"

namespace tubewalk::graph::detail {

/// A `model:` section: a compiled/registered name, `file:` (a model file, path relative to the
/// problem file), or an inline definition (`equations:` present).
struct ModelReference {
  bool yaml = false;              ///< file or inline: registered here
  bool inline_definition = false; ///< `parameters` defines the parameters (not overrides)
  std::string name;               ///< registered name (yaml only)
  std::vector<std::string> allowed_keys;
};

/// Reads and registers a YAML model named by the `model` node of `source` (whose text is `text`).
[[nodiscard]] ModelReference readModelReference(const YAML::Node& model, const std::string& source,
                                                const std::string& text);

/// The definition in mapping `node` (the value of a `model:` key) of file `source` with text `text`.
[[nodiscard]] core::ModelDefinition readModelDefinition(const YAML::Node& node, const std::string& source,
                                                        const std::string& text);

}  // namespace tubewalk::graph::detail
