#pragma once
/// @file model.hpp
/// Continuous-time models ẋ = F(x, u), written once as a template on the scalar type and
/// evaluated in double, float and AutoDiff (Jacobians) through one virtual interface.
///
/// A model is immutable after construction (STYLE.md, model/data split): evaluating it writes only
/// into caller-provided vectors.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tubewalk/core/interval.hpp"
#include "tubewalk/core/jacobian_parametrization.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

/// Name, unit and topology of one state or input coordinate.
struct VariableInfo {
  std::string name;   ///< e.g. "theta"
  std::string unit;   ///< e.g. "rad"
  bool angle = false; ///< lives on S¹: errors in it are wrapped into (−π, π]
};

/// Continuous-time model ẋ = F(x, u). Implement it by deriving from ModelBase<Derived>.
class ContinuousModel {
 public:
  virtual ~ContinuousModel() = default;

  /// Registry name, e.g. "crazyflie_longitudinal".
  [[nodiscard]] virtual std::string name() const = 0;
  [[nodiscard]] virtual const std::vector<VariableInfo>& states() const = 0;
  [[nodiscard]] virtual const std::vector<VariableInfo>& inputs() const = 0;
  /// Numeric parameters by name (as given in the problem file, defaults filled in).
  [[nodiscard]] virtual std::map<std::string, double> parameters() const = 0;

  [[nodiscard]] int stateDim() const { return static_cast<int>(states().size()); }
  [[nodiscard]] int inputDim() const { return static_cast<int>(inputs().size()); }
  [[nodiscard]] std::vector<bool> angleMask() const;
  [[nodiscard]] std::vector<std::string> stateNames() const;
  [[nodiscard]] std::vector<std::string> inputNames() const;

  /// ẋ = F(x, u). @param x size n, @param u size m, @param xdot out, size n.
  virtual void rhs(const VectorX<double>& x, const VectorX<double>& u, VectorX<double>& xdot) const = 0;
  virtual void rhs(const VectorX<float>& x, const VectorX<float>& u, VectorX<float>& xdot) const = 0;
  virtual void rhs(const VectorX<AutoDiff>& x, const VectorX<AutoDiff>& u, VectorX<AutoDiff>& xdot) const = 0;
  /// Interval enclosure of F over a box, and of F with its partial derivatives (interval.hpp).
  /// ModelBase provides both; the defaults throw std::logic_error.
  virtual void rhs(const VectorX<Interval>& x, const VectorX<Interval>& u, VectorX<Interval>& xdot) const;
  virtual void rhs(const VectorX<IntervalDual>& x, const VectorX<IntervalDual>& u, VectorX<IntervalDual>& xdot) const;
  /// Enclosure of F with its first and second partial derivatives over a box (IntervalHessian);
  /// ModelBase provides it, the default throws std::logic_error.
  virtual void rhs(const VectorX<IntervalHessian>& x, const VectorX<IntervalHessian>& u,
                   VectorX<IntervalHessian>& xdot) const;

  /// Model-supplied affine parametrisation of ∂F/∂x, ∂F/∂u with sound parameter ranges
  /// (jacobian_parametrization.hpp, SPEC §3.1); nullopt when the model has none.
  [[nodiscard]] virtual std::optional<AffineJacobianParametrization> affineJacobian() const;

  /// Input that holds state x at rest (ẋ = 0), if the model knows one (e.g. hover thrust).
  [[nodiscard]] virtual std::optional<VectorXd> steadyStateInput(const VectorXd& x) const;

  /// Continuous Jacobians ∂F/∂x (n×n) and ∂F/∂u (n×m) at (x, u), by AutoDiff.
  void jacobians(const VectorXd& x, const VectorXd& u, MatrixXd& A, MatrixXd& B) const;

  [[nodiscard]] virtual std::unique_ptr<ContinuousModel> clone() const = 0;
};

/// CRTP helper: Derived provides
///   `template <class S> void dynamics(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const`
/// and gets every scalar overload of ContinuousModel::rhs.
template <class Derived>
class ModelBase : public ContinuousModel {
 public:
  using ContinuousModel::rhs;
  void rhs(const VectorX<double>& x, const VectorX<double>& u, VectorX<double>& xdot) const final {
    self().dynamics(x, u, xdot);
  }
  void rhs(const VectorX<float>& x, const VectorX<float>& u, VectorX<float>& xdot) const final {
    self().dynamics(x, u, xdot);
  }
  void rhs(const VectorX<AutoDiff>& x, const VectorX<AutoDiff>& u, VectorX<AutoDiff>& xdot) const final {
    self().dynamics(x, u, xdot);
  }
  void rhs(const VectorX<Interval>& x, const VectorX<Interval>& u, VectorX<Interval>& xdot) const final {
    self().dynamics(x, u, xdot);
  }
  void rhs(const VectorX<IntervalDual>& x, const VectorX<IntervalDual>& u, VectorX<IntervalDual>& xdot) const final {
    self().dynamics(x, u, xdot);
  }
  void rhs(const VectorX<IntervalHessian>& x, const VectorX<IntervalHessian>& u,
           VectorX<IntervalHessian>& xdot) const final {
    self().dynamics(x, u, xdot);
  }
  [[nodiscard]] std::unique_ptr<ContinuousModel> clone() const final {
    return std::make_unique<Derived>(self());
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace tubewalk::core
