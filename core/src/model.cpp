#include "autodiff_jacobian.hpp"
#include "tubewalk/core/model.hpp"

#include <stdexcept>

namespace tubewalk::core {

std::vector<bool> ContinuousModel::angleMask() const {
  std::vector<bool> m;
  for (const auto& s : states()) m.push_back(s.angle);
  return m;
}

std::vector<std::string> ContinuousModel::stateNames() const {
  std::vector<std::string> v;
  for (const auto& s : states()) v.push_back(s.name);
  return v;
}

std::vector<std::string> ContinuousModel::inputNames() const {
  std::vector<std::string> v;
  for (const auto& s : inputs()) v.push_back(s.name);
  return v;
}

std::optional<VectorXd> ContinuousModel::steadyStateInput(const VectorXd& /*x*/) const { return std::nullopt; }

void ContinuousModel::rhs(const VectorX<Interval>& /*x*/, const VectorX<Interval>& /*u*/, VectorX<Interval>& /*xdot*/) const {
  throw std::logic_error("model " + name() + " has no interval evaluation");
}
void ContinuousModel::rhs(const VectorX<IntervalDual>& /*x*/, const VectorX<IntervalDual>& /*u*/,
                          VectorX<IntervalDual>& /*xdot*/) const {
  throw std::logic_error("model " + name() + " has no interval evaluation");
}
void ContinuousModel::rhs(const VectorX<IntervalHessian>& /*x*/, const VectorX<IntervalHessian>& /*u*/,
                          VectorX<IntervalHessian>& /*xdot*/) const {
  throw std::logic_error("model " + name() + " has no interval evaluation");
}
std::optional<AffineJacobianParametrization> ContinuousModel::affineJacobian() const { return std::nullopt; }

void ContinuousModel::jacobians(const VectorXd& x, const VectorXd& u, MatrixXd& A, MatrixXd& B) const {
  detail::autodiffJacobians(
      x, u,
      [this](const VectorX<AutoDiff>& xa_, const VectorX<AutoDiff>& ua_, VectorX<AutoDiff>& fa_) { rhs(xa_, ua_, fa_); },
      A, B);
}

}  // namespace tubewalk::core
