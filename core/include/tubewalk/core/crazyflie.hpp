#pragma once
/// @file crazyflie.hpp
/// CrazyFlie longitudinal model (SPEC §1, misprint of v̇_f corrected):
///   states x = [x, z, θ, v_f, v_u, ∫z]  (m, m, rad, m/s, m/s, m·s), θ on S¹
///   inputs u = [T, ω]                   (N, rad/s)
///   ẋ   =  v_f cos θ + v_u sin θ
///   ż   = −v_f sin θ + v_u cos θ
///   θ̇   =  ω
///   v̇_f =  g sin θ        − c ω v_u
///   v̇_u =  T/m − g cos θ  + c ω v_f
///   d∫z/dt = z
/// c = 1 with the `coriolis` option, 0 otherwise (the paper's kinematic model). Hover: θ = 0,
/// v = 0, T = m g, ω = 0 at any (x, z, ∫z).
#include "tubewalk/core/model.hpp"

namespace tubewalk::core {

class CrazyflieLongitudinal final : public ModelBase<CrazyflieLongitudinal> {
 public:
  struct Parameters {
    double mass = 0.034;    ///< kg, > 0
    double gravity = 9.81;  ///< m/s², > 0
    bool coriolis = false;  ///< include the −ω v_u / +ω v_f terms
  };
  enum StateIndex : int { kX = 0, kZ, kTheta, kVf, kVu, kIz };
  enum InputIndex : int { kThrust = 0, kPitchRate };

  CrazyflieLongitudinal() : CrazyflieLongitudinal(Parameters{}) {}
  explicit CrazyflieLongitudinal(Parameters p);

  [[nodiscard]] std::string name() const override { return "crazyflie_longitudinal"; }
  [[nodiscard]] const std::vector<VariableInfo>& states() const override { return states_; }
  [[nodiscard]] const std::vector<VariableInfo>& inputs() const override { return inputs_; }
  [[nodiscard]] std::map<std::string, double> parameters() const override;
  [[nodiscard]] std::optional<VectorXd> steadyStateInput(const VectorXd& x) const override;
  /// θ = (cos θ, sin θ, −v_f sin θ + v_u cos θ, −v_f cos θ − v_u sin θ) and, with Coriolis, also
  /// (ω, v_f, v_u). Joint enclosures: (cos, sin) by the arc polygon, the rotated velocity pair
  /// by the disk of radius max ‖(v_f, v_u)‖ clipped by its interval box.
  [[nodiscard]] std::optional<AffineJacobianParametrization> affineJacobian() const override;
  [[nodiscard]] const Parameters& params() const { return p_; }
  [[nodiscard]] double hoverThrust() const { return p_.mass * p_.gravity; }

  template <class S>
  void dynamics(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const {
    using std::cos;
    using std::sin;
    const S th = x[kTheta];
    const S vf = x[kVf];
    const S vu = x[kVu];
    const S c = S(p_.coriolis ? 1.0 : 0.0);
    const S g = S(p_.gravity);
    const S ct = cos(th);
    const S st = sin(th);
    xdot.resize(6);
    xdot[kX] = vf * ct + vu * st;
    xdot[kZ] = -vf * st + vu * ct;
    xdot[kTheta] = u[kPitchRate];
    xdot[kVf] = g * st - c * u[kPitchRate] * vu;
    xdot[kVu] = u[kThrust] / S(p_.mass) - g * ct + c * u[kPitchRate] * vf;
    xdot[kIz] = x[kZ];
  }

 private:
  Parameters p_;
  std::vector<VariableInfo> states_;
  std::vector<VariableInfo> inputs_;
};

}  // namespace tubewalk::core
