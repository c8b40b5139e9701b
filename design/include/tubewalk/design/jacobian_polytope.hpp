#pragma once
/// @file jacobian_polytope.hpp
/// Sound polytopes of Jacobians of the discrete map over a node's region (SPEC §3).
///  - parametric: the model's affine parametrisation (core/jacobian_parametrization.hpp) for the
///    Euler map with one sub-step, A = I + T_s (A_0 + Σ θ_l A_l), B = T_s (B_0 + Σ θ_l B_l), with
///    the Cartesian product of the parameter groups' vertices;
///  - interval: entry-wise interval enclosure of ∂f/∂x, ∂f/∂u over the box by forward-mode
///    derivatives in interval arithmetic (core/interval.hpp) through the discretisation itself
///    (any model, Euler or RK4, any sub-steps), 2^q vertices for q varying entries.
/// Sampling is a diagnostic only: checkSampledJacobians() confirms that sampled Jacobians lie in
/// the polytope without an LP (exact parameter membership, or entry bounds).
#include <cstdint>
#include <string>
#include <vector>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/jacobian_parametrization.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/ldi.hpp"

namespace tubewalk::design {

enum class JacobianEnclosureMethod { kAuto, kParametric, kInterval };

struct JacobianEnclosureOptions {
  JacobianEnclosureMethod method = JacobianEnclosureMethod::kAuto;  ///< auto: parametric if available
  core::ParameterEnclosureOptions parameters;  ///< joint polygons, arc piece, disk sides
  int vertex_warning = 256;                    ///< warn above this many vertices
  int max_varying_entries = 16;                ///< interval method: refuse above 2^this vertices
};

struct JacobianEnclosure {
  NodeLdi ldi;                        ///< vertices and nominal (A_i, B_i) at the centre
  std::string method;                 ///< "parametric" | "interval"
  std::vector<std::string> warnings;  ///< e.g. large vertex count
  // parametric
  std::vector<core::ParameterGroup> groups;
  // interval (entry bounds of the discrete Jacobians)
  MatrixXd A_lower, A_upper, B_lower, B_upper;
  int varying_entries = 0;
};

/// Whether the parametric method applies (model has a parametrisation, Euler with 1 sub-step).
[[nodiscard]] bool parametricApplies(const core::DiscreteModel& model);

/// @param states box of x (n), @param inputs box of u (m), @param x_center, u_center nominal point.
/// Throws InputError when the requested method does not apply or needs too many vertices.
[[nodiscard]] JacobianEnclosure encloseJacobians(const core::DiscreteModel& model, const core::Box& states,
                                                 const core::Box& inputs, const VectorXd& x_center,
                                                 const VectorXd& u_center, const JacobianEnclosureOptions& options);

/// Every parameter vector θ (size p) at a vertex of the Cartesian product of the groups, in the
/// order of parametricEnclosure's vertices (first group fastest).
[[nodiscard]] std::vector<VectorXd> parameterVertices(const std::vector<core::ParameterGroup>& groups, int p);

[[nodiscard]] JacobianEnclosure parametricEnclosure(const core::DiscreteModel& model, const core::Box& states,
                                                    const core::Box& inputs, const core::ParameterEnclosureOptions& o);
/// Entry bounds only (no vertices) when `with_vertices` is false.
[[nodiscard]] JacobianEnclosure intervalEnclosure(const core::DiscreteModel& model, const core::Box& states,
                                                  const core::Box& inputs, bool with_vertices = true,
                                                  int max_varying_entries = 16);

struct SampleCheckResult {
  int samples = 0;
  int outside = 0;               ///< samples not shown to lie in the polytope
  double worst_violation = 0.0;  ///< largest membership violation (≤ 0 inside)
  double worst_residual = 0.0;   ///< parametric: |AutoDiff Jacobian − affine model| (max entry)
  [[nodiscard]] bool ok() const { return outside == 0; }
};

/// Samples (x, u) uniformly in the box, computes the discrete Jacobians by AutoDiff and checks
/// membership in the enclosure: parametric — the sampled Jacobian equals the affine model at θ(x, u)
/// (residual ≤ 1e-9 relative) and θ lies in every group's hull; interval — entry bounds.
[[nodiscard]] SampleCheckResult checkSampledJacobians(const core::DiscreteModel& model, const JacobianEnclosure& e,
                                                      const core::Box& states, const core::Box& inputs, int samples,
                                                      std::uint64_t seed = 1);

}  // namespace tubewalk::design
