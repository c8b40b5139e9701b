#pragma once
/// @file plant_correction.hpp
/// Plant-consistent node polytopes (issue 13, decision 106): the design map's parametric
/// Jacobians plus a fitted correction toward the plant's map (core/jacobian_correction.hpp),
/// and sound interval enclosures of that correction over boxes for the W bounds.
#include <cstdint>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"

namespace tubewalk::design {

/// Least-squares fit of D = ∂f_plant − ∂f_design over `samples` points of states × inputs
/// (deterministic seed) by Σ_j φ_j C_j, φ = (1, p(x, u), u). Returns the stacked C_j,
/// (1 + p + m)·n × (n + m). The fit needs no soundness: only its remainder enters W, as a proved bound.
/// Throws InputError when the design map's model has no affine Jacobian parametrisation.
[[nodiscard]] MatrixXd fitPlantCorrection(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                          const core::Box& states, const core::Box& inputs, int samples = 2000,
                                          std::uint64_t seed = 7);

/// Rebuilds a parametric enclosure with the correction: one vertex per parameter-group vertex
/// combination and per corner of the input box (inputs with a nonzero correction coefficient
/// only), [A B] = [I + T_s A_c(θ), T_s B_c(θ)] + C_0 + Σ_l θ_l C_l + Σ_k u_k C_{u,k}; the nominal
/// at the centre corrected likewise; `e.ldi.correction` = C.
void applyPlantCorrection(JacobianEnclosure& e, const core::DiscreteModel& design_map, const MatrixXd& C,
                          const core::Box& inputs, const VectorXd& x_center, const VectorXd& u_center);

/// Sound entry-wise enclosure [lo, hi] (n × (n + m)) of Σ_j φ_j(x, u) C_j over x ∈ xs, u ∈ us:
/// parameter ranges from the model's own sound enclosure (interval hull of each group), interval
/// products, sums widened by 1e-13 of their absolute sums.
/// `terms` selects the features: kCorrectionConstant | kCorrectionParameters | kCorrectionInputs.
inline constexpr int kCorrectionConstant = 1, kCorrectionParameters = 2, kCorrectionInputs = 4;
void correctionBounds(const core::DiscreteModel& design_map, const MatrixXd& C, const core::Box& xs,
                      const core::Box& us, MatrixXd& lo, MatrixXd& hi, int terms = 7);

}  // namespace tubewalk::design
