// Design time and SDP size (LMI blocks, variables) for the forward problem, the 8-cell ring and a
// synthetic 64-node chain graph (a known trajectory of 64 samples through the forward cells).
//   build-*/bin/tubewalk_bench_design --benchmark_min_time=1x
#include <benchmark/benchmark.h>

#include <numbers>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"
#include "tubewalk/graph/problem.hpp"

namespace {

using namespace tubewalk;

std::string example(const std::string& name) { return std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + name; }

void reportSize(benchmark::State& state, const design::LmiSize& s, bool certified) {
  state.counters["lmi_blocks"] = s.lmi_blocks;
  state.counters["blocks"] = s.blocks;
  state.counters["variables"] = s.variables;
  state.counters["dimension"] = static_cast<double>(s.dimension);
  state.counters["certified"] = certified ? 1 : 0;
}

/// `tubewalk design crazyflie_forward.yaml --no-sets` (with the 10 000-sample polytope check).
void BM_DesignForward(benchmark::State& state) {
  const auto problem = graph::loadProblem(example("crazyflie_forward.yaml"));
  design::DesignRunOptions o;
  o.compute_sets = false;
  design::DesignResult r;
  for (auto _ : state) {
    r = design::designProblem(problem, o);
    benchmark::DoNotOptimize(r.artifact.objective);
  }
  reportSize(state, r.size, r.certified());
  state.counters["solver_s"] = r.artifact.solver.seconds;
  state.counters["iterations"] = r.artifact.solver.iterations;
}
BENCHMARK(BM_DesignForward)->Unit(benchmark::kMillisecond)->Iterations(3);

/// The whole-ring LMI (infeasible) without the diagnosis.
void BM_DesignRingLmi(benchmark::State& state) {
  const auto problem = graph::loadProblem(example("crazyflie_8cells.yaml"));
  design::DesignRunOptions o;
  o.compute_sets = false;
  o.diagnose = false;
  o.sample_check = 0;
  design::DesignResult r;
  for (auto _ : state) {
    r = design::designProblem(problem, o);
    benchmark::DoNotOptimize(r.artifact.objective);
  }
  reportSize(state, r.size, r.certified());
  state.counters["solver_s"] = r.artifact.solver.seconds;
}
BENCHMARK(BM_DesignRingLmi)->Unit(benchmark::kMillisecond)->Iterations(1);

/// Synthetic 64-node chain N⁺(k) = {k, k+1}: node k linearised at θ_k = 0.3 sin(2πk/64) with the
/// forward problem's error bounds, 16 vertices per node (box parametrisation).
void BM_DesignSynthetic64(benchmark::State& state) {
  const int N = 64;
  const core::DiscreteModel dm(std::make_shared<core::CrazyflieLongitudinal>(), core::Discretization{});
  design::JacobianEnclosureOptions eo;
  eo.parameters.joint = false;
  std::vector<design::LmiNode> nodes;
  VectorXd l(6), rr(2);
  l << 10, 10, 1, 1, 1, 1;
  rr << 898.8850370226833, 1;
  for (int k = 0; k < N; ++k) {
    const double th = 0.3 * std::sin(2 * std::numbers::pi * k / N);
    VectorXd lo(6), hi(6);
    lo << -0.3, -0.2, th - 0.1, -0.1, -0.1, -0.2;
    hi << 0.3, 0.2, th + 0.1, 0.1, 0.1, 0.2;
    VectorXd ulo(2), uhi(2), xc = VectorXd::Zero(6), uc(2);
    ulo << 0.0, -3.0;
    uhi << 0.6, 3.0;
    xc[2] = th;
    uc << 0.3335, 0.0;
    const auto e = design::encloseJacobians(dm, {lo, hi}, {ulo, uhi}, xc, uc, eo);
    design::LmiNode nd;
    nd.id = k;
    nd.vertices = e.ldi.vertices;
    nd.successors = k + 1 < N ? std::vector<int>{k, k + 1} : std::vector<int>{k};
    nd.L = l.asDiagonal();
    nd.R = rr.asDiagonal();
    nodes.push_back(std::move(nd));
  }
  design::LmiOptions o;
  o.input_scale = VectorXd::Ones(2);
  o.input_scale[0] = 0.034 * 9.81;
  auto backend = design::makeCsdpBackend();
  design::LmiDesign d;
  for (auto _ : state) {
    d = design::designLmi(nodes, o, *backend);
    benchmark::DoNotOptimize(d.lmi.objective);
  }
  reportSize(state, d.lmi.size, d.certified());
  state.counters["solver_s"] = d.lmi.seconds;
  state.counters["worst_margin"] = d.certificate.worst.worst_margin;
}
BENCHMARK(BM_DesignSynthetic64)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
