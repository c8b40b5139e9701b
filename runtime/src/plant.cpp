#include "tubewalk/runtime/plant.hpp"

#include <algorithm>
#include <cmath>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/core/model_registry.hpp"

namespace tubewalk::runtime {

std::string toString(DisturbanceMode m) {
  switch (m) {
    case DisturbanceMode::kNone: return "none";
    case DisturbanceMode::kUniform: return "uniform";
    case DisturbanceMode::kVertex: return "vertex";
  }
  return "none";
}

DisturbanceMode parseDisturbanceMode(const std::string& s) {
  if (s == "none") return DisturbanceMode::kNone;
  if (s == "uniform") return DisturbanceMode::kUniform;
  if (s == "vertex") return DisturbanceMode::kVertex;
  throw InputError("disturbance", s, "must be one of none, uniform, vertex");
}

void PlantOptions::validate(int n, int m) const {
  if (substeps < 1) throw InputError("plant.substeps", std::to_string(substeps), "must be >= 1");
  if (disturbance != DisturbanceMode::kNone) {
    if (disturbance_box.dim() != n)
      throw InputError("plant.disturbance_box", std::to_string(disturbance_box.dim()) + " entries",
                       "must have n = " + std::to_string(n) + " entries when disturbances are on");
    if (disturbance_box.empty() || !disturbance_box.lower.allFinite() || !disturbance_box.upper.allFinite())
      throw InputError("plant.disturbance_box", "empty or non-finite", "must be a finite box with lower <= upper");
  }
  if (input_limits.dim() != 0) {
    if (input_limits.dim() != m)
      throw InputError("plant.input_limits", std::to_string(input_limits.dim()) + " entries",
                       "must have m = " + std::to_string(m) + " entries");
    if (input_limits.empty()) throw InputError("plant.input_limits", "lower > upper", "must have lower <= upper");
  }
}

std::shared_ptr<const core::ContinuousModel> plantModel(const core::DesignArtifact& design,
                                                        std::optional<bool> coriolis) {
  if (design.model_definition) core::registerModelDefinition(*design.model_definition);
  std::map<std::string, double> params(design.model_parameters.begin(), design.model_parameters.end());
  if (coriolis.has_value()) {
    const core::ModelSpec& spec = core::findModel(design.model);
    const bool has = std::any_of(spec.parameters.begin(), spec.parameters.end(),
                                 [](const core::ParameterSpec& p) { return p.name == "coriolis"; });
    if (!has) throw InputError("plant.coriolis", *coriolis ? "true" : "false", "model " + design.model + " has no coriolis option");
    params["coriolis"] = *coriolis ? 1.0 : 0.0;
  }
  return core::makeModel(design.model, params);
}

namespace {
core::Discretization plantDiscretization(double sample_time, int substeps) {
  core::Discretization d;
  d.method = core::DiscretizationMethod::kRk4;
  d.substeps = substeps;
  d.sample_time = sample_time;
  return d;
}
}  // namespace

Plant::Plant(std::shared_ptr<const core::ContinuousModel> model, double sample_time, PlantOptions options)
    : map_(std::move(model), plantDiscretization(sample_time, std::max(options.substeps, 1))),
      options_(std::move(options)),
      rng_(options_.seed) {
  options_.validate(map_.stateDim(), map_.inputDim());
}

void Plant::saturate(const VectorXd& u, VectorXd& u_sat) const {
  u_sat = u;
  if (options_.input_limits.dim() == 0) return;
  u_sat = u.cwiseMax(options_.input_limits.lower).cwiseMin(options_.input_limits.upper);
}

void Plant::drawDisturbance(VectorXd& d) {
  const int n = map_.stateDim();
  d = VectorXd::Zero(n);
  if (options_.disturbance == DisturbanceMode::kNone) return;
  const core::Box& D = options_.disturbance_box;
  if (options_.disturbance == DisturbanceMode::kUniform) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int i = 0; i < n; ++i) d[i] = D.lower[i] + U(rng_) * (D.upper[i] - D.lower[i]);
  } else {
    std::bernoulli_distribution coin(0.5);
    for (int i = 0; i < n; ++i) d[i] = coin(rng_) ? D.upper[i] : D.lower[i];
  }
}

void Plant::step(const VectorXd& x, const VectorXd& u, VectorXd& x_next, VectorXd* applied_input,
                 VectorXd* disturbance) {
  VectorXd us;
  saturate(u, us);
  VectorXd d;
  drawDisturbance(d);
  map_.step<double>(x, us, x_next);
  x_next += d;
  if (applied_input != nullptr) *applied_input = us;
  if (disturbance != nullptr) *disturbance = d;
}

}  // namespace tubewalk::runtime
