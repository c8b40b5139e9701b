#include "tubewalk/core/crazyflie.hpp"

#include <cmath>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::core {

CrazyflieLongitudinal::CrazyflieLongitudinal(Parameters p) : p_(p) {
  if (!(p_.mass > 0.0)) throw InputError("model.parameters.mass", std::to_string(p_.mass), "must be > 0");
  if (!(p_.gravity > 0.0)) throw InputError("model.parameters.gravity", std::to_string(p_.gravity), "must be > 0");
  states_ = {{"x", "m", false},   {"z", "m", false},    {"theta", "rad", true},
             {"v_f", "m/s", false}, {"v_u", "m/s", false}, {"iz", "m*s", false}};
  inputs_ = {{"T", "N", false}, {"omega", "rad/s", false}};
}

std::map<std::string, double> CrazyflieLongitudinal::parameters() const {
  return {{"mass", p_.mass}, {"gravity", p_.gravity}, {"coriolis", p_.coriolis ? 1.0 : 0.0}};
}

std::optional<VectorXd> CrazyflieLongitudinal::steadyStateInput(const VectorXd& x) const {
  // At rest (v = 0) only θ = 0 balances gravity with body-up thrust. ∫z integrates z, so hover
  // is steady in every state but ∫z unless z = 0 (altitudes are relative to the hover altitude).
  if (x.size() != 6) return std::nullopt;
  const double tol = 1e-12;
  if (std::abs(x[kVf]) > tol || std::abs(x[kVu]) > tol) return std::nullopt;
  if (std::abs(wrapAngle(x[kTheta])) > 1e-9) return std::nullopt;
  VectorXd u(2);
  u << hoverThrust(), 0.0;
  return u;
}

}  // namespace tubewalk::core
