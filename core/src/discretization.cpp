#include "autodiff_jacobian.hpp"
#include "tubewalk/core/discretization.hpp"

#include <cmath>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::core {

std::string toString(DiscretizationMethod m) { return m == DiscretizationMethod::kEuler ? "euler" : "rk4"; }

DiscretizationMethod parseDiscretizationMethod(const std::string& s) {
  if (s == "euler") return DiscretizationMethod::kEuler;
  if (s == "rk4") return DiscretizationMethod::kRk4;
  throw InputError("discretization.method", s, "must be one of euler, rk4");
}

void Discretization::validate() const {
  if (!(sample_time > 0.0) || !std::isfinite(sample_time))
    throw InputError("sample_time", std::to_string(sample_time), "must be a finite number > 0");
  if (substeps < 1) throw InputError("discretization.substeps", std::to_string(substeps), "must be >= 1");
}

DiscreteModel::DiscreteModel(std::shared_ptr<const ContinuousModel> model, Discretization disc)
    : model_(std::move(model)), disc_(disc) {
  TUBEWALK_DEMAND(model_ != nullptr, "DiscreteModel needs a model");
  disc_.validate();
}

VectorXd DiscreteModel::step(const VectorXd& x, const VectorXd& u) const {
  VectorXd out(x.size());
  step<double>(x, u, out);
  return out;
}

void DiscreteModel::jacobians(const VectorXd& x, const VectorXd& u, MatrixXd& A, MatrixXd& B) const {
  detail::autodiffJacobians(
      x, u,
      [this](const VectorX<AutoDiff>& xa_, const VectorX<AutoDiff>& ua_, VectorX<AutoDiff>& fa_) { step<AutoDiff>(xa_, ua_, fa_); },
      A, B);
}

}  // namespace tubewalk::core
