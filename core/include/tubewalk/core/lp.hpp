#pragma once
/// @file lp.hpp
/// Linear programs max cᵀx s.t. A x ≤ b (x free), behind an interface so that core has no
/// solver dependency. Backends live in other modules (GLPK in design).
#include <memory>
#include <string>

#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

enum class LpStatus { kOptimal, kInfeasible, kUnbounded, kError };

struct LpResult {
  LpStatus status = LpStatus::kError;
  double value = 0.0;  ///< cᵀx at the optimum
  VectorXd x;          ///< maximiser (size n) when kOptimal
  [[nodiscard]] bool optimal() const { return status == LpStatus::kOptimal; }
};

[[nodiscard]] std::string toString(LpStatus s);

class LpSolver {
 public:
  virtual ~LpSolver() = default;
  /// max cᵀx s.t. A x ≤ b. @param c size n, @param A r×n, @param b size r.
  virtual LpResult maximize(const VectorXd& c, const MatrixXd& A, const VectorXd& b) = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace tubewalk::core
