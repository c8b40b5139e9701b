#pragma once
/// @file proof_duals.hpp (private to design)
/// The Z_x proof's multipliers from the floating-point LP check that precedes it (decision 173):
/// rpiViolation and rpiCheckInflated ask the same support LPs of the same Z (objectives Φ_{i,v}ᵀ h_r),
/// so the check's optimal multipliers are handed to the proof instead of solving those LPs again.
/// Any y ≥ 0 gives a valid dual bound (weak duality, outward rounded, with the proof's own interval
/// objective and proved box): a poor or wrong multiplier can only make the proof fail.
#include <utility>
#include <vector>

#include "tubewalk/core/lp.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/verify.hpp"

namespace tubewalk::design::detail {

/// One list (row of S, y ≥ 0) per query of rpiCheckInflated (row r, then node index i, then loop v).
using QueryMultipliers = std::vector<std::vector<std::pair<int, double>>>;

/// rpiViolation(S, closed_loops, w_support, lp), the same value; with a GLPK solver `y` receives the
/// multipliers of its LPs per query (a query whose objective was a duplicate of another loop's
/// gets that objective's multipliers); otherwise `y` is left empty.
///
/// With `row_scale` (s_r > 0 per row of S), the value and the multipliers are those of the rows
/// scaled by 1/s_r, S' = {diag(1/s) H e ≤ diag(1/s) h} (the same set), while the LPs are solved
/// on S itself: max_r (F_r − h_r)/s_r, and y'_q = y_q s_q / s_r for the objective Φᵀh_r/s_r
/// (Φᵀh_r = Σ_q y_q h_q gives Φᵀh_r/s_r = Σ_q (y_q s_q/s_r) h_q/s_q). The Z_x check calls it so
/// on the unnormalised template set whose LPs the policy iteration left in the solver's basis
/// cache, when the pruning only normalised the rows (decision 149). `w_support` is then h_W of
/// S's own rows.
[[nodiscard]] double rpiViolationWithMultipliers(const core::HPolytope& S,
                                                 const std::vector<std::vector<MatrixXd>>& closed_loops,
                                                 const std::vector<VectorXd>& w_support, core::LpSolver& lp,
                                                 QueryMultipliers& y, const VectorXd* row_scale = nullptr);

/// The scales s with Z = {diag(1/s) H e ≤ diag(1/s) h} of S = {H e ≤ h}, row for row and bit for
/// bit as removeRedundantRows normalises them (s_r = ‖H_r‖), when Z is exactly S with every row
/// normalised and none removed or merged; false otherwise.
[[nodiscard]] bool normalisedRowScales(const core::HPolytope& S, const core::HPolytope& Z, VectorXd& s);

/// rpiCheckInflated with the multipliers `y` (one list per query, as above) instead of its own LPs;
/// entries that are not finite and ≥ 0 or name no row of Z are dropped. With `y` empty or of
/// another size it solves its LPs as rpiCheckInflated does.
[[nodiscard]] verified::InflatedCheck rpiCheckInflatedWith(const core::HPolytope& Z,
                                                           const std::vector<std::vector<verified::IMatrix>>& loops,
                                                           const std::vector<core::Box>& W, double slack,
                                                           const std::vector<double>& inflations,
                                                           const QueryMultipliers& y);

}  // namespace tubewalk::design::detail
