#pragma once
/// @file scheduler.hpp
/// Walk scheduler (SPEC §6): given a design artifact and a reference with its walk σ, the data of
/// every stage of the online problem at every sample k:
///   K(k) = K_σ(k)            feedback of law (11) and of the fallback law
///   L(k), R(k) = L_σ(k), R_σ(k)  stage weights of stage i at sample k + i
///   P(k) = P_σ(k+N_H)        terminal penalty of the problem solved at sample k
///   A(k), B(k)               Jacobians of the design's discrete map at (x_ref(k), u_ref(k))
/// Beyond the end of the reference the walk and the reference are held at their last sample
/// (trajectories end at a steady state). The walk is validated at construction: every node must
/// be a node of the design and every consecutive pair an edge of the design graph (a successor).
///
/// Everything is computed at construction; every accessor is noexcept and allocation-free.
#include <string>
#include <utility>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::runtime {

/// First failure of a walk against a design graph.
struct WalkError {
  bool valid = true;
  int sample = -1;                    ///< offending sample (the later one of the pair, or the unknown node's)
  std::pair<int, int> pair{-1, -1};   ///< (from, to) node ids; from = −1 for an unknown first node
  std::string message;                ///< "sample 17: edge 0 -> 2 is not in the design graph"
};

/// Checks `walk` against the nodes and successor lists of `design`.
[[nodiscard]] WalkError checkWalk(const core::DesignArtifact& design, const std::vector<int>& walk);

class Scheduler {
 public:
  /// Validates the walk of `reference` against `design` and precomputes the Jacobians of the
  /// design's discrete map (core::makeModel + core::DiscreteModel with the artifact's
  /// discretisation) at every reference sample. Throws InputError naming `source` (the reference
  /// file) for an invalid walk, mismatching state/input names, wrong sample spacing, or a design
  /// whose matrices have the wrong sizes.
  Scheduler(const core::DesignArtifact& design, const core::Reference& reference,
            const std::string& source = "reference");

  [[nodiscard]] int stateDim() const noexcept { return n_; }
  [[nodiscard]] int inputDim() const noexcept { return m_; }
  [[nodiscard]] int horizon() const noexcept { return horizon_; }
  [[nodiscard]] double sampleTime() const noexcept { return sample_time_; }
  /// Number of reference samples.
  [[nodiscard]] int length() const noexcept { return static_cast<int>(walk_index_.size()); }

  /// Reference sample used at time k: clamp(k, 0, length − 1).
  [[nodiscard]] int sample(long k) const noexcept;
  /// Node id σ(k) (held at the last node beyond the end).
  [[nodiscard]] int nodeId(long k) const noexcept { return design_.nodes[nodeIndex(k)].id; }
  /// Index into design().nodes of σ(k).
  [[nodiscard]] std::size_t nodeIndex(long k) const noexcept { return walk_index_[static_cast<std::size_t>(sample(k))]; }
  [[nodiscard]] const core::NodeDesign& node(long k) const noexcept { return design_.nodes[nodeIndex(k)]; }

  /// K_σ(k), m×n.
  [[nodiscard]] const MatrixXd& gain(long k) const noexcept { return node(k).K; }
  /// L_σ(k), n×n.
  [[nodiscard]] const MatrixXd& stateWeight(long k) const noexcept { return node(k).L; }
  /// R_σ(k), m×m.
  [[nodiscard]] const MatrixXd& inputWeight(long k) const noexcept { return node(k).R; }
  /// Terminal penalty of the problem solved at sample k: P_σ(k+N_H), n×n.
  [[nodiscard]] const MatrixXd& terminalPenalty(long k) const noexcept { return node(k + horizon_).P; }
  /// Terminal set of the problem solved at sample k: X_f(σ(k+N_H)) (may be empty: 0 rows).
  [[nodiscard]] const core::HPolytope& terminalSet(long k) const noexcept { return node(k + horizon_).terminal_set; }
  /// ∂f/∂x at (x_ref(k), u_ref(k)), n×n.
  [[nodiscard]] const MatrixXd& A(long k) const noexcept { return A_[static_cast<std::size_t>(sample(k))]; }
  /// ∂f/∂u at (x_ref(k), u_ref(k)), n×m.
  [[nodiscard]] const MatrixXd& B(long k) const noexcept { return B_[static_cast<std::size_t>(sample(k))]; }
  /// x_ref(k) (held at the end), size n.
  [[nodiscard]] const VectorXd& xRef(long k) const noexcept { return reference_.x[static_cast<std::size_t>(sample(k))]; }
  /// u_ref(k) (held at the end), size m.
  [[nodiscard]] const VectorXd& uRef(long k) const noexcept { return reference_.u[static_cast<std::size_t>(sample(k))]; }
  /// Time of sample k (extrapolated with T_s beyond the end).
  [[nodiscard]] double time(long k) const noexcept;

  /// Per state: on S¹ (errors wrapped into (−π, π]).
  [[nodiscard]] const std::vector<bool>& angleStates() const noexcept { return angle_states_; }
  [[nodiscard]] const core::DesignArtifact& design() const noexcept { return design_; }
  [[nodiscard]] const core::Reference& reference() const noexcept { return reference_; }

 private:
  core::DesignArtifact design_;
  core::Reference reference_;
  int n_ = 0;
  int m_ = 0;
  int horizon_ = 1;
  double sample_time_ = 0.0;
  std::vector<std::size_t> walk_index_;  ///< per reference sample: index into design_.nodes
  std::vector<MatrixXd> A_, B_;          ///< per reference sample
  std::vector<bool> angle_states_;
};

}  // namespace tubewalk::runtime
