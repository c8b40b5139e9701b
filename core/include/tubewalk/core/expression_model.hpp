#pragma once
/// @file expression_model.hpp
/// A model written as text (docs/model-format.md): named states, inputs and parameters and one
/// right-hand side expression per state, ẋ_i = f_i(x, u; p). The definition is plain data (the
/// YAML reader lives in graph; the design artifact embeds the definition as JSON so the runtime
/// rebuilds the model without a parser dependency).
///
/// ExpressionModel parses every equation once at construction into an Expression tree and
/// evaluates it in double, float, AutoDiff (exact Jacobians, Ipopt gradients), Interval and
/// IntervalDual (sound enclosures of F and of ∂F over a box, SPEC §3.2).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tubewalk/core/expression.hpp"
#include "tubewalk/core/model.hpp"

namespace tubewalk::core {

/// One expression with where it was written (for error messages).
struct SourceText {
  std::string text;
  std::string file;
  int line = 0;        ///< 1-based; 0 unknown
  int column = 0;      ///< 1-based column of the text's first character; 0 when unknown (block scalar)
  std::string field;   ///< e.g. "model.equations.v_f"
};

struct ModelParameterDef {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string description;
};

struct ModelDefinition {
  std::string name;
  std::string description;
  std::vector<VariableInfo> states;
  std::vector<VariableInfo> inputs;
  std::vector<ModelParameterDef> parameters;
  std::vector<SourceText> equations;     ///< one per state, in state order
  std::vector<SourceText> steady_state;  ///< empty (Newton) or one input expression per input
  std::string file;                      ///< where the definition was read (messages only)
  int line = 0;

  /// Canonical text of everything that defines the model (not where it was written): two
  /// definitions with equal fingerprints are the same model.
  [[nodiscard]] std::string fingerprint() const;
};

class ExpressionModel final : public ContinuousModel {
 public:
  /// Parses the equations with the parameter values of `def`, overridden by `parameters` (every
  /// key must be a parameter of the definition). Throws InputError `FILE:LINE: field: text: rule
  /// (column C)` for unknown symbols, division by a constant 0, syntax errors, duplicate or
  /// reserved names, a missing or extra equation.
  explicit ExpressionModel(const ModelDefinition& def, const std::map<std::string, double>& parameters = {});

  [[nodiscard]] std::string name() const override { return def_->name; }
  [[nodiscard]] const std::vector<VariableInfo>& states() const override { return def_->states; }
  [[nodiscard]] const std::vector<VariableInfo>& inputs() const override { return def_->inputs; }
  [[nodiscard]] std::map<std::string, double> parameters() const override { return params_; }
  [[nodiscard]] const ModelDefinition& definition() const { return *def_; }

  using ContinuousModel::rhs;
  void rhs(const VectorX<double>& x, const VectorX<double>& u, VectorX<double>& xdot) const override;
  void rhs(const VectorX<float>& x, const VectorX<float>& u, VectorX<float>& xdot) const override;
  void rhs(const VectorX<AutoDiff>& x, const VectorX<AutoDiff>& u, VectorX<AutoDiff>& xdot) const override;
  void rhs(const VectorX<Interval>& x, const VectorX<Interval>& u, VectorX<Interval>& xdot) const override;
  void rhs(const VectorX<IntervalDual>& x, const VectorX<IntervalDual>& u, VectorX<IntervalDual>& xdot) const override;
  void rhs(const VectorX<IntervalHessian>& x, const VectorX<IntervalHessian>& u,
           VectorX<IntervalHessian>& xdot) const override;

  /// The given steady_state expressions, or Gauss–Newton on F(x, u) = 0 from u = 0 (and from the
  /// previous result's neighbourhood); a u is returned only when max_i |F_i(x, u)| ≤ 1e-9.
  [[nodiscard]] std::optional<VectorXd> steadyStateInput(const VectorXd& x) const override;

  [[nodiscard]] std::unique_ptr<ContinuousModel> clone() const override;

 private:
  template <class S>
  void evaluate(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const;

  std::shared_ptr<const ModelDefinition> def_;
  std::map<std::string, double> params_;
  std::vector<Expression> equations_;
  std::vector<Expression> steady_;
};

/// Why x is not a steady state: "" when some input holds it (steadyStateInput), otherwise the
/// equation with the largest residual at the best input found, e.g.
/// "equation iz: d iz/dt = 0.5 != 0 for every input (best input T = 0.33, omega = 0)".
[[nodiscard]] std::string steadyStateFailure(const ContinuousModel& model, const VectorXd& x);

/// Registers `def` as a model under def.name (core::registerModel) with its parameters as
/// real parameters (default: the value in the definition). Registering an identical definition
/// again is a no-op; a different model under a taken name throws InputError (field model.name).
/// The definition is parsed once here, so its errors surface at registration.
void registerModelDefinition(const ModelDefinition& def);

}  // namespace tubewalk::core
