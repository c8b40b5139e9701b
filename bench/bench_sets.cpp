// Tube-set computation time: the forward drone problems (design once, sets timed): the tube
// problem of the paper's mission (crazyflie_forward_tube.yaml, certified) and the paper's 8-cell
// problem (crazyflie_forward.yaml, infeasibility found by the minimal-RPI bound). Target: ≤ 5 s.
#include <benchmark/benchmark.h>

#include <memory>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"
#include "tubewalk/graph/problem.hpp"

using namespace tubewalk;

namespace {

struct Forward {
  graph::Problem problem;
  design::DesignResult design;
  std::shared_ptr<core::DiscreteModel> map, plant;
  design::TubeSetInput in;
};

Forward makeForward(const char* file) {
  {
    Forward x;
    x.problem = graph::loadProblem(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + file);
    design::DesignRunOptions ro;
    ro.compute_sets = false;
    x.design = design::designProblem(x.problem, ro);
    x.map = std::make_shared<core::DiscreteModel>(x.problem.model, x.problem.discretization);
    x.plant = std::make_shared<core::DiscreteModel>(design::makePlantFor(x.problem));
    x.in = design::tubeSetInputFor(x.problem, x.design.ldi, x.design.artifact.nodes);
    x.in.design_map = x.map.get();
    x.in.plant = x.plant.get();
    return x;
  }
}

void runSets(benchmark::State& state, const Forward& f) {
  design::TubeSetResult r;
  for (auto _ : state) {
    design::GlpkLpSolver lp;
    r = design::computeTubeSets(f.in, f.problem.sets, lp);
    benchmark::DoNotOptimize(r.status);
  }
  state.SetLabel(design::toString(r.status));
  state.counters["rpi_rows"] = static_cast<double>(r.sets.rpi.rows());
  state.counters["lower_bound_ratio"] = r.rpi_lower_bound;
  state.counters["seconds"] = r.seconds;
}

void BM_TubeSetsForwardTube(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_tube.yaml");
  runSets(state, f);
}
BENCHMARK(BM_TubeSetsForwardTube)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TubeSetsForward8Cells(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward.yaml");
  runSets(state, f);
}
BENCHMARK(BM_TubeSetsForward8Cells)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
