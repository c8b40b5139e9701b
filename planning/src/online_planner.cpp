#include "tubewalk/planning/online_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>

#include "tubewalk/core/error.hpp"

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace tubewalk::planning {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void pause() { std::this_thread::sleep_for(std::chrono::microseconds(200)); }

/// Samples from `from` on of r as a trajectory at T_s, its positions bent linearly (in the sample
/// index) so that it ends at (gx, gz). Null result (0 samples) when fewer than 2 remain.
Trajectory bentTail(const core::Reference& r, int from, int px, int pz, double gx, double gz, double ts) {
  Trajectory tr;
  tr.step = ts;
  const int n = r.size() - from;
  if (n < 2) return tr;
  const double dx = gx - r.x.back()[px], dz = gz - r.x.back()[pz];
  for (int k = from; k < r.size(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const double s = static_cast<double>(k - from) / static_cast<double>(n - 1);
    VectorXd x = r.x[ku];
    x[px] += s * dx;
    x[pz] += s * dz;
    tr.x.push_back(x);
    tr.u.push_back(r.u[ku]);
  }
  return tr;
}

}  // namespace

void OnlinePlannerOptions::validate() const {
  const auto positive = [](double v, const char* f) {
    if (!std::isfinite(v) || !(v > 0.0)) throw InputError(f, num(v), "must be a finite number > 0 (s)");
  };
  positive(deadline, "replan.deadline");
  if (!std::isfinite(latency_margin) || latency_margin < 0.0)
    throw InputError("replan.latency_margin", num(latency_margin), "must be a finite number >= 0 (s)");
  if (!std::isfinite(first_latency)) throw InputError("replan.first_latency", num(first_latency), "must be finite");
  if (!std::isfinite(seconds_per_sample)) throw InputError("replan.seconds_per_sample", num(seconds_per_sample), "must be finite");
  if (nice < 0 || nice > 19) throw InputError("replan.nice", std::to_string(nice), "must be in [0, 19]");
  if (block < 1 || block > 50) throw InputError("replan.block", std::to_string(block), "must be in [1, 50]");
  if (!std::isfinite(warm_tolerance) || !(warm_tolerance > 0.0))
    throw InputError("replan.warm_tolerance", num(warm_tolerance), "must be > 0");
  if (!std::isfinite(warm_mu_init) || !(warm_mu_init > 0.0))
    throw InputError("replan.warm_mu_init", num(warm_mu_init), "must be > 0");
  if (!std::isfinite(warm_bound_push) || !(warm_bound_push > 0.0))
    throw InputError("replan.warm_bound_push", num(warm_bound_push), "must be > 0");
  if (!std::isfinite(warm_constraint_tolerance) || !(warm_constraint_tolerance > 0.0) || warm_constraint_tolerance > 1e-6)
    throw InputError("replan.warm_constraint_tolerance", num(warm_constraint_tolerance),
                     "must be in (0, 1e-6] (checkReference's tolerance on the reference map)");
  if (max_retries < 0) throw InputError("replan.max_retries", std::to_string(max_retries), "must be >= 0");
  if (optimizer_iterations < 1)
    throw InputError("replan.iterations", std::to_string(optimizer_iterations), "must be >= 1");
  positive(min_duration, "replan.min_duration");
  if (!std::isfinite(max_duration) || max_duration < 0.0)
    throw InputError("replan.max_duration", num(max_duration), "must be 0 (the mission's) or a duration (s)");
}

OnlinePlannerOptions onlinePlannerOptions(const Mission& m) {
  OnlinePlannerOptions o;
  o.deadline = m.replan.deadline;
  o.latency_margin = m.replan.latency_margin;
  o.warm_start = m.replan.warm_start;
  o.max_retries = m.replan.max_retries;
  o.optimizer_iterations = m.replan.iterations;
  o.min_duration = m.replan.min_duration;
  o.max_duration = m.replan.max_duration;
  o.seconds_per_sample = m.problem.discretization.sample_time * m.replan.time_scale;
  return o;
}

std::vector<GoalEvent> movingGoalEvents(double from, double to, double every, double x0, double z0, double x1,
                                        double z1) {
  if (!std::isfinite(from) || !std::isfinite(to) || !(to >= from))
    throw InputError("moving_goal.to", num(to), "must be a time >= from (" + num(from) + " s)");
  if (!std::isfinite(every) || !(every > 0.0)) throw InputError("moving_goal.every", num(every), "must be > 0 (s)");
  const double n = std::ceil((to - from) / every - 1e-9);
  if (!(n <= kMaxMovingGoalSteps))
    throw InputError("moving_goal.every", num(every),
                     "gives " + num(n) + " goal steps from " + num(from) + " s to " + num(to) +
                         " s: at most 10000 (raise every or bring to closer to from)");
  std::vector<GoalEvent> ev;
  const int steps = std::max(1, static_cast<int>(n));
  for (int i = 0; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    ev.push_back({from + s * (to - from), x0 + s * (x1 - x0), z0 + s * (z1 - z0), 0});
  }
  return ev;
}

OnlinePlanner::OnlinePlanner(const Mission& mission, const core::DesignArtifact& design, const core::Reference& flown,
                             core::ReferenceExchange& exchange, std::vector<GoalEvent> events,
                             OnlinePlannerOptions options)
    : mission_(mission),
      design_(design),
      flown_(flown),
      exchange_(exchange),
      events_(std::move(events)),
      options_(std::move(options)),
      map_(design) {
  options_.validate();
  flown_.validate("flown reference");
  for (std::size_t i = 0; i < events_.size(); ++i) {
    const GoalEvent& e = events_[i];
    if (!std::isfinite(e.at) || e.at < 0.0 || (i > 0 && e.at < events_[i - 1].at))
      throw InputError("goal_changes[" + std::to_string(i) + "].at", num(e.at),
                       "must be a time >= 0, not before the previous event", mission_.file, e.line);
  }
  certified_ = certifiedCells(mission_, &design_);
  sample_time_ = design_.sample_time;
  wall_per_sample_ = options_.seconds_per_sample > 0.0 ? options_.seconds_per_sample : sample_time_;
}

OnlinePlanner::~OnlinePlanner() {
  if (thread_.joinable()) {
    exchange_.close();
    thread_.join();
  }
}

void OnlinePlanner::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void OnlinePlanner::join() {
  if (thread_.joinable()) thread_.join();
}

PlanResult OnlinePlanner::solve(const core::Reference& flown, int ks, double gx, double gz,
                                const core::Reference* previous) const {
  ReplanBudget b;
  b.optimizer_iterations = options_.optimizer_iterations;
  b.optimizer_seconds = options_.deadline;
  b.planner_seconds = options_.deadline;
  b.min_duration = options_.min_duration;
  b.max_duration = options_.max_duration;
  b.block = options_.block;
  b.wall_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.deadline));
  Trajectory warm;
  const core::Reference* src = nullptr;
  const int px = mission_.position_x, pz = mission_.position_z;
  if (options_.warm_start) {
    if (previous != nullptr && previous->size() > ks + 1)
      src = previous;
    else if (flown.size() > ks + 1)
      src = &flown;
    if (src != nullptr) warm = bentTail(*src, ks, px, pz, gx, gz, sample_time_);
  }
  if (warm.x.empty())
    return replanAtSample(mission_, &design_, flown, ks, gx, gz, b, nullptr, &certified_);
  if (options_.fixed_duration_warm) {
    // The tail's duration, stretched by the ratio of the distances still to fly (never shrunk):
    // one fixed-duration phase on the T_s grid seeded with the bent tail (no free-time phase).
    const VectorXd& x0 = src->x[static_cast<std::size_t>(ks)];
    const double d_old = std::hypot(src->x.back()[px] - x0[px], src->x.back()[pz] - x0[pz]);
    const double d_new = std::hypot(gx - x0[px], gz - x0[pz]);
    const double max_d = options_.max_duration > 0.0 ? options_.max_duration : mission_.max_duration;
    double T = warm.duration() * std::max(1.0, d_old > 1e-9 ? d_new / d_old : 1.0);
    T = std::clamp(T, std::max(options_.min_duration, sample_time_), std::max(max_d, options_.min_duration));
    // A whole number of shooting intervals of `block` samples (optimizeTrajectory would fall back
    // to the T_s grid otherwise); never beyond the maximum.
    const double step = sample_time_ * std::max(1, options_.block);
    const double Tb = step * std::ceil(T / step - 1e-9);
    T = Tb <= std::max(max_d, options_.min_duration) + 1e-9 ? Tb : sample_time_ * std::ceil(T / sample_time_ - 1e-9);
    ReplanBudget bf = b;
    bf.min_duration = bf.max_duration = T;
    bf.tolerance = options_.warm_tolerance;
    bf.mu_init = options_.warm_mu_init;
    bf.bound_push = options_.warm_bound_push;
    bf.constraint_tolerance = options_.warm_constraint_tolerance;
    PlanResult r = replanAtSample(mission_, &design_, flown, ks, gx, gz, bf, &warm, &certified_);
    if (r.status == PlanStatus::kOk || Clock::now() >= *b.wall_deadline) return r;
  }
  // Free final time until the same deadline.
  return replanAtSample(mission_, &design_, flown, ks, gx, gz, b, &warm, &certified_);
}

