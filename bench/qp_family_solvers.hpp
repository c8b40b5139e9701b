// The solvers of the drone QP family (bench/data: N = 6, 10, 20, one terminal row block, double
// and float) are compiled once, in qp_family_solvers.cpp, for tests/runtime/test_qp.cpp and both
// QP benchmarks: each QpSolver instantiation costs 20-40 CPU s to compile (decision 143), and
// these three files used to instantiate the same six. The sanitizer tree compiles N = 6 only
// (TUBEWALK_QP_FAMILY_SMALL, decision 145): the other horizons are the same code paths, and the
// Release tree reproduces the whole family.
#pragma once

#include <tubewalk/runtime/qp_solver.hpp>

namespace tubewalk::runtime {
extern template class QpSolver<double, 6, 2, 6, 20, 1>;
extern template class QpSolver<float, 6, 2, 6, 20, 1>;
#if !TUBEWALK_QP_FAMILY_SMALL
extern template class QpSolver<double, 6, 2, 10, 20, 1>;
extern template class QpSolver<double, 6, 2, 20, 20, 1>;
extern template class QpSolver<float, 6, 2, 10, 20, 1>;
extern template class QpSolver<float, 6, 2, 20, 20, 1>;
#endif
}  // namespace tubewalk::runtime
