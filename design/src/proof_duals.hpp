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
[[nodiscard]] double rpiViolationWithMultipliers(const core::HPolytope& S,
                                                 const std::vector<std::vector<MatrixXd>>& closed_loops,
                                                 const std::vector<VectorXd>& w_support, core::LpSolver& lp,
                                                 QueryMultipliers& y);

/// rpiCheckInflated with the multipliers `y` (one list per query, as above) instead of its own LPs;
/// entries that are not finite and ≥ 0 or name no row of Z are dropped. With `y` empty or of
/// another size it solves its LPs as rpiCheckInflated does.
[[nodiscard]] verified::InflatedCheck rpiCheckInflatedWith(const core::HPolytope& Z,
                                                           const std::vector<std::vector<verified::IMatrix>>& loops,
                                                           const std::vector<core::Box>& W, double slack,
                                                           const std::vector<double>& inflations,
                                                           const QueryMultipliers& y);

}  // namespace tubewalk::design::detail
