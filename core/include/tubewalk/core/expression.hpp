#pragma once
/// @file expression.hpp
/// Arithmetic expressions of states, inputs and constants (docs/model-format.md), parsed once
/// into a tree of nodes and evaluated in any scalar of the project (double, float, AutoDiff,
/// Interval, IntervalDual).
///
/// Grammar (precedence from low to high; `^` is right-associative and binds tighter than a
/// unary sign, so `-x^2` = −(x²)):
///   expr    := term (('+' | '-') term)*
///   term    := unary (('*' | '/') unary)*
///   unary   := ('+' | '-') unary | power
///   power   := primary ('^' unary)?
///   primary := number | name | name '(' expr (',' expr)* ')' | '(' expr ')'
/// Functions: sin cos tan exp log sqrt abs (one argument), min max pow (two). Named constant:
/// pi. Parameters are substituted as constants when the expression is parsed.
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

enum class ExprOp : std::uint8_t {
  kConst, kState, kInput,
  kNeg, kAdd, kSub, kMul, kDiv,
  kPowInt,  ///< a ^ k with a constant integer k (repeated products; exact derivative k a^(k−1))
  kPow,     ///< a ^ b in general: exp(b log a), a > 0
  kSin, kCos, kTan, kExp, kLog, kSqrt, kAbs, kMin, kMax,
};

struct ExprNode {
  ExprOp op = ExprOp::kConst;
  int a = -1;          ///< first operand (node index)
  int b = -1;          ///< second operand
  int index = 0;       ///< state/input index; exponent of kPowInt
  double value = 0.0;  ///< kConst
};

/// What a name in an expression stands for.
struct ExprSymbol {
  enum class Kind { kState, kInput, kConstant } kind = Kind::kConstant;
  int index = 0;
  double value = 0.0;
};

/// A parse error at 0-based character `column` of the expression text.
class ExpressionError : public std::runtime_error {
 public:
  ExpressionError(int column, const std::string& message) : std::runtime_error(message), column_(column) {}
  [[nodiscard]] int column() const noexcept { return column_; }

 private:
  int column_;
};

/// An expression tree (nodes in post-order; the root is the last node).
class Expression {
 public:
  /// Parses `text`; `resolve` maps a name to its meaning (nullopt: unknown symbol). Throws
  /// ExpressionError: unknown symbol or function, wrong number of arguments, division by a
  /// constant 0, log/sqrt of a constant out of domain, syntax errors.
  static Expression parse(const std::string& text,
                          const std::function<std::optional<ExprSymbol>(const std::string&)>& resolve);

  [[nodiscard]] const std::vector<ExprNode>& nodes() const { return nodes_; }
  [[nodiscard]] bool constant() const;  ///< depends on no state or input
  /// Does the expression read state i (kState) / input i (kInput)?
  [[nodiscard]] bool uses(ExprOp kind, int i) const;

  /// Value at (x, u); S is any scalar with the arithmetic and the functions above. Does not
  /// allocate for double and float.
  /// Instantiated for double, float, AutoDiff, Interval, IntervalDual and IntervalHessian.
  template <class S>
  [[nodiscard]] S evaluate(const VectorX<S>& x, const VectorX<S>& u) const;

  /// Names of the functions and constants (reserved: no state, input or parameter may use them).
  [[nodiscard]] static const std::vector<std::string>& reservedNames();

 private:
  std::vector<ExprNode> nodes_;
};

}  // namespace tubewalk::core
