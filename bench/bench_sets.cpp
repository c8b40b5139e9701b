// Tube-set computation time: the forward drone problem (design once, sets timed) and the
// pendulum example. Target: forward problem ≤ 5 s (issue 4).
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

const Forward& forward() {
  static const Forward f = [] {
    Forward x;
    x.problem = graph::loadProblem(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_forward.yaml");
    design::DesignRunOptions ro;
    ro.compute_sets = false;
    x.design = design::designProblem(x.problem, ro);
    x.map = std::make_shared<core::DiscreteModel>(x.problem.model, x.problem.discretization);
    x.plant = std::make_shared<core::DiscreteModel>(design::makePlantFor(x.problem));
    x.in = design::tubeSetInputFor(x.problem, x.design.ldi, x.design.artifact.nodes);
    x.in.design_map = x.map.get();
    x.in.plant = x.plant.get();
    return x;
  }();
  return f;
}

void BM_TubeSetsForward(benchmark::State& state) {
  const Forward& f = forward();
  design::TubeSetResult r;
  for (auto _ : state) {
    design::GlpkLpSolver lp;
    r = design::computeTubeSets(f.in, f.problem.sets, lp);
    benchmark::DoNotOptimize(r.status);
  }
  state.SetLabel(design::toString(r.status));
  state.counters["rpi_rows"] = static_cast<double>(r.sets.rpi.rows());
  state.counters["lower_bound_ratio"] = r.rpi_lower_bound;
}
BENCHMARK(BM_TubeSetsForward)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
