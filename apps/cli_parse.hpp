#pragma once
/// @file cli_parse.hpp
/// Small option parsers shared by the CLI subcommands.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::apps {

/// `--offset "z=0.2,x=-0.1"` → offset vector over the state names (zeros where not given).
/// Throws InputError naming the item and the rule.
inline VectorXd parseStateOffset(const std::string& text, const std::vector<std::string>& names) {
  VectorXd off = VectorXd::Zero(static_cast<Index>(names.size()));
  if (text.empty()) return off;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError("--offset", item, "must be name=value[,name=value...]");
    const std::string name = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    std::size_t idx = names.size();
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) idx = i;
    if (idx == names.size()) {
      std::string known;
      for (const auto& s : names) known += (known.empty() ? "" : ", ") + s;
      throw InputError("--offset", name, "unknown state; known: " + known);
    }
    try {
      std::size_t used = 0;
      const double v = std::stod(value, &used);
      if (used != value.size() || !std::isfinite(v)) throw std::invalid_argument("trailing");
      off[static_cast<Index>(idx)] = v;
    } catch (const std::exception&) {
      throw InputError("--offset", item, "value must be a finite number");
    }
  }
  return off;
}

}  // namespace tubewalk::apps
