#pragma once
/// @file kinodynamic.hpp
/// Kinodynamic planning with OMPL's control-based planners (SPEC §7): the model's RK4 map at T_s
/// is the state propagator (controls held for a whole number of samples), inputs are bounded,
/// a state is valid when it lies in the state bounds (floor included), clears every obstacle by the
/// margin and passes the `certified` predicate (scheduling coordinate in certified cells); the
/// goal is the box |x_i − g_i| ≤ tol_i. The budget is an iteration count and a time limit
/// (OMPL termination conditions); SST stops at its first exact solution. OMPL's console output
/// is captured into KinoResult::log. OMPL types never leave the .cpp.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tubewalk/core/model.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/planning/obstacles.hpp"
#include "tubewalk/planning/trajectory.hpp"

namespace tubewalk::planning {

enum class KinoPlanner { kSst, kRrt };
[[nodiscard]] std::string toString(KinoPlanner p);
/// "sst" | "rrt"; throws InputError(field "planner.type").
[[nodiscard]] KinoPlanner parseKinoPlanner(const std::string& s);

enum class KinoStatus {
  kExact,         ///< the path ends inside the goal region
  kApproximate,   ///< budget spent; the path ends at the tree state closest to the goal
  kTimeout,       ///< budget spent without any path
  kInvalidStart,  ///< the start state is not valid (message says why)
  kInvalidGoal,   ///< the goal state is not valid (message says why)
};
[[nodiscard]] std::string toString(KinoStatus s);

struct KinoProblem {
  std::shared_ptr<const core::ContinuousModel> model;
  double sample_time = 0.04;      ///< T_s (s); propagation step
  int substeps = 1;               ///< RK4 sub-steps per sample
  VectorXd x_start;               ///< n
  VectorXd x_goal;                ///< n
  VectorXd goal_tolerance;        ///< n half-widths of the goal box (inf = free coordinate)
  VectorXd u_goal;                ///< steady input appended as the path's last input (m)
  core::Box state_bounds;         ///< validity box (n), ±inf allowed
  core::Box sampling_bounds;      ///< finite box (n) OMPL samples in (empty: state bounds, infinite
                                  ///< entries replaced by the start/goal hull ± 1)
  core::Box input_bounds;         ///< planning input box (m), finite
  int position_x = 0;
  int position_z = 1;
  std::vector<Obstacle> obstacles;
  double obstacle_margin = 0.0;
  std::function<bool(const VectorXd&)> certified;  ///< extra validity (may be empty)
  VectorXd distance_weight;       ///< metric weights (n); empty: 1/width² of the sampling box,
                                  ///< × 0.01 for every coordinate but the two positions

  void validate() const;  ///< throws InputError
};

struct KinoOptions {
  KinoPlanner planner = KinoPlanner::kSst;
  unsigned iterations = 20000;   ///< planner iterations (ompl IterationTerminationCondition)
  double seconds = 10.0;         ///< wall-time limit (the safety net; tests use iterations)
  unsigned seed = 1;             ///< ompl::RNG::setSeed, applied once per process before any space
  unsigned min_steps = 5;        ///< control duration range in samples
  unsigned max_steps = 25;
  double goal_bias = 0.1;
  double selection_radius = 0.05;  ///< SST δ_BN in the weighted metric
  double pruning_radius = 0.02;    ///< SST δ_s
  void validate() const;
};

struct KinoResult {
  KinoStatus status = KinoStatus::kTimeout;
  std::string message;
  Trajectory path;            ///< at T_s, re-simulated with the RK4 map; last input = u_goal
  double goal_distance = 0.0; ///< max_i |x_i − g_i| / tol_i at the path's end (≤ 1: in the goal)
  unsigned iterations = 0;
  double seconds = 0.0;
  std::string log;            ///< OMPL's captured messages
};

/// The validity predicate of the planner.
[[nodiscard]] bool isValidState(const KinoProblem& p, const VectorXd& x);
/// Why x is not valid ("" when valid): bounds, floor, obstacle or certified cells.
[[nodiscard]] std::string invalidReason(const KinoProblem& p, const VectorXd& x);

[[nodiscard]] KinoResult planKinodynamic(const KinoProblem& problem, const KinoOptions& options);

}  // namespace tubewalk::planning
