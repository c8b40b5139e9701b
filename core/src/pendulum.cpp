#include "tubewalk/core/pendulum.hpp"

#include <cmath>

#include "tubewalk/core/error.hpp"

namespace tubewalk::core {

Pendulum::Pendulum(Parameters p) : p_(p) {
  if (!(p_.mass > 0.0)) throw InputError("model.parameters.mass", std::to_string(p_.mass), "must be > 0");
  if (!(p_.length > 0.0)) throw InputError("model.parameters.length", std::to_string(p_.length), "must be > 0");
  if (!(p_.damping >= 0.0)) throw InputError("model.parameters.damping", std::to_string(p_.damping), "must be >= 0");
  states_ = {{"phi", "rad", true}, {"phi_dot", "rad/s", false}};
  inputs_ = {{"tau", "N*m", false}};
}

std::map<std::string, double> Pendulum::parameters() const {
  return {{"mass", p_.mass}, {"length", p_.length}, {"damping", p_.damping}, {"gravity", p_.gravity}};
}

std::optional<VectorXd> Pendulum::steadyStateInput(const VectorXd& x) const {
  if (x.size() != 2 || std::abs(x[1]) > 1e-12) return std::nullopt;
  VectorXd u(1);
  u << p_.mass * p_.gravity * p_.length * std::sin(x[0]);
  return u;
}

}  // namespace tubewalk::core
