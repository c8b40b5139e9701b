#pragma once
/// @file mission_run.hpp
/// The main job a user runs (issue 7): problem + mission in, a certified design, a plan, closed-
/// loop flights, a report and plots out. Shared by `tubewalk mission`, `tubewalk montecarlo` and
/// the horizon study.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/online_planner.hpp"
#include "tubewalk/runtime/plant.hpp"
#include "tubewalk/runtime/scheduler.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk::missions {

/// A mission with its certified design and its planned reference.
struct PreparedMission {
  planning::Mission mission;
  core::DesignArtifact design;
  core::Reference reference;
  std::string design_origin;   ///< "designed" or "reused FILE"
  double design_seconds = 0.0;
  double plan_seconds = 0.0;
  std::string design_summary;  ///< table printed by the design step (empty when reused)
};

struct PrepareOptions {
  std::string mission_path;
  std::string design_path;      ///< reuse this DESIGN.json when its problem hash matches
  std::string cache_dir;        ///< reuse CACHE/design.json when its hash matches (may be empty)
  std::string cache_name;       ///< cache_dir as messages name it (the --out target while the
                                ///< command writes into its temporary directory); empty: cache_dir
  bool write_outputs = true;    ///< write cache_dir/design.json and reference.csv
  bool no_sets = false;         ///< design without tube sets: the flight uses the untightened
                                ///< constraints and is reported as not certified
  std::function<void(const std::string&)> progress;  ///< stage messages
};

/// Loads the mission, designs (or reuses) and plans. Returns the CLI exit code: 0 ok, 3 when the
/// design is not certified or no plan is found (reason in `why`). Throws InputError on bad input.
int prepareMission(const PrepareOptions& options, PreparedMission& out, std::string* why);

/// One closed-loop flight of a prepared mission.
struct FlightConfig {
  VectorXd initial_error;       ///< Δx(0) (n); empty: 0
  runtime::DisturbanceMode disturbance = runtime::DisturbanceMode::kUniform;
  double disturbance_scale = 1.0;   ///< fraction of the problem's D
  std::uint64_t seed = 1;
  int extra_samples = 50;       ///< samples after the end of the reference (held at hover)
  int plant_substeps = 10;
  std::optional<bool> plant_coriolis;  ///< override the plant model's coriolis option
};

/// What one flight did (angle errors wrapped).
struct FlightStats {
  int samples = 0;
  VectorXd max_abs_error;   ///< per state
  VectorXd final_error;     ///< per state, at the last sample
  VectorXd max_abs_rpi_error;  ///< max |Δx − x̄*_0| per state (tube error)
  int state_violations = 0; ///< samples with |Δx_i| > ΔX_i for some i (tolerance 1e-9)
  int input_violations = 0; ///< samples whose command left U (saturation acted, tolerance 1e-9)
  int tube_exits = 0;       ///< samples with Δx − x̄*_0 ∉ Z_x (tolerance 1e-7), usable QPs only
  int optimal = 0, suboptimal = 0, fallback = 0, invalid = 0;
  int iterations_max = 0;
  /// The QP acting: samples whose nominal start x̄*_0 ≠ 0 (|x̄*_0|∞ > 1e-9, usable QPs) and
  /// max |x̄*_0| per state. Both stay 0 when every error lies in Z_x (the auxiliary law alone).
  int nominal_moved = 0;
  VectorXd max_abs_nominal_start;
  double cost = 0.0;        ///< Σ Δxᵀ L_σ Δx + Δuᵀ R_σ Δu over the flight
  std::vector<double> solve_us;
  // Online replanning (missions with goal changes, issue 18): the loop ran in wall time
  // (replan.time_scale) beside an OnlinePlanner thread.
  bool online = false;
  std::vector<planning::ReplanRecord> replans;  ///< one per goal event
  int missed_deadlines = 0;      ///< samples whose step ended after its wall slot
  double max_step_seconds = 0.0; ///< wall time of pick-up + step, max
  double max_pickup_seconds = 0.0;
  int offers_refused = 0;        ///< offers the loop refused (late or not a continuation)
  bool realtime = false;         ///< the loop thread ran SCHED_FIFO (runtime::RealtimeThreadScope)
  [[nodiscard]] int unusable() const { return fallback + invalid; }
};

/// Flies the reference with `design` (which may differ from prepared.design, e.g. another
/// horizon or penalty). Fills `log` when given.
[[nodiscard]] FlightStats fly(const PreparedMission& prepared, const core::DesignArtifact& design,
                              const FlightConfig& config, runtime::SimulationLog* log = nullptr);

/// The mission's `stage_weights` as the runtime's weight schedule (empty without phases).
[[nodiscard]] runtime::WeightSchedule weightSchedule(const planning::Mission& m);

