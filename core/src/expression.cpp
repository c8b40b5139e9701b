// Expression parser (recursive descent) and evaluator; no third-party code.
#include "tubewalk/core/expression.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <sstream>

#include "tubewalk/core/interval.hpp"

namespace tubewalk::core {
namespace {

struct FunctionInfo {
  const char* name;
  ExprOp op;
  int arity;
};
constexpr FunctionInfo kFunctions[] = {
    {"sin", ExprOp::kSin, 1},  {"cos", ExprOp::kCos, 1},   {"tan", ExprOp::kTan, 1}, {"exp", ExprOp::kExp, 1},
    {"log", ExprOp::kLog, 1},  {"sqrt", ExprOp::kSqrt, 1}, {"abs", ExprOp::kAbs, 1}, {"min", ExprOp::kMin, 2},
    {"max", ExprOp::kMax, 2},  {"pow", ExprOp::kPow, 2},
};

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Parser {
 public:
  Parser(const std::string& text, const std::function<std::optional<ExprSymbol>(const std::string&)>& resolve)
      : t_(text), resolve_(resolve) {}

  std::vector<ExprNode> run() {
    skip();
    if (pos_ >= t_.size()) throw ExpressionError(0, "empty expression");
    const int root = expr();
    skip();
    if (pos_ < t_.size())
      throw ExpressionError(static_cast<int>(pos_), std::string("unexpected '") + t_[pos_] + "'");
    (void)root;
    return std::move(nodes_);
  }

 private:
  // Each node remembers whether it is constant (and then its double value) for the checks.
  struct Info {
    bool constant = false;
    double value = 0.0;
  };

  void skip() {
    while (pos_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[pos_]))) ++pos_;
  }
  bool peek(char c) {
    skip();
    return pos_ < t_.size() && t_[pos_] == c;
  }
  int add(ExprNode n, Info info) {
    nodes_.push_back(n);
    info_.push_back(info);
    return static_cast<int>(nodes_.size()) - 1;
  }
  int constant(double v) {
    ExprNode n;
    n.op = ExprOp::kConst;
    n.value = v;
    return add(n, {true, v});
  }
  /// Builds op(a, b); constant operands are folded only for the checks, never in the tree
  /// (interval evaluation rounds every operation outward itself).
  int binary(ExprOp op, int a, int b, std::size_t at) {
    const Info ia = info_[static_cast<std::size_t>(a)], ib = info_[static_cast<std::size_t>(b)];
    Info r;
    r.constant = ia.constant && ib.constant;
    if (op == ExprOp::kDiv && ib.constant && ib.value == 0.0)
      throw ExpressionError(static_cast<int>(at), "division by a constant 0");
    if (r.constant) {
      switch (op) {
        case ExprOp::kAdd: r.value = ia.value + ib.value; break;
        case ExprOp::kSub: r.value = ia.value - ib.value; break;
        case ExprOp::kMul: r.value = ia.value * ib.value; break;
        case ExprOp::kDiv: r.value = ia.value / ib.value; break;
        case ExprOp::kMin: r.value = std::min(ia.value, ib.value); break;
        case ExprOp::kMax: r.value = std::max(ia.value, ib.value); break;
        case ExprOp::kPow: r.value = std::pow(ia.value, ib.value); break;
        default: break;
      }
    }
    ExprNode n;
    n.op = op;
    n.a = a;
    n.b = b;
    // a ^ k with a constant integer k: repeated products (any sign of a, exact derivative).
    if (op == ExprOp::kPow && ib.constant && std::abs(ib.value) <= 64.0 && ib.value == std::round(ib.value)) {
      n.op = ExprOp::kPowInt;
      n.b = -1;
      n.index = static_cast<int>(ib.value);
      if (n.index < 0 && ia.constant && ia.value == 0.0)
        throw ExpressionError(static_cast<int>(at), "division by a constant 0 (negative power of 0)");
    } else if (op == ExprOp::kPow && ia.constant && !(ia.value > 0.0)) {
      throw ExpressionError(static_cast<int>(at), "a ^ b with a non-integer or non-constant b needs a > 0; the base is the constant " + num(ia.value));
    }
    return add(n, r);
  }
  int unary(ExprOp op, int a, std::size_t at) {
    const Info ia = info_[static_cast<std::size_t>(a)];
    Info r;
    r.constant = ia.constant;
    if (ia.constant) {
      const double v = ia.value;
      switch (op) {
        case ExprOp::kNeg: r.value = -v; break;
        case ExprOp::kSin: r.value = std::sin(v); break;
        case ExprOp::kCos: r.value = std::cos(v); break;
        case ExprOp::kTan: r.value = std::tan(v); break;
        case ExprOp::kExp: r.value = std::exp(v); break;
        case ExprOp::kLog:
          if (!(v > 0.0)) throw ExpressionError(static_cast<int>(at), "log of the constant " + num(v) + " (must be > 0)");
          r.value = std::log(v);
          break;
        case ExprOp::kSqrt:
          if (!(v >= 0.0)) throw ExpressionError(static_cast<int>(at), "sqrt of the constant " + num(v) + " (must be >= 0)");
          r.value = std::sqrt(v);
          break;
        case ExprOp::kAbs: r.value = std::abs(v); break;
        default: break;
      }
    }
    ExprNode n;
    n.op = op;
    n.a = a;
    return add(n, r);
  }

