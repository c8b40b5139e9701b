#pragma once
/// @file model_file.hpp
/// Models written in YAML (docs/model-format.md): reading a model file or an inline `model:`
/// mapping into a core::ModelDefinition. Registering the definition (core::registerModelDefinition)
/// makes it available by name to every module.
#include <string>

#include "tubewalk/core/expression_model.hpp"

namespace tubewalk::graph {

/// Reads a model file (a YAML mapping with one key `model`). Every error is an InputError
/// `FILE:LINE: field: value: rule`; expression errors also name the column.
[[nodiscard]] core::ModelDefinition loadModelFile(const std::string& path);
/// Same from text; `source` names the file in messages.
[[nodiscard]] core::ModelDefinition parseModelText(const std::string& text, const std::string& source);
/// loadModelFile + core::registerModelDefinition; returns the model's name.
std::string registerModelFile(const std::string& path);

}  // namespace tubewalk::graph
