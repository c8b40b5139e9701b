#pragma once
/// @file sdp_sparse.hpp
/// A primal-dual interior-point method for block-diagonal SDPs whose constraint matrices are
/// low-rank in a small per-block basis and whose variables fall into groups that meet in few
/// blocks (issue 17, decision 125): LMI (9) of a big graph, where node k's variables share blocks
/// only with those of N⁺(k) and N⁻(k). Same form as sdp.hpp,
///   minimise cᵀy  subject to  F_b(y) = F0_b + Σ_i y_i A_{i,b} ⪰ 0 for every block b,
/// with every A_{i,b} given as a sum of terms α (c_p c_qᵀ + c_q c_pᵀ), c_p the columns of the
/// block's basis C_b. The Schur complement M_ij = Σ_b tr(A_{i,b} X_b A_{j,b} Z_b⁻¹) (HKM
/// direction, as CSDP) is then assembled from the small matrices C_bᵀ X_b C_b and C_bᵀ Z_b⁻¹ C_b
/// (no dense s×s product per variable) and stored and factored as a sparse matrix of dense
/// group×group blocks (block Cholesky with a minimum-degree order of the groups): the cost grows
/// with Σ_b (terms of b)² and with the fill of the group graph, not with (Σ variables)³.
/// Mehrotra predictor-corrector, infeasible start; the returned y is the last iterate (dual
/// feasible once a full dual step was taken, then F(y) ≻ 0 strictly). Thread-safe (no global
/// state); reports progress and stops on the active time budget like the CSDP backend.
#include <vector>

#include "tubewalk/core/types.hpp"
#include "tubewalk/design/sdp.hpp"

namespace tubewalk::design {

struct StructuredSdp {
  /// α (c_p c_qᵀ + c_q c_pᵀ) in the coefficient matrix of variable `var` (p = q: 2α c_p c_pᵀ).
  struct Term {
    int var = 0;
    int p = 0;
    int q = 0;
    double alpha = 0.0;
  };
  struct Block {
    MatrixXd basis;     ///< s × r, columns c_0 … c_{r−1}
    MatrixXd constant;  ///< F0_b, s × s symmetric
    std::vector<Term> terms;
  };
  std::vector<Block> blocks;
  VectorXd c;                    ///< objective, one entry per variable
  /// Variables of group g: [group_start[g], group_start[g+1]) (contiguous, covering all).
  std::vector<int> group_start;

  [[nodiscard]] int variableCount() const { return static_cast<int>(c.size()); }
  /// F_b(y) dense.
  [[nodiscard]] MatrixXd evaluateBlock(int b, const VectorXd& y) const;
  /// The same problem in the entry form of sdp.hpp (for tests and comparisons with a backend).
  [[nodiscard]] SdpProblem toSdpProblem() const;
};

/// Solves the structured SDP. Status kOptimal when the relative primal and dual infeasibilities
/// and the relative gap are ≤ options.tolerance; kInaccurate when they are ≤ 1e-6 at the
/// iteration limit or when progress stalls; kFailed otherwise (kInfeasible / kUnbounded are not
/// detected: the a-posteriori certificate decides). solver_status names the reason.
[[nodiscard]] SdpSolution solveStructuredSdp(const StructuredSdp& problem, const SdpOptions& options);

}  // namespace tubewalk::design
