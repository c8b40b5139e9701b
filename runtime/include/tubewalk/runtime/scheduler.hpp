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
/// Weight schedule (SPEC §6, switched weight modes; docs/decisions.md 41): phases p = 0..P−1 with
/// start times t_p and per-coordinate factors f_x,p ∈ (0, 1]^n, f_u,p ∈ (0, 1]^m. Phase p scales
/// node i's design weights as L_i,p = D_x,p L_i D_x,p, R_i,p = D_u,p R_i D_u,p, D = diag(√f)
/// (for diagonal weights: entry-wise f·L). Phase p > 0 ramps in over [t_p, t_p + ramp]:
///   L(k) = (1 − s) L_σ(k),p−1 + s L_σ(k),p,   s = τ²(3 − 2τ),  τ = (t_k − t_p) / ramp
/// (C¹ smoothstep; ramp 0 switches). t_k is the time of sample k after the first reference
/// sample; weights are held beyond the end like the reference. Every phase weight satisfies
/// L_i,p ⪯ L_i, R_i,p ⪯ R_i (checked at construction for every node), and so does every convex
/// combination, so the decrease condition of (9), P_i − ΦᵀP_jΦ ⪰ L_i + KᵀR_iK, still bounds
/// the scheduled stage cost: the schedule keeps the design's certificate.
///
/// Everything is computed at construction; every accessor is noexcept and allocation-free.
///
/// Online replanning (issue 18, docs/decisions.md 96, 97): the samples live in a
/// core::ReferenceTrack. adopt() switches, in O(1) and without allocation, to a track filled on
/// another thread (core::ReferenceExchange keeps it alive while it is flown); admissible() is the
/// adoption rule the loop checks first.
#include <string>
#include <utility>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/core/reference_track.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::runtime {

/// One phase of a stage-weight schedule (see the file comment).
struct WeightPhase {
  std::string name;
  double start = 0.0;      ///< s after the first reference sample; the first phase starts at 0
  VectorXd state_factor;   ///< n factors in (0, 1] of the design's L (empty: all 1)
  VectorXd input_factor;   ///< m factors in (0, 1] of the design's R (empty: all 1)
  int line = 0;            ///< line of the phase in WeightSchedule::file (errors), 0: unknown
};

