// Instruction counting driver for bench/qp_instructions.sh: parses one family file, then runs
// the per-step load + solve of all instances with callgrind instrumentation on only around that
// loop (run valgrind with --instr-atstart=no). Prints "solves <count> failures <count>" and the
// mean iterations; valgrind reports the collected instructions.
//   bench_qp_callgrind N hard|soft cold|warm double|float
#include "bench_qp_family.hpp"

#include "qp_family_solvers.hpp"

#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>
#include <string>

namespace {
using namespace tubewalk::runtime;

template <class S, int N>
int run(bool soft, bool warm) {
  const auto fam = tubewalk::bench::QpFamily::read(N, soft);
  StageQp<S, 6, 2, N, 20, 1> qp;
  fam.init(qp);
  QpSettings settings;
  settings.tolerance = std::is_same_v<S, float> ? 1e-4 : 1e-6;
  settings.max_iterations = 60;
  QpSolver<S, 6, 2, N, 20, 1> solver({6, 2, N, 20, 1}, settings);
  int failures = 0;
  long iterations = 0;
  double worst_rel = 0;
  for (std::size_t k = 0; k < fam.size(); ++k) {
    CALLGRIND_START_INSTRUMENTATION;
    fam.load(k, qp);
    const SolveStatus st = solver.solve(qp, (warm && k > 0) ? WarmStart::kShifted : WarmStart::kCold);
    CALLGRIND_STOP_INSTRUMENTATION;
    failures += st != SolveStatus::kSolved;
    iterations += solver.info().iterations;
    const double ref = fam.objective[k];
    worst_rel = std::max(worst_rel, std::abs(solver.info().objective - ref) / std::max(1.0, std::abs(ref)));
  }
  std::printf("solves %zu failures %d mean_iterations %.2f worst_objective_rel %.3g\n", fam.size(), failures,
              static_cast<double>(iterations) / static_cast<double>(fam.size()), worst_rel);
  return failures == 0 ? 0 : 1;
}

template <class S>
int dispatch(int N, bool soft, bool warm) {
  if (N == 6) return run<S, 6>(soft, warm);
  if (N == 10) return run<S, 10>(soft, warm);
  if (N == 20) return run<S, 20>(soft, warm);
  std::fprintf(stderr, "N must be 6, 10 or 20\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s N hard|soft cold|warm double|float\n", argv[0]);
    return 2;
  }
  const int N = std::atoi(argv[1]);
  const bool soft = std::strcmp(argv[2], "soft") == 0;
  const bool warm = std::strcmp(argv[3], "warm") == 0;
  try {
    return std::strcmp(argv[4], "float") == 0 ? dispatch<float>(N, soft, warm) : dispatch<double>(N, soft, warm);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
