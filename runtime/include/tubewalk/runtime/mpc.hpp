#pragma once
/// @file mpc.hpp
/// Tube MPC step (SPEC §6). At sample k with measured state x:
/// ```
///   Δx = x − x_ref(k)                       (angle states wrapped into (−π, π])
///   solve (10) along the walk:              A_{k+i}, B_{k+i}, L(k+i), R(k+i), P_σ(k+N_H)
///      (L(k), R(k) = L_σ(k), R_σ(k), or the scheduler's weight schedule: stage i uses the
///       weights of the absolute sample k + i, so a ramp moves through the horizon unchanged)
///      tube start   Δx − x̄_0 ∈ Z_x          (or x̄_0 = Δx when the design says `fixed`)
///      x̄_i ∈ ΔX₋,  ū_i ∈ ΔU₋(k+i) = U ⊖ (margins of node σ(k+i)) − u_ref(k+i)
///      terminal     x̄_N ∈ X_f(σ(k+N_H))  |  soft x̄_N = s, ρ₁‖s‖₁ + ρ₂‖s‖²  |  none
///   u = sat_U( u_ref(k) + ū*_0 − K_σ(k) (Δx − x̄*_0) )
/// ```
/// When the QP is not usable (infeasible, numerical failure) the step applies the auxiliary law
/// u_ref(k) − K_σ(k) Δx saturated to U ∩ (u_ref(k) ⊕ ΔU) when the design has tube sets with ΔU
/// (`sets.input_error`: the applied-input box the disturbance bound W assumes, decision 46), to U
/// otherwise, and says so (kFallback; `input_error_clamped` when the ΔU part acted). A measurement with NaN/Inf is refused: the step
/// returns kInvalidMeasurement, applies sat_U(u_ref(k)) and keeps nothing of it (the next solve
/// starts cold). A command that comes out non-finite from any law is refused: sat_U(u_ref(k)) is
/// applied with status kFallback and `command_refused`. Without tube sets in the design (not computed, or computed without ΔX₋ because
/// the set computation failed) the constraints fall back to the untightened
/// boxes of TubeMpcOptions (flag `untightened`), the start to x̄_0 = Δx, and a missing X_f to no
/// terminal constraint (flag `no_terminal_set`).
///
/// Model/data split: the constructor sizes everything; step() is noexcept and does not touch the
/// heap.
#include <cstdint>
#include <string>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"
#include "tubewalk/runtime/qp.hpp"
#include "tubewalk/runtime/qp_solver.hpp"
#include "tubewalk/runtime/scheduler.hpp"

namespace tubewalk::runtime {

/// The solver of TubeMpc is instantiated once, in the runtime library (mpc.cpp); every other
/// translation unit links it instead of compiling it again (decision 146).
extern template class QpSolver<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic,
                               Eigen::Dynamic>;

/// What the step applied.
enum class StepStatus : std::uint8_t {
  kOptimal,             ///< QP solved to tolerance, law (11)
  kSuboptimal,          ///< QP budget hit, last iterate usable, law (11)
  kFallback,            ///< QP not usable: saturated auxiliary law u_ref − K Δx
  kInvalidMeasurement,  ///< NaN/Inf in x: sat(u_ref) applied, nothing propagated
};
/// "optimal" | "suboptimal" | "fallback" | "invalid_measurement".
[[nodiscard]] const char* toString(StepStatus s) noexcept;

/// Result of one step (plain data, no heap).
struct StepResult {
  StepStatus status = StepStatus::kInvalidMeasurement;
  SolveStatus qp_status = SolveStatus::kInvalidInput;  ///< status of the QP (if it ran)
  int iterations = 0;          ///< QP iterations
  int node = -1;               ///< σ(k)
  bool saturated = false;      ///< the command (law (11) or the auxiliary law) left U: sat_U acted
  /// Fallback only: the auxiliary law left u_ref ⊕ ΔU and was clamped into it (design with sets).
  bool input_error_clamped = false;
  bool untightened = false;    ///< design had no sets: untightened boxes
  bool no_terminal_set = false;///< terminal mode `set` without X_f for σ(k+N_H): no terminal constraint
  /// The command came out non-finite (NaN/Inf from gains × error, e.g. a design with huge gains):
  /// it was refused and sat_U(u_ref(k)) applied instead (status kFallback). Never NaN to the plant.
  bool command_refused = false;
  double objective = 0.0;      ///< QP objective (valid when usable)
  double solve_seconds = 0.0;  ///< wall time of QP build + solve
};

/// Options of the controller beyond the design artifact.
struct TubeMpcOptions {
  /// Absolute input limits U (m) used when the design's sets carry none (otherwise the
  /// design's sets.input_limits rule). Empty: no input constraint and no saturation.
  core::Box input_limits;
  /// ΔX half-widths (n) used when the design has no ΔX₋. Empty: no state constraint.
  VectorXd state_error_bound;
  bool warm_start = true;      ///< shifted warm start from the previous usable solution
  int max_iterations = -1;     ///< QP budget; −1: the design's mpc.max_iterations
  double tolerance = -1.0;     ///< QP KKT tolerance; ≤ 0: the design's mpc.tolerance
  bool qp_screening = true;    ///< QpSettings::screening (x_0-only phase before the interior point)
  /// Throws InputError naming the first violated rule.
  void validate(int n, int m) const;
};

class TubeMpc {
 public:
  static constexpr int kDyn = Eigen::Dynamic;
  using Qp = StageQp<double, kDyn, kDyn, kDyn, kDyn, kDyn>;
  using Solver = QpSolver<double, kDyn, kDyn, kDyn, kDyn, kDyn>;
  using Solution = Solver::Solution;