/// Stage-weight schedule along the flight. Empty: the design's weights at every sample.
struct WeightSchedule {
  std::vector<WeightPhase> phases;  ///< by strictly increasing start
  double ramp = 0.0;                ///< s, ≥ 0: length of the blend into each phase p > 0
  std::string file;                 ///< file the schedule came from (errors)
  std::string field = "stage_weights";  ///< its key in that file (errors)
  [[nodiscard]] bool empty() const noexcept { return phases.empty(); }
  /// Throws InputError (file, line, field, value, rule) for: factors outside (0, 1] or of the
  /// wrong size, a first phase not starting at 0, starts not increasing by at least `ramp`,
  /// a negative or non-finite ramp.
  void validate(int n, int m) const;
  /// Phase index p and blend s ∈ [0, 1] of phase p over p − 1 at time t ≥ 0 (s = 1: fully p).
  void blendAt(double t, int& phase, double& s) const noexcept;
};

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
  ///
  /// With a non-empty `weights` schedule, L(k) and R(k) follow it (file comment); it is
  /// validated (WeightSchedule::validate), every phase must start before the end of the
  /// reference, and every phase weight must satisfy L_i,p ⪯ L_i, R_i,p ⪯ R_i for every node
  /// (λ_min(L_i − L_i,p) ≥ −1e-12·‖L_i‖), else InputError naming the schedule's file and phase.
  Scheduler(const core::DesignArtifact& design, const core::Reference& reference,
            const std::string& source = "reference", WeightSchedule weights = {});

  [[nodiscard]] int stateDim() const noexcept { return n_; }
  [[nodiscard]] int inputDim() const noexcept { return m_; }
  [[nodiscard]] int horizon() const noexcept { return horizon_; }
  [[nodiscard]] double sampleTime() const noexcept { return sample_time_; }
  /// Number of reference samples (of the track flown).
  [[nodiscard]] int length() const noexcept { return track().length; }

  /// Reference sample used at time k: clamp(k, 0, length − 1).
  [[nodiscard]] int sample(long k) const noexcept;
  /// Node id σ(k) (held at the last node beyond the end).
  [[nodiscard]] int nodeId(long k) const noexcept { return design_.nodes[nodeIndex(k)].id; }
  /// Index into design().nodes of σ(k).
  [[nodiscard]] std::size_t nodeIndex(long k) const noexcept {
    return static_cast<std::size_t>(track().node_index[static_cast<std::size_t>(sample(k))]);
  }
  [[nodiscard]] const core::NodeDesign& node(long k) const noexcept { return design_.nodes[nodeIndex(k)]; }

  /// K_σ(k), m×n.
  [[nodiscard]] const MatrixXd& gain(long k) const noexcept { return node(k).K; }
  /// L(k): L_σ(k), or the scheduled weight at sample k (held at the end), n×n.
  [[nodiscard]] const MatrixXd& stateWeight(long k) const noexcept {
    return scheduled_ ? L_[static_cast<std::size_t>(sample(k))] : node(k).L;
  }
  /// R(k): R_σ(k), or the scheduled weight at sample k (held at the end), m×m.
  [[nodiscard]] const MatrixXd& inputWeight(long k) const noexcept {
    return scheduled_ ? R_[static_cast<std::size_t>(sample(k))] : node(k).R;
  }
  /// The weight schedule (empty: the design's weights).
  [[nodiscard]] const WeightSchedule& weightSchedule() const noexcept { return weights_; }
  /// Phase of the schedule at sample k (0 without a schedule).
  [[nodiscard]] int phase(long k) const noexcept { return scheduled_ ? phase_[static_cast<std::size_t>(sample(k))] : 0; }
  /// Blend s ∈ [0, 1] of phase(k) over phase(k) − 1 at sample k (1 without a schedule).
  [[nodiscard]] double blend(long k) const noexcept { return scheduled_ ? blend_[static_cast<std::size_t>(sample(k))] : 1.0; }
  /// Terminal penalty of the problem solved at sample k: P_σ(k+N_H), n×n.
  [[nodiscard]] const MatrixXd& terminalPenalty(long k) const noexcept { return node(k + horizon_).P; }
  /// Terminal set of the problem solved at sample k: X_f(σ(k+N_H)) (may be empty: 0 rows).
  [[nodiscard]] const core::HPolytope& terminalSet(long k) const noexcept { return node(k + horizon_).terminal_set; }
  /// ∂f/∂x at (x_ref(k), u_ref(k)), n×n.
  [[nodiscard]] const MatrixXd& A(long k) const noexcept { return track().A[static_cast<std::size_t>(sample(k))]; }
  /// ∂f/∂u at (x_ref(k), u_ref(k)), n×m.
  [[nodiscard]] const MatrixXd& B(long k) const noexcept { return track().B[static_cast<std::size_t>(sample(k))]; }
  /// x_ref(k) (held at the end), size n.
  [[nodiscard]] const VectorXd& xRef(long k) const noexcept { return track().x[static_cast<std::size_t>(sample(k))]; }
  /// u_ref(k) (held at the end), size m.
  [[nodiscard]] const VectorXd& uRef(long k) const noexcept { return track().u[static_cast<std::size_t>(sample(k))]; }
  /// Time of sample k (extrapolated with T_s beyond the end).
  [[nodiscard]] double time(long k) const noexcept;

  /// Per state: on S¹ (errors wrapped into (−π, π]).
  [[nodiscard]] const std::vector<bool>& angleStates() const noexcept { return angle_states_; }
  [[nodiscard]] const core::DesignArtifact& design() const noexcept { return design_; }
  /// The reference given at construction (adopted tracks are not converted back).
  [[nodiscard]] const core::Reference& reference() const noexcept { return reference_; }

  /// The track flown: the construction's, or the last adopted one.
  [[nodiscard]] const core::ReferenceTrack& track() const noexcept { return adopted_ != nullptr ? *adopted_ : own_; }
  /// Adoption rule at loop sample k (allocation-free): kNone when `t` may replace the flown track
  /// now: same n, m, T_s and t0; k ≤ k_s < t.length; x_ref, u_ref and σ of `t` equal the flown
  /// ones (within 1e-12 relative) at every sample k..k_s, so the splice is continuous and starts
  /// where the loop's reference will be; every node of `t` a design node and every consecutive
  /// pair from k on an edge of the design graph; no weight schedule.
  [[nodiscard]] core::Refusal admissible(const core::ReferenceTrack& t, long k) const noexcept;
  /// Flies `t` from now on (O(1), no allocation). The caller keeps `t` alive and unchanged while
  /// it is flown (core::ReferenceExchange does). Check admissible() first.
  void adopt(const core::ReferenceTrack* t) noexcept { adopted_ = t; }

 private:
  void setupWeights();

  core::DesignArtifact design_;
  core::Reference reference_;
  int n_ = 0;
  int m_ = 0;
  int horizon_ = 1;
  double sample_time_ = 0.0;
  core::ReferenceTrack own_;             ///< the construction's samples, node indices and Jacobians
  const core::ReferenceTrack* adopted_ = nullptr;  ///< an adopted track (owned elsewhere), else null
  std::vector<bool> angle_states_;
  WeightSchedule weights_;
  bool scheduled_ = false;
  std::vector<MatrixXd> L_, R_;          ///< per reference sample, when scheduled
  std::vector<int> phase_;               ///< per reference sample, when scheduled
  std::vector<double> blend_;            ///< per reference sample, when scheduled
};

}  // namespace tubewalk::runtime
