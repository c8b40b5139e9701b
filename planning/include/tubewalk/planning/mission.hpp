#pragma once
/// @file mission.hpp
/// A mission file (docs/mission-format.md): the problem it flies, start and hover goal,
/// obstacles, floor, duration bounds, bounds and weights of the trajectory optimisation, the
/// kinodynamic planner and its budget, the disturbance settings of a simulation and the stage-weight
/// schedule of the online MPC.
#include <limits>
#include <string>
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/graph/problem.hpp"
#include "tubewalk/planning/kinodynamic.hpp"
#include "tubewalk/planning/obstacles.hpp"
#include "tubewalk/planning/trajectory_optimizer.hpp"

namespace tubewalk::planning {

/// Section `disturbance`: how a simulation of this mission samples d ∈ D.
struct MissionDisturbance {
  std::string mode = "uniform";  ///< "none" | "uniform" | "vertex" (as `tubewalk simulate --disturbance`)
  double scale = 1.0;            ///< fraction of the problem's D, in [0, 1]
  unsigned seed = 1;
};

/// One phase of section `stage_weights`: factors of the design's stage weights L, R.
struct MissionWeightPhase {
  std::string name;
  double start = 0.0;      ///< `from`, s after the start of the flight (the first phase: 0)
  VectorXd state_factor;   ///< n factors in (0, 1] (states not given: 1)
  VectorXd input_factor;   ///< m factors in (0, 1] (inputs not given: 1)
  int line = 0;            ///< line of the phase in the mission file
};

/// Section `stage_weights`: the online MPC's weight schedule (runtime::WeightSchedule; rule:
/// docs/decisions.md 41). Empty phases: the design's weights throughout.
struct MissionStageWeights {
  double ramp = 0.0;       ///< s, smooth blend into each later phase
  std::vector<MissionWeightPhase> phases;
};

/// A change of the hover goal at time `at` (s after the start of the flight): `goal_changes`
/// entries and the events of a `moving_goal` (docs/mission-format.md, issue 18).
struct GoalEvent {
  double at = 0.0;
  double x = 0.0, z = 0.0;  ///< new hover goal (m): position_x, position_z
  int line = 0;             ///< line in the mission file (errors), 0: unknown
};

/// Section `replan`: the online planner's settings for goal changes in flight.
struct MissionReplan {
  double deadline = 0.5;        ///< s, Ipopt budget of one solve (CPU s per phase)
  double latency_margin = 0.2;  ///< s added to the latency estimate for k_s
  bool warm_start = true;
  int max_retries = 3;
  int iterations = 200;         ///< Ipopt iterations per phase
  double min_duration = 1.0;    ///< s, of a new segment
  double max_duration = 0.0;    ///< s; 0: duration.max
  double time_scale = 1.0;      ///< wall s per simulated s of the loop in simulations (1: real time)
};

struct Mission {
  std::string file;                 ///< mission path as given
  std::string name;
  std::string problem_file;         ///< resolved against the mission file's directory
  graph::Problem problem;           ///< loaded problem
  VectorXd start;                   ///< x_0 (n)
  VectorXd goal;                    ///< hover goal (n)
  std::vector<bool> goal_free;      ///< states left free at the end (e.g. iz)
  VectorXd goal_input;              ///< steady-state input at the goal (m)
  int position_x = 0, position_z = 1;  ///< state indices of the x–z plane ("x", "z")
  double floor = -std::numeric_limits<double>::infinity();  ///< z ≥ floor
  std::vector<Obstacle> obstacles;
  double obstacle_margin = 0.0;
  std::vector<Waypoint> waypoints;  ///< positions the first plan passes (not the online replans)
  double min_duration = 1.0, max_duration = 1.0;
  core::Box state_bounds;           ///< n, of the reference (±inf where not given)
  core::Box input_bounds;           ///< m, absolute (default: the problem's input limits)
  VectorXd state_weight, input_weight;
  double time_weight = 0.01;
  bool use_planner = false;         ///< planner.type != none
  KinoOptions planner;
  VectorXd goal_tolerance;          ///< n (inf = free)
  core::Box planner_inputs;         ///< planning input box (m)
  core::Box sampling_bounds;        ///< n (empty: derived)
  OcpOptions optimizer;
  int substeps = 1;                 ///< RK4 sub-steps of the reference map
  std::vector<int> cells;           ///< certified cells when no design is given (empty: all nodes)
  MissionDisturbance disturbance;
  MissionStageWeights stage_weights;
  /// Goal changes during flight, by time: `goal_changes` and the events of `moving_goal` merged.
  std::vector<GoalEvent> goal_events;
  MissionReplan replan;
};

/// Loads and validates a mission file and the problem it names. Every error is an InputError
/// `FILE:LINE: field: value: rule`.
[[nodiscard]] Mission loadMission(const std::string& path);
/// Same from text; `base_dir` resolves the problem path.
[[nodiscard]] Mission parseMission(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace tubewalk::planning
