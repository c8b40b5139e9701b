#pragma once
/// @file lp_glpk.hpp
/// GLPK backend of core::LpSolver (simplex, terminal output off). One object per thread: an
/// object holds no GLPK state between calls except inside maximizeBatch, so distinct objects
/// can be used from distinct threads at the same time.
#include <string>

#include "tubewalk/core/lp.hpp"

namespace tubewalk::design {

class GlpkLpSolver final : public core::LpSolver {
 public:
  GlpkLpSolver() = default;
  /// max cᵀx s.t. A x ≤ b, x free.
  core::LpResult maximize(const VectorXd& c, const MatrixXd& A, const VectorXd& b) override;
  /// max c_kᵀx s.t. A x ≤ b for every row c_k of C (k×n), sharing the constraint matrix and
  /// warm-starting each solve from the previous basis. values(k) = optimum, +inf unbounded,
  /// −inf infeasible, NaN solver error. Returns values. With `duals`, row k of *duals (k×r) holds
  /// the optimal multipliers λ ≥ 0 of the constraints (Aᵀλ = c_k, λᵀb = value) when optimal.
  VectorXd maximizeBatch(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, MatrixXd* duals = nullptr);
  [[nodiscard]] std::string name() const override { return "glpk"; }
  /// LPs solved so far by this object.
  [[nodiscard]] long solves() const { return solves_; }

 private:
  long solves_ = 0;
};

/// Values of max C_kᵀx s.t. A x ≤ b with any LpSolver: batched when `lp` is a GlpkLpSolver,
/// otherwise one maximize per row. +inf unbounded, −inf infeasible, NaN error.
[[nodiscard]] VectorXd maximizeRows(core::LpSolver& lp, const MatrixXd& C, const MatrixXd& A, const VectorXd& b);

}  // namespace tubewalk::design
