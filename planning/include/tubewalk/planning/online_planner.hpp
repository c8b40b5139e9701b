#pragma once
/// @file online_planner.hpp
/// Online replanning beside the control loop (issue 18, docs/decisions.md 96–99).
///
/// An OnlinePlanner owns one std::thread. It watches the loop's clock (core::ReferenceExchange::
/// loopSample()); when a goal event is due it plans, on its own thread, a continuation of the
/// reference the loop flies:
///   1. k_s = now + ⌈latency estimate / wall seconds per sample⌉ (the first estimate: the deadline
///      plus a margin, later min(deadline, 2 × the longest solve so far) plus the margin; after a
///      late arrival the measured latency of that attempt × 1.5 plus the margin);
///   2. replanAtSample from x_ref(k_s), u_ref(k_s) of the flown reference to the new hover goal,
///      Ipopt warm-started (option) from the previous solution for the same event, else from the
///      flown tail after k_s bent to the new goal, first with a fixed duration (one phase on
///      shooting intervals of `block` samples, expanded to T_s, with the warm Ipopt settings;
///      decision 110), then with free final time; Ipopt stops at the wall deadline (anytime: the
///      best valid reference by the deadline is the new one when it converged and passed
///      checkReference, otherwise the flown one, which the loop keeps);
///   3. checkReference on the whole spliced reference (inside replanAtSample), core::fillTrack
///      (Jacobians of the design's map), offer through the exchange;
///   4. the loop adopts it if its own rule holds at the sample it picks it up (runtime::Scheduler::
///      admissible: k_s not passed, continuous, edge-valid), else refuses it and flies the old one.
///      A refusal because k_s had passed is retried (max_retries) with the measured latency.
/// Events that fall due while a plan is under way are superseded by the latest one.
/// Ipopt 3.11 is not thread-safe: every solve holds the library's Ipopt mutex, so planners of
/// parallel flights queue (their latency includes the wait, as it would on a shared computer).
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/core/reference_track.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/planner.hpp"

namespace tubewalk::planning {

struct OnlinePlannerOptions {
  /// s of wall time from the start of a solve (waiting for the Ipopt mutex included) until Ipopt
  /// stops (anytime: then the flown reference is the best valid one); also Ipopt's CPU limit.
  double deadline = 0.5;
  double latency_margin = 0.2;    ///< s added to the latency estimate when choosing k_s
  /// After the first solve the estimate is min(deadline, 2 × the longest solve so far) + margin
  /// (a measured-latency model); false: always deadline + margin.
  bool adaptive_latency = true;
  /// s: the latency estimate of the first solve (> 0); ≤ 0: deadline + margin. Lets a test give
  /// Ipopt a deadline it never reaches on a loaded machine while splicing close to now.
  double first_latency = 0.0;
  double seconds_per_sample = 0;  ///< wall seconds per loop sample; ≤ 0: T_s (real time)
  bool warm_start = true;         ///< false: every solve as the mission plans from scratch (cold)
  /// With a warm start: first one fixed-duration solve on the T_s grid (the tail's duration,
  /// stretched by the ratio of the distances to fly, within the duration bounds), then, if it
  /// fails before the deadline, the free-final-time solve.
  bool fixed_duration_warm = true;
  /// Samples per shooting interval of every replan's T_s-grid phase (OcpOptions::block,
  /// decision 110): the NLP has N/block intervals, its solution expanded to T_s and re-checked.
  int block = 4;
  /// Ipopt settings of the fixed-duration warm phase (decision 110): its start is the flown tail,
  /// near the solution, so the barrier starts small and close to the bounds; the optimality
  /// tolerance is loose because only feasibility certifies (constr_viol_tol stays 1e-10 and
  /// checkReference re-verifies the spliced reference). The free-time and cold solves keep the
  /// mission's settings.
  double warm_tolerance = 1e-4;
  double warm_mu_init = 1e-4;
  double warm_bound_push = 1e-6;
  /// Ipopt constr_viol_tol of the warm phase (absolute, the largest shooting defect): 100 times
  /// below checkReference's 1e-6 on the reference map.
  double warm_constraint_tolerance = 1e-8;
  int max_retries = 3;            ///< new splices after a refusal for a passed k_s
  int optimizer_iterations = 200; ///< Ipopt iterations per phase
  /// Nice increment of the planner thread (Linux; 0: unchanged): the loop thread wins the CPU.
  int nice = 10;
  double min_duration = 1.0;      ///< s, duration bounds of a new segment
  double max_duration = 0.0;      ///< s; 0: the mission's max duration
  /// Called on the planner thread after every solve (attempt 0, 1, …, its splice sample k_s),
  /// before the offer; a test hook (e.g. a sleep that makes the planner slow on purpose).
  std::function<void(int attempt, long splice_sample)> after_solve;
  /// Throws InputError naming the first violated rule.
  void validate() const;
};

/// The mission's `replan` section as planner options (seconds_per_sample from its time_scale).
[[nodiscard]] OnlinePlannerOptions onlinePlannerOptions(const Mission& m);

/// What became of one goal event.
struct ReplanRecord {
  GoalEvent event;
  long event_sample = -1;      ///< first loop sample at or after event.at
  long request_sample = -1;    ///< loop sample when the planner took it up
  long splice_sample = -1;     ///< k_s of the last offer
  long answer_sample = -1;     ///< loop sample at which the loop adopted / refused the last offer
  int attempts = 0;            ///< solves
  bool adopted = false;
  bool superseded = false;     ///< a later event fell due before this one was taken up
  core::Refusal refusal = core::Refusal::kNone;  ///< of the last refused offer
  PlanStatus status = PlanStatus::kOk;           ///< of the last solve
  std::string message;
  std::vector<double> solve_seconds;  ///< wall time of every solve
  double latency_seconds = 0.0;       ///< wall time from taking it up to the last answer
  /// Adoption delay (s of flight): answer_sample − event_sample, times T_s (adopted only): from
  /// the goal change until the loop holds the new reference.
  double delay_seconds = 0.0;
  /// Splice delay (s of flight): splice_sample − event_sample, times T_s (adopted only): from the
  /// goal change until the flown reference starts to differ.
  double splice_delay_seconds = 0.0;
};

class OnlinePlanner {
 public:
  /// `flown`: the reference the loop flies at the start (its scheduler's); `exchange` sized with
  /// a capacity for the longest spliced reference (the loop's end). Throws InputError for
  /// invalid options or events not ordered by time. The thread starts in start().
  OnlinePlanner(const Mission& mission, const core::DesignArtifact& design, const core::Reference& flown,
                core::ReferenceExchange& exchange, std::vector<GoalEvent> events, OnlinePlannerOptions options = {});
  ~OnlinePlanner();
  OnlinePlanner(const OnlinePlanner&) = delete;
  OnlinePlanner& operator=(const OnlinePlanner&) = delete;

