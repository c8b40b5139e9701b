// Planning: plan (OMPL) + refine (Ipopt) time for the two example missions. The forward mission
// (no OMPL, Ipopt from a straight line) should take at most 1 s on the project's machine.
#include <benchmark/benchmark.h>

#include <string>

#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/planner.hpp"

namespace {

using tubewalk::planning::PlanStatus;

void planMissionBench(benchmark::State& state, const std::string& file) {
  const auto mission = tubewalk::planning::loadMission(std::string(TUBEWALK_SOURCE_DIR) + "/examples/missions/" + file);
  double plan = 0.0, refine = 0.0;
  int samples = 0, iterations = 0;
  for (auto _ : state) {
    const auto r = tubewalk::planning::planMission(mission);
    if (r.status != PlanStatus::kOk) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    plan += r.plan_seconds;
    refine += r.refine_seconds;
    samples = r.reference.size();
    iterations = r.ocp.iterations;
    benchmark::DoNotOptimize(r.reference.x.data());
  }
  const double runs = static_cast<double>(state.iterations());
  state.counters["plan_s"] = plan / runs;
  state.counters["refine_s"] = refine / runs;
  state.counters["samples"] = samples;
  state.counters["ipopt_iterations"] = iterations;
}

void BM_PlanForward(benchmark::State& s) { planMissionBench(s, "crazyflie_forward.yaml"); }
void BM_PlanObstacle(benchmark::State& s) { planMissionBench(s, "obstacle.yaml"); }

BENCHMARK(BM_PlanForward)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanObstacle)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