  int expr() {
    int a = term();
    for (;;) {
      skip();
      if (pos_ >= t_.size() || (t_[pos_] != '+' && t_[pos_] != '-')) return a;
      const std::size_t at = pos_;
      const ExprOp op = t_[pos_] == '+' ? ExprOp::kAdd : ExprOp::kSub;
      ++pos_;
      const int b = term();
      a = binary(op, a, b, at);
    }
  }
  int term() {
    int a = signedFactor();
    for (;;) {
      skip();
      if (pos_ >= t_.size() || (t_[pos_] != '*' && t_[pos_] != '/')) return a;
      const std::size_t at = pos_;
      const ExprOp op = t_[pos_] == '*' ? ExprOp::kMul : ExprOp::kDiv;
      ++pos_;
      const int b = signedFactor();
      a = binary(op, a, b, at);
    }
  }
  int signedFactor() {
    skip();
    if (pos_ < t_.size() && (t_[pos_] == '-' || t_[pos_] == '+')) {
      const std::size_t at = pos_;
      const bool neg = t_[pos_] == '-';
      ++pos_;
      const int a = signedFactor();
      return neg ? unary(ExprOp::kNeg, a, at) : a;
    }
    return power();
  }
  int power() {
    const int a = primary();
    skip();
    if (pos_ < t_.size() && t_[pos_] == '^') {
      const std::size_t at = pos_;
      ++pos_;
      const int b = signedFactor();
      return binary(ExprOp::kPow, a, b, at);
    }
    return a;
  }
  int primary() {
    skip();
    if (pos_ >= t_.size()) throw ExpressionError(static_cast<int>(pos_), "expression ends where an operand is expected");
    const char c = t_[pos_];
    const std::size_t start = pos_;
    if (c == '(') {
      ++pos_;
      const int a = expr();
      if (!peek(')')) throw ExpressionError(static_cast<int>(pos_), "missing ')' for the '(' at column " + std::to_string(start + 1));
      ++pos_;
      return a;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      std::size_t end = pos_;
      while (end < t_.size() && (std::isdigit(static_cast<unsigned char>(t_[end])) || t_[end] == '.')) ++end;
      if (end < t_.size() && (t_[end] == 'e' || t_[end] == 'E')) {
        std::size_t e = end + 1;
        if (e < t_.size() && (t_[e] == '+' || t_[e] == '-')) ++e;
        if (e < t_.size() && std::isdigit(static_cast<unsigned char>(t_[e]))) {
          while (e < t_.size() && std::isdigit(static_cast<unsigned char>(t_[e]))) ++e;
          end = e;
        }
      }
      const std::string lit = t_.substr(pos_, end - pos_);
      char* stop = nullptr;
      const double v = std::strtod(lit.c_str(), &stop);
      if (stop != lit.c_str() + lit.size() || !std::isfinite(v))
        throw ExpressionError(static_cast<int>(pos_), "malformed number '" + lit + "'");
      pos_ = end;
      return constant(v);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t end = pos_;
      while (end < t_.size() && (std::isalnum(static_cast<unsigned char>(t_[end])) || t_[end] == '_')) ++end;
      const std::string name = t_.substr(pos_, end - pos_);
      pos_ = end;
      if (peek('(')) return call(name, start);
      for (const auto& f : kFunctions)
        if (name == f.name) throw ExpressionError(static_cast<int>(start), "function '" + name + "' needs arguments in ( )");
      if (name == "pi") return constant(std::numbers::pi);
      const std::optional<ExprSymbol> s = resolve_(name);
      if (!s) throw ExpressionError(static_cast<int>(start), "unknown symbol '" + name + "'");
      if (s->kind == ExprSymbol::Kind::kConstant) return constant(s->value);
      ExprNode n;
      n.op = s->kind == ExprSymbol::Kind::kState ? ExprOp::kState : ExprOp::kInput;
      n.index = s->index;
      return add(n, {});
    }
    throw ExpressionError(static_cast<int>(pos_), std::string("unexpected '") + c + "'");
  }
  int call(const std::string& name, std::size_t at) {
    const FunctionInfo* f = nullptr;
    for (const auto& g : kFunctions)
      if (name == g.name) f = &g;
    if (f == nullptr) {
      std::string known;
      for (const auto& g : kFunctions) known += (known.empty() ? "" : ", ") + std::string(g.name);
      throw ExpressionError(static_cast<int>(at), "unknown function '" + name + "'; known: " + known);
    }
    ++pos_;  // '('
    std::vector<int> args;
    args.push_back(expr());
    while (peek(',')) {
      ++pos_;
      args.push_back(expr());
    }
    if (!peek(')')) throw ExpressionError(static_cast<int>(pos_), "missing ')' after the arguments of " + name);
    ++pos_;
    if (static_cast<int>(args.size()) != f->arity)
      throw ExpressionError(static_cast<int>(at), name + " takes " + std::to_string(f->arity) + " argument" +
                                                      (f->arity == 1 ? "" : "s") + ", got " + std::to_string(args.size()));
    if (f->arity == 1) return unary(f->op, args[0], at);
    return binary(f->op, args[0], args[1], at);
  }

