// QP solver over the shared drone family: N = 6, 10, 20, hard and soft terminal, double and
// float, cold and warm (shifted previous solution). One benchmark iteration = the per-step load
// (A_i, B_i, e) plus one solve of the next instance, cycling over the 1000 instances.
// Counters: iterations per solve, fraction solved by screening, failures (not kSolved).
#include "bench_qp_family.hpp"

#include "qp_family_solvers.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

namespace {

using tubewalk::bench::QpFamily;
using namespace tubewalk::runtime;

const QpFamily& family(int N, bool soft) {
  static std::map<std::pair<int, bool>, std::unique_ptr<QpFamily>> cache;
  auto& f = cache[{N, soft}];
  if (!f) f = std::make_unique<QpFamily>(QpFamily::read(N, soft));
  return *f;
}

template <class S, int N>
void solveFamily(benchmark::State& state, bool soft, bool warm) {
  const QpFamily* fam = nullptr;
  try {
    fam = &family(N, soft);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  StageQp<S, 6, 2, N, 20, 1> qp;
  fam->init(qp);
  QpSettings settings;
  settings.tolerance = std::is_same_v<S, float> ? 1e-4 : 1e-6;
  settings.max_iterations = 60;
  QpSolver<S, 6, 2, N, 20, 1> solver({6, 2, N, 20, 1}, settings);
  std::size_t k = 0;
  double iterations = 0, screened = 0, failures = 0, solves = 0;
  for (auto _ : state) {
    fam->load(k, qp);
    const SolveStatus st = solver.solve(qp, (warm && k > 0) ? WarmStart::kShifted : WarmStart::kCold);
    benchmark::DoNotOptimize(solver.solution().u[0].data());
    iterations += solver.info().iterations;
    screened += solver.info().screened;
    failures += st != SolveStatus::kSolved;
    solves += 1;
    k = (k + 1) % fam->size();
  }
  state.counters["iter/solve"] = iterations / solves;
  state.counters["screened"] = screened / solves;
  state.counters["failures"] = failures;
}

}  // namespace

// Benchmarks are registered in main: QP/<scalar>/N<horizon>/<hard|soft>/<cold|warm>.
int main(int argc, char** argv) {
  auto reg = [](const char* scalar, auto fn, int N) {
    for (bool soft : {false, true})
      for (bool warm : {false, true}) {
        const std::string name = std::string("QP/") + scalar + "/N" + std::to_string(N) + (soft ? "/soft" : "/hard") +
                                 (warm ? "/warm" : "/cold");
        benchmark::RegisterBenchmark(name.c_str(), [fn, soft, warm](benchmark::State& st) { fn(st, soft, warm); })
            ->Unit(benchmark::kMicrosecond);
      }
  };
  reg("double", &solveFamily<double, 6>, 6);
  reg("double", &solveFamily<double, 10>, 10);
  reg("double", &solveFamily<double, 20>, 20);
  reg("float", &solveFamily<float, 6>, 6);
  reg("float", &solveFamily<float, 10>, 10);
  reg("float", &solveFamily<float, 20>, 20);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
