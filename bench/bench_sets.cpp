// Tube-set computation time: the forward drone problems (design once, sets timed): the tube
// problem of the paper's mission (crazyflie_forward_tube.yaml, certified), the paper's 8-cell
// problem (crazyflie_forward.yaml, infeasibility found by the minimal-RPI bound), the three-node
// tube problem (crazyflie_forward_3nodes.yaml, certified with X_f = alpha Z_x) and its maximal
// admissible terminal sets alone (graphMoas up to the row cap: rows double every round).
// Targets (issue 17): ≤ 0.5 s for the one-node problem, ≤ 2 s for the three-node one. Both problem
// files declare sets.terminal: scaled_tube (decision 165), so BM_TubeSetsForwardTube and
// BM_TubeSetsForward3Nodes run them as shipped; the …ScaledTube variants force it (the same sets
// since then) and the …Maximal ones the maximal sets' attempt, which fails on both.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <valgrind/callgrind.h>

#include <algorithm>
#include <memory>
#include <vector>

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

void runSets(benchmark::State& state, const Forward& f, const char* terminal = nullptr) {
  design::TubeSetResult r;
  graph::SetOptions so = f.problem.sets;
  if (terminal != nullptr) so.terminal = terminal;
  for (auto _ : state) {
    design::GlpkLpSolver lp;
    r = design::computeTubeSets(f.in, so, lp);
    benchmark::DoNotOptimize(r.status);
  }
  state.SetLabel(design::toString(r.status));
  state.counters["rpi_rows"] = static_cast<double>(r.sets.rpi.rows());
  state.counters["lower_bound_ratio"] = r.rpi_lower_bound;
  state.counters["seconds"] = r.seconds;
  int rows = 0;
  for (const design::NodeTubeReport& n : r.nodes) rows = std::max(rows, n.terminal_rows);
  state.counters["terminal_rows"] = rows;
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

void BM_TubeSetsForward3Nodes(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_3nodes.yaml");
  runSets(state, f);
}
BENCHMARK(BM_TubeSetsForward3Nodes)->Unit(benchmark::kMillisecond)->Iterations(1);

// The same two problems with sets.terminal: scaled_tube (decision 160): X_f = alpha_i Z_x without
// the attempt at the maximal admissible sets, which fails on both (row cap; "became empty"). Since
// decision 165 the shipped files say so themselves; the …Maximal variants below measure the attempt.
void BM_TubeSetsForwardTubeScaledTube(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_tube.yaml");
  runSets(state, f, "scaled_tube");
}
BENCHMARK(BM_TubeSetsForwardTubeScaledTube)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TubeSetsForward3NodesScaledTube(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_3nodes.yaml");
  runSets(state, f, "scaled_tube");
}
BENCHMARK(BM_TubeSetsForward3NodesScaledTube)->Unit(benchmark::kMillisecond)->Iterations(1);

// The default terminal sets (sets.terminal: maximal), as both files had them before decision 165.
void BM_TubeSetsForwardTubeMaximal(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_tube.yaml");
  runSets(state, f, "maximal");
}
BENCHMARK(BM_TubeSetsForwardTubeMaximal)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TubeSetsForward3NodesMaximal(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_3nodes.yaml");
  runSets(state, f, "maximal");
}
BENCHMARK(BM_TubeSetsForward3NodesMaximal)->Unit(benchmark::kMillisecond)->Iterations(1);

/// The maximal admissible terminal sets of the three-node problem alone, row cap = range(0):
/// constraints ΔX₋ ∩ {−K_i x ∈ ΔU₋,i} of the certified sets, nominal loops, complete graph.
void BM_MoasForward3Nodes(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_3nodes.yaml");
  static const design::TubeSetResult sets = [] {
    design::GlpkLpSolver lp;
    return design::computeTubeSets(f.in, f.problem.sets, lp);
  }();
  const std::size_t N = f.in.nodes.size();
  std::vector<core::HPolytope> C(N);
  std::vector<std::vector<MatrixXd>> loops(N);
  std::vector<std::vector<int>> succ(N);
  for (std::size_t i = 0; i < N; ++i) {
    const design::TubeNodeInput& nd = f.in.nodes[i];
    const core::HPolytope& Xt = sets.sets.tightened_state;
    MatrixXd H(Xt.rows() + 4, 6);
    VectorXd h(Xt.rows() + 4);
    H << Xt.H, -nd.K, nd.K;
    h << Xt.h, sets.nodes[i].input_set.upper, -sets.nodes[i].input_set.lower;
    C[i] = core::HPolytope(H, h);
    loops[i] = {nd.ldi.A_nominal - nd.ldi.B_nominal * nd.K};
    for (int id : nd.successors)
      for (std::size_t k = 0; k < N; ++k)
        if (f.in.nodes[k].ldi.id == id) succ[i].push_back(static_cast<int>(k));
  }
  design::MoasOptions mo;
  mo.row_cap = static_cast<int>(state.range(0));
  design::MoasResult r;
  for (auto _ : state) {
    design::GlpkLpSolver lp;
    r = design::graphMoas(C, loops, succ, mo, lp);
    benchmark::DoNotOptimize(r.rounds);
  }
  state.SetLabel(r.converged ? "converged" : r.message);
  state.counters["rounds"] = r.rounds;
  int rows = 0;
  for (const core::HPolytope& s : r.sets) rows = std::max(rows, static_cast<int>(s.rows()));
  state.counters["rows"] = rows;
}
BENCHMARK(BM_MoasForward3Nodes)->Arg(400)->Arg(2000)->Unit(benchmark::kMillisecond)->Iterations(1);

/// The effective-disturbance bound W alone (computeNodeDisturbance: second-order remainder with
/// its first-order and curvature halves, mean-value pair, model mismatch) of every node of the
/// three-node problem, as computeTubeSets runs it before the LP phases (Session 12). Under
/// valgrind --tool=callgrind --instr-atstart=no only the passes are instrumented (not the setup).
void runNodeDisturbance(benchmark::State& state) {
  static const Forward f = makeForward("crazyflie_forward_3nodes.yaml");
  std::vector<design::NodeTubeReport> reps(f.in.nodes.size());
  for (auto _ : state) {
    CALLGRIND_START_INSTRUMENTATION;
    for (std::size_t i = 0; i < f.in.nodes.size(); ++i) design::computeNodeDisturbance(f.in, i, f.problem.sets, reps[i]);
    CALLGRIND_STOP_INSTRUMENTATION;
    benchmark::DoNotOptimize(reps.data());
  }
  double width = 0.0;
  for (const design::NodeTubeReport& r : reps)
    for (const design::WPart& p : r.w_parts) width += (p.box.upper - p.box.lower).sum();
  state.counters["w_width_sum"] = width;
}
void BM_NodeDisturbance3Nodes(benchmark::State& state) { runNodeDisturbance(state); }
BENCHMARK(BM_NodeDisturbance3Nodes)->Unit(benchmark::kMillisecond)->Iterations(3)->MeasureProcessCPUTime()->UseRealTime();
/// The same on one thread, for instruction counts (docs/performance.md Session 12):
///   valgrind --tool=callgrind --instr-atstart=no build/bin/tubewalk_bench_sets
///            --benchmark_filter='BM_NodeDisturbance3NodesOneThread/'
/// (with TBB's workers the instrumentation would count their spinning too) and for the CPU of one
/// thread without the other core's noise.
void BM_NodeDisturbance3NodesOneThread(benchmark::State& state) {
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  runNodeDisturbance(state);
}
BENCHMARK(BM_NodeDisturbance3NodesOneThread)->Unit(benchmark::kMillisecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
