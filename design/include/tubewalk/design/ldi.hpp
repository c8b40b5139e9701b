#pragma once
/// @file ldi.hpp
/// The uncertain LTV model of one node (SPEC §3): a polytope of Jacobians of the discrete map,
/// given by its vertices, that contains every Jacobian over the node's region; and the nominal
/// Jacobians at the node's centre. The linear difference inclusion of the node is
///   Δx⁺ ∈ {A Δx + B Δu : (A, B) ∈ conv vertices} ⊕ W.
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::design {

struct JacobianVertex {
  MatrixXd A;  ///< n×n
  MatrixXd B;  ///< n×m
};

struct NodeLdi {
  int id = 0;                            ///< node id (cell index)
  std::vector<JacobianVertex> vertices;  ///< vertices of a polytope ⊇ conv S_i
  MatrixXd A_nominal;                    ///< ∂f/∂x at the centre (n×n)
  MatrixXd B_nominal;                    ///< ∂f/∂u at the centre (n×m)
  /// Plant-map correction (core/jacobian_correction.hpp, decision 106): C_j stacked, empty: none.
  /// The vertices and the nominal already include it; W bounds only the fit's remainder.
  MatrixXd correction;
};

}  // namespace tubewalk::design
