#pragma once
/// @file vertex_lp.hpp (private to design)
/// Dense simplex steps on max cᵀx s.t. A x ≤ b (x free) over vertex bases: n rows of A with A_B
/// invertible (decision 102). Small problems (n ≤ 10, a few hundred rows) asked many times with
/// one of b or c fixed: a warm basis reaches the optimum in a few steps, where a GLPK call costs
/// its set-up. Both return false (the caller asks GLPK) on a singular or non-finite basis, when
/// the start basis is not feasible for the steps' kind, on an empty ratio test (the LP is
/// infeasible for the dual steps, unbounded for the primal ones) or after `max_steps` steps.
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::design::detail {

/// Dual simplex from a dual feasible basis (λ_B = A_B⁻ᵀc ≥ 0) to one that is also primal
/// feasible (max(A x − b) ≤ ptol): the most violated row enters, the ratio test min λ_p/μ_p
/// (μ = A_B⁻ᵀ a_q, μ_p > 0) picks the leaving row. For b changing with c fixed.
bool dualSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                 int max_steps, VectorXd& x, VectorXd& lambda);

/// Primal simplex from a primal feasible basis (max(A x − b) ≤ ptol) to one that is also dual
/// feasible (λ_B ≥ −dtol): the most negative multiplier's row leaves, the ratio test over the
/// rows the step direction approaches picks the entering row. For c changing with b fixed.
bool primalSimplex(const MatrixXd& A, const VectorXd& b, const VectorXd& c, std::vector<int>& rows, double ptol,
                   double dtol, int max_steps, VectorXd& x, VectorXd& lambda);

}  // namespace tubewalk::design::detail
