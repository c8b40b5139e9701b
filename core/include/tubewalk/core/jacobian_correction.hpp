#pragma once
/// @file jacobian_correction.hpp
/// Correction of the design map's Jacobians toward the plant's map (issue 13, decision 106).
///
/// The design map (explicit Euler, one sub-step) has Jacobians that are affine in the model's
/// parameters p(x, u) (jacobian_parametrization.hpp), which gives small, exact polytopes; the
/// plant integrates RK4 with sub-steps. Their difference D = ∂f_plant − ∂f_design is fitted per
/// node by a matrix-valued affine function of the features φ(x, u) = (1, p(x, u), u):
///   [A B]_corrected(x, u) = [A B]_design(x, u) + Σ_j φ_j(x, u) C_j,
/// so the corrected Jacobians are affine in (p, u) as well: the node's polytope, the QP's
/// prediction model and the nominal (A_i, B_i) all use them, and only the remainder of the fit,
/// D − Σ φ_j C_j (a proved bound), enters the disturbance W. The same function evaluates the
/// correction in the design and in the runtime, so the prediction lies in the polytope exactly.
#include <vector>

#include "tubewalk/core/jacobian_parametrization.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

/// Features φ(x, u) = (1, p(x, u), u): 1 + par.count() + u.size() entries.
[[nodiscard]] VectorXd correctionFeatures(const AffineJacobianParametrization& par, const VectorXd& x,
                                          const VectorXd& u);

/// Adds Σ_j φ_j C_j to [A B] (A n×n, B n×m). `C` holds the matrices C_j (each n×(n+m)) stacked
/// vertically: (1 + p + m)·n rows. Empty `C`: no change.
void applyJacobianCorrection(const AffineJacobianParametrization& par, const MatrixXd& C, const VectorXd& x,
                             const VectorXd& u, MatrixXd& A, MatrixXd& B);

/// Σ_j φ_j C_j for given features (n×(n+m)).
[[nodiscard]] MatrixXd correctionAt(const MatrixXd& C, const VectorXd& features, Index n);

}  // namespace tubewalk::core
