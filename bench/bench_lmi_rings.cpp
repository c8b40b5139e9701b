// LMI (9) time against the graph size: the CrazyFlie pitch ring in 8, 16, 32 and 64 equal cells
// (rate bound 3 rad/s at 25 Hz, so N⁺(k) grows with the cell count), every certifiable cell used.
// "Certifiable" = the cell alone with its self-loop certifies (a pre-pass, not timed). The timed
// part is designLmi (SDP + double-precision certificate) of the whole graph on those cells,
// with the decomposition into connected components (default) and, for comparison, as one SDP.
//   build/bin/tubewalk_bench_lmi_rings --benchmark_filter='BM_Ring/cells:(8|16|32|64)/decompose:1/path:0'
// path: 0 auto (CSDP for small SDPs, the sparse-Schur method of sdp_sparse.hpp for big ones),
// 1 CSDP for every SDP, 2 the sparse method for every SDP.
// Counters: nodes, components, lmi_blocks, sum_succ_vertices = Σ_k |N⁺(k)|·vertices(k),
// variables (of the largest SDP solved), sdp_iterations, certified, worst_margin.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "tubewalk/design/design.hpp"
#include "tubewalk/graph/problem.hpp"

namespace {

using namespace tubewalk;

std::string ringYaml(int cells, const std::vector<int>& use, int max_iterations = 0) {
  std::string y = R"(name: ring
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  cells: )" + std::to_string(cells) + R"(
  offset: 0.0
  wrap: true
  edges: {rate_bound: 3.0}
)";
  if (!use.empty()) {
    y += "  use: [";
    for (std::size_t i = 0; i < use.size(); ++i) y += (i ? ", " : "") + std::to_string(use[i]);
    y += "]\n";
  }
  y += R"(bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 1.0e-3}
  jacobian_ranges: {v_f: [-0.1, 0.1], v_u: [-0.1, 0.1]}
weights:
  L: [10, 10, 1, 1, 1, 1]
  R: [898.8850370226833, 1]
design:
  sample_check: 0
  diagnose: false
)";
  if (max_iterations > 0) y += "  max_iterations: " + std::to_string(max_iterations) + "\n";
  y += R"(sets:
  compute: false
)";
  return y;
}

/// LMI data of the ring on its certifiable cells (cached per cell count).
const design::DesignResult& ringOnCertifiableCells(int cells) {
  static std::map<int, design::DesignResult> cache;
  auto it = cache.find(cells);
  if (it != cache.end()) return it->second;
  std::vector<int> ok;
  int iterations = 0;
  for (int c = 0; c < cells; ++c) {
    const auto p = graph::parseProblem(ringYaml(cells, {c}), "ring" + std::to_string(cells) + "_cell" + std::to_string(c));
    design::DesignRunOptions o;
    o.compute_sets = false;
    const auto d = design::designProblem(p, o);
    iterations = d.lmi_options.sdp.max_iterations;
    if (d.certified()) ok.push_back(c);
  }
  // The whole graph's design only for its LMI data (nodes, options): one SDP iteration, then the
  // problem's iteration limit back for the timed solve.
  const auto p = graph::parseProblem(ringYaml(cells, ok, 1), "ring" + std::to_string(cells));
  design::DesignRunOptions o;
  o.compute_sets = false;
  design::DesignResult r = design::designProblem(p, o);
  r.lmi_options.sdp.max_iterations = iterations;
  return cache.emplace(cells, std::move(r)).first->second;
}

void BM_Ring(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0));
  const bool decompose = state.range(1) != 0;
  const design::DesignResult& r = ringOnCertifiableCells(cells);
  design::LmiOptions o = r.lmi_options;
  o.decompose = decompose;
  // path: 0 auto (default), 1 the backend (CSDP) for every SDP, 2 the sparse method for every SDP.
  o.path = state.range(2) == 1 ? design::LmiSolverPath::kBackend
           : state.range(2) == 2 ? design::LmiSolverPath::kSparse
                                 : design::LmiSolverPath::kAuto;
  auto backend = design::makeCsdpBackend();
  design::LmiDesign d;
  for (auto _ : state) {
    d = design::designLmi(r.lmi_nodes, o, *backend);
    benchmark::ClobberMemory();
  }
  long long work = 0;
  for (const auto& nd : r.lmi_nodes)
    work += static_cast<long long>(nd.successors.size()) * static_cast<long long>(nd.vertices.size());
  state.counters["nodes"] = static_cast<double>(r.lmi_nodes.size());
  state.counters["components"] = d.lmi.components;
  state.counters["lmi_blocks"] = d.lmi.size.lmi_blocks;
  state.counters["sum_succ_vertices"] = static_cast<double>(work);
  state.counters["variables"] = d.lmi.size.largest_component_variables;
  state.counters["sdp_iterations"] = d.lmi.iterations;
  state.counters["certified"] = d.certified() ? 1 : 0;
  state.counters["worst_margin"] = d.certificate.worst.worst_margin;
  {
    char buf[600];
    double trp = 0.0;
    for (const auto& P : d.lmi.P) trp += P.trace();
    std::snprintf(buf, sizeof buf, "objective %.6g (tr P phys %.6g), %s: %s", d.lmi.objective, trp, d.lmi.solver.c_str(),
                  d.lmi.solver_status.c_str());
    state.SetLabel(buf);  // Σ tr P_k (scaled coordinates) and the solvers used
  }
  state.counters["sparse"] = d.lmi.solver.find("sparse-ipm") != std::string::npos ? 1 : 0;
}
BENCHMARK(BM_Ring)
    ->ArgNames({"cells", "decompose", "path"})
    ->Args({8, 1, 0})
    ->Args({16, 1, 0})
    ->Args({32, 1, 0})
    ->Args({64, 1, 0})
    ->Args({8, 1, 1})
    ->Args({16, 1, 1})
    ->Args({32, 1, 1})
    ->Args({8, 1, 2})
    ->Args({16, 1, 2})
    ->Args({32, 1, 2})
    ->Args({64, 1, 2})
    ->Args({8, 0, 1})
    ->Args({8, 0, 2})
    ->Args({16, 0, 1})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
