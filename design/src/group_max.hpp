#pragma once
/// @file group_max.hpp (private to design)
/// The template RPI map F(c)_j = max over the objectives k of row j of (max c_kᵀx s.t. T x ≤ c) +
/// offset_k, without solving the objectives that cannot be the maximum (decision 154): each
/// objective keeps the optimal basis of its last solve, whose multipliers λ_B ≥ 0 (A_Bᵀλ_B = c_k)
/// bound its LP value from above for any right-hand side (weak duality: c_kᵀx = λ_BᵀA_B x ≤ λ_Bᵀb_B);
/// a row's objectives are solved in decreasing order of that bound until the best value found
/// exceeds the next bound by a margin far above the rounding of the bound. The solves themselves
/// are those of GlpkLpSolver::maximizeBatch (dual steps from the cached basis, primal steps from
/// the previous objective's vertex, GLPK), rows in fixed parallel blocks.
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::design::detail {

class GroupMaxBatch {
 public:
  /// Per group g < groups: max over k with group[k] = g of (value_k + offset_k), value_k = max C_kᵀx
  /// s.t. A x ≤ b; −inf for a group without objectives. False when a solved LP was not optimal
  /// (unbounded, infeasible or a solver error), like a non-finite value of maximizeBatch.
  bool groupMax(const MatrixXd& C, const MatrixXd& A, const VectorXd& b, const std::vector<int>& group,
                const VectorXd& offset, Index groups, VectorXd& out);
  /// The last optimal basis of each objective k of C (empty where there is none, or where C_k is
  /// not the objective it was kept for), e.g. to seed GlpkLpSolver::seedBases (decision 158).
  [[nodiscard]] std::vector<std::vector<int>> bases(const MatrixXd& C) const;
  /// Objectives solved and skipped so far.
  [[nodiscard]] long solved() const { return solved_; }
  [[nodiscard]] long skipped() const { return skipped_; }

 private:
  struct Entry {
    VectorXd c;
    std::vector<int> rows;  ///< last optimal basis (n rows of A), empty if none
    VectorXd lambda;        ///< its multipliers (≥ 0)
  };
  MatrixXd A_;
  std::vector<Entry> entries_;
  long solved_ = 0;
  long skipped_ = 0;
};

}  // namespace tubewalk::design::detail