void OnlinePlanner::run() {
#if defined(__linux__)
  if (options_.nice > 0) {
    const auto tid = static_cast<id_t>(syscall(SYS_gettid));
    errno = 0;
    const int now = getpriority(PRIO_PROCESS, tid);
    if (errno == 0) (void)setpriority(PRIO_PROCESS, tid, std::min(19, now + options_.nice));
  }
#endif
  records_.clear();
  std::size_t next = 0;
  const double t0 = flown_.t.front();
  while (next < events_.size() && !exchange_.closed()) {
    const long k = exchange_.loopSample();
    const double now = t0 + static_cast<double>(k) * sample_time_;
    std::size_t due = next;
    while (due < events_.size() && events_[due].at <= now + 1e-9) ++due;
    if (due == next) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    for (std::size_t i = next; i + 1 < due; ++i) {  // superseded by a later due event
      ReplanRecord r;
      r.event = events_[i];
      r.event_sample = static_cast<long>(std::ceil((events_[i].at - t0) / sample_time_ - 1e-9));
      r.superseded = true;
      r.message = "superseded by a later goal change before it was taken up";
      records_.push_back(r);
    }
    ReplanRecord rec;
    rec.event = events_[due - 1];
    rec.event_sample = static_cast<long>(std::ceil((rec.event.at - t0) / sample_time_ - 1e-9));
    rec.request_sample = k;
    next = due;
    try {
      handle(rec);
    } catch (const std::exception& e) {  // never into the loop: reported, the old reference flown
      rec.adopted = false;
      rec.message = std::string("planner error: ") + e.what();
    }
    records_.push_back(rec);
  }
}

