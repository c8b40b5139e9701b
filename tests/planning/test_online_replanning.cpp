// Online replanning beside the loop (issue 18, acceptance): the planner runs on its own thread in
// wall time while the loop flies at T_s scaled to wall time. Made slow on purpose (a sleep in its
// after-solve callback that lasts until the loop has passed the planned splice sample), its first
// plan arrives late and is refused; the loop never waited for it (it advanced past the splice
// sample while the planner slept), and the retried plan is adopted later, continuously (x_ref and
// u_ref of the flown log obey the RK4 reference map across the splice).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <utility>
#include <fstream>
#include <sstream>
#include <cstdio>
#include <thread>

#include "drone_fixture.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/reference_track.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/online_planner.hpp"
#include "tubewalk/planning/planner.hpp"
#include "tubewalk/runtime/mpc.hpp"
#include "tubewalk/runtime/plant.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk::test {
namespace {

const std::string kMissions = std::string(TUBEWALK_SOURCE_DIR) + "/examples/missions/";

/// max_k ‖f(x_ref(k), u_ref(k)) − x_ref(k+1)‖_∞ over a flown log (RK4 of the mission's map).
double referenceMapResidual(const planning::Mission& m, const runtime::SimulationLog& log) {
  const core::DiscreteModel f(m.problem.model, core::Discretization{core::DiscretizationMethod::kRk4, m.substeps,
                                                                     m.problem.discretization.sample_time});
  double worst = 0.0;
  for (int k = 0; k + 1 < log.size(); ++k)
    worst = std::max(worst, (f.step(log.x_ref[k], log.u_ref[k]) - log.x_ref[k + 1]).lpNorm<Eigen::Infinity>());
  return worst;
}

struct Flight {
  runtime::SimulationLog log;
  runtime::OnlineLoopStats loop;
  std::vector<planning::ReplanRecord> records;
};

Flight fly(const planning::Mission& m, const core::DesignArtifact& d, const core::Reference& ref,
           std::vector<planning::GoalEvent> events, planning::OnlinePlannerOptions po, double time_scale) {
  runtime::TubeMpcOptions mo;
  mo.input_limits = m.problem.bounds.input_limits;
  runtime::TubeMpc mpc(runtime::Scheduler(d, ref), mo);
  runtime::PlantOptions pl;
  runtime::Plant plant(m.problem.model, d.sample_time, pl);
  core::ReferenceExchange ex(6, 2, 4000);
  po.seconds_per_sample = d.sample_time * time_scale;
  planning::OnlinePlanner planner(m, d, ref, ex, std::move(events), po);
  runtime::OnlineSimulationOptions so;
  so.time_scale = time_scale;
  so.base.extra_samples = 25;
  Flight f;
  planner.start();
  f.log = runtime::simulateOnline(mpc, plant, ex, so, &f.loop);
  planner.join();
  f.records = planner.records();
  return f;
}

/// The forward mission planned offline against a one-node LQR design: the flown reference of the
/// tests below.
struct PlannedForward {
  planning::Mission m;
  core::DesignArtifact d;
  planning::PlanResult plan;
};

PlannedForward planForward() {
  PlannedForward f{planning::loadMission(kMissions + "crazyflie_forward.yaml"), lqrArtifact(1), {}};
  f.d.problem_hash = f.m.problem.hash;
  f.d.problem_file = f.m.problem_file;
  f.plan = planning::planMission(f.m, &f.d);
  return f;
}

TEST(OnlineReplanning, SlowPlannerIsAdoptedLateAndContinuouslyWhileTheLoopKeepsGoing) {
  PlannedForward pf = planForward();
  const planning::Mission& m = pf.m;
  core::DesignArtifact& d = pf.d;
  const planning::PlanResult& plan = pf.plan;
  ASSERT_EQ(plan.status, planning::PlanStatus::kOk) << plan.message;

  planning::OnlinePlannerOptions po;
  // No wall-time outcome: Ipopt's deadline is never reached (60 s), the first splice is planned
  // 1.05 s of wall time ahead; whatever the machine's load, the sleep makes that plan late.
  po.deadline = 60.0;
  po.first_latency = 1.05;
  po.latency_margin = 0.05;
  po.adaptive_latency = false;
  po.min_duration = 2.0;
  // The slow planner: after its first solve it sleeps until the loop is 5 samples past the splice
  // sample it planned for (bounded at 120 s of wall time).
  long first_ks = -1, loop_after_sleep = -1;
  bool sleep_timed_out = false;
  std::atomic<long> clock{-1};
  po.after_solve = [&](int attempt, long ks) {
    if (attempt != 0) return;
    first_ks = ks;
    const auto t0 = std::chrono::steady_clock::now();
    while (clock.load() < first_ks + 5) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120)) {
        sleep_timed_out = true;
        break;
      }
    }
    loop_after_sleep = clock.load();
  };
  // The loop's clock as the sleeping callback sees it (a probe thread copies the exchange's).
  runtime::TubeMpcOptions mo;
  mo.input_limits = m.problem.bounds.input_limits;
  runtime::TubeMpc mpc(runtime::Scheduler(d, plan.reference), mo);
  runtime::PlantOptions pl;
  runtime::Plant plant(m.problem.model, d.sample_time, pl);
  core::ReferenceExchange ex(6, 2, 4000);
  const double scale = 0.25;
  po.seconds_per_sample = d.sample_time * scale;
  const auto probe = [&] {
    while (!ex.closed()) {
      clock.store(ex.loopSample());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  const std::vector<planning::GoalEvent> events{{1.0, 0.6, 0.0, 0}};
  const long event_sample = 25;
  planning::OnlinePlanner planner(m, d, plan.reference, ex, events, po);
  runtime::OnlineSimulationOptions so;
  so.time_scale = scale;
  so.base.extra_samples = 25;
  runtime::OnlineLoopStats loop;
  std::thread probe_thread(probe);
  planner.start();
  const runtime::SimulationLog log = runtime::simulateOnline(mpc, plant, ex, so, &loop);
  planner.join();
  probe_thread.join();
  const auto& rec = planner.records();

  ASSERT_EQ(rec.size(), 1u);
  const planning::ReplanRecord& r = rec[0];
  EXPECT_FALSE(sleep_timed_out) << "the loop did not advance while the planner slept";
  EXPECT_GE(loop_after_sleep, first_ks + 5) << "the loop kept going while the planner was stuck";
  ASSERT_EQ(loop.answers.size(), 2u);
  EXPECT_FALSE(loop.answers[0].adopted);
  EXPECT_EQ(loop.answers[0].refusal, core::Refusal::kSplicePassed) << "the late plan is refused";
  EXPECT_TRUE(loop.answers[1].adopted);
  EXPECT_TRUE(r.adopted) << r.message;
  EXPECT_EQ(r.attempts, 2);
  EXPECT_GT(r.answer_sample, first_ks + 5) << "adopted late";
  EXPECT_LE(r.answer_sample, r.splice_sample) << "adopted at or before its splice sample";
  // Continuous: the flown x_ref, u_ref obey the reference map across both the splice and the hold.
  EXPECT_LE(referenceMapResidual(m, log), 1e-6);
  EXPECT_NEAR(log.x_ref.back()[0], 0.6, 1e-6) << "the new goal is flown";
  EXPECT_EQ(log.size(), mpc.scheduler().length() + 25) << "every sample was flown";
  for (int k = 0; k < log.size(); ++k) ASSERT_NE(log.status[k], runtime::StepStatus::kInvalidMeasurement) << k;
  std::printf("slow planner: event at sample %ld, first k_s %ld, loop at %ld after the sleep, adopted at sample %ld "
              "(k_s %ld), delay %.2f s of flight, latency %.2f s wall, solves %.3f + %.3f s; loop: %d missed deadlines "
              "of %.1f ms, max step %.2f ms, max pick-up %.1f us\n",
              event_sample, first_ks, loop_after_sleep, r.answer_sample, r.splice_sample, r.delay_seconds,
              r.latency_seconds, r.solve_seconds[0], r.solve_seconds.size() > 1 ? r.solve_seconds[1] : 0.0,
              loop.missed_deadlines, 1e3 * loop.period_seconds, 1e3 * loop.max_step_seconds, 1e6 * loop.max_pickup_seconds);
}

TEST(OnlineReplanning, GoalChangesAreAdoptedAtTheirSpliceAndAnInvalidGoalKeepsTheFlownReference) {
  PlannedForward pf = planForward();
  const planning::Mission& m = pf.m;
  core::DesignArtifact& d = pf.d;
  const planning::PlanResult& plan = pf.plan;
  ASSERT_EQ(plan.status, planning::PlanStatus::kOk) << plan.message;
  planning::OnlinePlannerOptions po;
  po.deadline = 60.0;      // never reached: adoption must not depend on the machine's load
  po.first_latency = 1.0;  // a late plan is retried (max_retries), not lost
  po.min_duration = 2.0;
  // 0.6 at 1 s, then an altitude goal that is no hover steady state (refused by the planner), then 0.8.
  const Flight f = fly(m, d, plan.reference, {{1.0, 0.6, 0.0, 0}, {8.0, 0.7, 0.3, 0}, {9.0, 0.8, 0.0, 0}}, po, 0.25);
  ASSERT_EQ(f.records.size(), 3u);
  EXPECT_TRUE(f.records[0].adopted) << f.records[0].message;
  EXPECT_EQ(f.records[0].answer_sample <= f.records[0].splice_sample, true);
  EXPECT_FALSE(f.records[1].adopted);
  EXPECT_NE(f.records[1].message.find("hover steady state"), std::string::npos) << f.records[1].message;
  EXPECT_TRUE(f.records[2].adopted) << f.records[2].message;
  EXPECT_LE(referenceMapResidual(m, f.log), 1e-6);
  EXPECT_NEAR(f.log.x_ref.back()[0], 0.8, 1e-6);
  // The online loop's rows carry x̄₀, ū₀ of the QP like the offline loop's (the CSV columns).
  ASSERT_EQ(f.log.x_nominal.size(), f.log.t.size());
  ASSERT_EQ(f.log.u_nominal.size(), f.log.t.size());
  int usable = 0;
  for (int k = 0; k < f.log.size(); ++k) {
    if (f.log.status[k] != runtime::StepStatus::kOptimal) continue;
    ++usable;
    EXPECT_TRUE(f.log.x_nominal[k].allFinite() && f.log.u_nominal[k].allFinite()) << k;
    EXPECT_EQ(f.log.x_nominal[k].size(), 6);
    EXPECT_EQ(f.log.u_nominal[k].size(), 2);
  }
  EXPECT_GT(usable, 0);
  const std::string csv = runtime::toCsv(f.log);
  EXPECT_NE(csv.substr(0, csv.find('\n')).find(",xbar0_x,xbar0_z,xbar0_theta,xbar0_v_f,xbar0_v_u,xbar0_iz,ubar0_T,ubar0_omega"),
            std::string::npos);
  for (const auto& r : f.records)
    std::printf("event at %.2f s to (%.2f, %.2f): %s, attempts %d, k_s %ld, answered at %ld, delay %.2f s, solve %.3f s\n",
                r.event.at, r.event.x, r.event.z, r.adopted ? "adopted" : "not adopted", r.attempts, r.splice_sample,
                r.answer_sample, r.delay_seconds, r.solve_seconds.empty() ? 0.0 : r.solve_seconds[0]);
}

TEST(OnlineReplanning, WarmReplansOnBlocksPassAnIndependentCheckAndHoldTheFlownPrefix) {
  // The online planner's replan (decision 110: shooting intervals of 4 samples, the warm phase's
  // Ipopt settings) gives a spliced reference that checkReference accepts on its own (called
  // here, not only inside the planner), whose samples up to k_s are the flown ones bit for bit,
  // whose new segment holds its input over every block of 4 samples and ends at the new goal.
  PlannedForward pf = planForward();
  const planning::Mission& m = pf.m;
  core::DesignArtifact& d = pf.d;
  const planning::PlanResult& plan = pf.plan;
  ASSERT_EQ(plan.status, planning::PlanStatus::kOk) << plan.message;
  const std::vector<int> certified = planning::certifiedCells(m, &d);
  core::ReferenceExchange ex(6, 2, 4000);
  for (const int block : {4, 1}) {
    planning::OnlinePlannerOptions po;
    po.deadline = 60.0;  // never reached: the outcome must not depend on the machine's load
    po.min_duration = 2.0;
    po.block = block;
    const planning::OnlinePlanner planner(m, d, plan.reference, ex, {}, po);
    for (const auto& [at, gx] : std::vector<std::pair<double, double>>{{2.0, 0.6}, {6.0, 0.5}, {10.0, 0.85}}) {
      const int ks = static_cast<int>(std::lround(at / d.sample_time));
      const planning::PlanResult r = planner.solve(plan.reference, ks, gx, 0.0);
      ASSERT_EQ(r.status, planning::PlanStatus::kOk) << r.message;
      const planning::ReferenceCheck ck = planning::checkReference(m, certified, r.reference);
      EXPECT_TRUE(ck.ok) << ck.message;
      EXPECT_LE(ck.max_dynamics_residual, 1e-6);
      const core::Reference& ref = r.reference;
      for (int k = 0; k <= ks; ++k) {
        ASSERT_EQ(ref.x[k], plan.reference.x[k]) << k;
        ASSERT_EQ(ref.u[k], plan.reference.u[k]) << k;
      }
      EXPECT_NEAR(ref.x.back()[m.position_x], gx, 1e-6);
      if (block == 4) {
        EXPECT_NE(r.message.find("intervals of 4 T_s"), std::string::npos) << r.message;
        EXPECT_EQ((ref.size() - 1 - ks) % 4, 0);
        for (int k = ks; k + 1 < ref.size(); ++k) EXPECT_EQ(ref.u[k], ref.u[ks + 4 * ((k - ks) / 4)]) << k;
      } else {
        EXPECT_NE(r.message.find("T_s grid"), std::string::npos) << r.message;
      }
      std::printf("block %d: replan at %.0f s to %.2f m: %d Ipopt iterations, %d samples, residual %.2e\n", block, at,
                  gx, r.ocp.iterations, ref.size(), ck.max_dynamics_residual);
    }
  }
}

std::string forwardText() {
  std::ifstream f(kMissions + "crazyflie_forward.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

planning::Mission parse(const std::string& extra) {
  return planning::parseMission(forwardText() + extra, "m.yaml", kMissions);
}

/// The InputError message of parsing `extra`, "" when it parses.
std::string parseError(const std::string& extra) {
  try {
    (void)parse(extra);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OnlineReplanning, MissionFileGoalChangesMovingGoalAndReplanSection) {
  const planning::Mission m = parse(
      "goal_changes:\n  - {at: 4.0, goal: {x: 0.6}}\n  - {at: 12.0, goal: {x: 0.9, z: 0.0}}\n"
      "moving_goal: {from: 5.0, to: 9.0, every: 2.0, end: {x: 0.5}}\n"
      "replan: {deadline: 1.5, latency_margin: 0.1, warm_start: false, min_duration: 2.0, time_scale: 0.5}\n");
  // Merged by time: 4 (0.6), 5 (1.0), 7 (0.75), 9 (0.5), 12 (0.9).
  ASSERT_EQ(m.goal_events.size(), 5u);
  const double at[] = {4.0, 5.0, 7.0, 9.0, 12.0}, x[] = {0.6, 1.0, 0.75, 0.5, 0.9};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(m.goal_events[i].at, at[i]) << i;
    EXPECT_DOUBLE_EQ(m.goal_events[i].x, x[i]) << i;
    EXPECT_DOUBLE_EQ(m.goal_events[i].z, 0.0) << i;
  }
  EXPECT_EQ(m.goal_events[0].line, 27);  // the forward file has 25 lines
  EXPECT_DOUBLE_EQ(m.replan.deadline, 1.5);
  EXPECT_FALSE(m.replan.warm_start);
  EXPECT_DOUBLE_EQ(m.replan.time_scale, 0.5);
  const planning::OnlinePlannerOptions o = planning::onlinePlannerOptions(m);
  EXPECT_DOUBLE_EQ(o.seconds_per_sample, 0.02);
  EXPECT_DOUBLE_EQ(o.latency_margin, 0.1);
  EXPECT_TRUE(parse("").goal_events.empty());
}

TEST(OnlineReplanning, MissionFileRefusesBadGoalChangesWithLineAndRule) {
  const std::string not_hover = parseError("goal_changes:\n  - {at: 4.0, goal: {x: 0.6, z: 0.3}}\n");
  EXPECT_NE(not_hover.find("m.yaml:27"), std::string::npos) << not_hover;
  EXPECT_NE(not_hover.find("hover steady state"), std::string::npos) << not_hover;
  const std::string order = parseError("goal_changes:\n  - {at: 4.0, goal: {x: 0.6}}\n  - {at: 3.0, goal: {x: 0.7}}\n");
  EXPECT_NE(order.find("goal_changes[1].at"), std::string::npos) << order;
  EXPECT_NE(order.find("by time"), std::string::npos) << order;
  const std::string key = parseError("goal_changes:\n  - {at: 4.0, goal: {theta: 0.1}}\n");
  EXPECT_NE(key.find("unknown key"), std::string::npos) << key;
  EXPECT_NE(parseError("moving_goal: {from: 5.0, to: 4.0, every: 1.0, end: {x: 0.5}}\n").find("moving_goal.to"),
            std::string::npos);
  EXPECT_NE(parseError("moving_goal: {from: 1.0, to: 4.0, every: 0, end: {x: 0.5}}\n").find("moving_goal.every"),
            std::string::npos);
  EXPECT_NE(parseError("replan: {deadline: 0}\n").find("replan.deadline"), std::string::npos);
  EXPECT_NE(parseError("replan: {time_scale: -1}\n").find("replan.time_scale"), std::string::npos);
  EXPECT_NE(parseError("replan: {warm: true}\n").find("unknown key"), std::string::npos);
}

}  // namespace
}  // namespace tubewalk::test
