#pragma once
/// @file simulator.hpp
/// Closed-loop simulation (SPEC §8): at every sample k the controller maps the plant state to an
/// input, the plant applies sat(u) and a disturbance. Logs per sample: t, x, x_ref, u (applied,
/// saturated), u_ref, node, step status, QP iterations, solve time.
#include <string>
#include <vector>

#include "tubewalk/core/types.hpp"
#include "tubewalk/runtime/mpc.hpp"
#include "tubewalk/runtime/plant.hpp"

namespace tubewalk::runtime {

struct SimulationOptions {
  int steps = -1;             ///< samples to simulate; −1: reference length + extra_samples
  int extra_samples = 0;      ///< samples beyond the reference end (reference held), ≥ 0
  VectorXd initial_state;     ///< x(0) (n); empty: x_ref(0)
  VectorXd initial_offset;    ///< added to x(0) (n); empty: none
  long first_sample = 0;      ///< k of the first simulated sample (continuing a flight, e.g. after a replan)
  /// Throws InputError naming the first violated rule.
  void validate(int n) const;
};

struct SimulationLog {
  std::vector<std::string> state_names, input_names;
  std::vector<double> t;
  std::vector<VectorXd> x, x_ref, u, u_ref, disturbance;
  std::vector<int> node;
  std::vector<StepStatus> status;
  std::vector<SolveStatus> qp_status;
  std::vector<int> iterations;
  std::vector<double> solve_seconds;
  /// The QP's first nominal state x̄₀ and input ū₀ (error coordinates: deviations from x_ref, u_ref)
  /// of each sample; NaN where the step used the fallback (no usable QP). The tube of the sample is
  /// x_ref + x̄₀ ⊕ Z_x.
  std::vector<VectorXd> x_nominal, u_nominal;
  VectorXd final_state;       ///< plant state after the last logged sample (where a continuation starts)
  [[nodiscard]] int size() const { return static_cast<int>(t.size()); }
  /// Appends every per-sample entry of `tail` and takes its final state.
  void append(const SimulationLog& tail);
};

/// Statistics of a log (errors with angle states wrapped).
struct SimulationSummary {
  int samples = 0;
  VectorXd max_abs_error;   ///< max_k |x − x_ref| per state (n)
  VectorXd final_error;     ///< x − x_ref at the last sample (n)
  VectorXd u_min, u_max;    ///< applied input range (m)
  int optimal = 0, suboptimal = 0, fallback = 0, invalid = 0;
  int max_iterations = 0;
  double mean_iterations = 0.0;
  double max_solve_seconds = 0.0;
  double mean_solve_seconds = 0.0;
};

/// Appends the step's x̄₀, ū₀ (NaN when the step was not a usable QP) to log.x_nominal, u_nominal.
void appendNominal(SimulationLog& log, const TubeMpc& controller, const StepResult& r);

/// Runs the closed loop from k = options.first_sample. The controller's scheduler provides the
/// reference; x(first_sample) is options.initial_state, else x_ref(first_sample) (+ offset).
[[nodiscard]] SimulationLog simulate(TubeMpc& controller, Plant& plant, const SimulationOptions& options);

[[nodiscard]] SimulationSummary summarize(const SimulationLog& log, const std::vector<bool>& angle_states);

/// CSV with header `t,x_<s>...,x_ref_<s>...,u_<i>...,u_ref_<i>...,node,status,qp_status,iterations,solve_time`
/// (full double precision; status words from toString()).
[[nodiscard]] std::string toCsv(const SimulationLog& log);
/// Writes toCsv(log); throws InputError when the file cannot be written.
void writeLog(const SimulationLog& log, const std::string& path);

}  // namespace tubewalk::runtime
