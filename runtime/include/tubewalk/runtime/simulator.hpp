#pragma once
/// @file simulator.hpp
/// Closed-loop simulation (SPEC §8): at every sample k the controller maps the plant state to an
/// input, the plant applies sat(u) and a disturbance. Logs per sample: t, x, x_ref, u (applied,
/// saturated), u_ref, node, step status, QP iterations, solve time.
#include <string>
#include <vector>

#include "tubewalk/core/reference_track.hpp"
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

/// Closed loop beside an online planner (issue 18): the loop runs in wall time, sample k at
/// start + (k − first_sample)·T_s·time_scale (it sleeps to its next slot and never waits for
/// anything else), publishes k on `exchange` and, before each step, picks up an offered
/// reference (TubeMpc::pickUp). A planner thread that is slow in wall time is late in simulated
/// time by the same factor: latency is modelled, not skipped. The flight lasts options.steps
/// samples, or (steps −1) until the reference flown at the time, plus extra_samples, has been
/// flown. Closes the exchange at the end.
struct OnlineSimulationOptions {
  SimulationOptions base;
  double time_scale = 1.0;    ///< wall seconds per simulated second, > 0 (1: real time)
  bool realtime = true;       ///< run the loop thread SCHED_FIFO when allowed (RealtimeThreadScope)
  void validate(int n) const;
};

/// Raises the calling thread to SCHED_FIFO (priority 20) for its lifetime when the OS allows it
/// (Linux with CAP_SYS_NICE), so that the loop wakes on time beside planner threads and other
/// load; restores the thread's policy when it ends. active() says whether it took effect.
class RealtimeThreadScope {
 public:
  explicit RealtimeThreadScope(bool enable = true) noexcept;
  ~RealtimeThreadScope();
  RealtimeThreadScope(const RealtimeThreadScope&) = delete;
  RealtimeThreadScope& operator=(const RealtimeThreadScope&) = delete;
  [[nodiscard]] bool active() const noexcept { return active_; }

 private:
  bool active_ = false;
  int old_policy_ = 0;
  int old_priority_ = 0;
};

/// One answer of the loop to an offered reference.
struct AdoptionEvent {
  long sample = -1;
  bool adopted = false;
  core::Refusal refusal = core::Refusal::kNone;
};

struct OnlineLoopStats {
  std::vector<AdoptionEvent> answers;
  int missed_deadlines = 0;       ///< samples whose step ended after the end of their wall slot
  double max_step_seconds = 0.0;  ///< wall time of pick-up + step + plant, max over samples
  double max_pickup_seconds = 0.0;///< wall time of the pick-up alone
  double period_seconds = 0.0;    ///< T_s·time_scale
  bool realtime = false;          ///< the loop thread ran SCHED_FIFO
};

[[nodiscard]] SimulationLog simulateOnline(TubeMpc& controller, Plant& plant, core::ReferenceExchange& exchange,
                                           const OnlineSimulationOptions& options, OnlineLoopStats* stats = nullptr);

[[nodiscard]] SimulationSummary summarize(const SimulationLog& log, const std::vector<bool>& angle_states);

/// CSV with header `t,x_<s>...,x_ref_<s>...,u_<i>...,u_ref_<i>...,node,status,qp_status,iterations,solve_time`
/// (full double precision; status words from toString()).
[[nodiscard]] std::string toCsv(const SimulationLog& log);
/// Writes toCsv(log); throws InputError when the file cannot be written.
void writeLog(const SimulationLog& log, const std::string& path);

}  // namespace tubewalk::runtime
