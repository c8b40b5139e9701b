#pragma once
/// @file pendulum.hpp
/// Torque-driven pendulum, a second small model that shows the framework is not drone-specific:
///   states [φ, φ̇] (rad on S¹, rad/s), input [τ] (N·m)
///   φ̈ = (τ − b φ̇) / (m l²) − (g / l) sin φ      (φ = 0 hanging down)
/// Any φ* is an equilibrium with τ* = m g l sin φ*.
#include "tubewalk/core/model.hpp"

namespace tubewalk::core {

class Pendulum final : public ModelBase<Pendulum> {
 public:
  struct Parameters {
    double mass = 1.0;      ///< kg
    double length = 1.0;    ///< m
    double damping = 0.1;   ///< N·m·s/rad
    double gravity = 9.81;  ///< m/s²
  };
  Pendulum() : Pendulum(Parameters{}) {}
  explicit Pendulum(Parameters p);

  [[nodiscard]] std::string name() const override { return "pendulum"; }
  [[nodiscard]] const std::vector<VariableInfo>& states() const override { return states_; }
  [[nodiscard]] const std::vector<VariableInfo>& inputs() const override { return inputs_; }
  [[nodiscard]] std::map<std::string, double> parameters() const override;
  [[nodiscard]] std::optional<VectorXd> steadyStateInput(const VectorXd& x) const override;

  template <class S>
  void dynamics(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const {
    using std::sin;
    const S ml2 = S(p_.mass * p_.length * p_.length);
    xdot.resize(2);
    xdot[0] = x[1];
    xdot[1] = (u[0] - S(p_.damping) * x[1]) / ml2 - S(p_.gravity / p_.length) * sin(x[0]);
  }

 private:
  Parameters p_;
  std::vector<VariableInfo> states_;
  std::vector<VariableInfo> inputs_;
};

}  // namespace tubewalk::core
