// The solvers of the drone QP family (bench/data: N = 6, 10, 20, one terminal row block, double
// and float) are compiled once, in qp_family_solvers.cpp, for tests/runtime/test_qp.cpp and both
// QP benchmarks: each QpSolver instantiation costs 20-40 CPU s to compile (decision 143), and
// these three files used to instantiate the same six. The sanitizer tree compiles N = 6 only
// (TUBEWALK_QP_FAMILY_SMALL, decision 145): the other horizons are the same code paths, and the
// Release tree reproduces the whole family.
#pragma once

#include <tubewalk/runtime/qp_solver.hpp>

namespace tubewalk::runtime {
// The test solvers (decision 146, qp_test_solvers.cpp): the drone-sized QP of test_qp.cpp and
// test_qp_ipopt.cpp (N = 6, 20 initial-state rows, 8 terminal rows; plain and extended form) and
// the dynamic-size float solver; the dynamic-size double solver is the runtime library's (mpc.hpp).
extern template class QpSolver<double, 6, 2, 6, 20, 8>;
extern template class QpSolver<float, 6, 2, 6, 20, 8>;
extern template class QpSolver<double, 6, 2, 6, 20, 8, true>;
extern template class QpSolver<float, 6, 2, 6, 20, 8, true>;
extern template class QpSolver<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
extern template class QpSolver<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic,
                               Eigen::Dynamic>;
extern template class QpSolver<double, 6, 2, 6, 20, 1>;
extern template class QpSolver<float, 6, 2, 6, 20, 1>;
#if !TUBEWALK_QP_FAMILY_SMALL
extern template class QpSolver<double, 6, 2, 10, 20, 1>;
extern template class QpSolver<double, 6, 2, 20, 20, 1>;
extern template class QpSolver<float, 6, 2, 10, 20, 1>;
extern template class QpSolver<float, 6, 2, 20, 20, 1>;
#endif
}  // namespace tubewalk::runtime