  /// Sizes the QP and solver for the scheduler's design. Throws InputError when the design's
  /// sets do not fit the QP form (state constraints and ΔX₋ must be boxes: ±e_i rows) or
  /// options are invalid.
  explicit TubeMpc(Scheduler scheduler, TubeMpcOptions options = {});

  /// One control step at sample k. @param x measured state (n), @param u out: input to apply (m).
  StepResult step(long k, const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> u) noexcept;

  /// Fills qp() for sample k and measured state x without solving (for inspection and dumps).
  /// Returns false (qp() untouched) for a non-finite x.
  bool buildQp(long k, const Eigen::Ref<const VectorXd>& x) noexcept;

  /// Forgets the previous solution: the next solve starts cold.
  void reset() noexcept { have_previous_ = false; }

  [[nodiscard]] const Scheduler& scheduler() const noexcept { return scheduler_; }
  /// Before the step at loop sample k: picks up a reference offered through `exchange`
  /// (wait-free, no allocation, no lock): adopts it when scheduler().admissible(track, k) is
  /// kNone, else refuses it with that reason and keeps flying the current one. Returns the
  /// reason (kNone also when nothing was offered); *adopted says whether one was adopted.
  core::Refusal pickUp(core::ReferenceExchange& exchange, long k, bool* adopted = nullptr) noexcept;
  [[nodiscard]] const Qp& qp() const noexcept { return qp_; }
  [[nodiscard]] const Solver& solver() const noexcept { return solver_; }
  [[nodiscard]] const Solution& solution() const noexcept { return solver_.solution(); }
  /// Measured error Δx of the last step (n).
  [[nodiscard]] const VectorXd& error() const noexcept { return dx_; }
  /// Absolute input limits in use (empty box: none).
  [[nodiscard]] const core::Box& inputLimits() const noexcept { return u_limits_; }
  /// True when the design had no sets and untightened boxes are used.
  [[nodiscard]] bool untightened() const noexcept { return untightened_; }
  /// Saturation to the input limits in use, in place. Returns true when it changed u.
  bool saturate(Eigen::Ref<VectorXd> u) const noexcept;

 private:
  void fillStages(long k) noexcept;
  /// u = u_ref(k) − K Δx clamped to U ∩ (u_ref(k) ⊕ ΔU) (U alone where they do not meet);
  /// sets res.saturated (the command left U) and res.input_error_clamped.
  void auxiliaryLaw(long k, Eigen::Ref<VectorXd> u, StepResult& res) noexcept;

  Scheduler scheduler_;
  TubeMpcOptions options_;
  int n_, m_, N_;
  Qp qp_;
  Solver solver_;
  // Constraint data fixed at setup.
  core::Box u_limits_;          ///< U, absolute (dim 0: none)
  VectorXd x_lo_, x_hi_;        ///< ΔX₋ (±inf: none)
  MatrixXd start_H_;            ///< rows of −H_Z (tube start in the solver's convention)
  VectorXd start_h_;
  bool use_tube_start_ = false;
  bool untightened_ = false;
  /// sets.tube = "per_node" (decision 131): stage boxes ΔX₋,σ(k+i) and the start offsets of
  /// Z_σ(k) per design node (the start rows −H are common).
  bool per_node_tube_ = false;
  std::vector<VectorXd> node_x_lo_, node_x_hi_;  ///< per design node: ΔX₋,i (n)
  std::vector<VectorXd> node_start_h_;           ///< per design node: offsets c_i of Z_i
  std::vector<VectorXd> node_tight_lo_, node_tight_hi_;  ///< per design node: input margins (m)
  std::vector<VectorXd> node_rel_lo_, node_rel_hi_;      ///< per design node: ΔU ⊖ K Z_x (relative; ±inf: none)
  VectorXd fallback_rel_lo_, fallback_rel_hi_;           ///< ΔU of the fallback (m; ±inf: none)
  // Work vectors (sized at setup).
  VectorXd dx_, e_, Ke_;
  bool have_previous_ = false;
  long previous_k_ = -1;
};

}  // namespace tubewalk::runtime
