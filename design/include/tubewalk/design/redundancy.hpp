#pragma once
/// @file redundancy.hpp
/// Rows of a polytope that no redundancy prune can drop, found without LPs (decision 153): the
/// maximal-admissible-set growth (graphMoas) stops its prune as soon as these and the rows it
/// kept so far exceed the row cap.
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::design {

/// Flags (1 per row of S = {H x ≤ h}, h > 0 so that 0 is strictly inside) of rows that are not
/// implied by the other rows, not even up to `tol`: along a ray from 0 in direction d the set is
/// left through the row with the least h_j / (H_j d) over H_j d > 0; when that row is first by a
/// relative margin of 1e-6 (and 5e-7·h_j > tol), a point of the ray just beyond it violates it by
/// more than tol and satisfies every other row, so max H_j x over the other rows exceeds h_j + tol.
/// The rays: every row's normal and `directions`. A row not flagged may still be irredundant.
/// All zero when some h_j ≤ 0.
[[nodiscard]] std::vector<char> certainlyIrredundantRows(const core::HPolytope& S, const std::vector<VectorXd>& directions,
                                                         double tol);

}  // namespace tubewalk::design
