#include "tubewalk/runtime/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::runtime {
namespace {

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// The plant must have the design's state and input sizes.
void checkPlantSize(const Plant& plant, int n, int m) {
  if (plant.stateDim() != n || plant.inputDim() != m)
    throw InputError("plant", std::to_string(plant.stateDim()) + " states, " + std::to_string(plant.inputDim()) + " inputs",
                     "must match the design's " + std::to_string(n) + " states, " + std::to_string(m) + " inputs");
}

/// One sample of the log: time, state, references, applied input, disturbance and step facts.
void appendSample(SimulationLog& log, const Scheduler& s, long k, const VectorXd& x, const VectorXd& u_applied,
                  const VectorXd& d, const StepResult& r) {
  log.t.push_back(s.time(k));
  log.x.push_back(x);
  log.x_ref.push_back(s.xRef(k));
  log.u.push_back(u_applied);
  log.u_ref.push_back(s.uRef(k));
  log.disturbance.push_back(d);
  log.node.push_back(r.node);
  log.status.push_back(r.status);
  log.qp_status.push_back(r.qp_status);
  log.iterations.push_back(r.iterations);
  log.solve_seconds.push_back(r.solve_seconds);
}

}  // namespace

void appendNominal(SimulationLog& log, const TubeMpc& controller, const StepResult& r) {
  const int n = controller.scheduler().stateDim();
  const int m = controller.scheduler().inputDim();
  const bool usable = r.status == StepStatus::kOptimal || r.status == StepStatus::kSuboptimal;
  const auto& sol = controller.solution();
  if (usable && sol.x.size() > 0 && sol.u.size() > 0) {
    log.x_nominal.emplace_back(sol.x[0]);
    log.u_nominal.emplace_back(sol.u[0]);
  } else {
    log.x_nominal.push_back(VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN()));
    log.u_nominal.push_back(VectorXd::Constant(m, std::numeric_limits<double>::quiet_NaN()));
  }
}

void SimulationOptions::validate(int n) const {
  if (first_sample < 0) throw InputError("first_sample", std::to_string(first_sample), "must be >= 0");
  if (steps < -1) throw InputError("steps", std::to_string(steps), "must be >= 0 (or -1 for the reference length)");
  if (extra_samples < 0) throw InputError("extra_samples", std::to_string(extra_samples), "must be >= 0");
  if (initial_state.size() != 0 && initial_state.size() != n)
    throw InputError("initial_state", std::to_string(initial_state.size()) + " entries",
                     "must have n = " + std::to_string(n) + " entries");
  if (initial_offset.size() != 0 && initial_offset.size() != n)
    throw InputError("initial_offset", std::to_string(initial_offset.size()) + " entries",
                     "must have n = " + std::to_string(n) + " entries");
  if ((initial_state.size() != 0 && !initial_state.allFinite()) ||
      (initial_offset.size() != 0 && !initial_offset.allFinite()))
    throw InputError("initial_state", "non-finite", "must be finite");
}

SimulationLog simulate(TubeMpc& controller, Plant& plant, const SimulationOptions& options) {
  const Scheduler& s = controller.scheduler();
  const int n = s.stateDim();
  const int m = s.inputDim();
  options.validate(n);
  checkPlantSize(plant, n, m);
  const int steps = options.steps >= 0 ? options.steps : s.length() + options.extra_samples;

  SimulationLog log;
  log.state_names = s.design().state_names;
  log.input_names = s.design().input_names;
  const auto reserve = [steps](auto& v) { v.reserve(static_cast<std::size_t>(steps)); };
  reserve(log.t), reserve(log.x), reserve(log.x_ref), reserve(log.u), reserve(log.u_ref), reserve(log.disturbance);
  reserve(log.node), reserve(log.status), reserve(log.qp_status), reserve(log.iterations), reserve(log.solve_seconds);
  reserve(log.x_nominal), reserve(log.u_nominal);

  VectorXd x = options.initial_state.size() == n ? options.initial_state : s.xRef(options.first_sample);
  if (options.initial_offset.size() == n) x += options.initial_offset;
  VectorXd u(m), u_applied(m), d(n), x_next(n);
  controller.reset();
  for (long k = options.first_sample; k < options.first_sample + steps; ++k) {
    const StepResult r = controller.step(k, x, u);
    plant.step(x, u, x_next, &u_applied, &d);
    appendSample(log, s, k, x, u_applied, d, r);
    appendNominal(log, controller, r);
    x = x_next;
  }
  log.final_state = x;
  return log;
}

