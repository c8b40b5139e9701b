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
std::optional<AffineJacobianParametrization> ContinuousModel::affineJacobian() const { return std::nullopt; }

void ContinuousModel::jacobians(const VectorXd& x, const VectorXd& u, MatrixXd& A, MatrixXd& B) const {
  const Index n = x.size();
  const Index m = u.size();
  VectorX<AutoDiff> xa(n), ua(m), fa(n);
  for (Index i = 0; i < n; ++i) xa[i] = AutoDiff(x[i], n + m, i);
  for (Index i = 0; i < m; ++i) ua[i] = AutoDiff(u[i], n + m, n + i);
  rhs(xa, ua, fa);
  A.resize(n, n);
  B.resize(n, m);
  for (Index r = 0; r < n; ++r) {
    VectorXd g = fa[r].derivatives();
    if (g.size() == 0) g = VectorXd::Zero(n + m);  // constant output
    A.row(r) = g.head(n).transpose();
    B.row(r) = g.tail(m).transpose();
  }
}

}  // namespace tubewalk::core