  void start();
  /// Waits for the thread (it ends when the exchange is closed or every event is handled).
  void join();
  /// Per event, in order (complete after join()).
  [[nodiscard]] const std::vector<ReplanRecord>& records() const noexcept { return records_; }
  /// The reference the planner believes is flown (the last adopted one).
  [[nodiscard]] const core::Reference& flown() const noexcept { return flown_; }

  /// One solve of the plan step (no thread, no exchange): the spliced reference from sample ks of
  /// `flown` to (gx, gz), warm-started as the options say (`previous`: the previous solution).
  /// Used by the thread and by the benchmarks.
  [[nodiscard]] PlanResult solve(const core::Reference& flown, int ks, double gx, double gz,
                                 const core::Reference* previous = nullptr) const;

 private:
  void run();
  void handle(ReplanRecord& rec);

  Mission mission_;
  core::DesignArtifact design_;
  core::Reference flown_;
  core::ReferenceExchange& exchange_;
  std::vector<GoalEvent> events_;
  OnlinePlannerOptions options_;
  std::vector<int> certified_;
  core::DesignMap map_;
  double sample_time_ = 0.04;
  double wall_per_sample_ = 0.04;
  std::uint64_t sequence_ = 0;
  double longest_solve_ = 0.0;      ///< wall s, over the solves so far
  std::vector<ReplanRecord> records_;
  std::thread thread_;
};

/// At most this many steps of a moving goal ((to − from) / every): a user's `to: 4294967296`
/// would otherwise loop over billions of events (found by the session-10 fuzz campaign).
inline constexpr double kMaxMovingGoalSteps = 10000.0;

/// A moving goal as goal events: from time `from` to `to`, every `every` seconds, the goal moves
/// on the straight line from (x0, z0) to (x1, z1) (first event at `from` with (x0, z0), last at
/// `to` with (x1, z1)). Throws InputError for a non-finite or reversed range, every <= 0 or more
/// than kMaxMovingGoalSteps steps.
[[nodiscard]] std::vector<GoalEvent> movingGoalEvents(double from, double to, double every, double x0, double z0,
                                                      double x1, double z1);

}  // namespace tubewalk::planning