RealtimeThreadScope::RealtimeThreadScope(bool enable) noexcept {
#if defined(__linux__)
  if (!enable) return;
  sched_param old{};
  if (pthread_getschedparam(pthread_self(), &old_policy_, &old) != 0) return;
  old_priority_ = old.sched_priority;
  sched_param p{};
  p.sched_priority = 20;
  active_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
#else
  (void)enable;
#endif
}

RealtimeThreadScope::~RealtimeThreadScope() {
#if defined(__linux__)
  if (!active_) return;
  sched_param old{};
  old.sched_priority = old_priority_;
  (void)pthread_setschedparam(pthread_self(), old_policy_, &old);
#endif
}

void OnlineSimulationOptions::validate(int n) const {
  base.validate(n);
  if (!std::isfinite(time_scale) || !(time_scale > 0.0))
    throw InputError("time_scale", std::to_string(time_scale), "must be a finite number > 0 (wall s per simulated s)");
}

SimulationLog simulateOnline(TubeMpc& controller, Plant& plant, core::ReferenceExchange& exchange,
                             const OnlineSimulationOptions& options, OnlineLoopStats* stats) {
  using Clock = std::chrono::steady_clock;
  const Scheduler& s = controller.scheduler();
  const int n = s.stateDim();
  const int m = s.inputDim();
  options.validate(n);
  checkPlantSize(plant, n, m);
  const SimulationOptions& o = options.base;
  OnlineLoopStats local;
  OnlineLoopStats& st = stats != nullptr ? *stats : local;
  st = OnlineLoopStats{};
  st.answers.reserve(64);
  st.period_seconds = s.sampleTime() * options.time_scale;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(st.period_seconds));

  SimulationLog log;
  log.state_names = s.design().state_names;
  log.input_names = s.design().input_names;
  const auto cap = static_cast<std::size_t>(o.steps >= 0 ? o.steps : s.length() + o.extra_samples) + 4096;
  const auto reserve = [cap](auto& v) { v.reserve(cap); };
  reserve(log.t), reserve(log.x), reserve(log.x_ref), reserve(log.u), reserve(log.u_ref), reserve(log.disturbance);
  reserve(log.node), reserve(log.status), reserve(log.qp_status), reserve(log.iterations), reserve(log.solve_seconds);
  reserve(log.x_nominal), reserve(log.u_nominal);

  VectorXd x = o.initial_state.size() == n ? o.initial_state : s.xRef(o.first_sample);
  if (o.initial_offset.size() == n) x += o.initial_offset;
  VectorXd u(m), u_applied(m), d(n), x_next(n);
  controller.reset();
  exchange.publishSample(o.first_sample);
  const RealtimeThreadScope rt(options.realtime);
  st.realtime = rt.active();
  const auto start = Clock::now();
  for (long k = o.first_sample;; ++k) {
    const long end = o.first_sample + (o.steps >= 0 ? o.steps : s.length() + o.extra_samples);
    if (k >= end) break;
    const auto slot = start + (k - o.first_sample) * period;
    std::this_thread::sleep_until(slot);
    const auto t0 = Clock::now();
    exchange.publishSample(k);
    bool adopted = false;
    const core::Refusal why = controller.pickUp(exchange, k, &adopted);
    const auto t1 = Clock::now();
    if (adopted || why != core::Refusal::kNone) st.answers.push_back({k, adopted, why});
    const StepResult r = controller.step(k, x, u);
    plant.step(x, u, x_next, &u_applied, &d);
    const auto t2 = Clock::now();
    st.max_pickup_seconds = std::max(st.max_pickup_seconds, std::chrono::duration<double>(t1 - t0).count());
    st.max_step_seconds = std::max(st.max_step_seconds, std::chrono::duration<double>(t2 - t0).count());
    if (t2 > slot + period) ++st.missed_deadlines;
    appendSample(log, s, k, x, u_applied, d, r);  // after the deadline check: the log is not the loop's work
    appendNominal(log, controller, r);
    x = x_next;
  }
  exchange.close();
  log.final_state = x;
  return log;
}

