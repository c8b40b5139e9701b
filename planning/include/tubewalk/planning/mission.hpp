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
};

/// Loads and validates a mission file and the problem it names. Every error is an InputError
/// `FILE:LINE: field: value: rule`.
[[nodiscard]] Mission loadMission(const std::string& path);
/// Same from text; `base_dir` resolves the problem path.
[[nodiscard]] Mission parseMission(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace tubewalk::planning
