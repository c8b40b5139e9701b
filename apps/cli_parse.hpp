#pragma once
/// @file cli_parse.hpp
/// Small option parsers and option groups shared by the CLI subcommands.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/core/types.hpp"
#include "tubewalk/graph/problem.hpp"
#include "tubewalk/planning/planner.hpp"
#include "tubewalk/runtime/plant.hpp"

namespace tubewalk::apps {

/// The plant flags of `simulate` and `qp-dump` (decision 23): the problem file gives the plant's
/// model, parameters, D and U; these choose the rest.
struct PlantCliOptions {
  std::string coriolis = "problem";  ///< on | off | problem
  int substeps = 10;                 ///< RK4 sub-steps per sample
  std::string disturbance = "none";  ///< none | uniform | vertex
  std::uint64_t seed = 1;
};

/// Registers the option group `plant` (--coriolis, --substeps, --disturbance, --seed) on `c`,
/// writing into `o` (which must outlive the parse).
inline void addPlantOptions(CLI::App* c, PlantCliOptions& o) {
  CLI::Option_group* g = c->add_option_group("plant", "the simulated plant (model, parameters, D and U from the problem file)");
  g->add_option("--coriolis", o.coriolis, "plant Coriolis terms: on, off, or as in the problem")
      ->check(CLI::IsMember({"on", "off", "problem"}));
  g->add_option("--substeps", o.substeps, "RK4 sub-steps per sample of the plant")->check(CLI::Range(1, 100000));
  g->add_option("--disturbance", o.disturbance, "none, uniform (in D) or vertex (worst-case vertices of D)")
      ->check(CLI::IsMember({"none", "uniform", "vertex"}));
  g->add_option("--seed", o.seed, "disturbance generator seed");
}

/// The plant model's parameters: the problem's, with `coriolis` as --coriolis says. Throws
/// InputError when --coriolis is on/off and the model has no such parameter.
inline std::map<std::string, double> plantParameters(const graph::Problem& pr, const PlantCliOptions& o) {
  std::map<std::string, double> params = pr.model->parameters();
  if (o.coriolis != "problem") {
    if (!params.count("coriolis"))
      throw InputError("--coriolis", o.coriolis, "model " + pr.model->name() + " has no coriolis option");
    params["coriolis"] = o.coriolis == "on" ? 1.0 : 0.0;
  }
  return params;
}

/// The plant of the flags: the problem's model with plantParameters, RK4 sub-steps, disturbance
/// mode and seed in the problem's D, saturation to `input_limits` (the controller's U).
inline runtime::Plant makePlant(const graph::Problem& pr, const PlantCliOptions& o, double sample_time,
                                const core::Box& input_limits) {
  runtime::PlantOptions po;
  po.substeps = o.substeps;
  po.disturbance = runtime::parseDisturbanceMode(o.disturbance);
  po.disturbance_box = pr.bounds.disturbance;
  po.seed = o.seed;
  po.input_limits = input_limits;
  return runtime::Plant(core::makeModel(pr.model->name(), plantParameters(pr, o)), sample_time, po);
}

/// A user reference flown with tube sets must keep u_ref within u_center ± bounds.input_error of
/// its node (the design's sampled discretisation-error bound assumes it, decision 47): prints one
/// warning naming the first offending sample, input, value and rule, and the number of such samples.
/// Returns the number of offending samples (0 without tube sets: nothing assumes it then).
inline int warnReferenceInputs(const graph::Problem& pr, const core::DesignArtifact& design, const core::Reference& ref,
                               const std::string& source, std::ostream& err) {
  if (!design.sets.computed) return 0;
  const std::string why = planning::referenceInputErrorViolation(pr, ref);
  if (why.empty()) return 0;
  int count = 0;
  for (std::size_t k = 0; k < ref.u.size() && k < ref.node.size(); ++k) {
    if (!pr.graph.hasNode(ref.node[k])) continue;
    const core::Box b = planning::referenceInputBox(pr, ref.node[k]);
    if (b.dim() == ref.u[k].size() && !b.contains(ref.u[k], 1e-9)) ++count;
  }
  err << "warning: " << source << ": " << why << " (" << count << " of " << ref.size()
      << " samples outside; the flight is not covered by the tube certificate)\n";
  return count;
}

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