/// ΔX half-widths (the guaranteed bound of |Δx|) of the mission's problem.
[[nodiscard]] VectorXd stateErrorBound(const PreparedMission& p);
/// Half-widths of the bounding box of Z_x (empty when the design has no sets).
[[nodiscard]] VectorXd rpiHalfWidths(const core::DesignArtifact& d);

/// Random initial error inside the admissible set Z_x ⊕ (X_f(σ(0)) ∩ ΔX₋) (rejection sampling).
/// Without sets: uniform in 10 % of ΔX.
[[nodiscard]] VectorXd sampleAdmissibleError(const PreparedMission& p, std::uint64_t seed);

/// JSON object of the replanning figures of one flight (records, missed deadlines, delays).
[[nodiscard]] std::string replanningJson(const FlightStats& st);

/// `tubewalk mission`: everything of issue 7 item 1. Returns the exit code.
struct MissionCommandOptions {
  std::string mission_path;
  std::string out_dir;
  std::string design_path;
  bool plots = true;
  bool quiet = false;
  bool no_sets = false;     ///< see PrepareOptions::no_sets
  int extra_samples = 50;
  std::uint64_t seed = 0;   ///< 0: the mission's disturbance seed
  /// Stage messages ("[1/5] design: ..."); set, they go here instead of `err` (quiet or not).
  std::function<void(const std::string&)> progress;
};
int runMissionCommand(const MissionCommandOptions& o, std::ostream& out, std::ostream& err);

/// `tubewalk montecarlo`.
struct MonteCarloOptions {
  std::string mission_path;
  std::string out_dir;
  std::string design_path;
  int runs = 100;
  std::uint64_t seed = 1;
  int threads = 0;          ///< 0: all cores
  int extra_samples = 50;
  bool plots = true;
  bool quiet = false;
  bool no_sets = false;     ///< see PrepareOptions::no_sets
  /// Stage messages and "flights DONE/TOTAL"; set, they replace the progress lines and bar on `err`.
  std::function<void(const std::string&)> progress;
};
int runMonteCarloCommand(const MonteCarloOptions& o, std::ostream& out, std::ostream& err);

/// Aggregate of many flights.
struct MonteCarloStats {
  int runs = 0;
  int runs_with_state_violation = 0, runs_with_input_violation = 0, runs_with_tube_exit = 0;
  int runs_with_fallback = 0;
  long state_violations = 0, input_violations = 0, tube_exits = 0, fallback = 0, unusable = 0, samples = 0;
  VectorXd max_abs_error;   ///< over all runs
  VectorXd mean_max_abs_error;
  double mean_cost = 0.0, max_final_error_ratio = 0.0;
  int converged = 0;        ///< runs whose final |Δx_i| ≤ 5 % of ΔX_i for all i
  int iterations_max = 0;
  long nominal_moved = 0;          ///< samples with x̄*_0 ≠ 0, all runs
  int runs_with_nominal_moved = 0;
  VectorXd max_abs_nominal_start;  ///< per state, over all runs
  double solve_us_median = 0.0;
  // Online replanning (missions with goal changes).
  bool online = false;
  int goal_events = 0, adopted = 0, not_adopted = 0, superseded = 0, offers_refused = 0, retries = 0;
  long missed_deadlines = 0;
  double max_step_seconds = 0.0;
  std::vector<double> delays, splice_delays, solve_seconds;  ///< every adopted event's / every solve
};
/// Flies `runs` flights in parallel (seed s + r, uniform and vertex-switching disturbances
/// alternating, random admissible initial errors). `per_run` receives every run's stats.
[[nodiscard]] MonteCarloStats monteCarlo(const PreparedMission& p, const core::DesignArtifact& design, int runs,
                                         std::uint64_t seed, int extra_samples, int threads,
                                         std::vector<FlightStats>* per_run = nullptr,
                                         const std::function<void(int, int)>& progress = {});

/// True when the YAML file at `path` has top-level `type: horizon` (false when unreadable).
[[nodiscard]] bool isHorizonStudy(const std::string& path);
/// Reads and validates a horizon study as runHorizonStudy does, then the mission it flies
/// (planning::loadMission), and runs nothing (`tubewalk check`, decision 115). Returns the
/// mission's path; InputError names file, line, field, value and rule.
[[nodiscard]] std::string checkHorizonStudy(const std::string& path);

/// Horizon study (examples/studies/horizon.yaml, `type: horizon`). `quick` (ctest): first and last
/// horizon, 2 flights each. `no_sets`: design without tube sets and fly with the untightened
/// constraints (PrepareOptions::no_sets), stated in the table's header. `progress` (optional)
/// receives the stage messages and "flights DONE/TOTAL ..." instead of `err`. Returns the exit code.
int runHorizonStudy(const std::string& study_path, const std::string& out_dir, bool quiet, bool quick, std::ostream& out,
                    std::ostream& err, bool no_sets = false,
                    const std::function<void(const std::string&)>& progress = {});

}  // namespace tubewalk::missions
