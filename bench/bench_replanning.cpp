// Online replanning latency (issue 18): one replan of OnlinePlanner::solve (Ipopt multiple
// shooting from x_ref(k_s), u_ref(k_s) of the flown reference to the new hover goal, the splice and
// checkReference) plus core::fillTrack (the hand-over's Jacobians), warm-started (from the flown
// tail bent to the new goal) or cold (as the mission plans: a straight line, or OMPL first for the
// obstacle mission), over a fixed list of goal changes. Counters: median and p99 of the wall time
// over the cases (ms), and of the thread's CPU time (cpu_*: one core's work, what the target means
// on a shared machine). Target (issue 18): median <= 100 ms for the forward mission's goal changes
// on one core. Run: build/bin/tubewalk_bench_replanning (docs/performance.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/reference_track.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/online_planner.hpp"
#include "tubewalk/planning/planner.hpp"

namespace {

namespace tw = tubewalk;

/// A design that certifies every node of the mission's graph (gains are not used by planning;
/// the hand-over needs the nodes and the map).
tw::core::DesignArtifact benchDesign(const tw::planning::Mission& m) {
  tw::core::DesignArtifact d;
  const auto& pr = m.problem;
  d.model = pr.model->name();
  const auto params = pr.model->parameters();
  d.model_parameters.assign(params.begin(), params.end());
  d.sample_time = pr.discretization.sample_time;
  d.discretization = tw::core::toString(pr.discretization.method);
  d.substeps = pr.discretization.substeps;
  d.state_names = pr.model->stateNames();
  d.input_names = pr.model->inputNames();
  d.problem_hash = pr.hash;
  d.problem_file = m.problem_file;
  d.feasible = true;
  const std::vector<int> ids = m.cells.empty() ? pr.graph.ids() : m.cells;
  for (int id : ids) {
    tw::core::NodeDesign nd;
    nd.id = id;
    for (int s : pr.graph.successors(id))
      if (std::find(ids.begin(), ids.end(), s) != ids.end()) nd.successors.push_back(s);
    d.nodes.push_back(nd);
  }
  return d;
}

struct Case {
  double at, x;
};

/// CPU seconds of the calling thread (the replan runs on it: one core's work, whatever the load).
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())) - 1);
  return v[std::min(i, v.size() - 1)];
}

void replanBench(benchmark::State& state, const std::string& file, const std::vector<Case>& cases, bool warm) {
  const auto m = tw::planning::loadMission(std::string(TUBEWALK_SOURCE_DIR) + "/examples/missions/" + file);
  const tw::core::DesignArtifact d = benchDesign(m);
  const auto plan = tw::planning::planMission(m, &d);
  if (plan.status != tw::planning::PlanStatus::kOk) {
    state.SkipWithError(plan.message.c_str());
    return;
  }
  tw::core::ReferenceExchange ex(static_cast<int>(d.state_names.size()), static_cast<int>(d.input_names.size()), 6000);
  tw::planning::OnlinePlannerOptions po;
  po.deadline = 5.0;
  po.min_duration = 2.0;
  po.warm_start = warm;
  const tw::planning::OnlinePlanner planner(m, d, plan.reference, ex, {}, po);
  const tw::core::DesignMap map(d);
  tw::core::ReferenceTrack track;
  track.allocate(static_cast<int>(d.state_names.size()), static_cast<int>(d.input_names.size()), 6000);
  std::vector<double> ms, cpu_ms;
  double iterations = 0.0;
  int failed = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    const int ks = static_cast<int>(std::ceil(c.at / d.sample_time - 1e-9));
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    const auto r = planner.solve(plan.reference, ks, c.x, 0.0);
    bool ok = r.status == tw::planning::PlanStatus::kOk;
    iterations += r.ocp.iterations;
    if (ok) ok = tw::core::fillTrack(map, d, r.reference, track).empty();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_ms.push_back(1e3 * (threadCpuSeconds() - c0));
    state.SetIterationTime(s);
    ms.push_back(1e3 * s);
    failed += ok ? 0 : 1;
    benchmark::DoNotOptimize(track.x.data());
  }
  state.counters["median_ms"] = quantile(ms, 0.5);
  state.counters["p99_ms"] = quantile(ms, 0.99);
  state.counters["max_ms"] = quantile(ms, 1.0);
  state.counters["cpu_median_ms"] = quantile(cpu_ms, 0.5);
  state.counters["cpu_p99_ms"] = quantile(cpu_ms, 0.99);
  state.counters["failed"] = failed;
  state.counters["ipopt_iterations"] = ms.empty() ? 0.0 : iterations / static_cast<double>(ms.size());
  state.counters["cases"] = static_cast<double>(ms.size());
}

// Forward mission (0 -> 1 m, 10..40 s): goal changes along the flight.
const std::vector<Case> kForward{{2.0, 0.6}, {4.0, 0.8}, {6.0, 0.5}, {8.0, 0.9}, {10.0, 0.7},
                                 {12.0, 0.4}, {3.0, 0.95}, {5.0, 0.65}, {7.0, 0.75}, {9.0, 0.85}};
// Obstacle mission (0 -> 1.2 m past a pillar at 0.4 m and a block at 0.8 m): goals between and
// beyond the obstacles.
const std::vector<Case> kObstacle{{4.0, 1.1}, {8.0, 1.3}, {6.0, 1.0}, {10.0, 1.25}, {5.0, 1.15}};

void BM_ReplanForwardWarm(benchmark::State& s) { replanBench(s, "crazyflie_forward.yaml", kForward, true); }
void BM_ReplanForwardCold(benchmark::State& s) { replanBench(s, "crazyflie_forward.yaml", kForward, false); }
void BM_ReplanObstacleWarm(benchmark::State& s) { replanBench(s, "obstacle.yaml", kObstacle, true); }
void BM_ReplanObstacleCold(benchmark::State& s) { replanBench(s, "obstacle.yaml", kObstacle, false); }

BENCHMARK(BM_ReplanForwardWarm)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(30);
BENCHMARK(BM_ReplanForwardCold)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(30);
BENCHMARK(BM_ReplanObstacleWarm)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(10);
BENCHMARK(BM_ReplanObstacleCold)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