  const std::string& t_;
  const std::function<std::optional<ExprSymbol>(const std::string&)>& resolve_;
  std::size_t pos_ = 0;
  std::vector<ExprNode> nodes_;
  std::vector<Info> info_;
};

// Scalar helpers that differ between the scalar types.
template <class S>
S minOf(const S& a, const S& b) {
  if constexpr (std::is_same_v<S, Interval> || std::is_same_v<S, IntervalDual> || std::is_same_v<S, IntervalHessian>) {
    return min(a, b);
  } else if constexpr (std::is_same_v<S, AutoDiff>) {
    return a.value() <= b.value() ? a : b;
  } else {
    return std::min(a, b);
  }
}
template <class S>
S maxOf(const S& a, const S& b) {
  if constexpr (std::is_same_v<S, Interval> || std::is_same_v<S, IntervalDual> || std::is_same_v<S, IntervalHessian>) {
    return max(a, b);
  } else if constexpr (std::is_same_v<S, AutoDiff>) {
    return a.value() >= b.value() ? a : b;
  } else {
    return std::max(a, b);
  }
}
template <class S>
S powInt(const S& a, int k) {
  if constexpr (std::is_same_v<S, Interval> || std::is_same_v<S, IntervalDual> || std::is_same_v<S, IntervalHessian>) {
    return pow(a, k);
  } else {
    if (k == 0) return S(1.0);
    const int m = k < 0 ? -k : k;
    S r = a;
    for (int i = 1; i < m; ++i) r = r * a;
    if (k < 0) return S(1.0) / r;
    return r;
  }
}

