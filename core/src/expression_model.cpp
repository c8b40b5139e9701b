#include "tubewalk/core/expression_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"

namespace tubewalk::core {
namespace {

constexpr double kSteadyTolerance = 1e-9;  // max |F_i(x, u)| accepted as "at rest"

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

bool isIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

InputError located(const SourceText& src, const ExpressionError& e) {
  const std::string where = src.column > 0 ? "column " + std::to_string(src.column + e.column())
                                           : "character " + std::to_string(e.column() + 1) + " of the expression";
  return InputError(src.field, src.text, std::string(e.what()) + " (" + where + ")", src.file, src.line);
}

struct NewtonResult {
  VectorXd u;
  VectorXd residual;
};

/// Gauss–Newton with Levenberg damping on min_u ‖F(x, u)‖² from u0.
NewtonResult gaussNewton(const ContinuousModel& model, const VectorXd& x, VectorXd u) {
  const int n = model.stateDim();
  VectorXd f(n);
  model.rhs(x, u, f);
  MatrixXd A, B;
  double lambda = 1e-12;
  for (int it = 0; it < 60 && f.lpNorm<Eigen::Infinity>() > 1e-14; ++it) {
    model.jacobians(x, u, A, B);
    const MatrixXd H = B.transpose() * B;
    const VectorXd g = B.transpose() * f;
    if (g.lpNorm<Eigen::Infinity>() < 1e-300) break;
    bool improved = false;
    for (int k = 0; k < 30; ++k) {
      const MatrixXd Hl = H + lambda * (1.0 + H.diagonal().cwiseAbs().maxCoeff()) * MatrixXd::Identity(H.rows(), H.cols());
      const VectorXd du = -Hl.ldlt().solve(g);
      const VectorXd un = u + du;
      VectorXd fn(n);
      model.rhs(x, un, fn);
      if (fn.allFinite() && fn.squaredNorm() < f.squaredNorm()) {
        u = un;
        f = fn;
        lambda = std::max(1e-14, lambda * 0.1);
        improved = true;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
  }
  return {u, f};
}

}  // namespace

std::string ModelDefinition::fingerprint() const {
  std::ostringstream s;
  s << std::setprecision(17) << "name " << name << '\n';
  for (const auto& v : states) s << "state " << v.name << ' ' << v.unit << ' ' << v.angle << '\n';
  for (const auto& v : inputs) s << "input " << v.name << ' ' << v.unit << ' ' << v.angle << '\n';
  for (const auto& p : parameters) s << "parameter " << p.name << ' ' << p.value << ' ' << p.unit << '\n';
  for (const auto& e : equations) s << "equation " << e.text << '\n';
  for (const auto& e : steady_state) s << "steady " << e.text << '\n';
  return s.str();
}

ExpressionModel::ExpressionModel(const ModelDefinition& def, const std::map<std::string, double>& parameters)
    : def_(std::make_shared<const ModelDefinition>(def)) {
  const ModelDefinition& d = *def_;
  const auto fail = [&](const std::string& field, const std::string& value, const std::string& rule) {
    throw InputError(field, value, rule, d.file, d.line);
  };
  if (!isIdentifier(d.name)) fail("model.name", d.name, "must be an identifier (letters, digits, _)");
  if (d.states.empty()) fail("model.states", "[]", "a model needs at least one state");
  std::set<std::string> seen;
  const auto& reserved = Expression::reservedNames();
  const auto checkName = [&](const std::string& field, const std::string& nm) {
    if (!isIdentifier(nm)) fail(field, nm, "must be an identifier (letters, digits, _; not starting with a digit)");
    if (std::find(reserved.begin(), reserved.end(), nm) != reserved.end())
      fail(field, nm, "is reserved (a function or constant name)");
    if (!seen.insert(nm).second) fail(field, nm, "name used twice among states, inputs and parameters");
  };
  for (const auto& v : d.states) checkName("model.states", v.name);
  for (const auto& v : d.inputs) checkName("model.inputs", v.name);
  for (const auto& p : d.parameters) {
    checkName("model.parameters", p.name);
    if (!std::isfinite(p.value)) fail("model.parameters." + p.name, num(p.value), "must be finite");
    params_[p.name] = p.value;
  }
  for (const auto& [k, v] : parameters) {
    if (!params_.count(k)) {
      std::string known;
      for (const auto& p : d.parameters) known += (known.empty() ? "" : ", ") + p.name;
      throw InputError("model.parameters." + k, num(v), "unknown parameter of " + d.name + "; known: " + known);
    }
    if (!std::isfinite(v)) throw InputError("model.parameters." + k, num(v), "must be finite");
    params_[k] = v;
  }
  if (d.equations.size() != d.states.size())
    fail("model.equations", std::to_string(d.equations.size()) + " equations",
         "must have one equation per state (" + std::to_string(d.states.size()) + ")");

  const auto resolver = [&](bool allow_inputs) {
    return [&, allow_inputs](const std::string& nm) -> std::optional<ExprSymbol> {
      for (std::size_t i = 0; i < d.states.size(); ++i)
        if (d.states[i].name == nm) return ExprSymbol{ExprSymbol::Kind::kState, static_cast<int>(i), 0.0};
      if (allow_inputs)
        for (std::size_t i = 0; i < d.inputs.size(); ++i)
          if (d.inputs[i].name == nm) return ExprSymbol{ExprSymbol::Kind::kInput, static_cast<int>(i), 0.0};
      const auto it = params_.find(nm);
      if (it != params_.end()) return ExprSymbol{ExprSymbol::Kind::kConstant, 0, it->second};
      return std::nullopt;
    };
  };
  const auto eq_resolve = resolver(true);
  for (const auto& src : d.equations) {
    try {
      equations_.push_back(Expression::parse(src.text, eq_resolve));
    } catch (const ExpressionError& e) {
      throw located(src, e);
    }
  }
  if (!d.steady_state.empty()) {
    if (d.steady_state.size() != d.inputs.size())
      fail("model.steady_state", std::to_string(d.steady_state.size()) + " entries",
           "must give one expression per input (" + std::to_string(d.inputs.size()) + ") or none (Newton)");
    const auto ss_resolve = resolver(false);
    for (const auto& src : d.steady_state) {
      try {
        steady_.push_back(Expression::parse(src.text, ss_resolve));
      } catch (const ExpressionError& e) {
        InputError err = located(src, e);
        // An input name in a steady-state expression is the likely slip: say so.
        for (const auto& in : d.inputs)
          if (std::string(e.what()) == "unknown symbol '" + in.name + "'")
            err = InputError(src.field, src.text,
                             "an input (" + in.name + ") cannot appear in a steady-state expression; use states and parameters",
                             src.file, src.line);
        throw err;
      }
    }
  }
}

template <class S>
void ExpressionModel::evaluate(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const {
  xdot.resize(static_cast<Index>(equations_.size()));
  for (std::size_t i = 0; i < equations_.size(); ++i) xdot[static_cast<Index>(i)] = equations_[i].evaluate<S>(x, u);
}

void ExpressionModel::rhs(const VectorX<double>& x, const VectorX<double>& u, VectorX<double>& xdot) const {
  evaluate(x, u, xdot);
}
void ExpressionModel::rhs(const VectorX<float>& x, const VectorX<float>& u, VectorX<float>& xdot) const {
  evaluate(x, u, xdot);
}
void ExpressionModel::rhs(const VectorX<AutoDiff>& x, const VectorX<AutoDiff>& u, VectorX<AutoDiff>& xdot) const {
  evaluate(x, u, xdot);
}
void ExpressionModel::rhs(const VectorX<Interval>& x, const VectorX<Interval>& u, VectorX<Interval>& xdot) const {
  evaluate(x, u, xdot);
}
void ExpressionModel::rhs(const VectorX<IntervalDual>& x, const VectorX<IntervalDual>& u,
                          VectorX<IntervalDual>& xdot) const {
  evaluate(x, u, xdot);
}

void ExpressionModel::rhs(const VectorX<IntervalHessian>& x, const VectorX<IntervalHessian>& u,
                          VectorX<IntervalHessian>& xdot) const {
  evaluate(x, u, xdot);
}

std::optional<VectorXd> ExpressionModel::steadyStateInput(const VectorXd& x) const {
  const int n = stateDim(), m = inputDim();
  if (x.size() != n) return std::nullopt;
  VectorXd u = VectorXd::Zero(m);
  VectorXd f(n);
  if (!steady_.empty()) {
    const VectorXd none(0);
    for (int i = 0; i < m; ++i) u[i] = steady_[static_cast<std::size_t>(i)].evaluate<double>(x, none);
    rhs(x, u, f);
  } else {
    const NewtonResult r = gaussNewton(*this, x, u);
    u = r.u;
    f = r.residual;
  }
  if (!u.allFinite() || !f.allFinite() || f.lpNorm<Eigen::Infinity>() > kSteadyTolerance) return std::nullopt;
  return u;
}

std::unique_ptr<ContinuousModel> ExpressionModel::clone() const { return std::make_unique<ExpressionModel>(*this); }

std::string steadyStateFailure(const ContinuousModel& model, const VectorXd& x) {
  if (model.steadyStateInput(x)) return "";
  const int n = model.stateDim(), m = model.inputDim();
  if (x.size() != n) return "the state has " + std::to_string(x.size()) + " entries, the model " + std::to_string(n);
  const NewtonResult r = gaussNewton(model, x, VectorXd::Zero(m));
  Index worst = 0;
  (void)r.residual.cwiseAbs().maxCoeff(&worst);
  const auto& s = model.states()[static_cast<std::size_t>(worst)];
  std::string best;
  for (int i = 0; i < m; ++i)
    best += (best.empty() ? "" : ", ") + model.inputs()[static_cast<std::size_t>(i)].name + " = " + num(r.u[i]);
  const std::string unit = s.unit.empty() ? "" : " " + s.unit + "/s";
  return "equation " + s.name + ": d" + s.name + "/dt = " + num(r.residual[worst]) + unit +
         " != 0 at the best input found (" + best + ")";
}

void registerModelDefinition(const ModelDefinition& def) {
  (void)ExpressionModel(def);  // parse errors surface here, with their positions
  ModelSpec spec;
  spec.name = def.name;
  spec.description = def.description.empty() ? "model defined in " + (def.file.empty() ? std::string("text") : def.file)
                                              : def.description;
  for (const auto& p : def.parameters) {
    ParameterSpec ps;
    ps.name = p.name;
    ps.kind = ParameterSpec::Kind::kReal;
    ps.default_value = p.value;
    ps.unit = p.unit;
    ps.description = p.description;
    spec.parameters.push_back(ps);
  }
  auto shared = std::make_shared<const ModelDefinition>(def);
  spec.definition = shared;
  spec.fingerprint = def.fingerprint();
  spec.make = [shared](const std::map<std::string, double>& params) {
    return std::unique_ptr<ContinuousModel>(std::make_unique<ExpressionModel>(*shared, params));
  };
  try {
    registerModel(std::move(spec));
  } catch (const InputError& e) {
    throw e.at(def.file, def.line);
  }
}

}  // namespace tubewalk::core
