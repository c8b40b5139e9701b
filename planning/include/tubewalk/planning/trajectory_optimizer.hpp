#pragma once
/// @file trajectory_optimizer.hpp
/// Direct multiple shooting with Ipopt (SPEC §7): decision variables x_0..x_N, u_0..u_{N−1},
/// constraints x_{k+1} = f(x_k, u_k) with f the model's RK4 map at T_s, state and input bounds,
/// obstacle clearance c_o(x_k) ≥ 0 at every sample, x_0 = start, x_N = goal (a steady state of
/// u_goal, so the reference can be held beyond its end). Cost
///   J = Σ_{k<N} T_s [(x_k − x_g)ᵀ Q (x_k − x_g) + (u_k − u_g)ᵀ R (u_k − u_g)]  (+ w_T · T_f).
/// Free final time T_f ∈ [T_min, T_max] is solved in two phases: (1) a coarse grid of N_c
/// intervals of variable length T_f/N_c (RK4 in the same model, duration a decision variable,
/// cost + w_T T_f), then (2) the fixed grid at T_s with N = ⌈T_f*/T_s⌉ warm-started from (1).
/// A fixed duration runs phase (2) only. First derivatives are exact (forward AutoDiff through
/// the RK4 map). The Hessian of the Lagrangian is exact for cost and obstacles; its dynamics part
/// Σ λ_i ∇²f_i is the second forward difference of the scalar λᵀf per interval in double
/// (error O(ε), ε = 1e-4 (1 + |z_j|), decision 110); limited-memory BFGS is selectable.
/// Ipopt's output is captured into OcpResult::log, never printed. Solves are serialised (Ipopt
/// 3.11 is not thread-safe).
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tubewalk/core/model.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/planning/obstacles.hpp"
#include "tubewalk/planning/trajectory.hpp"

namespace tubewalk::planning {

/// A position the reference passes (mission `waypoints`): at the sample nearest to the fraction
/// `at` of the duration, the two position states lie within ±tolerance of (x, z) (variable bounds
/// of the multiple-shooting NLP; the free final time moves the sample with the duration).
struct Waypoint {
  double at = 0.5;          ///< fraction of the duration, in (0, 1)
  double x = 0.0, z = 0.0;  ///< position_x, position_z values
  double tolerance = 0.02;  ///< half-width of the box around (x, z), ≥ 0
};

struct OcpProblem {
  std::shared_ptr<const core::ContinuousModel> model;
  double sample_time = 0.04;       ///< T_s (s)
  int substeps = 1;                ///< RK4 sub-steps per sample
  VectorXd x_start;                ///< x_0 (n)
  std::optional<VectorXd> u_start; ///< fixes u_0 (m) when set (splicing a replan)
  VectorXd x_goal;                 ///< x_N (n), entries with goal_free[i] are not constrained
  std::vector<bool> goal_free;     ///< n flags (empty = all fixed)
  VectorXd u_goal;                 ///< steady-state input at x_goal (m)
  core::Box state_bounds;          ///< n, ±inf allowed
  core::Box input_bounds;          ///< m, finite
  int position_x = 0;              ///< state index of the horizontal coordinate of the x–z plane
  int position_z = 1;              ///< state index of the altitude
  std::vector<Obstacle> obstacles;
  double obstacle_margin = 0.0;    ///< clearance (m)
  std::vector<Waypoint> waypoints; ///< in increasing `at`
  VectorXd state_weight;           ///< diag Q (n), ≥ 0
  VectorXd input_weight;           ///< diag R (m), ≥ 0
  double time_weight = 1.0;        ///< w_T (1/s), free final time only
  double min_duration = 1.0;       ///< T_min (s)
  double max_duration = 1.0;       ///< T_max (s); equal to T_min = fixed duration

