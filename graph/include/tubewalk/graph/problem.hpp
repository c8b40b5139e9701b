#pragma once
/// @file problem.hpp
/// A problem file (docs/problem-format.md) loaded and validated: model, discretisation,
/// partition graph with per-node regions and weights, bounds, design, set and MPC options.
/// All data is plain; the design module interprets the design options.
#include <memory>
#include <string>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/model.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/graph/partition_graph.hpp"

namespace tubewalk::graph {

/// Bounds of section `bounds` (error coordinates unless noted).
struct Bounds {
  VectorXd state_error;   ///< ΔX half-widths (n): |Δx_i| ≤ state_error_i
  VectorXd input_error;   ///< ΔU half-widths (m) used for the Jacobian region
  core::Box disturbance;  ///< D, per-sample additive disturbance box (n)
  core::Box input_limits; ///< U, absolute input limits (m)
  core::Box jacobian_ranges;  ///< explicit ranges of every state for the Jacobian region (n);
                              ///< ±inf where the cell ⊕ state_error defines it
};

enum class EnclosureMethod { kAuto, kParametric, kInterval };
enum class DesignObjective { kTrace, kMinEigenvalue };

/// Section `design`.
struct DesignOptions {
  double epsilon = 1e-6;           ///< strictness margin ε of the LMI
  double gamma = 1.0;              ///< γ_k, in (0, 1]
  bool common_q = false;           ///< Q_k = Q for all k
  DesignObjective objective = DesignObjective::kTrace;
  EnclosureMethod enclosure = EnclosureMethod::kAuto;
  double polygon_piece_deg = 30.0; ///< max arc piece of the (cos, sin) polygon enclosure
  bool scaling = true;             ///< scale states and inputs before solving
  VectorXd state_scale;            ///< explicit T_x diagonal (empty: automatic)
  VectorXd input_scale;            ///< explicit T_u diagonal (empty: automatic)
  int sample_check = 10000;        ///< Jacobian samples per node for the polytope check
  bool diagnose = true;            ///< on infeasibility, find the nodes and edges
  int vertex_warning = 256;        ///< warn above this many vertices per node
  int max_iterations = 100;        ///< SDP iteration limit
  double time_limit = 0.0;         ///< s, wall-clock budget of the LMI phase with its diagnosis (0: none)
  /// Tube-aware gains (design::TubeLmiOptions): add the invariant-ellipsoid condition under each
  /// node's W to (9), for every contraction in `tube_contractions`; of the certified solves and
  /// the gains of (9) alone keep the smallest nominal minimal-RPI bound over ΔX (decision 130).
  bool tube_aware = false;
  /// Plant-consistent polytopes (decision 106): add a fitted correction toward the plant's map
  /// (RK4, 10 sub-steps) to the parametric Euler Jacobians; W keeps only the fit's proved remainder.
  bool plant_correction = false;
  double tube_weight = 1.0;        ///< objective weight of s next to Σ tr Z (scaled coordinates)
  std::vector<double> tube_contractions{0.9, 0.95, 0.97, 0.98, 0.99};
};

/// Section `sets`.
struct SetOptions {
  bool compute = true;
  int max_iterations = 200;        ///< RPI template iterations
  double time_limit = 0.0;         ///< s, wall-clock budget of the tube-set phase (0: none)
  int terminal_row_cap = 400;      ///< X_f row cap
  bool terminal_all_vertices = true;   ///< X_f for every vertex loop (false: nominal loops only, NOT certified)
  bool terminal_per_node = true;   ///< graph variant: one X_f per node
  /// Which terminal sets (decision 160): "maximal" (the maximal admissible sets; when their growth
  /// fails or their proof does, X_f(i) = alpha_i Z_x) or "scaled_tube" (X_f(i) = alpha_i Z_x
  /// directly, the maximal sets not attempted).
  std::string terminal = "maximal";
  int disturbance_samples = 2000;  ///< samples of the discretisation error vs the RK4 plant (diagnostic)
  /// Which bound of the discretisation-error change enters W: "proved" (interval arithmetic,
  /// provedDiscretizationErrorChange; 0 when the design map is the plant) or "sampled" (the
  /// sample bound; W then has a SAMPLED part and no design is certified by proof).
  std::string discretization_error = "proved";
  /// Which sound bound of the linearisation error enters W (decision 140): "second_order"
  /// (provedLinearisationRemainder: fit residual at the reference ⊕ interval curvature; the
  /// mean-value pair when it is not finite), "mean_value" (discretisation-error change ⊕ W_mm of
  /// the mean-Jacobian decomposition), or "auto": both, per node the smaller in ΔX units.
  std::string w_bound = "second_order";
  /// Sub-box budget of the proved W bounds (second-order remainder, discretisation-error change):
  /// the reference box is split into at most this many sub-boxes (decision 187). Larger: tighter
  /// W on coarse cells, at the cost of time.
  int w_sub_boxes = 4000;
  std::vector<VectorXd> extra_directions;  ///< user template directions (n each)
  /// Also the images (Φ_iᵀ)ᵏ (±e_j), k = 1..template_powers, of the nominal closed loops.
  int template_powers = 0;
  /// Error tube: "common" (one Z_x for every node) or "per_node" (Z_i = {T e ≤ c_i}, one template
  /// T, offsets per node with Φ_{i,v} Z_i ⊕ W_i ⊆ Z_j on every edge (i, j); decision 131).
  std::string tube = "common";
  /// Iterations of the gain-independent bound (design/rci_bound.hpp, decision 148) that `design`
  /// runs when the tube sets do not certify; 0: not run.
  int rci_iterations = 1000;
};

struct Problem {
  std::string file;                ///< path as given
  std::string hash;                ///< problem_hash (FNV-1a of the file bytes)
  std::string name;
  std::shared_ptr<const core::ContinuousModel> model;
  core::Discretization discretization;
  PartitionGraph graph;
  Bounds bounds;
  DesignOptions design;
  SetOptions sets;
  core::MpcSettings mpc;
};

/// Loads and validates a problem file. Every error is an InputError whose what() is the one
/// line `FILE:LINE: field: value: rule`.
[[nodiscard]] Problem loadProblem(const std::string& path);
/// Same from text (source names the file in messages).
[[nodiscard]] Problem parseProblem(const std::string& text, const std::string& source);

}  // namespace tubewalk::graph
