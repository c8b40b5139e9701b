#pragma once
/// @file discretization.hpp
/// The discrete map x⁺ = f(x, u) + d of a continuous model under a named discretisation:
/// explicit Euler or classical RK4, each with `substeps` equal sub-steps of T_s / substeps, and
/// input held constant over the sample (zero-order hold). The disturbance d is additive per
/// sample (it bounds the plant/model mismatch of one step, SPEC §5).
#include <memory>
#include <string>

#include "tubewalk/core/model.hpp"

namespace tubewalk::core {

enum class DiscretizationMethod { kEuler, kRk4 };

/// "euler" / "rk4".
[[nodiscard]] std::string toString(DiscretizationMethod m);
/// Parses "euler" / "rk4"; throws InputError(field "discretization.method") otherwise.
[[nodiscard]] DiscretizationMethod parseDiscretizationMethod(const std::string& s);

struct Discretization {
  DiscretizationMethod method = DiscretizationMethod::kEuler;
  int substeps = 1;          ///< ≥ 1
  double sample_time = 0.04; ///< T_s in s, > 0
  /// Throws InputError naming the first violated rule.
  void validate() const;
};

/// x⁺ = f(x, u) for a continuous model and a discretisation. Immutable; thread-safe.
class DiscreteModel {
 public:
  DiscreteModel(std::shared_ptr<const ContinuousModel> model, Discretization disc);

  [[nodiscard]] const ContinuousModel& continuous() const { return *model_; }
  [[nodiscard]] std::shared_ptr<const ContinuousModel> continuousPtr() const { return model_; }
  [[nodiscard]] const Discretization& discretization() const { return disc_; }
  [[nodiscard]] int stateDim() const { return model_->stateDim(); }
  [[nodiscard]] int inputDim() const { return model_->inputDim(); }
  [[nodiscard]] double sampleTime() const { return disc_.sample_time; }

  /// One sample of the map in scalar type S (double, float or AutoDiff).
  template <class S>
  void step(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& x_next) const;

  [[nodiscard]] VectorXd step(const VectorXd& x, const VectorXd& u) const;

  /// Jacobians of the discrete map: A = ∂f/∂x (n×n), B = ∂f/∂u (n×m), by AutoDiff.
  void jacobians(const VectorXd& x, const VectorXd& u, MatrixXd& A, MatrixXd& B) const;

 private:
  std::shared_ptr<const ContinuousModel> model_;
  Discretization disc_;
};

template <class S>
void DiscreteModel::step(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& x_next) const {
  const S h = S(disc_.sample_time / disc_.substeps);
  VectorX<S> xc = x;
  VectorX<S> k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size()), tmp(x.size());
  for (int s = 0; s < disc_.substeps; ++s) {
    if (disc_.method == DiscretizationMethod::kEuler) {
      model_->rhs(xc, u, k1);
      xc = xc + h * k1;
    } else {
      model_->rhs(xc, u, k1);
      tmp = xc + (h / S(2)) * k1;
      model_->rhs(tmp, u, k2);
      tmp = xc + (h / S(2)) * k2;
      model_->rhs(tmp, u, k3);
      tmp = xc + h * k3;
      model_->rhs(tmp, u, k4);
      xc = xc + (h / S(6)) * (k1 + S(2) * k2 + S(2) * k3 + k4);
    }
  }
  x_next = xc;
}

}  // namespace tubewalk::core