template <class S>
S evalNode(const std::vector<ExprNode>& nodes, int i, const VectorX<S>& x, const VectorX<S>& u) {
  using std::abs, std::cos, std::exp, std::log, std::sin, std::sqrt, std::tan;
  const ExprNode& n = nodes[static_cast<std::size_t>(i)];
  switch (n.op) {
    case ExprOp::kConst: return S(n.value);
    case ExprOp::kState: return x[n.index];
    case ExprOp::kInput: return u[n.index];
    case ExprOp::kNeg: return -evalNode(nodes, n.a, x, u);
    case ExprOp::kAdd: return evalNode(nodes, n.a, x, u) + evalNode(nodes, n.b, x, u);
    case ExprOp::kSub: return evalNode(nodes, n.a, x, u) - evalNode(nodes, n.b, x, u);
    case ExprOp::kMul: return evalNode(nodes, n.a, x, u) * evalNode(nodes, n.b, x, u);
    case ExprOp::kDiv: return evalNode(nodes, n.a, x, u) / evalNode(nodes, n.b, x, u);
    case ExprOp::kPowInt: return powInt(evalNode(nodes, n.a, x, u), n.index);
    case ExprOp::kPow: return exp(evalNode(nodes, n.b, x, u) * log(evalNode(nodes, n.a, x, u)));
    case ExprOp::kSin: return sin(evalNode(nodes, n.a, x, u));
    case ExprOp::kCos: return cos(evalNode(nodes, n.a, x, u));
    case ExprOp::kTan: return tan(evalNode(nodes, n.a, x, u));
    case ExprOp::kExp: return exp(evalNode(nodes, n.a, x, u));
    case ExprOp::kLog: return log(evalNode(nodes, n.a, x, u));
    case ExprOp::kSqrt: return sqrt(evalNode(nodes, n.a, x, u));
    case ExprOp::kAbs: return abs(evalNode(nodes, n.a, x, u));
    case ExprOp::kMin: return minOf(evalNode(nodes, n.a, x, u), evalNode(nodes, n.b, x, u));
    case ExprOp::kMax: return maxOf(evalNode(nodes, n.a, x, u), evalNode(nodes, n.b, x, u));
  }
  return S(0.0);
}

}  // namespace

Expression Expression::parse(const std::string& text,
                             const std::function<std::optional<ExprSymbol>(const std::string&)>& resolve) {
  Expression e;
  e.nodes_ = Parser(text, resolve).run();
  return e;
}

bool Expression::constant() const {
  return std::none_of(nodes_.begin(), nodes_.end(),
                      [](const ExprNode& n) { return n.op == ExprOp::kState || n.op == ExprOp::kInput; });
}

bool Expression::uses(ExprOp kind, int i) const {
  return std::any_of(nodes_.begin(), nodes_.end(), [&](const ExprNode& n) { return n.op == kind && n.index == i; });
}

const std::vector<std::string>& Expression::reservedNames() {
  static const std::vector<std::string> r = [] {
    std::vector<std::string> v;
    for (const auto& f : kFunctions) v.emplace_back(f.name);
    v.emplace_back("pi");
    return v;
  }();
  return r;
}

template <class S>
S Expression::evaluate(const VectorX<S>& x, const VectorX<S>& u) const {
  return evalNode<S>(nodes_, static_cast<int>(nodes_.size()) - 1, x, u);
}

template double Expression::evaluate<double>(const VectorX<double>&, const VectorX<double>&) const;
template float Expression::evaluate<float>(const VectorX<float>&, const VectorX<float>&) const;
template AutoDiff Expression::evaluate<AutoDiff>(const VectorX<AutoDiff>&, const VectorX<AutoDiff>&) const;
template Interval Expression::evaluate<Interval>(const VectorX<Interval>&, const VectorX<Interval>&) const;
template IntervalDual Expression::evaluate<IntervalDual>(const VectorX<IntervalDual>&, const VectorX<IntervalDual>&) const;
template IntervalHessian Expression::evaluate<IntervalHessian>(const VectorX<IntervalHessian>&,
                                                               const VectorX<IntervalHessian>&) const;

}  // namespace tubewalk::core
