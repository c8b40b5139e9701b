#include "tubewalk/core/model_registry.hpp"

#include <cctype>
#include <cmath>
#include <deque>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/pendulum.hpp"

namespace tubewalk::core {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::deque<ModelSpec> buildRegistry() {
  std::deque<ModelSpec> r;
  {
    ModelSpec s;
    s.name = "crazyflie_longitudinal";
    s.description = "CrazyFlie longitudinal model, states [x z theta v_f v_u iz], inputs [T omega]";
    s.parameters = {
        {"mass", ParameterSpec::Kind::kReal, 0.034, 0.0, 1e3, true, "kg", "vehicle mass"},
        {"gravity", ParameterSpec::Kind::kReal, 9.81, 0.0, 1e3, true, "m/s^2", "gravitational acceleration"},
        {"coriolis", ParameterSpec::Kind::kBool, 0.0, 0.0, 1.0, false, "", "include the omega*v Coriolis terms"},
    };
    s.make = [](const std::map<std::string, double>& p) {
      CrazyflieLongitudinal::Parameters q;
      q.mass = p.at("mass");
      q.gravity = p.at("gravity");
      q.coriolis = p.at("coriolis") != 0.0;
      return std::unique_ptr<ContinuousModel>(std::make_unique<CrazyflieLongitudinal>(q));
    };
    r.push_back(std::move(s));
  }
  {
    ModelSpec s;
    s.name = "pendulum";
    s.description = "torque-driven pendulum, states [phi phi_dot], input [tau]";
    s.parameters = {
        {"mass", ParameterSpec::Kind::kReal, 1.0, 0.0, 1e6, true, "kg", "bob mass"},
        {"length", ParameterSpec::Kind::kReal, 1.0, 0.0, 1e6, true, "m", "rod length"},
        {"damping", ParameterSpec::Kind::kReal, 0.1, 0.0, 1e6, false, "N*m*s/rad", "viscous damping"},
        {"gravity", ParameterSpec::Kind::kReal, 9.81, 0.0, 1e3, true, "m/s^2", "gravitational acceleration"},
    };
    s.make = [](const std::map<std::string, double>& p) {
      Pendulum::Parameters q;
      q.mass = p.at("mass");
      q.length = p.at("length");
      q.damping = p.at("damping");
      q.gravity = p.at("gravity");
      return std::unique_ptr<ContinuousModel>(std::make_unique<Pendulum>(q));
    };
    r.push_back(std::move(s));
  }
  return r;
}

// A deque: references returned by findModel stay valid when models are added.
struct Registry {
  std::mutex mutex;
  std::deque<ModelSpec> specs = buildRegistry();
};
Registry& registry() {
  static Registry r;
  return r;
}

bool isIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

}  // namespace

void registerModel(ModelSpec spec) {
  if (!isIdentifier(spec.name))
    throw InputError("model.name", spec.name, "must be an identifier (letters, digits, _; not starting with a digit)");
  if (!spec.make) throw std::invalid_argument("registerModel(" + spec.name + "): make is empty");
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& s : r.specs) {
    if (s.name != spec.name) continue;
    if (!s.fingerprint.empty() && s.fingerprint == spec.fingerprint) return;
    throw InputError("model.name", spec.name,
                     s.fingerprint.empty() ? "already registered (a compiled or C++-registered model)"
                                           : "already registered with a different definition; rename the model");
  }
  r.specs.push_back(std::move(spec));
}

std::vector<ModelSpec> modelRegistry() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  return {r.specs.begin(), r.specs.end()};
}

const ModelSpec& findModel(const std::string& name) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& s : r.specs)
    if (s.name == name) return s;
  std::string known;
  for (const auto& s : r.specs) known += (known.empty() ? "" : ", ") + s.name;
  throw InputError("model.name", name, "unknown model; known: " + known);
}

std::unique_ptr<ContinuousModel> makeModel(const std::string& name, const std::map<std::string, double>& params) {
  const ModelSpec& spec = findModel(name);
  std::map<std::string, double> full;
  for (const auto& [k, v] : params) {
    const ParameterSpec* ps = nullptr;
    for (const auto& p : spec.parameters)
      if (p.name == k) ps = &p;
    const std::string field = "model.parameters." + k;
    if (ps == nullptr) {
      std::string known;
      for (const auto& p : spec.parameters) known += (known.empty() ? "" : ", ") + p.name;
      throw InputError(field, num(v), "unknown parameter of " + name + "; known: " + known);
    }
    if (!std::isfinite(v)) throw InputError(field, num(v), "must be finite");
    if (ps->kind == ParameterSpec::Kind::kBool) {
      if (v != 0.0 && v != 1.0) throw InputError(field, num(v), "must be true or false");
    } else {
      if (ps->strictly_positive && !(v > 0.0)) throw InputError(field, num(v), "must be > 0");
      if (v < ps->min || v > ps->max)
        throw InputError(field, num(v), "must be in [" + num(ps->min) + ", " + num(ps->max) + "]");
    }
    full[k] = v;
  }
  for (const auto& p : spec.parameters)
    if (!full.count(p.name)) full[p.name] = p.default_value;
  return spec.make(full);
}

}  // namespace tubewalk::core