  /// Throws InputError naming the first violated rule.
  void validate() const;
  [[nodiscard]] bool freeTime() const { return max_duration > min_duration; }
};

struct OcpOptions {
  int max_iterations = 500;         ///< per phase
  double tolerance = 1e-6;          ///< Ipopt tol (overall NLP error; constraints have their own)
  double constraint_tolerance = 1e-10;  ///< Ipopt constr_viol_tol (absolute)
  double max_seconds = 30.0;        ///< CPU budget per phase
  int coarse_intervals = 40;        ///< N_c of the free-time phase
  int coarse_substeps = 2;          ///< RK4 sub-steps per coarse interval
  int print_level = 5;              ///< level of the captured log (0 = nothing, 5 = iterations)
  bool exact_hessian = true;        ///< false: Ipopt's limited-memory quasi-Newton
  std::string linear_solver = "mumps";
  /// Samples per shooting interval of the T_s-grid phase (online replanning, decision 110): with
  /// b > 1 the grid has N/b intervals of b·T_s, the input held over an interval and its map the
  /// T_s map applied b times (RK4 with b·substeps sub-steps of T_s/substeps), so that the
  /// solution expanded to T_s (the intermediate samples by the T_s map from each node) satisfies
  /// the reference map up to Ipopt's defects. The bounded states are tightened by
  /// `block_state_margin` of their width on the nodes; if an intermediate sample still leaves the
  /// state bounds or an obstacle margin, the T_s grid is solved from the expanded trajectory.
  /// N is rounded up (within the duration bounds, else down) to a multiple of b; 1 when neither is
  /// possible.
  int block = 1;
  double block_state_margin = 0.01;
  double mu_init = 0.1;             ///< Ipopt mu_init (its default 0.1)
  double bound_push = 1e-2;         ///< Ipopt bound_push and bound_frac (default 1e-2)
  /// Wall-clock deadline over all phases (online replanning, issue 18): Ipopt stops at the first
  /// iteration after it (status kTimeout), also while waiting for the Ipopt mutex. Unset: none.
  std::optional<std::chrono::steady_clock::time_point> wall_deadline;
};

enum class OcpStatus {
  kSolved,         ///< Ipopt converged
  kAcceptable,     ///< Ipopt stopped at its acceptable level
  kMaxIterations,  ///< iteration budget hit
  kTimeout,        ///< CPU budget hit
  kInfeasible,     ///< Ipopt detected (local) infeasibility
  kFailed,         ///< any other Ipopt failure (restoration failure, numerical trouble)
};
[[nodiscard]] std::string toString(OcpStatus s);
/// Solved or acceptable and the constraint violation within 1e-6.
[[nodiscard]] bool isUsable(OcpStatus s);

struct OcpResult {
  OcpStatus status = OcpStatus::kFailed;
  std::string message;
  Trajectory trajectory;            ///< at T_s (phase 2), last input = u_goal
  double cost = 0.0;
  int iterations = 0;               ///< total over the phases
  double seconds = 0.0;             ///< wall time over the phases
  double coarse_duration = 0.0;     ///< T_f* of phase 1 (free time) or the fixed duration
  double max_dynamics_residual = 0.0;   ///< max_k ‖f(x_k, u_k) − x_{k+1}‖_∞ (RK4 at T_s)
  double max_obstacle_violation = 0.0;  ///< max over samples of max(0, margin − distance)
  std::string log;                  ///< Ipopt's captured output
};

/// Solves the problem. `warm_start` (any step and length: resampled in normalised time) seeds
/// phase 1 (or phase 2 for a fixed duration); without it the start is the straight line from
/// start to goal at the steady input (through the waypoints, piecewise linear in time). Never
/// throws for numerical failures (status instead);
/// throws InputError when the problem does not validate.
[[nodiscard]] OcpResult optimizeTrajectory(const OcpProblem& problem, const OcpOptions& options,
                                           const Trajectory* warm_start = nullptr);

/// max_k ‖f(x_k, u_k) − x_{k+1}‖_∞ with f = RK4 at `step` with `substeps`.
[[nodiscard]] double dynamicsResidual(const core::ContinuousModel& model, const Trajectory& tr, int substeps);

}  // namespace tubewalk::planning