void OnlinePlanner::handle(ReplanRecord& rec) {
  const auto t_request = Clock::now();
  double estimate = options_.first_latency > 0.0 ? options_.first_latency : options_.deadline + options_.latency_margin;
  if (options_.adaptive_latency && longest_solve_ > 0.0)
    estimate = std::min(options_.deadline, 2.0 * longest_solve_) + options_.latency_margin;
  core::Reference previous;
  for (int attempt = 0; attempt <= options_.max_retries && !exchange_.closed(); ++attempt) {
    const long k_now = exchange_.loopSample();
    const long ks = k_now + static_cast<long>(std::ceil(estimate / wall_per_sample_));
    const auto t_solve = Clock::now();
    const auto t_attempt = t_solve;
    PlanResult res = solve(flown_, static_cast<int>(ks), rec.event.x, rec.event.z, previous.size() > 0 ? &previous : nullptr);
    rec.solve_seconds.push_back(secondsSince(t_solve));
    longest_solve_ = std::max(longest_solve_, rec.solve_seconds.back());
    ++rec.attempts;
    if (options_.after_solve) options_.after_solve(attempt, ks);
    rec.status = res.status;
    rec.message = res.message;
    rec.splice_sample = ks;
    if (res.status != PlanStatus::kOk) return;  // anytime: the flown reference stays the best valid one
    // Hand over: wait for the spare (the previous offer is answered), fill it, offer it.
    core::ReferenceTrack* t = nullptr;
    while ((t = exchange_.writable()) == nullptr) {
      if (exchange_.closed()) return;
      pause();
    }
    const std::string why = core::fillTrack(map_, design_, res.reference, *t);
    if (!why.empty()) {
      rec.status = PlanStatus::kReferenceRefused;
      rec.message = "hand-over refused: " + why;
      return;
    }
    t->splice_sample = ks;
    t->sequence = ++sequence_;
    exchange_.offer();
    core::ReferenceExchange::Answer a;
    while ((a = exchange_.answer()).state == core::ReferenceExchange::State::kOffered) {
      if (exchange_.closed()) {
        // The loop ended before it looked at the offer.
        rec.message = "the flight ended before the loop picked the reference up";
        rec.latency_seconds = secondsSince(t_request);
        return;
      }
      pause();
    }
    rec.answer_sample = a.sample;
    rec.latency_seconds = secondsSince(t_request);
    if (a.state == core::ReferenceExchange::State::kAdopted) {
      rec.adopted = true;
      rec.refusal = core::Refusal::kNone;
      rec.delay_seconds = static_cast<double>(a.sample - rec.event_sample) * sample_time_;
      rec.splice_delay_seconds = static_cast<double>(ks - rec.event_sample) * sample_time_;
      flown_ = std::move(res.reference);
      return;
    }
    rec.refusal = a.refusal;
    if (a.refusal != core::Refusal::kSplicePassed) return;
    // Late: retry with the measured latency of this attempt, warm from this solution.
    estimate = 1.5 * secondsSince(t_attempt) + options_.latency_margin;
    previous = std::move(res.reference);
  }
}

}  // namespace tubewalk::planning