void SimulationLog::append(const SimulationLog& tail) {
  const auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(t, tail.t), cat(x, tail.x), cat(x_ref, tail.x_ref), cat(u, tail.u), cat(u_ref, tail.u_ref);
  cat(disturbance, tail.disturbance), cat(node, tail.node), cat(status, tail.status), cat(qp_status, tail.qp_status);
  cat(iterations, tail.iterations), cat(solve_seconds, tail.solve_seconds);
  cat(x_nominal, tail.x_nominal), cat(u_nominal, tail.u_nominal);
  final_state = tail.final_state;
}

SimulationSummary summarize(const SimulationLog& log, const std::vector<bool>& angle_states) {
  SimulationSummary sum;
  sum.samples = log.size();
  if (log.size() == 0) return sum;
  const Index n = log.x[0].size();
  const Index m = log.u[0].size();
  sum.max_abs_error = VectorXd::Zero(n);
  sum.u_min = VectorXd::Constant(m, std::numeric_limits<double>::infinity());
  sum.u_max = VectorXd::Constant(m, -std::numeric_limits<double>::infinity());
  VectorXd e(n);
  long iters = 0;
  double secs = 0.0;
  for (int k = 0; k < log.size(); ++k) {
    const std::size_t s = static_cast<std::size_t>(k);
    core::wrappedError<double>(log.x[s], log.x_ref[s], angle_states, e);
    sum.max_abs_error = sum.max_abs_error.cwiseMax(e.cwiseAbs());
    sum.final_error = e;
    sum.u_min = sum.u_min.cwiseMin(log.u[s]);
    sum.u_max = sum.u_max.cwiseMax(log.u[s]);
    switch (log.status[s]) {
      case StepStatus::kOptimal: ++sum.optimal; break;
      case StepStatus::kSuboptimal: ++sum.suboptimal; break;
      case StepStatus::kFallback: ++sum.fallback; break;
      case StepStatus::kInvalidMeasurement: ++sum.invalid; break;
    }
    sum.max_iterations = std::max(sum.max_iterations, log.iterations[s]);
    iters += log.iterations[s];
    sum.max_solve_seconds = std::max(sum.max_solve_seconds, log.solve_seconds[s]);
    secs += log.solve_seconds[s];
  }
  sum.mean_iterations = static_cast<double>(iters) / log.size();
  sum.mean_solve_seconds = secs / log.size();
  return sum;
}

std::string toCsv(const SimulationLog& log) {
  std::ostringstream o;
  o << "t";
  for (const auto& s : log.state_names) o << ",x_" << s;
  for (const auto& s : log.state_names) o << ",x_ref_" << s;
  for (const auto& s : log.input_names) o << ",u_" << s;
  for (const auto& s : log.input_names) o << ",u_ref_" << s;
  o << ",node,status,qp_status,iterations,solve_time";
  const bool nominal = log.x_nominal.size() == log.t.size() && log.u_nominal.size() == log.t.size();
  if (nominal) {  // x̄₀, ū₀ of the QP (deviations from x_ref, u_ref)
    for (const auto& s : log.state_names) o << ",xbar0_" << s;
    for (const auto& s : log.input_names) o << ",ubar0_" << s;
  }
  o << "\n";
  for (int k = 0; k < log.size(); ++k) {
    const std::size_t s = static_cast<std::size_t>(k);
    o << fmt(log.t[s]);
    for (Index i = 0; i < log.x[s].size(); ++i) o << ',' << fmt(log.x[s][i]);
    for (Index i = 0; i < log.x_ref[s].size(); ++i) o << ',' << fmt(log.x_ref[s][i]);
    for (Index i = 0; i < log.u[s].size(); ++i) o << ',' << fmt(log.u[s][i]);
    for (Index i = 0; i < log.u_ref[s].size(); ++i) o << ',' << fmt(log.u_ref[s][i]);
    o << ',' << log.node[s] << ',' << toString(log.status[s]) << ',' << toString(log.qp_status[s]) << ','
      << log.iterations[s] << ',' << fmt(log.solve_seconds[s]);
    if (nominal) {
      for (Index i = 0; i < log.x_nominal[s].size(); ++i) o << ',' << fmt(log.x_nominal[s][i]);
      for (Index i = 0; i < log.u_nominal[s].size(); ++i) o << ',' << fmt(log.u_nominal[s][i]);
    }
    o << '\n';
  }
  return o.str();
}

void writeLog(const SimulationLog& log, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError("output", path, "cannot open the log file for writing");
  f << toCsv(log);
  if (!f) throw InputError("output", path, "writing the log file failed");
}

}  // namespace tubewalk::runtime
